//! What a chart costs a session tick beyond the open sea, as paired differences (issue 21:
//! "the physics bench with a chart present stays within 10 % of today's ns per
//! ship-step").
//!
//! The fourth case, ships in pairs abeam on the channel chart, is the interaction's own
//! cost: every ship has a neighbour in range there.
//!
//! A criterion run measures each case after the other, and on a shared machine the
//! background moves by more than the chart costs (`session.rs`'s open sea has ranged over
//! 26–42 ms in one day). This bench interleaves them instead: each round builds the open
//! sea, the chart and the channel chart of `fleets` afresh and ticks them in turn, five
//! ticks each after one untimed (which brings the session back into the caches), four
//! times, and the difference each round between a chart's median tick and the open sea's
//! is one sample.
//! It prints the median of those differences over the rounds, per ship, and as a share of
//! the physics per ship-tick (two RK4 steps; pass the single-step figure of `wheelhouse
//! bench physics` as `PHYSICS_NS`, default 291 ns, kvlcc2 on this machine in session 11).
//!
//! `cargo bench -p wheelhouse --bench chart_cost` (`ROUNDS`, default 20; `ONLY=channel`, a part
//! of a case's name, for that case and the open sea alone; `CASE="channel chart"`, a
//! case's whole name, for that case alone, whose figures are then over itself: for
//! counting one case's instructions under callgrind, where the paired differences mean
//! nothing and the cases' counts would otherwise add up). A benchmark, not
//! a test: it asserts nothing and says what it measured.

use std::hint::black_box;
use std::time::Instant;

mod fleets;
mod islands;
use fleets::{session, Layout, SHIPS};

/// Ticks measured per session, from its third (every ship stepped).
const TICKS: usize = 20;
/// Ticks measured in a row, after one untimed.
const BLOCK: usize = 5;

fn env_or<T: std::str::FromStr>(name: &str, default: T) -> T {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    // `cargo bench` passes `--bench`; any other argument (a filter) is not for us.
    let rounds: usize = env_or("ROUNDS", 20);
    let physics_ns: f64 = env_or("PHYSICS_NS", 291.0);
    // The last case is not the cost of looking but of the interaction itself: every
    // ship has one neighbour in range (`Layout::Pairs`).
    let cases = [
        ("open sea", None, Layout::Grid),
        ("chart, no banks", Some(false), Layout::Grid),
        ("channel chart", Some(true), Layout::Grid),
        ("channel, pairs", Some(true), Layout::Pairs),
    ];
    // `ONLY=channel` (a part of a case's name) measures that case and the open sea alone,
    // for a profile of one case.
    let only = std::env::var("ONLY").unwrap_or_default();
    // `CASE="open sea"` (a whole name) measures that case alone, for its instruction count.
    let case = std::env::var("CASE").ok();
    let cases: Vec<_> = cases
        .into_iter()
        .enumerate()
        .filter(|(k, (name, _, _))| match &case {
            Some(case) => name == case,
            None => *k == 0 || name.contains(only.as_str()),
        })
        .map(|(_, c)| c)
        .collect();
    assert!(!cases.is_empty(), "CASE names no case");
    let mut ticks: Vec<Vec<f64>> = vec![Vec::new(); cases.len()];
    for _ in 0..rounds {
        let mut sessions: Vec<_> = cases
            .iter()
            .map(|&(_, chart, layout)| session(chart, layout))
            .collect();
        let mut round = vec![Vec::with_capacity(TICKS); cases.len()];
        // In blocks of BLOCK ticks, each case in turn (the first one moving round), so
        // that a change in the background lands on every case alike; each block starts
        // with a tick untimed, which brings the session back into the caches the other
        // cases took (one session's tick alone is what a tick loop runs).
        for b in 0..TICKS / BLOCK {
            for j in 0..cases.len() {
                let k = (b + j) % cases.len();
                let frame = black_box(sessions[k].advance(0, false));
                // As the tick loop does: the next frame is written over this one's
                // states (outside the timing: the loop drops its frames between ticks).
                sessions[k].recycle(frame.states, frame.names);
                for _ in 0..BLOCK {
                    let start = Instant::now();
                    let frame = black_box(sessions[k].advance(0, false));
                    round[k].push(start.elapsed().as_secs_f64() * 1e3);
                    sessions[k].recycle(frame.states, frame.names);
                }
            }
        }
        for (k, r) in round.into_iter().enumerate() {
            ticks[k].push(median(r));
        }
    }
    println!("chart cost, {SHIPS} ships, {rounds} rounds of {TICKS} ticks (median tick per round)");
    for (k, &(name, _, _)) in cases.iter().enumerate() {
        let diffs: Vec<f64> = ticks[k].iter().zip(&ticks[0]).map(|(a, b)| a - b).collect();
        let (lo, hi) = diffs
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &d| {
                (l.min(d), h.max(d))
            });
        let d = median(diffs);
        let per_ship_ns = d * 1e6 / SHIPS as f64;
        println!(
            "{name:>16}: tick {:6.2} ms; over the open sea {d:+.2} ms (rounds {lo:+.2} to {hi:+.2}), \
             {per_ship_ns:+.0} ns a ship, {:+.1} % of the physics ({:.0} ns a ship-tick)",
            median(ticks[k].clone()),
            100.0 * per_ship_ns / (2.0 * physics_ns),
            2.0 * physics_ns
        );
    }
}
