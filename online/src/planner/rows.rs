//! The robust solve's table ([`super::robust`]): the window's AND–OR graph in
//! compressed rows, read off the cached cells of the window's instances.
//!
//! Reading it is a walk of every instance of the window and of each one's cells:
//! about 80 000 cells on a 100 m course, mostly cache misses. Chunks of the window
//! are read in parallel and joined in window order, so the table is the one a
//! single walk gives.

use super::robust::{OPEN_PENALTY, UNKNOWN_PENALTY};
use rayon::prelude::*;
use slotmap::SecondaryMap;
use stride_core::policy::{PolicyId, SituatedId};
use stride_core::prepares::PreparesGraph;
use stride_core::robust::Cells;

/// Window policies per parallel chunk of the walk: enough to outweigh a task.
const CHUNK: usize = 48;

/// The window's AND–OR graph in compressed rows: cell `t`'s instances are
/// `by_cell[start[t]..start[t + 1]]`, indices into `insts` (instance, cells left),
/// whose owners are `owner` (local numbers); `outside` lists the window's
/// instances left out of the graph (no cells, or one outside the window), with
/// their owners.
pub(super) struct CellRows {
    pub(super) insts: Vec<(PolicyId, u32)>,
    pub(super) owner: Vec<u32>,
    /// What each instance's box adds for its parts in no domain ([`open_penalty`]).
    pub(super) penalty: Vec<f64>,
    pub(super) start: Vec<u32>,
    pub(super) by_cell: Vec<u32>,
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
    /// `first`.
    fn read(
        graph: &PreparesGraph,
        inst_cells: &SecondaryMap<PolicyId, Cells>,
        members: &[SituatedId],
        first: u32,
        local: &SecondaryMap<SituatedId, u32>,
    ) -> Part {
        let mut p = Part::default();
        for (i, &s) in (first..).zip(members) {
            graph.for_each_instance(s, |a| {
                // Goal policies have no cells, and keep their 0.
                let Some(c) = inst_cells.get(a) else {
                    p.kept.push((a, i));
                    return;
                };
                let cells = &c.cells[..];
                let k = p.insts.len() as u32;
                let mark = p.edges.len();
                for &t in cells {
                    match local.get(t) {
                        Some(&t) => p.edges.push((t, k)),
                        None => {
                            // A cell outside the window: the instance is left out.
                            p.edges.truncate(mark);
                            p.outside.push((a, i));
                            return;
                        }
                    }
                }
                if cells.is_empty() {
                    p.outside.push((a, i));
                } else {
                    p.insts.push((a, cells.len() as u32));
                    p.owner.push(i);
                    p.penalty.push(open_penalty(c));
                }
            });
        }
        p
    }
}

impl CellRows {
    /// The rows of the window's `members`, numbered in `local`: the instances
    /// whose cells all lie in the window, each with its count of cells, and for
    /// each cell (by local number) the instances it has.
    pub(super) fn build(
        graph: &PreparesGraph,
        inst_cells: &SecondaryMap<PolicyId, Cells>,
        members: &[SituatedId],
        local: &SecondaryMap<SituatedId, u32>,
    ) -> Self {
        let parts: Vec<Part> = members
            .par_chunks(CHUNK)
            .enumerate()
            .map(|(c, ms)| Part::read(graph, inst_cells, ms, (c * CHUNK) as u32, local))
            .collect();
        Self::join(parts, members.len())
    }

    /// The parts in window order, their instances renumbered, and the edges
    /// sorted into rows by cell (a counting sort: within a row, in part order).
    fn join(parts: Vec<Part>, members: usize) -> Self {
        let mut start = vec![0u32; members + 1];
        for p in &parts {
            for &(t, _) in &p.edges {
                start[t as usize + 1] += 1;
            }
        }
        for t in 0..members {
            start[t + 1] += start[t];
        }
        let mut fill = start.clone();
        let mut by_cell = vec![0u32; start[members] as usize];
        let mut rows = CellRows {
            insts: Vec::new(),
            owner: Vec::new(),
            penalty: Vec::new(),
            start: Vec::new(),
            by_cell: Vec::new(),
            outside: Vec::new(),
            kept: Vec::new(),
        };
        for mut p in parts {
            let offset = rows.insts.len() as u32;
            for &(t, k) in &p.edges {
                by_cell[fill[t as usize] as usize] = offset + k;
                fill[t as usize] += 1;
            }
            rows.insts.append(&mut p.insts);
            rows.owner.append(&mut p.owner);
            rows.penalty.append(&mut p.penalty);
            rows.outside.append(&mut p.outside);
            rows.kept.append(&mut p.kept);
        }
        rows.start = start;
        rows.by_cell = by_cell;
        rows
    }
}
