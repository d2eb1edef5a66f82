//! The JSON schemas a recording embeds, one per kind of message it holds.
//!
//! Every channel is `json` with a `jsonschema` schema, so a recording explains itself to any
//! MCAP reader, and Foxglove recognises the `foxglove.*` ones by name (the Map panel draws
//! `foxglove.LocationFix` and `foxglove.GeoJSON`). The `wheelhouse.*` schemas are generated from
//! the `client-proto` types (`crate::message_schemas`); a test checks them against what serde
//! writes.
//! The `foxglove.*` files are copied unchanged from `@foxglove/schemas` (see schemas/README.md).

use serde_json::{json, Value};

pub const SHIP_STATE: &str = "wheelhouse.ShipState";
pub const HELM_RECORD: &str = "wheelhouse.HelmRecord";
pub const SHIP_EVENT: &str = "wheelhouse.ShipEvent";
pub const FLEET_STATE: &str = client_proto::fleet_proto::FLEET_STATE;
pub const LOCATION_FIX: &str = "foxglove.LocationFix";
pub const GEOJSON: &str = "foxglove.GeoJSON";
pub const FRAME_TRANSFORMS: &str = "foxglove.FrameTransforms";
pub const SCENE_UPDATE: &str = "foxglove.SceneUpdate";
pub const LOG: &str = "foxglove.Log";
pub const SESSION_EVENT: &str = "wheelhouse.SessionEvent";
pub const ENVIRONMENT_RECORD: &str = "wheelhouse.EnvironmentRecord";
pub const CPA_TABLE: &str = "wheelhouse.CpaTable";

/// Schema encoding of every schema here.
pub const ENCODING: &str = "jsonschema";
/// Message encoding of every channel but a protobuf `/fleet/state`.
pub const MESSAGE_ENCODING: &str = "json";
/// The schema and message encoding of `/fleet/state` in protobuf (`[recording]
/// fleet_encoding`), as MCAP's well-known encodings name it.
pub const PROTOBUF: &str = "protobuf";

pub const LOCATION_FIX_JSON: &str = include_str!("schemas/foxglove.LocationFix.json");
pub const GEOJSON_JSON: &str = include_str!("schemas/foxglove.GeoJSON.json");
pub const FRAME_TRANSFORMS_JSON: &str = include_str!("schemas/foxglove.FrameTransforms.json");
pub const SCENE_UPDATE_JSON: &str = include_str!("schemas/foxglove.SceneUpdate.json");
pub const LOG_JSON: &str = include_str!("schemas/foxglove.Log.json");

/// A generated `wheelhouse.*` schema, as text.
fn generated(name: &str) -> String {
    crate::message_schemas::schema(name)
        .unwrap_or_else(|| panic!("no message schema {name}"))
        .to_string()
}

pub fn ship_state_json() -> String {
    generated("ShipState")
}
pub fn helm_record_json() -> String {
    generated("HelmRecord")
}
pub fn ship_event_json() -> String {
    generated("ShipEvent")
}
pub fn session_event_json() -> String {
    generated("SessionEvent")
}
pub fn environment_record_json() -> String {
    generated("EnvironmentRecord")
}
pub fn cpa_table_json() -> String {
    generated("CpaTable")
}

/// Every schema a recording embeds, by name (the fleet state's is built).
pub fn all() -> Vec<(&'static str, String)> {
    vec![
        (SHIP_STATE, ship_state_json()),
        (HELM_RECORD, helm_record_json()),
        (SHIP_EVENT, ship_event_json()),
        (FLEET_STATE, fleet_state_json()),
        (LOCATION_FIX, LOCATION_FIX_JSON.to_owned()),
        (GEOJSON, GEOJSON_JSON.to_owned()),
        (FRAME_TRANSFORMS, FRAME_TRANSFORMS_JSON.to_owned()),
        (SCENE_UPDATE, SCENE_UPDATE_JSON.to_owned()),
        (LOG, LOG_JSON.to_owned()),
        (SESSION_EVENT, session_event_json()),
        (ENVIRONMENT_RECORD, environment_record_json()),
        (CPA_TABLE, cpa_table_json()),
    ]
}

/// The schema of a `/fleet/state` message: one tick's states of the ships beyond the
/// per-ship channel limit. Built from the ShipState schema so the two always agree.
pub fn fleet_state_json() -> String {
    let mut ship_state: Value =
        serde_json::from_str(&ship_state_json()).expect("the ShipState schema is JSON");
    // The state's nested types move to the root, where its `#/$defs/...` references look.
    let defs = ship_state
        .as_object_mut()
        .and_then(|s| {
            s.remove("$schema");
            s.remove("$defs")
        })
        .unwrap_or_else(|| json!({}));
    json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$defs": defs,
        "title": FLEET_STATE,
        "description": "One tick's states of every ship recorded on the fleet channels",
        "type": "object",
        "properties": {
            "tick": { "type": "integer", "minimum": 0, "description": "Session tick" },
            "sim_time_s": { "type": "number", "description": "Simulated time, seconds" },
            "wall_time_unix_ms": { "type": "integer", "minimum": 0, "description": "Wall-clock time the tick completed, Unix milliseconds" },
            "states": { "type": "array", "items": ship_state }
        },
        "required": ["tick", "sim_time_s", "wall_time_unix_ms", "states"],
        "additionalProperties": false
    })
    .to_string()
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeSet;

    use client_proto::{ErrorDetail, HelmOrder, HelmRecord, OrderSource, ShipEvent, ShipState};

    use super::*;
    use client_proto::{SessionEventKind, ShipEventKind};

    fn keys(value: &Value) -> BTreeSet<String> {
        value.as_object().unwrap().keys().cloned().collect()
    }

    fn schema(text: &str) -> (BTreeSet<String>, BTreeSet<String>) {
        let schema: Value = serde_json::from_str(text).unwrap();
        let schema = resolve(&schema, &schema);
        let properties = keys(&schema["properties"]);
        let required = schema["required"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap().to_owned())
            .collect();
        (properties, required)
    }

    /// `schema` itself, or the definition its `$ref` names (within `root`).
    fn resolve(root: &Value, schema: &Value) -> Value {
        match schema.get("$ref").and_then(Value::as_str) {
            Some(r) => root.pointer(r.strip_prefix('#').unwrap()).unwrap().clone(),
            None => schema.clone(),
        }
    }

    /// The schema lists exactly the fields of `full` and requires exactly those of `minimal`.
    fn assert_matches(text: &str, full: Value, minimal: Value) {
        let (properties, required) = schema(text);
        assert_eq!(properties, keys(&full));
        assert_eq!(required, keys(&minimal));
    }

    fn state() -> ShipState {
        ShipState {
            tick: 1,
            sim_time_s: 0.1,
            wall_time_unix_ms: 1,
            lat_deg: 1.0,
            lon_deg: 2.0,
            ..ShipState::at_rest("a", "kvlcc2")
        }
    }

    #[test]
    fn ship_state_schema_matches_serde() {
        let v = serde_json::to_value(state()).unwrap();
        assert_matches(&ship_state_json(), v.clone(), v);
    }

    #[test]
    fn helm_record_schema_matches_serde() {
        let mut record = HelmRecord {
            id: "a".into(),
            source: OrderSource::Zenoh,
            order: HelmOrder {
                rudder_deg: Some(1.0),
                rps: Some(2.0),
            },
            telegraph: Some(client_proto::Telegraph::HalfAhead),
            accepted: false,
            error: Some(ErrorDetail {
                code: "c".into(),
                message: "m".into(),
                field: Some("f".into()),
            }),
            received_tick: 1,
            applied_tick: Some(2),
            sim_time_s: 0.1,
            wall_time_unix_ms: 1,
        };
        let full = serde_json::to_value(&record).unwrap();
        let helm: Value = serde_json::from_str(&helm_record_json()).unwrap();
        let order = resolve(&helm, &helm["properties"]["order"]);
        let order_properties = keys(&order["properties"]);
        assert_eq!(order_properties, keys(&full["order"]));
        record.error = None;
        record.applied_tick = None;
        record.telegraph = None;
        assert_matches(
            &helm_record_json(),
            full,
            serde_json::to_value(&record).unwrap(),
        );
    }

    #[test]
    fn ship_event_schema_matches_serde() {
        let mut event = ShipEvent {
            id: "a".into(),
            kind: ShipEventKind::OrderRejected,
            message: "m".into(),
            tick: 3,
            error: Some(ErrorDetail {
                code: "c".into(),
                message: "m".into(),
                field: None,
            }),
            detail: Some(json!({"x_m": 1.0})),
        };
        let full = serde_json::to_value(&event).unwrap();
        event.error = None;
        event.detail = None;
        assert_matches(
            &ship_event_json(),
            full,
            serde_json::to_value(&event).unwrap(),
        );
    }

    #[test]
    fn foxglove_schemas_are_the_official_ones() {
        let fix: Value = serde_json::from_str(LOCATION_FIX_JSON).unwrap();
        assert_eq!(fix["title"], LOCATION_FIX);
        let geojson: Value = serde_json::from_str(GEOJSON_JSON).unwrap();
        assert_eq!(geojson["title"], GEOJSON);
        for (name, text) in [
            (FRAME_TRANSFORMS, FRAME_TRANSFORMS_JSON),
            (SCENE_UPDATE, SCENE_UPDATE_JSON),
            (LOG, LOG_JSON),
        ] {
            let schema: Value = serde_json::from_str(text).unwrap();
            assert_eq!(schema["title"], name);
            assert_eq!(
                schema["$comment"],
                "Generated by https://github.com/foxglove/foxglove-sdk"
            );
        }
    }

    #[test]
    fn session_event_schema_matches_serde() {
        let event = client_proto::SessionEvent {
            tick: 1,
            sim_time_s: 0.1,
            wall_time_unix_ms: 2,
            author: "local".into(),
            kind: SessionEventKind::Environment,
            detail: serde_json::json!({}),
        };
        let v = serde_json::to_value(event).unwrap();
        assert_matches(&session_event_json(), v.clone(), v);
    }

    #[test]
    fn environment_schema_matches_serde() {
        let spec = crate::physics::EnvironmentSpec::default();
        let v = serde_json::to_value(&spec).unwrap();
        let schema: Value = serde_json::from_str(&environment_record_json()).unwrap();
        let environment = resolve(&schema, &schema["properties"]["environment"]);
        assert_eq!(keys(&environment["properties"]), keys(&v));
    }

    #[test]
    fn fleet_schema_embeds_ship_state() {
        let fleet: Value = serde_json::from_str(&fleet_state_json()).unwrap();
        assert_eq!(fleet["properties"]["states"]["items"]["title"], SHIP_STATE);
        // Every reference of the embedded state resolves from the fleet schema's root.
        let text = fleet.to_string();
        for r in text.split("\"$ref\":\"").skip(1) {
            let pointer = &r[1..r.find('"').unwrap()];
            assert!(fleet.pointer(pointer).is_some(), "{pointer}");
        }
    }
}
