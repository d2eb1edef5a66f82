//! A single ship integrated in time for a manoeuvre, with its whole history kept.
//!
//! [`Run::step_until`] is the one subtle piece: when a monitored quantity crosses zero
//! within a step, the step is redone from its start with the length that lands on the
//! crossing (found by bisection), so the order that the event triggers is given at the
//! event itself rather than at the next step boundary.

use std::sync::Arc;

use super::trace::Sample;
use super::{input_error, Conditions, ManoeuvreError};
use crate::physics::equilibrium::steady_surge_speed;
use crate::physics::{rk4_step, Controls, Environment, EnvironmentField, ShipModel, ShipState};

pub struct Run {
    pub model: Arc<ShipModel>,
    pub field: EnvironmentField,
    pub dt: f64,
    pub t: f64,
    pub state: ShipState,
    pub controls: Controls,
    /// Path length travelled over the ground since t = 0.
    pub distance_m: f64,
    pub approach_speed_mps: f64,
    pub rps: f64,
    pub samples: Vec<Sample>,
}

/// Bisection steps locating an event: the step length is found to dt·2⁻⁴⁰.
const EVENT_BISECTIONS: u32 = 40;

impl Run {
    /// The standard approach at `cond.rps` (or the ship's approach revolutions).
    pub fn approach(model: Arc<ShipModel>, cond: &Conditions) -> Result<Run, ManoeuvreError> {
        let rps = cond.rps.unwrap_or(model.spec.approach.rps);
        let gear = &model.actuators;
        if !rps.is_finite() || rps <= 0.0 || rps > gear.rps_max_ahead {
            return Err(input_error(
                "rps",
                format!(
                    "approach revolutions must be ahead and within 0 < rps ≤ {}, got {rps}",
                    gear.rps_max_ahead
                ),
            ));
        }
        if !(cond.dt_s.is_finite() && cond.dt_s > 0.0 && cond.dt_s <= 1.0) {
            return Err(input_error("dt", "the step must be in (0, 1] s"));
        }
        if let Err((field, reason)) = cond.env.validate() {
            return Err(ManoeuvreError::Input {
                field: "environment",
                reason: format!("{field}: {reason}"),
            });
        }
        let u0 = steady_surge_speed(&model, rps);
        let state = ShipState {
            u_mps: u0,
            rps,
            ..ShipState::default()
        };
        let controls = Controls {
            rudder_order_rad: 0.0,
            rps_order: rps,
        };
        let mut run = Run {
            model,
            field: EnvironmentField::new(cond.env.clone()),
            dt: cond.dt_s,
            t: 0.0,
            state,
            controls,
            distance_m: 0.0,
            approach_speed_mps: u0,
            rps,
            samples: Vec::new(),
        };
        run.record();
        Ok(run)
    }

    pub fn length_m(&self) -> f64 {
        self.model.length_m()
    }

    fn record(&mut self) {
        self.samples.push(Sample {
            t: self.t,
            state: self.state,
            controls: self.controls,
            distance_m: self.distance_m,
        });
    }

    fn advance(&mut self, dt: f64) -> Result<(), ManoeuvreError> {
        let next = self.integrate(dt)?;
        self.accept(next, dt);
        Ok(())
    }

    /// The surroundings of the ship now (sampled at each step's start).
    pub fn env(&self) -> Environment {
        let wind = self.field.wind_at(self.t);
        self.field.at(wind, self.state.x_m, self.state.y_m)
    }

    fn integrate(&self, dt: f64) -> Result<ShipState, ManoeuvreError> {
        rk4_step(&self.model, &self.state, &self.controls, &self.env(), dt)
            .map_err(|_| ManoeuvreError::NonFinite(self.t))
    }

    fn accept(&mut self, next: ShipState, dt: f64) {
        let dx = next.x_m - self.state.x_m;
        let dy = next.y_m - self.state.y_m;
        self.distance_m += (dx * dx + dy * dy).sqrt();
        self.state = next;
        self.t += dt;
        self.record();
    }

    /// One full step.
    pub fn step(&mut self) -> Result<(), ManoeuvreError> {
        self.advance(self.dt)
    }

    /// One step, cut short where `g` reaches zero from below if it does within the step.
    /// Returns whether the event happened (the run then stands exactly on it).
    pub fn step_until(&mut self, g: impl Fn(&ShipState) -> f64) -> Result<bool, ManoeuvreError> {
        let next = self.integrate(self.dt)?;
        if !(g(&self.state) < 0.0 && g(&next) >= 0.0) {
            self.accept(next, self.dt);
            return Ok(false);
        }
        let (mut lo, mut hi) = (0.0, self.dt);
        let mut landing = next;
        for _ in 0..EVENT_BISECTIONS {
            let mid = 0.5 * (lo + hi);
            let s = self.integrate(mid)?;
            if g(&s) >= 0.0 {
                hi = mid;
                landing = s;
            } else {
                lo = mid;
            }
        }
        self.accept(landing, hi);
        Ok(true)
    }
}
