//! What [`Terrain::new`](super::Terrain::new) accepts, and the canonical form it keeps.

use super::{Region, TerrainError};

/// The largest `|from|` and `|to|` of any region, m.
///
/// Twice the generators' longest course ([`super::generate::MAX_LENGTH`], 1 000 km),
/// so every generated course and any patch of one fits; the online planner runs
/// 10 km courses. Beyond it positions lose the precision the terrain's tolerances
/// assume: the spacing of `f64` at 2 000 km is 2.3e-10 m, under a quarter of
/// [`super::TOUCH_TOLERANCE`] and [`super::COVER_TOLERANCE`] (1e-9 m). Planners add
/// their own, tighter bounds (the static planner's
/// [`MAX_STATIC_SPAN`](crate::plan::MAX_STATIC_SPAN)).
pub const MAX_POSITION: f64 = 2e6;

/// The largest `|height|` of any region, m.
///
/// Ten kilometres: more relief than any ground on Earth (8.8 km), four orders of
/// magnitude above the hopper's 1 m leg, and far below where heights would lose
/// precision. A height beyond it is a typo or an attempt to exhaust something
/// that scales with the relief.
pub const MAX_HEIGHT: f64 = 1e4;

/// Checks `regions` and returns them in canonical form: touching regions
/// (`to == from`, exactly) of exactly equal height joined into one, so that one
/// ground has one representation however it was split.
///
/// Checks, region by region: finiteness, magnitude ([`MAX_POSITION`],
/// [`MAX_HEIGHT`]), `from < to`, order (`from` not below the previous `from`) and
/// overlap (`from` not below the previous `to`; touching is fine).
pub(super) fn canonical(regions: Vec<Region>) -> Result<Vec<Region>, TerrainError> {
    if regions.is_empty() {
        return Err(TerrainError::NoRegions);
    }
    let mut out: Vec<Region> = Vec::with_capacity(regions.len());
    for (i, r) in regions.iter().enumerate() {
        check_region(i, r)?;
        if let Some(prev) = i.checked_sub(1).map(|j| regions[j]) {
            if r.from < prev.from {
                return Err(TerrainError::OutOfOrder {
                    region: i,
                    from: r.from,
                    previous_from: prev.from,
                });
            }
            if r.from < prev.to {
                return Err(TerrainError::Overlap {
                    region: i,
                    at: r.from,
                });
            }
        }
        match out.last_mut() {
            Some(last) if last.to == r.from && last.height == r.height => last.to = r.to,
            _ => out.push(*r),
        }
    }
    Ok(out)
}

impl Region {
    /// The checks [`Terrain::new`](super::Terrain::new) makes of one region on its
    /// own (finite, within [`MAX_POSITION`] and [`MAX_HEIGHT`], `from < to`), with
    /// errors naming it as region `index`: for lists that become a terrain later,
    /// such as terrain patches, so that they are refused on arrival.
    pub fn check(&self, index: usize) -> Result<(), TerrainError> {
        check_region(index, self)
    }
}

/// One region on its own: finite, within the limits, non-empty.
fn check_region(i: usize, r: &Region) -> Result<(), TerrainError> {
    let fields = [
        ("from", r.from, MAX_POSITION),
        ("to", r.to, MAX_POSITION),
        ("height", r.height, MAX_HEIGHT),
    ];
    for (field, value, _) in fields {
        if !value.is_finite() {
            return Err(TerrainError::NonFinite {
                region: i,
                field,
                value,
            });
        }
    }
    for (field, value, limit) in fields {
        if value.abs() > limit {
            return Err(TerrainError::OutOfBounds {
                region: i,
                field,
                value,
                limit,
            });
        }
    }
    if r.from >= r.to {
        return Err(TerrainError::EmptyRegion {
            region: i,
            from: r.from,
            to: r.to,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn joins_only_exactly_touching_equal_heights() {
        let got = canonical(vec![
            Region::new(0.0, 1.0, 0.0),
            Region::new(1.0, 2.0, 0.0),
            Region::new(2.0, 3.0, 0.0),
            Region::new(3.0, 4.0, 0.5),
            Region::new(4.0 + 1e-12, 5.0, 0.5),
            Region::new(5.0, 6.0, 0.5 + 1e-15),
        ])
        .unwrap();
        assert_eq!(
            got,
            [
                Region::new(0.0, 3.0, 0.0),
                Region::new(3.0, 4.0, 0.5),
                Region::new(4.0 + 1e-12, 5.0, 0.5),
                Region::new(5.0, 6.0, 0.5 + 1e-15)
            ]
        );
    }

    #[test]
    fn magnitudes_are_bounded() {
        let e = canonical(vec![Region::new(-1e308, 1e308, 0.0)]).unwrap_err();
        assert!(
            matches!(e, TerrainError::OutOfBounds { region: 0, field: "from", limit, .. }
                if limit == MAX_POSITION),
            "{e}"
        );
        assert!(e.to_string().contains("2000000"), "{e}");
        let e = canonical(vec![
            Region::new(0.0, 1.0, 0.0),
            Region::new(1.0, 1e20, 0.0),
        ])
        .unwrap_err();
        assert!(
            matches!(e, TerrainError::OutOfBounds { region: 1, field: "to", value, .. }
                if value == 1e20),
            "{e}"
        );
        let e = canonical(vec![Region::new(0.0, 1.0, -1e6)]).unwrap_err();
        assert!(
            matches!(
                e,
                TerrainError::OutOfBounds {
                    field: "height",
                    ..
                }
            ),
            "{e}"
        );
        assert!(matches!(
            Region::new(0.0, 1.0, 2e4).check(7),
            Err(TerrainError::OutOfBounds { region: 7, .. })
        ));
        assert!(Region::new(0.0, 1.0, 0.0).check(0).is_ok());
        // The limits themselves are fine.
        let edge = [
            Region::new(-MAX_POSITION, 0.0, MAX_HEIGHT),
            Region::new(0.0, MAX_POSITION, -MAX_HEIGHT),
        ];
        assert_eq!(canonical(edge.to_vec()).unwrap(), edge);
    }
}
