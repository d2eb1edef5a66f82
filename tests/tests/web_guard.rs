//! The web guard against the real server: a page of another origin cannot steer a ship
//! (403 `forbidden_origin`, before anything is decoded, nothing changed), a rebound name
//! cannot reach the API (421 `forbidden_host`, GETs included), `curl -d` without an
//! Origin still works, CORS answers only configured origins, and a non-loopback listener
//! without tokens is refused at start. The drive-by `fetch` is made by headless Chromium
//! from a page served by a second loopback server on another port.

use wheelhouse_tests::{binary, chromium, http_client};

use std::io::{Read, Write};
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use reqwest::header::{HeaderMap, HeaderValue, HOST, ORIGIN};
use reqwest::{Method, StatusCode};
use serde_json::Value;
use wheelhouse::config::{InitialShip, ServerConfig};
use wheelhouse::server::{self, RunningServer};

const PATIENCE: Duration = Duration::from_secs(30);

fn config(allowed_origins: &[String]) -> ServerConfig {
    let mut config = ServerConfig::default();
    config.http.listen = "127.0.0.1:0".parse().unwrap();
    config.http.allowed_origins = allowed_origins.to_vec();
    config.zenoh.enabled = false;
    config.recording.enabled = false;
    config.session.tick_hz = 20.0;
    config.ships = vec![InitialShip {
        id: Some("kvlcc2".into()),
        model: "kvlcc2".into(),
        ..Default::default()
    }];
    config
}

struct Api {
    server: RunningServer,
    base: String,
    client: reqwest::Client,
}

impl Api {
    async fn start(config: ServerConfig) -> Api {
        let server = server::start(config).await.expect("the server starts");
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
        headers: &[(&str, &str)],
        body: Option<&str>,
    ) -> (StatusCode, HeaderMap, Value) {
        let mut req = self.client.request(method, format!("{}{path}", self.base));
        for (k, v) in headers {
            req = req.header(*k, HeaderValue::from_str(v).unwrap());
        }
        if let Some(body) = body {
            req = req.body(body.to_owned());
        }
        let resp = req.send().await.expect("the server answers");
        let (status, headers) = (resp.status(), resp.headers().clone());
        let bytes = resp.bytes().await.unwrap();
        let value = serde_json::from_slice(&bytes).unwrap_or(Value::Null);
        (status, headers, value)
    }

    async fn rudder_order(&self) -> f64 {
        let (status, _, ship) = self
            .send(Method::GET, "/api/v1/ships/kvlcc2", &[], None)
            .await;
        assert_eq!(status, StatusCode::OK, "{ship}");
        ship["rudder_order_deg"].as_f64().unwrap()
    }

    /// Waits until the ship's rudder order is `want` (an accepted order shows from the
    /// next tick).
    async fn wait_rudder_order(&self, want: f64) {
        let deadline = Instant::now() + PATIENCE;
        while self.rudder_order().await != want {
            assert!(
                Instant::now() < deadline,
                "the rudder order never became {want}"
            );
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    }

    fn port(&self) -> u16 {
        self.server.http_addr.port()
    }
}

fn assert_error(status: StatusCode, body: &Value, want: StatusCode, code: &str, field: &str) {
    assert_eq!(status, want, "{body}");
    assert_eq!(body["error"]["code"], code, "{body}");
    assert_eq!(body["error"]["field"], field, "{body}");
    assert!(
        body["error"]["message"].as_str().unwrap().len() > 20,
        "{body}"
    );
}

const HELM: &str = "/api/v1/ships/kvlcc2/helm";
const ORDER: &str = r#"{"rudder_deg":35}"#;

#[tokio::test]
async fn a_foreign_origin_cannot_change_state_and_changes_nothing() {
    let api = Api::start(config(&[])).await;
    let own = format!("http://127.0.0.1:{}", api.port());
    for origin in [
        "http://evil.example",
        "null",
        "http://127.0.0.1:1",
        "https://127.0.0.1",
    ] {
        let (status, _, body) = api
            .send(
                Method::POST,
                HELM,
                &[("origin", origin), ("content-type", "text/plain")],
                Some(ORDER),
            )
            .await;
        assert_error(
            status,
            &body,
            StatusCode::FORBIDDEN,
            "forbidden_origin",
            "Origin",
        );
        // Refused before decoding: a body that is not even JSON gets the same answer.
        let (status, _, body) = api
            .send(
                Method::PUT,
                "/api/v1/environment",
                &[("origin", origin)],
                Some("{not json"),
            )
            .await;
        assert_error(
            status,
            &body,
            StatusCode::FORBIDDEN,
            "forbidden_origin",
            "Origin",
        );
        let (status, _, body) = api
            .send(
                Method::DELETE,
                "/api/v1/ships/kvlcc2",
                &[("origin", origin)],
                None,
            )
            .await;
        assert_error(
            status,
            &body,
            StatusCode::FORBIDDEN,
            "forbidden_origin",
            "Origin",
        );
    }
    // Let any (wrongly) accepted order reach a tick before looking.
    tokio::time::sleep(Duration::from_millis(300)).await;
    assert_eq!(
        api.rudder_order().await,
        0.0,
        "a refused order changed the ship"
    );
    let (status, _, ships) = api.send(Method::GET, "/api/v1/ships", &[], None).await;
    assert_eq!(status, StatusCode::OK);
    assert_eq!(
        ships.as_array().unwrap().len(),
        1,
        "a refused DELETE removed the ship"
    );

    // Reads are the browser's to refuse (no CORS headers): they are answered.
    let (status, headers, _) = api
        .send(
            Method::GET,
            "/api/v1/ships",
            &[("origin", "http://evil.example")],
            None,
        )
        .await;
    assert_eq!(status, StatusCode::OK);
    assert!(headers.get("access-control-allow-origin").is_none());

    // The server's own origin may steer, as may curl (no Origin, any Content-Type).
    let (status, _, body) = api
        .send(
            Method::POST,
            HELM,
            &[("origin", own.as_str())],
            Some(r#"{"rudder_deg":10}"#),
        )
        .await;
    assert_eq!(status, StatusCode::ACCEPTED, "{body}");
    api.wait_rudder_order(10.0).await;
    let (status, _, body) = api
        .send(
            Method::POST,
            HELM,
            &[("content-type", "application/x-www-form-urlencoded")],
            Some(ORDER),
        )
        .await;
    assert_eq!(status, StatusCode::ACCEPTED, "{body}");
    api.wait_rudder_order(35.0).await;
    api.server.shutdown().await.unwrap();
}

#[tokio::test]
async fn a_rebound_host_name_is_refused_on_every_route() {
    let api = Api::start(config(&[])).await;
    let port = api.port();
    for host in [
        format!("evil.example:{port}"),
        format!("127.0.0.1.nip.example:{port}"),
        format!("127.0.0.1:{}", port.wrapping_add(1)),
        "localhost".to_owned(),
    ] {
        for (method, path) in [
            (Method::GET, "/health"),
            (Method::GET, "/api/v1/ships"),
            (Method::GET, "/api/v1/openapi.json"),
            (Method::POST, HELM),
        ] {
            let (status, _, body) = api
                .send(
                    method.clone(),
                    path,
                    &[(HOST.as_str(), host.as_str())],
                    Some(ORDER),
                )
                .await;
            assert_error(
                status,
                &body,
                StatusCode::MISDIRECTED_REQUEST,
                "forbidden_host",
                "Host",
            );
        }
    }
    assert_eq!(api.rudder_order().await, 0.0);
    for host in [
        format!("localhost:{port}"),
        format!("127.0.0.1:{port}"),
        format!("[::1]:{port}"),
    ] {
        let (status, _, body) = api
            .send(
                Method::GET,
                "/api/v1/ships",
                &[(HOST.as_str(), host.as_str())],
                None,
            )
            .await;
        assert_eq!(status, StatusCode::OK, "{host}: {body}");
    }
    api.server.shutdown().await.unwrap();
}

#[tokio::test]
async fn configured_hosts_and_origins_and_cors_for_them_only() {
    let friend = "http://instructor.example:3000".to_owned();
    let mut config = config(std::slice::from_ref(&friend));
    config.http.allowed_hosts = vec!["sim.example".into()];
    let api = Api::start(config).await;
    let (status, _, body) = api
        .send(
            Method::GET,
            "/api/v1/ships",
            &[(HOST.as_str(), "sim.example:8443")],
            None,
        )
        .await;
    assert_eq!(status, StatusCode::OK, "{body}");

    // A preflight from the configured origin is answered with CORS headers...
    let (status, headers, _) = api
        .send(
            Method::OPTIONS,
            HELM,
            &[
                (ORIGIN.as_str(), friend.as_str()),
                ("access-control-request-method", "POST"),
                ("access-control-request-headers", "content-type"),
            ],
            None,
        )
        .await;
    assert!(status.is_success(), "{status}");
    assert_eq!(headers["access-control-allow-origin"], friend.as_str());
    // ...and its order is accepted; another origin gets neither.
    let (status, headers, body) = api
        .send(
            Method::POST,
            HELM,
            &[(ORIGIN.as_str(), friend.as_str())],
            Some(ORDER),
        )
        .await;
    assert_eq!(status, StatusCode::ACCEPTED, "{body}");
    assert_eq!(headers["access-control-allow-origin"], friend.as_str());
    api.wait_rudder_order(35.0).await;
    let (_, headers, _) = api
        .send(
            Method::OPTIONS,
            HELM,
            &[
                (ORIGIN.as_str(), "http://evil.example"),
                ("access-control-request-method", "POST"),
            ],
            None,
        )
        .await;
    assert!(headers.get("access-control-allow-origin").is_none());
    let (status, _, body) = api
        .send(
            Method::POST,
            HELM,
            &[(ORIGIN.as_str(), "http://evil.example")],
            Some(r#"{"rudder_deg":-5}"#),
        )
        .await;
    assert_error(
        status,
        &body,
        StatusCode::FORBIDDEN,
        "forbidden_origin",
        "Origin",
    );
    api.server.shutdown().await.unwrap();
}

#[tokio::test]
async fn an_open_server_beyond_loopback_is_refused_at_start() {
    let mut config = config(&[]);
    config.http.listen = "0.0.0.0:0".parse().unwrap();
    let e = match server::start(config.clone()).await {
        Ok(_) => panic!("an open server on 0.0.0.0 started"),
        Err(e) => format!("{e:#}"),
    };
    assert!(e.contains("--insecure-open") && e.contains("tokens"), "{e}");
    // Bad [http] entries are named at start.
    let mut config = self::config(&["evil.example".into()]);
    config.http.allowed_hosts.clear();
    assert!(format!("{:#}", config.check().unwrap_err()).contains("http.allowed_origins[0]"));
}

#[test]
fn the_cli_refuses_an_open_server_beyond_loopback_and_says_why() {
    // Bounded: a server that wrongly starts is killed after 60 s and the test fails.
    let mut child = Command::new(binary())
        .args(["serve", "--http", "0.0.0.0:0", "--no-zenoh", "--no-record"])
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(60);
    while child.try_wait().unwrap().is_none() {
        if Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            panic!("an open server on 0.0.0.0 started instead of refusing");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let out = child.wait_with_output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--insecure-open"), "{err}");
    assert!(err.contains("no access tokens"), "{err}");
}

// ---- the drive-by page in headless Chromium ------------------------------------------

/// Serves the page in the returned slot as text/html on a loopback port of its own until
/// the process ends (the slot is filled once the API's port is known).
fn serve_page() -> (u16, std::sync::Arc<std::sync::Mutex<String>>) {
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port();
    let slot = std::sync::Arc::new(std::sync::Mutex::new(String::new()));
    let page_slot = slot.clone();
    std::thread::spawn(move || {
        for stream in listener.incoming() {
            let Ok(mut stream) = stream else { continue };
            let mut buf = [0u8; 4096];
            let _ = stream.set_read_timeout(Some(Duration::from_secs(5)));
            let _ = stream.read(&mut buf);
            let page = page_slot.lock().unwrap().clone();
            let head = format!(
                "HTTP/1.1 200 OK\r\ncontent-type: text/html; charset=utf-8\r\n\
                 content-length: {}\r\nconnection: close\r\n\r\n",
                page.len()
            );
            let _ = stream.write_all(head.as_bytes());
            let _ = stream.write_all(page.as_bytes());
        }
    });
    (port, slot)
}

/// The drive-by page: a simple (no preflight) cross-origin POST of a helm order.
fn drive_by_page(api_port: u16) -> String {
    format!(
        r#"<!doctype html><html><body><pre id="result">pending</pre><script>
fetch('http://127.0.0.1:{api_port}/api/v1/ships/kvlcc2/helm', {{method: 'POST', body: '{ORDER}'}})
  .then(r => {{ document.getElementById('result').textContent = 'status ' + r.status; }})
  .catch(e => {{ document.getElementById('result').textContent = 'refused ' + e; }});
</script></body></html>"#
    )
}

/// The page's `#result` after Chromium ran it.
fn run_in_chromium(browser: &PathBuf, url: &str, name: &str) -> String {
    let dom = chromium::dump_dom(
        browser,
        url,
        "web-guard",
        name,
        &["--virtual-time-budget=10000"],
    );
    let start = dom
        .find("<pre id=\"result\">")
        .unwrap_or_else(|| panic!("no #result:\n{dom}"));
    let rest = &dom[start + "<pre id=\"result\">".len()..];
    rest[..rest.find("</pre>").unwrap()].to_owned()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_drive_by_fetch_from_another_origin_in_chromium_steers_nothing() {
    let Some(browser) = chromium::browser() else {
        if std::env::var_os("CI").is_some() {
            panic!("CI is set and neither chromium nor chromium-browser is on PATH (.ci/run installs Debian's chromium)");
        }
        println!("skipped: neither chromium nor chromium-browser is on PATH (CI unset)");
        return;
    };
    // The guarded server: the page's order is refused and the ship keeps its rudder.
    let api = Api::start(config(&[])).await;
    let (page_port, page) = serve_page();
    *page.lock().unwrap() = drive_by_page(api.port());
    let url = format!("http://127.0.0.1:{page_port}/");
    let b = browser.clone();
    let result = tokio::task::spawn_blocking(move || run_in_chromium(&b, &url, "refused"))
        .await
        .unwrap();
    assert!(
        result.starts_with("refused"),
        "the page read an answer: {result}"
    );
    tokio::time::sleep(Duration::from_millis(300)).await;
    assert_eq!(
        api.rudder_order().await,
        0.0,
        "the drive-by page steered the ship"
    );
    api.server.shutdown().await.unwrap();

    // The control, so that the refusal above is the guard's and not a page that never
    // ran: the same page, its origin allowed in [http] allowed_origins, steers the ship.
    let (page_port, page) = serve_page();
    let api = Api::start(config(&[format!("http://127.0.0.1:{page_port}")])).await;
    *page.lock().unwrap() = drive_by_page(api.port());
    let url = format!("http://127.0.0.1:{page_port}/");
    let result = tokio::task::spawn_blocking(move || run_in_chromium(&browser, &url, "allowed"))
        .await
        .unwrap();
    assert_eq!(result, "status 202", "the allowed page's order");
    api.wait_rudder_order(35.0).await;
    api.server.shutdown().await.unwrap();
}
