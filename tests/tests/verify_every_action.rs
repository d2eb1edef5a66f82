//! Issue 19, item 2 and its done-when: a live session with every training action the
//! server supports, recorded by the `wheelhouse` binary on free loopback ports, verifies
//! bit for bit (`replay --verify` exits 0, "identical") with the portable and with the
//! AVX2 copy of the physics step, and a one-bit change in one recorded state makes it
//! exit 1 naming the field.
//!
//! The session: ships from the config file, from a scenario (in the resumed run) and
//! over HTTP; a placement and a re-speed; helm orders over HTTP and Zenoh and a
//! telegraph order; the heading autopilot engaged, re-set and disengaged by a rudder
//! order; scripted manoeuvres cancelled, cancelled by a helm order, and run to their
//! end; an environment change with gusts and a current grid; a pause, a time-scale and a
//! tick-rate change; two ships that collide under `collision = "stop"`; a removal; then
//! `serve --resume` of that recording, whose own file verifies from its resumed start.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use client_proto::ShipState;
use serde_json::{json, Value};
use wheelhouse::replay::Recorded;
use wheelhouse::zenoh_io::{zenoh_config, ZenohSettings};
use wheelhouse_tests::{binary, free_port, scratch_dir, start_server, Server};

const PATIENCE: Duration = Duration::from_secs(20);

/// The config file: three ships of its own and collisions that stop both ships.
const CONFIG: &str = r#"
[session]
tick_hz = 20.0

[session.contacts]
collision = "stop"

[[ships]]
id = "alpha"
model = "kvlcc2"
lat_deg = 35.40
lon_deg = 139.80
heading_deg = 0.0
approach = true

[[ships]]
id = "bravo"
model = "esso-osaka"
lat_deg = 35.41
lon_deg = 139.81
heading_deg = 90.0
approach = true

[[ships]]
id = "model"
model = "esso-osaka-3m"
lat_deg = 35.395
lon_deg = 139.79
heading_deg = 0.0
approach = true
"#;

/// The scenario the resumed run adds (its fleet replaces the config's; the resumed
/// ships come back beside it).
const SCENARIO: &str = r#"
name = "verify-resume"
description = "One more ship beside the resumed fleet"

[session]
origin_lat_deg = 35.40
origin_lon_deg = 139.80
tick_hz = 20.0

[[ships]]
id = "scenario-ship"
model = "kvlcc2"
lat_deg = 35.38
lon_deg = 139.80
heading_deg = 180.0
approach = true
"#;

/// Runs the binary with `env`; its exit code, stdout and stderr.
fn run(args: &[&str], env: &[(&str, &str)]) -> (i32, String, String) {
    let out = Command::new(binary())
        .args(args)
        .envs(env.iter().copied())
        .output()
        .unwrap();
    (
        out.status.code().expect("exited, not killed"),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn serve(dir: &Path, zenoh: &str, extra: &[&str]) -> (Server, String, PathBuf) {
    let mut command = Command::new(binary());
    command
        .args(["serve", "--http", "127.0.0.1:0", "--zenoh-listen", zenoh])
        .arg("--config")
        .arg(dir.join("config.toml"))
        .arg("--record-dir")
        .arg(dir)
        .args(extra);
    let (server, api, path, _) = start_server(command);
    (server, api, path)
}

/// SIGTERM, and the server's exit: its recording is finished with a summary.
fn stop(mut server: Server) {
    let pid = server.0.id().to_string();
    assert!(Command::new("kill")
        .args(["-TERM", &pid])
        .status()
        .unwrap()
        .success());
    let deadline = Instant::now() + PATIENCE;
    while server.0.try_wait().unwrap().is_none() {
        assert!(Instant::now() < deadline, "the server did not stop");
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// A request that must succeed; its JSON reply (null for an empty body).
async fn send(http: &reqwest::Client, method: reqwest::Method, url: String, body: Value) -> Value {
    let r = http
        .request(method, url.clone())
        .json(&body)
        .send()
        .await
        .unwrap();
    let status = r.status().as_u16();
    let text = r.text().await.unwrap();
    assert!(
        (200..300).contains(&status),
        "{url} {body}: {status} {text}"
    );
    serde_json::from_str(&text).unwrap_or_default()
}

async fn pause() {
    tokio::time::sleep(Duration::from_millis(300)).await;
}

/// A helm order over Zenoh (the acknowledged query), as the keyboard client sends it.
async fn zenoh_helm(client: &zenoh::Session, ship: &str, body: &str) {
    let deadline = Instant::now() + PATIENCE;
    loop {
        let replies = client
            .get(format!("wheelhouse/ships/{ship}/helm"))
            .payload(body.to_owned())
            .timeout(Duration::from_secs(5))
            .await
            .unwrap();
        if let Ok(reply) = replies.recv_async().await {
            reply.result().expect("the Zenoh order is accepted");
            return;
        }
        assert!(
            Instant::now() < deadline,
            "the helm queryable never answered"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

/// `replay --verify --json` with the lane code `lanes`; its report (exit 0 required).
fn verify_identical(file: &Path, lanes: &str) -> Value {
    let (code, stdout, stderr) = run(
        &["replay", file.to_str().unwrap(), "--verify", "--json"],
        &[("WHEELHOUSE_LANE_CODE", lanes)],
    );
    assert_eq!(code, 0, "{} with {lanes}: {stdout}{stderr}", file.display());
    let report: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(report["first_difference"], Value::Null, "{report}");
    assert_eq!(report["lane_code"], lanes, "{report}");
    // The plain form says it in words.
    let (code, stdout, stderr) = run(
        &["replay", file.to_str().unwrap(), "--verify"],
        &[("WHEELHOUSE_LANE_CODE", lanes)],
    );
    assert_eq!(code, 0, "{stdout}{stderr}");
    assert!(stdout.contains("identical"), "{stdout}");
    report
}

/// The lane codes this CPU can run: always the portable one, AVX2 and AVX-512 where they
/// exist (a CPU without AVX-512 cannot run its copy, and this says so in the output).
fn lane_codes() -> Vec<&'static str> {
    let mut codes = vec!["portable"];
    if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
        codes.push("avx2");
    }
    // The server's own test of the CPU, the one that accepts or refuses `avx512`.
    if wheelhouse::physics::lanes::cpu::cpu_has_avx512() {
        codes.push("avx512");
    } else {
        println!("this CPU has no AVX-512: the avx512 lane code is not verified here");
    }
    codes
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_session_with_every_action_verifies_bit_for_bit() {
    use reqwest::Method;
    let dir = scratch_dir("verify-every-action", "session");
    std::fs::write(dir.join("config.toml"), CONFIG).unwrap();
    std::fs::write(dir.join("scenario.toml"), SCENARIO).unwrap();
    let first_dir = dir.join("first");
    std::fs::create_dir_all(&first_dir).unwrap();
    std::fs::copy(dir.join("config.toml"), first_dir.join("config.toml")).unwrap();
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let (server, api, first) = serve(&first_dir, &endpoint, &[]);
    let base = api.clone();
    let http = reqwest::Client::builder()
        .timeout(PATIENCE)
        .build()
        .unwrap();
    let zenoh = zenoh::open(
        zenoh_config(&ZenohSettings {
            mode: "client".into(),
            listen: vec![],
            connect: vec![endpoint],
            ..ZenohSettings::default()
        })
        .unwrap(),
    )
    .await
    .unwrap();

    // A ship created over HTTP.
    send(
        &http,
        Method::POST,
        format!("{base}/ships"),
        json!({"id": "charlie", "model": "kvlcc2", "lat_deg": 35.405, "lon_deg": 139.79,
               "heading_deg": 30, "speed_mps": 5.0, "rps": 1.2}),
    )
    .await;
    pause().await;
    // Orders over HTTP, over Zenoh, and a telegraph order.
    send(
        &http,
        Method::POST,
        format!("{base}/ships/alpha/helm"),
        json!({"rudder_deg": 10, "rps": 1.5}),
    )
    .await;
    zenoh_helm(&zenoh, "bravo", r#"{"rudder_deg": -10}"#).await;
    send(
        &http,
        Method::POST,
        format!("{base}/ships/charlie/helm"),
        json!({"telegraph": "half_ahead"}),
    )
    .await;
    pause().await;
    // The instructor places one ship and re-speeds another.
    send(
        &http,
        Method::PUT,
        format!("{base}/ships/alpha"),
        json!({"heading_deg": 45, "speed_mps": 6.0, "lat_deg": 35.39}),
    )
    .await;
    send(
        &http,
        Method::PUT,
        format!("{base}/ships/charlie"),
        json!({"speed_mps": 3.0}),
    )
    .await;
    pause().await;
    // The autopilot engaged, re-set, and disengaged by a rudder order (over Zenoh).
    send(
        &http,
        Method::POST,
        format!("{base}/ships/alpha/helm"),
        json!({"heading_deg": 60}),
    )
    .await;
    pause().await;
    send(
        &http,
        Method::POST,
        format!("{base}/ships/alpha/helm"),
        json!({"heading_deg": 90, "rps": 1.6}),
    )
    .await;
    pause().await;
    zenoh_helm(&zenoh, "alpha", r#"{"rudder_deg": -5}"#).await;
    // Scripted manoeuvres on the model-scale ship: one cancelled, one cancelled by a
    // helm order, one run to its end (at time scale 20, so it ends soon).
    let manoeuvres = format!("{base}/ships/model/manoeuvres");
    let zigzag = json!({"kind": "zigzag", "rudder_deg": 10, "heading_deg": 10,
                        "first": "starboard", "approach": "current"});
    let cancelled = send(&http, Method::POST, manoeuvres.clone(), zigzag.clone()).await;
    pause().await;
    let mid = cancelled["id"].as_str().unwrap();
    send(
        &http,
        Method::DELETE,
        format!("{manoeuvres}/{mid}"),
        json!({}),
    )
    .await;
    let turning = send(
        &http,
        Method::POST,
        manoeuvres.clone(),
        json!({"kind": "turning", "rudder_deg": 20, "approach": "current"}),
    )
    .await;
    pause().await;
    send(
        &http,
        Method::POST,
        format!("{base}/ships/model/helm"),
        json!({"rudder_deg": 0}),
    )
    .await;
    pause().await;
    let turning = turning["id"].as_str().unwrap();
    let status = send(
        &http,
        Method::GET,
        format!("{manoeuvres}/{turning}"),
        json!({}),
    )
    .await;
    assert_eq!(
        status["state"], "cancelled",
        "the helm order takes over: {status}"
    );
    send(
        &http,
        Method::PUT,
        format!("{base}/sim"),
        json!({"time_scale": 20}),
    )
    .await;
    let finished = send(&http, Method::POST, manoeuvres.clone(), zigzag).await;
    let mid = finished["id"].as_str().unwrap().to_owned();
    let deadline = Instant::now() + Duration::from_secs(90);
    loop {
        let status = send(&http, Method::GET, format!("{manoeuvres}/{mid}"), json!({})).await;
        if status["state"] == "done" {
            break;
        }
        assert_ne!(status["state"], "failed", "{status}");
        assert_ne!(status["state"], "cancelled", "{status}");
        assert!(
            Instant::now() < deadline,
            "the zigzag never ended: {status}"
        );
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
    // Wind with gusts, a uniform current and a current grid over the fleet.
    let cells = 11 * 11;
    let north: Vec<f64> = (0..cells).map(|k| 0.02 * (k % 7) as f64).collect();
    let east: Vec<f64> = (0..cells).map(|k| -0.015 * (k % 5) as f64).collect();
    send(
        &http,
        Method::PUT,
        format!("{base}/environment"),
        json!({"wind_speed_mps": 12, "wind_from_deg": 250,
               "gust": {"seed": 7, "drag_coefficient": 0.003, "components": 200,
                        "max_frequency_hz": 0.5},
               "current_speed_mps": 0.3, "current_toward_deg": 45,
               "current_grid": {"origin_north_m": -5000, "origin_east_m": -5000,
                                "spacing_m": 1000, "rows": 11, "cols": 11,
                                "north_mps": north, "east_mps": east}}),
    )
    .await;
    pause().await;
    // Pause, a time scale and a tick rate.
    send(
        &http,
        Method::PUT,
        format!("{base}/sim"),
        json!({"paused": true}),
    )
    .await;
    pause().await;
    send(
        &http,
        Method::PUT,
        format!("{base}/sim"),
        json!({"paused": false, "time_scale": 2}),
    )
    .await;
    pause().await;
    send(
        &http,
        Method::PUT,
        format!("{base}/sim"),
        json!({"tick_hz": 10}),
    )
    .await;
    pause().await;
    // Two ships created across each other's bows: they collide and are stopped.
    for (id, heading) in [("delta", 0), ("echo", 90)] {
        send(
            &http,
            Method::POST,
            format!("{base}/ships"),
            json!({"id": id, "model": "esso-osaka-3m", "lat_deg": 35.401,
                   "lon_deg": 139.801, "heading_deg": heading, "speed_mps": 0.4,
                   "rps": 10}),
        )
        .await;
    }
    pause().await;
    pause().await;
    // A removal.
    send(
        &http,
        Method::DELETE,
        format!("{base}/ships/charlie"),
        json!({}),
    )
    .await;
    pause().await;
    zenoh.close().await.unwrap();
    stop(server);

    let rec = Recorded::open(&first).unwrap();
    assert!(rec.complete, "{:?}", rec.damage);
    let kinds: Vec<&str> = rec.session_events.iter().map(|e| e.kind.as_str()).collect();
    for kind in [
        "create_ship",
        "place_ship",
        "autopilot",
        "manoeuvre_started",
        "manoeuvre_cancelled",
        "environment",
        "pause",
        "resume",
        "time_scale",
        "remove_ship",
    ] {
        assert!(kinds.contains(&kind), "{kind} not recorded: {kinds:?}");
    }
    let sources: Vec<String> = rec
        .helm
        .iter()
        .map(|h| format!("{:?}", h.source).to_lowercase())
        .collect();
    assert!(sources.iter().any(|s| s == "zenoh"), "{sources:?}");
    assert!(sources.iter().any(|s| s == "http"), "{sources:?}");
    assert!(
        rec.helm.iter().any(|h| h.telegraph.is_some()),
        "no telegraph order"
    );
    let collisions: Vec<_> = rec
        .ship_events
        .iter()
        .filter(|e| e.kind.as_str() == "collision")
        .collect();
    assert!(
        collisions.iter().any(|e| e.id == "delta"),
        "no collision recorded: {:?}",
        rec.ship_events
    );
    // Stopped live: at the tick of contact both have lost their way.
    let contact = collisions[0].tick;
    for id in ["delta", "echo"] {
        let s: &ShipState = rec
            .states
            .iter()
            .find(|s| s.id == id && s.tick == contact)
            .unwrap();
        assert_eq!(
            (s.u_mps, s.v_mps, s.r_degps),
            (0.0, 0.0, 0.0),
            "{id}: {s:?}"
        );
    }

    for lanes in lane_codes() {
        let report = verify_identical(&first, lanes);
        assert_eq!(report["placements"], 2, "{report}");
        assert_eq!(report["autopilot_engagements"], 2, "{report}");
        assert_eq!(report["manoeuvres"], 3, "{report}");
        assert_eq!(report["removals"], 1, "{report}");
        assert_eq!(report["environment_changes"], 1, "{report}");
        assert!(report["clock_changes"].as_u64().unwrap() >= 3, "{report}");
        assert!(
            report["states_compared"].as_u64().unwrap() > 200,
            "{report}"
        );
    }

    // One bit of one state changed: exit 1, the tick, ship and field named.
    let target = rec
        .states
        .iter()
        .filter(|s| s.id == "bravo")
        .nth(30)
        .unwrap()
        .clone();
    let tampered = dir.join("tampered.mcap");
    rewrite_states(&first, &tampered, |s| {
        if s.id == "bravo" && s.tick == target.tick {
            s.x_m = f64::from_bits(s.x_m.to_bits() ^ 1);
        }
    });
    let (code, stdout, stderr) = run(&["replay", tampered.to_str().unwrap(), "--verify"], &[]);
    assert_eq!(code, 1, "{stdout}{stderr}");
    assert!(
        stderr.contains(&format!(
            "first difference at tick {}, ship bravo, x_m",
            target.tick
        )),
        "{stderr}"
    );

    // `serve --resume` with a scenario's ship beside the resumed ones: the new file
    // verifies from its resumed start.
    let second_dir = dir.join("second");
    std::fs::create_dir_all(&second_dir).unwrap();
    std::fs::copy(dir.join("config.toml"), second_dir.join("config.toml")).unwrap();
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let scenario = dir.join("scenario.toml");
    let (server, api, second) = serve(
        &second_dir,
        &endpoint,
        &[
            "--resume",
            first.to_str().unwrap(),
            "--scenario",
            scenario.to_str().unwrap(),
        ],
    );
    pause().await;
    send(
        &http,
        Method::POST,
        format!("{api}/ships/scenario-ship/helm"),
        json!({"rudder_deg": 5}),
    )
    .await;
    send(
        &http,
        Method::POST,
        format!("{api}/ships/alpha/helm"),
        json!({"heading_deg": 120}),
    )
    .await;
    tokio::time::sleep(Duration::from_millis(1000)).await;
    stop(server);
    let resumed = Recorded::open(&second).unwrap();
    let first_tick = resumed.states.first().unwrap().tick;
    assert!(first_tick > 0, "the resumed clock goes on");
    let ids: std::collections::BTreeSet<&str> =
        resumed.states.iter().map(|s| s.id.as_str()).collect();
    assert!(
        ids.contains("scenario-ship") && ids.contains("alpha"),
        "{ids:?}"
    );
    for lanes in lane_codes() {
        let report = verify_identical(&second, lanes);
        assert_eq!(report["resumed_at_tick"], first_tick, "{report}");
        assert!(report["states_compared"].as_u64().unwrap() > 20, "{report}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A copy of `src` with `edit` applied to every recorded ship state.
fn rewrite_states(src: &Path, dst: &Path, mut edit: impl FnMut(&mut ShipState)) {
    wheelhouse_tests::rewrite_recording(
        src,
        dst,
        |_| {},
        |topic, data| {
            if topic.starts_with("/ships/") && topic.ends_with("/state") {
                let mut s: ShipState = serde_json::from_slice(data).unwrap();
                edit(&mut s);
                Some(serde_json::to_vec(&s).unwrap())
            } else {
                Some(data.to_vec())
            }
        },
    );
}
