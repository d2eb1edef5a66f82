//! Criterion benchmarks of a whole session tick (`Session::advance`: actions, the fleet
//! step, the contacts, the frame) for 20 000 ships, on the open sea and on charts: what a
//! chart costs per ship and tick beyond the physics (issue 21's "within 10 % of the
//! physics"). The physics alone is `wheelhouse bench physics`.
//!
//! - open sea: no chart (CPA off in every case, so that only the chart differs);
//! - chart: one 40 m depth area over the fleet (kvlcc2 at h/T 1.9, so every ship sails
//!   its shallow-water model) and 400 small islands between the ships, no banks;
//! - channel: the same with one bank line, so that the bank effect and the ship–ship
//!   interaction's broad phase run for every ship (the bank is out of every ship's reach
//!   and the ships are 1 km apart, out of each other's: the cost of looking);
//! - channel, ships in pairs: the same chart, the ships in 10 000 pairs running abeam
//!   150 m apart (centre to centre), each pair 1.4 km from the next: every ship has one
//!   neighbour in range, integrated with the fine rule (the cost of one interaction).
//!
//! Each measured tick belongs to a session at most [`FRESH_TICKS`] ticks old: a session is
//! rebuilt (outside the timing) when it reaches that age, so every sample sees the same
//! layout. Left to run on, the varied headings of the first three cases carry ships into
//! each other's range and then into collision, and the case measured would change as the
//! iterations go (which the session-12 figures suffered from).
//!
//! One physics thread, 10 Hz, two RK4 steps a tick. Run with
//! `cargo bench -p wheelhouse --bench session`; compare medians, not single figures.

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion};

mod fleets;
mod islands;
use fleets::{session, Layout};

/// The oldest session (in ticks after its first two) a measured tick may come from.
const FRESH_TICKS: u64 = 20;

fn ticks(c: &mut Criterion) {
    for (name, chart, layout) in [
        ("session tick/20k ships, open sea", None, Layout::Grid),
        ("session tick/20k ships, chart", Some(false), Layout::Grid),
        (
            "session tick/20k ships, channel chart",
            Some(true),
            Layout::Grid,
        ),
        (
            "session tick/20k ships, channel chart, ships in pairs",
            Some(true),
            Layout::Pairs,
        ),
    ] {
        let mut s = session(chart, layout);
        let mut age = 0;
        c.bench_function(name, |b| {
            b.iter_custom(|iters| {
                let mut timed = Duration::ZERO;
                for _ in 0..iters {
                    if age == FRESH_TICKS {
                        s = session(chart, layout);
                        age = 0;
                    }
                    let start = Instant::now();
                    let frame = black_box(s.advance(0, false));
                    timed += start.elapsed();
                    // As the tick loop does: the next frame reuses these states.
                    s.recycle(frame.states, frame.names);
                    age += 1;
                }
                timed
            })
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = ticks
}
criterion_main!(benches);
