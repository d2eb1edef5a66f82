//! Where the server's time goes, stage by stage of a frame's way (issue 22: `wheelhouse
//! bench server --profile-stages`).
//!
//! Each stage adds the time its work took, on the thread that did it, to one counter of
//! the process: the fleet step (`physics`), the contacts and the forces of confined water
//! (`contacts`), the frame's copy of every ship's state (`snapshot`), the states' JSON
//! (`serialise`, each made once by whichever sink asks for it first), the Zenoh publication
//! (`zenoh`) and the MCAP recording with its compression (`mcap`). Process-wide counters
//! rather than a handle passed around, because the stages live in modules that otherwise
//! share nothing (the session, the recorder thread, the Zenoh task), and a profile is of
//! the process.
//!
//! What a figure means: the wall time between the stage's start and end. On a thread that
//! does nothing else meanwhile (the tick loop, the recorder thread) that is its CPU time,
//! plus any time the kernel gave its core to another thread. The Zenoh publisher is a task
//! of the runtime: its figure is the time spent inside its polls ([`polled`]), not the
//! time it waited between them at its `await`s (a put that waits for a full queue, up to
//! `[zenoh] wait_before_drop_ms`). Until session 21 it was the wall time from the frame's
//! start to its end, waits included, which read 2.2 µs a ship-tick at 20 000 ships where
//! the runtime's threads used 0.4 in all, and left `other` negative. So on a busy machine
//! every figure is an upper bound. A sink that finds the states' JSON
//! already being made by the other waits for it, and that wait is counted in its own
//! stage. The stages do not add up to the process's CPU: the HTTP and Zenoh runtimes'
//! other work, the subscriber's delivery, presence and the allocator's returns are not in
//! any stage.
//!
//! The cost: two readings of the clock per stage and frame, whoever reads the counters.

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// A stage of a frame's way through the server.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    Physics,
    Contacts,
    Snapshot,
    Serialise,
    Zenoh,
    Mcap,
}

impl Stage {
    pub const ALL: [Stage; 6] = [
        Stage::Physics,
        Stage::Contacts,
        Stage::Snapshot,
        Stage::Serialise,
        Stage::Zenoh,
        Stage::Mcap,
    ];

    /// The stage's name in `bench server`'s output.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Physics => "physics",
            Stage::Contacts => "contacts",
            Stage::Snapshot => "snapshot",
            Stage::Serialise => "serialise",
            Stage::Zenoh => "zenoh",
            Stage::Mcap => "mcap",
        }
    }
}

static BUSY_NS: [AtomicU64; Stage::ALL.len()] = [const { AtomicU64::new(0) }; Stage::ALL.len()];

/// Adds `spent` to `stage`.
pub fn add(stage: Stage, spent: Duration) {
    let ns = u64::try_from(spent.as_nanos()).unwrap_or(u64::MAX);
    BUSY_NS[stage as usize].fetch_add(ns, Ordering::Relaxed);
}

/// Runs `work` as part of `stage`.
pub fn time<R>(stage: Stage, work: impl FnOnce() -> R) -> R {
    let start = Instant::now();
    let result = work();
    add(stage, start.elapsed());
    result
}

/// Awaits `work`, and returns with its output the time spent inside its polls, on
/// whichever threads polled it (like every stage's figure, wall time on the thread, so
/// its CPU unless the kernel took the core meanwhile), without the time it waited to be
/// woken.
pub async fn polled<R>(work: impl std::future::Future<Output = R>) -> (R, Duration) {
    let mut work = std::pin::pin!(work);
    let mut inside = Duration::ZERO;
    let output = std::future::poll_fn(|cx| {
        let start = Instant::now();
        let poll = work.as_mut().poll(cx);
        inside += start.elapsed();
        poll
    })
    .await;
    (output, inside)
}

/// Every stage's time so far, in nanoseconds, in [`Stage::ALL`]'s order.
pub fn busy_ns() -> [u64; Stage::ALL.len()] {
    std::array::from_fn(|k| BUSY_NS[k].load(Ordering::Relaxed))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn a_polled_stage_counts_its_work_and_not_its_waits() {
        // Work inside the poll counts...
        let ((), busy) = polled(async { std::thread::sleep(Duration::from_millis(20)) }).await;
        assert!(busy >= Duration::from_millis(20), "{busy:?}");
        // ...a wait between polls does not (two polls of a few microseconds).
        let start = Instant::now();
        let (out, waiting) = polled(async {
            tokio::time::sleep(Duration::from_millis(300)).await;
            5
        })
        .await;
        assert_eq!(out, 5);
        assert!(start.elapsed() >= Duration::from_millis(300));
        assert!(waiting < Duration::from_millis(150), "{waiting:?}");
    }

    #[test]
    fn a_timed_stage_adds_at_least_its_time_to_its_own_counter_only() {
        let before = busy_ns();
        time(Stage::Snapshot, || {
            std::thread::sleep(Duration::from_millis(5))
        });
        add(Stage::Mcap, Duration::from_nanos(7));
        let after = busy_ns();
        let grew = |s: Stage| after[s as usize] - before[s as usize];
        assert!(
            grew(Stage::Snapshot) >= 5_000_000,
            "{}",
            grew(Stage::Snapshot)
        );
        assert!(grew(Stage::Mcap) >= 7);
        // The names are distinct and in the order of ALL.
        let names: Vec<_> = Stage::ALL.iter().map(|s| s.name()).collect();
        assert_eq!(
            names,
            [
                "physics",
                "contacts",
                "snapshot",
                "serialise",
                "zenoh",
                "mcap"
            ]
        );
    }
}
