//! The subroutines of Fig. 7 that build the policies and the prepares graph
//! (`findGoalPolicies`, `instantiatePolicies`, `buildPreparesGraph`), and the
//! situating (8) before them. [`super::Plan::build`] runs them in order, then
//! the deployment (`pickbest`, [`crate::deploy`]).

use super::{BroadPhase, PlanConfig, PlanStats};
use crate::collision::TerrainGeometry;
use crate::goal_set::goal_in_box;
use crate::index::BoxIndex;
use crate::instantiate::{choose_goal_with, ChoiceTable, ChoiceWork};
use crate::model::Apex;
use crate::policy::{InstantiatedPolicy, PolicyId, SituatedId, SituatedPolicy};
use crate::prepares::PreparesGraph;
use crate::region::TemplateRegions;
use crate::safety::safety;
use crate::terrain::{Segment, Terrain};
use slotmap::SlotMap;

/// What every step reads.
pub(super) struct Context<'a> {
    pub config: &'a PlanConfig,
    pub regions: &'a [TemplateRegions],
    pub terrain: &'a Terrain,
    /// The terrain's solid geometry, with collision pruning.
    pub geometry: Option<&'a TerrainGeometry>,
}

/// What the steps build: `P_S`, `P_I` and the graph, with an index over the domains.
pub(super) struct Policies {
    pub situated: SlotMap<SituatedId, SituatedPolicy>,
    pub instantiated: SlotMap<PolicyId, InstantiatedPolicy>,
    pub graph: PreparesGraph,
    domains: BoxIndex<SituatedId>,
}

impl Context<'_> {
    /// `P_S` (8): every template situated on every segment (its `d_e` capped as
    /// configured), each a node of the graph, with an index over their domains.
    pub fn situate_policies(&self, segments: &[Segment]) -> Policies {
        let mut p = Policies {
            situated: SlotMap::with_key(),
            instantiated: SlotMap::with_key(),
            graph: PreparesGraph::new(),
            domains: BoxIndex::default(),
        };
        for seg in segments {
            let seg = self.config.capped(*seg);
            for r in self.regions {
                let s = SituatedPolicy::new(r, seg);
                let id = p.situated.insert(s);
                p.domains.insert(id, s.domain_box);
                p.graph.add_situated(id);
            }
        }
        p
    }

    /// `findGoalPolicies` of Fig. 7: situated policies whose goal region meets the
    /// success box around `Z_g` and whose ascent to their goal clears the terrain,
    /// each instantiated with the box's feasible point nearest `Z_g` as its goal.
    pub fn find_goal_policies(
        &self,
        p: &mut Policies,
        goal: Apex,
        stats: &mut PlanStats,
    ) -> Vec<PolicyId> {
        let c = self.config;
        let ground = self.geometry.map(|_| self.terrain);
        let mut goal_policies = Vec::new();
        for (sid, s) in &p.situated {
            let r = &self.regions[s.template];
            let Some(g) = goal_in_box(s, r, &c.policy.params, ground, goal, c.goal_tolerance)
            else {
                if ground.is_some() && s.goal_contains(r, goal) {
                    stats.pruned.goal_policies += 1;
                }
                continue;
            };
            let id = p.instantiated.insert(InstantiatedPolicy {
                situated: sid,
                goal: g,
                target: None,
                goal_margin: 0.0,
                safety: safety(&c.weights, s.segment.edge_distance, 0.0),
            });
            goal_policies.push(id);
        }
        goal_policies
    }

    /// `instantiatePolicies` of Fig. 7 with (31): one instance per pair `i ⪰_c j`
    /// (Def. 1), its goal chosen by [`choose_goal_with`]; pairs whose best goal lies
    /// closer than [`PlanConfig::min_goal_margin`] to `j`'s domain boundary are
    /// dropped.
    pub fn instantiate_policies(&self, p: &mut Policies, stats: &mut PlanStats) {
        let mut table = ChoiceTable::new();
        let ids: Vec<SituatedId> = p.situated.keys().collect();
        let mut candidates = 0;
        for &i in &ids {
            let cands = self.pair_candidates(p, i, &ids);
            stats.comparisons_max = stats.comparisons_max.max(cands.len());
            stats.comparisons_mean += cands.len() as f64;
            for j in cands {
                candidates += self.instantiate_pair(p, &mut table, i, j, stats);
            }
        }
        stats.comparisons_mean /= ids.len().max(1) as f64;
        stats.candidates_scored = candidates;
    }

    /// The situated policies whose domains the goal box of `i` may meet.
    fn pair_candidates(&self, p: &Policies, i: SituatedId, ids: &[SituatedId]) -> Vec<SituatedId> {
        let mut cands = Vec::new();
        match self.config.broad_phase {
            BroadPhase::Indexed => p
                .domains
                .for_each_intersecting(&p.situated[i].goal_box, |j, _| cands.push(j)),
            BroadPhase::AllPairs => cands.extend(ids.iter().copied()),
        }
        cands
    }

    /// The instance of pair `(i, j)`, if it has a goal of enough margin; returns
    /// the candidate goals scored.
    fn instantiate_pair(
        &self,
        p: &mut Policies,
        table: &mut ChoiceTable,
        i: SituatedId,
        j: SituatedId,
        stats: &mut PlanStats,
    ) -> usize {
        let (si, sj) = (p.situated[i], p.situated[j]);
        let (ri, rj) = (&self.regions[si.template], &self.regions[sj.template]);
        let mut wk = ChoiceWork::default();
        let shape = table.entry(ri, &si, rj, &sj);
        let choice = choose_goal_with(
            &shape,
            ri,
            &si,
            rj,
            &sj,
            self.terrain,
            self.geometry,
            &mut wk,
        );
        stats.pruned.pairs += usize::from(wk.pruned);
        stats.blocked_choices += usize::from(wk.blocked);
        if let Some(c) = choice.filter(|c| c.margin >= self.config.min_goal_margin) {
            p.instantiated.insert(InstantiatedPolicy {
                situated: i,
                goal: c.goal,
                target: Some(j),
                goal_margin: c.margin,
                safety: safety(&self.config.weights, si.segment.edge_distance, c.margin),
            });
        }
        wk.candidates
    }

    /// `buildPreparesGraph` of Fig. 7 (Def. 2): `a → s` for every instance `a`
    /// whose goal lies in the domain of `s` (and, with collision pruning, whose
    /// fall from that goal reaches `s`'s segment first), `s → b` for every
    /// instance `b` of `s`. Goal policies prepare nothing: their goal ends the run.
    pub fn build_prepares_graph(&self, p: &mut Policies, stats: &mut PlanStats) {
        for (a, inst) in &p.instantiated {
            p.graph.add_instantiated(a, inst.situated);
        }
        let ids: Vec<SituatedId> = p.situated.keys().collect();
        let mut pruned = 0;
        for (a, inst) in &p.instantiated {
            if inst.target.is_none() {
                continue;
            }
            let mut add = |s: SituatedId| {
                let sp = &p.situated[s];
                if !self.regions[sp.template].domain_contains(sp.to_local(inst.goal)) {
                    return;
                }
                if self.geometry.is_none()
                    || sp.descent_is_clear(&self.config.policy.params, self.terrain, inst.goal)
                {
                    p.graph.add_prepares(a, s);
                } else {
                    pruned += 1;
                }
            };
            match self.config.broad_phase {
                BroadPhase::Indexed => p.domains.for_each_containing(inst.goal, |s, _| add(s)),
                BroadPhase::AllPairs => ids.iter().for_each(|&s| add(s)),
            }
        }
        stats.pruned.prepares = pruned;
        stats.edges = p.graph.prepares_pairs();
        stats.stored_edges = p.graph.edge_count();
    }
}
