//! `examples/fleet_frames.py` against a real server: a reader of the binary fleet frames
//! written from `docs/zenoh.md`'s layout alone, in Python with `struct`, must find every
//! ship's state in them equal, field by field, to the same tick's JSON on the ship's own
//! state key. It needs python3 with the `zenoh` module (`.ci/run` installs
//! `eclipse-zenoh==1.10.2`): in CI (`CI` set) a missing one fails the test, locally the test
//! says why it skips.

use std::process::Stdio;
use std::time::Duration;

use serde_json::Value;
use wheelhouse::config::ServerConfig;
use wheelhouse::server;
use wheelhouse_tests::free_port;

const SCRIPT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/fleet_frames.py");
const FRAMES: u64 = 10;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_python_reader_of_the_documented_layout_gets_the_json_states() {
    if let Err(why) = wheelhouse_tests::python_with_zenoh() {
        return wheelhouse_tests::skip_without_tool(&format!(
            "the fleet frames example cannot be tested: {why}"
        ));
    }
    let dir = std::env::temp_dir().join(format!("wheelhouse-frames-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let mut config = ServerConfig::default();
    config.http.listen = "127.0.0.1:0".parse().unwrap();
    config.zenoh.listen = vec![endpoint.clone()];
    config.recording.dir = dir.join("recordings");
    config.session.tick_hz = 10.0;
    let running = server::start(config).await.expect("the server starts");
    let ships: Vec<Value> = reqwest::get(format!("http://{}/api/v1/ships", running.http_addr))
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert!(ships.len() >= 2, "the default fleet: {ships:?}");

    let child = tokio::process::Command::new("python3")
        .arg(SCRIPT)
        .args(["--connect", &endpoint, "--check-json", "--timeout", "30"])
        .args(["--frames", &FRAMES.to_string()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .kill_on_drop(true)
        .spawn()
        .unwrap();
    let out = tokio::time::timeout(Duration::from_secs(60), child.wait_with_output())
        .await
        .expect("the script finishes")
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let shown = format!(
        "status {}\nstdout:\n{stdout}\nstderr:\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "{shown}");
    let checked: u64 = stdout
        .lines()
        .find_map(|l| l.strip_prefix("checked ")?.split(' ').next()?.parse().ok())
        .unwrap_or_else(|| panic!("no count of checked states: {shown}"));
    // The first frames' ticks may come before the JSON subscription is in place; the rest
    // are all checked.
    assert!(
        checked >= (FRAMES - 3) * ships.len() as u64,
        "{checked} states checked of {FRAMES} frames of {} ships: {shown}",
        ships.len()
    );
    assert_eq!(
        stdout.lines().filter(|l| l.starts_with("tick ")).count() as u64,
        FRAMES,
        "{shown}"
    );
    running.shutdown().await.unwrap();
    let _ = std::fs::remove_dir_all(&dir);
}
