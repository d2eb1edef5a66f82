//! Ship states in the shape of Foxglove's well-known schemas, for its Map panel.
//!
//! `foxglove.LocationFix` draws one track per ship channel; `foxglove.GeoJSON` draws the
//! fleet beyond the per-ship channel limit as points. The structs borrow from the state so
//! serialising a tick allocates nothing but the output buffer.

use client_proto::ShipState;
use serde::Serialize;

use super::json_seq::Seq;

const KNOTS_TO_MPS: f64 = 1852.0 / 3600.0;

#[derive(Serialize)]
pub struct Time {
    pub sec: u64,
    pub nsec: u32,
}

impl Time {
    pub fn from_ns(ns: u64) -> Self {
        Time {
            sec: ns / 1_000_000_000,
            nsec: (ns % 1_000_000_000) as u32,
        }
    }
}

#[derive(Serialize)]
struct Vector3 {
    x: f64,
    y: f64,
    z: f64,
}

/// `foxglove.LocationFix`, with the optional `heading` and `velocity` filled in.
#[derive(Serialize)]
pub struct LocationFix<'a> {
    timestamp: Time,
    frame_id: &'a str,
    latitude: f64,
    longitude: f64,
    altitude: f64,
    position_covariance: [f64; 9],
    /// 0 = unknown: the simulation has no position error model.
    position_covariance_type: u8,
    /// Radians clockwise from north, as the schema wants.
    heading: f64,
    /// Over the ground, East-North-Up.
    velocity: Vector3,
}

impl<'a> LocationFix<'a> {
    pub fn of(state: &'a ShipState, log_time_ns: u64) -> Self {
        let sog_mps = state.sog_kn * KNOTS_TO_MPS;
        let (sin_cog, cos_cog) = libm::sincos(state.cog_deg.to_radians());
        LocationFix {
            timestamp: Time::from_ns(log_time_ns),
            frame_id: &state.id,
            latitude: state.lat_deg,
            longitude: state.lon_deg,
            altitude: 0.0,
            position_covariance: [0.0; 9],
            position_covariance_type: 0,
            heading: state.heading_deg.to_radians(),
            velocity: Vector3 {
                x: sog_mps * sin_cog,
                y: sog_mps * cos_cog,
                z: 0.0,
            },
        }
    }
}

/// A GeoJSON FeatureCollection of the ships' positions (the text inside `foxglove.GeoJSON`).
pub struct FeatureCollection<'a> {
    pub states: &'a [ShipState],
    pub indices: &'a [usize],
}

#[derive(Serialize)]
struct Feature<'a> {
    r#type: &'static str,
    geometry: Point,
    properties: Properties<'a>,
}

#[derive(Serialize)]
struct Point {
    r#type: &'static str,
    /// GeoJSON order: longitude first.
    coordinates: [f64; 2],
}

#[derive(Serialize)]
struct Properties<'a> {
    /// The Map panel labels features with `name`.
    name: &'a str,
    model: &'a str,
    heading_deg: f64,
    sog_kn: f64,
    cog_deg: f64,
}

impl Serialize for FeatureCollection<'_> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let features = self.indices.iter().map(|&i| {
            let s = &self.states[i];
            Feature {
                r#type: "Feature",
                geometry: Point {
                    r#type: "Point",
                    coordinates: [s.lon_deg, s.lat_deg],
                },
                properties: Properties {
                    name: &s.id,
                    model: &s.model,
                    heading_deg: s.heading_deg,
                    sog_kn: s.sog_kn,
                    cog_deg: s.cog_deg,
                },
            }
        });
        let mut collection = serializer.serialize_struct("FeatureCollection", 2)?;
        collection.serialize_field("type", "FeatureCollection")?;
        collection.serialize_field("features", &Seq::new(features))?;
        collection.end()
    }
}

/// `foxglove.GeoJSON`: the collection as a string.
#[derive(Serialize)]
pub struct GeoJson<'a> {
    pub geojson: &'a str,
}

/// Appends to `out` the `foxglove.GeoJSON` message of `collection`, the bytes
/// `serde_json` writes for [`GeoJson`] of its text, in one pass: the collection is written
/// straight into the string, escaped as it goes. Why: written first and then escaped as a
/// string, a 19 000-ship collection was two passes over ~2 MB each second, ~1.4 % of the
/// server's CPU at 20 000 ships (perf, docs/performance.md session 21).
pub fn geojson_message(out: &mut Vec<u8>, collection: &impl Serialize) -> serde_json::Result<()> {
    out.extend_from_slice(br#"{"geojson":""#);
    serde_json::to_writer(StringEscaped(&mut *out), collection)?;
    out.extend_from_slice(br#""}"#);
    Ok(())
}

/// Writes JSON text into a JSON string. `serde_json` never writes a control character
/// raw (it escapes those inside strings, and has none outside them), so a quote and a
/// backslash are all that a string of its output needs escaped, as `serde_json` escapes
/// them.
struct StringEscaped<'a>(&'a mut Vec<u8>);

impl std::io::Write for StringEscaped<'_> {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        let mut rest = bytes;
        while let Some(k) = rest.iter().position(|&b| b == b'"' || b == b'\\') {
            self.0.extend_from_slice(&rest[..k]);
            self.0.extend_from_slice(&[b'\\', rest[k]]);
            rest = &rest[k + 1..];
        }
        self.0.extend_from_slice(rest);
        Ok(bytes.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use serde_json::Value;

    pub(crate) fn state(id: &str, lat: f64, lon: f64) -> ShipState {
        let mut v: Value =
            serde_json::from_str(&crate::recorder::schemas::ship_state_json()).unwrap();
        // Build a state from the schema's required list so the test tracks the struct.
        let fields = v["required"].take();
        let mut obj = serde_json::Map::new();
        for f in fields.as_array().unwrap() {
            let name = f.as_str().unwrap();
            let value = match name {
                "id" => Value::from(id),
                "model" => Value::from("kvlcc2"),
                "status" => Value::from("ok"),
                "autopilot" => serde_json::json!({"engaged": false}),
                "tick" | "seq" | "wall_time_unix_ms" => Value::from(0u64),
                "lat_deg" => Value::from(lat),
                "lon_deg" => Value::from(lon),
                "sog_kn" => Value::from(10.0),
                "cog_deg" => Value::from(90.0),
                "heading_deg" => Value::from(180.0),
                _ => Value::from(0.0),
            };
            obj.insert(name.to_owned(), value);
        }
        serde_json::from_value(Value::Object(obj)).unwrap()
    }

    #[test]
    fn location_fix_fields() {
        let s = state("a", 35.0, 139.0);
        let v = serde_json::to_value(LocationFix::of(&s, 1_500_000_000)).unwrap();
        assert_eq!(v["timestamp"]["sec"], 1);
        assert_eq!(v["timestamp"]["nsec"], 500_000_000);
        assert_eq!(v["latitude"], 35.0);
        assert!((v["heading"].as_f64().unwrap() - std::f64::consts::PI).abs() < 1e-12);
        // Course 090: all of the speed is eastward.
        assert!((v["velocity"]["x"].as_f64().unwrap() - 10.0 * KNOTS_TO_MPS).abs() < 1e-9);
        assert!(v["velocity"]["y"].as_f64().unwrap().abs() < 1e-9);
    }

    #[test]
    fn feature_collection_is_geojson() {
        let states = [state("a", 1.0, 2.0), state("b", 3.0, 4.0)];
        let text = serde_json::to_string(&FeatureCollection {
            states: &states,
            indices: &[1],
        })
        .unwrap();
        let v: Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["type"], "FeatureCollection");
        assert_eq!(v["features"].as_array().unwrap().len(), 1);
        assert_eq!(v["features"][0]["geometry"]["coordinates"][0], 4.0);
        assert_eq!(v["features"][0]["properties"]["name"], "b");
    }

    #[test]
    fn the_geojson_message_is_the_escaped_collection_in_one_pass() {
        let ids = [
            "plain",
            "quote\"d",
            "back\\slash",
            "new\nline\ttab",
            "Kōbe-丸",
            "\u{7f}",
        ];
        let states: Vec<ShipState> = ids
            .iter()
            .enumerate()
            .map(|(k, id)| state(id, 35.0 + k as f64 * 1e-3, -139.5))
            .collect();
        let indices: Vec<usize> = (0..states.len()).collect();
        let collection = FeatureCollection {
            states: &states,
            indices: &indices,
        };
        let text = serde_json::to_string(&collection).unwrap();
        let two_passes = serde_json::to_vec(&GeoJson { geojson: &text }).unwrap();
        let mut one_pass = b"kept".to_vec();
        geojson_message(&mut one_pass, &collection).unwrap();
        assert_eq!(&one_pass[..4], b"kept", "appended");
        assert_eq!(one_pass[4..], two_passes[..]);
        let v: Value = serde_json::from_slice(&one_pass[4..]).unwrap();
        let inner: Value = serde_json::from_str(v["geojson"].as_str().unwrap()).unwrap();
        assert_eq!(inner["features"][1]["properties"]["name"], "quote\"d");
        assert_eq!(inner["features"][3]["properties"]["name"], "new\nline\ttab");
    }
}
