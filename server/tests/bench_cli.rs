//! `wheelhouse bench` at a tiny size, as a user runs it: every contract JSON key is there
//! and the figures are sane and consistent with each other. Speeds are not asserted here
//! (a debug build on a shared machine): the release figures are in docs/performance.md.

use std::process::{Command, Output};

use serde_json::Value;

fn wheelhouse(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_wheelhouse"))
        .args(args)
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
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text.lines().count(), 1, "one JSON line: {text}");
    serde_json::from_str(&text).expect("one JSON object on stdout")
}

fn num(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} missing or not a number: {v}"))
}

fn assert_close(a: f64, b: f64, rel: f64, what: &str) {
    assert!(
        (a - b).abs() <= rel * b.abs(),
        "{what}: {a} is not within {rel} of {b}"
    );
}

#[test]
fn physics_bench_keys_and_consistency() {
    let v = json(&[
        "bench",
        "physics",
        "--ships",
        "100",
        "--steps",
        "50",
        "--threads",
        "1",
        "--json",
    ]);
    for k in ["ship_steps_per_s", "ns_per_ship_step", "threads"] {
        assert!(v.get(k).is_some(), "missing {k}: {v}");
    }
    assert_eq!(v["threads"], 1);
    assert_eq!(v["ship"], "kvlcc2");
    let rate = num(&v, "ship_steps_per_s");
    let ns = num(&v, "ns_per_ship_step");
    assert!(rate > 1e3 && ns > 0.0, "{v}");
    assert_close(rate * ns, 1e9, 0.01, "ns_per_ship_step × ship_steps_per_s");
    // 5000 ship-steps over the measured wall time.
    assert_close(
        5000.0 / num(&v, "wall_s"),
        rate,
        0.05,
        "rate from wall time",
    );

    let v = json(&[
        "bench",
        "physics",
        "--ship",
        "esso-osaka-3m",
        "--ships",
        "100",
        "--steps",
        "20",
        "--threads",
        "2",
        "--json",
    ]);
    assert_eq!(v["threads"], 2);
    assert_close(
        num(&v, "ship_steps_per_s") * num(&v, "ns_per_ship_step"),
        2e9,
        0.01,
        "two threads",
    );
}

#[test]
fn server_bench_keys_and_consistency() {
    // Enough ships that each busy thread uses many of the kernel's 10 ms CPU ticks in the
    // window (`threads_us_per_ship_tick` is read from /proc/self/task/*/stat): at 20
    // ships a thread's CPU could fall below one tick and read as none.
    let (ships, hz, seconds) = (300.0, 10.0, 2.0);
    let v = json(&[
        "bench",
        "server",
        "--ships",
        "300",
        "--hz",
        "10",
        "--seconds",
        "2",
        "--warmup",
        "0.5",
        "--profile-stages",
        "--json",
    ]);
    for k in [
        "ships",
        "hz",
        "seconds",
        "ticks_run",
        "ticks_late",
        "tick_lateness_p50_ms",
        "tick_lateness_p99_ms",
        "tick_lateness_max_ms",
        "states_recorded_per_s",
        "states_received_per_s",
        "mcap_bytes_per_state",
        "cpu_percent",
        "peak_rss_mb",
        "rss_growth_mb",
        "startup_ms",
        "subscriber_ready_s",
        "subscriber_ships_seen",
    ] {
        assert!(v.get(k).is_some(), "missing {k}: {v}");
    }
    assert_eq!(num(&v, "ships"), ships);
    assert_eq!(num(&v, "hz"), hz);
    let window = num(&v, "seconds");
    assert!(window >= seconds && window < seconds + 1.0, "{v}");
    let ticks = num(&v, "ticks_run");
    assert!(
        (ticks - hz * window).abs() <= 2.0,
        "ticks_run ≈ hz × seconds: {v}"
    );
    assert!(num(&v, "ticks_late") <= ticks);
    let (p50, p99, max) = (
        num(&v, "tick_lateness_p50_ms"),
        num(&v, "tick_lateness_p99_ms"),
        num(&v, "tick_lateness_max_ms"),
    );
    assert!(0.0 <= p50 && p50 <= p99 && p99 <= max, "{v}");
    // Every tick's frame is recorded, and the subscriber gets (nearly) every state.
    assert_close(
        num(&v, "states_recorded_per_s"),
        ships * hz,
        0.25,
        "recorded",
    );
    assert_close(
        num(&v, "states_received_per_s"),
        ships * hz,
        0.25,
        "received",
    );
    let per_state = num(&v, "mcap_bytes_per_state");
    assert!(per_state > 10.0 && per_state < 5000.0, "{v}");
    assert!(num(&v, "cpu_percent") > 0.0 && num(&v, "cpu_percent") < 100.0 * 64.0);
    assert!(num(&v, "peak_rss_mb") > 1.0);
    assert!(num(&v, "rss_growth_mb").abs() < num(&v, "peak_rss_mb"));
    assert!(num(&v, "startup_ms") > 0.0);
    assert_eq!(num(&v, "subscriber_ships_seen"), ships, "{v}");
    assert!(num(&v, "subscriber_ready_s") > 0.0, "{v}");
    // --profile-stages: every stage had work in the window, and the rest is finite.
    let stages = &v["stages_us_per_ship_tick"];
    for k in [
        "physics",
        "contacts",
        "snapshot",
        "serialise",
        "zenoh",
        "mcap",
    ] {
        let us = stages[k].as_f64().unwrap_or(-1.0);
        assert!(us >= 0.0, "stage {k}: {v}");
    }
    for k in ["physics", "snapshot", "serialise", "zenoh", "mcap"] {
        assert!(
            stages[k].as_f64().unwrap() > 0.0,
            "stage {k} did no work: {v}"
        );
    }
    assert!(stages["other"].as_f64().is_some_and(f64::is_finite), "{v}");
    // And the threads' CPU, by name: some thread worked, each figure positive.
    let threads = v["threads_us_per_ship_tick"]
        .as_object()
        .expect("threads figures");
    assert!(!threads.is_empty(), "{v}");
    for (name, us) in threads {
        assert!(us.as_f64().is_some_and(|us| us > 0.0), "thread {name}: {v}");
    }
}

#[test]
fn latency_bench_keys_and_consistency() {
    let v = json(&[
        "bench", "latency", "--ships", "3", "--hz", "10", "--orders", "10", "--warmup", "0.2",
        "--json",
    ]);
    for k in [
        "helm_latency_p50_ms",
        "helm_latency_p99_ms",
        "excess_over_tick_p99_ms",
    ] {
        assert!(v.get(k).is_some(), "missing {k}: {v}");
    }
    let (p50, p99) = (
        num(&v, "helm_latency_p50_ms"),
        num(&v, "helm_latency_p99_ms"),
    );
    assert!(0.0 < p50 && p50 <= p99, "{v}");
    let excess = num(&v, "excess_over_tick_p99_ms");
    assert!(excess >= 0.0 && excess <= p99, "{v}");
    assert!(
        num(&v, "excess_over_first_boundary_p99_ms") >= excess,
        "{v}"
    );
    assert!(num(&v, "missed_tick_orders") <= num(&v, "orders"), "{v}");
    // An order waits at most one period for its tick, or two when it just missed one.
    assert!(
        num(&v, "tick_wait_max_ms") <= 3.0 * num(&v, "period_ms"),
        "{v}"
    );
}

#[test]
fn startup_bench_times_a_real_start() {
    let v = json(&["bench", "startup", "--runs", "1", "--json"]);
    let ms = num(&v, "startup_ms");
    assert!(ms > 0.0 && ms < 60_000.0, "{v}");
    assert_eq!(v["runs"], 1);
}

#[test]
fn bad_arguments_are_clear_errors() {
    for (args, needle) in [
        (
            vec!["bench", "physics", "--ships", "0", "--steps", "1"],
            "--ships",
        ),
        (
            vec![
                "bench", "physics", "--ships", "1", "--steps", "1", "--ship", "nope",
            ],
            "--ship",
        ),
        (vec!["bench", "server", "--ships", "5", "--hz", "7"], "--hz"),
        (
            vec!["bench", "server", "--ships", "5", "--compression", "gzip"],
            "--compression",
        ),
        (
            vec!["bench", "server", "--ships", "5", "--seconds=-1"],
            "--seconds",
        ),
        (vec!["bench", "latency", "--orders", "0"], "--orders"),
        (vec!["bench", "growth", "--ships", "10,0"], "--ships"),
    ] {
        let out = wheelhouse(&args);
        assert!(!out.status.success(), "{args:?} succeeded");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

#[test]
fn help_says_the_search_is_bounded() {
    let out = wheelhouse(&["bench", "server", "--help"]);
    let help = String::from_utf8_lossy(&out.stdout);
    assert!(
        help.contains("--find-max") && help.contains("bounded"),
        "{help}"
    );
}
