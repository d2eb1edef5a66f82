//! Criterion benchmarks of the physics: one RK4 step of each built-in model (the ship alone
//! in a padded lane group, as the simulation runs it, and the old scalar integrator kept in
//! `reference`), and one step of a 10 000-ship fleet of each model and of all four mixed,
//! on one and two threads, against the scalar integrator ship after ship.
//!
//! And the ship–ship interaction of one pair of KVLCC2s, deep and at h/T 1.2, side by side
//! (16 nodes a ship), 0.8 L apart (8) and 1.5 L apart (6): what each quadrature rule costs.
//!
//! Run with `cargo bench -p wheelhouse-physics`. Figures are per ship-step; compare ratios
//! and medians, the build machines are shared and noisy. The lane code this CPU runs
//! (`avx512`, `avx2` or `portable`, see `cpu::lane_code`) is printed first.

use std::hint::black_box;
use std::sync::Arc;

use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use wheelhouse_physics::equilibrium::steady_surge_speed;
use wheelhouse_physics::reference;
use wheelhouse_physics::{
    rk4_step, step_fleet, Controls, Environment, Fleet, ShipModel, ShipSpec, ShipState,
    DEFAULT_DT_S,
};

const PRESETS: [(&str, &str); 4] = [
    (
        "esso-osaka-3m",
        include_str!("../../../config/ships/esso-osaka-3m.toml"),
    ),
    (
        "esso-osaka",
        include_str!("../../../config/ships/esso-osaka.toml"),
    ),
    (
        "kvlcc2-l7",
        include_str!("../../../config/ships/kvlcc2-l7.toml"),
    ),
    ("kvlcc2", include_str!("../../../config/ships/kvlcc2.toml")),
];

fn model(text: &str) -> Arc<ShipModel> {
    let spec: ShipSpec = toml_spec(text);
    Arc::new(ShipModel::new(spec).expect("preset is valid"))
}

/// The presets are TOML; the physics crate has no TOML parser of its own, so the bench
/// reads them through serde's `toml` support from the dev build of the workspace.
fn toml_spec(text: &str) -> ShipSpec {
    toml::from_str(text).expect("preset parses")
}

/// A ship in a steady 20° turn: every force term is live, as in a real session.
fn turning_state(m: &ShipModel) -> (ShipState, Controls) {
    let rps = m.spec.approach.rps;
    let u = steady_surge_speed(m, rps);
    let state = ShipState {
        u_mps: 0.8 * u,
        v_mps: -0.05 * u,
        r_radps: 0.3 * u / m.length_m(),
        rudder_rad: 20f64.to_radians(),
        rps,
        ..ShipState::default()
    };
    let controls = Controls {
        rudder_order_rad: 20f64.to_radians(),
        rps_order: rps,
    };
    (state, controls)
}

fn single_step(c: &mut Criterion) {
    eprintln!("lane code: {}", wheelhouse_physics::lanes::cpu::lane_code());
    let mut group = c.benchmark_group("rk4_step");
    group.throughput(Throughput::Elements(1));
    group.measurement_time(Duration::from_secs(3));
    group.warm_up_time(Duration::from_secs(1));
    for (id, text) in PRESETS {
        let m = model(text);
        let (s, ctl) = turning_state(&m);
        // The production path: the ship alone in a padded lane group.
        group.bench_function(id, |b| {
            b.iter(|| rk4_step(&m, black_box(&s), &ctl, &Environment::CALM, DEFAULT_DT_S))
        });
        // The old scalar integrator, kept as the reference: the baseline of the ratios.
        group.bench_function(format!("{id}/scalar_reference"), |b| {
            b.iter(|| {
                reference::rk4_step(&m, black_box(&s), &ctl, &Environment::CALM, DEFAULT_DT_S)
            })
        });
    }
    group.finish();
}

const SHIPS: usize = 10_000;

fn fleet_of(models: &[Arc<ShipModel>], n: usize) -> Fleet {
    let mut fleet = Fleet::default();
    for i in 0..n {
        let m = models[i % models.len()].clone();
        let (s, c) = turning_state(&m);
        fleet.push(m, s, c);
    }
    fleet
}

/// 10 000 ships of one model (and of all four, interleaved, so that every lane group
/// gathers its constants), one RK4 step per iteration; criterion's element rate is ship-
/// steps per second. The fleet carries on turning from iteration to iteration.
fn fleet_step(c: &mut Criterion) {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut group = c.benchmark_group("fleet_10000");
    group.throughput(Throughput::Elements(SHIPS as u64));
    group.sample_size(30);
    group.measurement_time(Duration::from_secs(3));
    group.warm_up_time(Duration::from_secs(1));
    let mut cases: Vec<(String, Vec<Arc<ShipModel>>)> = PRESETS
        .iter()
        .map(|(id, t)| (id.to_string(), vec![model(t)]))
        .collect();
    cases.push((
        "mixed".into(),
        PRESETS.iter().map(|(_, t)| model(t)).collect(),
    ));
    for (id, models) in &cases {
        let mut thread_counts = vec![1, 2];
        if threads > 2 {
            thread_counts.push(threads);
        }
        for t in thread_counts {
            let mut fleet = fleet_of(models, SHIPS);
            group.bench_function(format!("{id}/threads_{t}"), |b| {
                b.iter(|| step_fleet(&mut fleet, &Environment::CALM, DEFAULT_DT_S, 1, t))
            });
        }
        // The old path: the scalar integrator ship after ship, one thread.
        let mut fleet = fleet_of(models, SHIPS);
        group.bench_function(format!("{id}/scalar_reference"), |b| {
            b.iter(|| {
                for i in 0..fleet.len() {
                    let next = reference::rk4_step(
                        &fleet.models[i],
                        &fleet.states[i],
                        &fleet.controls[i],
                        &Environment::CALM,
                        DEFAULT_DT_S,
                    );
                    fleet.states[i] = next.expect("finite");
                }
            })
        });
    }
    group.finish();
}

fn interaction_pair(c: &mut Criterion) {
    use wheelhouse_physics::interaction::{interaction_force, ShipMotion, SlenderHull};
    let hull = SlenderHull::new(320.0, 58.0, 20.8, 312_600.0 / (320.0 * 58.0 * 20.8));
    let own = ShipMotion {
        u_mps: 3.0,
        ..ShipMotion::default()
    };
    let mut group = c.benchmark_group("interaction pair");
    // Gaps between the centrelines (beams apart: 1.2 B; 0.8 L; 1.5 L), ship 2 abeam.
    for (gap, name) in [
        (69.6, "side by side"),
        (256.0, "0.8 L apart"),
        (480.0, "1.5 L apart"),
    ] {
        for (depth, water) in [(None, "deep"), (Some(1.2 * 20.8), "h/T 1.2")] {
            let other = ShipMotion {
                x_m: 100.0,
                y_m: gap,
                u_mps: 4.0,
                ..ShipMotion::default()
            };
            group.bench_function(format!("{name}, {water}"), |b| {
                b.iter(|| {
                    black_box(interaction_force(
                        black_box(&own),
                        &hull,
                        black_box(&other),
                        &hull,
                        depth,
                        1025.0,
                    ))
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, single_step, fleet_step, interaction_pair);
criterion_main!(benches);
