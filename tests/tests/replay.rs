//! Replay of real recordings: `--verify` re-simulates a session bit for bit (and finds a
//! difference when there is one), `inspect` summarises and exports a track, and `replay`
//! republishes the states on Zenoh at the recorded pace times the speed.
//!
//! The recording comes from a real in-process server: three ships (two from the config,
//! one created over HTTP), orders over HTTP and over Zenoh, a rejected order, an
//! environment change, a pause and a time-scale change mid-run.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use client_proto::{OrderSource, ShipState};
use serde_json::json;
use wheelhouse::config::ServerConfig;
use wheelhouse::replay::{self, inspect, Recorded, ReplayOptions};
use wheelhouse::server;
use wheelhouse::zenoh_io::{zenoh_config, ZenohSettings};
use wheelhouse_tests::{free_port, scratch_dir};

const PATIENCE: Duration = Duration::from_secs(20);

async fn client_session(connect: &str) -> zenoh::Session {
    zenoh::open(
        zenoh_config(&ZenohSettings {
            mode: "client".into(),
            listen: vec![],
            connect: vec![connect.to_owned()],
            ..ZenohSettings::default()
        })
        .unwrap(),
    )
    .await
    .unwrap()
}

/// Records a session with several ships and orders over both transports; its path.
async fn record_session(dir: &Path) -> PathBuf {
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let mut config = ServerConfig::default();
    config.http.listen = "127.0.0.1:0".parse().unwrap();
    config.zenoh.listen = vec![endpoint.clone()];
    config.recording.dir = dir.to_owned();
    config.session.tick_hz = 20.0;
    let running = server::start(config).await.expect("the server starts");
    let base = format!("http://{}/api/v1", running.http_addr);
    let http = reqwest::Client::builder()
        .timeout(PATIENCE)
        .build()
        .unwrap();
    let zenoh = client_session(&endpoint).await;

    let r = http
        .post(format!("{base}/ships"))
        .json(&json!({"id": "alpha", "model": "kvlcc2-l7", "speed_mps": 1.2, "rps": 10.5, "heading_deg": 33.3}))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 201);
    tokio::time::sleep(Duration::from_millis(200)).await;
    for (ship, order) in [
        ("kvlcc2", json!({"rudder_deg": 35})),
        ("alpha", json!({"rudder_deg": -20, "rps": 9.0})),
    ] {
        let r = http
            .post(format!("{base}/ships/{ship}/helm"))
            .json(&order)
            .send()
            .await
            .unwrap();
        assert_eq!(r.status(), 202);
    }
    // Zenoh puts: fire and forget, recorded with their applied tick.
    zenoh
        .put(
            "wheelhouse/ships/esso-osaka/helm",
            json!({"rudder_deg": -10}).to_string(),
        )
        .await
        .unwrap();
    tokio::time::sleep(Duration::from_millis(250)).await;
    let r = http
        .put(format!("{base}/environment"))
        .json(&json!({"wind_speed_mps": 14.0, "wind_from_deg": 250.0, "current_speed_mps": 0.5, "current_toward_deg": 90.0}))
        .send()
        .await
        .unwrap();
    assert!(r.status().is_success());
    zenoh
        .put(
            "wheelhouse/ships/alpha/helm",
            json!({"rudder_deg": 15}).to_string(),
        )
        .await
        .unwrap();
    // The instructor pauses, orders a turn while paused, resumes at double speed.
    for body in [
        json!({"paused": true}),
        json!({"paused": false, "time_scale": 2.0}),
    ] {
        let r = http
            .put(format!("{base}/sim"))
            .json(&body)
            .send()
            .await
            .unwrap();
        assert!(r.status().is_success(), "{}", r.text().await.unwrap());
        tokio::time::sleep(Duration::from_millis(150)).await;
    }
    // Rejected: recorded, changes nothing.
    zenoh
        .put(
            "wheelhouse/ships/alpha/helm",
            json!({"rudder_deg": 99}).to_string(),
        )
        .await
        .unwrap();
    tokio::time::sleep(Duration::from_millis(250)).await;
    let r = http
        .post(format!("{base}/ships/kvlcc2/helm"))
        .json(&json!({"rudder_deg": 0, "rps": 1.2}))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 202);
    tokio::time::sleep(Duration::from_millis(400)).await;
    let path = running.recording_path().unwrap().to_owned();
    let _ = zenoh.close().await;
    running.shutdown().await.unwrap();
    path
}

/// Writes a copy of `src` with `edit` applied to every message (by topic).
fn rewrite(src: &Path, dst: &Path, edit: impl FnMut(&str, &[u8]) -> Option<Vec<u8>>) {
    wheelhouse_tests::rewrite_recording(src, dst, |_| {}, edit);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn verify_reproduces_a_session_bit_for_bit_and_finds_a_difference() {
    let dir = scratch_dir("replay", "verify");
    let path = record_session(&dir).await;
    let rec = Recorded::open(&path).unwrap();

    // What went in: both transports, a rejected order, three ships, an environment change.
    assert!(rec
        .helm
        .iter()
        .any(|h| h.source == OrderSource::Http && h.accepted));
    assert!(rec
        .helm
        .iter()
        .any(|h| h.source == OrderSource::Zenoh && h.accepted));
    assert!(rec.helm.iter().any(|h| !h.accepted));
    let accepted = rec.helm.iter().filter(|h| h.accepted).count();
    assert_eq!(accepted, 5);

    let report = replay::verify(&path).unwrap();
    assert_eq!(report.first_difference, None, "{report:?}");
    assert_eq!(report.ships, 3);
    assert_eq!(report.orders_applied, 5);
    assert_eq!(report.environment_changes, 1);
    assert_eq!(report.clock_changes, 1);
    let kinds: Vec<&str> = rec.session_events.iter().map(|e| e.kind.as_str()).collect();
    assert!(
        kinds.contains(&"pause") && kinds.contains(&"resume") && kinds.contains(&"time_scale"),
        "{kinds:?}"
    );
    assert_eq!(report.states_compared, rec.states.len() as u64);
    assert!(report.ticks > 20);

    // The orders did something, so dropping one must show.
    let alpha: Vec<&ShipState> = rec.states.iter().filter(|s| s.id == "alpha").collect();
    assert!(alpha.iter().any(|s| s.rudder_order_deg == 15.0));

    // One state off by one ulp: found, at that tick, ship and field.
    let target = alpha[alpha.len() / 2].clone();
    let tampered = dir.join("tampered.mcap");
    rewrite(&path, &tampered, |topic, data| {
        if topic != "/ships/alpha/state" {
            return Some(data.to_vec());
        }
        let mut s: ShipState = serde_json::from_slice(data).unwrap();
        if s.tick == target.tick {
            s.x_m = f64::from_bits(s.x_m.to_bits() + 1);
        }
        Some(serde_json::to_vec(&s).unwrap())
    });
    let report = replay::verify(&tampered).unwrap();
    let d = report.first_difference.expect("the ulp is found");
    assert_eq!(
        (d.tick, d.ship.as_str(), d.field.as_str()),
        (target.tick, "alpha", "x_m")
    );

    // An order missing from the recording: the states after it differ.
    let dropped = dir.join("dropped.mcap");
    let mut first = true;
    let mut dropped_tick = 0;
    rewrite(&path, &dropped, |topic, data| {
        if topic == "/ships/kvlcc2/helm" && first {
            first = false;
            let h: client_proto::HelmRecord = serde_json::from_slice(data).unwrap();
            dropped_tick = h.applied_tick.unwrap();
            return None;
        }
        Some(data.to_vec())
    });
    let report = replay::verify(&dropped).unwrap();
    let d = report.first_difference.expect("the missing order is found");
    // Found at the tick the order took effect (the first field to differ is the physics'
    // reaction within that tick, or the order itself).
    assert_eq!((d.tick, d.ship.as_str()), (dropped_tick, "kvlcc2"), "{d:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn inspect_summarises_and_exports_a_track() {
    let dir = scratch_dir("replay", "inspect");
    let path = record_session(&dir).await;
    let rec = Recorded::open(&path).unwrap();
    let summary = inspect::summary(&path).unwrap();
    assert!(summary.contains("file: complete"), "{summary}");
    assert!(summary.contains("ships: 3"), "{summary}");
    assert!(summary.contains("alpha (kvlcc2-l7)"), "{summary}");
    assert!(
        summary.contains("orders: 6 (5 accepted, 1 rejected; http 3, zenoh 3)"),
        "{summary}"
    );
    let tf = rec.counts()["/tf"];
    assert!(
        summary.contains(&format!("/tf [foxglove.FrameTransforms]: {tf}")),
        "{summary}"
    );
    assert!(summary.contains("attachment: default.toml"), "{summary}");

    let mut csv = Vec::new();
    let rows = inspect::write_csv(&path, "alpha", &mut csv).unwrap();
    let text = String::from_utf8(csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], inspect::CSV_HEADER);
    let alpha: Vec<&ShipState> = rec.states.iter().filter(|s| s.id == "alpha").collect();
    assert_eq!(rows, alpha.len());
    assert_eq!(lines.len(), rows + 1);
    // Every value exact: the last row's x_m parses back to the recorded bits.
    let last: Vec<&str> = lines[rows].split(',').collect();
    let x: f64 = last[6].parse().unwrap();
    assert_eq!(x.to_bits(), alpha[rows - 1].x_m.to_bits());
    assert!(inspect::write_csv(&path, "nobody", &mut Vec::new()).is_err());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn replay_republishes_on_zenoh_at_the_recorded_pace() {
    let dir = scratch_dir("replay", "republish");
    let path = record_session(&dir).await;
    let rec = Recorded::open(&path).unwrap();

    // The watcher listens; the replay connects to it (so it is subscribed before any
    // state is sent), under a prefix of its own.
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let watcher = zenoh::open(
        zenoh_config(&ZenohSettings {
            mode: "peer".into(),
            listen: vec![endpoint.clone()],
            connect: vec![],
            ..ZenohSettings::default()
        })
        .unwrap(),
    )
    .await
    .unwrap();
    let seen: Arc<Mutex<Vec<ShipState>>> = Arc::default();
    let sink = seen.clone();
    let _sub = watcher
        .declare_subscriber("replay-test/ships/*/state")
        .callback(move |sample| {
            let s: ShipState = serde_json::from_slice(&sample.payload().to_bytes()).unwrap();
            sink.lock().unwrap().push(s);
        })
        .await
        .unwrap();

    let from_s = 0.5;
    let expected: Vec<&ShipState> = rec
        .states
        .iter()
        .filter(|s| s.sim_time_s >= from_s)
        .collect();
    let span = expected.last().unwrap().sim_time_s - expected[0].sim_time_s;
    let options = ReplayOptions {
        speed: 4.0,
        from_s: Some(from_s),
        to_s: None,
        zenoh: Some(ZenohSettings {
            mode: "peer".into(),
            listen: vec![],
            connect: vec![endpoint],
            prefix: "replay-test".into(),
            ..ZenohSettings::default()
        }),
        foxglove: None,
    };
    let started = Instant::now();
    let report = tokio::time::timeout(PATIENCE, replay::replay(&path, &rec, &options, |_, _| {}))
        .await
        .unwrap()
        .unwrap();
    let took = started.elapsed().as_secs_f64();
    assert_eq!(report.states, expected.len() as u64);
    // Recorded pace over four: not faster, and not much slower.
    assert!(
        took >= span / 4.0 * 0.9,
        "{took} s for {span} s of recording at ×4"
    );
    assert!(
        took < span / 4.0 + 5.0,
        "{took} s for {span} s of recording at ×4"
    );
    let deadline = Instant::now() + PATIENCE;
    while seen.lock().unwrap().len() < expected.len() && Instant::now() < deadline {
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    let seen = seen.lock().unwrap().clone();
    // The discovery of the subscriber can race the very first puts; everything after
    // arrives, identical to the recording.
    assert!(
        seen.len() + 6 >= expected.len(),
        "{} of {}",
        seen.len(),
        expected.len()
    );
    assert_eq!(seen.last().map(|s| s.tick), expected.last().map(|s| s.tick));
    for s in &seen {
        assert!(s.sim_time_s >= from_s);
        assert!(expected.contains(&s), "{s:?} is not in the recording");
    }
    let _ = watcher.close().await;
    std::fs::remove_dir_all(&dir).unwrap();
}
