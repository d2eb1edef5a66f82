//! The speed test (the paper's Fig. 13): steady straight-ahead speed at given revolutions.

use serde::Serialize;

use super::{input_error, ManoeuvreError};
use crate::physics::equilibrium::steady_surge_speed;
use crate::physics::ShipModel;

/// The `--json` output of `wheelhouse manoeuvre speed`; the first three keys are fixed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpeedResult {
    /// Steady speed through the water, negative when going astern.
    pub speed_mps: f64,
    pub rps: f64,
    pub length_m: f64,
    pub ship: String,
    pub froude_number: f64,
}

const GRAVITY: f64 = 9.80665;

pub fn speed(model: &ShipModel, rps: f64) -> Result<SpeedResult, ManoeuvreError> {
    let lim = &model.spec.limits;
    if !rps.is_finite() || rps < lim.rps_max_astern || rps > lim.rps_max_ahead {
        return Err(input_error(
            "rps",
            format!(
                "must be within {} … {} rps, got {rps}",
                lim.rps_max_astern, lim.rps_max_ahead
            ),
        ));
    }
    let u = steady_surge_speed(model, rps);
    let l = model.length_m();
    Ok(SpeedResult {
        speed_mps: u,
        rps,
        length_m: l,
        ship: model.id().to_owned(),
        froude_number: u / (GRAVITY * l).sqrt(),
    })
}
