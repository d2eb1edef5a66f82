//! The instructor's controls: the session's clock (pause, time scale, tick rate) and
//! placing a ship.
//!
//! Everything here follows the session's rule: a request is checked and answered at
//! once, and changes the ships only at the next tick boundary (the clock excepted:
//! pausing or rescaling takes effect at the next tick by nature, and is recorded with
//! that tick). The clock changes only through [`InstructorClock`], so that every change
//! becomes a recorded session event.

use client_proto::{PlaceShip, SessionEventKind, SimStatus, SimUpdate};

use super::outbox::{At, Outbox, Ticks};
use super::roster::Helm;
use crate::error::ApiError;
use crate::physics::ShipModel;
use crate::sim::clock::SimClock;
use crate::sim::geo::SessionPlane;
use crate::sim::request::validate::check_create;

/// The session's clock, and whether it changed since the tick loop last looked.
#[derive(Debug)]
pub(super) struct InstructorClock {
    clock: SimClock,
    /// Set when the clock changes, for the tick loop to take its new period.
    changed: bool,
}

impl InstructorClock {
    pub fn new(clock: SimClock) -> Self {
        InstructorClock {
            clock,
            changed: false,
        }
    }

    pub fn clock(&self) -> &SimClock {
        &self.clock
    }

    /// Counts one tick's steps as done.
    pub fn tick_done(&mut self) {
        self.clock.tick_done();
    }

    /// Starts from `clock` instead (joining a running session, before the first frame).
    pub fn start_from(&mut self, clock: SimClock) {
        self.clock = clock;
    }

    /// Whether the clock changed since the last call.
    pub fn take_changed(&mut self) -> bool {
        std::mem::take(&mut self.changed)
    }

    /// Sim time at the end of the next tick (the start's, if no frame is out yet).
    pub fn next_sim_time_s(&self, started: bool) -> f64 {
        if started {
            self.clock.next_sim_time_s()
        } else {
            self.clock.sim_time_s()
        }
    }

    /// Applies `update` now: the clock's status as of the current tick afterwards. A
    /// change is recorded in `outbox` as session events of the next tick, with that
    /// tick's sim time on the new clock.
    pub fn apply(
        &mut self,
        update: &SimUpdate,
        author: &str,
        ticks: Ticks,
        outbox: &mut Outbox,
    ) -> Result<SimStatus, ApiError> {
        let Ticks {
            current: current_tick,
            next: next_tick,
            started,
        } = ticks;
        let next = self.clock.updated(update)?;
        if next == self.clock {
            return Ok(self.clock.status(current_tick));
        }
        let before = self.clock.clone();
        self.clock.adopt(next);
        self.changed = true;
        let status = self.clock.status(current_tick);
        let at = At {
            tick: next_tick,
            sim_time_s: self.next_sim_time_s(started),
        };
        if before.paused() != status.paused {
            let kind = if status.paused {
                SessionEventKind::Pause
            } else {
                SessionEventKind::Resume
            };
            outbox.event(at, author, kind, serde_json::json!({}));
        }
        if before.steps_per_tick() != status.steps_per_tick
            || before.effective_tick_hz() != status.tick_hz
        {
            outbox.event(
                at,
                author,
                SessionEventKind::TimeScale,
                serde_json::json!({
                    "time_scale": status.time_scale,
                    "tick_hz": status.tick_hz,
                    "steps_per_tick": status.steps_per_tick,
                    "dt_s": status.dt_s,
                }),
            );
        }
        tracing::info!(?status, author, "session clock changed");
        Ok(status)
    }

    /// Forgets that the clock changed (the tick loop re-times from a scheduled change
    /// itself).
    pub fn forget_change(&mut self) {
        self.changed = false;
    }
}

/// A place order for ship `id` of `model`: something to change, within the limits a
/// new ship's would have to be (`full_ahead` the model's full-ahead speed).
pub(super) fn check_place(
    id: &str,
    model: &ShipModel,
    place: &PlaceShip,
    full_ahead: f64,
) -> Result<(), ApiError> {
    if *place == PlaceShip::default() {
        return Err(ApiError::new(
            422,
            "empty_order",
            "give at least one of lat_deg, lon_deg, heading_deg, speed_mps, rps",
            None,
        ));
    }
    let as_create = client_proto::CreateShip {
        id: Some(id.to_owned()),
        model: model.id().to_owned(),
        lat_deg: place.lat_deg,
        lon_deg: place.lon_deg,
        heading_deg: place.heading_deg,
        speed_mps: place.speed_mps,
        rps: place.rps,
        ..Default::default()
    };
    check_create(&as_create, model, full_ahead)
}

/// Moves, turns or re-speeds `ship` as `place` says (positions on `plane`).
pub(super) fn place(ship: Helm<'_>, place: &PlaceShip, plane: &SessionPlane) {
    let s = ship.state;
    if place.lat_deg.is_some() || place.lon_deg.is_some() {
        let (lat, lon) = plane.to_geodetic(s.x_m, s.y_m);
        let (x, y) = plane.to_local(place.lat_deg.unwrap_or(lat), place.lon_deg.unwrap_or(lon));
        s.x_m = x;
        s.y_m = y;
    }
    if let Some(h) = place.heading_deg {
        s.psi_rad = h.to_radians();
    }
    if let Some(speed) = place.speed_mps {
        s.u_mps = speed;
        s.v_mps = 0.0;
        s.r_radps = 0.0;
    }
    if let Some(rps) = place.rps {
        s.rps = rps;
        ship.controls.rps_order = rps;
        ship.orders.rps = rps;
    }
}
