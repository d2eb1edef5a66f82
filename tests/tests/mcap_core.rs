//! Every kind of recording the project writes opens in Foxglove's own MCAP reader:
//! `@mcap/core`'s `McapIndexedReader` (Node.js, `tests/node/read-indexed.mjs`, packages
//! pinned by `tests/node/package-lock.json`), which refuses chunk indexes without message
//! indexes. Checked for `serve` (the default settings, and a session small enough to roll
//! to new files), `manoeuvre --mcap`, `merge` and `recover`: the indexed reader must read
//! every message the Rust reader reads, on every channel, with the metadata and
//! attachments.
//!
//! Needs `node` and `npm` (`.ci/run` installs Debian's): with `CI` set their absence fails
//! the test; without it the test says why it is skipped.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

use serde_json::{json, Value};
use wheelhouse::config::ServerConfig;
use wheelhouse::replay::Recorded;
use wheelhouse::server;
use wheelhouse_tests::{binary, node_dir, node_ready_or_skip as ready_or_skip, scratch_dir};

/// What `McapIndexedReader` read from `path`; panics with its message if it refused.
fn read_indexed(path: &Path) -> Value {
    let out = Command::new("node")
        .arg(node_dir().join("read-indexed.mjs"))
        .arg(path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "@mcap/core refused {}: {}",
        path.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// The indexed reader read what our linear reader reads: every message per topic, every
/// metadata record and attachment.
fn assert_same(path: &Path) -> Value {
    let read = read_indexed(path);
    let rec = Recorded::open(path).unwrap();
    let ours: BTreeMap<String, u64> = rec
        .counts()
        .into_iter()
        .filter(|(_, n)| *n > 0)
        .map(|(t, n)| (t.to_owned(), n))
        .collect();
    let theirs: BTreeMap<String, u64> = serde_json::from_value(read["messages"].clone()).unwrap();
    assert_eq!(theirs, ours, "{}", path.display());
    assert!(!ours.is_empty());
    let mut metadata: Vec<String> = serde_json::from_value(read["metadata"].clone()).unwrap();
    let mut names: Vec<String> = rec.metadata.iter().map(|m| m.name.clone()).collect();
    metadata.sort();
    names.sort();
    assert_eq!(metadata, names, "{}", path.display());
    let attachments: Vec<String> = serde_json::from_value(read["attachments"].clone()).unwrap();
    let ours: Vec<String> = rec.attachments.iter().map(|a| a.name.clone()).collect();
    assert_eq!(attachments, ours, "{}", path.display());
    read
}

fn config(dir: &Path) -> ServerConfig {
    let mut config = ServerConfig::default();
    config.http.listen = "127.0.0.1:0".parse().unwrap();
    config.zenoh.enabled = false;
    config.recording.dir = dir.to_owned();
    config.recording.flush_interval_s = 0.1;
    config.session.tick_hz = 20.0;
    config
}

/// Runs a session for about `seconds` with an order and an environment change.
async fn session(config: ServerConfig, seconds: f64) -> PathBuf {
    let running = server::start(config).await.expect("the server starts");
    let base = format!("http://{}/api/v1", running.http_addr);
    let http = reqwest::Client::new();
    let r = http
        .post(format!("{base}/ships/kvlcc2/helm"))
        .json(&json!({"rudder_deg": 15}))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 202);
    let r = http
        .put(format!("{base}/environment"))
        .json(&json!({"wind_speed_mps": 9.0, "wind_from_deg": 200.0}))
        .send()
        .await
        .unwrap();
    assert!(r.status().is_success());
    tokio::time::sleep(Duration::from_secs_f64(seconds)).await;
    let path = running.recording_path().unwrap().to_owned();
    running.shutdown().await.unwrap();
    path
}

fn run_ok(args: &[&str]) {
    let out = Command::new(binary()).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_kind_of_recording_opens_indexed_in_mcap_core() {
    if !ready_or_skip() {
        return;
    }
    let dir = scratch_dir("mcap-core", "kinds");

    // serve, with the default [recording] settings.
    let served = session(config(&dir.join("serve")), 1.0).await;
    let read = assert_same(&served);
    assert!(read["chunks"].as_u64().unwrap() >= 2, "{read}");
    for topic in ["/ships/kvlcc2/state", "/ships/kvlcc2/location", "/tf"] {
        assert!(read["channels"].get(topic).is_some(), "{topic}: {read}");
    }
    let rec = Recorded::open(&served).unwrap();
    assert_eq!(
        rec.session().unwrap()["sim_version"],
        wheelhouse::sim::version::SIM_VERSION.to_string()
    );

    // manoeuvre --mcap.
    let turn = dir.join("turn.mcap");
    run_ok(&[
        "manoeuvre",
        "turning",
        "--ship",
        "esso-osaka-3m",
        "--rudder",
        "35",
        "--mcap",
        turn.to_str().unwrap(),
    ]);
    assert_same(&turn);

    // merge of two processes' files.
    let other = session(config(&dir.join("serve-b")), 0.5).await;
    let merged = dir.join("merged.mcap");
    run_ok(&[
        "merge",
        served.to_str().unwrap(),
        other.to_str().unwrap(),
        merged.to_str().unwrap(),
    ]);
    assert_same(&merged);

    // recover of a file cut mid-chunk (a killed writer).
    let bytes = std::fs::read(&served).unwrap();
    let cut = dir.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 2 / 3]).unwrap();
    let recovered = dir.join("recovered.mcap");
    run_ok(&[
        "recover",
        cut.to_str().unwrap(),
        recovered.to_str().unwrap(),
    ]);
    let read = assert_same(&recovered);
    assert!(read["messages"]["/ships/kvlcc2/state"].as_u64().unwrap() > 0);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_long_session_rolls_to_files_that_each_open_alone() {
    if !ready_or_skip() {
        return;
    }
    let dir = scratch_dir("mcap-core", "roll");
    let mut config = config(&dir);
    // A few chunks' worth of index per file, so that a short session rolls.
    config.recording.chunk_size_bytes = 4096;
    config.recording.roll_index_bytes = 4 * 1024;
    let announced = session(config, 2.5).await;
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "mcap"))
        .collect();
    files.sort();
    assert!(files.len() >= 2, "{files:?}");
    // Names sort in time order: the first is the one the server announced.
    assert_eq!(files[0], announced);
    let mut ticks = Vec::new();
    for (i, file) in files.iter().enumerate() {
        let read = assert_same(file);
        assert!(
            read["channels"].get("/ships/kvlcc2/state").is_some(),
            "{read}"
        );
        let rec = Recorded::open(file).unwrap();
        assert!(rec.complete, "{}", file.display());
        // Each file says what session it is and what it continues.
        assert_eq!(
            rec.session().unwrap()["sim_version"],
            wheelhouse::sim::version::SIM_VERSION.to_string()
        );
        assert!(rec.metadata("wheelhouse.scenario").is_some());
        assert!(!rec.environments.is_empty(), "{}", file.display());
        let continues = rec.metadata("wheelhouse.continues");
        if i == 0 {
            assert!(continues.is_none());
        } else {
            let c = continues.expect("a later file names the one before");
            assert_eq!(c["part"], (i + 1).to_string());
            assert_eq!(
                c["previous"],
                files[i - 1].file_name().unwrap().to_str().unwrap()
            );
        }
        let first = rec.states.iter().map(|s| s.tick).min().unwrap();
        let last = rec.states.iter().map(|s| s.tick).max().unwrap();
        ticks.push((first, last));
    }
    // One timeline, no tick lost or repeated between files.
    for pair in ticks.windows(2) {
        assert_eq!(pair[1].0, pair[0].1 + 1, "{ticks:?}");
    }
    // The first file verifies; a continuation says it cannot (exit 2), and why.
    let out = Command::new(binary())
        .args(["replay", "--verify"])
        .arg(&files[0])
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = Command::new(binary())
        .args(["replay", "--verify"])
        .arg(&files[1])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("part 2"), "{stderr}");
    std::fs::remove_dir_all(&dir).unwrap();
}
