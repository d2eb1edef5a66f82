//! `examples/zenoh_keyboard.py` against a real server, keys fed on stdin (no terminal), so
//! that the example cannot rot.
//!
//! The server asks for Zenoh's user/password authentication, so the script's `--user` and
//! `--password` are exercised too; the effect of its keys is read back over HTTP, from the
//! ship's own state. It needs python3 with the `zenoh` module (`.ci/run` installs
//! `eclipse-zenoh==1.10.2`): in CI (`CI` set) a missing one fails the test, locally the test
//! says why it skips.

use std::path::PathBuf;
use std::process::{Output, Stdio};
use std::time::Duration;

use serde_json::Value;
use tokio::io::AsyncWriteExt as _;
use wheelhouse::config::ServerConfig;
use wheelhouse::server;
use wheelhouse_tests::free_port;

const SHIP: &str = "kvlcc2";
const SCRIPT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/zenoh_keyboard.py");
/// Most a run of the script may take (its own waits are bounded by `--timeout 15`).
const RUN_LIMIT: Duration = Duration::from_secs(60);

/// Runs the script with `args`, `stdin` piped in, and returns its output.
async fn run(args: &[&str], stdin: &str) -> Output {
    let mut child = tokio::process::Command::new("python3")
        .arg(SCRIPT)
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .kill_on_drop(true)
        .spawn()
        .unwrap();
    let mut input = child.stdin.take().unwrap();
    input.write_all(stdin.as_bytes()).await.unwrap();
    drop(input);
    tokio::time::timeout(RUN_LIMIT, child.wait_with_output())
        .await
        .expect("the script finishes")
        .unwrap()
}

fn shown(out: &Output) -> String {
    format!(
        "status {}\nstdout:\n{}\nstderr:\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_keyboard_client_steers_a_ship_over_zenoh() {
    if let Err(why) = wheelhouse_tests::python_with_zenoh() {
        return wheelhouse_tests::skip_without_tool(&format!(
            "the Zenoh keyboard example cannot be tested: {why}"
        ));
    }
    let dir = std::env::temp_dir().join(format!("wheelhouse-keyboard-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let users: PathBuf = dir.join("users.txt");
    std::fs::write(&users, "bridge1:bridge-secret\n").unwrap();
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let mut config = ServerConfig::default();
    config.http.listen = "127.0.0.1:0".parse().unwrap();
    config.zenoh.listen = vec![endpoint.clone()];
    config.zenoh.dictionary_file = Some(users);
    config.recording.dir = dir.join("recordings");
    config.session.tick_hz = 20.0;
    let running = server::start(config).await.expect("the server starts");
    let url = format!("http://{}/api/v1/ships/{SHIP}", running.http_addr);
    let read = || async {
        reqwest::get(&url)
            .await
            .unwrap()
            .json::<Value>()
            .await
            .unwrap()
    };
    let before = read().await;
    assert_eq!(before["rudder_order_deg"], 0.0);
    let rps0 = before["rps_order"].as_f64().unwrap();
    let login = ["--user", "bridge1", "--password", "bridge-secret"];
    let connect = ["--connect", endpoint.as_str()];
    let args = |extra: &[&'static str]| -> Vec<String> {
        [SHIP]
            .iter()
            .chain(&connect)
            .chain(&login)
            .chain(extra)
            .map(|s| s.to_string())
            .collect()
    };

    // Three presses of starboard, then quit: 15° to starboard, engine untouched.
    let out = run(&as_strs(&args(&[])), "ddd\nq\n").await;
    println!("{}", shown(&out));
    assert!(out.status.success(), "{}", shown(&out));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("sent {\"rudder_deg\": 15.0}") && stdout.contains("final: kvlcc2 tick"),
        "{}",
        shown(&out)
    );
    let after = read().await;
    assert_eq!(after["rudder_order_deg"], 15.0, "{after}");
    assert_eq!(after["rps_order"].as_f64().unwrap(), rps0, "{after}");

    // A `--keys` script, the arrows as a terminal sends them: one to port from the ship's
    // present 15°, and the engine up by twice the step.
    let out = run(
        &as_strs(&args(&["--keys", "\x1b[D\x1b[Aw", "--rps-step", "0.25"])),
        "",
    )
    .await;
    assert!(out.status.success(), "{}", shown(&out));
    let after = read().await;
    assert_eq!(after["rudder_order_deg"], 10.0, "{after}");
    let rps = after["rps_order"].as_f64().unwrap();
    assert!(
        (rps - (rps0 + 0.5)).abs() < 1e-3,
        "{rps} after {rps0}: {after}"
    );

    // `h` engages the heading-hold autopilot on the present heading; the state says so.
    let out = run(&as_strs(&args(&["--keys", "h"])), "").await;
    assert!(out.status.success(), "{}", shown(&out));
    let after = read().await;
    assert_eq!(after["autopilot"]["engaged"], true, "{after}");
    assert!(after["autopilot"]["heading_deg"].is_number(), "{after}");
    // A rudder key disengages it again.
    let out = run(&as_strs(&args(&["--keys", "0"])), "").await;
    assert!(out.status.success(), "{}", shown(&out));
    let after = read().await;
    assert_eq!(after["autopilot"]["engaged"], false, "{after}");
    assert_eq!(after["rudder_order_deg"], 0.0, "{after}");

    // Without the login the server refuses the session: a clear message, a failure exit.
    let out = run(&[SHIP, "--connect", &endpoint, "--keys", "a"], "").await;
    assert!(!out.status.success(), "{}", shown(&out));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("cannot open a zenoh session"),
        "{}",
        shown(&out)
    );
    assert_eq!(read().await["rudder_order_deg"], 0.0);

    running.shutdown().await.unwrap();
    let _ = std::fs::remove_dir_all(&dir);
}

fn as_strs(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}
