//! The `wheelhouse` command line as a user runs it: the manoeuvre commands' JSON keys,
//! negative rudder angles in both spellings, the files they write, and clear errors.

use std::path::PathBuf;
use std::process::{Command, Output};

use serde_json::Value;

fn wheelhouse(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_wheelhouse"))
        .args(args)
        // Run outside the repository so that the built-in presets are what is tested.
        .current_dir(std::env::temp_dir())
        .output()
        .expect("the binary runs")
}

fn json(args: &[&str]) -> Value {
    let out = wheelhouse(args);
    assert!(
        out.status.success(),
        "{args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object on stdout")
}

fn keys(v: &Value) -> Vec<String> {
    v.as_object().unwrap().keys().cloned().collect()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("wheelhouse-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn turning_json_has_the_contract_keys_and_the_expected_figures() {
    let v = json(&[
        "manoeuvre",
        "turning",
        "--ship",
        "kvlcc2-l7",
        "--rudder",
        "35",
        "--json",
    ]);
    for k in [
        "advance_m",
        "transfer_m",
        "tactical_diameter_m",
        "steady_turning_diameter_m",
        "steady_speed_ratio",
        "time_to_90_s",
        "length_m",
        "approach_speed_mps",
        "rps",
        "reference_point",
        "imo",
    ] {
        assert!(keys(&v).contains(&k.to_owned()), "missing {k}: {v}");
    }
    let l = v["length_m"].as_f64().unwrap();
    assert!((v["advance_m"].as_f64().unwrap() / l - 3.0808).abs() < 0.01);
    assert!((v["tactical_diameter_m"].as_f64().unwrap() / l - 3.1183).abs() < 0.01);
    assert_eq!(v["reference_point"], "midship");
    assert!(v["imo"]
        .as_array()
        .unwrap()
        .iter()
        .all(|c| c["pass"] == true));
}

#[test]
fn full_scale_ship_gives_the_same_figures_in_lengths() {
    let model = json(&[
        "manoeuvre",
        "turning",
        "--ship",
        "kvlcc2-l7",
        "--rudder",
        "35",
        "--json",
    ]);
    let ship = json(&[
        "manoeuvre",
        "turning",
        "--ship",
        "kvlcc2",
        "--rudder",
        "35",
        "--json",
    ]);
    let in_l = |v: &Value, k: &str| v[k].as_f64().unwrap() / v["length_m"].as_f64().unwrap();
    assert!((in_l(&model, "advance_m") - in_l(&ship, "advance_m")).abs() < 0.02);
}

#[test]
fn negative_rudder_is_accepted_in_both_spellings() {
    let a = json(&[
        "manoeuvre",
        "turning",
        "--ship",
        "esso-osaka-3m",
        "--rudder",
        "-35",
        "--json",
    ]);
    let b = json(&[
        "manoeuvre",
        "turning",
        "--ship",
        "esso-osaka-3m",
        "--rudder=-35",
        "--json",
    ]);
    assert_eq!(a, b);
    assert_eq!(a["rudder_deg"], -35.0);
    assert!(a["transfer_m"].as_f64().unwrap() > 0.0);
}

#[test]
fn zigzag_stopping_and_speed_json_keys() {
    let z = json(&[
        "manoeuvre",
        "zigzag",
        "--ship",
        "esso-osaka-3m",
        "--rudder",
        "10",
        "--heading",
        "10",
        "--first",
        "port",
        "--json",
    ]);
    for k in [
        "first_overshoot_deg",
        "second_overshoot_deg",
        "initial_turning_time_s",
        "time_to_first_overshoot_s",
        "length_m",
        "approach_speed_mps",
        "rps",
    ] {
        assert!(z[k].is_number(), "zigzag {k}: {z}");
    }
    assert_eq!(z["first"], "port");
    let s = json(&["manoeuvre", "stopping", "--ship", "kvlcc2-l7", "--json"]);
    for k in [
        "track_reach_m",
        "head_reach_m",
        "lateral_deviation_m",
        "stopping_time_s",
        "length_m",
    ] {
        assert!(s[k].is_number(), "stopping {k}: {s}");
    }
    let v = json(&[
        "manoeuvre",
        "speed",
        "--ship",
        "esso-osaka-3m",
        "--rps",
        "10",
        "--json",
    ]);
    assert!((v["speed_mps"].as_f64().unwrap() - 0.35563).abs() < 1e-5);
    let astern = json(&[
        "manoeuvre",
        "speed",
        "--ship",
        "esso-osaka-3m",
        "--rps",
        "-10",
        "--json",
    ]);
    assert!(astern["speed_mps"].as_f64().unwrap() < 0.0);
}

#[test]
fn files_are_written_and_the_svg_is_well_formed() {
    let svg = scratch("turn.svg");
    let csv = scratch("turn.csv");
    let out = wheelhouse(&[
        "manoeuvre",
        "turning",
        "--ship",
        "kvlcc2",
        "--rudder",
        "35",
        "--svg",
        svg.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("IMO advance") && text.contains("PASS"),
        "{text}"
    );
    let doc = std::fs::read_to_string(&svg).unwrap();
    let tree = roxmltree::Document::parse(&doc).expect("valid XML");
    assert_eq!(tree.root_element().tag_name().name(), "svg");
    assert!(
        tree.descendants()
            .filter(|n| n.has_tag_name("polygon"))
            .count()
            >= 10
    );
    let csv_text = std::fs::read_to_string(&csv).unwrap();
    let rows = csv_text.lines().count();
    assert!(csv_text.starts_with("t_s,x_m,y_m,heading_deg"));
    assert!(rows > 1000, "{rows} rows");
    let z = scratch("zigzag.svg");
    assert!(wheelhouse(&[
        "manoeuvre",
        "zigzag",
        "--ship",
        "kvlcc2-l7",
        "--rudder",
        "20",
        "--heading",
        "20",
        "--svg",
        z.to_str().unwrap()
    ])
    .status
    .success());
    roxmltree::Document::parse(&std::fs::read_to_string(&z).unwrap()).expect("valid XML");
}

#[test]
fn bad_input_gets_a_message_and_a_non_zero_exit() {
    for (args, needle) in [
        (
            vec!["manoeuvre", "turning", "--ship", "kvlcc2", "--rudder", "50"],
            "rudder",
        ),
        (
            vec![
                "manoeuvre",
                "turning",
                "--ship",
                "titanic",
                "--rudder",
                "35",
            ],
            "titanic",
        ),
        (
            vec![
                "manoeuvre",
                "turning",
                "--ship",
                "kvlcc2",
                "--rudder",
                "35",
                "--rps",
                "99",
            ],
            "rps",
        ),
        (
            vec![
                "manoeuvre",
                "zigzag",
                "--ship",
                "kvlcc2",
                "--rudder",
                "10",
                "--heading",
                "0",
            ],
            "heading",
        ),
        (
            vec![
                "manoeuvre",
                "stopping",
                "--ship",
                "kvlcc2",
                "--rps-astern",
                "1",
            ],
            "rps-astern",
        ),
        (
            vec!["manoeuvre", "speed", "--ship", "kvlcc2", "--rps", "nan"],
            "rps",
        ),
        (vec!["manoeuvre", "turning", "--ship", "kvlcc2"], "--rudder"),
    ] {
        let out = wheelhouse(&args);
        assert!(!out.status.success(), "{args:?} should fail");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

#[test]
fn a_ship_file_by_path_is_used_and_a_bad_one_is_named() {
    let good = include_str!("../../config/ships/esso-osaka-3m.toml");
    let path = scratch("my-ship.toml");
    std::fs::write(
        &path,
        good.replace("id = \"esso-osaka-3m\"", "id = \"my-ship\""),
    )
    .unwrap();
    let v = json(&[
        "manoeuvre",
        "speed",
        "--ship",
        path.to_str().unwrap(),
        "--rps",
        "10",
        "--json",
    ]);
    assert_eq!(v["ship"], "my-ship");
    let bad = scratch("bad-ship.toml");
    std::fs::write(&bad, good.replace("c_p = -0.359", "c_p = \"steep\"")).unwrap();
    let out = wheelhouse(&[
        "manoeuvre",
        "speed",
        "--ship",
        bad.to_str().unwrap(),
        "--rps",
        "10",
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad-ship.toml") && err.contains("c_p"),
        "{err}"
    );
}

#[test]
fn ships_lists_every_preset() {
    let out = wheelhouse(&["ships", "--json"]);
    assert!(out.status.success());
    let list: Value = serde_json::from_slice(&out.stdout).unwrap();
    let ids: Vec<_> = list
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["id"].as_str().unwrap())
        .collect();
    for id in ["esso-osaka-3m", "esso-osaka", "kvlcc2-l7", "kvlcc2"] {
        assert!(ids.contains(&id), "{ids:?}");
    }
}

#[test]
fn mcap_output_holds_every_step_on_the_server_channels() {
    let path = scratch("turn.mcap");
    let csv = scratch("turn-for-mcap.csv");
    let out = wheelhouse(&[
        "manoeuvre",
        "turning",
        "--ship",
        "esso-osaka-3m",
        "--rudder",
        "35",
        "--mcap",
        path.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let steps = std::fs::read_to_string(&csv).unwrap().lines().count() - 1;
    let bytes = std::fs::read(&path).unwrap();
    let mut states = 0;
    let mut fixes = 0;
    let mut orders = 0;
    let mut last_seq = None;
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let m = message.unwrap();
        match m.channel.topic.as_str() {
            "/ships/esso-osaka-3m/state" => {
                let v: Value = serde_json::from_slice(&m.data).unwrap();
                let seq = v["seq"].as_u64().unwrap();
                assert_eq!(seq, last_seq.map_or(0, |s| s + 1));
                last_seq = Some(seq);
                states += 1;
            }
            "/ships/esso-osaka-3m/location" => fixes += 1,
            "/ships/esso-osaka-3m/helm" => orders += 1,
            _ => {}
        }
    }
    assert_eq!(states, steps);
    assert_eq!(fixes, steps);
    assert_eq!(orders, 1, "the rudder order at t = 0");
    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("a finished file");
    assert!(summary.stats.unwrap().message_count >= (2 * steps) as u64);
}

#[test]
fn the_server_keeps_serving_when_its_stdout_is_closed() {
    use std::io::{BufRead, BufReader};
    let zenoh_port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let mut child = Command::new(env!("CARGO_BIN_EXE_wheelhouse"))
        .args(["serve", "--http", "127.0.0.1:0", "--no-record"])
        .args(["--zenoh-listen", &format!("tcp/127.0.0.1:{zenoh_port}")])
        .current_dir(std::env::temp_dir())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    let addr = loop {
        let line = lines
            .next()
            .expect("the server prints its address")
            .unwrap();
        if let Some(url) = line.trim().strip_prefix("http:") {
            break url
                .trim()
                .trim_start_matches("http://")
                .trim_end_matches("/api/v1")
                .to_owned();
        }
    };
    // Whoever read the server's output goes away: the server's later lines must not kill it.
    drop(lines);
    std::thread::sleep(std::time::Duration::from_millis(500));
    let alive = child.try_wait().unwrap().is_none();
    let mut health = String::new();
    if alive {
        use std::io::{Read, Write};
        let mut s = std::net::TcpStream::connect(&addr).unwrap();
        write!(
            s,
            "GET /health HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n"
        )
        .unwrap();
        s.read_to_string(&mut health).unwrap();
    }
    let _ = child.kill();
    let _ = child.wait();
    assert!(alive, "the server died when its stdout closed");
    assert!(health.starts_with("HTTP/1.1 200"), "{health}");
}

#[test]
fn the_crash_stop_reports_the_engine_reversal_and_the_published_range() {
    let csv = scratch("crash-stop.csv");
    let csv_arg = csv.to_str().unwrap();
    let s = json(&[
        "manoeuvre",
        "stopping",
        "--ship",
        "kvlcc2",
        "--json",
        "--csv",
        csv_arg,
    ]);
    let num = |k: &str| s[k].as_f64().unwrap_or_else(|| panic!("{k}: {s}"));
    let (shaft, firing, stop) = (
        num("shaft_stopped_s"),
        num("astern_firing_s"),
        num("stopping_time_s"),
    );
    assert!(0.0 < shaft && shaft <= firing && firing < stop, "{s}");
    if let Some(full) = s["full_astern_s"].as_f64() {
        assert!(firing < full && full <= stop, "{s}");
    }
    assert!(num("track_reach_at_shaft_stopped_m") < num("track_reach_m"));
    assert!(s["heading_change_deg"].is_number());
    // The shaft's zero crossing is where the recorded revolutions change sign.
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<_> = lines.next().unwrap().split(',').collect();
    let (t_col, rps_col) = (
        header.iter().position(|h| *h == "t_s").unwrap(),
        header.iter().position(|h| *h == "rps").unwrap(),
    );
    let rows: Vec<(f64, f64)> = lines
        .map(|l| {
            let f: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            (f[t_col], f[rps_col])
        })
        .collect();
    let crossing = rows
        .windows(2)
        .find(|w| w[0].1 > 0.0 && w[1].1 <= 0.0)
        .expect("the revolutions reverse");
    assert!(
        crossing[0].0 - 1e-3 <= shaft && shaft <= crossing[1].0 + 1e-3,
        "shaft stopped at {shaft} s, the CSV reverses between {:?}",
        crossing
    );
    // Judged against the published range for large tankers, and saying where it is from.
    let e = &s["experience"];
    assert_eq!(e["head_reach_min_l"], 10.0);
    assert_eq!(e["head_reach_max_l"], 15.0);
    assert!(e["source"].as_str().unwrap().contains("Tani"));
    let head_l = num("head_reach_m") / num("length_m");
    assert_eq!(e["head_reach_l"].as_f64().unwrap(), head_l);
    assert_eq!(
        e["within"].as_bool().unwrap(),
        (10.0..=15.0).contains(&head_l)
    );
    // A model-scale hull has no engine reversal sequence and no such comparison.
    let m = json(&["manoeuvre", "stopping", "--ship", "kvlcc2-l7", "--json"]);
    assert!(m["astern_firing_s"].is_null(), "{m}");
    assert!(m["shaft_stopped_s"].as_f64().unwrap() > 0.0, "{m}");
    assert!(m.get("experience").is_none(), "{m}");
}

#[test]
fn a_turning_circle_in_wind_starts_from_the_steady_approach() {
    let args = [
        "manoeuvre",
        "turning",
        "--ship",
        "kvlcc2",
        "--rudder",
        "35",
        "--wind-speed",
        "15",
        "--wind-from",
        "40",
        "--json",
    ];
    let v = json(&args);
    assert_eq!(v["approach_steady"], true, "{v}");
    // The wind from the starboard bow sets the ship to port: β = atan2(−v, u) > 0.
    let drift = v["approach_drift_deg"].as_f64().unwrap();
    let helm = v["approach_rudder_deg"].as_f64().unwrap();
    assert!(drift > 0.0 && helm != 0.0 && helm.abs() < 35.0, "{v}");
    let mut calm_args = args.to_vec();
    calm_args.extend(["--approach", "calm"]);
    let calm = json(&calm_args);
    assert_eq!(calm["approach_steady"], false, "{calm}");
    assert_eq!(calm["approach_drift_deg"], 0.0);
    assert_eq!(calm["approach_rudder_deg"], 0.0);
    // The steady speed in a bow wind is below the calm one.
    assert!(
        v["approach_speed_mps"].as_f64().unwrap() < calm["approach_speed_mps"].as_f64().unwrap(),
        "{v} {calm}"
    );
}

#[test]
fn without_wind_the_steady_approach_prints_the_calm_approach_json() {
    for kind in [
        vec!["turning", "--rudder", "35"],
        vec!["zigzag", "--rudder", "10", "--heading", "10"],
        vec!["stopping"],
        vec!["speed", "--rps", "-5"],
    ] {
        let mut args = vec!["manoeuvre"];
        args.extend(&kind);
        args.extend([
            "--ship",
            "esso-osaka-3m",
            "--current-speed",
            "0.1",
            "--current-toward",
            "45",
            "--json",
        ]);
        let steady = wheelhouse(&args);
        args.extend(["--approach", "calm"]);
        let calm = wheelhouse(&args);
        assert!(steady.status.success() && calm.status.success(), "{args:?}");
        assert_eq!(steady.stdout, calm.stdout, "{args:?}");
        let v: Value = serde_json::from_slice(&steady.stdout).unwrap();
        assert_eq!(v["approach_steady"], true, "{v}");
        assert_eq!(v["approach_drift_deg"], 0.0, "{v}");
        assert_eq!(v["approach_rudder_deg"], 0.0, "{v}");
        assert!(steady.stderr.is_empty(), "{args:?}");
    }
}

#[test]
fn an_impossible_wind_starts_calm_says_so_and_exits_zero() {
    // (A turning circle from the calm start in that wind never turns 180°: the crash stop
    // still has figures.)
    let out = wheelhouse(&[
        "manoeuvre",
        "stopping",
        "--ship",
        "esso-osaka",
        "--wind-speed",
        "60",
        "--wind-from",
        "90",
        "--json",
    ]);
    assert!(out.status.success());
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["approach_steady"], false, "{v}");
    assert_eq!(v["approach_drift_deg"], 0.0);
    assert_eq!(v["approach_rudder_deg"], 0.0);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no steady approach"), "{err}");
}

#[test]
fn the_speed_test_takes_the_common_options() {
    let csv = scratch("speed.csv");
    let svg = scratch("speed.svg");
    let mcap = scratch("speed.mcap");
    let v = json(&[
        "manoeuvre",
        "speed",
        "--ship",
        "kvlcc2",
        "--dt",
        "0.5",
        "--wind-speed",
        "10",
        "--csv",
        csv.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
        "--mcap",
        mcap.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(v["approach_steady"], true, "{v}");
    // A head wind: no drift, no helm, a lower speed than in calm water.
    assert!(
        v["approach_drift_deg"].as_f64().unwrap().abs() < 1e-9,
        "{v}"
    );
    assert!(
        v["approach_rudder_deg"].as_f64().unwrap().abs() < 1e-9,
        "{v}"
    );
    let calm = json(&["manoeuvre", "speed", "--ship", "kvlcc2", "--json"]);
    assert!(v["speed_mps"].as_f64().unwrap() < calm["speed_mps"].as_f64().unwrap());
    let text = std::fs::read_to_string(&csv).unwrap();
    // Ten lengths at the steady speed, at 0.5 s a step, plus the header and t = 0.
    let u = v["speed_mps"].as_f64().unwrap();
    let steps = (10.0 * v["length_m"].as_f64().unwrap() / u / 0.5).ceil() as usize;
    assert_eq!(text.lines().count(), steps + 2, "{}", &text[..200]);
    let svg_text = std::fs::read_to_string(&svg).unwrap();
    assert!(svg_text.starts_with("<svg") && svg_text.contains("steady"));
    assert!(std::fs::metadata(&mcap).unwrap().len() > 0);
}

#[test]
fn shallow_water_widens_the_turn_and_is_refused_where_it_has_no_model() {
    // KVLCC2, draught 20.8 m: deep water (≥ 4T) is the deep result to the bit, with the
    // depth keys added; at h/T = 1.2 the tactical diameter grows (docs/physics.md §7.4).
    let turn = |depth: Option<&str>| {
        let mut args = vec![
            "manoeuvre",
            "turning",
            "--ship",
            "kvlcc2",
            "--rudder",
            "35",
            "--json",
        ];
        if let Some(d) = depth {
            args.extend(["--depth-m", d]);
        }
        json(&args)
    };
    let deep = turn(None);
    let mut at_4t = turn(Some("83.2"));
    assert_eq!(at_4t["depth_m"], 83.2);
    assert_eq!(at_4t["h_over_t"], 4.0);
    let obj = at_4t.as_object_mut().unwrap();
    obj.remove("depth_m");
    obj.remove("h_over_t");
    assert_eq!(at_4t, deep, "4 x draught is deep water");
    let shallow = turn(Some("24.96"));
    let td = |v: &Value| v["tactical_diameter_m"].as_f64().unwrap();
    assert!(
        td(&shallow) > 1.5 * td(&deep),
        "h/T 1.2: {} m against {} m deep",
        td(&shallow),
        td(&deep)
    );
    // Too shallow for the regressions, and a paper-family ship: refused, naming the option.
    for (ship, depth, says) in [
        ("kvlcc2", "20.0", "1.2"),
        ("kvlcc2", "nan", "1.2"),
        ("esso-osaka", "30", "paper"),
    ] {
        let out = wheelhouse(&[
            "manoeuvre",
            "turning",
            "--ship",
            ship,
            "--rudder",
            "35",
            "--depth-m",
            depth,
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{ship} {depth}");
        assert!(
            err.contains("--depth-m") && err.contains(says),
            "{ship} {depth}: {err}"
        );
    }
}
