//! The stations in Firefox (Debian's `firefox-esr`), driven through WebDriver BiDi (the
//! small client in `bidi/mod.rs`): the bridge console steered from the keyboard and by a
//! telegraph click, the instructor console's pause, time scale and ship selection, at
//! 1280×800 and at a tablet's 1024×768, with no script error in the console. The same
//! checks as the Chromium suite (`stations_browser.rs`), so that "works in Firefox" is a
//! test, not a hope. Screenshots are saved under `target/screenshots/firefox-*.png`.
//!
//! The browser gets a fresh profile whose preferences turn its own network services off
//! and send anything that is not loopback to a dead loopback proxy: the pages load only
//! what the test's server serves.
//!
//! Without Firefox the tests fail when `CI` is set (`.ci/run` installs `firefox-esr`), and
//! say they were skipped otherwise.

use std::path::PathBuf;
use std::process::Child;
use std::time::{Duration, Instant};

use serde_json::{json, Value};
use wheelhouse::config::ServerConfig;
use wheelhouse::server;

mod bidi;

use bidi::Bidi;

/// How long a page may take to show what a step waits for.
const PATIENCE: Duration = Duration::from_secs(20);

/// One browser at a time: the machine running the suite may have two cores.
static ONE_BROWSER: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Debian's Firefox, or why not: a failure under `CI`, a skip otherwise.
fn firefox(test: &str) -> Option<PathBuf> {
    let found = wheelhouse_tests::chromium::find_program(&["firefox-esr", "firefox"]);
    if found.is_none() {
        if std::env::var_os("CI").is_some() {
            panic!("{test}: firefox-esr not found; .ci/run installs Debian's firefox-esr");
        }
        eprintln!("{test}: SKIPPED, firefox-esr not found (apt-get install firefox-esr)");
    }
    found
}

/// A headless Firefox with a profile of its own, its BiDi session, and where its
/// screenshots go.
struct Firefox {
    child: Child,
    bidi: Option<Bidi>,
    profile: PathBuf,
    shots: PathBuf,
}

impl Drop for Firefox {
    fn drop(&mut self) {
        if let Some(b) = self.bidi.take() {
            b.close();
        }
        wheelhouse_tests::kill_group(&mut self.child);
        let _ = std::fs::remove_dir_all(&self.profile);
    }
}

impl Firefox {
    fn open(test: &str) -> Option<Firefox> {
        let program = firefox(test)?;
        let profile = wheelhouse_tests::scratch_dir("firefox", test);
        let (child, bidi) =
            bidi::launch(&program, &profile).unwrap_or_else(|e| panic!("{test}: {e}"));
        let shots = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/screenshots");
        std::fs::create_dir_all(&shots).unwrap();
        let mut ff = Firefox {
            child,
            bidi: Some(bidi),
            profile,
            shots,
        };
        ff.b().set_viewport(1280, 800).unwrap();
        Some(ff)
    }

    fn b(&mut self) -> &mut Bidi {
        self.bidi.as_mut().unwrap()
    }

    fn number(&mut self, id: &str) -> Option<f64> {
        self.b().text(id).trim().parse().ok()
    }

    fn screenshot(&mut self, name: &str) {
        let png = self.b().screenshot().unwrap();
        assert!(png.starts_with(b"\x89PNG"), "a PNG");
        std::fs::write(self.shots.join(name), png).unwrap();
    }

    /// Waits for `probe`; on a timeout saves a screenshot and prints the console first.
    fn wait<T>(&mut self, what: &str, mut probe: impl FnMut(&mut Self) -> Option<T>) -> T {
        let deadline = Instant::now() + PATIENCE;
        loop {
            if let Some(v) = probe(self) {
                return v;
            }
            if Instant::now() > deadline {
                let name = wheelhouse_tests::file_stem(what);
                match self.b().screenshot() {
                    Ok(png) => {
                        let _ = std::fs::write(
                            self.shots.join(format!("failed-firefox-{name}.png")),
                            png,
                        );
                    }
                    Err(e) => eprintln!("no screenshot: {e}"),
                }
                for line in self.b().console() {
                    eprintln!("console: {line}");
                }
                panic!("timed out waiting for {what}");
            }
            std::thread::sleep(Duration::from_millis(150));
        }
    }

    /// Fails on any script error the pages logged.
    fn assert_no_script_errors(&mut self) {
        let errors: Vec<&String> = self
            .b()
            .console()
            .iter()
            .filter(|l| l.starts_with("\"error\""))
            .collect();
        assert!(errors.is_empty(), "script errors in Firefox: {errors:#?}");
    }
}

/// A server on a free loopback port (no Zenoh, recording or Foxglove), in a runtime of its
/// own beside the blocking browser client. It ticks at 2 Hz, slower than the stream's
/// default 5 Hz: a page that asked the stream for more than the tick rate would get a 422
/// and no data (the consoles once did).
fn serve() -> (tokio::runtime::Runtime, server::RunningServer, String) {
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap();
    let mut c = ServerConfig::default();
    c.http.listen = "127.0.0.1:0".parse().unwrap();
    c.zenoh.enabled = false;
    c.recording.enabled = false;
    c.foxglove.enabled = false;
    c.session.tick_hz = 2.0;
    let server = rt.block_on(server::start(c)).unwrap();
    let base = format!("http://{}", server.http_addr);
    (rt, server, base)
}

fn get(rt: &tokio::runtime::Runtime, base: &str, path: &str) -> Value {
    rt.block_on(async {
        reqwest::get(format!("{base}{path}"))
            .await
            .unwrap()
            .json()
            .await
            .unwrap()
    })
}

#[test]
fn the_bridge_console_steers_from_the_keyboard_in_firefox() {
    let _one = ONE_BROWSER.lock().unwrap_or_else(|e| e.into_inner());
    let Some(mut ff) = Firefox::open("bridge") else {
        return;
    };
    let (rt, server, base) = serve();
    ff.b().goto(&format!("{base}/bridge/kvlcc2")).unwrap();
    ff.wait("the heading on the page", |f| f.number("heading"));
    let ship = |path: &str| get(&rt, &base, path);
    assert_eq!(ship("/api/v1/ships/kvlcc2")["rudder_order_deg"], json!(0.0));

    // Three quick presses, nothing clicked first: the page counts them itself.
    ff.b().press("ddd").unwrap();
    ff.wait("rudder_order_deg 15 through the API", |_| {
        (ship("/api/v1/ships/kvlcc2")["rudder_order_deg"] == json!(15.0)).then_some(())
    });
    ff.wait("#rudder-order showing 15", |f| {
        (f.number("rudder-order") == Some(15.0)).then_some(())
    });
    ff.wait("#rudder moving to starboard", |f| {
        f.number("rudder").filter(|r| *r > 1.0)
    });
    // `a` and ArrowLeft: back to 5.
    ff.b().press("a\u{E012}").unwrap();
    ff.wait("rudder_order_deg 5", |_| {
        (ship("/api/v1/ships/kvlcc2")["rudder_order_deg"] == json!(5.0)).then_some(())
    });
    // `h`: hold the present heading.
    ff.b().press("h").unwrap();
    ff.wait("the autopilot engaged through the API", |_| {
        (ship("/api/v1/ships/kvlcc2")["autopilot"]["engaged"] == json!(true)).then_some(())
    });
    ff.wait("#autopilot showing HOLD", |f| {
        f.b().text("autopilot").starts_with("HOLD").then_some(())
    });
    // The session's autopilot event in the ship's log, in words (not its JSON detail).
    ff.wait("the autopilot event in the log", |f| {
        let log = f.b().text("events");
        (log.contains("kvlcc2: heading hold") && !log.contains("{\"")).then_some(())
    });
    // A telegraph click: the server gives the position's revolutions (the ship file's).
    let models = ship("/api/v1/models");
    let half_ahead = models
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["id"] == json!("kvlcc2"))
        .and_then(|m| m["telegraph"].as_array())
        .and_then(|t| t.iter().find(|s| s["position"] == json!("half_ahead")))
        .and_then(|s| s["rps"].as_f64())
        .expect("kvlcc2 has a half ahead position");
    ff.b().click(r#"[data-telegraph="half_ahead"]"#).unwrap();
    ff.wait("rps_order of half ahead through the API", |_| {
        (ship("/api/v1/ships/kvlcc2")["rps_order"].as_f64() == Some(half_ahead)).then_some(())
    });
    for id in ["heading", "rps", "rps-order", "stw", "sog", "cog", "rot"] {
        assert!(
            ff.number(id).is_some(),
            "#{id} holds a number: {:?}",
            ff.b().text(id)
        );
    }
    assert!(!ff.b().text("sim-time").is_empty(), "#sim-time");
    std::thread::sleep(Duration::from_secs(2));
    ff.screenshot("firefox-bridge.png");
    ff.b().set_viewport(1024, 768).unwrap();
    std::thread::sleep(Duration::from_secs(1));
    ff.screenshot("firefox-bridge-tablet.png");
    ff.assert_no_script_errors();
    drop(ff);
    rt.block_on(server.shutdown()).unwrap();
}

#[test]
fn the_instructor_console_pauses_and_scales_time_in_firefox() {
    let _one = ONE_BROWSER.lock().unwrap_or_else(|e| e.into_inner());
    let Some(mut ff) = Firefox::open("instructor") else {
        return;
    };
    let (rt, server, base) = serve();
    let api = |path: &str| get(&rt, &base, path);
    ff.b().goto(&format!("{base}/")).unwrap();
    ff.wait("both ships on the start page", |f| {
        let rows = f
            .b()
            .eval("document.querySelectorAll('#ships tbody tr').length")
            .ok()?;
        (rows == json!(2)).then_some(())
    });
    ff.screenshot("firefox-start.png");

    ff.b().goto(&format!("{base}/instructor")).unwrap();
    ff.wait("the clock running on the page", |f| {
        (f.b().text("run-state") == "RUNNING").then_some(())
    });
    ff.wait("both ships in the fleet table", |f| {
        (f.b().text("ship-count") == "2").then_some(())
    });
    ff.b().click("#pause").unwrap();
    ff.wait("GET /api/v1/sim paused", |_| {
        (api("/api/v1/sim")["paused"] == json!(true)).then_some(())
    });
    ff.wait("#pause offering to resume", |f| {
        (f.b().text("pause").trim() == "RESUME").then_some(())
    });
    // A <select>'s list is drawn by the browser outside the page, where no pointer
    // reaches it in headless Firefox: the choice is made with the keyboard, as many
    // users do. Focused, three ArrowDowns from 1× go 2×, 5×, 10×.
    ff.b()
        .eval("document.getElementById('time-scale').focus()")
        .unwrap();
    ff.b().press("\u{E015}\u{E015}\u{E015}").unwrap();
    ff.wait("time_scale 10 through the API", |_| {
        (api("/api/v1/sim")["time_scale"] == json!(10.0)).then_some(())
    });
    ff.b().click("#pause").unwrap();
    ff.wait("running again", |_| {
        (api("/api/v1/sim")["paused"] == json!(false)).then_some(())
    });
    // The clock runs on the page between clock changes (from the fleet summary).
    let shown = ff.b().text("sim-time");
    ff.wait("#sim-time running on", |f| {
        let now = f.b().text("sim-time");
        (now != shown && now.contains(':')).then_some(())
    });
    ff.b().click("#fleet tbody tr[data-id='kvlcc2']").unwrap();
    ff.wait("the selected ship's values", |f| {
        f.b().text("sel-values").contains("kvlcc2").then_some(())
    });
    std::thread::sleep(Duration::from_secs(3));
    ff.screenshot("firefox-instructor.png");
    ff.b().set_viewport(1024, 768).unwrap();
    std::thread::sleep(Duration::from_secs(1));
    ff.screenshot("firefox-instructor-tablet.png");
    ff.assert_no_script_errors();
    drop(ff);
    rt.block_on(server.shutdown()).unwrap();
}
