//! The zigzag test δ/ψ: the rudder is reversed each time the heading deviation reaches ψ.

use serde::Serialize;

use super::approach::ApproachKeys;
use super::imo::{self, Criterion};

use crate::physics::ShipModel;

/// Which way the first rudder order goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    Port,
    Starboard,
}

impl Side {
    pub fn sign(self) -> f64 {
        match self {
            Side::Port => -1.0,
            Side::Starboard => 1.0,
        }
    }
}

/// The `--json` output of `wheelhouse manoeuvre zigzag`; the first seven keys are fixed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ZigzagResult {
    pub first_overshoot_deg: f64,
    pub second_overshoot_deg: f64,
    pub initial_turning_time_s: f64,
    pub time_to_first_overshoot_s: f64,
    pub length_m: f64,
    pub approach_speed_mps: f64,
    pub rps: f64,
    pub ship: String,
    pub rudder_deg: f64,
    pub heading_deg: f64,
    pub first: Side,
    /// Track distance at the first reversal (the initial turning ability's measure).
    pub initial_turning_distance_m: f64,
    pub reference_point: &'static str,
    /// `approach_drift_deg`, `approach_rudder_deg`, `approach_steady`.
    #[serde(flatten)]
    pub approach: ApproachKeys,
    pub imo: Vec<Criterion>,
}

/// What a zigzag's figures are read from: each reversal's (time, track distance) and the
/// heading excess peak after each reversal (excess in radians, time).
pub(super) struct Swings<'a> {
    pub reversals: &'a [(f64, f64)],
    pub peaks: &'a [(f64, f64)],
}

/// The figures of a zigzag `(rudder_deg, heading_deg, first)` with at least two
/// overshoots.
pub(super) fn result(
    model: &ShipModel,
    (rudder_deg, heading_deg, first): (f64, f64, Side),
    swings: Swings,
    approach_speed_mps: f64,
    rps: f64,
    approach: ApproachKeys,
) -> ZigzagResult {
    let (reversals, peaks) = (swings.reversals, swings.peaks);
    let l = model.length_m();
    let first_overshoot = peaks[0].0.to_degrees();
    let second_overshoot = peaks[1].0.to_degrees();
    let v = approach_speed_mps;
    let initial_distance = reversals[0].1;
    let imo = match (rudder_deg, heading_deg) {
        (r, h) if r == 10.0 && h == 10.0 => imo::zigzag_10(
            first_overshoot,
            second_overshoot,
            l / v,
            initial_distance / l,
        ),
        (r, h) if r == 20.0 && h == 20.0 => imo::zigzag_20(first_overshoot),
        _ => Vec::new(),
    };
    ZigzagResult {
        first_overshoot_deg: first_overshoot,
        second_overshoot_deg: second_overshoot,
        initial_turning_time_s: reversals[0].0,
        time_to_first_overshoot_s: peaks[0].1,
        length_m: l,
        approach_speed_mps: v,
        rps,
        ship: model.id().to_owned(),
        rudder_deg,
        heading_deg,
        first,
        initial_turning_distance_m: initial_distance,
        reference_point: model.reference_point(),
        approach,
        imo,
    }
}
