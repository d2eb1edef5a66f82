//! The whole server as a user meets it: ships created over HTTP, one steered over HTTP
//! and one over Zenoh (a separate client session), states arriving over Zenoh at the tick
//! rate and turning the right way, then a clean stop and the MCAP file read back: every
//! tick of every ship with contiguous `seq`, every order, every LocationFix.

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use client_proto::{HelmAck, ShipState};
use serde_json::{json, Value};
use wheelhouse::config::ServerConfig;
use wheelhouse::server;
use wheelhouse_tests::{free_port, http_client, zenoh_client};

const PATIENCE: Duration = Duration::from_secs(30);
const TICK_HZ: f64 = 20.0;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn steer_over_http_and_zenoh_then_read_the_recording() {
    let dir = std::env::temp_dir().join(format!("wheelhouse-e2e-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let mut config = ServerConfig::default();
    config.http.listen = "127.0.0.1:0".parse().unwrap();
    config.zenoh.listen = vec![endpoint.clone()];
    config.recording.dir = dir.clone();
    config.session.tick_hz = TICK_HZ;
    config.ships = Vec::new();
    let running = server::start(config).await.expect("the server starts");
    let base = format!("http://{}", running.http_addr);
    let http = http_client(PATIENCE);

    // A client station on its own Zenoh session, watching every ship's state.
    let client = zenoh_client(&endpoint).await;
    let seen: Arc<Mutex<BTreeMap<String, Vec<ShipState>>>> = Arc::default();
    let sink = seen.clone();
    let _sub = client
        .declare_subscriber("wheelhouse/ships/*/state")
        .callback(move |sample| {
            // A payload that is not a state is counted as missing (the count check fails),
            // rather than panicking inside Zenoh's callback thread.
            if let Ok(s) = serde_json::from_slice::<ShipState>(&sample.payload().to_bytes()) {
                if let Ok(mut seen) = sink.lock() {
                    seen.entry(s.id.clone()).or_default().push(s);
                }
            }
        })
        .await
        .unwrap();

    // The model-scale ships: their Froude time scale is short, so three seconds of a
    // hard-over turn show clearly in the heading.
    for (id, model, speed, rps) in [
        ("hdg", "kvlcc2-l7", 1.179, 11.8516),
        ("zen", "esso-osaka-3m", 0.3556, 10.0),
    ] {
        let resp = http
            .post(format!("{base}/api/v1/ships"))
            .body(json!({"id": id, "model": model, "speed_mps": speed, "rps": rps}).to_string())
            .send()
            .await
            .unwrap();
        assert_eq!(resp.status(), 201);
    }

    // Starboard over HTTP.
    let resp = http
        .post(format!("{base}/api/v1/ships/hdg/helm"))
        .body(r#"{"rudder_deg": 35}"#)
        .send()
        .await
        .unwrap();
    assert_eq!(resp.status(), 202);
    let http_ack: HelmAck = resp.json().await.unwrap();

    // Port over Zenoh, acknowledged (a query), once the ship's queryable is declared.
    let deadline = Instant::now() + PATIENCE;
    let zenoh_ack: HelmAck = loop {
        let replies = client
            .get("wheelhouse/ships/zen/helm")
            .payload(r#"{"rudder_deg": -35}"#)
            .timeout(Duration::from_secs(5))
            .await
            .unwrap();
        if let Ok(reply) = replies.recv_async().await {
            let sample = reply.result().expect("the order is accepted");
            break serde_json::from_slice(&sample.payload().to_bytes()).unwrap();
        }
        assert!(
            Instant::now() < deadline,
            "the helm queryable never answered"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    };
    assert_eq!(zenoh_ack.order.rudder_deg, Some(-35.0));
    // And a fire-and-forget put of a revolutions order on the same ship.
    client
        .put("wheelhouse/ships/zen/helm", r#"{"rps": 9.0}"#)
        .await
        .unwrap();

    // Three seconds of states over Zenoh.
    let watch_from = Instant::now();
    tokio::time::sleep(Duration::from_secs(3)).await;
    let watched = watch_from.elapsed().as_secs_f64();
    {
        let seen = seen.lock().unwrap();
        for id in ["hdg", "zen"] {
            let states = &seen[id];
            // At the tick rate: allow for start-up and a loaded machine, but not for a
            // transport that drops or batches ticks away.
            assert!(
                states.len() as f64 >= 0.7 * watched * TICK_HZ,
                "{id}: {} states in {watched:.1} s",
                states.len()
            );
            let seqs: Vec<u64> = states.iter().map(|s| s.seq).collect();
            assert!(
                seqs.windows(2).all(|w| w[1] == w[0] + 1),
                "{id}: gaps in {seqs:?}"
            );
        }
        let last = |id: &str| seen[id].last().unwrap().clone();
        let (hdg, zen) = (last("hdg"), last("zen"));
        // Starboard rudder: heading increases from north; port: decreases (wraps below 360).
        assert!(hdg.heading_deg > 0.5 && hdg.heading_deg < 180.0, "{hdg:?}");
        assert!(
            zen.heading_deg > 180.0 && zen.heading_deg < 359.9,
            "{zen:?}"
        );
        assert!(hdg.rudder_deg > 0.0 && zen.rudder_deg < 0.0);
        assert_eq!(zen.rps_order, 9.0);
    }

    let recording = running.recording_path().expect("recording on").to_owned();
    running.shutdown().await.unwrap();
    client.close().await.unwrap();

    // The recording, read back with the mcap crate.
    let bytes = std::fs::read(&recording).unwrap();
    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("closed with its summary");
    assert!(summary.stats.is_some());
    let mut states: BTreeMap<String, Vec<Value>> = BTreeMap::new();
    let mut fixes: BTreeMap<String, usize> = BTreeMap::new();
    let mut orders: Vec<Value> = Vec::new();
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let m = message.unwrap();
        let topic = m.channel.topic.clone();
        let parts: Vec<&str> = topic.split('/').collect();
        if parts.len() != 4 || parts[1] != "ships" {
            continue;
        }
        let v: Value = serde_json::from_slice(&m.data).unwrap();
        match parts[3] {
            "state" => states.entry(parts[2].to_owned()).or_default().push(v),
            "location" => {
                assert!(
                    v["latitude"].is_number() && v["longitude"].is_number(),
                    "{v}"
                );
                *fixes.entry(parts[2].to_owned()).or_default() += 1;
            }
            "helm" => orders.push(v),
            _ => {}
        }
    }
    for id in ["hdg", "zen"] {
        let s = &states[id];
        let seqs: Vec<u64> = s.iter().map(|v| v["seq"].as_u64().unwrap()).collect();
        assert_eq!(
            seqs,
            (0..seqs.len() as u64).collect::<Vec<_>>(),
            "{id}: seq not contiguous from 0"
        );
        let ticks: Vec<u64> = s.iter().map(|v| v["tick"].as_u64().unwrap()).collect();
        assert!(
            ticks.windows(2).all(|w| w[1] == w[0] + 1),
            "{id}: a tick is missing"
        );
        assert_eq!(fixes[id], s.len(), "{id}: one LocationFix per state");
        assert!(s.len() as f64 >= watched * TICK_HZ * 0.7);
    }
    // Both ships were created in the same tick window and the run ended on one last tick:
    // the recording ends on the same tick for both.
    assert_eq!(
        states["hdg"].last().unwrap()["tick"],
        states["zen"].last().unwrap()["tick"]
    );
    let sources: Vec<(&str, &str)> = orders
        .iter()
        .map(|o| (o["id"].as_str().unwrap(), o["source"].as_str().unwrap()))
        .collect();
    assert!(sources.contains(&("hdg", "http")), "{sources:?}");
    assert_eq!(
        sources.iter().filter(|s| **s == ("zen", "zenoh")).count(),
        2,
        "{sources:?}"
    );
    let applied: Vec<u64> = orders
        .iter()
        .filter(|o| o["id"] == "hdg")
        .map(|o| o["applied_tick"].as_u64().unwrap())
        .collect();
    assert_eq!(applied, vec![http_ack.applied_tick]);
    // The order is in the state of the tick it applied at, and not before.
    let hdg = &states["hdg"];
    let at = |tick: u64| {
        hdg.iter().find(|v| v["tick"] == tick).unwrap()["rudder_order_deg"]
            .as_f64()
            .unwrap()
    };
    assert_eq!(at(http_ack.applied_tick), 35.0);
    assert_eq!(at(http_ack.applied_tick - 1), 0.0);
    let _ = std::fs::remove_dir_all(&dir);
}
