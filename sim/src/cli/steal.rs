//! How much of the machine's CPU time went to other guests during a measurement
//! (the hypervisor's *steal*, Linux `/proc/stat`): on a shared virtual machine
//! the same build's timings move with it, so a timing is reported beside it.

/// The machine's CPU time counters, clock ticks over all CPUs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CpuTicks {
    /// Every state but the guests' own (user … steal), which the kernel also
    /// counts as user time.
    total: u64,
    steal: u64,
}

impl CpuTicks {
    /// The counters now; `None` where `/proc/stat` is not there or not readable.
    pub fn now() -> Option<CpuTicks> {
        parse(&std::fs::read_to_string("/proc/stat").ok()?)
    }

    /// The share of the CPU time from `self` to now that was stolen, in [0, 1];
    /// `None` without counters or when no tick passed.
    pub fn steal_share_since(self) -> Option<f64> {
        share(self, CpuTicks::now()?)
    }
}

/// The counters of the aggregate `cpu` line of a `/proc/stat` text: user, nice,
/// system, idle, iowait, irq, softirq and steal, summed, and steal.
fn parse(stat: &str) -> Option<CpuTicks> {
    let line = stat.lines().find(|l| l.starts_with("cpu "))?;
    let ticks: Vec<u64> = line
        .split_whitespace()
        .skip(1)
        .take(8)
        .map(|x| x.parse().ok())
        .collect::<Option<_>>()?;
    (ticks.len() == 8).then(|| CpuTicks {
        total: ticks.iter().sum(),
        steal: ticks[7],
    })
}

/// The stolen share of the ticks from `a` to `b`.
fn share(a: CpuTicks, b: CpuTicks) -> Option<f64> {
    let total = b.total.checked_sub(a.total)?;
    let steal = b.steal.checked_sub(a.steal)?;
    (total > 0).then(|| steal as f64 / total as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    const STAT: &str = "cpu  3681166 26768 388038 1832598 7434 0 2579 109087 0 0\n\
                        cpu0 1 2 3 4 5 6 7 8 0 0\nintr 1 2 3\n";

    #[test]
    fn the_aggregate_line_is_read_and_guest_time_left_out() {
        let t = parse(STAT).unwrap();
        assert_eq!(t.steal, 109_087);
        assert_eq!(
            t.total,
            3_681_166 + 26_768 + 388_038 + 1_832_598 + 7_434 + 2_579 + 109_087
        );
    }

    #[test]
    fn the_share_is_of_the_ticks_between_two_readings() {
        let a = CpuTicks {
            total: 1000,
            steal: 10,
        };
        let b = CpuTicks {
            total: 1400,
            steal: 110,
        };
        assert_eq!(share(a, b), Some(0.25));
        assert_eq!(share(a, a), None, "no tick passed");
        assert_eq!(share(b, a), None, "counters went back");
    }

    #[test]
    fn a_text_without_the_line_or_with_short_counters_is_refused() {
        assert_eq!(parse("intr 1 2 3\n"), None);
        assert_eq!(parse("cpu  1 2 3\n"), None);
        assert_eq!(parse("cpu  1 2 3 x 5 6 7 8\n"), None);
    }
}
