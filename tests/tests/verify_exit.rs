//! `wheelhouse replay --verify`'s exit statuses, run as a script would run it: 0 identical,
//! 1 a difference (named), 2 cannot verify (unreadable file, another sim_version, a ship
//! without its exact start) — the training actions an instructor takes verify — and every
//! command's `--help` saying so.
//!
//! The recordings come from a real in-process server (the default fleet, orders over
//! HTTP) and from `manoeuvre --mcap`; the other cases are copies of them with one thing
//! changed.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

use client_proto::ShipState;
use serde_json::json;
use wheelhouse::config::ServerConfig;
use wheelhouse::replay::Recorded;
use wheelhouse::server;
use wheelhouse_tests::{binary, free_port, scratch_dir};

/// Runs the binary; its exit code, stdout and stderr.
fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(binary()).args(args).output().unwrap();
    (
        out.status.code().expect("exited, not killed"),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Records a short default session with HTTP orders; `then` is sent last (its body to
/// `POST /ships/kvlcc2/helm`), so a session can end with an action verify refuses.
async fn record(dir: &Path, then: Option<serde_json::Value>) -> PathBuf {
    record_with(dir, then, |_| {}).await
}

/// [`record`], with `configure` applied to the server's configuration first.
async fn record_with(
    dir: &Path,
    then: Option<serde_json::Value>,
    configure: impl FnOnce(&mut ServerConfig),
) -> PathBuf {
    let mut config = ServerConfig::default();
    config.http.listen = "127.0.0.1:0".parse().unwrap();
    config.zenoh.listen = vec![format!("tcp/127.0.0.1:{}", free_port())];
    config.recording.dir = dir.to_owned();
    config.session.tick_hz = 20.0;
    configure(&mut config);
    let running = server::start(config).await.expect("the server starts");
    let base = format!("http://{}/api/v1", running.http_addr);
    let http = reqwest::Client::new();
    tokio::time::sleep(Duration::from_millis(200)).await;
    let mut orders = vec![json!({"rudder_deg": 20, "rps": 2.5})];
    orders.extend(then);
    for order in orders {
        let r = http
            .post(format!("{base}/ships/kvlcc2/helm"))
            .json(&order)
            .send()
            .await
            .unwrap();
        assert_eq!(r.status(), 202, "{}", r.text().await.unwrap());
        tokio::time::sleep(Duration::from_millis(300)).await;
    }
    let path = running.recording_path().unwrap().to_owned();
    running.shutdown().await.unwrap();
    path
}

/// A copy of `src` with `meta` applied to every metadata record and `edit` to every
/// message (by topic).
fn rewrite(
    src: &Path,
    dst: &Path,
    meta: impl FnMut(&mut mcap::records::Metadata),
    mut edit: impl FnMut(&str, &[u8]) -> Vec<u8>,
) {
    wheelhouse_tests::rewrite_recording(src, dst, meta, |topic, data| Some(edit(topic, data)));
}

/// A copy of `src` in which the field `field` picks of kvlcc2's state at `tick` has its
/// lowest bit flipped: one ulp, the smallest change a verification must see.
fn flip_low_bit(src: &Path, dst: &Path, tick: u64, field: impl Fn(&mut ShipState) -> &mut f64) {
    rewrite(
        src,
        dst,
        |_| {},
        |topic, data| {
            if topic != "/ships/kvlcc2/state" {
                return data.to_vec();
            }
            let mut s: ShipState = serde_json::from_slice(data).unwrap();
            if s.tick == tick {
                let v = field(&mut s);
                *v = f64::from_bits(v.to_bits() ^ 1);
            }
            serde_json::to_vec(&s).unwrap()
        },
    );
}

/// A session whose ships are all on the fleet channel (`per_ship_channel_limit = 0`)
/// verifies with `/fleet/state` in protobuf (the default) and in JSON, and a one-ulp change
/// inside a protobuf fleet message is found: verify reads those states, it does not skip
/// them.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_session_on_the_fleet_channel_verifies_in_either_encoding() {
    use client_proto::fleet_proto;
    for encoding in ["protobuf", "json"] {
        let dir = scratch_dir("verify-exit", &format!("fleet-{encoding}"));
        let path = record_with(&dir, None, |c| {
            c.recording.per_ship_channel_limit = 0;
            c.recording.fleet_encoding = encoding.into();
        })
        .await;
        let rec = Recorded::open(&path).unwrap();
        let channel = rec
            .channels
            .values()
            .find(|c| c.topic == "/fleet/state")
            .expect("a fleet channel");
        assert_eq!(channel.message_encoding, encoding);
        assert!(!rec
            .channels
            .values()
            .any(|c| c.topic.ends_with("/state") && c.topic != "/fleet/state"));
        let kvlcc2: Vec<&ShipState> = rec.states.iter().filter(|s| s.id == "kvlcc2").collect();
        assert!(kvlcc2.len() > 8, "{} states of kvlcc2", kvlcc2.len());
        let (code, stdout, stderr) = run(&["replay", path.to_str().unwrap(), "--verify"]);
        assert_eq!(code, 0, "{encoding}: {stdout}{stderr}");
        assert!(stdout.contains("identical"), "{stdout}");

        if encoding == "protobuf" {
            let tick = kvlcc2[6].tick;
            let tampered = dir.join("tampered.mcap");
            rewrite(
                &path,
                &tampered,
                |_| {},
                |topic, data| {
                    if topic != "/fleet/state" {
                        return data.to_vec();
                    }
                    let mut fleet = fleet_proto::decode(data).unwrap();
                    for s in &mut fleet.states {
                        if s.id == "kvlcc2" && s.tick == tick {
                            s.x_m = f64::from_bits(s.x_m.to_bits() ^ 1);
                        }
                    }
                    let mut out = Vec::new();
                    fleet_proto::encode(fleet.header, &fleet.states, &mut out);
                    out
                },
            );
            let (code, _, stderr) = run(&["replay", tampered.to_str().unwrap(), "--verify"]);
            assert_eq!(code, 1, "{stderr}");
            assert!(
                stderr.contains(&format!(
                    "first difference at tick {tick}, ship kvlcc2, x_m"
                )),
                "{stderr}"
            );
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn verify_exits_0_identical_1_different_2_cannot_verify() {
    let dir = scratch_dir("verify-exit", "codes");
    let path = record(&dir, None).await;
    let file = path.to_str().unwrap();

    // 0: identical.
    let (code, stdout, stderr) = run(&["replay", file, "--verify"]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    assert!(stdout.contains("identical"), "{stdout}");
    let rec = Recorded::open(&path).unwrap();
    assert_eq!(
        rec.session().unwrap()["sim_version"],
        wheelhouse::sim::version::SIM_VERSION.to_string()
    );

    // The debrief of the same file: what went in shows.
    let (code, stdout, stderr) = run(&["inspect", file, "--summary", "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let d: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let ships = d["ships"].as_array().unwrap();
    let kvlcc2 = ships.iter().find(|s| s["id"] == "kvlcc2").unwrap();
    assert_eq!(kvlcc2["rudder_orders"], 1, "{kvlcc2}");
    assert!(kvlcc2["distance_m"].as_f64().unwrap() > 0.0);
    assert!(kvlcc2["mean_abs_rudder_deg"].as_f64().unwrap() > 0.0);
    assert_eq!(kvlcc2["autopilot_s"], 0.0);
    assert_eq!(d["cpa_range_nm"], 5.0);
    let actions = d["actions"].as_array().unwrap();
    assert!(
        actions.iter().any(|a| a["kind"] == "create_ship"),
        "{actions:?}"
    );

    // 1: one state off by one ulp, named by tick, ship and field.
    let target = rec
        .states
        .iter()
        .filter(|s| s.id == "kvlcc2")
        .nth(10)
        .unwrap()
        .clone();
    let tampered = dir.join("tampered.mcap");
    flip_low_bit(&path, &tampered, target.tick, |s| &mut s.heading_deg);
    let (code, _, stderr) = run(&["replay", tampered.to_str().unwrap(), "--verify"]);
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains(&format!(
            "first difference at tick {}, ship kvlcc2, heading_deg",
            target.tick
        )),
        "{stderr}"
    );
    // --json too: the report on stdout, the status the same.
    let (code, stdout, _) = run(&["replay", tampered.to_str().unwrap(), "--verify", "--json"]);
    assert_eq!(code, 1);
    let report: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(report["first_difference"]["field"], "heading_deg");

    // 2: another sim_version (a later one), both named.
    let this = wheelhouse::sim::version::SIM_VERSION;
    let next = this + 1;
    let v2 = dir.join("sim-v-next.mcap");
    rewrite(
        &path,
        &v2,
        |m| {
            if m.name == "wheelhouse.session" {
                m.metadata.insert("sim_version".into(), next.to_string());
            }
        },
        |_, data| data.to_vec(),
    );
    let (code, _, stderr) = run(&["replay", v2.to_str().unwrap(), "--verify"]);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains(&format!("sim_version {next}"))
            && stderr.contains(&format!("sim_version {this}")),
        "{stderr}"
    );

    // A file without the key is version 1: refused too (the maths moved in version 2).
    let unversioned = dir.join("unversioned.mcap");
    rewrite(
        &path,
        &unversioned,
        |m| {
            m.metadata.remove("sim_version");
        },
        |_, data| data.to_vec(),
    );
    let (code, _, stderr) = run(&["replay", unversioned.to_str().unwrap(), "--verify"]);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("sim_version 1") && stderr.contains(&format!("sim_version {this}")),
        "{stderr}"
    );

    // Version 2 without a chart: this build still reproduces it (version 3 moved only
    // what a chart gives rise to).
    let chartless_v2 = dir.join("sim-v2-chartless.mcap");
    rewrite(
        &path,
        &chartless_v2,
        |m| {
            if m.name == "wheelhouse.session" {
                m.metadata.insert("sim_version".into(), "2".into());
            }
        },
        |_, data| data.to_vec(),
    );
    let (code, stdout, stderr) = run(&["replay", chartless_v2.to_str().unwrap(), "--verify"]);
    assert_eq!(code, 0, "{stdout}{stderr}");

    // 2: not an MCAP file; a file that is not there.
    let text = dir.join("notes.mcap");
    std::fs::write(&text, "not a recording\n").unwrap();
    for bad in [text.clone(), dir.join("missing.mcap")] {
        let (code, _, stderr) = run(&["replay", bad.to_str().unwrap(), "--verify"]);
        assert_eq!(code, 2, "{stderr}");
        assert!(stderr.contains("cannot verify"), "{stderr}");
    }

    // 2: a manoeuvre recording holds no exact starting state.
    let turn = dir.join("turn.mcap");
    let (code, _, stderr) = run(&[
        "manoeuvre",
        "turning",
        "--ship",
        "esso-osaka-3m",
        "--rudder",
        "35",
        "--mcap",
        turn.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let (code, _, stderr) = run(&["replay", turn.to_str().unwrap(), "--verify"]);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("has no create_ship action") && stderr.contains("tick 0"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The instructor's and the trainee's training actions, taken as they would take them
/// over HTTP, verify bit for bit: a placement, the heading autopilot, a scripted
/// manoeuvre that runs and one that is cancelled (issue 19, item 2).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn verify_reproduces_placements_the_autopilot_and_manoeuvres() {
    let dir = scratch_dir("verify-exit", "training");
    let mut config = ServerConfig::default();
    config.http.listen = "127.0.0.1:0".parse().unwrap();
    config.zenoh.listen = vec![format!("tcp/127.0.0.1:{}", free_port())];
    config.recording.dir = dir.clone();
    config.session.tick_hz = 20.0;
    let running = server::start(config).await.expect("the server starts");
    let base = format!("http://{}/api/v1", running.http_addr);
    let http = reqwest::Client::new();
    let pause = Duration::from_millis(250);
    tokio::time::sleep(pause).await;
    // The ships' ids in the default fleet.
    let ships: Vec<serde_json::Value> = http
        .get(format!("{base}/ships"))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let other = ships
        .iter()
        .map(|s| s["id"].as_str().unwrap().to_owned())
        .find(|id| id != "kvlcc2")
        .expect("the default fleet has a second ship");
    let send = |method: reqwest::Method, path: String, body: serde_json::Value| {
        let request = http.request(method, format!("{base}{path}")).json(&body);
        async move {
            let r = request.send().await.unwrap();
            let status = r.status().as_u16();
            let text = r.text().await.unwrap();
            assert!((200..300).contains(&status), "{path}: {status} {text}");
            serde_json::from_str::<serde_json::Value>(&text).unwrap_or_default()
        }
    };
    use reqwest::Method;
    send(
        Method::POST,
        "/ships/kvlcc2/helm".into(),
        json!({"rudder_deg": 10, "rps": 1.5}),
    )
    .await;
    tokio::time::sleep(pause).await;
    // The instructor re-places and re-speeds the ship, then the trainee holds a heading.
    send(
        Method::PUT,
        "/ships/kvlcc2".into(),
        json!({"heading_deg": 45, "speed_mps": 6.0, "lat_deg": 35.30}),
    )
    .await;
    tokio::time::sleep(pause).await;
    send(
        Method::POST,
        "/ships/kvlcc2/helm".into(),
        json!({"heading_deg": 60}),
    )
    .await;
    tokio::time::sleep(pause).await;
    // A zigzag on the other ship, then a second one cancelled while it runs.
    let path = format!("/ships/{other}/manoeuvres");
    let zigzag =
        json!({"kind": "zigzag", "rudder_deg": 10, "heading_deg": 10, "first": "starboard"});
    send(Method::POST, path.clone(), zigzag.clone()).await;
    tokio::time::sleep(pause).await;
    let second = send(Method::POST, path.clone(), zigzag).await;
    tokio::time::sleep(pause).await;
    let mid = second["id"].as_str().unwrap().to_owned();
    send(Method::DELETE, format!("{path}/{mid}"), json!({})).await;
    tokio::time::sleep(pause).await;
    // A rudder order takes kvlcc2 off the autopilot.
    send(
        Method::POST,
        "/ships/kvlcc2/helm".into(),
        json!({"rudder_deg": -5}),
    )
    .await;
    tokio::time::sleep(pause).await;
    let file = running.recording_path().unwrap().to_owned();
    running.shutdown().await.unwrap();

    let rec = Recorded::open(&file).unwrap();
    let kinds: Vec<&str> = rec.session_events.iter().map(|e| e.kind.as_str()).collect();
    for kind in [
        "place_ship",
        "autopilot",
        "manoeuvre_started",
        "manoeuvre_cancelled",
    ] {
        assert!(kinds.contains(&kind), "{kind} not recorded: {kinds:?}");
    }
    let (code, stdout, stderr) = run(&["replay", file.to_str().unwrap(), "--verify", "--json"]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    let report: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(
        report["first_difference"],
        serde_json::Value::Null,
        "{report}"
    );
    assert_eq!(report["placements"], 1, "{report}");
    assert_eq!(report["autopilot_engagements"], 1, "{report}");
    assert_eq!(report["manoeuvres"], 2, "{report}");
    assert!(report["states_compared"].as_u64().unwrap() > 40, "{report}");

    // The re-simulation is the check: one placement moved by one ulp is a difference.
    let tampered = dir.join("tampered-place.mcap");
    rewrite(
        &file,
        &tampered,
        |_| {},
        |topic, data| {
            if topic != "/session/actions" {
                return data.to_vec();
            }
            let mut e: serde_json::Value = serde_json::from_slice(data).unwrap();
            if e["kind"] == "place_ship" {
                let speed = e["detail"]["place"]["speed_mps"].as_f64().unwrap();
                e["detail"]["place"]["speed_mps"] = json!(f64::from_bits(speed.to_bits() + 1));
            }
            serde_json::to_vec(&e).unwrap()
        },
    );
    let (code, _, stderr) = run(&["replay", tampered.to_str().unwrap(), "--verify"]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("ship kvlcc2"), "{stderr}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn every_command_documents_its_exit_statuses() {
    let (code, stdout, _) = run(&["replay", "--help"]);
    assert_eq!(code, 0);
    assert!(
        stdout.contains("Exit status: 0") && stdout.contains("2 the recording cannot be verified"),
        "{stdout}"
    );
    for command in [
        vec!["--help"],
        vec!["serve", "--help"],
        vec!["inspect", "--help"],
        vec!["merge", "--help"],
        vec!["recover", "--help"],
        vec!["manoeuvre", "turning", "--help"],
        vec!["bench", "physics", "--help"],
    ] {
        let (code, stdout, _) = run(&command);
        assert_eq!(code, 0, "{command:?}");
        assert!(
            stdout.contains("Exit status: 0 done; 1 failed"),
            "{command:?}: {stdout}"
        );
    }
}

/// `bench server --chunk-bytes` takes a chunk size of one byte or more: zero is refused
/// before any server starts, with the flag named and the usage's exit status.
#[test]
fn the_server_bench_refuses_a_chunk_size_of_zero() {
    let (code, _, stderr) = run(&["bench", "server", "--ships", "1", "--chunk-bytes", "0"]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("--chunk-bytes"), "{stderr}");
    let (code, stdout, _) = run(&["bench", "server", "--help"]);
    assert_eq!(code, 0);
    assert!(stdout.contains("--chunk-bytes <BYTES>"), "{stdout}");
}

/// The recording's files in `dir`, sorted (the first, then its parts in order).
fn mcap_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "mcap"))
        .collect();
    files.sort();
    files
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_rolled_session_verifies_through_every_part_in_order() {
    let dir = scratch_dir("verify-exit", "rolled");
    let mut config = ServerConfig::default();
    config.http.listen = "127.0.0.1:0".parse().unwrap();
    config.zenoh.enabled = false;
    config.recording.dir = dir.clone();
    config.session.tick_hz = 20.0;
    // A few chunks' worth of index per file, so that a short session rolls many times.
    config.recording.chunk_size_bytes = 4096;
    config.recording.roll_index_bytes = 4 * 1024;
    let running = server::start(config).await.expect("the server starts");
    let base = format!("http://{}/api/v1", running.http_addr);
    let http = reqwest::Client::new();
    // Orders, an environment change and the autopilot spread over the session, so that
    // later parts hold inputs of their own.
    for (i, step) in [
        ("helm", json!({"rudder_deg": 20, "rps": 2.5})),
        (
            "environment",
            json!({"wind_speed_mps": 12.0, "wind_from_deg": 250.0}),
        ),
        ("helm", json!({"rudder_deg": -10})),
        ("helm", json!({"heading_deg": 45})),
        (
            "environment",
            json!({"current_speed_mps": 0.8, "current_toward_deg": 90.0}),
        ),
        ("helm", json!({"rudder_deg": 5, "rps": 1.5})),
    ]
    .into_iter()
    .enumerate()
    {
        let r = match step.0 {
            "helm" => http.post(format!("{base}/ships/kvlcc2/helm")),
            _ => http.put(format!("{base}/environment")),
        }
        .json(&step.1)
        .send()
        .await
        .unwrap();
        assert!(
            r.status().is_success(),
            "step {i}: {}",
            r.text().await.unwrap()
        );
        tokio::time::sleep(Duration::from_millis(600)).await;
    }
    let first = running.recording_path().unwrap().to_owned();
    running.shutdown().await.unwrap();
    let files = mcap_files(&dir);
    assert!(files.len() >= 3, "the session rolled: {files:?}");
    assert_eq!(files[0].file_name(), first.file_name());

    // 0: the first file verifies the whole session, every part in order.
    let (code, stdout, stderr) = run(&["replay", first.to_str().unwrap(), "--verify", "--json"]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    let report: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let verified: Vec<&str> = report["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap())
        .collect();
    let expected: Vec<&str> = files.iter().map(|f| f.to_str().unwrap()).collect();
    assert_eq!(verified, expected);
    assert_eq!(report["environment_changes"], 2, "{report}");
    assert_eq!(report["autopilot_engagements"], 1, "{report}");
    let ticks = report["ticks"].as_u64().unwrap();
    let last_part = Recorded::open(files.last().unwrap()).unwrap();
    let last_tick = last_part.states.iter().map(|s| s.tick).max().unwrap();
    assert_eq!(
        ticks,
        last_tick + 1,
        "every tick to the last part's end: {report}"
    );

    // 2: a later part alone cannot be verified, and says where to start.
    let (code, _, stderr) = run(&["replay", files[1].to_str().unwrap(), "--verify"]);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("verify the session's first file"),
        "{stderr}"
    );

    // 1: one bit of one state in the second part, named by its tick.
    let copy = dir.join("copy");
    std::fs::create_dir_all(&copy).unwrap();
    for f in &files {
        std::fs::copy(f, copy.join(f.file_name().unwrap())).unwrap();
    }
    let part2 = Recorded::open(&files[1]).unwrap();
    let target = part2
        .states
        .iter()
        .filter(|s| s.id == "kvlcc2")
        .nth(3)
        .unwrap()
        .clone();
    let tampered = copy.join(files[1].file_name().unwrap());
    flip_low_bit(&files[1], &tampered, target.tick, |s| &mut s.sog_kn);
    let copied_first = copy.join(first.file_name().unwrap());
    let (code, _, stderr) = run(&["replay", copied_first.to_str().unwrap(), "--verify"]);
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains(&format!(
            "first difference at tick {}, ship kvlcc2, sog_kn",
            target.tick
        )),
        "{stderr}"
    );

    // 2: a part missing from the middle is a hole, not a shorter session.
    std::fs::remove_file(&tampered).unwrap();
    let (code, _, stderr) = run(&["replay", copied_first.to_str().unwrap(), "--verify"]);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("part 2 of the session's recording"),
        "{stderr}"
    );
    assert!(stderr.contains("is missing"), "{stderr}");
    std::fs::remove_dir_all(&dir).unwrap();
}
