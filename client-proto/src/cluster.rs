//! The messages the processes of one session exchange over Zenoh to keep one clock.
//!
//! A session spread over several `wheelhouse` processes ticks on one grid: tick `n` is
//! due at the same wall-clock instant and ends at the same sim time in every process.
//! A process that starts while others run asks for a [`GridAnchor`] on
//! `{prefix}/session/clock` and starts on that grid; an instructor's pause, resume or
//! time-scale change is announced as a [`ScheduledClockChange`] that every process applies at the
//! same future tick. Each process reports how it keeps up in a [`ProcessStatus`].

use serde::{Deserialize, Serialize};

use crate::SimUpdate;

/// One process's clock, as the answer to a get on `{prefix}/session/clock`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct GridAnchor {
    /// The process that answered.
    pub process: String,
    /// A tick of the grid (the latest the process produced)...
    pub tick: u64,
    /// ...the integrator steps done by the end of it (sim time = `steps_done × dt_s`)...
    pub steps_done: u64,
    /// ...and the wall-clock instant it was due, ns since the Unix epoch.
    pub due_unix_ns: u64,
    pub paused: bool,
    /// The configured tick rate and the time scale in force, which with `dt_s` give the
    /// steps per tick and the period.
    pub tick_hz: f64,
    pub time_scale: f64,
    pub steps_per_tick: u32,
    pub dt_s: f64,
}

/// An instructor's clock change, put on `{prefix}/session/clock` by the process that
/// took it and applied by every process at `at_tick`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct ScheduledClockChange {
    /// The process the instructor asked.
    pub process: String,
    pub author: String,
    /// The first tick the change is in force for (a pause: the first tick not run).
    pub at_tick: u64,
    pub update: SimUpdate,
    /// For a resume: the wall-clock instant tick `at_tick` is due, ns since the Unix
    /// epoch, so that every process restarts together.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resume_at_unix_ns: Option<u64>,
}

/// Put on `{prefix}/processes/{process}/status` about once a second.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct ProcessStatus {
    pub process: String,
    /// The latest tick produced, and its sim time.
    pub tick: u64,
    pub sim_time_s: f64,
    pub paused: bool,
    /// How many ticks the process is behind the session's grid (0 when on time).
    pub behind_ticks: u64,
    /// Ticks that started late since the process started.
    pub late_ticks: u64,
    /// Clock changes that arrived after the tick they were for (applied at once).
    pub late_clock_changes: u64,
    /// Ships the process owns.
    pub ships: usize,
}

/// The ships one process simulates, on `{prefix}/directory/{process}`: put whenever the
/// set changes, and the answer to a get (so a late joiner reads every process's list).
///
/// This is how the session knows which process owns which ship. A liveliness token per
/// ship did it before, but zenoh matches each token declaration against every token
/// already declared, so a 20 000-ship fleet took minutes to come online and a core to
/// declare; one list per process costs one put per change, whatever the fleet.
/// A list is in force while its process's token `{prefix}/processes/{process}` lives.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct ShipDirectory {
    /// The process (`[session] process_id`).
    pub process: String,
    /// Grows with every list the process sends, and starts from the process's start time
    /// (µs since the Unix epoch), so that a restarted process's lists win over its old
    /// ones: a watcher keeps the list of the highest version.
    pub version: u64,
    /// Every ship the process simulates, in its frame order.
    pub ships: Vec<String>,
}
