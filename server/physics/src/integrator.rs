//! The fixed-step integrator: one classical fourth-order Runge–Kutta step.
//!
//! The orders are held over the step and the actuators are evaluated in closed form at
//! each stage's time (see [`super::actuators`]), so the step is a pure function of its
//! inputs. A step whose result is not finite is refused rather than returned.

use super::actuators::rps_at;
use super::model::{ShipModel, STATE_LEN};
use super::state::{Controls, Environment, ShipState};

/// The physics produced a non-finite state; the caller keeps the previous one.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("the integration step produced a non-finite state")]
pub struct StepError;

/// Advances `state` by `dt` seconds under `controls` and `env`.
pub fn rk4_step(
    model: &ShipModel,
    state: &ShipState,
    controls: &Controls,
    env: &Environment,
    dt: f64,
) -> Result<ShipState, StepError> {
    let gear = &model.actuators;
    let half = 0.5 * dt;
    let rps_order = gear.clamp_rps(controls.rps_order);
    let delta_0 = state.rudder_rad;
    let delta_half = gear.rudder_at(delta_0, controls.rudder_order_rad, half);
    let delta_1 = gear.rudder_at(delta_0, controls.rudder_order_rad, dt);
    let (n_0, n_half, n_1) = if state.rps == rps_order {
        (rps_order, rps_order, rps_order)
    } else {
        (
            state.rps,
            rps_at(state.rps, rps_order, gear.engine_decay(half)),
            rps_at(state.rps, rps_order, gear.engine_decay(dt)),
        )
    };

    let y0 = [
        state.x_m,
        state.y_m,
        state.psi_rad,
        state.u_mps,
        state.v_mps,
        state.r_radps,
    ];
    let k1 = model.derivatives(&y0, delta_0, n_0, env);
    let k2 = model.derivatives(&axpy(&y0, half, &k1), delta_half, n_half, env);
    let k3 = model.derivatives(&axpy(&y0, half, &k2), delta_half, n_half, env);
    let k4 = model.derivatives(&axpy(&y0, dt, &k3), delta_1, n_1, env);
    let sixth = dt / 6.0;
    let mut y = [0.0; STATE_LEN];
    for i in 0..STATE_LEN {
        y[i] = y0[i] + sixth * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    let next = ShipState {
        x_m: y[0],
        y_m: y[1],
        psi_rad: y[2],
        u_mps: y[3],
        v_mps: y[4],
        r_radps: y[5],
        rudder_rad: delta_1,
        rps: n_1,
    };
    if next.is_finite() {
        Ok(next)
    } else {
        Err(StepError)
    }
}

#[inline]
fn axpy(y: &[f64; STATE_LEN], h: f64, k: &[f64; STATE_LEN]) -> [f64; STATE_LEN] {
    let mut out = [0.0; STATE_LEN];
    for i in 0..STATE_LEN {
        out[i] = y[i] + h * k[i];
    }
    out
}
