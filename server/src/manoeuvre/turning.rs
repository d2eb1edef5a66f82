//! The turning test: rudder hard over from a steady approach, revolutions held.

use serde::Serialize;

use super::approach::ApproachKeys;
use super::imo::{self, Criterion};
use super::trace::Sample;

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
    /// `approach_drift_deg`, `approach_rudder_deg`, `approach_steady`.
    #[serde(flatten)]
    pub approach: ApproachKeys,
    pub imo: Vec<Criterion>,
}

/// The points of the turn the figures are read at (in the manoeuvre's frame).
pub(super) struct Crossings<'a> {
    pub at_90: Sample,
    pub at_180: Sample,
    /// The last sample: the steady turn.
    pub end: &'a Sample,
}

/// The figures of a turn to `rudder_deg` from an approach at `approach_speed_mps`.
pub(super) fn result(
    model: &ShipModel,
    rudder_deg: f64,
    at: Crossings,
    approach_speed_mps: f64,
    rps: f64,
    approach: ApproachKeys,
) -> TurningResult {
    let side = rudder_deg.signum();
    let l = model.length_m();
    let max = model.spec.limits.max_rudder_deg;
    let end = &at.end.state;
    let steady_speed = end.speed_mps();
    let advance = at.at_90.state.x_m;
    let tactical_diameter = side * at.at_180.state.y_m;
    TurningResult {
        advance_m: advance,
        transfer_m: side * at.at_90.state.y_m,
        tactical_diameter_m: tactical_diameter,
        // The steady circle's diameter, 2U/|r|, once the heading has changed 720°.
        steady_turning_diameter_m: 2.0 * steady_speed / end.r_radps.abs(),
        steady_speed_ratio: steady_speed / approach_speed_mps,
        time_to_90_s: at.at_90.t,
        length_m: l,
        approach_speed_mps,
        rps,
        ship: model.id().to_owned(),
        rudder_deg,
        reference_point: model.reference_point(),
        approach,
        imo: if rudder_deg.abs() >= max.min(35.0) {
            imo::turning(advance / l, tactical_diameter / l)
        } else {
            Vec::new()
        },
    }
}
