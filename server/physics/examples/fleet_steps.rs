//! A fixed amount of fleet stepping, for instruction counts under callgrind (which are
//! not disturbed by other load on the machine) and for `perf`.
//!
//! `cargo run --release -p wheelhouse-physics --example fleet_steps -- SHIP SHIPS STEPS [batched|scalar|portable]`
//! steps SHIPS ships of preset SHIP (a file of `config/ships`) in a steady 20° turn by
//! STEPS RK4 steps on one thread, through the production fleet step or, with `scalar`,
//! the scalar reference ship after ship, or, with `portable`, the portable copy of the
//! lane step (what a CPU without AVX2 runs) four ships at a time. Divide the instruction count of
//! `step_fleet`/`reference::rk4_step` (inclusive) by SHIPS × STEPS for instructions per
//! ship-step.

use std::hint::black_box;
use std::sync::Arc;

use wheelhouse_physics::equilibrium::steady_surge_speed;
use wheelhouse_physics::lanes::batch::EnvLanes;
use wheelhouse_physics::lanes::batch_step::{rk4_lanes_portable, ControlLanes, StateLanes};
use wheelhouse_physics::lanes::shaft::EngineLanes;
use wheelhouse_physics::reference;
use wheelhouse_physics::{
    step_fleet, Controls, Environment, Fleet, ShipModel, ShipState, DEFAULT_DT_S,
};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 3 {
        eprintln!("usage: fleet_steps SHIP SHIPS STEPS [batched|scalar]");
        std::process::exit(2);
    }
    let path = format!(
        "{}/../../config/ships/{}.toml",
        env!("CARGO_MANIFEST_DIR"),
        args[0]
    );
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        eprintln!("{path}: {e}");
        std::process::exit(2)
    });
    let spec = toml::from_str(&text).expect("preset parses");
    let model = Arc::new(ShipModel::new(spec).expect("preset is valid"));
    let ships: usize = args[1].parse().expect("SHIPS: a count");
    let steps: u32 = args[2].parse().expect("STEPS: a count");
    let mode = args.get(3).map_or("batched", String::as_str);
    if !["batched", "scalar", "portable"].contains(&mode) {
        eprintln!("mode {mode}: batched, scalar or portable");
        std::process::exit(2)
    }
    let rps = model.spec.approach.rps;
    let u = steady_surge_speed(&model, rps);
    let state = ShipState {
        u_mps: 0.8 * u,
        v_mps: -0.05 * u,
        r_radps: 0.3 * u / model.length_m(),
        rudder_rad: 20f64.to_radians(),
        rps,
        ..ShipState::default()
    };
    let controls = Controls {
        rudder_order_rad: 20f64.to_radians(),
        rps_order: rps,
    };
    let mut fleet = Fleet::default();
    for _ in 0..ships {
        fleet.push(model.clone(), state, controls);
    }
    let env = Environment::CALM;
    let cpu0 = thread_cpu_ns();
    let t0 = std::time::Instant::now();
    if mode == "portable" {
        let env_l = EnvLanes::splat(&env);
        for _ in 0..steps {
            for g in (0..ships).step_by(4) {
                let idx: [usize; 4] = std::array::from_fn(|j| (g + j).min(ships - 1));
                let s = StateLanes::gather(idx.map(|i| &fleet.states[i]));
                let mut phases = idx.map(|i| fleet.states[i].engine);
                let c = ControlLanes::gather(idx.map(|i| &fleet.controls[i]));
                // The engine's phase, for a model with one (docs/engine.md).
                let e = EngineLanes::prepare(
                    model.lanes().engine.as_ref(),
                    [model.spec.engine.as_ref(); 4],
                    &mut phases,
                    *c.rps_order.as_array(),
                    *s.rps.as_array(),
                    DEFAULT_DT_S,
                );
                let (next, _) =
                    rk4_lanes_portable(model.lanes(), &s, &c, &env_l, e.as_ref(), DEFAULT_DT_S);
                for (j, &i) in idx.iter().enumerate() {
                    fleet.states[i] = next.lane(j, phases[j]);
                }
            }
        }
    } else if mode == "scalar" {
        for _ in 0..steps {
            for i in 0..fleet.len() {
                fleet.states[i] = reference::rk4_step(
                    &fleet.models[i],
                    &fleet.states[i],
                    &fleet.controls[i],
                    &env,
                    DEFAULT_DT_S,
                )
                .expect("finite");
            }
        }
    } else {
        for _ in 0..steps {
            step_fleet(&mut fleet, &env, DEFAULT_DT_S, 1, 1);
        }
    }
    let wall = t0.elapsed().as_secs_f64();
    let cpu = thread_cpu_ns().zip(cpu0).map(|(b, a)| b - a);
    black_box(&fleet.states);
    let s = &fleet.states[0];
    let ship_steps = ships as f64 * f64::from(steps);
    println!(
        "{} {} ships x {steps} steps: {:.1} ns per ship-step (wall), {} ns on the CPU; ship 0 at x={:?} y={:?} psi={:?}",
        mode,
        ships,
        wall * 1e9 / ship_steps,
        cpu.map_or("?".into(), |c| format!("{:.1}", c as f64 / ship_steps)),
        s.x_m,
        s.y_m,
        s.psi_rad
    );
}

/// This thread's time on a CPU, ns (Linux schedstat): on a loaded machine the wall time
/// counts the waits for a core, this does not.
fn thread_cpu_ns() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    text.split_whitespace().next()?.parse().ok()
}
