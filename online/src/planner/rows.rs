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

/// At most this many chunks (a wide window has longer ones): the solve reads a
/// row of each.
const MAX_PARTS: usize = 16;

/// The window's AND–OR graph: cell `t`'s instances are those of its row in each
/// part ([`cell_instances`]), indices into `insts` (instance, cells left), whose
/// owners are `owner` (local numbers); `outside` lists the window's instances
/// left out of the graph (no cells, or one outside the window), with their
/// owners.
pub(super) struct CellRows {
    pub(super) insts: Vec<(PolicyId, u32)>,
    pub(super) owner: Vec<u32>,
    /// What each instance's box adds for its parts in no domain ([`open_penalty`]).
    pub(super) penalty: Vec<f64>,
    /// The edges of each part read, in compressed rows by cell.
    pub(super) parts: Vec<PartRows>,
    pub(super) outside: Vec<(PolicyId, u32)>,
    /// The window's instances without cells (goal policies), which keep their
    /// `R`, with their owners: with `insts` and `outside`, every instance of the
    /// window, so that each policy's first instance is read off the rows.
    pub(super) kept: Vec<(PolicyId, u32)>,
}

/// One part's edges in compressed rows: cell `t`'s instances are
/// `by_cell[start[t]..start[t + 1]]`, numbered in the part, whose first is
/// `offset` in [`CellRows::insts`]. Sorted in the part's own task; a solve reads
/// a row of each of at most [`MAX_PARTS`] + 1 parts for each cell it settles.
pub(super) struct PartRows {
    offset: u32,
    start: Vec<u32>,
    by_cell: Vec<u32>,
}

impl PartRows {
    /// `edges` `(cell, instance)` sorted into rows over `members` cells (a
    /// counting sort).
    fn of(edges: &[(u32, u32)], members: usize) -> Self {
        let mut start = vec![0u32; members + 1];
        for &(t, _) in edges {
            start[t as usize + 1] += 1;
        }
        for t in 0..members {
            start[t + 1] += start[t];
        }
        let mut fill = start.clone();
        let mut by_cell = vec![0u32; edges.len()];
        for &(t, k) in edges {
            by_cell[fill[t as usize] as usize] = k;
            fill[t as usize] += 1;
        }
        PartRows {
            offset: 0,
            start,
            by_cell,
        }
    }
}

/// The instances (indices into [`CellRows::insts`]) of cell `t`.
pub(super) fn cell_instances(parts: &[PartRows], t: u32) -> impl Iterator<Item = u32> + '_ {
    let t = t as usize;
    parts.iter().flat_map(move |p| {
        let row = p.start[t] as usize..p.start[t + 1] as usize;
        p.by_cell[row].iter().map(move |&k| p.offset + k)
    })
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

/// Per window policy, the instances and edges of the last table: a part's
/// vectors are sized by it, as growing them was about 2 % of an update's work.
#[derive(Debug, Default, Clone, Copy)]
pub(super) struct RowsSize {
    insts: f64,
    edges: f64,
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
    /// An empty part for `members` policies of a window of `size`.
    fn for_members(members: usize, size: RowsSize) -> Self {
        // A little over the last table's average: one growth at most, rarely.
        let n = |per: f64| (per * 1.1 * members as f64).ceil() as usize;
        Part {
            insts: Vec::with_capacity(n(size.insts)),
            owner: Vec::with_capacity(n(size.insts)),
            penalty: Vec::with_capacity(n(size.insts)),
            edges: Vec::with_capacity(n(size.edges)),
            ..Part::default()
        }
    }

    /// Reads the instances of `members`, the window's policies numbered from
    /// `first`, but those in `pending`, whose cells are being recomputed, and
    /// sorts its edges into rows over the window's `n` policies.
    fn read(
        graph: &PreparesGraph,
        inst_cells: &SecondaryMap<PolicyId, Cells>,
        members: &[SituatedId],
        first: u32,
        (local, pending, n): (&SecondaryMap<SituatedId, u32>, &Marks, usize),
        size: RowsSize,
    ) -> (Part, PartRows) {
        let mut p = Part::for_members(members.len(), size);
        for (i, &s) in (first..).zip(members) {
            graph.for_each_instance(s, |a| {
                if !pending.contains(a) {
                    p.take(a, i, inst_cells.get(a), local);
                }
            });
        }
        let rows = p.sort(n);
        (p, rows)
    }

    /// The edges, taken, sorted into rows over the window's `n` policies.
    fn sort(&mut self, n: usize) -> PartRows {
        PartRows::of(&std::mem::take(&mut self.edges), n)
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
    parts: Vec<(Part, PartRows)>,
    members: usize,
}

impl RowsDraft {
    /// Reads the instances of the window's `members`, numbered in `local`, but
    /// those in `pending`, into parts sized as `size` says (the last table's).
    pub(super) fn read(
        graph: &PreparesGraph,
        inst_cells: &SecondaryMap<PolicyId, Cells>,
        (members, local): (&[SituatedId], &SecondaryMap<SituatedId, u32>),
        pending: &[PolicyId],
        size: RowsSize,
    ) -> Self {
        let pending = &Marks::of(pending);
        let (n, chunk) = (members.len(), CHUNK.max(members.len().div_ceil(MAX_PARTS)));
        // One task a chunk: the repair's thread takes some when it is done.
        let parts: Vec<(Part, PartRows)> = members
            .par_chunks(chunk)
            .with_max_len(1)
            .enumerate()
            .map(|(c, ms)| {
                let first = (c * chunk) as u32;
                Part::read(graph, inst_cells, ms, first, (local, pending, n), size)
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
        let rows = p.sort(self.members);
        self.parts.push((p, rows));
        CellRows::join(self.parts)
    }
}

impl CellRows {
    /// The parts in window order, their instances renumbered.
    fn join(parts: Vec<(Part, PartRows)>) -> Self {
        let total = |f: fn(&Part) -> usize| parts.iter().map(|(p, _)| f(p)).sum::<usize>();
        let insts = total(|p| p.insts.len());
        let mut rows = CellRows {
            insts: Vec::with_capacity(insts),
            owner: Vec::with_capacity(insts),
            penalty: Vec::with_capacity(insts),
            parts: Vec::with_capacity(parts.len()),
            outside: Vec::with_capacity(total(|p| p.outside.len())),
            kept: Vec::with_capacity(total(|p| p.kept.len())),
        };
        for (mut p, mut r) in parts {
            r.offset = rows.insts.len() as u32;
            rows.parts.push(r);
            rows.insts.append(&mut p.insts);
            rows.owner.append(&mut p.owner);
            rows.penalty.append(&mut p.penalty);
            rows.outside.append(&mut p.outside);
            rows.kept.append(&mut p.kept);
        }
        rows
    }

    /// Per policy of a window of `members`, this table's instances and edges.
    pub(super) fn size(&self, members: usize) -> RowsSize {
        let per = |x: usize| x as f64 / members.max(1) as f64;
        let edges = self.parts.iter().map(|p| p.by_cell.len()).sum();
        RowsSize {
            insts: per(self.insts.len() + self.outside.len() + self.kept.len()),
            edges: per(edges),
        }
    }
}
