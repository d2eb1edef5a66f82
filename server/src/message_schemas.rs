//! The JSON Schemas (2020-12) of the wire messages, generated from the `client-proto`
//! types: published at `GET /api/v1/schemas/{name}` for bridges written in other
//! languages, and embedded in every recording as its channels' schemas.
//!
//! Each schema is self-contained (its nested types under `$defs`). A message the server
//! only writes (a state, an event, an acknowledgement) is described as it is written
//! (schemars' serialize contract: every field that is always present is required); a
//! message the server reads (a helm order, an environment) as it may be sent (optional
//! fields optional, unknown fields refused).

use client_proto::{
    CpaReply, CpaTable, CreateShip, Environment, EnvironmentRecord, EnvironmentReply, ErrorBody,
    FleetStates, FleetSummary, GridAnchor, Health, HelmAck, HelmCommand, HelmOrder, HelmRecord,
    ManoeuvreSpec, ManoeuvreStatus, ModelInfo, NmeaOutput, NmeaOutputSpec, PlaceReply, PlaceShip,
    ProcessStatus, ScheduledClockChange, SessionEvent, ShipDirectory, ShipEvent, ShipState,
    SimStatus, SimUpdate, StationsInfo, StreamEvent,
};
use schemars::generate::SchemaSettings;
use schemars::JsonSchema;
use serde_json::Value;

/// Which way a message goes, and so which of its schemas is published.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// The server reads it (requests, puts).
    Received,
    /// The server writes it (states, replies, records).
    Sent,
}

type Make = fn(Direction) -> Value;

fn make<T: JsonSchema>(direction: Direction) -> Value {
    let settings = SchemaSettings::draft2020_12();
    let settings = match direction {
        Direction::Received => settings.for_deserialize(),
        Direction::Sent => settings.for_serialize(),
    };
    settings
        .into_generator()
        .into_root_schema_for::<T>()
        .to_value()
}

/// Every published message: name, direction, where it travels.
pub const MESSAGES: &[(&str, Direction, &str, Make)] = &[
    (
        "ShipState",
        Direction::Sent,
        "zenoh `{prefix}/ships/{id}/state`; HTTP ship reads; MCAP `/ships/{id}/state`",
        make::<ShipState>,
    ),
    (
        "FleetStates",
        Direction::Sent,
        "zenoh `{prefix}/fleet/state` (the ships beyond `per_ship_state_keys`)",
        make::<FleetStates>,
    ),
    (
        "HelmCommand",
        Direction::Received,
        "zenoh `{prefix}/ships/{id}/helm` (put, or get payload); HTTP helm body",
        make::<HelmCommand>,
    ),
    (
        "HelmAck",
        Direction::Sent,
        "zenoh helm get reply; HTTP helm 202",
        make::<HelmAck>,
    ),
    (
        "HelmOrder",
        Direction::Received,
        "the plain helm order (no autopilot)",
        make::<HelmOrder>,
    ),
    (
        "HelmRecord",
        Direction::Sent,
        "MCAP `/ships/{id}/helm`",
        make::<HelmRecord>,
    ),
    (
        "ShipEvent",
        Direction::Sent,
        "zenoh `{prefix}/ships/{id}/events`; MCAP `/ships/{id}/events`",
        make::<ShipEvent>,
    ),
    (
        "ErrorBody",
        Direction::Sent,
        "every error: HTTP 4xx/5xx bodies, zenoh reply_err payloads",
        make::<ErrorBody>,
    ),
    (
        "Environment",
        Direction::Received,
        "zenoh `{prefix}/environment` put; HTTP PUT environment body",
        make::<Environment>,
    ),
    (
        "EnvironmentReply",
        Direction::Sent,
        "zenoh `{prefix}/environment` get reply; HTTP environment replies",
        make::<EnvironmentReply>,
    ),
    (
        "EnvironmentRecord",
        Direction::Sent,
        "MCAP `/session/environment`",
        make::<EnvironmentRecord>,
    ),
    (
        "SessionEvent",
        Direction::Sent,
        "MCAP `/session/events`",
        make::<SessionEvent>,
    ),
    (
        "GridAnchor",
        Direction::Sent,
        "zenoh `{prefix}/session/clock` get reply",
        make::<GridAnchor>,
    ),
    (
        "ScheduledClockChange",
        Direction::Sent,
        "zenoh `{prefix}/session/clock` put",
        make::<ScheduledClockChange>,
    ),
    (
        "ProcessStatus",
        Direction::Sent,
        "zenoh `{prefix}/processes/{process}/status`",
        make::<ProcessStatus>,
    ),
    (
        "ShipDirectory",
        Direction::Sent,
        "zenoh `{prefix}/directory/{process}` put and get reply",
        make::<ShipDirectory>,
    ),
    (
        "CreateShip",
        Direction::Received,
        "HTTP POST ships body",
        make::<CreateShip>,
    ),
    (
        "PlaceShip",
        Direction::Received,
        "HTTP PUT ship body",
        make::<PlaceShip>,
    ),
    (
        "PlaceReply",
        Direction::Sent,
        "HTTP PUT ship reply",
        make::<PlaceReply>,
    ),
    (
        "SimUpdate",
        Direction::Received,
        "HTTP PUT sim body",
        make::<SimUpdate>,
    ),
    (
        "SimStatus",
        Direction::Sent,
        "HTTP sim replies",
        make::<SimStatus>,
    ),
    (
        "ManoeuvreSpec",
        Direction::Received,
        "HTTP manoeuvre start body",
        make::<ManoeuvreSpec>,
    ),
    (
        "ManoeuvreStatus",
        Direction::Sent,
        "HTTP manoeuvre replies",
        make::<ManoeuvreStatus>,
    ),
    (
        "ModelInfo",
        Direction::Sent,
        "HTTP models list entries",
        make::<ModelInfo>,
    ),
    ("Health", Direction::Sent, "HTTP /health", make::<Health>),
    (
        "FleetSummary",
        Direction::Sent,
        "HTTP GET /api/v1/fleet; the stream's `fleet` event",
        make::<FleetSummary>,
    ),
    (
        "StreamEvent",
        Direction::Sent,
        "the stream's `event` event (GET /api/v1/stream)",
        make::<StreamEvent>,
    ),
    (
        "StationsInfo",
        Direction::Sent,
        "HTTP GET /api/v1/stations",
        make::<StationsInfo>,
    ),
    (
        "NmeaOutputSpec",
        Direction::Received,
        "HTTP POST /api/v1/nmea body; a `[[nmea]]` config entry",
        make::<NmeaOutputSpec>,
    ),
    (
        "NmeaOutput",
        Direction::Sent,
        "HTTP POST /api/v1/nmea reply; GET /api/v1/nmea entries",
        make::<NmeaOutput>,
    ),
    (
        "CpaTable",
        Direction::Sent,
        "MCAP `/session/cpa`; the stations' stream `cpa` event",
        make::<CpaTable>,
    ),
    (
        "CpaReply",
        Direction::Sent,
        "zenoh `{prefix}/ships/{id}/cpa`; HTTP GET /api/v1/ships/{id}/cpa",
        make::<CpaReply>,
    ),
];

/// The schema of message `name`, titled `wheelhouse.{name}`; `None` if there is none.
pub fn schema(name: &str) -> Option<Value> {
    let &(name, direction, travels, make) = MESSAGES.iter().find(|(n, ..)| *n == name)?;
    let mut schema = make(direction);
    schema["title"] = Value::String(format!("wheelhouse.{name}"));
    if schema.get("description").is_none() {
        schema["description"] = Value::String(format!("Wheelhouse {name}: {travels}"));
    }
    Some(schema)
}

/// The names of every published schema.
pub fn names() -> impl Iterator<Item = &'static str> {
    MESSAGES.iter().map(|(n, ..)| *n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_message_has_a_titled_self_contained_schema() {
        for name in names() {
            let s = schema(name).unwrap();
            assert_eq!(s["title"], format!("wheelhouse.{name}"));
            assert_eq!(s["$schema"], "https://json-schema.org/draft/2020-12/schema");
            let text = s.to_string();
            for r in text.split("\"$ref\":\"").skip(1) {
                assert!(r.starts_with("#/$defs/"), "{name}: {r}");
            }
        }
        assert!(schema("Nope").is_none());
    }

    #[test]
    fn received_messages_refuse_unknown_fields_and_sent_ones_require_theirs() {
        let helm = schema("HelmCommand").unwrap();
        assert_eq!(helm["additionalProperties"], false);
        let state = schema("ShipState").unwrap();
        let required = state["required"].as_array().unwrap();
        // `stw_kn` has a serde default (optional to read) but is always written.
        assert!(required.iter().any(|r| r == "stw_kn"), "{required:?}");
    }
}
