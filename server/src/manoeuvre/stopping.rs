//! The crash stop: full astern from the steady approach, rudder held, until the ship
//! stops dead in the water (its forward speed first reaches zero, docs/physics.md §6.4).

use serde::Serialize;

use super::approach::ApproachKeys;
use super::imo::{self, Criterion};
use super::trace::Sample;

use crate::physics::engine::{Dir, Phase};
use crate::physics::ShipModel;

/// The `--json` output of `wheelhouse manoeuvre stopping`; the first five keys are fixed.
///
/// The definitions are MSC/Circ.1053's (docs/physics.md §6.4): every distance is of the
/// reference point, from where the full-astern order is given to where the ship is dead
/// in the water (its forward speed first reaches zero); track reach along the path, head
/// reach along the approach course, lateral deviation normal to it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StoppingResult {
    pub track_reach_m: f64,
    pub head_reach_m: f64,
    /// Distance from the original track line, positive to starboard.
    pub lateral_deviation_m: f64,
    pub stopping_time_s: f64,
    pub length_m: f64,
    pub ship: String,
    pub approach_speed_mps: f64,
    pub rps: f64,
    pub rps_astern: f64,
    /// Heading at the stop less the approach heading, degrees, + to starboard.
    pub heading_change_deg: f64,
    /// Time from the order until the shaft first stands still (its revolutions reach
    /// zero): how long the engine takes to stop the windmilling propeller.
    pub shaft_stopped_s: Option<f64>,
    /// Time from the order until the engine first runs astern on fuel, for a ship with an
    /// engine reversal sequence (`[engine]`); `null` for a ship without one.
    pub astern_firing_s: Option<f64>,
    /// Time from the order until the revolutions first reach 95 % of the astern order;
    /// `null` when the ship stopped first (a torque-limited shaft with way on).
    pub full_astern_s: Option<f64>,
    /// Track reach at the moment the shaft stood still, m.
    pub track_reach_at_shaft_stopped_m: Option<f64>,
    pub reference_point: &'static str,
    /// `approach_drift_deg`, `approach_rudder_deg`, `approach_steady`.
    #[serde(flatten)]
    pub approach: ApproachKeys,
    pub imo: Vec<Criterion>,
    /// The published stopping experience the result is compared with, for the ships it
    /// applies to (large tankers from full ahead); absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub experience: Option<Experience>,
}

/// Fraction of the astern order at which the revolutions count as "full astern reached".
pub const FULL_ASTERN_REACHED: f64 = 0.95;

/// A published range of head reach for comparable ships, and where the result falls.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Experience {
    pub source: &'static str,
    pub applies_to: &'static str,
    pub head_reach_min_l: f64,
    pub head_reach_max_l: f64,
    pub head_reach_l: f64,
    /// Whether the head reach falls within the published range.
    pub within: bool,
}

/// Tani's range for a supertanker's crash stop (docs/physics.md §6.4): full astern from
/// full ahead, helm amidships.
const TANI: (&str, &str, f64, f64) = (
    "H. Tani, \"The reverse stopping ability of supertankers\", Journal of Navigation: \
     head reach of a 100 000 dwt tanker, engines full astern, helm amidships",
    "full-scale tankers of 200 m and more with an engine reversal sequence, from their \
     approach condition to full astern",
    10.0,
    15.0,
);

/// The engine's reversal as it happens in a crash stop, from the samples one by one.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Reversal {
    shaft_stopped: Option<(f64, f64)>,
    astern_firing_s: Option<f64>,
    full_astern_s: Option<f64>,
}

impl Reversal {
    /// Takes the step from `prev` to `next` of a crash stop to `rps_astern`.
    pub fn update(&mut self, prev: &Sample, next: &Sample, rps_astern: f64) {
        let (a, b) = (prev.state.rps, next.state.rps);
        if self.shaft_stopped.is_none() && a > 0.0 && b <= 0.0 {
            // Linear between the samples: the revolutions are smooth within a step.
            let f = a / (a - b);
            self.shaft_stopped = Some((
                prev.t + f * (next.t - prev.t),
                prev.distance_m + f * (next.distance_m - prev.distance_m),
            ));
        }
        if self.astern_firing_s.is_none() {
            if let Some(e) = next.state.engine {
                if e.phase == Phase::Running(Dir::Astern) {
                    self.astern_firing_s = Some(next.t);
                }
            }
        }
        if self.full_astern_s.is_none() && b <= FULL_ASTERN_REACHED * rps_astern {
            self.full_astern_s = Some(next.t);
        }
    }
}

/// The figures of a crash stop at `rps_astern` that stopped at `end` (in the manoeuvre's
/// frame), with its engine's `reversal`.
pub(super) fn result(
    model: &ShipModel,
    rps_astern: f64,
    end: &Sample,
    reversal: &Reversal,
    approach_speed_mps: f64,
    rps: f64,
    approach: ApproachKeys,
) -> StoppingResult {
    let l = model.length_m();
    let track_reach = end.distance_m;
    let full_astern = rps_astern == model.full_astern_rps();
    let experience = (full_astern && model.engine().is_some() && l >= 200.0).then(|| {
        let head_reach_l = end.state.x_m / l;
        Experience {
            source: TANI.0,
            applies_to: TANI.1,
            head_reach_min_l: TANI.2,
            head_reach_max_l: TANI.3,
            head_reach_l,
            within: (TANI.2..=TANI.3).contains(&head_reach_l),
        }
    });
    StoppingResult {
        track_reach_m: track_reach,
        head_reach_m: end.state.x_m,
        lateral_deviation_m: end.state.y_m,
        stopping_time_s: end.t,
        length_m: l,
        ship: model.id().to_owned(),
        approach_speed_mps,
        rps,
        rps_astern,
        heading_change_deg: end.state.psi_rad.to_degrees(),
        shaft_stopped_s: reversal.shaft_stopped.map(|(t, _)| t),
        astern_firing_s: reversal.astern_firing_s,
        full_astern_s: reversal.full_astern_s,
        track_reach_at_shaft_stopped_m: reversal.shaft_stopped.map(|(_, d)| d),
        reference_point: model.reference_point(),
        approach,
        imo: if full_astern {
            imo::stopping(track_reach / l)
        } else {
            Vec::new()
        },
        experience,
    }
}
