//! The stations in a real browser: Debian's `chromium`, driven through `chromedriver`
//! (WebDriver, with the small client in `webdriver/mod.rs`). The bridge console steered from the keyboard (three
//! `d` presses order 15°, `h` engages the autopilot), the instructor console's pause and
//! time scale, and a bridge token refused another ship's helm, the error shown. Each
//! page's screenshot is saved under `target/screenshots/`.
//!
//! Without chromium or chromedriver the tests fail when `CI` is set (`.ci/run` installs
//! both), and say they were skipped otherwise.

use std::future::Future;
use std::path::PathBuf;
use std::process::Child;
use std::time::{Duration, Instant};

use serde_json::{json, Value};
use wheelhouse::access::{AccessSettings, Role, TokenSpec};
use wheelhouse::config::ServerConfig;
use wheelhouse::server::{self, RunningServer};

mod webdriver;

const PATIENCE: Duration = Duration::from_secs(20);

/// One browser at a time: the machine running the suite may have two cores.
static ONE_BROWSER: tokio::sync::Mutex<()> = tokio::sync::Mutex::const_new(());

fn config() -> ServerConfig {
    let mut c = ServerConfig::default();
    c.http.listen = "127.0.0.1:0".parse().unwrap();
    c.zenoh.enabled = false;
    c.recording.enabled = false;
    c.foxglove.enabled = false;
    c
}

async fn start(c: ServerConfig) -> (RunningServer, String) {
    let server = server::start(c).await.unwrap();
    let base = format!("http://{}", server.http_addr);
    (server, base)
}

/// chromium and chromedriver, or why not: a failure under `CI`, a skip otherwise.
fn tools(test: &str) -> Option<(PathBuf, PathBuf)> {
    // The binary itself, not Debian's wrapper script, when it is there.
    let chromium = wheelhouse_tests::chromium::find_program(&[
        "/usr/lib/chromium/chromium",
        "chromium",
        "chromium-browser",
    ]);
    let driver = wheelhouse_tests::chromium::find_program(&[
        "chromedriver",
        "/usr/lib/chromium/chromedriver",
    ]);
    match (chromium, driver) {
        (Some(c), Some(d)) => Some((c, d)),
        (c, d) => {
            let missing = [("chromium", c.is_none()), ("chromedriver", d.is_none())]
                .iter()
                .filter(|(_, m)| *m)
                .map(|(n, _)| *n)
                .collect::<Vec<_>>()
                .join(" and ");
            if std::env::var_os("CI").is_some() {
                panic!("{test}: {missing} not found; .ci/run installs Debian's chromium and chromium-driver");
            }
            eprintln!(
                "{test}: SKIPPED, {missing} not found (apt-get install chromium chromium-driver)"
            );
            None
        }
    }
}

/// A chromedriver process and a headless Chromium session through it.
struct Browser {
    client: webdriver::Session,
    driver: Child,
    shots: PathBuf,
}

impl Drop for Browser {
    fn drop(&mut self) {
        wheelhouse_tests::kill_group(&mut self.driver);
    }
}

impl Browser {
    async fn open(test: &str) -> Option<Browser> {
        let (chromium, driver_bin) = tools(test)?;
        let profile = wheelhouse_tests::scratch_dir("stations", test);
        let (driver, client) = webdriver::chromium(&chromium, &driver_bin, &profile, (1280, 800))
            .await
            .unwrap_or_else(|e| panic!("{test}: {e}"));
        let shots = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/screenshots");
        std::fs::create_dir_all(&shots).unwrap();
        Some(Browser {
            client,
            driver,
            shots,
        })
    }

    async fn text(&self, id: &str) -> String {
        match self.client.find(&format!("#{id}")).await {
            Ok(e) => self.client.text(&e).await.unwrap_or_default(),
            Err(_) => String::new(),
        }
    }

    async fn click(&self, selector: &str) {
        let e = self.client.find(selector).await.unwrap();
        self.client.click(&e).await.unwrap();
    }

    async fn number(&self, id: &str) -> Option<f64> {
        self.text(id).await.trim().parse().ok()
    }

    /// Keys pressed at document level, with nothing clicked or focused first.
    async fn press(&self, keys: &str) {
        self.client.press(keys).await.unwrap();
    }

    async fn screenshot(&self, name: &str) {
        let png = self.client.screenshot().await.unwrap();
        assert!(png.starts_with(b"\x89PNG"), "a PNG");
        std::fs::write(self.shots.join(name), png).unwrap();
    }

    /// Waits for `probe`; on a timeout saves a screenshot and prints the console first.
    async fn wait<T, F, Fut>(&self, what: &str, mut probe: F) -> T
    where
        F: FnMut() -> Fut,
        Fut: Future<Output = Option<T>>,
    {
        let deadline = Instant::now() + PATIENCE;
        loop {
            if let Some(v) = probe().await {
                return v;
            }
            if Instant::now() > deadline {
                let name = wheelhouse_tests::file_stem(what);
                match self.client.screenshot().await {
                    Ok(png) => {
                        let _ = std::fs::write(self.shots.join(format!("failed-{name}.png")), png);
                    }
                    Err(e) => eprintln!("no screenshot: {e}"),
                }
                eprintln!("page: {:?}", self.client.current_url().await);
                let found = self.client.find("#heading").await;
                eprintln!("#heading: {found:?}");
                if let Ok(e) = found {
                    eprintln!("text: {:?}", self.client.text(&e).await);
                }
                for line in self.client.console().await {
                    eprintln!("console: {line}");
                }
                panic!("timed out waiting for {what}");
            }
            tokio::time::sleep(Duration::from_millis(150)).await;
        }
    }

    async fn close(self) {
        self.client.quit().await;
    }
}

async fn get(base: &str, path: &str, token: Option<&str>) -> Value {
    let mut req = reqwest::Client::new().get(format!("{base}{path}"));
    if let Some(t) = token {
        req = req.bearer_auth(t);
    }
    req.send().await.unwrap().json().await.unwrap()
}

#[tokio::test]
async fn the_bridge_console_steers_from_the_keyboard() {
    let _one = ONE_BROWSER.lock().await;
    let Some(b) = Browser::open("bridge").await else {
        return;
    };
    let (server, base) = start(config()).await;
    b.client
        .goto(&format!("{base}/bridge/kvlcc2"))
        .await
        .unwrap();
    // The stream is live once the heading shows a number.
    b.wait("the heading on the page", || async {
        b.number("heading").await
    })
    .await;
    let before = get(&base, "/api/v1/ships/kvlcc2", None).await;
    assert_eq!(before["rudder_order_deg"], json!(0.0));

    // Three quick presses: the page counts them itself, 5, 10, 15.
    b.press("ddd").await;
    b.wait("rudder_order_deg 15 through the API", || async {
        let s = get(&base, "/api/v1/ships/kvlcc2", None).await;
        (s["rudder_order_deg"] == json!(15.0)).then_some(())
    })
    .await;
    b.wait("#rudder-order showing 15", || async {
        (b.number("rudder-order").await == Some(15.0)).then_some(())
    })
    .await;
    // The rudder follows its order on the conning display.
    b.wait("#rudder moving to starboard", || async {
        b.number("rudder").await.filter(|r| *r > 1.0)
    })
    .await;
    // `a` twice: back to 5; arrows work as well.
    b.press("a\u{E012}").await; // a, then ArrowLeft
    b.wait("rudder_order_deg 5", || async {
        let s = get(&base, "/api/v1/ships/kvlcc2", None).await;
        (s["rudder_order_deg"] == json!(5.0)).then_some(())
    })
    .await;
    tokio::time::sleep(Duration::from_secs(2)).await;
    b.screenshot("bridge.png").await;

    // `h`: hold the present heading.
    b.press("h").await;
    let held = b
        .wait("the autopilot engaged through the API", || async {
            let s = get(&base, "/api/v1/ships/kvlcc2", None).await;
            (s["autopilot"]["engaged"] == json!(true))
                .then(|| s["autopilot"]["heading_deg"].as_f64().unwrap())
        })
        .await;
    assert!((0.0..360.0).contains(&held));
    b.wait("#autopilot showing HOLD", || async {
        b.text("autopilot").await.starts_with("HOLD").then_some(())
    })
    .await;
    // `s` and `x`: revolutions down a step (the page rounds to 1e-4), then stop.
    let rps0 = get(&base, "/api/v1/ships/kvlcc2", None).await["rps_order"]
        .as_f64()
        .unwrap();
    b.press("s").await;
    b.wait("rps_order one step down", || async {
        let s = get(&base, "/api/v1/ships/kvlcc2", None).await;
        ((s["rps_order"].as_f64().unwrap() - (rps0 - 0.1)).abs() < 1e-4).then_some(())
    })
    .await;
    b.press("x").await;
    b.wait("rps_order 0", || async {
        let s = get(&base, "/api/v1/ships/kvlcc2", None).await;
        (s["rps_order"] == json!(0.0)).then_some(())
    })
    .await;

    // The engine telegraph of a full-scale ship is its own: one button per position in
    // the ship file, and a click orders that position (the server gives its revolutions).
    let models = get(&base, "/api/v1/models", None).await;
    let kvlcc2 = models
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["id"] == json!("kvlcc2"))
        .unwrap();
    let steps = kvlcc2["telegraph"].as_array().unwrap();
    assert_eq!(steps.len(), 10, "kvlcc2's telegraph: {steps:?}");
    let half_astern = steps
        .iter()
        .find(|s| s["position"] == json!("half_astern"))
        .unwrap()["rps"]
        .as_f64()
        .unwrap();
    assert!(half_astern < 0.0);
    b.click(r#"[data-telegraph="half_astern"]"#).await;
    b.wait("rps_order of half astern through the API", || async {
        let s = get(&base, "/api/v1/ships/kvlcc2", None).await;
        (s["rps_order"].as_f64() == Some(half_astern)).then_some(())
    })
    .await;
    b.wait("#rps-order showing half astern", || async {
        let shown = b.number("rps-order").await?;
        ((shown - half_astern).abs() < 0.006).then_some(())
    })
    .await;
    b.click(r#"[data-telegraph="stop"]"#).await;
    b.wait("rps_order 0 by telegraph", || async {
        let s = get(&base, "/api/v1/ships/kvlcc2", None).await;
        (s["rps_order"] == json!(0.0)).then_some(())
    })
    .await;

    // A tablet-sized window.
    b.client.set_window_size(1024, 768).await.unwrap();
    tokio::time::sleep(Duration::from_secs(1)).await;
    b.screenshot("bridge-tablet.png").await;
    b.close().await;
    server.shutdown().await.unwrap();
}

#[tokio::test]
async fn the_instructor_console_pauses_and_scales_time() {
    let _one = ONE_BROWSER.lock().await;
    let Some(b) = Browser::open("instructor").await else {
        return;
    };
    let (server, base) = start(config()).await;
    b.client.goto(&format!("{base}/")).await.unwrap();
    b.wait("both ships on the start page", || async {
        let rows = b.client.find_all("#ships tbody tr").await.ok()?;
        (rows.len() == 2).then_some(())
    })
    .await;
    b.screenshot("start.png").await;

    b.client.goto(&format!("{base}/instructor")).await.unwrap();
    b.wait("the clock on the page", || async {
        (b.text("run-state").await == "RUNNING").then_some(())
    })
    .await;
    b.wait("both ships in the fleet table", || async {
        (b.text("ship-count").await == "2").then_some(())
    })
    .await;
    b.click("#pause").await;
    b.wait("GET /api/v1/sim paused", || async {
        (get(&base, "/api/v1/sim", None).await["paused"] == json!(true)).then_some(())
    })
    .await;
    b.wait("#pause offering to resume", || async {
        (b.text("pause").await == "RESUME").then_some(())
    })
    .await;
    b.click("#time-scale option[value='10']").await;
    b.wait("time_scale 10 through the API", || async {
        (get(&base, "/api/v1/sim", None).await["time_scale"] == json!(10.0)).then_some(())
    })
    .await;
    b.click("#pause").await;
    b.wait("running again", || async {
        (get(&base, "/api/v1/sim", None).await["paused"] == json!(false)).then_some(())
    })
    .await;
    // Select kvlcc2 from the fleet table: its full state is shown.
    b.click("#fleet tbody tr[data-id='kvlcc2']").await;
    b.wait("the selected ship's values", || async {
        (b.text("sel-values").await.contains("kvlcc2")).then_some(())
    })
    .await;
    // Tracks grow at 10×.
    tokio::time::sleep(Duration::from_secs(4)).await;
    b.screenshot("instructor.png").await;
    b.close().await;
    server.shutdown().await.unwrap();
}

#[tokio::test]
async fn a_bridge_token_cannot_steer_another_ship_from_its_page() {
    let _one = ONE_BROWSER.lock().await;
    let Some(b) = Browser::open("tokens").await else {
        return;
    };
    let mut c = config();
    c.access = AccessSettings {
        tokens: vec![
            TokenSpec {
                name: "boss".into(),
                role: Role::Instructor,
                token: Some("instructor-secret".into()),
                ships: vec![],
            },
            TokenSpec {
                name: "bridge-1".into(),
                role: Role::Bridge,
                token: Some("bridge-1-secret".into()),
                ships: vec!["kvlcc2".into()],
            },
        ],
    };
    let (server, base) = start(c).await;
    let boss = Some("instructor-secret");
    b.client
        .goto(&format!("{base}/bridge/esso-osaka"))
        .await
        .unwrap();
    // The login step: the token field, then the stream.
    let field = b
        .wait("the token field", || async {
            let e = b.client.find("#token").await.ok()?;
            b.client.displayed(&e).await.ok()?.then_some(e)
        })
        .await;
    b.client.type_into(&field, "bridge-1-secret").await.unwrap();
    b.click("#login button[type='submit']").await;
    b.wait("the stream live after signing in", || async {
        (b.text("link-state").await == "LIVE" && b.number("heading").await.is_some()).then_some(())
    })
    .await;
    // The token is never in the address.
    let url = b.client.current_url().await.unwrap();
    assert!(!url.contains("secret"), "{url}");
    b.press("d").await;
    let alert = b
        .wait("the refusal shown", || async {
            let t = b.text("alert").await;
            (!t.is_empty()).then_some(t)
        })
        .await;
    assert!(alert.contains("may not steer"), "{alert}");
    assert!(alert.contains("403"), "{alert}");
    let s = get(&base, "/api/v1/ships/esso-osaka", boss).await;
    assert_eq!(
        s["rudder_order_deg"],
        json!(0.0),
        "the other ship's helm is untouched"
    );
    b.screenshot("bridge-refused.png").await;

    // Its own ship, in the same tab (the token kept in sessionStorage): steered.
    b.client
        .goto(&format!("{base}/bridge/kvlcc2"))
        .await
        .unwrap();
    b.wait("the own ship's heading", || async {
        b.number("heading").await
    })
    .await;
    b.press("d").await;
    b.wait("kvlcc2 rudder_order_deg 5", || async {
        let s = get(&base, "/api/v1/ships/kvlcc2", boss).await;
        (s["rudder_order_deg"] == json!(5.0)).then_some(())
    })
    .await;
    b.close().await;
    server.shutdown().await.unwrap();
}
