//! What the tick loop hands out after every tick.
//!
//! After every tick the loop hands one immutable [`TickFrame`] to each [`FrameSink`]
//! (recorder, Zenoh publisher, the HTTP API's latest snapshot, the live Foxglove view);
//! a sink must never block the loop.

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
}

impl TickFrame {
    /// The JSON of `states[i]`, exactly as `serde_json` writes a `ShipState`. The first
    /// call serialises every state of the frame once, for all sinks: the recorder and the
    /// Zenoh publisher each wrote all of them before (at 20 000 ships, 11 MB a tick).
    /// A frame's states must not change once a sink has it (the sinks get it as an `Arc`).
    pub fn state_json(&self, i: usize) -> &[u8] {
        let mut spent = Duration::ZERO;
        let encoded = self.encoded(&mut spent);
        let start = if i == 0 { 0 } else { encoded.ends[i - 1] };
        &encoded.bytes[start..encoded.ends[i]]
    }

    /// Makes the states' JSON if no sink has yet, and returns the time this call spent
    /// making it (zero if it was made already, or by another thread while this one
    /// waited): a sink takes it out of its own stage (`crate::stages`).
    pub fn encode_states(&self) -> Duration {
        let mut spent = Duration::ZERO;
        self.encoded(&mut spent);
        spent
    }

    fn encoded(&self, spent: &mut Duration) -> &Encoded {
        self.states_json.0.get_or_init(|| {
            let start = Instant::now();
            let mut e = Encoded::take();
            for state in &self.states {
                state.write_json(&mut e.bytes);
                e.ends.push(e.bytes.len());
            }
            *spent = start.elapsed();
            stages::add(Stage::Serialise, *spent);
            e
        })
    }
}

/// The states' JSON of one frame, made on first use. A clone starts empty, so that a
/// frame copied and then changed (tests, replay) never carries stale bytes.
#[derive(Default)]
pub struct StatesJson(OnceLock<Encoded>);

#[derive(Default)]
struct Encoded {
    bytes: Vec<u8>,
    /// End of each state's bytes.
    ends: Vec<usize>,
}

/// Buffers of frames gone, for the next frames: a 20 000-ship frame's JSON is 12 MB, and
/// allocating and freeing that every tick (the allocator maps and unmaps it) costs page
/// faults and cross-core TLB flushes that slowed the tick loop.
static SPARE: std::sync::Mutex<Vec<Encoded>> = std::sync::Mutex::new(Vec::new());

/// Spare buffers kept: about the frames the sinks hold at once when they keep up.
const SPARE_BUFFERS: usize = 4;

impl Encoded {
    fn take() -> Encoded {
        let spare = SPARE.lock().ok().and_then(|mut spare| spare.pop());
        let mut e = spare.unwrap_or_default();
        e.bytes.clear();
        e.ends.clear();
        e
    }
}

impl Drop for StatesJson {
    fn drop(&mut self) {
        if let Some(e) = self.0.take() {
            if let Ok(mut spare) = SPARE.lock() {
                if spare.len() < SPARE_BUFFERS {
                    spare.push(e);
                }
            }
        }
    }
}

impl Clone for StatesJson {
    fn clone(&self) -> Self {
        StatesJson::default()
    }
}

impl std::fmt::Debug for StatesJson {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let made = self.0.get().map(|e| e.bytes.len());
        f.debug_struct("StatesJson").field("bytes", &made).finish()
    }
}

/// A consumer of tick frames. `offer` must return at once: a sink that cannot keep up
/// returns `false` (the loop counts and logs it) rather than making the loop wait.
pub trait FrameSink: Send {
    fn name(&self) -> &str;
    fn offer(&mut self, frame: Arc<TickFrame>) -> bool;
}
