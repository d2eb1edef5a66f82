//! The offline standard manoeuvres, each from its approach condition: the entry points
//! the CLI, the report and the tests call.
//!
//! Each checks its inputs, drives the one [`engine`](super::engine) through a
//! [`Run`] and returns the measured figures with the run. They live here,
//! not beside the figures they return, so that the measuring modules
//! ([`turning`](super::turning), [`zigzag`](super::zigzag), [`stopping`](super::stopping))
//! depend on nothing above them and the engine can use them without an import circle.

use std::sync::Arc;

use super::engine::{Kind, Outcome};
use super::run::Run;
use super::stopping::StoppingResult;
use super::turning::TurningResult;
use super::zigzag::{Side, ZigzagResult};
use super::{input_error, Conditions, ManoeuvreError};
use crate::physics::ShipModel;

pub fn turning(
    model: Arc<ShipModel>,
    cond: &Conditions,
    rudder_deg: f64,
) -> Result<(TurningResult, Run), ManoeuvreError> {
    let max = model.spec.limits.max_rudder_deg;
    if !rudder_deg.is_finite() || rudder_deg == 0.0 || rudder_deg.abs() > max {
        return Err(input_error(
            "rudder",
            format!("must be non-zero and within ±{max}°, got {rudder_deg}"),
        ));
    }
    match Run::approach(model, cond)?.manoeuvre(Kind::Turning { rudder_deg })? {
        (Outcome::Turning(result), run) => Ok((result, run)),
        _ => unreachable!("a turning manoeuvre measures a turning circle"),
    }
}

pub fn zigzag(
    model: Arc<ShipModel>,
    cond: &Conditions,
    rudder_deg: f64,
    heading_deg: f64,
    first: Side,
) -> Result<(ZigzagResult, Run), ManoeuvreError> {
    let max = model.spec.limits.max_rudder_deg;
    if !rudder_deg.is_finite() || rudder_deg <= 0.0 || rudder_deg > max {
        return Err(input_error(
            "rudder",
            format!("must be in (0, {max}]° (the side is set by --first), got {rudder_deg}"),
        ));
    }
    if !heading_deg.is_finite() || heading_deg <= 0.0 || heading_deg >= 90.0 {
        return Err(input_error(
            "heading",
            format!("must be in (0, 90)°, got {heading_deg}"),
        ));
    }
    let kind = Kind::Zigzag {
        rudder_deg,
        heading_deg,
        first,
    };
    match Run::approach(model, cond)?.manoeuvre(kind)? {
        (Outcome::Zigzag(result), run) => Ok((result, run)),
        _ => unreachable!("a zigzag manoeuvre measures a zigzag"),
    }
}

pub fn stopping(
    model: Arc<ShipModel>,
    cond: &Conditions,
    rps_astern: Option<f64>,
) -> Result<(StoppingResult, Run), ManoeuvreError> {
    let limit = model.spec.limits.rps_max_astern;
    let astern = rps_astern.unwrap_or(model.full_astern_rps());
    if !astern.is_finite() || astern >= 0.0 || astern < limit {
        return Err(input_error(
            "rps-astern",
            format!("must be astern, within {limit} ≤ rps < 0, got {astern}"),
        ));
    }
    let kind = Kind::Stopping { rps_astern: astern };
    match Run::approach(model, cond)?.manoeuvre(kind)? {
        (Outcome::Stopping(result), run) => Ok((result, run)),
        _ => unreachable!("a stopping manoeuvre measures a crash stop"),
    }
}
