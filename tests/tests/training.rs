//! Training sessions over HTTP against the real server: the instructor's clock (pause,
//! time scale), placing a ship, the autopilot, a scripted zigzag whose metrics match the
//! offline CLI's, and tokens (401 without, 403 for the wrong ship or role).

use std::time::{Duration, Instant};

use reqwest::StatusCode;
use serde_json::{json, Value};
use wheelhouse::access::{AccessSettings, Role, TokenSpec};
use wheelhouse::config::ServerConfig;
use wheelhouse::manoeuvre::{zigzag, Conditions};
use wheelhouse::server::{self, RunningServer};
use wheelhouse::ships::ShipRegistry;
use wheelhouse_tests::http_client;

const PATIENCE: Duration = Duration::from_secs(60);

fn config() -> ServerConfig {
    let mut c = ServerConfig::default();
    c.http.listen = "127.0.0.1:0".parse().unwrap();
    c.zenoh.enabled = false;
    c.recording.enabled = false;
    c.foxglove.enabled = false;
    c.session.tick_hz = 20.0;
    c.ships = Vec::new();
    c
}

struct Api {
    server: RunningServer,
    base: String,
    client: reqwest::Client,
    token: Option<String>,
}

impl Api {
    async fn start(c: ServerConfig) -> Api {
        let server = server::start(c).await.unwrap();
        Api {
            base: format!("http://{}", server.http_addr),
            server,
            client: http_client(PATIENCE),
            token: None,
        }
    }

    async fn call(
        &self,
        method: reqwest::Method,
        path: &str,
        body: Option<Value>,
    ) -> (StatusCode, Value) {
        let mut req = self.client.request(method, format!("{}{path}", self.base));
        if let Some(t) = &self.token {
            req = req.bearer_auth(t);
        }
        if let Some(b) = body {
            req = req.body(b.to_string());
        }
        let resp = req.send().await.unwrap();
        let status = resp.status();
        let text = resp.text().await.unwrap();
        (status, serde_json::from_str(&text).unwrap_or(Value::Null))
    }

    async fn get(&self, path: &str) -> (StatusCode, Value) {
        self.call(reqwest::Method::GET, path, None).await
    }
    async fn put(&self, path: &str, b: Value) -> (StatusCode, Value) {
        self.call(reqwest::Method::PUT, path, Some(b)).await
    }
    async fn post(&self, path: &str, b: Value) -> (StatusCode, Value) {
        self.call(reqwest::Method::POST, path, Some(b)).await
    }
}

#[tokio::test]
async fn the_clock_pauses_resumes_and_scales() {
    let api = Api::start(config()).await;
    let (s, v) = api.get("/api/v1/sim").await;
    assert_eq!(s, 200);
    assert_eq!(
        (v["paused"].as_bool(), v["time_scale"].as_f64()),
        (Some(false), Some(1.0))
    );
    // 1.3× at 20 Hz is 1.3 steps per tick: rounded to 1 step, i.e. 1×.
    let (s, v) = api.put("/api/v1/sim", json!({"time_scale": 1.3})).await;
    assert_eq!(s, 200);
    assert_eq!(v["time_scale"], 1.0);
    let (s, v) = api.put("/api/v1/sim", json!({"time_scale": 4})).await;
    assert_eq!(
        (
            s.as_u16(),
            v["time_scale"].as_f64(),
            v["steps_per_tick"].as_u64()
        ),
        (200, Some(4.0), Some(4))
    );
    // Slow motion below a step per tick lowers the tick rate.
    let (_, v) = api.put("/api/v1/sim", json!({"time_scale": 0.25})).await;
    assert_eq!(
        (v["time_scale"].as_f64(), v["tick_hz"].as_f64()),
        (Some(0.25), Some(5.0))
    );
    for bad in [
        json!({"time_scale": 0.1}),
        json!({"tick_hz": 7}),
        json!({"paused": "yes"}),
        json!({"tick": 3}),
    ] {
        let (s, e) = api.put("/api/v1/sim", bad.clone()).await;
        assert!(s == 422, "{bad}: {s}");
        assert!(e["error"]["field"].is_string(), "{bad}: {e}");
    }
    let (_, v) = api
        .put("/api/v1/sim", json!({"paused": true, "time_scale": 1}))
        .await;
    assert_eq!(v["paused"], true);
    let frozen = v["tick"].as_u64().unwrap();
    tokio::time::sleep(Duration::from_millis(400)).await;
    let (_, v) = api.get("/api/v1/sim").await;
    assert_eq!(v["tick"].as_u64(), Some(frozen), "no tick while paused");
    assert_eq!(api.server.latest().borrow().tick, frozen);
    let (_, v) = api.put("/api/v1/sim", json!({"paused": false})).await;
    assert_eq!(v["paused"], false);
    let deadline = Instant::now() + PATIENCE;
    while api.get("/api/v1/sim").await.1["tick"].as_u64().unwrap() <= frozen {
        assert!(Instant::now() < deadline);
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    api.server.shutdown().await.unwrap();
}

#[tokio::test]
async fn place_and_autopilot() {
    let api = Api::start(config()).await;
    let (s, _) = api
        .post(
            "/api/v1/ships",
            json!({"id": "a", "model": "esso-osaka-3m", "speed_mps": 0.76, "rps": 10.0}),
        )
        .await;
    assert_eq!(s, 201);
    let (s, v) = api
        .put(
            "/api/v1/ships/a",
            json!({"heading_deg": 90, "lat_deg": 35.401}),
        )
        .await;
    assert_eq!(s, 200, "{v}");
    let st = &v["state"];
    assert!(
        (st["heading_deg"].as_f64().unwrap() - 90.0).abs() < 0.5,
        "{v}"
    );
    assert!(st["x_m"].as_f64().unwrap() > 100.0, "{v}");
    let (s, e) = api
        .put("/api/v1/ships/a", json!({"heading_deg": 400}))
        .await;
    assert_eq!(
        (s.as_u16(), e["error"]["field"].as_str()),
        (422, Some("heading_deg"))
    );
    let (s, _) = api
        .put("/api/v1/ships/nope", json!({"heading_deg": 1}))
        .await;
    assert_eq!(s, 404);
    // A 30° course change on the autopilot, run at 10×.
    api.put("/api/v1/sim", json!({"time_scale": 10})).await;
    let (s, v) = api
        .post("/api/v1/ships/a/helm", json!({"heading_deg": 120}))
        .await;
    assert_eq!(s, 202, "{v}");
    assert_eq!(v["order"]["heading_deg"], 120.0);
    let applied = v["applied_tick"].as_u64().unwrap();
    let (s, _) = api
        .post(
            "/api/v1/ships/a/helm",
            json!({"heading_deg": 120, "rudder_deg": 5}),
        )
        .await;
    assert_eq!(s, 422);
    let deadline = Instant::now() + PATIENCE;
    let mut peak: f64 = 0.0;
    loop {
        let (_, v) = api.get("/api/v1/ships/a").await;
        if v["tick"].as_u64().unwrap() < applied {
            continue;
        }
        assert_eq!(v["autopilot"]["engaged"], true, "{v}");
        assert_eq!(v["autopilot"]["heading_deg"], 120.0);
        let h = v["heading_deg"].as_f64().unwrap();
        peak = peak.max(h);
        if v["sim_time_s"].as_f64().unwrap() > 90.0 {
            assert!((h - 120.0).abs() < 1.0, "settled on 120: {h}");
            break;
        }
        assert!(Instant::now() < deadline);
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    assert!(peak < 124.0, "overshoot: {peak}");
    // A rudder order disengages it.
    let (_, ack) = api
        .post("/api/v1/ships/a/helm", json!({"rudder_deg": 0}))
        .await;
    let applied = ack["applied_tick"].as_u64().unwrap();
    let v = loop {
        let (_, v) = api.get("/api/v1/ships/a").await;
        if v["tick"].as_u64().unwrap() >= applied {
            break v;
        }
        assert!(Instant::now() < deadline);
        tokio::time::sleep(Duration::from_millis(20)).await;
    };
    assert_eq!(v["autopilot"]["engaged"], false, "{v}");
    api.server.shutdown().await.unwrap();
}

#[tokio::test]
async fn a_live_zigzag_matches_the_offline_cli() {
    let model = ShipRegistry::builtin().get("esso-osaka-3m").unwrap();
    let (offline, _) = wheelhouse::manoeuvre::drive::zigzag(
        model.clone(),
        &Conditions::default(),
        10.0,
        10.0,
        zigzag::Side::Starboard,
    )
    .unwrap();
    let api = Api::start(config()).await;
    api.post(
        "/api/v1/ships",
        json!({"id": "z", "model": "esso-osaka-3m", "heading_deg": 45, "speed_mps": offline.approach_speed_mps, "rps": offline.rps}),
    )
    .await;
    api.put("/api/v1/sim", json!({"time_scale": 20})).await;
    let (s, m) = api
        .post(
            "/api/v1/ships/z/manoeuvres",
            json!({"kind": "zigzag", "rudder_deg": 10, "heading_deg": 10, "first": "starboard"}),
        )
        .await;
    assert_eq!(s, 201, "{m}");
    let mid = m["id"].as_str().unwrap().to_owned();
    let (s, e) = api
        .post(
            "/api/v1/ships/z/manoeuvres",
            json!({"kind": "zigzag", "rudder_deg": 10, "heading_deg": 100, "first": "port"}),
        )
        .await;
    assert_eq!(
        (s.as_u16(), e["error"]["field"].as_str()),
        (422, Some("heading_deg"))
    );
    let deadline = Instant::now() + PATIENCE;
    let result = loop {
        let (_, v) = api.get(&format!("/api/v1/ships/z/manoeuvres/{mid}")).await;
        if v["state"] == "done" {
            break v["result"].clone();
        }
        assert!(
            ["approach", "running"].contains(&v["state"].as_str().unwrap()),
            "{v}"
        );
        assert!(Instant::now() < deadline);
        tokio::time::sleep(Duration::from_millis(50)).await;
    };
    let off = serde_json::to_value(&offline).unwrap();
    for key in ["first_overshoot_deg", "second_overshoot_deg"] {
        let (a, b) = (result[key].as_f64().unwrap(), off[key].as_f64().unwrap());
        assert!((a - b).abs() < 0.05, "{key}: live {a}, offline {b}");
    }
    let l = offline.length_m;
    let (a, b) = (
        result["initial_turning_distance_m"].as_f64().unwrap(),
        offline.initial_turning_distance_m,
    );
    assert!(
        (a - b).abs() < 0.001 * l,
        "initial turning distance: {a} vs {b}"
    );
    for key in ["length_m", "rps"] {
        assert_eq!(result[key], off[key]);
    }
    let (s, _) = api.get("/api/v1/ships/z/manoeuvres/m999").await;
    assert_eq!(s, 404);
    api.server.shutdown().await.unwrap();
}

#[tokio::test]
async fn tokens_401_and_403_and_a_helm_order_cancels_a_manoeuvre() {
    let mut c = config();
    let t = |name: &str, role, token: &str, ships: &[&str]| TokenSpec {
        name: name.into(),
        role,
        token: Some(token.into()),
        ships: ships.iter().map(|s| s.to_string()).collect(),
    };
    c.access = AccessSettings {
        tokens: vec![
            t("boss", Role::Instructor, "instructor-token", &[]),
            t("bridge-1", Role::Bridge, "bridge-1-token", &["a"]),
            t("eyes", Role::Observer, "observer-token", &[]),
        ],
    };
    let dir = std::env::temp_dir().join(format!(
        "wheelhouse-training-authors-{}-{}",
        std::process::id(),
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap()
            .as_nanos()
    ));
    c.recording.enabled = true;
    c.recording.dir = dir.clone();
    let mut api = Api::start(c).await;
    let recording = api.server.recording_path().unwrap().to_owned();
    let (s, e) = api.get("/api/v1/ships").await;
    assert_eq!(
        (s.as_u16(), e["error"]["code"].as_str()),
        (401, Some("unauthorized"))
    );
    api.token = Some("wrong-token".into());
    assert_eq!(api.get("/api/v1/sim").await.0, 401);
    api.token = Some("instructor-token".into());
    for id in ["a", "b"] {
        let (s, _) = api
            .post(
                "/api/v1/ships",
                json!({"id": id, "model": "kvlcc2-l7", "speed_mps": 1.0, "rps": 10.0}),
            )
            .await;
        assert_eq!(s, 201);
    }
    api.token = Some("bridge-1-token".into());
    assert_eq!(
        api.post("/api/v1/ships/a/helm", json!({"rudder_deg": 5}))
            .await
            .0,
        202
    );
    let (s, e) = api
        .post("/api/v1/ships/b/helm", json!({"rudder_deg": 5}))
        .await;
    assert_eq!(
        (s.as_u16(), e["error"]["code"].as_str()),
        (403, Some("forbidden"))
    );
    assert_eq!(api.put("/api/v1/sim", json!({"paused": true})).await.0, 403);
    assert_eq!(api.get("/api/v1/ships/b").await.0, 200);
    api.token = Some("observer-token".into());
    assert_eq!(
        api.post("/api/v1/ships/a/helm", json!({"rudder_deg": 1}))
            .await
            .0,
        403
    );
    assert_eq!(
        api.call(reqwest::Method::DELETE, "/api/v1/ships/a", None)
            .await
            .0,
        403
    );
    // Nothing the refused requests asked for happened.
    let (_, b) = api.get("/api/v1/ships/b").await;
    assert_eq!(b["rudder_order_deg"], 0.0);
    assert_eq!(api.get("/api/v1/sim").await.1["paused"], false);
    // The bridge's own helm order ends the manoeuvre it started.
    api.token = Some("bridge-1-token".into());
    let (s, m) = api
        .post(
            "/api/v1/ships/a/manoeuvres",
            json!({"kind": "turning", "rudder_deg": 35, "approach": "current"}),
        )
        .await;
    assert_eq!(s, 201, "{m}");
    assert_eq!(
        api.post(
            "/api/v1/ships/b/manoeuvres",
            json!({"kind": "turning", "rudder_deg": 35})
        )
        .await
        .0,
        403
    );
    tokio::time::sleep(Duration::from_millis(200)).await;
    api.post("/api/v1/ships/a/helm", json!({"rudder_deg": 0}))
        .await;
    let mid = m["id"].as_str().unwrap();
    let deadline = Instant::now() + PATIENCE;
    loop {
        let (_, v) = api.get(&format!("/api/v1/ships/a/manoeuvres/{mid}")).await;
        if v["state"] == "cancelled" {
            break;
        }
        assert!(Instant::now() < deadline, "{v}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    // Every instructor action is recorded with its author: the token's name.
    api.token = Some("instructor-token".into());
    let (s, e) = api
        .put("/api/v1/environment", json!({"wind_speed_mps": 5.0}))
        .await;
    assert_eq!(s, 200, "{e}");
    assert_eq!(api.put("/api/v1/sim", json!({"paused": true})).await.0, 200);
    assert_eq!(
        api.put("/api/v1/sim", json!({"paused": false})).await.0,
        200
    );
    let (s, e) = api
        .call(reqwest::Method::DELETE, "/api/v1/ships/b", None)
        .await;
    assert_eq!(s, 204, "{e}");
    api.server.shutdown().await.unwrap();
    let rec = wheelhouse::replay::read::Recorded::open(&recording).unwrap();
    let authors: Vec<(&str, &str)> = rec
        .session_events
        .iter()
        .map(|e| (e.kind.as_str(), e.author.as_str()))
        .collect();
    for kind in [
        "create_ship",
        "environment",
        "pause",
        "resume",
        "remove_ship",
    ] {
        assert!(
            authors.iter().any(|&(k, _)| k == kind),
            "no {kind} event in {authors:?}"
        );
    }
    for (kind, author) in &authors {
        let expected = if kind.starts_with("manoeuvre") {
            "bridge-1"
        } else {
            "boss"
        };
        assert_eq!(
            *author, expected,
            "{kind} recorded as {author:?}: {authors:?}"
        );
    }
    let _ = std::fs::remove_dir_all(dir);
}
