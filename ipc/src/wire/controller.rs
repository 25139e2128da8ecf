//! [`ListController`]: Fig. 8 and the BHop deadbeat on the borrowed list.

use super::{config_fingerprint, ListView, PolicyEntry, PolicyListHeader, WireError};
use stride_core::model::{Apex, Params};
use stride_core::plan::PlanConfig;
use stride_core::region::TemplateRegions;

/// The controller's side of the list: the template regions built from the same
/// [`PlanConfig`] as the planner's, and optionally the terrain for the
/// collision-aware domain test ([`SituatedPolicy::domain_contains_on`](stride_core::policy::SituatedPolicy::domain_contains_on)).
#[derive(Debug, Clone)]
pub struct ListController {
    params: Params,
    regions: Vec<TemplateRegions>,
    fingerprint: u64,
    terrain: Option<stride_core::terrain::Terrain>,
}

impl ListController {
    /// Builds the template regions of `config` exactly as [`Plan::build`](stride_core::plan::Plan::build) does.
    pub fn new(config: &PlanConfig) -> Result<Self, stride_core::region::RegionError> {
        let regions = config
            .templates
            .iter()
            .enumerate()
            .map(|(i, t)| {
                TemplateRegions::with_adjustment(
                    i,
                    *t,
                    config.params,
                    config.half_length,
                    config.slip,
                )
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(ListController {
            params: config.params,
            regions,
            fingerprint: config_fingerprint(config),
            terrain: None,
        })
    }

    /// Also require that the fall from the apex reaches the entry's segment
    /// before any other ground, as [`Plan::domain_holds`](stride_core::plan::Plan::domain_holds) does with collision
    /// pruning on.
    pub fn with_terrain(mut self, terrain: stride_core::terrain::Terrain) -> Self {
        self.terrain = Some(terrain);
        self
    }

    /// The fingerprint lists must carry.
    pub fn fingerprint(&self) -> u64 {
        self.fingerprint
    }

    /// The template regions.
    pub fn regions(&self) -> &[TemplateRegions] {
        &self.regions
    }

    /// Checks a borrowed list against this controller's configuration.
    pub fn view<'a>(
        &self,
        header: &'a PolicyListHeader,
        entries: &'a [PolicyEntry],
    ) -> Result<ListView<'a>, WireError> {
        ListView::new(header, entries, Some(self.fingerprint))
    }

    /// Whether the domain of `e` contains `z`: the domain box, then (41) on the
    /// local apex through the entry's template regions, and with a terrain also
    /// the fall to the segment. An entry naming an unknown template contains
    /// nothing.
    pub fn domain_holds(&self, e: &PolicyEntry, z: Apex) -> bool {
        let Some(r) = self.regions.get(e.template as usize) else {
            return false;
        };
        match &self.terrain {
            None => {
                e.domain_box().contains(z)
                    && e.situated(r, 0).is_some_and(|s| s.domain_contains(r, z))
            }
            Some(t) => {
                e.domain_box().contains(z) && {
                    let region = t.region_index_at(e.segment_center).unwrap_or(0);
                    e.situated(r, region)
                        .is_some_and(|s| s.domain_contains_on(r, t, z))
                }
            }
        }
    }

    /// Fig. 8 on the borrowed list: among the selectable entries of segments
    /// near `z.y` whose domain contains `z`, the lowest rank. `None` for
    /// non-finite apexes or when no domain contains `z`.
    ///
    /// # Complexity
    /// The selectable entries of the segments within the header's reach of
    /// `z.y`: at most (templates × segments in reach), independent of the list's
    /// length.
    pub fn select<'a>(&self, list: &ListView<'a>, z: Apex) -> Option<&'a PolicyEntry> {
        z.check_finite().ok()?;
        let mut best: Option<&'a PolicyEntry> = None;
        for e in list.selectable_near(z.y) {
            if best.is_some_and(|b| b.rank <= e.rank) {
                continue;
            }
            if self.domain_holds(e, z) {
                best = Some(e);
            }
        }
        best
    }

    /// The selected entry and the BHop deadbeat control (25)–(29) from `z` to its
    /// goal on its segment's ground.
    pub fn bhop_control<'a>(
        &self,
        list: &ListView<'a>,
        z: Apex,
    ) -> Option<
        Result<
            (&'a PolicyEntry, stride_core::model::bhop::BhopControl),
            stride_core::model::ModelError,
        >,
    > {
        let e = self.select(list, z)?;
        Some(
            stride_core::model::bhop::deadbeat(&self.params, z, e.goal(), e.segment_height)
                .map(|u| (e, u)),
        )
    }
}
