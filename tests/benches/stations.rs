//! How the instructor console holds up with a large fleet, in real browsers: issue 17 asks
//! it to "stay smooth with 1 000 ships on the chart and stay usable with 20 000".
//!
//! `cargo bench -p wheelhouse-tests --bench stations [-- --ships 1000,20000 --seconds 10
//! --browsers chromium,firefox]` starts a server (HTTP only) with each fleet, opens
//! `/instructor` in headless Chromium (chromedriver) and Firefox (WebDriver BiDi), waits
//! until the page counts every ship, and then, for `--seconds`:
//! - **frames**: the intervals between animation frames the page got (a page busy drawing
//!   gets fewer): median, 95th percentile, maximum, and the share over 50 ms;
//! - **a click**: `#pause` clicked, the time until `#run-state` says PAUSED (the round trip
//!   through the server's API and stream, and whatever the page was busy with).
//!
//! Headless browsers draw the canvas in software and share this machine's cores with the
//! server, so the figures are an upper bound of what a trainee's laptop sees. Read them as
//! medians and ratios (1 000 against 20 000 ships), not as absolutes. Large fleets tick at
//! 1 Hz here so that the server leaves the browser its core.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use serde_json::Value;
use wheelhouse::config::{InitialShip, ServerConfig};
use wheelhouse::server;

// The suites' own browser clients; the bench uses a part of each.
#[allow(dead_code)]
#[path = "../tests/bidi/mod.rs"]
mod bidi;
#[allow(dead_code)]
#[path = "../tests/webdriver/mod.rs"]
mod webdriver;

/// Starts recording animation frames' times (an rAF loop of its own beside the page's).
const RECORD_FRAMES: &str = "window.__whFrames = []; \
    (function tick(t) { window.__whFrames.push(t); requestAnimationFrame(tick); })(performance.now());";
const READ_FRAMES: &str = "JSON.stringify(window.__whFrames)";

struct Args {
    ships: Vec<usize>,
    seconds: u64,
    browsers: Vec<String>,
}

fn args() -> Args {
    let mut a = Args {
        ships: vec![1000, 20000],
        seconds: 10,
        browsers: vec!["chromium".into(), "firefox".into()],
    };
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let mut i = 0;
    while i < argv.len() {
        let value = argv.get(i + 1).cloned().unwrap_or_default();
        match argv[i].as_str() {
            "--ships" => {
                a.ships = value
                    .split(',')
                    .map(|s| s.parse().expect("--ships: a list of counts"))
                    .collect();
                i += 1;
            }
            "--seconds" => {
                a.seconds = value.parse().expect("--seconds: a whole number");
                i += 1;
            }
            "--browsers" => {
                a.browsers = value.split(',').map(str::to_owned).collect();
                i += 1;
            }
            // cargo bench passes --bench; anything else is refused.
            "--bench" => {}
            other => {
                eprintln!("stations bench: unknown argument {other:?}");
                std::process::exit(2);
            }
        }
        i += 1;
    }
    a
}

/// A fleet of `n` kvlcc2 in a grid 0.005° apart, steaming north, around the default chart
/// position.
fn config(n: usize) -> ServerConfig {
    let mut c = ServerConfig::default();
    c.http.listen = "127.0.0.1:0".parse().unwrap();
    c.zenoh.enabled = false;
    c.recording.enabled = false;
    c.foxglove.enabled = false;
    c.session.max_ships = n.max(c.session.max_ships);
    if n > 2000 {
        c.session.tick_hz = 1.0;
    }
    let side = (n as f64).sqrt().ceil() as usize;
    c.ships = (0..n)
        .map(|i| InitialShip {
            id: Some(format!("s{i:05}")),
            model: "kvlcc2".into(),
            lat_deg: Some(35.3 + (i / side) as f64 * 0.005),
            lon_deg: Some(139.7 + (i % side) as f64 * 0.005),
            heading_deg: Some(0.0),
            speed_mps: Some(7.9),
            rps: Some(1.7503),
            ..InitialShip::default()
        })
        .collect();
    c.check().expect("the bench's fleet is valid");
    c
}

/// A browser or driver process, ended when dropped (a failed step panics; no browser is
/// left behind).
struct Kill(std::process::Child);

impl Drop for Kill {
    fn drop(&mut self) {
        wheelhouse_tests::kill_group(&mut self.0);
    }
}

/// What one browser saw on one fleet.
#[derive(Debug)]
struct Seen {
    frames: usize,
    median_ms: f64,
    p95_ms: f64,
    max_ms: f64,
    over_50ms: f64,
    click_ms: f64,
}

fn summarise(times: &[f64], click_ms: f64) -> Seen {
    let mut gaps: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    gaps.sort_by(f64::total_cmp);
    let at = |q: f64| gaps[((gaps.len() - 1) as f64 * q).round() as usize];
    Seen {
        frames: gaps.len(),
        median_ms: at(0.5),
        p95_ms: at(0.95),
        max_ms: *gaps.last().unwrap(),
        over_50ms: gaps.iter().filter(|g| **g > 50.0).count() as f64 / gaps.len() as f64,
        click_ms,
    }
}

fn frames(v: Value) -> Vec<f64> {
    let text = v.as_str().expect("the frame times as JSON text");
    serde_json::from_str(text).expect("a list of numbers")
}

/// Polls `probe` every 20 ms for up to `patience`.
fn until(patience: Duration, mut probe: impl FnMut() -> bool) -> Option<Duration> {
    let start = Instant::now();
    while start.elapsed() < patience {
        if probe() {
            return Some(start.elapsed());
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    None
}

fn chromium(rt: &tokio::runtime::Runtime, base: &str, n: usize, seconds: u64) -> Option<Seen> {
    let program = wheelhouse_tests::chromium::find_program(&[
        "/usr/lib/chromium/chromium",
        "chromium",
        "chromium-browser",
    ])?;
    let driver = wheelhouse_tests::chromium::find_program(&["chromedriver"])?;
    let profile = wheelhouse_tests::scratch_dir("bench-stations", "chromium");
    let (child, s) = rt
        .block_on(webdriver::chromium(
            &program,
            &driver,
            &profile,
            (1280, 800),
        ))
        .expect("a chromium session");
    let _driver = Kill(child);
    let run = |script: &str| rt.block_on(s.execute(script)).expect("a script");
    rt.block_on(s.goto(&format!("{base}/instructor"))).unwrap();
    let count = n.to_string();
    let counted = until(Duration::from_secs(120), || {
        run("return document.getElementById('ship-count').textContent") == *count
    });
    if counted.is_none() {
        shot(rt.block_on(s.screenshot()).ok(), "chromium-failed", n);
        panic!(
            "the page counts {} of {n} ships",
            run("return document.getElementById('ship-count').textContent")
        );
    }
    std::thread::sleep(Duration::from_secs(3));
    run(&format!("{RECORD_FRAMES} return 0;"));
    std::thread::sleep(Duration::from_secs(seconds));
    let times = frames(run(&format!("return {READ_FRAMES};")));
    let button = rt.block_on(s.find("#pause")).unwrap();
    let clicked = Instant::now();
    // A page too busy to take the click within the driver's minute is a finding, not a
    // crash: it is reported as a failed click (NaN) with the frames measured before it.
    let click_ms = match rt.block_on(s.click(&button)) {
        Ok(()) => {
            until(Duration::from_secs(60), || {
                run("return document.getElementById('run-state').textContent") == "PAUSED"
            })
            .expect("the page shows the pause");
            clicked.elapsed().as_secs_f64() * 1e3
        }
        Err(e) => {
            eprintln!("chromium, {n} ships: the click failed: {e}");
            f64::NAN
        }
    };
    shot(rt.block_on(s.screenshot()).ok(), "chromium", n);
    rt.block_on(s.quit());
    let _ = std::fs::remove_dir_all(&profile);
    Some(summarise(&times, click_ms))
}

fn firefox(base: &str, n: usize, seconds: u64) -> Option<Seen> {
    let program = wheelhouse_tests::chromium::find_program(&["firefox-esr", "firefox"])?;
    let profile = wheelhouse_tests::scratch_dir("bench-stations", "firefox");
    let (child, mut b) = bidi::launch(&program, &profile).expect("a Firefox session");
    let _browser = Kill(child);
    b.set_viewport(1280, 800).unwrap();
    b.goto(&format!("{base}/instructor")).unwrap();
    let count = n.to_string();
    until(Duration::from_secs(120), || b.text("ship-count") == count)
        .expect("the page counts every ship");
    std::thread::sleep(Duration::from_secs(3));
    b.eval(&format!("{RECORD_FRAMES} 0")).unwrap();
    std::thread::sleep(Duration::from_secs(seconds));
    let times = frames(b.eval(READ_FRAMES).unwrap());
    let clicked = Instant::now();
    b.click("#pause").unwrap();
    until(Duration::from_secs(60), || b.text("run-state") == "PAUSED")
        .expect("the page shows the pause");
    let click_ms = clicked.elapsed().as_secs_f64() * 1e3;
    shot(b.screenshot().ok(), "firefox", n);
    b.close();
    let _ = std::fs::remove_dir_all(&profile);
    Some(summarise(&times, click_ms))
}

fn shot(png: Option<Vec<u8>>, browser: &str, n: usize) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/screenshots");
    if let Some(png) = png {
        let _ = std::fs::create_dir_all(&dir);
        let path: PathBuf = dir.join(format!("bench-instructor-{browser}-{n}.png"));
        let _ = std::fs::write(path, png);
    }
}

fn main() {
    let a = args();
    println!(
        "{:<9} {:>6} {:>7} {:>9} {:>8} {:>8} {:>8} {:>9}",
        "browser", "ships", "frames", "median", "p95", "max", ">50ms", "click"
    );
    for &n in &a.ships {
        let rt = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .enable_all()
            .build()
            .unwrap();
        let server = rt.block_on(server::start(config(n))).expect("the server");
        let base = format!("http://{}", server.http_addr);
        for browser in &a.browsers {
            // The previous browser's click paused the session.
            rt.block_on(async {
                reqwest::Client::new()
                    .put(format!("{base}/api/v1/sim"))
                    .json(&serde_json::json!({ "paused": false }))
                    .send()
                    .await
                    .and_then(|r| r.error_for_status())
                    .expect("the session resumes")
            });
            let seen = match browser.as_str() {
                "chromium" => chromium(&rt, &base, n, a.seconds),
                "firefox" => firefox(&base, n, a.seconds),
                other => {
                    eprintln!("stations bench: unknown browser {other:?}");
                    std::process::exit(2);
                }
            };
            let Some(s) = seen else {
                eprintln!("stations bench: {browser} not found, not measured");
                continue;
            };
            println!(
                "{:<9} {:>6} {:>7} {:>7.1}ms {:>6.1}ms {:>6.1}ms {:>7.1}% {:>7.0}ms",
                browser,
                n,
                s.frames,
                s.median_ms,
                s.p95_ms,
                s.max_ms,
                s.over_50ms * 100.0,
                s.click_ms
            );
        }
        rt.block_on(server.shutdown()).unwrap();
    }
}
