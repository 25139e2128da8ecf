//! The update's data parallelism: small inputs stay on the calling thread, and
//! results always come back in item order, so no outcome depends on the threads.

use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Mutex, MutexGuard};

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

/// Produces items `0..n` on every thread of the pool, each claimed in order by
/// whichever thread is free, and consumes them in order on the calling thread,
/// which produces too whenever its next item is not ready: a pipeline whose
/// serial consumer waits on no join and no wake-up, only (briefly) on an item
/// being produced. The outcome does not depend on the threads. A producer
/// panic is raised here, after the items before it are consumed.
pub(super) fn pipeline<T: Send>(
    n: usize,
    produce: impl Fn(usize) -> T + Sync,
    mut consume: impl FnMut(usize, T) + Send,
) {
    let slots: Vec<Mutex<Option<T>>> = (0..n).map(|_| Mutex::new(None)).collect();
    let next = AtomicUsize::new(0);
    // Set if a producer panicked: its item is never stored (the panic is
    // raised when the scope ends), so the consumer makes it itself.
    let lost = AtomicBool::new(false);
    let claim = || {
        // (Loaded first: a waiting consumer calls this in a loop.)
        if next.load(Ordering::Relaxed) >= n {
            return false;
        }
        let k = next.fetch_add(1, Ordering::Relaxed);
        if k >= n {
            return false;
        }
        let guard = LostOnUnwind(&lost);
        let v = produce(k);
        *lock(&slots[k]) = Some(v);
        std::mem::forget(guard);
        true
    };
    rayon::scope(|s| {
        for _ in 1..rayon::current_num_threads() {
            s.spawn(|_| while claim() {});
        }
        for (k, slot) in slots.iter().enumerate() {
            let v = loop {
                if let Some(v) = lock(slot).take() {
                    break v;
                }
                if !claim() {
                    if lost.load(Ordering::Relaxed) {
                        break produce(k);
                    }
                    std::hint::spin_loop();
                }
            };
            consume(k, v);
        }
    });
}

/// The slot, whether or not a panicking thread held it (it stores whole items).
fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// Sets its flag when dropped, which [`pipeline`] lets happen only on unwinding.
struct LostOnUnwind<'a>(&'a AtomicBool);

impl Drop for LostOnUnwind<'_> {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Relaxed);
    }
}

#[cfg(test)]
mod tests {
    use super::pipeline;

    fn on(threads: usize, f: impl FnOnce() + Send) {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        pool.install(f);
    }

    #[test]
    fn pipeline_consumes_every_item_once_in_order_on_any_pool() {
        for threads in [1, 2, 4] {
            for n in [0, 1, 2, 37] {
                let mut seen = Vec::new();
                on(threads, || {
                    pipeline(n, |k| (k, k * k), |k, v| seen.push((k, v)));
                });
                let want: Vec<_> = (0..n).map(|k| (k, (k, k * k))).collect();
                assert_eq!(seen, want, "{threads} threads, {n} items");
            }
        }
    }

    #[test]
    fn a_producer_panic_is_raised_not_waited_on() {
        for threads in [1, 2, 4] {
            let r = std::panic::catch_unwind(|| {
                on(threads, || {
                    pipeline(8, |k| if k == 3 { panic!("item 3") } else { k }, |_, _| {});
                });
            });
            assert!(r.is_err(), "{threads} threads: the panic was lost");
        }
    }
}
