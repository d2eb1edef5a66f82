//! The frame a manoeuvre is measured in, and the turning circle's crossings found as the
//! samples come.
//!
//! An offline run starts at the origin heading north at t = 0, so its frame is the
//! identity; a live manoeuvre starts wherever the ship is, and the engine measures it in
//! the same terms by moving every sample into the frame of its start.

use super::trace::{first_heading_crossing, Sample};
use crate::physics::{Controls, ShipState};

/// The frame of the manoeuvre's start: origin at the ship, x along its heading then.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StartFrame {
    pub t0: f64,
    pub x0: f64,
    pub y0: f64,
    pub psi0: f64,
}

impl StartFrame {
    pub fn at(t: f64, s: &ShipState) -> Self {
        StartFrame {
            t0: t,
            x0: s.x_m,
            y0: s.y_m,
            psi0: s.psi_rad,
        }
    }

    /// `s` at driver time `t` as the offline run would have it: started at the origin,
    /// heading north, at t = 0. The rotation uses `libm`, not the platform's `sin_cos`,
    /// so a live manoeuvre's figures are the same bits on every x86-64 build.
    pub fn sample(&self, t: f64, s: &ShipState, controls: Controls, distance_m: f64) -> Sample {
        let (sin, cos) = (libm::sin(self.psi0), libm::cos(self.psi0));
        let (dx, dy) = (s.x_m - self.x0, s.y_m - self.y0);
        let mut state = *s;
        state.x_m = dx * cos + dy * sin;
        state.y_m = -dx * sin + dy * cos;
        state.psi_rad = s.psi_rad - self.psi0;
        Sample {
            t: t - self.t0,
            state,
            controls,
            distance_m,
        }
    }
}

/// The turning circle's 90° and 180° points, found as the samples come.
#[derive(Debug, Clone, Default)]
pub struct TurnCrossings {
    pub at_90: Option<Sample>,
    pub at_180: Option<Sample>,
}

impl TurnCrossings {
    /// Looks for the crossings between `prev` and `cur`; `origin` is the first sample.
    pub fn update(&mut self, origin: &Sample, prev: &Sample, cur: &Sample, side: f64) {
        // The offline search over [origin, prev, cur]: the (origin, prev) pair cannot
        // cross (it would have been found at the previous sample), so a hit is between
        // prev and cur, interpolated by the offline code itself.
        let window = [*origin, *prev, *cur];
        if self.at_90.is_none() {
            self.at_90 = first_heading_crossing(&window, side, 90f64.to_radians());
        }
        if self.at_180.is_none() {
            self.at_180 = first_heading_crossing(&window, side, 180f64.to_radians());
        }
    }
}
