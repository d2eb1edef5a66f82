//! The HTTP API against the real server, started in-process on a free port (Zenoh and
//! recording off): ships created, listed, read, steered and removed; every kind of bad
//! request answered with its status and JSON error body, and changing nothing; the
//! OpenAPI document covering every route.

use std::time::{Duration, Instant};

use client_proto::{HelmAck, ModelInfo, ShipState};
use reqwest::{Method, StatusCode};
use serde_json::{json, Value};
use wheelhouse::config::{InitialShip, ServerConfig};
use wheelhouse::server::{self, RunningServer};
use wheelhouse_tests::{free_port, http_client};

/// Long enough for any tick-bound wait on a loaded machine, short enough to fail a hung
/// test in reasonable time.
const PATIENCE: Duration = Duration::from_secs(30);

struct Api {
    server: RunningServer,
    base: String,
    client: reqwest::Client,
}

fn test_config() -> ServerConfig {
    let mut config = ServerConfig::default();
    config.http.listen = "127.0.0.1:0".parse().unwrap();
    config.zenoh.enabled = false;
    config.recording.enabled = false;
    config.session.tick_hz = 20.0;
    config.ships = Vec::new();
    config
}

impl Api {
    async fn start(config: ServerConfig) -> Api {
        let server = server::start(config).await.expect("the server starts");
        assert_ne!(server.http_addr.port(), 0);
        assert!(server.http_addr.ip().is_loopback());
        Api {
            base: format!("http://{}", server.http_addr),
            server,
            client: http_client(PATIENCE),
        }
    }

    async fn send(
        &self,
        method: Method,
        path: &str,
        body: Option<&str>,
        content_type: Option<&str>,
    ) -> (StatusCode, reqwest::header::HeaderMap, Value) {
        let mut req = self.client.request(method, format!("{}{path}", self.base));
        if let Some(body) = body {
            req = req.body(body.to_owned());
        }
        if let Some(ct) = content_type {
            req = req.header(reqwest::header::CONTENT_TYPE, ct);
        }
        let resp = req.send().await.expect("the server answers");
        let status = resp.status();
        let headers = resp.headers().clone();
        let bytes = resp.bytes().await.unwrap();
        let value = if bytes.is_empty() {
            Value::Null
        } else {
            serde_json::from_slice(&bytes).unwrap_or_else(|e| {
                panic!(
                    "{path}: the body is not JSON ({e}): {:?}",
                    String::from_utf8_lossy(&bytes)
                )
            })
        };
        (status, headers, value)
    }

    async fn get(&self, path: &str) -> (StatusCode, Value) {
        let (s, _, v) = self.send(Method::GET, path, None, None).await;
        (s, v)
    }

    async fn post(&self, path: &str, body: &str) -> (StatusCode, Value) {
        let (s, _, v) = self
            .send(Method::POST, path, Some(body), Some("application/json"))
            .await;
        (s, v)
    }

    async fn create(&self, body: Value) -> ShipState {
        let (status, v) = self.post("/api/v1/ships", &body.to_string()).await;
        assert_eq!(status, StatusCode::CREATED, "{v}");
        serde_json::from_value(v).unwrap()
    }

    async fn ships(&self) -> Vec<ShipState> {
        let (status, v) = self.get("/api/v1/ships").await;
        assert_eq!(status, StatusCode::OK);
        serde_json::from_value(v).unwrap()
    }

    async fn ship(&self, id: &str) -> ShipState {
        let (status, v) = self.get(&format!("/api/v1/ships/{id}")).await;
        assert_eq!(status, StatusCode::OK, "{v}");
        serde_json::from_value(v).unwrap()
    }

    /// The ship's state once the session has reached `tick`.
    async fn ship_at(&self, id: &str, tick: u64) -> ShipState {
        let deadline = Instant::now() + PATIENCE;
        loop {
            let s = self.ship(id).await;
            if s.tick >= tick {
                return s;
            }
            assert!(Instant::now() < deadline, "tick {tick} never came");
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    }

    async fn model(&self, id: &str) -> ModelInfo {
        let (_, v) = self.get("/api/v1/models").await;
        let models: Vec<ModelInfo> = serde_json::from_value(v).unwrap();
        models.into_iter().find(|m| m.id == id).unwrap()
    }

    async fn stop(self) {
        self.server.shutdown().await.expect("a clean shutdown");
    }
}

/// The status, code and field of an error response, checking its shape on the way.
fn error_of(status: StatusCode, body: &Value) -> (u16, String, Option<String>) {
    let error = body
        .get("error")
        .unwrap_or_else(|| panic!("{status}: not an error body: {body}"));
    assert!(
        error["message"].as_str().is_some_and(|m| !m.is_empty()),
        "{body}"
    );
    let keys: Vec<&str> = error
        .as_object()
        .unwrap()
        .keys()
        .map(|k| k.as_str())
        .collect();
    assert!(
        keys.iter()
            .all(|k| ["code", "message", "field"].contains(k)),
        "{body}"
    );
    (
        status.as_u16(),
        error["code"].as_str().unwrap().to_owned(),
        error["field"].as_str().map(str::to_owned),
    )
}

fn expected(status: u16, code: &str, field: Option<&str>) -> (u16, String, Option<String>) {
    (status, code.to_owned(), field.map(str::to_owned))
}

/// A state with everything that changes from tick to tick by itself taken out: what a
/// rejected request must leave as it was (for a ship at rest with its engine stopped).
fn still(mut s: ShipState) -> ShipState {
    s.tick = 0;
    s.seq = 0;
    s.sim_time_s = 0.0;
    s.wall_time_unix_ms = 0;
    s
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn create_list_get_and_delete() {
    let api = Api::start(test_config()).await;
    assert!(api.ships().await.is_empty());

    let (status, headers, v) = api
        .send(
            Method::POST,
            "/api/v1/ships",
            Some(r#"{"id":"alpha","model":"kvlcc2","lat_deg":35.41,"lon_deg":139.81,"heading_deg":45,"speed_mps":3.0,"rps":1.0}"#),
            Some("application/json"),
        )
        .await;
    assert_eq!(status, StatusCode::CREATED, "{v}");
    assert_eq!(headers["location"], "/api/v1/ships/alpha");
    let alpha: ShipState = serde_json::from_value(v).unwrap();
    assert_eq!(
        (alpha.id.as_str(), alpha.model.as_str()),
        ("alpha", "kvlcc2")
    );
    assert_eq!(alpha.seq, 0);
    assert!((alpha.lat_deg - 35.41).abs() < 1e-9 && (alpha.lon_deg - 139.81).abs() < 1e-9);
    assert!(alpha.x_m > 1000.0 && alpha.y_m > 800.0, "{alpha:?}");
    assert_eq!(
        (alpha.heading_deg, alpha.u_mps, alpha.rps),
        (45.0, 3.0, 1.0)
    );
    assert_eq!(alpha.rps_order, 1.0);
    assert!((alpha.sog_kn - 3.0 / 0.514_444).abs() < 1e-3);
    assert!((alpha.cog_deg - 45.0).abs() < 1e-9);

    // Read-your-writes: the 201 came once the ship was in the latest frame.
    let got = api.ship("alpha").await;
    assert!(got.tick >= alpha.tick);

    // Omitted id: one is made up from the model; omitted values: at rest at the origin.
    let beta = api.create(json!({"model": "esso-osaka-3m"})).await;
    assert_eq!(beta.id, "esso-osaka-3m-1");
    assert_eq!(
        (beta.x_m, beta.y_m, beta.u_mps, beta.rps),
        (0.0, 0.0, 0.0, 0.0)
    );
    assert_eq!(
        (beta.lat_deg, beta.lon_deg, beta.heading_deg),
        (35.40, 139.80, 0.0)
    );

    let ids: Vec<String> = api.ships().await.into_iter().map(|s| s.id).collect();
    assert_eq!(ids, ["alpha", "esso-osaka-3m-1"]);

    // The ship moves on by itself: later ticks, contiguous seq, further north-east.
    let later = api.ship_at("alpha", alpha.tick + 5).await;
    assert_eq!(later.seq, later.tick - alpha.tick);
    assert!(later.x_m > alpha.x_m && later.y_m > alpha.y_m);

    let (status, _, v) = api
        .send(Method::DELETE, "/api/v1/ships/alpha", None, None)
        .await;
    assert_eq!(status, StatusCode::NO_CONTENT);
    assert_eq!(v, Value::Null);
    let (status, v) = api.get("/api/v1/ships/alpha").await;
    assert_eq!(
        error_of(status, &v),
        expected(404, "unknown_ship", None),
        "gone at once after the 204"
    );
    let (status, _, v) = api
        .send(Method::DELETE, "/api/v1/ships/alpha", None, None)
        .await;
    assert_eq!(error_of(status, &v), expected(404, "unknown_ship", None));
    let ids: Vec<String> = api.ships().await.into_iter().map(|s| s.id).collect();
    assert_eq!(ids, ["esso-osaka-3m-1"]);
    // The id is free again.
    api.create(json!({"id": "alpha", "model": "kvlcc2"})).await;
    api.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn helm_orders_turn_the_ship_the_right_way() {
    let api = Api::start(test_config()).await;
    let model = api.model("esso-osaka-3m").await;
    assert!(model.approach_speed_mps > 0.0);
    for id in ["stbd", "port"] {
        api.create(json!({
            "id": id,
            "model": "esso-osaka-3m",
            "speed_mps": model.approach_speed_mps,
            "rps": model.approach_rps,
        }))
        .await;
    }

    let (status, v) = api
        .post("/api/v1/ships/stbd/helm", r#"{"rudder_deg": 20}"#)
        .await;
    assert_eq!(status, StatusCode::ACCEPTED, "{v}");
    let ack: HelmAck = serde_json::from_value(v).unwrap();
    assert_eq!(ack.id, "stbd");
    assert_eq!((ack.order.rudder_deg, ack.order.rps), (Some(20.0), None));
    let (status, v) = api
        .post(
            "/api/v1/ships/port/helm",
            r#"{"rudder_deg": -20, "rps": 15.0}"#,
        )
        .await;
    assert_eq!(status, StatusCode::ACCEPTED, "{v}");
    let port_ack: HelmAck = serde_json::from_value(v).unwrap();

    // The order is in force from the tick the ack names, and not before.
    let at = api.ship_at("stbd", ack.applied_tick).await;
    assert!(at.tick >= ack.applied_tick);
    assert_eq!(at.rudder_order_deg, 20.0);
    assert!(ack.applied_tick > 0);

    // Three seconds of sim time later: the rudder has moved toward its order and the
    // ship has turned to starboard (heading up from 000), the other one to port. (The
    // 3 m model at half ahead turns under a degree a second.)
    let ticks = 60;
    let stbd = api.ship_at("stbd", ack.applied_tick + ticks).await;
    assert!(stbd.rudder_deg > 5.0 && stbd.rudder_deg <= 20.0, "{stbd:?}");
    assert!(stbd.r_degps > 0.0, "{stbd:?}");
    assert!(
        stbd.heading_deg > 0.3 && stbd.heading_deg < 180.0,
        "{stbd:?}"
    );
    let port = api.ship_at("port", port_ack.applied_tick + ticks).await;
    assert!(
        port.rudder_deg < -5.0 && port.rudder_deg >= -20.0,
        "{port:?}"
    );
    assert!(port.r_degps < 0.0, "{port:?}");
    assert!(
        port.heading_deg > 180.0 && port.heading_deg < 359.7,
        "{port:?}"
    );
    assert_eq!((port.rps_order, port.rudder_order_deg), (15.0, -20.0));
    assert!(
        port.rps > model.approach_rps,
        "revolutions rising: {port:?}"
    );

    // A later order with one field keeps the other.
    let (status, _) = api
        .post("/api/v1/ships/port/helm", r#"{"rudder_deg": 0}"#)
        .await;
    assert_eq!(status, StatusCode::ACCEPTED);
    let (_, v) = api.get("/health").await;
    let now = v["tick"].as_u64().unwrap();
    let port = api.ship_at("port", now + 2).await;
    assert_eq!((port.rudder_order_deg, port.rps_order), (0.0, 15.0));
    api.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_requests_get_their_status_and_change_nothing() {
    let mut config = test_config();
    config.ships = vec![InitialShip {
        id: Some("hold".into()),
        model: "kvlcc2".into(),
        lat_deg: None,
        lon_deg: None,
        heading_deg: Some(90.0),
        speed_mps: None,
        rps: None,
        approach: false,
        owner: None,
        process: None,
        ..InitialShip::default()
    }];
    let api = Api::start(config).await;
    let before: Vec<ShipState> = api.ships().await.into_iter().map(still).collect();
    assert_eq!(before.len(), 1);

    let json_ct = Some("application/json");
    let big = format!(
        r#"{{"rudder_deg": 1, "pad": "{}"}}"#,
        "x".repeat(100 * 1024)
    );
    type Case<'a> = (
        Method,
        &'a str,
        Option<&'a str>,
        (u16, &'a str, Option<&'a str>),
    );
    let cases: Vec<Case> = vec![
        // Not JSON.
        (
            Method::POST,
            "/api/v1/ships",
            Some(r#"{"model": "#),
            (400, "malformed_json", None),
        ),
        (
            Method::POST,
            "/api/v1/ships/hold/helm",
            Some("rudder 10"),
            (400, "malformed_json", None),
        ),
        (
            Method::POST,
            "/api/v1/ships/hold/helm",
            Some(""),
            (400, "malformed_json", None),
        ),
        // JSON of the wrong shape.
        (
            Method::POST,
            "/api/v1/ships",
            Some(r#"{"model":"kvlcc2","colour":"red"}"#),
            (422, "invalid_field", Some("colour")),
        ),
        (
            Method::POST,
            "/api/v1/ships",
            Some(r#"{"model": 5}"#),
            (422, "invalid_field", Some("model")),
        ),
        (
            Method::POST,
            "/api/v1/ships",
            Some("{}"),
            (422, "invalid_field", Some("model")),
        ),
        (
            Method::POST,
            "/api/v1/ships/hold/helm",
            Some(r#"{"rudder": 10}"#),
            (422, "invalid_field", Some("rudder")),
        ),
        (
            Method::POST,
            "/api/v1/ships/hold/helm",
            Some(r#"{"rudder_deg": "hard"}"#),
            (422, "invalid_field", Some("rudder_deg")),
        ),
        (
            Method::POST,
            "/api/v1/ships/hold/helm",
            Some("[10]"),
            (422, "invalid_body", None),
        ),
        // Values out of range.
        (
            Method::POST,
            "/api/v1/ships/hold/helm",
            Some(r#"{"rudder_deg": 35.5}"#),
            (422, "out_of_range", Some("rudder_deg")),
        ),
        (
            Method::POST,
            "/api/v1/ships/hold/helm",
            Some(r#"{"rudder_deg": -36}"#),
            (422, "out_of_range", Some("rudder_deg")),
        ),
        (
            Method::POST,
            "/api/v1/ships/hold/helm",
            Some(r#"{"rps": 3.5}"#),
            (422, "out_of_range", Some("rps")),
        ),
        (
            Method::POST,
            "/api/v1/ships/hold/helm",
            Some(r#"{"rudder_deg": 5, "rps": -2.5}"#),
            (422, "out_of_range", Some("rps")),
        ),
        (
            Method::POST,
            "/api/v1/ships/hold/helm",
            Some("{}"),
            (422, "empty_order", None),
        ),
        (
            Method::POST,
            "/api/v1/ships",
            Some(r#"{"model":"kvlcc2","lat_deg":91}"#),
            (422, "out_of_range", Some("lat_deg")),
        ),
        (
            Method::POST,
            "/api/v1/ships",
            Some(r#"{"model":"kvlcc2","lon_deg":-181}"#),
            (422, "out_of_range", Some("lon_deg")),
        ),
        (
            Method::POST,
            "/api/v1/ships",
            Some(r#"{"model":"kvlcc2","heading_deg":360}"#),
            (422, "out_of_range", Some("heading_deg")),
        ),
        (
            Method::POST,
            "/api/v1/ships",
            Some(r#"{"model":"kvlcc2","speed_mps":-1}"#),
            (422, "out_of_range", Some("speed_mps")),
        ),
        (
            Method::POST,
            "/api/v1/ships",
            Some(r#"{"model":"kvlcc2","speed_mps":100}"#),
            (422, "out_of_range", Some("speed_mps")),
        ),
        (
            Method::POST,
            "/api/v1/ships",
            Some(r#"{"model":"kvlcc2","rps":9}"#),
            (422, "out_of_range", Some("rps")),
        ),
        // Bad ids, unknown things, conflicts.
        (
            Method::POST,
            "/api/v1/ships",
            Some(r#"{"id":"no spaces","model":"kvlcc2"}"#),
            (422, "invalid_id", Some("id")),
        ),
        (
            Method::POST,
            "/api/v1/ships",
            Some(r#"{"id":"a/b","model":"kvlcc2"}"#),
            (422, "invalid_id", Some("id")),
        ),
        (
            Method::POST,
            "/api/v1/ships",
            Some(r#"{"id":"","model":"kvlcc2"}"#),
            (422, "invalid_id", Some("id")),
        ),
        (
            Method::POST,
            "/api/v1/ships",
            Some(r#"{"model":"titanic"}"#),
            (404, "unknown_model", Some("model")),
        ),
        (
            Method::POST,
            "/api/v1/ships",
            Some(r#"{"id":"hold","model":"esso-osaka"}"#),
            (409, "duplicate_id", Some("id")),
        ),
        (
            Method::POST,
            "/api/v1/ships/nobody/helm",
            Some(r#"{"rudder_deg": 5}"#),
            (404, "unknown_ship", None),
        ),
        (
            Method::GET,
            "/api/v1/ships/nobody",
            None,
            (404, "unknown_ship", None),
        ),
        (
            Method::DELETE,
            "/api/v1/ships/nobody",
            None,
            (404, "unknown_ship", None),
        ),
        // The framework's own rejections.
        (
            Method::GET,
            "/api/v1/nothing-here",
            None,
            (404, "not_found", None),
        ),
        (Method::GET, "/no-such-page", None, (404, "not_found", None)),
        (
            Method::PUT,
            "/api/v1/ships",
            Some("{}"),
            (405, "method_not_allowed", None),
        ),
        (
            Method::POST,
            "/api/v1/models",
            Some("{}"),
            (405, "method_not_allowed", None),
        ),
        (
            Method::GET,
            "/api/v1/ships/hold/helm",
            None,
            (405, "method_not_allowed", None),
        ),
        (
            Method::PATCH,
            "/api/v1/ships/hold",
            Some("{}"),
            (405, "method_not_allowed", None),
        ),
        (
            Method::POST,
            "/api/v1/ships/hold/helm",
            Some(big.as_str()),
            (413, "body_too_large", None),
        ),
        (
            Method::POST,
            "/api/v1/ships",
            Some(big.as_str()),
            (413, "body_too_large", None),
        ),
    ];
    for (method, path, body, (status, code, field)) in cases {
        let (got, headers, v) = api.send(method.clone(), path, body, json_ct).await;
        assert_eq!(
            error_of(got, &v),
            expected(status, code, field),
            "{method} {path} {:?}",
            body.map(|b| &b[..b.len().min(80)])
        );
        assert!(
            headers["content-type"]
                .to_str()
                .unwrap()
                .starts_with("application/json"),
            "{method} {path}"
        );
        if status == 405 {
            assert!(headers.contains_key("allow"), "{method} {path}");
        }
    }

    // A number too large to be finite is refused too, whichever rule catches it.
    let (got, _, v) = api
        .send(
            Method::POST,
            "/api/v1/ships/hold/helm",
            Some(r#"{"rudder_deg": 1e999}"#),
            json_ct,
        )
        .await;
    let (status, _, _) = error_of(got, &v);
    assert!(status == 400 || status == 422, "{got} {v}");

    // Nothing changed: the same ship, at rest, with the same orders, and no new one.
    let after: Vec<ShipState> = api.ships().await.into_iter().map(still).collect();
    assert_eq!(after, before);
    api.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn json_bodies_are_read_whatever_their_content_type() {
    let api = Api::start(test_config()).await;
    for (i, ct) in [
        Some("text/plain"),
        None,
        Some("application/x-www-form-urlencoded"),
    ]
    .into_iter()
    .enumerate()
    {
        let id = format!("s{i}");
        let body = json!({"id": id, "model": "kvlcc2"}).to_string();
        let (status, _, v) = api
            .send(Method::POST, "/api/v1/ships", Some(&body), ct)
            .await;
        assert_eq!(status, StatusCode::CREATED, "{ct:?}: {v}");
        let (status, _, v) = api
            .send(
                Method::POST,
                &format!("/api/v1/ships/{id}/helm"),
                Some(r#"{"rudder_deg": 10}"#),
                ct,
            )
            .await;
        assert_eq!(status, StatusCode::ACCEPTED, "{ct:?}: {v}");
        assert_eq!(v["order"]["rudder_deg"], 10.0);
    }
    assert_eq!(api.ships().await.len(), 3);
    api.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_fleet_size_limit_is_a_clear_conflict() {
    let mut config = test_config();
    config.session.max_ships = 2;
    let api = Api::start(config).await;
    api.create(json!({"model": "kvlcc2"})).await;
    api.create(json!({"model": "kvlcc2"})).await;
    let (status, v) = api.post("/api/v1/ships", r#"{"model":"kvlcc2"}"#).await;
    assert_eq!(error_of(status, &v), expected(409, "fleet_full", None));
    assert_eq!(api.ships().await.len(), 2);
    api.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn health_and_models() {
    let mut config = test_config();
    config.ships = ServerConfig::default().ships;
    let api = Api::start(config).await;
    let (status, h) = api.get("/health").await;
    assert_eq!(status, StatusCode::OK);
    assert_eq!(h["status"], "ok");
    assert_eq!(h["version"], env!("CARGO_PKG_VERSION"));
    assert!(h["uptime_s"].as_f64().unwrap() >= 0.0);
    assert!(h["tick"].as_u64().is_some());
    assert_eq!(h["ships"], 2);
    assert!(h["late_ticks"].as_u64().is_some());
    assert_eq!(h["process_id"], "wheelhouse");
    assert_eq!(h["zenoh"]["enabled"], false);
    assert_eq!(h["recording"]["enabled"], false);

    // The default fleet, at its approach condition.
    let ships = api.ships().await;
    let ids: Vec<&str> = ships.iter().map(|s| s.id.as_str()).collect();
    assert_eq!(ids, ["esso-osaka", "kvlcc2"]);
    let kvlcc2_model = api.model("kvlcc2").await;
    let kvlcc2 = &ships[1];
    assert_eq!(kvlcc2.rps, kvlcc2_model.approach_rps);
    assert!((kvlcc2.u_mps - kvlcc2_model.approach_speed_mps).abs() < 0.01);

    let (status, v) = api.get("/api/v1/models").await;
    assert_eq!(status, StatusCode::OK);
    let models: Vec<ModelInfo> = serde_json::from_value(v).unwrap();
    let mut ids: Vec<&str> = models.iter().map(|m| m.id.as_str()).collect();
    ids.sort();
    for id in ["esso-osaka", "esso-osaka-3m", "kvlcc2", "kvlcc2-l7"] {
        assert!(ids.contains(&id), "{id} in {ids:?}");
    }
    let kvlcc2 = models.iter().find(|m| m.id == "kvlcc2").unwrap();
    assert_eq!(kvlcc2.length_m, 320.0);
    assert_eq!(kvlcc2.max_rudder_deg, 35.0);
    // About 15.5 kn at its approach revolutions.
    assert!(
        (7.0..9.0).contains(&kvlcc2.approach_speed_mps),
        "{kvlcc2:?}"
    );
    api.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_openapi_document_covers_every_route() {
    let api = Api::start(test_config()).await;
    let (status, doc) = api.get("/api/v1/openapi.json").await;
    assert_eq!(status, StatusCode::OK);
    assert!(doc["openapi"].as_str().unwrap().starts_with("3."));
    let documented: Vec<(String, String)> = doc["paths"]
        .as_object()
        .unwrap()
        .iter()
        .flat_map(|(path, item)| {
            item.as_object()
                .unwrap()
                .keys()
                .filter(|k| k.as_str() != "parameters")
                .map(move |m| (m.to_uppercase(), path.clone()))
        })
        .collect();
    let served: Vec<(String, String)> = wheelhouse::http::routes()
        .into_iter()
        .map(|(m, p, _)| (m.to_owned(), p.to_owned()))
        .collect();
    for route in &served {
        assert!(documented.contains(route), "{route:?} is not documented");
    }
    assert_eq!(documented.len(), served.len());

    // Every documented operation is really served (DELETE last: it removes the ship).
    api.create(json!({"id": "doc", "model": "kvlcc2"})).await;
    // A manoeuvre for the manoeuvre paths ({mid} = m1).
    let manoeuvre = r#"{"kind": "turning", "rudder_deg": 35, "approach": "current"}"#;
    let (status, _, _) = api
        .send(
            Method::POST,
            "/api/v1/ships/doc/manoeuvres",
            Some(manoeuvre),
            None,
        )
        .await;
    assert_eq!(status, StatusCode::CREATED);
    // An NMEA output for the NMEA paths (UDP to a loopback port nobody listens on).
    let nmea_body = json!({"ship": "doc", "udp": format!("127.0.0.1:{}", free_port())}).to_string();
    // A chart for the chart paths (issue 21), so that GET finds one.
    let chart = r#"{"type":"FeatureCollection","features":[]}"#;
    let (status, _, v) = api
        .send(Method::PUT, "/api/v1/chart", Some(chart), None)
        .await;
    assert_eq!(status, StatusCode::OK, "{v}");
    for _ in 0..200 {
        let (status, _, _) = api.send(Method::GET, "/api/v1/chart", None, None).await;
        if status.is_success() {
            break;
        }
        tokio::time::sleep(std::time::Duration::from_millis(20)).await;
    }
    let mut ops = documented.clone();
    ops.sort_by_key(|(m, _)| m == "DELETE");
    let mut nmea_id = String::new();
    for (method, path) in ops {
        // The live stream never ends: its own tests read it (tests/tests/stations.rs).
        if doc["paths"][path.as_str()]["get"]["x-endless-stream"] == json!(true) {
            continue;
        }
        let path = if path == "/api/v1/nmea/{id}" {
            format!("/api/v1/nmea/{nmea_id}")
        } else {
            path.replace("{id}", "doc")
                .replace("{mid}", "m1")
                .replace("{name}", "ShipState")
        };
        let body = match path.as_str() {
            "/api/v1/nmea" if method == "POST" => Some(nmea_body.as_str()),
            "/api/v1/ships" => Some(r#"{"model":"kvlcc2"}"#),
            p if p.ends_with("/helm") => Some(r#"{"rudder_deg": 1}"#),
            p if p.ends_with("/manoeuvres") => Some(manoeuvre),
            "/api/v1/ships/doc" if method == "PUT" => Some(r#"{"heading_deg": 10}"#),
            "/api/v1/sim" if method == "PUT" => Some(r#"{"time_scale": 1}"#),
            "/api/v1/environment" if method == "PUT" => Some("{}"),
            "/api/v1/chart" if method == "PUT" => Some(chart),
            _ => None,
        };
        let (status, _, v) = api.send(method.parse().unwrap(), &path, body, None).await;
        assert!(status.is_success(), "{method} {path}: {status} {v}");
        if path == "/api/v1/nmea" && method == "POST" {
            nmea_id = v["id"].as_str().expect("the new output's id").to_owned();
        }
        let doc_path = if path.starts_with("/api/v1/nmea/") {
            "/api/v1/nmea/{id}".to_owned()
        } else {
            path.replace("doc", "{id}")
                .replace("m1", "{mid}")
                .replace("ShipState", "{name}")
        };
        let declared = &doc["paths"][doc_path.as_str()][method.to_lowercase().as_str()]
            ["responses"][status.as_str()];
        assert!(
            declared.is_object(),
            "{method} {path}: {status} is not documented"
        );
    }
    api.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn shutdown_closes_the_port_and_ends_with_a_last_frame() {
    let mut config = test_config();
    config.ships = ServerConfig::default().ships;
    let api = Api::start(config).await;
    let addr = api.server.http_addr;
    let mut latest = api.server.latest();
    let (status, _) = api.get("/health").await;
    assert_eq!(status, StatusCode::OK);
    api.stop().await;
    let last = latest.borrow_and_update().clone();
    assert!(last.last, "the final frame is marked last");
    assert_eq!(last.states.len(), 2);
    assert!(tokio::net::TcpStream::connect(addr).await.is_err());
}
