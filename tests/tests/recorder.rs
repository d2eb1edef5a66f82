//! The MCAP recorder, read back with the `mcap` crate: every state of every ship at every
//! tick, every order, the Foxglove channels, the fleet channels beyond the per-ship limit,
//! files cut short by a crash, and a recorder whose directory disappears mid-run.

use std::collections::{BTreeMap, HashMap};
use std::path::Path;
use std::sync::Arc;
use std::time::{Duration, Instant};

use client_proto::{
    ErrorDetail, HelmOrder, HelmRecord, OrderSource, ShipEvent, ShipState, ShipStatus,
};
use mcap::read::Options;
use serde_json::Value;
use wheelhouse::recorder::{self, RecorderSettings, RecorderState, Recording, SessionInfo};
use wheelhouse::sim::frame::TickFrame;
use wheelhouse_tests::scratch_dir;

const STARTED_UNIX_NS: u64 = 1_797_149_350_000_000_000; // 2026-12-13 08:09:10 UTC
const TICK_S: f64 = 0.1;

fn info() -> SessionInfo {
    SessionInfo {
        started_unix_ns: STARTED_UNIX_NS,
        origin_lat_deg: 35.0,
        origin_lon_deg: 139.7,
        tick_hz: 10.0,
        dt_s: 0.05,
        version: "test".into(),
        models: wheelhouse::ships::ShipRegistry::builtin()
            .models()
            .map(|m| m.spec.clone())
            .collect(),
    }
}

fn settings(dir: &Path, per_ship_channel_limit: usize) -> RecorderSettings {
    RecorderSettings {
        enabled: true,
        dir: dir.to_owned(),
        compression: "zstd".into(),
        compression_level: 1,
        chunk_size_bytes: 8 * 1024,
        flush_interval_s: 1.0,
        per_ship_channel_limit,
        message_indexes: true,
        roll_index_bytes: 0,
        fleet_encoding: "protobuf".into(),
    }
}

fn state(id: &str, tick: u64, seq: u64) -> ShipState {
    let t = tick as f64 * TICK_S;
    ShipState {
        id: id.into(),
        model: "kvlcc2".into(),
        tick,
        seq,
        sim_time_s: t,
        wall_time_unix_ms: STARTED_UNIX_NS / 1_000_000 + tick * 100,
        lat_deg: 35.0 + 1e-5 * t,
        lon_deg: 139.7 + 1e-5 * seq as f64,
        x_m: t,
        y_m: 0.0,
        heading_deg: 10.0,
        u_mps: 5.0,
        v_mps: 0.0,
        r_degps: 0.0,
        speed_mps: 5.0,
        sog_kn: 9.7,
        cog_deg: 10.0,
        drift_deg: 0.0,
        stw_kn: 0.0,
        apparent_wind_speed_mps: 0.0,
        apparent_wind_angle_deg: 0.0,
        rudder_deg: 0.0,
        rudder_order_deg: 0.0,
        rps: 1.5,
        rps_order: 1.5,
        status: ShipStatus::Ok,
        autopilot: Default::default(),
    }
}

fn order(id: &str, tick: u64, rudder_deg: f64, source: OrderSource) -> HelmRecord {
    let accepted = rudder_deg.abs() <= 35.0;
    HelmRecord {
        id: id.into(),
        source,
        order: HelmOrder {
            rudder_deg: Some(rudder_deg),
            rps: None,
        },
        telegraph: None,
        accepted,
        error: (!accepted).then(|| ErrorDetail {
            code: "out_of_range".into(),
            message: "rudder beyond 35".into(),
            field: Some("rudder_deg".into()),
        }),
        received_tick: tick,
        applied_tick: accepted.then_some(tick + 1),
        sim_time_s: tick as f64 * TICK_S,
        wall_time_unix_ms: 0,
    }
}

/// The synthetic session: `a` and `b` from the start, `c`, `d`, `e` from tick 5, `b` removed
/// after tick 11, orders from every source (one for a ship that does not exist), events.
struct Script {
    ticks: u64,
    /// (id, first tick, last tick)
    lives: Vec<(&'static str, u64, u64)>,
    orders: usize,
    events: usize,
}

fn script() -> Script {
    Script {
        ticks: 30,
        lives: vec![
            ("a", 0, 29),
            ("b", 0, 11),
            ("c", 5, 29),
            ("d", 5, 29),
            ("e", 5, 29),
        ],
        orders: 5,
        events: 2,
    }
}

fn frames(script: &Script) -> Vec<TickFrame> {
    (0..script.ticks)
        .map(|tick| {
            let states = script
                .lives
                .iter()
                .filter(|(_, first, last)| (*first..=*last).contains(&tick))
                .map(|(id, first, _)| state(id, tick, tick - first))
                .collect();
            let mut frame = TickFrame {
                tick,
                sim_time_s: tick as f64 * TICK_S,
                wall_time_unix_ms: STARTED_UNIX_NS / 1_000_000 + tick * 100,
                states,
                last: tick + 1 == script.ticks,
                ..TickFrame::default()
            };
            match tick {
                3 => {
                    frame.helm.push(order("a", 2, 10.0, OrderSource::Http));
                    frame.helm.push(order("a", 2, 40.0, OrderSource::Zenoh));
                    frame.events.push(ShipEvent {
                        id: "a".into(),
                        kind: client_proto::ShipEventKind::OrderRejected,
                        message: "rudder beyond 35".into(),
                        tick: 3,
                        error: None,
                        detail: None,
                    });
                }
                8 => {
                    frame.helm.push(order("d", 7, -20.0, OrderSource::Zenoh));
                    frame.helm.push(order("ghost", 7, 5.0, OrderSource::Http));
                }
                12 => {
                    frame.removed.push("b".into());
                    frame.events.push(ShipEvent {
                        id: "b".into(),
                        kind: client_proto::ShipEventKind::Removed,
                        message: "removed over HTTP".into(),
                        tick: 12,
                        error: None,
                        detail: None,
                    });
                }
                20 => frame.helm.push(order("c", 19, 35.0, OrderSource::Scenario)),
                _ => {}
            }
            frame
        })
        .collect()
}

struct Read {
    topic: String,
    schema: String,
    sequence: u32,
    log_time: u64,
    publish_time: u64,
    /// The channel's message encoding.
    encoding: String,
    /// The message as JSON: as written, or a protobuf `/fleet/state` decoded into the
    /// shape of its JSON form.
    json: Value,
}

/// A message's content as JSON (a protobuf fleet message decoded).
fn as_json(encoding: &str, schema: &str, data: &[u8]) -> Value {
    if encoding == "protobuf" {
        assert_eq!(
            schema,
            recorder::FLEET_STATE,
            "only /fleet/state is protobuf"
        );
        let fleet = client_proto::fleet_proto::decode(data).unwrap();
        return serde_json::json!({
            "tick": fleet.header.tick,
            "sim_time_s": fleet.header.sim_time_s,
            "wall_time_unix_ms": fleet.header.wall_time_unix_ms,
            "states": fleet.states,
        });
    }
    assert_eq!(encoding, "json");
    serde_json::from_slice(data).unwrap()
}

/// Every message of a file, in file order, and the error that stopped the reading, if any.
/// `lenient` reads a file with no end (a crashed recording) as far as it goes.
fn read_messages(bytes: &[u8], lenient: bool) -> (Vec<Read>, Option<String>) {
    let mut out = Vec::new();
    let stream = if lenient {
        mcap::MessageStream::new_with_options(bytes, Options::IgnoreEndMagic.into())
    } else {
        mcap::MessageStream::new(bytes)
    }
    .unwrap();
    for message in stream {
        match message {
            Ok(m) => {
                let schema = m
                    .channel
                    .schema
                    .as_ref()
                    .map(|s| s.name.clone())
                    .unwrap_or_default();
                let encoding = m.channel.message_encoding.clone();
                out.push(Read {
                    topic: m.channel.topic.clone(),
                    json: as_json(&encoding, &schema, &m.data),
                    schema,
                    encoding,
                    sequence: m.sequence,
                    log_time: m.log_time,
                    publish_time: m.publish_time,
                })
            }
            Err(e) => return (out, Some(e.to_string())),
        }
    }
    (out, None)
}

fn by_topic(messages: &[Read]) -> BTreeMap<&str, Vec<&Read>> {
    let mut topics: BTreeMap<&str, Vec<&Read>> = BTreeMap::new();
    for m in messages {
        topics.entry(&m.topic).or_default().push(m);
    }
    topics
}

/// Every (tick, seq) recorded for each ship, from its own channel or the fleet channel.
fn states_per_ship(messages: &[Read]) -> HashMap<String, Vec<(u64, u64)>> {
    let mut ships: HashMap<String, Vec<(u64, u64)>> = HashMap::new();
    let mut push = |s: &Value| {
        ships
            .entry(s["id"].as_str().unwrap().to_owned())
            .or_default()
            .push((s["tick"].as_u64().unwrap(), s["seq"].as_u64().unwrap()));
    };
    for m in messages {
        match m.schema.as_str() {
            recorder::SHIP_STATE => push(&m.json),
            recorder::FLEET_STATE => m.json["states"]
                .as_array()
                .unwrap()
                .iter()
                .for_each(&mut push),
            _ => {}
        }
    }
    ships
}

/// Checks a JSON value against the parts of a JSON schema the Foxglove schemas use:
/// `required`, `type`, nested `properties` and array `items`, `minItems`/`maxItems`.
fn check_schema(value: &Value, schema: &Value, path: &str) -> Result<(), String> {
    if let Some(t) = schema["type"].as_str() {
        let ok = match t {
            "object" => value.is_object(),
            "array" => value.is_array(),
            "string" => value.is_string(),
            "number" => value.is_number(),
            "integer" => value.is_u64() || value.is_i64(),
            "boolean" => value.is_boolean(),
            _ => true,
        };
        if !ok {
            return Err(format!("{path}: expected {t}, got {value}"));
        }
    }
    if let Some(options) = schema["oneOf"].as_array() {
        if !options.iter().any(|o| o["const"] == *value) {
            return Err(format!("{path}: {value} is none of the allowed constants"));
        }
    }
    for required in schema["required"].as_array().into_iter().flatten() {
        let name = required.as_str().unwrap();
        if value.get(name).is_none() {
            return Err(format!("{path}: missing required {name}"));
        }
    }
    if let Some(properties) = schema["properties"].as_object() {
        for (name, sub) in properties {
            if let Some(v) = value.get(name) {
                check_schema(v, sub, &format!("{path}.{name}"))?;
            }
        }
    }
    if let (Some(items), Some(array)) = (schema.get("items"), value.as_array()) {
        if let Some(min) = schema["minItems"].as_u64() {
            if (array.len() as u64) < min {
                return Err(format!("{path}: fewer than {min} items"));
            }
        }
        if let Some(max) = schema["maxItems"].as_u64() {
            if (array.len() as u64) > max {
                return Err(format!("{path}: more than {max} items"));
            }
        }
        for (i, v) in array.iter().enumerate() {
            check_schema(v, items, &format!("{path}[{i}]"))?;
        }
    }
    Ok(())
}

/// Everything a complete recording of [`script`] must hold, its fleet channel protobuf.
fn check_complete_recording(bytes: &[u8], script: &Script) {
    check_complete_recording_as(bytes, script, "protobuf")
}

/// Everything a complete recording of [`script`] must hold, its fleet channel in
/// `fleet_encoding` (`[recording] fleet_encoding`) and every other channel JSON.
fn check_complete_recording_as(bytes: &[u8], script: &Script, fleet_encoding: &str) {
    let (messages, error) = read_messages(bytes, false);
    assert_eq!(error, None);
    let topics = by_topic(&messages);
    for m in &messages {
        let expected = if m.topic == "/fleet/state" {
            fleet_encoding
        } else {
            "json"
        };
        assert_eq!(m.encoding, expected, "{}", m.topic);
    }

    // Every state of every ship, contiguous seq, once per tick of its life.
    let ships = states_per_ship(&messages);
    assert_eq!(ships.len(), script.lives.len());
    for (id, first, last) in &script.lives {
        let recorded = &ships[*id];
        let expected: Vec<(u64, u64)> = (*first..=*last).map(|t| (t, t - first)).collect();
        assert_eq!(recorded, &expected, "states of {id}");
    }

    // Limit 3: a, b, c have their own channels (c arrives mid-run); d and e share the fleet.
    for id in ["a", "b", "c"] {
        assert!(topics.contains_key(format!("/ships/{id}/state").as_str()));
        assert!(topics.contains_key(format!("/ships/{id}/location").as_str()));
    }
    for id in ["d", "e"] {
        assert!(!topics.contains_key(format!("/ships/{id}/state").as_str()));
    }
    let fleet = &topics["/fleet/state"];
    assert_eq!(fleet.len(), 25);
    // The fleet's Map picture once a second of sim time: the first fleet frame, then
    // each one a second or more after the last written.
    let mut due: Vec<u64> = Vec::new();
    let mut last: Option<f64> = None;
    for m in fleet {
        let t = m.json["sim_time_s"].as_f64().unwrap();
        if last.is_none_or(|l| t - l >= 1.0 - 1e-9) {
            due.push(m.log_time);
            last = Some(t);
        }
    }
    assert!(due.len() >= 2, "{due:?}");
    let geojson = &topics["/fleet/geojson"];
    let written: Vec<u64> = geojson.iter().map(|m| m.log_time).collect();
    assert_eq!(written, due);
    for m in geojson {
        assert_eq!(m.schema, recorder::GEOJSON);
        let collection: Value = serde_json::from_str(m.json["geojson"].as_str().unwrap()).unwrap();
        assert_eq!(collection["type"], "FeatureCollection");
        let names: Vec<&str> = collection["features"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f["properties"]["name"].as_str().unwrap())
            .collect();
        assert_eq!(names, ["d", "e"]);
    }

    // The 3D picture (/tf, /scene) holds the ships with channels of their own only.
    for m in &topics["/tf"] {
        for t in m.json["transforms"].as_array().unwrap() {
            let frame = t["child_frame_id"].as_str().unwrap();
            assert!(["ship/a", "ship/b", "ship/c"].contains(&frame), "{frame}");
        }
    }
    let tf_ships: std::collections::BTreeSet<&str> = topics["/tf"]
        .iter()
        .flat_map(|m| m.json["transforms"].as_array().unwrap())
        .map(|t| t["child_frame_id"].as_str().unwrap())
        .collect();
    assert_eq!(tf_ships.len(), 3, "{tf_ships:?}");
    assert!(topics["/scene"]
        .iter()
        .any(|m| m.json["entities"].as_array().unwrap().len() == 3));
    for m in &topics["/scene"] {
        for e in m.json["entities"].as_array().unwrap() {
            let id = e["id"].as_str().unwrap();
            assert!(["a", "b", "c"].contains(&id), "{id}");
        }
    }

    // Sequence numbers count per channel from 0; log time is start + sim time.
    for (topic, list) in &topics {
        let sequences: Vec<u32> = list.iter().map(|m| m.sequence).collect();
        let expected: Vec<u32> = (0..list.len() as u32).collect();
        assert_eq!(sequences, expected, "sequence numbers of {topic}");
        for m in list {
            assert_eq!(m.log_time, m.publish_time);
            if let Some(sim) = m.json.get("sim_time_s").and_then(Value::as_f64) {
                let expected = STARTED_UNIX_NS + (sim * 1e9).round() as u64;
                assert_eq!(m.log_time, expected, "log time on {topic}");
            }
        }
    }

    // The LocationFix messages follow the official schema.
    let summary = mcap::Summary::read(bytes).unwrap().expect("a summary");
    let fix_schema = summary
        .schemas
        .values()
        .find(|s| s.name == recorder::LOCATION_FIX)
        .unwrap();
    assert_eq!(fix_schema.encoding, "jsonschema");
    let fix_schema: Value = serde_json::from_slice(&fix_schema.data).unwrap();
    let fixes = &topics["/ships/a/location"];
    assert_eq!(fixes.len(), 30);
    for m in fixes {
        assert_eq!(m.schema, recorder::LOCATION_FIX);
        check_schema(&m.json, &fix_schema, "LocationFix").unwrap();
        let stamp = m.json["timestamp"]["sec"].as_u64().unwrap() * 1_000_000_000
            + m.json["timestamp"]["nsec"].as_u64().unwrap();
        assert_eq!(stamp, m.log_time);
    }
    // A message missing a required field would be caught.
    let mut broken = fixes[0].json.clone();
    broken
        .as_object_mut()
        .unwrap()
        .remove("position_covariance_type");
    assert!(check_schema(&broken, &fix_schema, "LocationFix").is_err());

    // Every order, on its ship's channel, the fleet's, or the session's for unknown ships.
    let a_orders = &topics["/ships/a/helm"];
    assert_eq!(a_orders.len(), 2);
    assert_eq!(a_orders[0].json["source"], "http");
    assert_eq!(a_orders[0].json["accepted"], true);
    assert_eq!(a_orders[0].json["applied_tick"], 3);
    assert_eq!(a_orders[1].json["source"], "zenoh");
    assert_eq!(a_orders[1].json["accepted"], false);
    assert_eq!(a_orders[1].json["error"]["code"], "out_of_range");
    assert!(a_orders[1].json.get("applied_tick").is_none());
    assert_eq!(topics["/fleet/helm"][0].json["id"], "d");
    assert_eq!(topics["/session/helm"][0].json["id"], "ghost");
    assert_eq!(topics["/ships/c/helm"][0].json["source"], "scenario");
    let orders: usize = topics
        .iter()
        .filter(|(_, l)| l[0].schema == recorder::HELM_RECORD)
        .map(|(_, l)| l.len())
        .sum();
    assert_eq!(orders, script.orders);
    assert_eq!(topics["/session/events"].len(), script.events);

    // The summary agrees with the stream, and the session is described.
    let stats = summary.stats.as_ref().unwrap();
    assert_eq!(stats.message_count, messages.len() as u64);
    assert!(stats.chunk_count > 1, "small chunks were asked for");
    let names: Vec<&str> = summary
        .metadata_indexes
        .iter()
        .map(|m| m.name.as_str())
        .collect();
    assert!(names.contains(&recorder::SESSION_METADATA));
    let session_index = summary
        .metadata_indexes
        .iter()
        .find(|m| m.name == recorder::SESSION_METADATA)
        .unwrap();
    let session = mcap::read::metadata(bytes, session_index).unwrap();
    assert_eq!(session.metadata["tick_hz"], "10");
    assert_eq!(session.metadata["version"], "test");
    assert_eq!(
        session.metadata["started_unix_ns"],
        STARTED_UNIX_NS.to_string()
    );
    let kvlcc2 = summary
        .metadata_indexes
        .iter()
        .find(|m| m.name == format!("{}kvlcc2", recorder::MODEL_METADATA_PREFIX))
        .expect("the kvlcc2 model's parameters");
    let kvlcc2 = mcap::read::metadata(bytes, kvlcc2).unwrap();
    let spec: Value = serde_json::from_str(&kvlcc2.metadata["spec"]).unwrap();
    assert!(spec["particulars"]["length_m"].as_f64().unwrap() > 300.0);
}

#[test]
fn recording_holds_every_state_order_and_event() {
    let dir = scratch_dir("recorder", "sync");
    let path = dir.join("manoeuvre.mcap");
    let script = script();
    let mut recording = Recording::create(&path, &settings(&dir, 3), &info()).unwrap();
    for frame in frames(&script) {
        recording.write_frame(&frame).unwrap();
    }
    let report = recording.finish().unwrap();
    assert_eq!(report.path, path);
    assert_eq!(report.frames, script.ticks);
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(report.bytes, bytes.len() as u64);
    check_complete_recording(&bytes, &script);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The fleet channel in JSON, on request, holds the same states as in protobuf; an
/// unknown encoding is refused naming the key.
#[test]
fn every_fleet_encoding_reads_back() {
    let dir = scratch_dir("recorder", "fleet-encoding");
    let script = script();
    let mut fleets = Vec::new();
    for encoding in ["json", "protobuf"] {
        let path = dir.join(format!("{encoding}.mcap"));
        let mut settings = settings(&dir, 3);
        settings.fleet_encoding = encoding.into();
        let mut recording = Recording::create(&path, &settings, &info()).unwrap();
        for frame in frames(&script) {
            recording.write_frame(&frame).unwrap();
        }
        recording.finish().unwrap();
        let bytes = std::fs::read(&path).unwrap();
        check_complete_recording_as(&bytes, &script, encoding);
        let (messages, _) = read_messages(&bytes, false);
        let fleet: Vec<Value> = messages
            .into_iter()
            .filter(|m| m.topic == "/fleet/state")
            .map(|m| m.json)
            .collect();
        fleets.push(fleet);
    }
    assert_eq!(fleets[0].len(), 25);
    assert_eq!(fleets[0], fleets[1]);
    let mut settings = settings(&dir, 3);
    settings.fleet_encoding = "xml".into();
    let Err(e) = Recording::create(&dir.join("x.mcap"), &settings, &info()) else {
        panic!("fleet_encoding xml was taken");
    };
    assert!(format!("{e:#}").contains("fleet_encoding"), "{e:#}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn every_compression_reads_back() {
    for compression in ["lz4", "none"] {
        let dir = scratch_dir("recorder", compression);
        let path = dir.join("x.mcap");
        let mut settings = settings(&dir, 3);
        settings.compression = compression.into();
        let script = script();
        let mut recording = Recording::create(&path, &settings, &info()).unwrap();
        for frame in frames(&script) {
            recording.write_frame(&frame).unwrap();
        }
        recording.finish().unwrap();
        let bytes = std::fs::read(&path).unwrap();
        check_complete_recording(&bytes, &script);
        let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
        let expected = if compression == "none" {
            ""
        } else {
            compression
        };
        assert!(summary
            .chunk_indexes
            .iter()
            .all(|c| c.compression == expected));
        std::fs::remove_dir_all(&dir).unwrap();
    }
    let dir = scratch_dir("recorder", "bad-compression");
    let mut settings = settings(&dir, 3);
    settings.compression = "gzip".into();
    assert!(Recording::create(&dir.join("x.mcap"), &settings, &info()).is_err());
    // zstd's levels are 1 to 22, and a refusal names the key.
    settings.compression = "zstd".into();
    for level in [0, 23] {
        settings.compression_level = level;
        let Err(e) = Recording::create(&dir.join("x.mcap"), &settings, &info()) else {
            panic!("level {level} was taken");
        };
        assert!(format!("{e:#}").contains("compression_level"), "{e:#}");
    }
    // Another level reads back as well as the default.
    settings.compression_level = 19;
    let path = dir.join("x19.mcap");
    let script = script();
    let mut recording = Recording::create(&path, &settings, &info()).unwrap();
    for frame in frames(&script) {
        recording.write_frame(&frame).unwrap();
    }
    recording.finish().unwrap();
    check_complete_recording(&std::fs::read(&path).unwrap(), &script);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn live_recorder_names_its_file_and_records_through_the_sink() {
    let dir = scratch_dir("recorder", "live").join("recordings");
    let script = script();
    let (mut sink, handle) = recorder::start(&settings(&dir, 3), info()).unwrap();
    let path = handle.path().to_owned();
    assert_eq!(path.file_name().unwrap(), "wheelhouse-20261213-080910.mcap");
    for frame in frames(&script) {
        // The queue is deeper than the script: nothing may be refused.
        assert!(sink.offer(Arc::new(frame)));
    }
    let report = handle.join().unwrap();
    assert_eq!(report.path, path);
    assert_eq!(report.frames, script.ticks);
    check_complete_recording(&std::fs::read(&path).unwrap(), &script);

    // A second run started in the same second never overwrites the first.
    let (sink2, handle2) = recorder::start(&settings(&dir, 3), info()).unwrap();
    assert_eq!(
        handle2.path().file_name().unwrap(),
        "wheelhouse-20261213-080910-1.mcap"
    );
    assert_eq!(handle2.status().state, RecorderState::Ok);
    drop(sink2); // a closed sink finishes the file like a last frame
    let report2 = handle2.join().unwrap();
    assert_eq!(report2.messages, 0);
    assert!(mcap::Summary::read(&std::fs::read(&report2.path).unwrap())
        .unwrap()
        .is_some());
    check_complete_recording(&std::fs::read(&path).unwrap(), &script);
    std::fs::remove_dir_all(dir.parent().unwrap()).unwrap();
}

#[test]
fn a_file_cut_short_keeps_its_complete_chunks() {
    let dir = scratch_dir("recorder", "cut");
    let path = dir.join("full.mcap");
    let script = script();
    let mut settings = settings(&dir, 3);
    settings.chunk_size_bytes = 2048;
    let mut recording = Recording::create(&path, &settings, &info()).unwrap();
    for frame in frames(&script) {
        recording.write_frame(&frame).unwrap();
    }
    recording.finish().unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    assert!(summary.chunk_indexes.len() >= 4);

    // Cut in the middle of the data section, as a crash would.
    let cut =
        summary.chunk_indexes[summary.chunk_indexes.len() / 2].chunk_start_offset as usize + 10;
    let truncated = &bytes[..cut];
    assert!(
        mcap::Summary::read(truncated).is_err()
            || mcap::Summary::read(truncated).unwrap().is_none()
    );
    let complete_chunks: usize = summary
        .chunk_indexes
        .iter()
        .filter(|c| (c.chunk_start_offset + c.chunk_length) as usize <= cut)
        .map(|c| summary.stream_chunk(&bytes, c).unwrap().count())
        .sum();
    let (recovered, error) = read_messages(truncated, true);
    assert!(error.is_some(), "the cut must be noticed");
    assert!(complete_chunks > 0);
    assert_eq!(recovered.len(), complete_chunks);
    // What is recovered is a prefix of every ship's states: no gap inside.
    for (id, ticks) in states_per_ship(&recovered) {
        let first = ticks[0].1;
        assert_eq!(first, 0, "{id} starts at seq 0");
        for (i, (_, seq)) in ticks.iter().enumerate() {
            assert_eq!(*seq, i as u64, "{id} has no gap");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_killed_recorder_loses_only_what_was_not_yet_due_for_flushing() {
    let dir = scratch_dir("recorder", "killed");
    let path = dir.join("killed.mcap");
    let mut settings = settings(&dir, 3);
    settings.flush_interval_s = 0.2;
    settings.chunk_size_bytes = 1 << 20; // only the timer closes chunks here
    let script = script();
    let frames = frames(&script);
    let mut recording = Recording::create(&path, &settings, &info()).unwrap();
    for frame in &frames[..10] {
        recording.write_frame(frame).unwrap();
    }
    std::thread::sleep(Duration::from_millis(250));
    // The first frame after the interval closes the chunk holding frames 0..=10.
    recording.write_frame(&frames[10]).unwrap();
    for frame in &frames[11..16] {
        recording.write_frame(frame).unwrap();
    }
    // A crash: no finish, no drop, the write buffer is lost with the process.
    std::mem::forget(recording);

    let bytes = std::fs::read(&path).unwrap();
    let (recovered, _) = read_messages(&bytes, true);
    let ships = states_per_ship(&recovered);
    assert_eq!(ships["a"].len(), 11, "ticks 0..=10 of a survive");
    assert_eq!(ships["a"].last().unwrap().0, 10);
    assert_eq!(ships["b"].len(), 11);
    assert_eq!(ships["c"].len(), 6, "c exists from tick 5");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_removed_directory_fails_the_recorder_without_stopping_it() {
    let root = scratch_dir("recorder", "removed");
    let dir = root.join("recordings");
    let mut settings = settings(&dir, 3);
    settings.flush_interval_s = 0.05;
    let (mut sink, handle) = recorder::start(&settings, info()).unwrap();
    let frames = frames(&script());
    assert!(sink.offer(Arc::new(frames[0].clone())));
    std::fs::remove_dir_all(&root).unwrap();

    let deadline = Instant::now() + Duration::from_secs(10);
    let mut offered = 1;
    while handle.status().state != RecorderState::Failed {
        assert!(Instant::now() < deadline, "the recorder never noticed");
        let mut frame = frames[offered % 20].clone();
        frame.last = false;
        assert!(
            sink.offer(Arc::new(frame)),
            "a failed recorder still drains"
        );
        offered += 1;
        std::thread::sleep(Duration::from_millis(10));
    }
    let status = handle.status();
    assert!(status.last_error.as_deref().unwrap().contains("removed"));
    // Frames keep being taken (and counted) after the failure.
    for _ in 0..5 {
        let mut frame = frames[1].clone();
        frame.last = false;
        assert!(sink.offer(Arc::new(frame)));
    }
    let mut last = frames[2].clone();
    last.last = true;
    assert!(sink.offer(Arc::new(last)));
    let result = handle.join();
    assert!(result.is_err());
    assert!(format!("{:#}", result.unwrap_err()).contains("removed"));
    assert!(!root.exists());
}

#[test]
fn a_full_disk_is_an_error_not_a_panic() {
    let full = Path::new("/dev/full");
    assert!(full.exists(), "this test needs /dev/full");
    let dir = scratch_dir("recorder", "full");
    let error = Recording::create(full, &settings(&dir, 3), &info())
        .err()
        .expect("ENOSPC");
    assert!(
        format!("{error:#}").to_lowercase().contains("space"),
        "{error:#}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A double as `decode-protobuf.mjs` prints it: a number, or "-0", "NaN", "Infinity",
/// "-Infinity".
fn printed_f64(v: &Value) -> f64 {
    match v {
        Value::String(s) => match s.as_str() {
            "-0" => -0.0,
            "NaN" => f64::NAN,
            "Infinity" => f64::INFINITY,
            "-Infinity" => f64::NEG_INFINITY,
            other => panic!("a double printed as {other:?}"),
        },
        other => other
            .as_f64()
            .unwrap_or_else(|| panic!("a double printed as {other}")),
    }
}

/// Foxglove decodes the protobuf `/fleet/state` from the schema in the file alone:
/// protobufjs (the library Foxglove's protobuf support is built on) reads the recorded
/// `FileDescriptorSet` and every message, and each state it reads is the state written,
/// every field by its JSON name, the doubles bit for bit (except NaN's payload, which
/// JavaScript does not keep).
#[test]
fn the_protobuf_fleet_decodes_in_protobufjs_from_the_recorded_schema() {
    if !wheelhouse_tests::node_ready_or_skip() {
        return;
    }
    let dir = scratch_dir("recorder", "protobufjs");
    let path = dir.join("fleet.mcap");
    let script = script();
    let mut frames = frames(&script);
    // The fleet ships' values made varied: signs, zeros of both signs, the non-finite,
    // every status and the autopilot's shapes.
    for frame in &mut frames {
        for s in &mut frame.states {
            let k = s.tick as f64;
            s.y_m = -1_234.567_890_123 * k;
            s.v_mps = if s.tick % 2 == 0 {
                -0.0
            } else {
                0.1 + 1e-12 * k
            };
            s.r_degps = [f64::INFINITY, f64::NEG_INFINITY, f64::NAN, -3.25e-7][s.tick as usize % 4];
            s.heading_deg = 359.999_999_999_9 - k * 1e-3;
            s.status =
                [ShipStatus::Ok, ShipStatus::Frozen, ShipStatus::Aground][s.tick as usize % 3];
            s.autopilot = match s.tick % 3 {
                0 => Default::default(),
                1 => client_proto::AutopilotStatus {
                    engaged: true,
                    heading_deg: Some(123.456 + k),
                },
                _ => client_proto::AutopilotStatus {
                    engaged: false,
                    heading_deg: Some(-0.0),
                },
            };
            s.wall_time_unix_ms = u64::MAX - s.tick;
        }
    }
    let mut recording = Recording::create(&path, &settings(&dir, 3), &info()).unwrap();
    for frame in &frames {
        recording.write_frame(frame).unwrap();
    }
    recording.finish().unwrap();

    let out = std::process::Command::new("node")
        .arg(wheelhouse_tests::node_dir().join("decode-protobuf.mjs"))
        .arg(&path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "protobufjs refused the file: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let decoded: Value = serde_json::from_slice(&out.stdout).unwrap();
    let messages = decoded["messages"].as_array().unwrap();
    // One message a tick with fleet ships on it (d and e, from tick 5), only /fleet/state.
    assert_eq!(messages.len(), 25);
    let fleet_frames = frames.iter().filter(|f| f.tick >= 5);
    for (m, frame) in messages.iter().zip(fleet_frames) {
        assert_eq!(m["topic"], "/fleet/state");
        assert_eq!(m["schema"], recorder::FLEET_STATE);
        let o = &m["object"];
        assert_eq!(o["tick"], frame.tick.to_string());
        assert_eq!(
            printed_f64(&o["sim_time_s"]).to_bits(),
            frame.sim_time_s.to_bits()
        );
        assert_eq!(o["wall_time_unix_ms"], frame.wall_time_unix_ms.to_string());
        let written: Vec<&ShipState> = frame
            .states
            .iter()
            .filter(|s| ["d", "e"].contains(&s.id.as_str()))
            .collect();
        let read = o["states"].as_array().unwrap();
        assert_eq!(read.len(), written.len(), "tick {}", frame.tick);
        for (r, s) in read.iter().zip(written) {
            // Every JSON key of the state, by name.
            let json = serde_json::to_value(s).unwrap();
            for (key, value) in json.as_object().unwrap() {
                let got = &r[key.as_str()];
                let what = format!("tick {} ship {} field {key}", s.tick, s.id);
                match key.as_str() {
                    "id" | "model" | "status" => assert_eq!(got, value, "{what}"),
                    "tick" | "seq" | "wall_time_unix_ms" => {
                        assert_eq!(
                            got,
                            &Value::String(value.as_u64().unwrap().to_string()),
                            "{what}"
                        )
                    }
                    "autopilot" => {
                        assert_eq!(got["engaged"], value["engaged"], "{what}");
                        let held = s.autopilot.heading_deg.map(f64::to_bits);
                        let read = got.get("heading_deg").map(|h| printed_f64(h).to_bits());
                        assert_eq!(read, held, "{what}");
                    }
                    _ => {
                        let want = match key.as_str() {
                            "r_degps" => s.r_degps,
                            _ => value.as_f64().unwrap_or_else(|| panic!("{what}: {value}")),
                        };
                        let got = printed_f64(got);
                        if want.is_nan() {
                            assert!(got.is_nan(), "{what}: {got}");
                        } else {
                            assert_eq!(got.to_bits(), want.to_bits(), "{what}: {got} {want}");
                        }
                    }
                }
            }
            assert_eq!(
                r.as_object().unwrap().len(),
                json.as_object().unwrap().len(),
                "no field beyond the JSON's"
            );
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// docs/recording.md shows the fleet channel's schema as the code makes it.
#[test]
fn the_docs_show_the_fleet_schema_the_code_writes() {
    let docs =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/recording.md"))
            .unwrap();
    let source = client_proto::fleet_proto::proto_source();
    assert!(
        docs.contains(&format!("```proto\n{source}```\n")),
        "docs/recording.md's ```proto block differs from fleet_proto::proto_source():\n{source}"
    );
}
