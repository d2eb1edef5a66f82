//! `wheelhouse bench server`'s received states, as a user runs the bench: with the binary
//! frames they are counted by tick (`states_received_ratio` to 4 decimals, with
//! `states_missing` and `ticks_counted`, docs/performance.md), with JSON by rate.
//!
//! A small fleet for two seconds: the figures must agree with each other, whatever the
//! machine's load (no timing is asserted).

use std::process::Command;

use serde_json::Value;
use wheelhouse_tests::{binary, scratch_dir};

fn bench(subscribe: &str) -> Value {
    let dir = scratch_dir("bench_server", subscribe);
    std::fs::create_dir_all(&dir).unwrap();
    let out = Command::new(binary())
        .args([
            "bench",
            "server",
            "--ships",
            "20",
            "--hz",
            "10",
            "--seconds",
            "2",
        ])
        .args(["--subscribe", subscribe, "--json", "--record-dir"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "bench server failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let _ = std::fs::remove_dir_all(&dir);
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

#[test]
fn the_binary_subscriber_counts_the_windows_ticks_exactly() {
    let figures = bench("binary");
    let ticks = figures["ticks_counted"].as_u64().expect("ticks_counted");
    let missing = figures["states_missing"].as_u64().expect("states_missing");
    let run = figures["ticks_run"].as_u64().unwrap();
    assert!(
        ticks >= 10 && ticks <= run,
        "{ticks} ticks counted of {run} run"
    );
    let expected = 20 * ticks;
    assert!(missing <= expected, "{missing} missing of {expected}");
    let ratio = figures["states_received_ratio"].as_f64().unwrap();
    let exact = (expected - missing) as f64 / expected as f64;
    assert!(
        (ratio - exact).abs() < 1e-4,
        "ratio {ratio} against {exact} from the counts"
    );
}

#[test]
fn the_json_subscriber_has_no_tick_count() {
    let figures = bench("json");
    assert_eq!(figures["subscribe"], "json");
    assert!(figures["states_missing"].is_null(), "{figures}");
    assert!(figures["ticks_counted"].is_null(), "{figures}");
    assert!(figures["states_received_ratio"].as_f64().unwrap() > 0.0);
}
