//! The deployment: each situated policy's first instance by key, and the ordered
//! list of those the controller reads. Apart from the planner so that re-keying
//! can run beside the robust solve's table ([`super::robust`]), which reads none
//! of it.

use super::chain::{map_all, DeployKey};
use slotmap::{SecondaryMap, SlotMap};
use std::collections::BTreeMap;
use stride_core::policy::{PolicyId, SituatedId, SituatedPolicy};
use stride_core::prepares::PreparesGraph;

/// What choosing a first instance reads: the kept keys, and whose instance is whose.
pub(super) struct Keys<'a> {
    pub graph: &'a PreparesGraph,
    pub situated: &'a SlotMap<SituatedId, SituatedPolicy>,
    pub inst_key: &'a SecondaryMap<PolicyId, DeployKey>,
}

impl Keys<'_> {
    /// The kept key of instance `a`, if its cost is finite (it can be deployed).
    pub fn deployable(&self, a: PolicyId) -> Option<DeployKey> {
        self.inst_key
            .get(a)
            .copied()
            .filter(|k| k.cost().is_finite())
    }

    /// The first instance of `s`: the lowest key of finite cost.
    pub fn first_of(&self, s: SituatedId) -> Option<(DeployKey, PolicyId)> {
        if !self.situated.contains_key(s) {
            return None;
        }
        let mut best: Option<(DeployKey, PolicyId)> = None;
        self.graph.for_each_instance(s, |a| {
            offer_first(&mut best, a, self.inst_key.get(a).copied())
        });
        best
    }
}

/// Makes instance `a` of key `k` the first instance in `best` if it is
/// deployable (`k` of finite cost) and lower than the one there: the order of
/// [`Keys::first_of`], shared with the robust solve's pass over its window.
pub(super) fn offer_first(
    best: &mut Option<(DeployKey, PolicyId)>,
    a: PolicyId,
    k: Option<DeployKey>,
) {
    if let Some(k) = k.filter(|k| k.cost().is_finite()) {
        if best.is_none_or(|b| (k, a) < b) {
            *best = Some((k, a));
        }
    }
}

/// The deployed first instances, in key order.
#[derive(Debug, Default)]
pub(super) struct Deployment {
    first: SecondaryMap<SituatedId, (DeployKey, PolicyId)>,
    list: BTreeMap<DeployKey, PolicyId>,
    /// Situated policies whose instances changed, to re-deploy in full.
    dirty: SecondaryMap<SituatedId, ()>,
}

impl Deployment {
    /// Deployed instances in order.
    pub fn iter(&self) -> impl Iterator<Item = (&DeployKey, PolicyId)> + '_ {
        self.list.iter().map(|(k, &a)| (k, a))
    }

    /// How many situated policies are deployed.
    pub fn len(&self) -> usize {
        self.list.len()
    }

    /// Marks `s` for a full re-deployment after the next repair.
    pub fn mark(&mut self, s: SituatedId) {
        self.dirty.insert(s, ());
    }

    /// Forgets `s` (a removed situated policy).
    pub fn forget(&mut self, s: SituatedId) {
        if let Some((k, _)) = self.first.remove(s) {
            self.list.remove(&k);
        }
        self.dirty.remove(s);
    }

    /// Makes `best` the deployed first instance of `s` (none: `s` is not deployed).
    pub fn set_first(&mut self, s: SituatedId, best: Option<(DeployKey, PolicyId)>) {
        let old = self.first.get(s).copied();
        if old == best {
            return;
        }
        if let Some((k, _)) = old {
            self.list.remove(&k);
        }
        match best {
            Some((k, a)) => {
                self.list.insert(k, a);
                self.first.insert(s, (k, a));
            }
            None => {
                self.first.remove(s);
            }
        }
    }

    /// `changed` pairs each instance with its situated policy (`None`: it left).
    /// Policies whose instances were added, removed or changed safety are
    /// re-deployed in full; for an instance whose cost alone changed, comparing
    /// it with the deployed first instance suffices, unless it was that one and
    /// got worse. The keys depend on the instance costs, fixed from here on.
    ///
    /// The policies of `skip` (the robust solve's window, which re-deploys them
    /// in full afterwards) are left alone, their marks cleared.
    pub fn redeploy_changed(
        &mut self,
        keys: &Keys,
        changed: Vec<(PolicyId, Option<SituatedId>)>,
        skip: Option<&SecondaryMap<SituatedId, u32>>,
    ) {
        let skipped = |s: SituatedId| skip.is_some_and(|m| m.contains_key(s));
        let ks = map_all(&changed, |&(a, s)| {
            let s = s?;
            (!skipped(s)).then(|| (s, keys.deployable(a)))
        });
        for ((a, _), sk) in changed.into_iter().zip(ks) {
            let Some((s, k)) = sk else {
                continue;
            };
            if self.dirty.contains_key(s) {
                continue;
            }
            match (self.first.get(s).copied(), k) {
                (Some((fk, b)), Some(k)) if b == a && k <= fk => self.set_first(s, Some((k, a))),
                (Some((_, b)), _) if b == a => {
                    self.dirty.insert(s, ());
                }
                (first, Some(k)) if first.is_none_or(|(fk, _)| k < fk) => {
                    self.set_first(s, Some((k, a)))
                }
                _ => {}
            }
        }
        let dirty: Vec<SituatedId> = self.dirty.keys().filter(|&s| !skipped(s)).collect();
        self.dirty.clear();
        let best = map_all(&dirty, |&s| keys.first_of(s));
        for (s, b) in dirty.into_iter().zip(best) {
            if keys.situated.contains_key(s) {
                self.set_first(s, b);
            }
        }
    }
}
