//! A limited-range terrain sensor: it sees the true terrain from a short way
//! behind the robot's apex to `range` ahead, and reports what it has not reported
//! before as [`TerrainPatch`]es.
//!
//! Height noise, when set, is a fixed error per terrain region, uniform in
//! `±height_noise` and seeded by `(seed, region)`: the same region always looks the
//! same (a map error, as the ground noise of the experiments), so re-scans do not
//! churn the planner.

use crate::patch::TerrainPatch;
use crate::planner::OnlinePlanner;
use rand::distr::uniform::{UniformFloat, UniformSampler};
use rand_chacha::rand_core::SeedableRng;
use rand_chacha::ChaCha8Rng;
use stride_core::model::Apex;
use stride_core::terrain::{Region, Terrain, TerrainError};
use thiserror::Error;

/// Longest sensor range (ahead, and behind), m. At its first apex the online
/// planner plans everything in range at once, as the static planner would. A
/// hundred metres is ten times the longest range the experiments use (2–10 m);
/// at it, a run across a 200 m generated course (`stride course --length 200`)
/// updated in 0.72 s (median), 5.2 s at most, and peaked at 518 MB.
pub const MAX_RANGE: f64 = 100.0;

/// Largest height error per region, m: ten leg lengths. Past it no foothold the
/// planner sees is anywhere near the truth, and the experiments use 0.15 m.
pub const MAX_HEIGHT_NOISE: f64 = 10.0;

/// Bad sensor settings.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum SensorError {
    /// A setting is NaN, infinite, negative, or above its limit.
    #[error("sensor {what} must be a finite number in [{min}, {max}], got {value}")]
    OutOfRange {
        /// Which setting.
        what: &'static str,
        /// Its value.
        value: f64,
        /// The smallest value accepted (exclusive for the range, which must be > 0).
        min: f64,
        /// The largest value accepted.
        max: f64,
    },
    /// The terrain with the height errors applied is not a valid terrain.
    #[error("the sensor's height noise made an invalid terrain: {0}")]
    Terrain(#[from] TerrainError),
}

impl SensorConfig {
    /// Checks every setting against its limit ([`MAX_RANGE`], [`MAX_HEIGHT_NOISE`]).
    pub fn validate(&self) -> Result<(), SensorError> {
        for (what, value, max) in [
            ("range", self.range, MAX_RANGE),
            ("behind", self.behind, MAX_RANGE),
            ("height noise", self.height_noise, MAX_HEIGHT_NOISE),
        ] {
            let positive = what == "range";
            let ok =
                value.is_finite() && value <= max && (value > 0.0 || !positive && value == 0.0);
            if !ok {
                return Err(SensorError::OutOfRange {
                    what,
                    value,
                    min: 0.0,
                    max,
                });
            }
        }
        Ok(())
    }
}

/// Sensor settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorConfig {
    /// How far ahead of the apex the sensor sees, m.
    pub range: f64,
    /// How far behind the apex it sees, m.
    pub behind: f64,
    /// Uniform height error per region, m (0: exact).
    pub height_noise: f64,
    /// Seed of the height error.
    pub seed: u64,
}

impl Default for SensorConfig {
    fn default() -> Self {
        SensorConfig {
            range: 3.0,
            behind: 0.5,
            height_noise: 0.0,
            seed: 0,
        }
    }
}

/// The ground of `terrain` over `[from, to]` as a patch (regions clipped).
pub fn patch_of(terrain: &Terrain, from: f64, to: f64, stamp: u64) -> TerrainPatch {
    TerrainPatch {
        from,
        to,
        stamp,
        regions: terrain
            .regions_overlapping(from, to)
            .iter()
            .filter_map(|r| {
                let (a, b) = (r.from.max(from), r.to.min(to));
                (a < b).then_some(Region {
                    from: a,
                    to: b,
                    height: r.height,
                })
            })
            .collect(),
    }
}

/// The apex a harness that reveals `terrain` without simulating strides
/// (`stride bench online`, the `update_profile` example, the criterion bench)
/// places its robot at near `y`: where a run could be,
/// [`OnlinePlanner::deployed_goal_near`]; before anything is deployed, 1.3 m
/// above the ground at `y` (1.5 m over a hole) at 0.5 m/s.
pub fn placed_robot(planner: &OnlinePlanner, terrain: &Terrain, y: f64) -> Apex {
    planner.deployed_goal_near(y).unwrap_or_else(|| {
        terrain
            .height_at(y)
            .map(|h| Apex::new(y, h + 1.3, 0.5))
            .unwrap_or(Apex::new(y, 1.5, 0.5))
    })
}

/// A sensor over the true terrain; see the [module docs](self).
#[derive(Debug, Clone)]
pub struct Sensor {
    config: SensorConfig,
    truth: Terrain,
    /// The interval reported so far.
    seen: Option<(f64, f64)>,
    stamp: u64,
}

impl Sensor {
    /// A sensor over `truth`, with the height error applied once; refuses settings
    /// outside [`SensorConfig::validate`]'s limits.
    pub fn new(config: SensorConfig, truth: &Terrain) -> Result<Self, SensorError> {
        config.validate()?;
        let truth = if config.height_noise > 0.0 {
            let h = config.height_noise;
            let regions = truth
                .regions()
                .iter()
                .enumerate()
                .map(|(i, r)| {
                    let mut rng = ChaCha8Rng::seed_from_u64(
                        config.seed ^ (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15),
                    );
                    // `random_range`'s own sampler, without its panic: `h` is
                    // bounded above, so this never fails.
                    let e = UniformFloat::<f64>::sample_single_inclusive(-h, h, &mut rng)
                        .unwrap_or(0.0);
                    Region {
                        height: r.height + e,
                        ..*r
                    }
                })
                .collect();
            Terrain::new(regions)?
        } else {
            truth.clone()
        };
        Ok(Sensor {
            config,
            truth,
            seen: None,
            stamp: 0,
        })
    }

    /// The settings.
    pub fn config(&self) -> &SensorConfig {
        &self.config
    }

    /// Everything the sensor sees from apex position `y`, reported or not: for a
    /// consumer that may have lost what it was sent (a restarted planner). Merging
    /// it again changes nothing for a planner that has it.
    pub fn window(&mut self, y: f64) -> Option<TerrainPatch> {
        let (lo, hi) = (y - self.config.behind, y + self.config.range);
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return None;
        }
        self.stamp += 1;
        self.seen = Some(self.seen.map_or((lo, hi), |(a, b)| (a.min(lo), b.max(hi))));
        Some(patch_of(&self.truth, lo, hi, self.stamp))
    }

    /// What the sensor sees from apex position `y` that it has not reported yet
    /// (at most two patches: behind and ahead of what was seen).
    pub fn sense(&mut self, y: f64) -> Vec<TerrainPatch> {
        let (lo, hi) = (y - self.config.behind, y + self.config.range);
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Vec::new();
        }
        self.stamp += 1;
        let mut out = Vec::new();
        match self.seen {
            None => {
                out.push(patch_of(&self.truth, lo, hi, self.stamp));
                self.seen = Some((lo, hi));
            }
            Some((a, b)) => {
                if lo < a {
                    out.push(patch_of(&self.truth, lo, a.min(hi), self.stamp));
                }
                if hi > b {
                    out.push(patch_of(&self.truth, b.max(lo), hi, self.stamp));
                }
                self.seen = Some((a.min(lo), b.max(hi)));
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sensor_reports_each_stretch_once_and_only_within_range() {
        let t = Terrain::builtin("rough-10m").unwrap();
        let mut s = Sensor::new(SensorConfig::default(), &t).unwrap();
        let first = s.sense(1.0);
        assert_eq!(first.len(), 1);
        assert_eq!((first[0].from, first[0].to), (0.5, 4.0));
        assert!(s.sense(1.0).is_empty());
        let next = s.sense(1.5);
        assert_eq!(next.len(), 1);
        assert_eq!((next[0].from, next[0].to), (4.0, 4.5));
        for r in &next[0].regions {
            assert!(r.from >= 4.0 && r.to <= 4.5);
        }
    }

    #[test]
    fn height_noise_is_seeded_and_bounded() {
        let t = Terrain::builtin("rough-10m").unwrap();
        let cfg = SensorConfig {
            height_noise: 0.05,
            seed: 7,
            ..SensorConfig::default()
        };
        let a = Sensor::new(cfg, &t).unwrap().sense(2.0);
        let b = Sensor::new(cfg, &t).unwrap().sense(2.0);
        assert_eq!(a, b);
        let exact = patch_of(&t, a[0].from, a[0].to, 1);
        let mut differs = false;
        for (n, e) in a[0].regions.iter().zip(&exact.regions) {
            assert!((n.height - e.height).abs() <= 0.05);
            differs |= n.height != e.height;
        }
        assert!(differs);
    }

    #[test]
    fn settings_out_of_range_are_refused() {
        let t = Terrain::builtin("rough-10m").unwrap();
        let bad =
            |c: SensorConfig| matches!(Sensor::new(c, &t), Err(SensorError::OutOfRange { .. }));
        let d = SensorConfig::default();
        for range in [f64::NAN, 0.0, -1.0, MAX_RANGE * 1.01, 1e308] {
            assert!(bad(SensorConfig { range, ..d }), "range {range}");
        }
        for height_noise in [f64::NAN, -0.1, 1e308, f64::INFINITY] {
            assert!(
                bad(SensorConfig { height_noise, ..d }),
                "noise {height_noise}"
            );
        }
        assert!(bad(SensorConfig { behind: -1.0, ..d }));
        let edge = SensorConfig {
            range: MAX_RANGE,
            behind: 0.0,
            height_noise: MAX_HEIGHT_NOISE,
            ..d
        };
        assert!(Sensor::new(edge, &t).is_ok());
    }
}
