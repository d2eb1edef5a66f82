//! The turning test: rudder hard over from a steady approach, revolutions held.

use std::sync::Arc;

use serde::Serialize;

use super::imo::{self, Criterion};
use super::run::Run;
use super::trace::first_heading_crossing;
use super::{input_error, Conditions, ManoeuvreError};
use crate::physics::ShipModel;

/// The `--json` output of `wheelhouse manoeuvre turning`; the first nine keys are fixed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TurningResult {
    pub advance_m: f64,
    pub transfer_m: f64,
    pub tactical_diameter_m: f64,
    pub steady_turning_diameter_m: f64,
    pub steady_speed_ratio: f64,
    pub time_to_90_s: f64,
    pub length_m: f64,
    pub approach_speed_mps: f64,
    pub rps: f64,
    pub ship: String,
    pub rudder_deg: f64,
    pub reference_point: &'static str,
    pub imo: Vec<Criterion>,
}

/// Heading change after which the turn is taken as steady.
const STEADY_AFTER_DEG: f64 = 720.0;
/// The run gives up after the ship has covered this many lengths at its approach speed.
const MAX_LENGTHS: f64 = 400.0;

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
    let mut run = Run::approach(model, cond)?;
    run.controls.rudder_order_rad = rudder_deg.to_radians();
    let side = rudder_deg.signum();
    let l = run.length_m();
    let t_max = MAX_LENGTHS * l / run.approach_speed_mps;
    let steady = STEADY_AFTER_DEG.to_radians();
    while side * run.state.psi_rad < steady && run.t < t_max {
        run.step()?;
    }
    let at_90 = first_heading_crossing(&run.samples, side, 90f64.to_radians());
    let at_180 = first_heading_crossing(&run.samples, side, 180f64.to_radians());
    let (Some(at_90), Some(at_180)) = (at_90, at_180) else {
        return Err(ManoeuvreError::NotReached(format!(
            "the heading did not change by 180° within {t_max:.0} s"
        )));
    };
    let end = run.state;
    let steady_speed = end.speed_mps();
    let advance = at_90.state.x_m;
    let tactical_diameter = side * at_180.state.y_m;
    let result = TurningResult {
        advance_m: advance,
        transfer_m: side * at_90.state.y_m,
        tactical_diameter_m: tactical_diameter,
        // The steady circle's diameter, 2U/|r|, once the heading has changed 720°.
        steady_turning_diameter_m: 2.0 * steady_speed / end.r_radps.abs(),
        steady_speed_ratio: steady_speed / run.approach_speed_mps,
        time_to_90_s: at_90.t,
        length_m: l,
        approach_speed_mps: run.approach_speed_mps,
        rps: run.rps,
        ship: run.model.id().to_owned(),
        rudder_deg,
        reference_point: run.model.reference_point(),
        imo: if rudder_deg.abs() >= max.min(35.0) {
            imo::turning(advance / l, tactical_diameter / l)
        } else {
            Vec::new()
        },
    };
    Ok((result, run))
}
