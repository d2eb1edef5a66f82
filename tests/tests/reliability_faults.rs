//! Faults of the record directory against the server started in-process: the directory
//! vanishing under a running recording, and the directory's size cap removing the
//! oldest recordings first. Either way the session goes on simulating and serving, and
//! `/health` says what happened to the recording.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use serde_json::Value;
use wheelhouse::config::ServerConfig;
use wheelhouse::server;
use wheelhouse_tests::{http_client, scratch_dir};

const PATIENCE: Duration = Duration::from_secs(30);

fn config(dir: &std::path::Path) -> ServerConfig {
    let mut c = ServerConfig::default();
    c.http.listen = "127.0.0.1:0".parse().unwrap();
    c.zenoh.enabled = false;
    c.recording.dir = dir.to_owned();
    c.recording.flush_interval_s = 0.1;
    c.session.tick_hz = 20.0;
    c
}

async fn get(http: &reqwest::Client, url: String) -> Value {
    http.get(url).send().await.unwrap().json().await.unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_vanished_record_directory_fails_the_recording_not_the_session() {
    let root = scratch_dir("faults", "vanish");
    let dir = root.join("recordings");
    let server = server::start(config(&dir)).await.unwrap();
    let base = format!("http://{}", server.http_addr);
    let http = http_client(PATIENCE);
    tokio::time::sleep(Duration::from_millis(300)).await;
    std::fs::remove_dir_all(&root).unwrap();

    let deadline = Instant::now() + PATIENCE;
    let health = loop {
        let health = get(&http, format!("{base}/health")).await;
        if health["recording"]["state"] == "failed" {
            break health;
        }
        assert!(Instant::now() < deadline, "never noticed: {health}");
        tokio::time::sleep(Duration::from_millis(50)).await;
    };
    println!(
        "record directory removed: /health recording = {}",
        health["recording"]
    );
    assert_eq!(health["status"], "ok");
    assert!(health["recording"]["last_error"]
        .as_str()
        .unwrap()
        .contains("removed"));
    // Simulating and serving as before.
    let tick = health["tick"].as_u64().unwrap();
    let r = http
        .post(format!("{base}/api/v1/ships/kvlcc2/helm"))
        .body(r#"{"rudder_deg": 15}"#)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 202);
    tokio::time::sleep(Duration::from_millis(500)).await;
    let health = get(&http, format!("{base}/health")).await;
    assert!(health["tick"].as_u64().unwrap() > tick + 3, "{health}");
    assert!(health["recording"]["frames_unwritten"].as_u64().unwrap() > 0);
    let ship = get(&http, format!("{base}/api/v1/ships/kvlcc2")).await;
    assert_eq!(ship["rudder_order_deg"], 15.0);
    // The shutdown reports the failed recording as an error; it does not panic or hang.
    let result = server.shutdown().await;
    assert!(result.is_err());
    assert!(
        !root.exists(),
        "nothing was written where the directory was"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_record_directory_cap_removes_the_oldest_recordings_first() {
    let dir = scratch_dir("faults", "cap");
    let mib = vec![0u8; 1 << 20];
    let old: Vec<PathBuf> = ["20200101-000000", "20200102-000000", "20200103-000000"]
        .iter()
        .map(|t| {
            let p = dir.join(format!("wheelhouse-{t}.mcap"));
            std::fs::write(&p, &mib).unwrap();
            p
        })
        .collect();
    let notes = dir.join("notes.txt");
    std::fs::write(&notes, &mib).unwrap();
    let mut c = config(&dir);
    c.limits.record_dir_max_mb = 2;
    let server = server::start(c).await.unwrap();
    let base = format!("http://{}", server.http_addr);
    let http = http_client(PATIENCE);
    let deadline = Instant::now() + PATIENCE;
    let health = loop {
        let health = get(&http, format!("{base}/health")).await;
        if health["recording"]["recordings_removed"].as_u64() == Some(2) {
            break health;
        }
        assert!(Instant::now() < deadline, "{health}");
        tokio::time::sleep(Duration::from_millis(50)).await;
    };
    println!(
        "cap 2 MiB, 3 old 1 MiB recordings: removed {}",
        health["recording"]["recordings_removed"]
    );
    // 3 MiB of old recordings plus the new one, cap 2 MiB: the two oldest go.
    assert!(!old[0].exists() && !old[1].exists());
    assert!(old[2].exists(), "only as many as needed are removed");
    assert!(notes.exists(), "only recordings are touched");
    let current = server.recording_path().unwrap().to_owned();
    assert!(current.exists());
    server.shutdown().await.unwrap();
    assert!(current.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
