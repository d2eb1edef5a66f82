//! The recorded-bits contract, one committed recording per simulation version
//! (`tests/fixtures/README.md`).
//!
//! - `sim-v4/session.mcap`, recorded by this version's server on a channel (25 m of water
//!   and a bank line, so the bank effect and the ship–ship interaction act, with the tug
//!   placed where the interaction takes its coarser quadrature rules); `sim-v3/session.mcap`,
//!   recorded by version 3 on a chart without banks (which version 4 did not change); and
//!   `sim-v2/session.mcap`, recorded by version 2 without a chart (which neither 3 nor 4
//!   changed): each must re-simulate bit for bit with the counts its `expected.json` holds
//!   (written when it was recorded). A change to the physics, the maths behind a recorded
//!   value, the session's order of operations or the exact-action records that moves one
//!   bit of one state fails here, whatever the other tests say — and then needs
//!   sim_version 5 and a new fixture.
//! - `sim-v1/session.mcap` was made by the physics before sim_version 2 (the platform's
//!   maths library, the fixed-scale tangent plane): this build cannot reproduce its bits
//!   and must say so, exit 2 naming both versions, rather than report a difference.

use std::path::PathBuf;
use std::process::Command;

fn fixture(version: u32, file: &str) -> PathBuf {
    PathBuf::from(format!(
        "{}/fixtures/sim-v{version}/{file}",
        env!("CARGO_MANIFEST_DIR")
    ))
}

/// `replay --verify [--json] FILE`: exit code, stdout, stderr.
fn verify(path: &PathBuf, json: bool) -> (i32, String, String) {
    let mut command = Command::new(wheelhouse_tests::binary());
    command.args(["replay", "--verify"]);
    if json {
        command.arg("--json");
    }
    let out = command.arg(path).output().unwrap();
    (
        out.status.code().expect("exited, not killed"),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The versions whose fixture this build still verifies bit for bit: 4; 3, whose chart had
/// no banks (version 4 moved only what banks give rise to); and 2, whose session had no
/// chart (version 3 moved only what a chart gives rise to).
const VERIFIED: [u32; 3] = [2, 3, 4];

#[test]
fn the_sim_v2_v3_and_v4_recordings_verify_bit_for_bit() {
    for version in VERIFIED {
        let (code, stdout, stderr) = verify(&fixture(version, "session.mcap"), false);
        assert_eq!(code, 0, "v{version} stdout:\n{stdout}\nstderr:\n{stderr}");
        assert!(
            stdout.contains("identical: every recorded state reproduced bit for bit"),
            "v{version}: {stdout}"
        );
    }
}

#[test]
fn the_sim_v3_recording_sails_on_a_chart_where_the_depth_acts() {
    // The v3 fixture's session put a chart of 30 m of water (kvlcc2's h/T 1.44) before
    // its orders: its bits are those of the shallow-water coefficients.
    let rec = wheelhouse::replay::read::Recorded::open(&fixture(3, "session.mcap")).unwrap();
    assert!(
        rec.attachments
            .iter()
            .any(|a| wheelhouse::recorder::chart_attachment_tick(&a.name).is_some()),
        "no chart in the v3 fixture"
    );
    assert_eq!(rec.session().unwrap()["sim_version"], "3");
}

#[test]
fn the_sim_v4_recording_sails_on_a_channel_where_the_ships_interact() {
    // The v4 fixture's chart has a bank line, so the bank effect and the ship–ship
    // interaction act; its tug starts 250 m abeam of kvlcc2 (0.78 of kvlcc2's length, 36
    // of the tug's), where both hulls take a coarser quadrature rule than the fine one.
    let rec = wheelhouse::replay::read::Recorded::open(&fixture(4, "session.mcap")).unwrap();
    let chart = rec
        .attachments
        .iter()
        .find(|a| wheelhouse::recorder::chart_attachment_tick(&a.name).is_some())
        .expect("no chart in the v4 fixture");
    let doc =
        wheelhouse::chart::ChartDoc::parse(std::str::from_utf8(&chart.data).unwrap()).unwrap();
    assert!(doc
        .features
        .iter()
        .any(|f| f.kind == wheelhouse::chart::FeatureKind::Bank));
    assert_eq!(rec.session().unwrap()["sim_version"], "4");
}

#[test]
fn the_sim_v2_v3_and_v4_verification_reports_have_the_recorded_counts() {
    for version in VERIFIED {
        counts_match(version);
    }
}

fn counts_match(version: u32) {
    // What the session held when it was recorded (record.sh wrote it from the recording
    // server's own build): were the file read only in part, or a later change made verify
    // skip some of its inputs, these would differ.
    let expected: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(fixture(version, "expected.json")).expect("expected.json"),
    )
    .unwrap();
    let (code, stdout, stderr) = verify(&fixture(version, "session.mcap"), true);
    assert_eq!(code, 0, "stdout:\n{stdout}\nstderr:\n{stderr}");
    let report: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert!(report["first_difference"].is_null(), "{report}");
    let keys = expected.as_object().expect("an object");
    assert!(
        keys.contains_key("states_compared") && keys.len() >= 5,
        "{expected}"
    );
    for (key, want) in keys {
        assert_eq!(&report[key], want, "{key} in {report}");
    }
}

#[test]
fn the_sim_v1_recording_is_refused_naming_both_versions() {
    let (code, stdout, stderr) = verify(&fixture(1, "session.mcap"), false);
    assert_eq!(code, 2, "stdout:\n{stdout}\nstderr:\n{stderr}");
    assert!(
        stderr.contains("sim_version 1")
            && stderr.contains(&format!(
                "sim_version {}",
                wheelhouse::sim::version::SIM_VERSION
            )),
        "{stderr}"
    );
    assert!(!stdout.contains("identical"), "{stdout}");
}

#[test]
fn every_lane_code_reproduces_the_v2_v3_and_v4_recordings() {
    for version in VERIFIED {
        every_lane_code(version);
    }
}

fn every_lane_code(version: u32) {
    // The physics steps eight ships at a time with a copy compiled for AVX-512 where the
    // CPU has it, four at a time with a copy for AVX2 where it has that, and with a
    // portable (SSE2) copy elsewhere. Each must give the recorded bits (made before the
    // AVX-512 copy existed): WHEELHOUSE_LANE_CODE picks one for the whole re-simulation.
    let path = fixture(version, "session.mcap");
    let mut codes = vec!["portable"];
    if std::arch::is_x86_feature_detected!("avx2") {
        codes.push("avx2");
    } else if std::env::var_os("CI").is_some() {
        panic!("this CPU has no AVX2: the AVX2 copy of the physics step cannot be checked");
    } else {
        eprintln!("fixture: SKIPPED the AVX2 half: this CPU has no AVX2");
    }
    // The server's own test of the CPU, the one that accepts or refuses `avx512`.
    if wheelhouse::physics::lanes::cpu::cpu_has_avx512() {
        codes.push("avx512");
    } else {
        // The one hardware condition allowed: the copy cannot run here, and this says so.
        println!("fixture: this CPU has no AVX-512: the avx512 lane code is not verified here");
    }
    for code in codes {
        let out = Command::new(wheelhouse_tests::binary())
            .env("WHEELHOUSE_LANE_CODE", code)
            .args(["replay", "--verify", "--json"])
            .arg(&path)
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "{code}: {}\n{stdout}\n{}",
            out.status,
            String::from_utf8_lossy(&out.stderr)
        );
        let report: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        assert_eq!(report["lane_code"], code, "{report}");
        assert!(report["first_difference"].is_null(), "{report}");
        assert!(report["states_compared"].as_u64().unwrap() > 0, "{report}");
    }
    // A value it does not know is refused, not ignored.
    let out = Command::new(wheelhouse_tests::binary())
        .env("WHEELHOUSE_LANE_CODE", "sse9")
        .args(["replay", "--verify"])
        .arg(&path)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("WHEELHOUSE_LANE_CODE"));
}
