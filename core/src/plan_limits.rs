//! The largest terrain the static planner takes: it holds every policy of the
//! whole course at once, so its memory grows with the course. Longer courses are
//! the online planner's (rolling horizon, memory bounded by the sensed window).

use crate::plan::PlanError;
use crate::terrain::Terrain;

/// The longest terrain span (`last.to - first.from`) the static planner plans, m.
///
/// Flat ground is the densest case (a segment every 0.15 m, every pair of
/// neighbours compared): on this 2-core, 24 GB machine `stride plan` on one flat
/// region peaks at 2.4 GB for 1 km (18 s of CPU) and 4.8 GB for 2 km (38 s), linear
/// at about 2.4 MB per metre; a generated 1 km course peaks at 1.7 GB. 1.2 km keeps
/// one plan under 3 GB, an eighth of the machine, so a sweep building a plan per
/// ground map, or two planners side by side, still fit; and it still takes a
/// generated 1 km course (`stride course --length 1000`, span 1 001 m).
pub const MAX_STATIC_SPAN: f64 = 1200.0;

/// The most regions the static planner takes.
///
/// Regions cost time more than memory: every flight walks the regions under it.
/// 20 000 near-level regions (heights 1e-13 m apart, so not joined) over 1.19 km
/// plan in 44 s of CPU at 2.9 GB, against 18 s for 1 km of one region; the same
/// count over 200 m takes 9 s, over 20 m 3.3 s. A generated 1 km course has 641
/// regions (hazards: 717), so this is 28 times that.
pub const MAX_STATIC_REGIONS: usize = 20_000;

/// Whether the static planner takes `terrain`.
pub(crate) fn check_size(terrain: &Terrain) -> Result<(), PlanError> {
    let (from, to) = terrain.span();
    let span = to - from;
    if span > MAX_STATIC_SPAN {
        return Err(PlanError::TerrainTooLong {
            span,
            max: MAX_STATIC_SPAN,
        });
    }
    let regions = terrain.regions().len();
    if regions > MAX_STATIC_REGIONS {
        return Err(PlanError::TooManyRegions {
            regions,
            max: MAX_STATIC_REGIONS,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Apex;
    use crate::plan::{Plan, PlanConfig};
    use crate::terrain::Region;

    fn build(regions: Vec<Region>) -> Result<Plan, PlanError> {
        let t = Terrain::new(regions).unwrap();
        let goal = Apex::new(t.span().1 - 1.0, 1.3, 0.0);
        Plan::build(PlanConfig::default(), t, goal)
    }

    #[test]
    fn a_terrain_longer_than_the_limit_is_refused_naming_both_and_the_online_planner() {
        let e = build(vec![Region::new(-1.0, MAX_STATIC_SPAN, 0.0)]).unwrap_err();
        assert_eq!(
            e,
            PlanError::TerrainTooLong {
                span: MAX_STATIC_SPAN + 1.0,
                max: MAX_STATIC_SPAN
            }
        );
        let msg = e.to_string();
        assert!(
            msg.contains("1201 m") && msg.contains("1200 m") && msg.contains("--planner online"),
            "{msg}"
        );
    }

    #[test]
    fn a_terrain_with_too_many_regions_is_refused() {
        // Alternating heights, so nothing is joined: 0.01 m regions over 200 m.
        let regions: Vec<Region> = (0..=MAX_STATIC_REGIONS)
            .map(|i| {
                Region::new(
                    i as f64 * 0.01,
                    (i + 1) as f64 * 0.01,
                    0.001 * (i % 2) as f64,
                )
            })
            .collect();
        let e = build(regions).unwrap_err();
        assert_eq!(
            e,
            PlanError::TooManyRegions {
                regions: MAX_STATIC_REGIONS + 1,
                max: MAX_STATIC_REGIONS
            }
        );
        assert!(e.to_string().contains("--planner online"), "{e}");
    }
}
