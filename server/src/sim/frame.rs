//! What the tick loop hands out after every tick.
//!
//! After every tick the loop hands one immutable [`TickFrame`] to each [`FrameSink`]
//! (recorder, Zenoh publisher, the HTTP API's latest snapshot, the live Foxglove view);
//! a sink must never block the loop.

use std::sync::Arc;

use client_proto::{HelmRecord, SessionEvent, ShipEvent, ShipState};
use wheelhouse_physics::EnvironmentSpec;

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
}

/// A consumer of tick frames. `offer` must return at once: a sink that cannot keep up
/// returns `false` (the loop counts and logs it) rather than making the loop wait.
pub trait FrameSink: Send {
    fn name(&self) -> &str;
    fn offer(&mut self, frame: Arc<TickFrame>) -> bool;
}
