//! A lock-free histogram of how late each tick started, read while the loop runs.
//!
//! The late-tick counter says how many ticks missed their deadline by a tenth of a period;
//! a benchmark also needs the distribution (p50, p99, max) of every tick's lateness,
//! including the ones on time. The loop records with one relaxed atomic add per tick, so
//! recording never waits on a reader, and a reader takes two snapshots and subtracts them
//! to get the figures of a window of the run (after a warm-up, say).

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

/// Width of each fine bucket: the resolution of the percentiles below [`FINE_LIMIT_NS`].
const FINE_NS: u64 = 50_000;
/// 50 µs buckets up to 100 ms ...
const FINE_BUCKETS: usize = 2_000;
const FINE_LIMIT_NS: u64 = FINE_NS * FINE_BUCKETS as u64;
/// ... then 10 ms buckets up to 10 s; anything later falls in the last bucket.
const COARSE_NS: u64 = 10_000_000;
const COARSE_BUCKETS: usize = 990;
const BUCKETS: usize = FINE_BUCKETS + COARSE_BUCKETS + 1;

#[derive(Debug)]
pub struct LatenessHistogram {
    counts: Box<[AtomicU64]>,
    max_ns: AtomicU64,
}

impl Default for LatenessHistogram {
    fn default() -> Self {
        LatenessHistogram {
            counts: (0..BUCKETS).map(|_| AtomicU64::new(0)).collect(),
            max_ns: AtomicU64::new(0),
        }
    }
}

fn bucket(ns: u64) -> usize {
    if ns < FINE_LIMIT_NS {
        (ns / FINE_NS) as usize
    } else {
        let coarse = ((ns - FINE_LIMIT_NS) / COARSE_NS) as usize;
        FINE_BUCKETS + coarse.min(COARSE_BUCKETS)
    }
}

/// The upper edge of bucket `i`, in ns: a percentile is reported as the edge of the bucket
/// it falls in, so it never understates the lateness.
fn upper_edge_ns(i: usize) -> u64 {
    if i == BUCKETS - 1 {
        // The overflow bucket has no edge: the recorded maximum bounds it.
        u64::MAX
    } else if i < FINE_BUCKETS {
        (i as u64 + 1) * FINE_NS
    } else {
        FINE_LIMIT_NS + (i - FINE_BUCKETS) as u64 * COARSE_NS + COARSE_NS
    }
}

impl LatenessHistogram {
    /// Counts one tick that started `late` after its deadline (zero if on time).
    pub fn record(&self, late: Duration) {
        let ns = u64::try_from(late.as_nanos()).unwrap_or(u64::MAX);
        self.counts[bucket(ns)].fetch_add(1, Ordering::Relaxed);
        self.max_ns.fetch_max(ns, Ordering::Relaxed);
    }

    pub fn snapshot(&self) -> LatenessSnapshot {
        LatenessSnapshot {
            counts: self
                .counts
                .iter()
                .map(|c| c.load(Ordering::Relaxed))
                .collect(),
            max_ns: self.max_ns.load(Ordering::Relaxed),
        }
    }
}

/// The histogram at one moment; [`LatenessSnapshot::since`] gives a window's.
#[derive(Debug, Clone, PartialEq)]
pub struct LatenessSnapshot {
    counts: Vec<u64>,
    /// The largest lateness ever recorded (not per window: see [`LatenessSnapshot::max`]).
    max_ns: u64,
}

impl LatenessSnapshot {
    /// The ticks recorded after `earlier` was taken.
    pub fn since(&self, earlier: &LatenessSnapshot) -> LatenessSnapshot {
        LatenessSnapshot {
            counts: self
                .counts
                .iter()
                .zip(&earlier.counts)
                .map(|(a, b)| a.saturating_sub(*b))
                .collect(),
            max_ns: self.max_ns,
        }
    }

    /// Ticks counted.
    pub fn count(&self) -> u64 {
        self.counts.iter().sum()
    }

    /// The `q`-quantile (0 to 1) of the lateness, to the bucket's upper edge (50 µs up to
    /// 100 ms, 10 ms beyond); zero when nothing was counted.
    pub fn quantile(&self, q: f64) -> Duration {
        let total = self.count();
        if total == 0 {
            return Duration::ZERO;
        }
        let rank = ((q.clamp(0.0, 1.0) * total as f64).ceil() as u64).max(1);
        let mut seen = 0;
        for (i, &c) in self.counts.iter().enumerate() {
            seen += c;
            if seen >= rank {
                return Duration::from_nanos(upper_edge_ns(i).min(self.max_ns.max(1)));
            }
        }
        Duration::from_nanos(self.max_ns)
    }

    /// The largest lateness in the window, to its bucket's upper edge (the exact value
    /// when the window holds the run's largest).
    pub fn max(&self) -> Duration {
        match self.counts.iter().rposition(|&c| c > 0) {
            Some(i) => Duration::from_nanos(upper_edge_ns(i).min(self.max_ns)),
            None => Duration::ZERO,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_of_a_window() {
        let h = LatenessHistogram::default();
        h.record(Duration::from_millis(500));
        let before = h.snapshot();
        for us in 0..100u64 {
            h.record(Duration::from_micros(us * 10)); // 0 .. 990 µs
        }
        h.record(Duration::from_millis(30));
        let w = h.snapshot().since(&before);
        assert_eq!(w.count(), 101);
        // The 51st of 101 values is 500 µs, in the bucket [500, 550) µs.
        assert_eq!(w.quantile(0.5), Duration::from_micros(550));
        assert_eq!(w.quantile(1.0), Duration::from_micros(30_050));
        // The window's max is not the run's (500 ms, before the window).
        assert_eq!(w.max(), Duration::from_micros(30_050));
        assert_eq!(h.snapshot().max(), Duration::from_millis(500));
    }

    #[test]
    fn empty_and_huge() {
        let h = LatenessHistogram::default();
        assert_eq!(h.snapshot().quantile(0.99), Duration::ZERO);
        assert_eq!(h.snapshot().max(), Duration::ZERO);
        h.record(Duration::from_secs(3600));
        assert_eq!(h.snapshot().count(), 1);
        assert_eq!(h.snapshot().quantile(0.5), Duration::from_secs(3600));
        assert_eq!(h.snapshot().max(), Duration::from_secs(3600));
    }
}
