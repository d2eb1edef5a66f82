//! The fixed-step integrator: one classical fourth-order Runge–Kutta step.
//!
//! The orders are held over the step and the actuators are evaluated in closed form at
//! each stage's time (see [`crate::actuators`]), so the step is a pure function of its
//! inputs. A step whose result is not finite is refused rather than returned.
//!
//! A lone ship runs the batched code ([`crate::lanes::batch_step`]) with itself in all four
//! lanes: one implementation for a ship alone and a ship in a fleet, so that the
//! manoeuvre CLI, the equilibrium search, live manoeuvres and replay verification give
//! the same bits as the fleet step. The padding lanes are copies of the ship, so they
//! never hold values that could take a slow path.

use super::batch::EnvLanes;
use super::batch_step::{rk4_lanes, ControlLanes, StateLanes};
use super::shaft::EngineLanes;
use crate::model::ShipModel;
use crate::state::{Controls, Environment, ExternalForce, ShipState};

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
    rk4_step_with(model, state, controls, env, &ExternalForce::ZERO, dt)
}

/// [`rk4_step`] with an external force on the ship, held over the step.
pub fn rk4_step_with(
    model: &ShipModel,
    state: &ShipState,
    controls: &Controls,
    env: &Environment,
    external: &ExternalForce,
    dt: f64,
) -> Result<ShipState, StepError> {
    let lanes = StateLanes::gather([state; 4]);
    let mut phases = [state.engine; 4];
    // The engine's phase moves once, before the step (docs/engine.md §2).
    let engine = EngineLanes::prepare(
        model.lanes().engine.as_ref(),
        [model.spec.engine.as_ref(); 4],
        &mut phases,
        [controls.rps_order; 4],
        [state.rps; 4],
        dt,
    );
    let (next, finite) = rk4_lanes(
        model.lanes(),
        &lanes,
        &ControlLanes::gather([controls; 4]),
        &EnvLanes::splat(env).with_external([external; 4]),
        engine.as_ref(),
        dt,
    );
    if finite.to_bitmask() & 1 == 1 {
        Ok(next.lane(0, phases[0]))
    } else {
        Err(StepError)
    }
}
