//! The messages Wheelhouse clients and the server exchange, over HTTP and Zenoh alike.
//!
//! Every transport speaks these types and nothing else, so a trainee's bridge, an
//! instructor script and the recorder all agree on one wire format: JSON, SI units and
//! degrees, with the unit in each field name. Request types reject unknown fields so a
//! misspelt key is an error instead of a silently ignored order.

use serde::{Deserialize, Serialize};

mod chart;
mod cluster;
mod environment;
mod events;
pub mod fleet_frame;
pub mod fleet_proto;
mod service;
mod state_json;
mod stations;
mod training;
pub use chart::{
    ChartReply, ChartSummary, CpaEntry, CpaReply, CpaTable, CpaTarget, DepthReply, Sounding,
};
pub use cluster::{GridAnchor, ProcessStatus, ScheduledClockChange, ShipDirectory};
pub use environment::{CurrentGrid, Environment, EnvironmentRecord, EnvironmentReply, Gust};
pub use events::{SessionEventKind, ShipEventKind};
pub use stations::{BridgeAssignment, FleetEntry, FleetSummary, StationsInfo, StreamEvent};
// NMEA 0183 / AIS outputs (issue 18).
mod nmea;
pub use nmea::{NmeaOutput, NmeaOutputSpec};
pub use service::{Health, PlaceReply, SinkHealth};
pub use training::{
    Approach, AutopilotStatus, FirstSide, HelmCommand, ManoeuvreSpec, ManoeuvreState,
    ManoeuvreStatus, PlaceShip, SimStatus, SimUpdate, Telegraph, TelegraphStep,
};

/// Longest ship id accepted; ids become Zenoh key chunks and MCAP topic names.
pub const MAX_SHIP_ID_LEN: usize = 64;

/// Whether `id` is a valid ship id: `[A-Za-z0-9_-]{1,64}`.
pub fn is_valid_ship_id(id: &str) -> bool {
    !id.is_empty()
        && id.len() <= MAX_SHIP_ID_LEN
        && id
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-')
}

/// One ship's state at the end of a tick: the message published on
/// `{prefix}/ships/{id}/state` and recorded on `/ships/{id}/state`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct ShipState {
    #[cfg_attr(
        feature = "schema",
        schemars(length(min = 1, max = 64), pattern(r"^[A-Za-z0-9_-]+$"))
    )]
    pub id: String,
    pub model: String,
    /// Session tick count at which this state was produced.
    pub tick: u64,
    /// This ship's own tick count, contiguous from 0 at its creation.
    pub seq: u64,
    pub sim_time_s: f64,
    pub wall_time_unix_ms: u64,
    pub lat_deg: f64,
    pub lon_deg: f64,
    /// North of the session origin.
    pub x_m: f64,
    /// East of the session origin.
    pub y_m: f64,
    /// True heading, 0 ≤ h < 360.
    pub heading_deg: f64,
    /// Surge velocity through the water (forward positive).
    pub u_mps: f64,
    /// Sway velocity through the water (starboard positive), at the model's origin.
    pub v_mps: f64,
    /// Yaw rate (starboard turn positive).
    pub r_degps: f64,
    /// Speed through the water, √(u² + v²).
    pub speed_mps: f64,
    /// Speed over the ground in knots.
    pub sog_kn: f64,
    /// Course over the ground, 0 ≤ c < 360.
    pub cog_deg: f64,
    /// Drift angle β = atan2(−v, u): positive when the ship moves to port of its heading.
    pub drift_deg: f64,
    /// Speed through the water in knots (differs from `sog_kn` in a current).
    #[serde(default)]
    pub stw_kn: f64,
    /// The wind the ship feels: the true wind less its velocity over the ground.
    #[serde(default)]
    pub apparent_wind_speed_mps: f64,
    /// Where the apparent wind comes from, relative to the bow, degrees in (−180, 180]:
    /// 0 ahead, 90 from starboard, −90 from port.
    #[serde(default)]
    pub apparent_wind_angle_deg: f64,
    pub rudder_deg: f64,
    pub rudder_order_deg: f64,
    pub rps: f64,
    pub rps_order: f64,
    /// `ok`, or `frozen` once the physics produced a non-finite state for this ship.
    pub status: ShipStatus,
    /// The heading-hold autopilot: engaged or not, and the heading it holds.
    #[serde(default)]
    pub autopilot: AutopilotStatus,
}

impl ShipState {
    /// A ship of `model` at the session origin, at rest, heading north, at tick 0: the
    /// neutral state to build others from with struct-update syntax.
    pub fn at_rest(id: &str, model: &str) -> Self {
        ShipState {
            id: id.to_owned(),
            model: model.to_owned(),
            tick: 0,
            seq: 0,
            sim_time_s: 0.0,
            wall_time_unix_ms: 0,
            lat_deg: 0.0,
            lon_deg: 0.0,
            x_m: 0.0,
            y_m: 0.0,
            heading_deg: 0.0,
            u_mps: 0.0,
            v_mps: 0.0,
            r_degps: 0.0,
            speed_mps: 0.0,
            sog_kn: 0.0,
            cog_deg: 0.0,
            drift_deg: 0.0,
            stw_kn: 0.0,
            apparent_wind_speed_mps: 0.0,
            apparent_wind_angle_deg: 0.0,
            rudder_deg: 0.0,
            rudder_order_deg: 0.0,
            rps: 0.0,
            rps_order: 0.0,
            status: ShipStatus::Ok,
            autopilot: AutopilotStatus::default(),
        }
    }
}

/// One sample on `{prefix}/fleet/state`: states of the ships beyond the per-ship state
/// keys at one tick (a tick's fleet may take several samples). The server writes it
/// without building this value; the type is its contract and its schema.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct FleetStates {
    pub tick: u64,
    pub sim_time_s: f64,
    pub states: Vec<ShipState>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "snake_case")]
pub enum ShipStatus {
    #[default]
    Ok,
    /// The physics produced a non-finite state; the ship holds its last good state.
    Frozen,
    /// Held aground after a grounding (issue 21) until the instructor re-places it.
    Aground,
}

/// A helm order: body of `POST /api/v1/ships/{id}/helm` and payload of
/// `{prefix}/ships/{id}/helm`. Omitted fields leave that order unchanged.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct HelmOrder {
    /// Rudder order, degrees, positive to starboard, within the model's ±`max_rudder_deg`
    /// (`GET /api/v1/models`; beyond: 422 `out_of_range`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rudder_deg: Option<f64>,
    /// Propeller revolutions order, revolutions per second, negative astern, within the
    /// model's `rps_max_astern` … `rps_max_ahead`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rps: Option<f64>,
}

/// Reply to an accepted helm order (HTTP 202, or a Zenoh query reply).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct HelmAck {
    pub id: String,
    /// The order as accepted: `heading_deg` when it engaged the autopilot.
    pub order: HelmCommand,
    /// The session tick at whose start the order takes effect.
    pub applied_tick: u64,
}

/// Where an order came from; recorded with every order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "snake_case")]
pub enum OrderSource {
    Http,
    Zenoh,
    /// Given by the session itself: the scenario, or a scripted manoeuvre's runner.
    Scenario,
}

/// What the recorder writes on `/ships/{id}/helm` for every order received, accepted or not.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct HelmRecord {
    pub id: String,
    pub source: OrderSource,
    pub order: HelmOrder,
    /// The telegraph position ordered, when the order was given by telegraph (`order.rps`
    /// is then its revolutions).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub telegraph: Option<Telegraph>,
    pub accepted: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<ErrorDetail>,
    /// The tick during which the order arrived (the last tick completed when it arrived).
    pub received_tick: u64,
    /// The tick at whose start the order was applied; absent if it was rejected.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub applied_tick: Option<u64>,
    pub sim_time_s: f64,
    pub wall_time_unix_ms: u64,
}

/// Body of `POST /api/v1/ships`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct CreateShip {
    /// The new ship's id; omitted: the server picks one from the model's.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(
        feature = "schema",
        schemars(length(min = 1, max = 64), pattern(r"^[A-Za-z0-9_-]+$"))
    )]
    pub id: Option<String>,
    /// A model id of `GET /api/v1/models` (another: 404 `unknown_model`).
    pub model: String,
    /// Latitude, degrees north, [−90, 90]; omitted: the session origin.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "schema", schemars(range(min = -90, max = 90)))]
    pub lat_deg: Option<f64>,
    /// Longitude, degrees east, [−180, 180]; omitted: the session origin.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "schema", schemars(range(min = -180, max = 180)))]
    pub lon_deg: Option<f64>,
    /// True heading, [0, 360); omitted: north.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "schema", schemars(range(min = 0), extend("exclusiveMaximum" = 360)))]
    pub heading_deg: Option<f64>,
    /// Initial speed ahead through the water, at most 1.5 × the model's full-ahead
    /// steady speed (a per-model limit: 422 `out_of_range` beyond); omitted means at rest.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "schema", schemars(range(min = 0)))]
    pub speed_mps: Option<f64>,
    /// Initial revolutions and revolutions order, within the model's engine range
    /// (`rps_max_astern` … `rps_max_ahead` of `GET /api/v1/models`); omitted means engine
    /// stopped.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rps: Option<f64>,
    /// The ship's AIS identity (9 digits); omitted: one derived from the id (not a real
    /// assignment, see docs/nmea.md).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(
        feature = "schema",
        schemars(range(min = 100_000_000, max = 999_999_999))
    )]
    pub mmsi: Option<u32>,
    /// Ship name for AIS (up to 20 characters of the AIS alphabet: letters, digits, space
    /// and ASCII punctuation); omitted: the id.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(
        feature = "schema",
        schemars(length(max = 20), pattern(r"^[\x20-\x5Fa-z]*$"))
    )]
    pub name: Option<String>,
    /// Call sign for AIS (up to 7 characters of the AIS alphabet); omitted: not available.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(
        feature = "schema",
        schemars(length(max = 7), pattern(r"^[\x20-\x5Fa-z]*$"))
    )]
    pub call_sign: Option<String>,
}

/// One entry of `GET /api/v1/models`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct ModelInfo {
    pub id: String,
    pub name: String,
    /// `paper` (Esso Osaka model of the paper) or `mmg-standard`.
    pub family: String,
    pub length_m: f64,
    /// Length overall: the ship file's `length_overall_m`, else `length_m`.
    pub length_overall_m: f64,
    pub beam_m: f64,
    /// Draught at the particulars' loading, metres.
    pub draught_m: f64,
    /// Block coefficient C_B = ∇ / (L B T), as the squat is computed with.
    pub block_coefficient: f64,
    pub approach_speed_mps: f64,
    pub approach_rps: f64,
    pub max_rudder_deg: f64,
    pub rudder_rate_degps: f64,
    pub rps_max_ahead: f64,
    pub rps_max_astern: f64,
    /// The engine telegraph's positions and their revolutions, ahead to astern; empty
    /// for a model without an engine telegraph (the model scales).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub telegraph: Vec<TelegraphStep>,
}

/// The error body every transport returns: `{"error":{"code","message","field"?}}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct ErrorBody {
    pub error: ErrorDetail,
}

#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct ErrorDetail {
    /// Machine-readable: `malformed_json`, `unknown_ship`, `out_of_range`, ...
    pub code: String,
    pub message: String,
    /// The request field at fault, where there is one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub field: Option<String>,
}

impl ErrorBody {
    pub fn new(code: impl Into<String>, message: impl Into<String>, field: Option<&str>) -> Self {
        ErrorBody {
            error: ErrorDetail {
                code: code.into(),
                message: message.into(),
                field: field.map(str::to_owned),
            },
        }
    }
}

/// A ship event on `{prefix}/ships/{id}/events`: rejected orders, freezes, removals,
/// groundings and collisions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct ShipEvent {
    pub id: String,
    pub kind: ShipEventKind,
    pub message: String,
    pub tick: u64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<ErrorDetail>,
    /// What a contact event measured (`grounded`: position, time, speed at contact;
    /// `collision`: the other ship, relative speed, contact point). Absent for the older
    /// kinds, so their records are unchanged.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub detail: Option<serde_json::Value>,
}

/// An instructor's (or the session's own) action, recorded on `/session/events`: pause
/// and resume, time scale, environment, placing, adding and removing ships, scripted
/// manoeuvres. Enough to re-simulate a session from its recording.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct SessionEvent {
    /// The tick at whose start the action took effect.
    pub tick: u64,
    pub sim_time_s: f64,
    pub wall_time_unix_ms: u64,
    /// Who did it: a token's name, or `local` where no tokens are configured.
    pub author: String,
    /// `pause`, `resume`, `time_scale`, `environment`, `place_ship`, `create_ship`, ...
    pub kind: SessionEventKind,
    /// The action's own parameters (e.g. the new environment, the ship's new position).
    pub detail: serde_json::Value,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ship_ids() {
        assert!(is_valid_ship_id("ship_1-A"));
        assert!(is_valid_ship_id(&"a".repeat(64)));
        assert!(!is_valid_ship_id(&"a".repeat(65)));
        assert!(!is_valid_ship_id(""));
        assert!(!is_valid_ship_id("a/b"));
        assert!(!is_valid_ship_id("a*"));
        assert!(!is_valid_ship_id("é"));
    }

    #[test]
    fn helm_order_rejects_unknown_fields() {
        let ok: HelmOrder = serde_json::from_str(r#"{"rudder_deg": -35}"#).unwrap();
        assert_eq!(ok.rudder_deg, Some(-35.0));
        assert_eq!(ok.rps, None);
        assert!(serde_json::from_str::<HelmOrder>(r#"{"ruder_deg": 5}"#).is_err());
    }

    #[test]
    fn error_body_shape() {
        let e = ErrorBody::new("out_of_range", "too big", Some("rudder_deg"));
        let v = serde_json::to_value(&e).unwrap();
        assert_eq!(v["error"]["field"], "rudder_deg");
        let e = ErrorBody::new("unknown_ship", "no", None);
        let v = serde_json::to_value(&e).unwrap();
        assert!(v["error"].get("field").is_none());
    }
}
