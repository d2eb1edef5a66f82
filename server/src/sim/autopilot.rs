//! The heading-hold autopilot: a PD controller on heading error and yaw rate, with an
//! integral term for steady disturbances (wind, a rudder bias), run at every integrator
//! step inside the tick.
//!
//! The gains are non-dimensional, in the ship's own time unit L/U, so one table serves a
//! model and its full-scale sister; each family has its own row because the two hull
//! families answer their rudder differently (the paper's Esso Osaka turns more readily
//! than the KVLCC2 at the same rudder). The rudder order is limited to the autopilot's
//! own limit, below the steering gear's hard-over, as a real autopilot's is.

use client_proto::AutopilotStatus;

use crate::physics::{equilibrium::steady_surge_speed, ShipModel, ShipState};

/// The integral term acts only within this heading error.
const INTEGRATE_WITHIN_DEG: f64 = 3.0;

/// Gains of one hull family.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains {
    /// Rudder per unit of heading error (rad/rad).
    pub kp: f64,
    /// Derivative time, in units of L/U: rudder −kp·td·(L/U)·r.
    pub td: f64,
    /// Integral rate, in units of U/L: rudder kp·ki·(U/L)·∫e dt.
    pub ki: f64,
    /// Largest rudder the autopilot orders, degrees.
    pub max_rudder_deg: f64,
}

/// The tuned gains for `model`'s family.
pub fn gains(model: &ShipModel) -> Gains {
    match model.family() {
        "paper" => Gains {
            kp: 1.5,
            td: 2.0,
            ki: 0.1,
            max_rudder_deg: 20.0,
        },
        _ => Gains {
            kp: 1.5,
            td: 2.5,
            ki: 0.1,
            max_rudder_deg: 20.0,
        },
    }
}

/// An engaged autopilot on one ship.
#[derive(Debug, Clone, PartialEq)]
pub struct Autopilot {
    /// The set heading, degrees true in [0, 360).
    pub heading_deg: f64,
    gains: Gains,
    /// L / U at the approach speed: the time unit, held fixed so a ship slowing down
    /// does not make the controller jumpy.
    time_unit_s: f64,
    /// ∫ heading error dt, rad·s, limited so it can never ask more than the rudder limit.
    integral: f64,
}

/// `a − b` wrapped to (−π, π].
fn angle_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(std::f64::consts::TAU);
    if d > std::f64::consts::PI {
        d - std::f64::consts::TAU
    } else {
        d
    }
}

impl Autopilot {
    pub fn new(model: &ShipModel, heading_deg: f64) -> Self {
        let u = steady_surge_speed(model, model.spec.approach.rps).max(1e-3);
        let mut gains = gains(model);
        gains.max_rudder_deg = gains.max_rudder_deg.min(model.spec.limits.max_rudder_deg);
        Autopilot {
            heading_deg,
            gains,
            time_unit_s: model.length_m() / u,
            integral: 0.0,
        }
    }

    pub fn status(&self) -> AutopilotStatus {
        AutopilotStatus {
            engaged: true,
            heading_deg: Some(self.heading_deg),
        }
    }

    /// The rudder order for the step of `dt` seconds that starts in `state`.
    pub fn rudder_order_rad(&mut self, state: &ShipState, dt: f64) -> f64 {
        let g = &self.gains;
        let limit = g.max_rudder_deg.to_radians();
        let error = angle_diff(self.heading_deg.to_radians(), state.psi_rad);
        let ki = g.ki / self.time_unit_s;
        // Integrate only near the set heading: during a course change the error is large
        // by design, and winding it up would only add overshoot.
        if ki > 0.0 && error.abs() < INTEGRATE_WITHIN_DEG.to_radians() {
            let bound = limit / (g.kp * ki);
            self.integral = (self.integral + error * dt).clamp(-bound, bound);
        }
        let order = g.kp * (error - g.td * self.time_unit_s * state.r_radps + ki * self.integral);
        order.clamp(-limit, limit)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::{rk4_step, Controls, Environment};
    use crate::ships::ShipRegistry;

    /// Overshoot beyond the set heading (deg) and the last |error| (deg) of a 30° course
    /// change from the approach, run for `lengths` ship lengths.
    fn course_change(id: &str, lengths: f64) -> (f64, f64) {
        let model = ShipRegistry::builtin().get(id).unwrap();
        let rps = model.spec.approach.rps;
        let u0 = steady_surge_speed(&model, rps);
        let mut s = ShipState {
            u_mps: u0,
            rps,
            ..Default::default()
        };
        let mut ap = Autopilot::new(&model, 30.0);
        let dt = 0.05 * (model.length_m() / 3.0).sqrt().min(4.0);
        let t_end = lengths * model.length_m() / u0;
        let mut t = 0.0;
        let mut peak = f64::NEG_INFINITY;
        while t < t_end {
            let controls = Controls {
                rudder_order_rad: ap.rudder_order_rad(&s, dt),
                rps_order: rps,
            };
            s = rk4_step(&model, &s, &controls, &Environment::CALM, dt).unwrap();
            peak = peak.max(s.psi_rad.to_degrees());
            t += dt;
        }
        (peak - 30.0, (s.psi_rad.to_degrees() - 30.0).abs())
    }

    #[test]
    fn a_thirty_degree_course_change_settles_with_little_overshoot() {
        for id in ["esso-osaka-3m", "esso-osaka", "kvlcc2-l7", "kvlcc2"] {
            let (overshoot, error) = course_change(id, 40.0);
            eprintln!("{id}: overshoot {overshoot:.2}°, final error {error:.3}°");
            assert!(overshoot < 3.0, "{id}: overshoot {overshoot}°");
            assert!(error < 0.5, "{id}: not settled, error {error}°");
        }
    }

    #[test]
    fn errors_wrap_the_short_way_round() {
        assert!(
            (angle_diff(10f64.to_radians(), 350f64.to_radians()).to_degrees() - 20.0).abs() < 1e-9
        );
        assert!(
            (angle_diff(350f64.to_radians(), 10f64.to_radians()).to_degrees() + 20.0).abs() < 1e-9
        );
    }
}
