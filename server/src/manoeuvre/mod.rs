//! The standard manoeuvres of IMO MSC.137(76) / MSC/Circ.1053, run offline on the physics.
//!
//! Each manoeuvre starts from the standard approach (steady straight running at the given
//! revolutions, heading north, at the origin; in wind with the drift and check helm that
//! hold the heading, [`approach`]), gives its orders at t = 0 and
//! measures the track of the model's origin (the CG for the paper's model, midship for the
//! MMG standard model), with crossings interpolated between integrator steps. Orders that
//! depend on the ship's response (a zigzag's rudder reversals, the stop) are timed exactly
//! by splitting the step at the event, so the figures do not depend on the step grid.
//!
//! [`engine`] is the one implementation of the manoeuvres' rules and figures; [`run`]
//! drives it offline (the CLI and the report), `sim::manoeuvres` drives it on a live ship.
//! [`drive`] holds the offline entry points (input checks, then a run); the kind files
//! (`turning`, `zigzag`, `stopping`, `speed`) hold each manoeuvre's result and figures and
//! depend on nothing above them; [`frame`] and [`trace`] read values off the samples;
//! [`imo`] holds the criteria.

pub mod approach;
pub mod charts;
pub mod drive;
pub mod engine;
pub mod frame;
pub mod imo;
pub mod run;
pub mod speed;
pub mod stopping;
pub mod trace;
pub mod turning;
pub mod zigzag;

use crate::physics::{EnvironmentSpec, DEFAULT_DT_S};
pub use approach::ApproachMode;

/// What every manoeuvre shares: the approach revolutions and how the approach is set up,
/// the surroundings, the step.
///
/// In wind or current the approach is by default the steady straight run in them on
/// heading 000° ([`approach`]); `ApproachMode::Calm` keeps the calm-water start. The
/// metrics are taken on the track over the ground, which the current carries (so a
/// turning circle drifts with it).
#[derive(Debug, Clone, PartialEq)]
pub struct Conditions {
    /// Approach revolutions; `None` takes the ship's own approach condition.
    pub rps: Option<f64>,
    pub approach: ApproachMode,
    pub env: EnvironmentSpec,
    pub dt_s: f64,
}

impl Default for Conditions {
    fn default() -> Self {
        Conditions {
            rps: None,
            approach: ApproachMode::Steady,
            env: EnvironmentSpec::default(),
            dt_s: DEFAULT_DT_S,
        }
    }
}

/// Why a manoeuvre could not be run or measured.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ManoeuvreError {
    #[error("{field}: {reason}")]
    Input { field: &'static str, reason: String },
    #[error("{0}")]
    NotReached(String),
    #[error("the physics produced a non-finite state at t = {0:.2} s")]
    NonFinite(f64),
}

pub(crate) fn input_error(field: &'static str, reason: impl Into<String>) -> ManoeuvreError {
    ManoeuvreError::Input {
        field,
        reason: reason.into(),
    }
}
