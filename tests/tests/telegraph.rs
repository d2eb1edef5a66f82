//! The engine telegraph as an order (issue 20, item 2): `{"telegraph": "half_ahead"}`
//! instead of `rps`, over HTTP and Zenoh, resolved to the ship file's revolutions for the
//! position, acknowledged with both, recorded with the position, and refused with the
//! field named for a ship without telegraph positions or together with `rps`.

use std::time::{Duration, Instant};

use client_proto::{HelmAck, ModelInfo, ShipState, Telegraph};
use serde_json::{json, Value};
use wheelhouse::config::ServerConfig;
use wheelhouse::replay::Recorded;
use wheelhouse::server;
use wheelhouse_tests::{free_port, http_client, scratch_dir, zenoh_client};

const PATIENCE: Duration = Duration::from_secs(20);

async fn post(http: &reqwest::Client, url: String, body: Value) -> (u16, Value) {
    let r = http.post(url).json(&body).send().await.unwrap();
    let status = r.status().as_u16();
    (status, r.json().await.unwrap_or_default())
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_telegraph_order_over_http_and_zenoh() {
    let dir = scratch_dir("telegraph", "orders");
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let mut config = ServerConfig::default();
    config.http.listen = "127.0.0.1:0".parse().unwrap();
    config.zenoh.listen = vec![endpoint.clone()];
    config.recording.dir = dir.clone();
    config.session.tick_hz = 20.0;
    config.ships = Vec::new();
    let running = server::start(config).await.expect("the server starts");
    let base = format!("http://{}/api/v1", running.http_addr);
    let http = http_client(PATIENCE);

    let models: Vec<ModelInfo> = http
        .get(format!("{base}/models"))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let vlcc = models.iter().find(|m| m.id == "kvlcc2").unwrap();
    // Every position, ahead to astern, with the ship file's revolutions; stop is 0.
    let positions: Vec<Telegraph> = vlcc.telegraph.iter().map(|t| t.position).collect();
    assert_eq!(positions, Telegraph::ALL.to_vec());
    let rps_of = |p: Telegraph| vlcc.telegraph.iter().find(|t| t.position == p).unwrap().rps;
    assert_eq!(rps_of(Telegraph::NavigationFullAhead), vlcc.approach_rps);
    assert_eq!(rps_of(Telegraph::Stop), 0.0);
    assert!(rps_of(Telegraph::FullAstern) < 0.0);
    // The model scales keep their basin limits and have no telegraph.
    let basin = models.iter().find(|m| m.id == "esso-osaka-3m").unwrap();
    assert!(basin.telegraph.is_empty());

    for (id, model, speed, rps) in [
        ("vlcc", "kvlcc2", 7.97, 1.7503),
        ("basin", "esso-osaka-3m", 0.3556, 10.0),
    ] {
        let (status, v) = post(
            &http,
            format!("{base}/ships"),
            json!({"id": id, "model": model, "speed_mps": speed, "rps": rps}),
        )
        .await;
        assert_eq!(status, 201, "{v}");
    }

    // HTTP: half ahead, acknowledged with the revolutions it stands for.
    let (status, v) = post(
        &http,
        format!("{base}/ships/vlcc/helm"),
        json!({"telegraph": "half_ahead"}),
    )
    .await;
    assert_eq!(status, 202, "{v}");
    let ack: HelmAck = serde_json::from_value(v).unwrap();
    assert_eq!(ack.order.telegraph, Some(Telegraph::HalfAhead));
    assert_eq!(ack.order.rps, Some(rps_of(Telegraph::HalfAhead)));
    let state = ship_at(&http, &base, "vlcc", ack.applied_tick).await;
    assert_eq!(state.rps_order, rps_of(Telegraph::HalfAhead));

    // Refusals name the field and change nothing.
    for (ship, body, field) in [
        (
            "vlcc",
            json!({"telegraph": "half_ahead", "rps": 1.0}),
            "telegraph",
        ),
        ("basin", json!({"telegraph": "slow_ahead"}), "telegraph"),
        ("vlcc", json!({"telegraph": "flank_speed"}), "telegraph"),
        ("vlcc", json!({"telegraph": 3}), "telegraph"),
    ] {
        let (status, v) = post(&http, format!("{base}/ships/{ship}/helm"), body.clone()).await;
        assert_eq!(status, 422, "{body}: {v}");
        assert_eq!(v["error"]["field"], field, "{body}: {v}");
    }
    // With the autopilot: the heading and a telegraph position together.
    let (status, v) = post(
        &http,
        format!("{base}/ships/vlcc/helm"),
        json!({"heading_deg": 10, "telegraph": "slow_ahead"}),
    )
    .await;
    assert_eq!(status, 202, "{v}");
    assert_eq!(v["order"]["heading_deg"], 10.0, "{v}");
    assert_eq!(v["order"]["rps"], rps_of(Telegraph::SlowAhead), "{v}");

    // Zenoh: an acknowledged order (a query) for full astern.
    let client = zenoh_client(&endpoint).await;
    let deadline = Instant::now() + PATIENCE;
    let zenoh_ack: HelmAck = loop {
        let replies = client
            .get("wheelhouse/ships/vlcc/helm")
            .payload(r#"{"telegraph": "full_astern"}"#)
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
    assert_eq!(zenoh_ack.order.telegraph, Some(Telegraph::FullAstern));
    let state = ship_at(&http, &base, "vlcc", zenoh_ack.applied_tick).await;
    assert_eq!(state.rps_order, rps_of(Telegraph::FullAstern));
    // A refused one over Zenoh names the field too.
    let replies = client
        .get("wheelhouse/ships/basin/helm")
        .payload(r#"{"telegraph": "stop"}"#)
        .timeout(Duration::from_secs(5))
        .await
        .unwrap();
    let reply = replies.recv_async().await.expect("a reply");
    let err = reply.result().expect_err("refused");
    let body: Value = serde_json::from_slice(&err.payload().to_bytes()).unwrap();
    assert_eq!(body["error"]["field"], "telegraph", "{body}");
    client.close().await.unwrap();

    let path = running.recording_path().unwrap().to_owned();
    running.shutdown().await.unwrap();

    // The recording keeps the position beside the revolutions, and verifies.
    let rec = Recorded::open(&path).unwrap();
    let by_telegraph: Vec<_> = rec
        .helm
        .iter()
        .filter(|h| h.id == "vlcc" && h.accepted && h.telegraph.is_some())
        .map(|h| (h.telegraph.unwrap(), h.order.rps))
        .collect();
    assert_eq!(
        by_telegraph,
        vec![
            (Telegraph::HalfAhead, Some(rps_of(Telegraph::HalfAhead))),
            (Telegraph::SlowAhead, Some(rps_of(Telegraph::SlowAhead))),
            (Telegraph::FullAstern, Some(rps_of(Telegraph::FullAstern))),
        ]
    );
    let report = wheelhouse::replay::verify(&path).unwrap();
    assert!(report.identical(), "{:?}", report.first_difference);
    std::fs::remove_dir_all(&dir).unwrap();
}

async fn ship_at(http: &reqwest::Client, base: &str, id: &str, tick: u64) -> ShipState {
    let deadline = Instant::now() + PATIENCE;
    loop {
        let s: ShipState = http
            .get(format!("{base}/ships/{id}"))
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        if s.tick >= tick {
            return s;
        }
        assert!(Instant::now() < deadline, "tick {tick} never came");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}
