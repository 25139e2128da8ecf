//! The robust solve's table ([`super::robust`]): the window's AND–OR graph in
//! compressed rows, read off the cached cells of the window's instances.
//!
//! Reading it is a walk of every instance of the window and of each one's cells:
//! about 80 000 cells on a 100 m course, mostly cache misses. Chunks of the window
//! are read in parallel, beside the job that recomputes stale cells (the job's
//! instances are read from its answer after). The solve does not depend on the
//! order of the instances or of a cell's list.

use super::robust::{OPEN_PENALTY, UNKNOWN_PENALTY};
use rayon::prelude::*;
use slotmap::{Key, SecondaryMap, SlotMap};
use stride_core::policy::{InstantiatedPolicy, PolicyId, SituatedId};
use stride_core::prepares::PreparesGraph;
use stride_core::robust::Cells;

/// Window policies per parallel chunk of the walk: enough to outweigh a task.
const CHUNK: usize = 48;

/// The window's AND–OR graph: cell `t`'s instances are the chain from `head[t]`
/// through `links` ([`cell_instances`]), indices into `insts` (instance, cells
/// left), whose owners are `owner` (local numbers); `outside` lists the window's
/// instances left out of the graph (no cells, or one outside the window), with
/// their owners.
pub(super) struct CellRows {
    pub(super) insts: Vec<(PolicyId, u32)>,
    pub(super) owner: Vec<u32>,
    /// What each instance's box adds for its parts in no domain ([`open_penalty`]).
    pub(super) penalty: Vec<f64>,
    /// Each cell's first link (`NONE`: no instance).
    pub(super) head: Vec<u32>,
    /// `(instance, next link)`.
    pub(super) links: Vec<(u32, u32)>,
    pub(super) outside: Vec<(PolicyId, u32)>,
    /// The window's instances without cells (goal policies), which keep their
    /// `R`, with their owners: with `insts` and `outside`, every instance of the
    /// window, so that each policy's first instance is read off the rows.
    pub(super) kept: Vec<(PolicyId, u32)>,
}

/// What an instance of cells `c` adds to `R` for the parts of its δ-box in no
/// domain (module docs): the open penalty, in proportion to the share of its
/// parts in no domain (the static robust order's coverage share), so that a box
/// mostly over a hole is not worth a stride less than one that only grazes an
/// edge; in full when the stride itself does not clear an edge under δ.
fn open_penalty(c: &Cells) -> f64 {
    let open = if c.closed() {
        0.0
    } else if c.open_only_at_unknown() {
        UNKNOWN_PENALTY
    } else {
        OPEN_PENALTY
    };
    if c.struck {
        open
    } else {
        open * f64::from(c.missing) / (c.cells.len() as f64 + f64::from(c.missing))
    }
}

/// A set of instances, a bit per slot index: the walk tests every instance of
/// the window against the pending ones (a live id's index is its own).
struct Marks(Vec<u64>);

impl Marks {
    fn of(ids: &[PolicyId]) -> Self {
        let n = ids.iter().map(|&a| slot_index(a) + 1).max().unwrap_or(0);
        let mut bits = vec![0u64; n.div_ceil(64)];
        for &a in ids {
            let i = slot_index(a);
            bits[i / 64] |= 1 << (i % 64);
        }
        Marks(bits)
    }

    fn contains(&self, a: PolicyId) -> bool {
        let i = slot_index(a);
        self.0.get(i / 64).is_some_and(|w| w & (1 << (i % 64)) != 0)
    }
}

/// The index of `a`'s slot in its map.
fn slot_index(a: PolicyId) -> usize {
    (a.data().as_ffi() & 0xffff_ffff) as usize
}

/// One chunk of the window read: its instances numbered from 0 in the chunk,
/// and its edges `(cell, instance)`.
#[derive(Default)]
struct Part {
    insts: Vec<(PolicyId, u32)>,
    owner: Vec<u32>,
    penalty: Vec<f64>,
    outside: Vec<(PolicyId, u32)>,
    kept: Vec<(PolicyId, u32)>,
    edges: Vec<(u32, u32)>,
}

impl Part {
    /// Reads the instances of `members`, the window's policies numbered from
    /// `first`, but those in `pending`, whose cells are being recomputed.
    fn read(
        graph: &PreparesGraph,
        inst_cells: &SecondaryMap<PolicyId, Cells>,
        members: &[SituatedId],
        first: u32,
        (local, pending): (&SecondaryMap<SituatedId, u32>, &Marks),
    ) -> Part {
        let mut p = Part::default();
        for (i, &s) in (first..).zip(members) {
            graph.for_each_instance(s, |a| {
                if !pending.contains(a) {
                    p.take(a, i, inst_cells.get(a), local);
                }
            });
        }
        p
    }

    /// Takes instance `a` of window policy `i`, of cells `c` (none: a goal policy).
    fn take(
        &mut self,
        a: PolicyId,
        i: u32,
        c: Option<&Cells>,
        local: &SecondaryMap<SituatedId, u32>,
    ) {
        // Goal policies have no cells, and keep their 0.
        let Some(c) = c else {
            self.kept.push((a, i));
            return;
        };
        let cells = &c.cells[..];
        let k = self.insts.len() as u32;
        let mark = self.edges.len();
        for &t in cells {
            match local.get(t) {
                Some(&t) => self.edges.push((t, k)),
                None => {
                    // A cell outside the window: the instance is left out.
                    self.edges.truncate(mark);
                    self.outside.push((a, i));
                    return;
                }
            }
        }
        if cells.is_empty() {
            self.outside.push((a, i));
        } else {
            self.insts.push((a, cells.len() as u32));
            self.owner.push(i);
            self.penalty.push(open_penalty(c));
        }
    }
}

/// The window read but for the instances whose cells are being recomputed: read
/// beside that job, and finished with its answer ([`RowsDraft::finish`]).
pub(super) struct RowsDraft {
    parts: Vec<Part>,
    members: usize,
}

impl RowsDraft {
    /// Reads the instances of the window's `members`, numbered in `local`, but
    /// those in `pending` (sorted).
    pub(super) fn read(
        graph: &PreparesGraph,
        inst_cells: &SecondaryMap<PolicyId, Cells>,
        members: &[SituatedId],
        local: &SecondaryMap<SituatedId, u32>,
        pending: &[PolicyId],
    ) -> Self {
        let pending = &Marks::of(pending);
        // One task a chunk: the repair's thread takes some when it is done.
        let parts: Vec<Part> = members
            .par_chunks(CHUNK)
            .with_max_len(1)
            .enumerate()
            .map(|(c, ms)| {
                let first = (c * CHUNK) as u32;
                Part::read(graph, inst_cells, ms, first, (local, pending))
            })
            .collect();
        RowsDraft {
            parts,
            members: members.len(),
        }
    }

    /// The rows, with the `pending` instances of the window (of owners in
    /// `instantiated`) read at their recomputed `cells`. The solve does not
    /// depend on the order of the instances: they come last.
    pub(super) fn finish(
        mut self,
        instantiated: &SlotMap<PolicyId, InstantiatedPolicy>,
        local: &SecondaryMap<SituatedId, u32>,
        (pending, cells): (&[PolicyId], &[Cells]),
    ) -> CellRows {
        let mut p = Part::default();
        for (&a, c) in pending.iter().zip(cells) {
            let owner = instantiated.get(a).and_then(|x| local.get(x.situated));
            if let Some(&i) = owner {
                p.take(a, i, Some(c), local);
            }
        }
        self.parts.push(p);
        CellRows::join(self.parts, self.members)
    }
}

impl CellRows {
    /// The parts in window order, their instances renumbered, and the edges
    /// chained by cell, each cell's list in reverse part order. (One pass whose
    /// random writes all go to the heads, one per window policy; a sort into
    /// compressed rows wrote each edge to a random place.)
    fn join(parts: Vec<Part>, members: usize) -> Self {
        let mut rows = CellRows {
            insts: Vec::new(),
            owner: Vec::new(),
            penalty: Vec::new(),
            head: vec![NONE; members],
            links: Vec::with_capacity(parts.iter().map(|p| p.edges.len()).sum()),
            outside: Vec::new(),
            kept: Vec::new(),
        };
        for mut p in parts {
            let offset = rows.insts.len() as u32;
            for &(t, k) in &p.edges {
                let e = rows.links.len() as u32;
                let head = &mut rows.head[t as usize];
                rows.links.push((offset + k, std::mem::replace(head, e)));
            }
            rows.insts.append(&mut p.insts);
            rows.owner.append(&mut p.owner);
            rows.penalty.append(&mut p.penalty);
            rows.outside.append(&mut p.outside);
            rows.kept.append(&mut p.kept);
        }
        rows
    }
}

/// The end of a cell's chain.
const NONE: u32 = u32::MAX;

/// The instances (indices into [`CellRows::insts`]) of cell `t`, along its
/// chain in `head` and `links`.
pub(super) fn cell_instances<'a>(
    head: &'a [u32],
    links: &'a [(u32, u32)],
    t: u32,
) -> impl Iterator<Item = u32> + 'a {
    let mut e = head[t as usize];
    std::iter::from_fn(move || {
        let &(k, next) = links.get(e as usize)?;
        e = next;
        Some(k)
    })
}
