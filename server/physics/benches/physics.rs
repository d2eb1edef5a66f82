//! Criterion benchmarks of the physics: one RK4 step of each built-in model, and one step
//! of a 10 000-ship fleet on one thread and on every core.
//!
//! Run with `cargo bench -p wheelhouse-physics`. Figures are per ship-step; compare ratios
//! and medians, the build machines are shared and noisy.

use std::hint::black_box;
use std::sync::Arc;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use wheelhouse_physics::equilibrium::steady_surge_speed;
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
    let mut group = c.benchmark_group("rk4_step");
    group.throughput(Throughput::Elements(1));
    for (id, text) in PRESETS {
        let m = model(text);
        let (s, ctl) = turning_state(&m);
        group.bench_function(id, |b| {
            b.iter(|| rk4_step(&m, black_box(&s), &ctl, &Environment::CALM, DEFAULT_DT_S))
        });
    }
    group.finish();
}

fn fleet_of(n: usize) -> Fleet {
    let models: Vec<_> = PRESETS.iter().map(|(_, t)| model(t)).collect();
    let mut fleet = Fleet::default();
    for i in 0..n {
        let m = models[i % models.len()].clone();
        let (s, c) = turning_state(&m);
        fleet.push(m, s, c);
    }
    fleet
}

fn fleet_step(c: &mut Criterion) {
    const SHIPS: usize = 10_000;
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut group = c.benchmark_group("fleet_10000");
    group.throughput(Throughput::Elements(SHIPS as u64));
    group.sample_size(30);
    for t in [1, threads] {
        group.bench_function(format!("threads_{t}"), |b| {
            b.iter_batched_ref(
                || fleet_of(SHIPS),
                |f| step_fleet(f, &Environment::CALM, DEFAULT_DT_S, 1, t),
                BatchSize::LargeInput,
            )
        });
    }
    group.finish();
}

criterion_group!(benches, single_step, fleet_step);
criterion_main!(benches);
