//! Step courses written the way they read, left to right:
//!
//! ```
//! use stride_core::terrain::Terrain;
//!
//! // A platform, a 0.5 m hole, then a 0.3 m step up.
//! let t = Terrain::builder()
//!     .flat(0.0..1.0, 0.0)
//!     .flat(1.5..3.0, 0.3)
//!     .build()?;
//! assert_eq!(t.height_at(2.0), Some(0.3));
//! assert_eq!(t.height_at(1.2), None);
//! # Ok::<(), stride_core::terrain::TerrainError>(())
//! ```
//!
//! Each stretch is given by its absolute ends, not by a length from the previous
//! one, so a course written here is exactly the course of the same numbers in a
//! terrain file (no sums that round).

use std::ops::Range;

use super::{Region, Terrain, TerrainError};

/// A list of flat stretches that becomes a [`Terrain`]; see the module docs of `terrain::builder`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TerrainBuilder {
    regions: Vec<Region>,
}

impl TerrainBuilder {
    /// An empty course.
    pub fn new() -> TerrainBuilder {
        TerrainBuilder::default()
    }

    /// Adds the flat stretch `[span.start, span.end)` at `height` (m). Stretches
    /// are meant in order; a gap between two is a hole, touching is fine.
    /// Nothing is checked until [`build`](Self::build).
    pub fn flat(mut self, span: Range<f64>, height: f64) -> TerrainBuilder {
        self.regions.push(Region::new(span.start, span.end, height));
        self
    }

    /// The stretches as written, unchecked: for a patch of ground, or for a
    /// region list that is meant to be refused.
    pub fn regions(self) -> Vec<Region> {
        self.regions
    }

    /// The terrain, validated by [`Terrain::new`] (which names the first bad
    /// region: not finite, too far, empty, out of order or overlapping).
    pub fn build(self) -> Result<Terrain, TerrainError> {
        Terrain::new(self.regions)
    }
}

impl Terrain {
    /// A [`TerrainBuilder`]: `Terrain::builder().flat(0.0..1.0, 0.0).build()`.
    pub fn builder() -> TerrainBuilder {
        TerrainBuilder::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stretches_become_regions_in_the_order_written() {
        let b = Terrain::builder()
            .flat(0.0..1.0, 0.0)
            .flat(1.5..3.0, 0.3)
            .flat(3.0..4.0, 0.1);
        assert_eq!(
            b.clone().regions(),
            vec![
                Region::new(0.0, 1.0, 0.0),
                Region::new(1.5, 3.0, 0.3),
                Region::new(3.0, 4.0, 0.1),
            ]
        );
        let t = b.build().unwrap();
        assert_eq!(t.span(), (0.0, 4.0));
        assert_eq!(t.height_at(1.2), None);
        assert_eq!(t.height_at(3.0), Some(0.1));
    }

    #[test]
    fn bad_stretches_are_refused_by_the_terrain_rules() {
        let e = Terrain::builder()
            .flat(0.0..1.0, 0.0)
            .flat(0.5..2.0, 0.0)
            .build()
            .unwrap_err();
        assert!(matches!(e, TerrainError::Overlap { region: 1, .. }), "{e}");
        let e = Terrain::builder().flat(1.0..1.0, 0.0).build().unwrap_err();
        assert!(
            matches!(e, TerrainError::EmptyRegion { region: 0, .. }),
            "{e}"
        );
        assert!(matches!(
            Terrain::builder().build(),
            Err(TerrainError::NoRegions)
        ));
    }
}
