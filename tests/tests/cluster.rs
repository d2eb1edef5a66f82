//! One session across three `wheelhouse` processes on loopback (issue 9): two own ships
//! (`--shard 1/2`, `--shard 2/2` of one configuration) and one owns none. Any process's
//! HTTP API lists every ship and steers any of them (orders for another process's ship
//! are forwarded over Zenoh); a Zenoh client connected to the process that owns nothing
//! steers a ship it does not own; a pause from one process stops all of them at the same
//! tick and a resume restarts them together; killing an owner makes its ships vanish
//! while the others tick on. A second test runs two processes through `wheelhouse
//! router`. The forwarded order's extra latency is printed (not asserted: timings are
//! for benchmarks).

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::{json, Value};

use wheelhouse_tests::{binary, free_port, http_client, scratch_dir, start_server, Server};

const PATIENCE: Duration = Duration::from_secs(60);

/// Three ships: with `--shard 1/2` a process owns a1 and a2, with `--shard 2/2` b1.
const SESSION: &str = r#"
[session]
tick_hz = 20.0

[recording]
flush_interval_s = 0.2

[[ships]]
id = "a1"
model = "kvlcc2-l7"
speed_mps = 1.0
rps = 10.0

[[ships]]
id = "b1"
model = "esso-osaka-3m"
speed_mps = 0.5
rps = 8.0

[[ships]]
id = "a2"
model = "kvlcc2-l7"
lon_deg = 139.801
"#;

/// The same session for processes that reach each other through a router: Zenoh client
/// mode (a client connects and listens on nothing; the router routes every key).
fn through_router(session: &str) -> String {
    session.replace(
        "[session]",
        "[zenoh]\nmode = \"client\"\nlisten = []\n\n[session]",
    )
}

const NO_SHIPS: &str = r#"
ships = []
[session]
tick_hz = 20.0
"#;

/// A server process of the session (killed when dropped).
struct Process {
    server: Server,
    api: String,
    zenoh: String,
    recording: PathBuf,
}

impl Process {
    fn start(config: &Path, dir: &Path, extra: &[String]) -> Process {
        let zenoh = format!("tcp/127.0.0.1:{}", free_port());
        let mut args = vec!["--zenoh-listen".to_owned(), zenoh.clone()];
        args.extend_from_slice(extra);
        Self::start_with(config, dir, &args, zenoh)
    }

    fn start_with<S: AsRef<std::ffi::OsStr>>(
        config: &Path,
        dir: &Path,
        extra: &[S],
        zenoh: String,
    ) -> Process {
        let mut command = Command::new(binary());
        command
            .args(["serve", "--http", "127.0.0.1:0"])
            .arg("--config")
            .arg(config)
            .arg("--record-dir")
            .arg(dir)
            .args(extra);
        let (server, api, recording, _) = start_server(command);
        Process {
            server,
            api,
            zenoh,
            recording,
        }
    }

    fn kill(&mut self) {
        self.server.0.kill().unwrap();
        self.server.0.wait().unwrap();
    }
}

struct Http(reqwest::Client);

impl Http {
    fn new() -> Self {
        Http(http_client(Duration::from_secs(20)))
    }

    async fn get(&self, url: String) -> (u16, Value) {
        let r = self.0.get(url).send().await.unwrap();
        let status = r.status().as_u16();
        (status, r.json().await.unwrap_or(Value::Null))
    }

    async fn send(&self, method: reqwest::Method, url: String, body: Value) -> (u16, Value) {
        let r = self
            .0
            .request(method, url)
            .body(body.to_string())
            .send()
            .await
            .unwrap();
        let status = r.status().as_u16();
        (status, r.json().await.unwrap_or(Value::Null))
    }

    async fn ids(&self, p: &Process) -> Vec<String> {
        let (status, ships) = self.get(format!("{}/ships", p.api)).await;
        assert_eq!(status, 200, "{ships}");
        ships
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s["id"].as_str().unwrap().to_owned())
            .collect()
    }

    async fn ship(&self, p: &Process, id: &str) -> Value {
        let (status, ship) = self.get(format!("{}/ships/{id}", p.api)).await;
        assert_eq!(status, 200, "{ship}");
        ship
    }

    async fn sim(&self, p: &Process) -> Value {
        self.get(format!("{}/sim", p.api)).await.1
    }

    /// Waits until `check` holds, polling.
    async fn until<F, Fut>(&self, what: &str, mut check: F)
    where
        F: FnMut() -> Fut,
        Fut: std::future::Future<Output = bool>,
    {
        let deadline = Instant::now() + PATIENCE;
        while !check().await {
            assert!(Instant::now() < deadline, "timed out waiting until {what}");
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
    }
}

/// Every process's clock: one tick index is one sim time everywhere, and the ticks are
/// within a couple of ticks of each other when read one after the other.
async fn assert_in_step(http: &Http, processes: &[&Process]) -> Vec<Value> {
    let mut clocks = Vec::new();
    for p in processes {
        clocks.push(http.sim(p).await);
    }
    let first = &clocks[0];
    for c in &clocks {
        let tick = c["tick"].as_u64().unwrap();
        let steps = c["steps_per_tick"].as_u64().unwrap();
        let dt = c["dt_s"].as_f64().unwrap();
        // 1x throughout these tests: every tick is `steps` steps of dt.
        let expected = (tick * steps) as f64 * dt;
        assert!(
            (c["sim_time_s"].as_f64().unwrap() - expected).abs() < 1e-9,
            "tick {tick} is not at sim time {expected}: {c}"
        );
        let apart = tick.abs_diff(first["tick"].as_u64().unwrap());
        assert!(apart <= 4, "processes apart by {apart} ticks: {clocks:?}");
    }
    clocks
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn three_processes_behave_as_one_session() {
    let dir = scratch_dir("cluster", "three");
    let session = dir.join("session.toml");
    std::fs::write(&session, SESSION).unwrap();
    let empty = dir.join("empty.toml");
    std::fs::write(&empty, NO_SHIPS).unwrap();
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();

    let p1 = Process::start(
        &session,
        &dir,
        &s(&["--process-id", "p1", "--shard", "1/2"]),
    );
    let mut p2 = Process::start(
        &session,
        &dir,
        &s(&[
            "--process-id",
            "p2",
            "--shard",
            "2/2",
            "--zenoh-connect",
            &p1.zenoh,
        ]),
    );
    let p3 = Process::start(
        &empty,
        &dir,
        &s(&[
            "--process-id",
            "p3",
            "--zenoh-connect",
            &p1.zenoh,
            "--zenoh-connect",
            &p2.zenoh,
        ]),
    );
    let http = Http::new();

    // One API everywhere: every process lists every ship.
    for p in [&p1, &p2, &p3] {
        http.until("every process lists a1, a2 and b1", || async {
            http.ids(p).await == ["a1", "a2", "b1"]
        })
        .await;
    }
    assert_eq!(http.ship(&p3, "b1").await["id"], "b1");
    assert_eq!(http.get(format!("{}/ships/zz", p3.api)).await.0, 404);
    assert_in_step(&http, &[&p1, &p2, &p3]).await;

    // An order for p1's ship, sent to p3 (owns nothing): forwarded, applied by p1 only.
    let (status, ack) = http
        .send(
            reqwest::Method::POST,
            format!("{}/ships/a1/helm", p3.api),
            json!({"rudder_deg": 20}),
        )
        .await;
    assert_eq!(status, 202, "{ack}");
    assert_eq!(ack["order"]["rudder_deg"], 20.0, "{ack}");
    http.until("p1 shows a1's rudder order", || async {
        http.ship(&p1, "a1").await["rudder_order_deg"] == 20.0
    })
    .await;
    // The owner's refusal comes back with its status and body.
    let (status, e) = http
        .send(
            reqwest::Method::POST,
            format!("{}/ships/b1/helm", p1.api),
            json!({"rudder_deg": 99}),
        )
        .await;
    assert_eq!(status, 422, "{e}");
    assert_eq!(e["error"]["field"], "rudder_deg", "{e}");
    // Instructor actions go to the owner's API: named, not silently misapplied.
    let (status, e) = http
        .send(
            reqwest::Method::PUT,
            format!("{}/ships/b1", p3.api),
            json!({"heading_deg": 10}),
        )
        .await;
    assert_eq!(
        (status, e["error"]["code"].as_str()),
        (409, Some("owned_elsewhere"))
    );

    // A Zenoh client connected only to p3 steers p2's ship.
    let client = {
        let mut config = zenoh::Config::default();
        config.insert_json5("mode", r#""client""#).unwrap();
        config
            .insert_json5("connect/endpoints", &format!(r#"["{}"]"#, p3.zenoh))
            .unwrap();
        config
            .insert_json5("scouting/multicast/enabled", "false")
            .unwrap();
        zenoh::open(config).await.unwrap()
    };
    let replies = client
        .get("wheelhouse/ships/b1/helm")
        .payload(r#"{"rps": 4.0}"#)
        .timeout(Duration::from_secs(10))
        .await
        .unwrap();
    let reply = replies.recv_async().await.expect("the owner answers");
    let ack: Value = serde_json::from_slice(&reply.result().unwrap().payload().to_bytes()).unwrap();
    assert_eq!(ack["order"]["rps"], 4.0, "{ack}");
    assert!(
        replies.recv_async().await.is_err(),
        "one answer only: the non-owners stay silent"
    );
    http.until("p2 shows b1's revolutions order", || async {
        http.ship(&p2, "b1").await["rps_order"] == 4.0
    })
    .await;

    // Pause from p3: every process stops at the same tick.
    let (status, paused) = http
        .send(
            reqwest::Method::PUT,
            format!("{}/sim", p3.api),
            json!({"paused": true}),
        )
        .await;
    assert_eq!(status, 200, "{paused}");
    for p in [&p1, &p2, &p3] {
        http.until("every process is paused", || async {
            http.sim(p).await["paused"] == true
        })
        .await;
    }
    tokio::time::sleep(Duration::from_millis(300)).await;
    let stopped = assert_in_step(&http, &[&p1, &p2, &p3]).await;
    let ticks: Vec<u64> = stopped
        .iter()
        .map(|c| c["tick"].as_u64().unwrap())
        .collect();
    assert!(
        ticks.iter().all(|t| *t == ticks[0]),
        "paused at one tick: {ticks:?}"
    );
    tokio::time::sleep(Duration::from_millis(300)).await;
    assert_eq!(
        http.sim(&p1).await["tick"],
        ticks[0],
        "no tick while paused"
    );
    // Resume from p2: all run again, still in step.
    let (status, _) = http
        .send(
            reqwest::Method::PUT,
            format!("{}/sim", p2.api),
            json!({"paused": false}),
        )
        .await;
    assert_eq!(status, 200);
    for p in [&p1, &p2, &p3] {
        http.until("every process ticks again", || async {
            http.sim(p).await["tick"].as_u64().unwrap() > ticks[0] + 2
        })
        .await;
    }
    assert_in_step(&http, &[&p1, &p2, &p3]).await;

    // The extra latency of a forwarded order (printed: timings are not asserted).
    let mut direct = Vec::new();
    let mut forwarded = Vec::new();
    for i in 0..15 {
        for (p, out) in [(&p1, &mut direct), (&p3, &mut forwarded)] {
            let t = Instant::now();
            let (status, _) = http
                .send(
                    reqwest::Method::POST,
                    format!("{}/ships/a2/helm", p.api),
                    json!({"rudder_deg": i}),
                )
                .await;
            assert_eq!(status, 202);
            out.push(t.elapsed().as_secs_f64() * 1e3);
        }
    }
    eprintln!(
        "helm order acknowledged: direct median {:.2} ms, forwarded median {:.2} ms \
         (debug build, shared machine)",
        median(direct),
        median(forwarded)
    );

    // An owner dies: its ship vanishes from the session, the others tick on.
    p2.kill();
    for p in [&p1, &p3] {
        http.until("b1 has left the session", || async {
            http.ids(p).await == ["a1", "a2"]
        })
        .await;
    }
    let before = http.sim(&p1).await["tick"].as_u64().unwrap();
    http.until("p1 ticks on", || async {
        http.sim(&p1).await["tick"].as_u64().unwrap() > before + 5
    })
    .await;
    let (status, e) = http
        .send(
            reqwest::Method::POST,
            format!("{}/ships/b1/helm", p3.api),
            json!({"rudder_deg": 5}),
        )
        .await;
    assert_eq!(
        (status, e["error"]["code"].as_str()),
        (404, Some("unknown_ship"))
    );

    // It comes back from its recording: its ship at its last recorded state (the order
    // given over Zenoh, not the configured revolutions), on the session's clock.
    // Restarted as an operator would: the same endpoint (p3 reconnects to it), and
    // connecting to the others.
    let recording = p2.recording.clone();
    let endpoint = p2.zenoh.clone();
    let p2 = Process::start_with(
        &session,
        &dir,
        &[
            "--zenoh-listen",
            &endpoint,
            "--process-id",
            "p2",
            "--shard",
            "2/2",
            "--zenoh-connect",
            &p1.zenoh,
            "--zenoh-connect",
            &p3.zenoh,
            "--resume",
            recording.to_str().unwrap(),
        ],
        endpoint.clone(),
    );
    for p in [&p1, &p2, &p3] {
        http.until("b1 is back in the session", || async {
            http.ids(p).await == ["a1", "a2", "b1"]
        })
        .await;
    }
    assert_eq!(http.ship(&p3, "b1").await["rps_order"], 4.0);
    assert_in_step(&http, &[&p1, &p2, &p3]).await;
    let _ = std::fs::remove_dir_all(&dir);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn two_processes_through_a_router() {
    let dir = scratch_dir("cluster", "router");
    let session = dir.join("session.toml");
    std::fs::write(&session, through_router(SESSION)).unwrap();
    let router_endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let mut router = Command::new(binary())
        .args(["router", "--listen", &router_endpoint])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(router.stdout.take().unwrap()).lines();
    let banner = lines.next().unwrap().unwrap();
    assert!(banner.starts_with("wheelhouse router"), "{banner}");
    let via = ["--zenoh-connect", router_endpoint.as_str()];
    let p1 = Process::start_with(
        &session,
        &dir,
        &[&["--process-id", "h1", "--shard", "1/2"][..], &via[..]].concat(),
        String::new(),
    );
    let p2 = Process::start_with(
        &session,
        &dir,
        &[&["--process-id", "h2", "--shard", "2/2"][..], &via[..]].concat(),
        String::new(),
    );
    let http = Http::new();
    for p in [&p1, &p2] {
        http.until("both processes list every ship", || async {
            http.ids(p).await == ["a1", "a2", "b1"]
        })
        .await;
    }
    let (status, ack) = http
        .send(
            reqwest::Method::POST,
            format!("{}/ships/b1/helm", p1.api),
            json!({"rudder_deg": -15}),
        )
        .await;
    assert_eq!(status, 202, "{ack}");
    http.until("h2 shows b1's order", || async {
        http.ship(&p2, "b1").await["rudder_order_deg"] == -15.0
    })
    .await;
    let (status, _) = http
        .send(
            reqwest::Method::PUT,
            format!("{}/sim", p1.api),
            json!({"paused": true}),
        )
        .await;
    assert_eq!(status, 200);
    http.until("h2 is paused by h1's instructor", || async {
        http.sim(&p2).await["paused"] == true
    })
    .await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    let clocks = assert_in_step(&http, &[&p1, &p2]).await;
    assert_eq!(clocks[0]["tick"], clocks[1]["tick"], "{clocks:?}");
    drop((p1, p2));
    let _ = router.kill();
    let _ = router.wait();
    let _ = std::fs::remove_dir_all(&dir);
}
