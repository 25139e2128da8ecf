//! Level ground: one flat region at height 0, wider than any stride, on which a
//! stride onto ground at height `h` is flown from its apex lowered by `h` and moved
//! to `y = 0`. The stride's dynamics do not depend on where the ground is, only on
//! the apex's height above it, so the flight is the stride's as it would be over
//! ground at `h` with no edge in reach: what the wind estimate and the steering
//! need, which ask what a stride does, not whether the map lets it land.

use crate::noise::Noise;
use crate::runner::{fly, Hopper, SimConfig, World};
use stride_core::collision::{CollisionParams, TerrainGeometry};
use stride_core::control::Selection;
use stride_core::model::Apex;
use stride_core::terrain::{Region, Terrain};

/// Half the width of the level ground, m: far beyond any stride's reach.
const HALF_WIDTH: f64 = 100.0;

/// Flat ground at height 0 over `[-HALF_WIDTH, HALF_WIDTH]`, with its geometry.
pub(crate) struct Level {
    terrain: Terrain,
    geometry: TerrainGeometry,
}

impl Level {
    /// Level ground with the collision settings `params`; `None` if they are
    /// refused (they come from a geometry already built, so they are not).
    pub fn new(params: CollisionParams) -> Option<Level> {
        let terrain = Terrain::new(vec![Region::new(-HALF_WIDTH, HALF_WIDTH, 0.0)]).ok()?;
        let geometry = TerrainGeometry::new(&terrain, params).ok()?;
        Some(Level { terrain, geometry })
    }

    /// The apex that the stride `u` from `from` towards `sel` ends at over flat
    /// ground at `height`, with horizontal disturbance `wind`; `None` if the
    /// stance fails.
    #[allow(clippy::too_many_arguments)]
    pub fn fly(
        &self,
        model: &dyn Hopper,
        config: SimConfig,
        from: Apex,
        u: &[f64; 3],
        sel: &Selection,
        wind: f64,
        height: f64,
    ) -> Option<Apex> {
        let world = World {
            terrain: &self.terrain,
            geometry: &self.geometry,
            noise: Noise::default(),
            config,
        };
        let start = Apex::new(0.0, from.z - height, from.ydot);
        let end = fly(model, &world, wind, start, u, sel)?;
        Some(Apex::new(end.y + from.y, end.z + height, end.ydot))
    }
}
