//! Scripted manoeuvres on a live ship: the IMO turning, zigzag and stopping tests run in
//! the session, in sim time, by the same rules and metrics as the offline CLI.
//!
//! The runner acts inside the tick on the integrator's own grid: the session steps a
//! ship under a manoeuvre one integrator step at a time through [`LiveManoeuvre::step`],
//! which gives the manoeuvre's orders at the exact instant of its events (a zigzag's
//! reversal, the stop) by splitting that one step at the event and finishing it with
//! the new order, so the ship is back on the grid at the step's end. The metrics are
//! taken on the track over the ground in the frame of the manoeuvre's start (origin at
//! the ship, x along its heading), which is the offline runs' frame, with the offline
//! code's crossing interpolation ([`crate::manoeuvre::trace::first_heading_crossing`])
//! and result structs, so a steady approach gives the CLI's figures.

mod metrics;
mod runner;

pub use runner::{check_spec, LiveManoeuvre, NonFinite, Order};
