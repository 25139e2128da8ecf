//! The update's data parallelism: small inputs stay on the calling thread, and
//! results always come back in item order, so no outcome depends on the threads.

use rayon::prelude::*;

/// Runs `f` on a thread of rayon's pool (this one, if it is one of them): the
/// update's parallel parts then share work with the pool's other threads by
/// stealing, instead of waking them from outside for each part, which on two
/// cores cost more than the parts gained.
pub(super) fn on_pool<T: Send>(f: impl FnOnce() -> T + Send) -> T {
    rayon::scope(|_| f())
}

/// `f` on every item, in item order: on the calling thread below `min` items,
/// else in parallel tasks of at least `min_len` items.
pub(super) fn par_map<I: Sync, T: Send>(
    items: &[I],
    min: usize,
    min_len: usize,
    f: impl Fn(&I) -> T + Sync,
) -> Vec<T> {
    if items.len() < min {
        items.iter().map(&f).collect()
    } else {
        items.par_iter().with_min_len(min_len).map(&f).collect()
    }
}

/// [`par_map`] for work that runs beside the other arm of a `rayon::join`: split
/// up front into tasks of `len` items. Rayon splits a job only a few times unless
/// its parts are stolen, so a job started while the other thread was busy would
/// run whole on its first thread, and the other, done with its arm, find nothing
/// to take.
pub(super) fn par_map_beside<I: Sync, T: Send>(
    items: &[I],
    len: usize,
    f: impl Fn(&I) -> T + Sync,
) -> Vec<T> {
    if items.len() <= len {
        items.iter().map(&f).collect()
    } else {
        items
            .par_iter()
            .with_min_len(len)
            .with_max_len(len)
            .map(&f)
            .collect()
    }
}

/// Below this many items [`flat_map_par`] runs on the calling thread.
const FLAT_MAP_MIN: usize = 16;

/// `f` run on every item (in parallel for many), each pushing its results; the
/// results in item order.
pub(super) fn flat_map_par<I: Sync, T: Send>(
    items: &[I],
    f: impl Fn(&I, &mut Vec<T>) + Sync,
) -> Vec<T> {
    if items.len() < FLAT_MAP_MIN {
        let mut out = Vec::new();
        for x in items {
            f(x, &mut out);
        }
        return out;
    }
    // Folded per task and appended in order: few allocations, item order kept.
    items
        .par_iter()
        .with_min_len(4)
        .fold(Vec::new, |mut out, x| {
            f(x, &mut out);
            out
        })
        .reduce(Vec::new, |mut a, mut b| {
            a.append(&mut b);
            a
        })
}
