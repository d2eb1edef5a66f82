//! What the tick loop hands out after every tick.
//!
//! After every tick the loop hands one immutable [`TickFrame`] to each [`FrameSink`]
//! (recorder, Zenoh publisher, the HTTP API's latest snapshot, the live Foxglove view);
//! a sink must never block the loop.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, OnceLock};
use std::time::{Duration, Instant};

use client_proto::{HelmRecord, SessionEvent, ShipEvent, ShipState};
use wheelhouse_physics::EnvironmentSpec;

use crate::stages::{self, Stage};

/// Everything one tick produced, handed to every sink.
#[derive(Debug, Clone, Default)]
pub struct TickFrame {
    pub tick: u64,
    pub sim_time_s: f64,
    pub wall_time_unix_ms: u64,
    /// Every ship's state after this tick, in a stable order.
    pub states: Vec<ShipState>,
    /// Every order received since the previous frame, accepted or not.
    pub helm: Vec<HelmRecord>,
    pub events: Vec<ShipEvent>,
    /// Instructor and session actions that took effect at this tick.
    pub session_events: Vec<SessionEvent>,
    /// The environment in force during this tick.
    pub environment: Arc<EnvironmentSpec>,
    /// Whether this tick is the first with `environment` (frame 0, and every change).
    pub environment_changed: bool,
    /// Ships removed since the previous frame.
    pub removed: Vec<String>,
    /// Set on the last frame of a run: sinks finish their work and close.
    pub last: bool,
    // --- charted waters (issue 21) ---
    /// The chart in force (`None`: open sea).
    pub chart: Option<Arc<crate::chart::Chart>>,
    /// Whether this tick is the first with `chart` (frame 0 with a chart, and every
    /// upload).
    pub chart_changed: bool,
    /// The latest CPA/TCPA table, and whether this tick finished it (once a second, or
    /// every few seconds for a fleet beyond `contacts::cpa::SLICE` × the tick rate).
    pub cpa: Arc<crate::sim::contacts::Cpa>,
    pub cpa_fresh: bool,
    /// Each state's JSON, made once by the first sink that asks ([`TickFrame::state_json`]).
    pub states_json: StatesJson,
    /// Which ships `states` holds, in which order: frames with the same `Some` hold the
    /// same ids (and models) at the same indices; `None` (a frame not made by a session's
    /// roster, as in replay) promises nothing. A sink that looked something up by a
    /// ship's id keeps it by index while the names stay the same
    /// ([`TickFrame::same_names`]) instead of reading every id again: those reads, a
    /// string a ship from all over the heap, were 3-4 % of the server's CPU at 20 000
    /// ships (perf, docs/performance.md session 21).
    pub names: Option<Names>,
}

/// Which ships a frame's states are of, in which order ([`TickFrame::names`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Names {
    /// The roster that made the frame ([`Names::new_roster`]: unique in the process).
    pub roster: u64,
    /// Its count of ships added and removed when it made the frame.
    pub generation: u64,
}

impl Names {
    /// A number for a new roster, unique in the process.
    pub fn new_roster() -> u64 {
        static NEXT: AtomicU64 = AtomicU64::new(0);
        NEXT.fetch_add(1, Ordering::Relaxed)
    }
}

impl TickFrame {
    /// Whether this frame's states are of the same ships, in the same order, as a frame
    /// whose [`TickFrame::names`] were `seen` (false where either is not known).
    pub fn same_names(&self, seen: Option<Names>) -> bool {
        self.names.is_some() && self.names == seen
    }

    /// The JSON of `states[i]`, exactly as `serde_json` writes a `ShipState`, made once
    /// for all sinks by the first that asks, and only for the states some sink asks for:
    /// the ships with keys and channels of their own, and the fleet's only while a JSON
    /// client subscribes to it (the recording's fleet channel is protobuf). Making every
    /// state's JSON on the first call cost 0.6 µs a ship-tick at 20 000 ships for the
    /// 1 000 that needed it (docs/performance.md, session 16).
    /// A frame's states must not change once a sink has it (the sinks get it as an `Arc`).
    pub fn state_json(&self, i: usize) -> &[u8] {
        let cells = self
            .states_json
            .cells
            .get_or_init(|| (0..self.states.len()).map(|_| OnceLock::new()).collect());
        cells[i].get_or_init(|| {
            let start = Instant::now();
            let mut bytes = Vec::with_capacity(640);
            self.states[i].write_json(&mut bytes);
            let spent = start.elapsed();
            stages::add(Stage::Serialise, spent);
            self.states_json
                .spent_ns
                .fetch_add(spent.as_nanos() as u64, Ordering::Relaxed);
            bytes.into_boxed_slice()
        })
    }

    /// The time spent so far making this frame's JSON, by every sink: a sink takes what
    /// it spent out of its own stage (`crate::stages`).
    pub fn serialise_spent(&self) -> Duration {
        Duration::from_nanos(self.states_json.spent_ns.load(Ordering::Relaxed))
    }
}

/// One state's JSON, made on first use.
type StateJson = OnceLock<Box<[u8]>>;

/// The states' JSON of one frame, each made on first use. A clone starts empty, so that
/// a frame copied and then changed (tests, replay) never carries stale bytes.
#[derive(Default)]
pub struct StatesJson {
    /// A cell per state, made when a state's JSON is first asked for.
    cells: OnceLock<Box<[StateJson]>>,
    /// Nanoseconds spent making them.
    spent_ns: AtomicU64,
}

impl Clone for StatesJson {
    fn clone(&self) -> Self {
        StatesJson::default()
    }
}

impl std::fmt::Debug for StatesJson {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let made = self
            .cells
            .get()
            .map(|cells| cells.iter().filter(|c| c.get().is_some()).count());
        f.debug_struct("StatesJson").field("made", &made).finish()
    }
}

/// A consumer of tick frames. `offer` must return at once: a sink that cannot keep up
/// returns `false` (the loop counts and logs it) rather than making the loop wait.
pub trait FrameSink: Send {
    fn name(&self) -> &str;
    fn offer(&mut self, frame: Arc<TickFrame>) -> bool;
}
