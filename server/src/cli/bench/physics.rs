//! `wheelhouse bench physics`: how many ship-steps per second the fleet step does.
//!
//! It drives the physics crate's own [`step_fleet`] on a [`Fleet`] of identical ships in
//! a steady 20° turn (every force term live, as in a session), one RK4 step per call as a
//! session at 20 steps per second makes them, so thread start-up per call is counted.
//! `ns_per_ship_step` is thread-time: wall time × threads ÷ ship-steps, so
//! `ns_per_ship_step × ship_steps_per_s = 1e9 × threads`; `cpu_ns_per_ship_step` is the
//! process CPU time actually used, which shows whether every thread was busy (on a
//! shared machine it is also the figure least disturbed by other load). `threads_used`
//! is what the fleet step really ran: it takes one thread per 512 ships at most.
//! `lane_code` names the copy of the step this CPU runs (`avx512`, sixteen ships at a
//! time; `avx2`, eight; `portable`, four; the same bits whichever; `WHEELHOUSE_LANE_CODE`
//! picks a lesser one).
//!
//! With `--reference`, the same fleet is then stepped as many times by the scalar
//! reference integrator, ship after ship on one thread, and the figures of both come
//! from the same run: `reference_ns_per_ship_step` (wall, one thread),
//! `reference_cpu_ns_per_ship_step` and `speedup_vs_reference` (reference ÷ batched
//! thread-time per ship-step, both from wall time: the CPU times come from 10 ms ticks
//! and are only meaningful for runs of a second or more).

use std::time::Instant;

use anyhow::bail;
use serde_json::json;

use super::measure::{cpu_seconds, print, r3};
use crate::physics::equilibrium::steady_surge_speed;
use crate::physics::lanes::cpu::lane_code;
use crate::physics::{
    reference, step_fleet, threads_used, Controls, Environment, Fleet, ShipState, DEFAULT_DT_S,
};
use crate::ships::ShipRegistry;

#[derive(Debug, Clone, clap::Args)]
pub struct PhysicsArgs {
    /// Ship model id.
    #[arg(long, value_name = "ID", default_value = "kvlcc2")]
    pub ship: String,
    /// Ships in the fleet.
    #[arg(long, value_name = "N")]
    pub ships: usize,
    /// Fleet steps to time (each one RK4 step of every ship).
    #[arg(long, value_name = "M")]
    pub steps: u32,
    /// Threads stepping the fleet; default: one per CPU.
    #[arg(long, value_name = "T")]
    pub threads: Option<usize>,
    /// One JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Also time the scalar reference integrator on the same fleet (one thread).
    #[arg(long)]
    pub reference: bool,
}

pub fn run(args: PhysicsArgs) -> anyhow::Result<()> {
    if args.ships == 0 {
        bail!("--ships: must be at least 1");
    }
    if args.steps == 0 {
        bail!("--steps: must be at least 1");
    }
    let threads = match args.threads {
        Some(0) => bail!("--threads: must be at least 1"),
        Some(t) => t,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let model = ShipRegistry::builtin()
        .resolve(&args.ship)
        .map_err(|e| anyhow::anyhow!("--ship: {e}"))?;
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
    for _ in 0..args.ships {
        fleet.push(model.clone(), state, controls);
    }
    let env = Environment::CALM;
    // One untimed step: page faults and caches are not the physics' cost.
    step_fleet(&mut fleet, &env, DEFAULT_DT_S, 1, threads);
    let cpu0 = cpu_seconds()?;
    let t0 = Instant::now();
    for _ in 0..args.steps {
        step_fleet(&mut fleet, &env, DEFAULT_DT_S, 1, threads);
    }
    let wall = t0.elapsed().as_secs_f64();
    let cpu = cpu_seconds()? - cpu0;
    let frozen = fleet.frozen.iter().filter(|f| **f).count();
    if frozen > 0 {
        bail!("{frozen} ships froze (non-finite physics): the figures would be meaningless");
    }
    std::hint::black_box(&fleet.states);
    let ship_steps = args.ships as f64 * f64::from(args.steps);
    let rate = ship_steps / wall;
    let cpu_ns = cpu * 1e9 / ship_steps;
    let ns = wall * threads as f64 * 1e9 / ship_steps;
    let mut out = json!({
        "ship": model.id(),
        "ships": args.ships,
        "steps": args.steps,
        "threads": threads,
        "threads_used": threads_used(args.ships, threads),
        "lane_code": lane_code(),
        "ship_steps_per_s": r3(rate),
        "ns_per_ship_step": r3(ns),
        "cpu_ns_per_ship_step": r3(cpu_ns),
        "wall_s": wall,
    });
    if args.reference {
        let (ref_wall, ref_cpu) = time_reference(&mut fleet, &env, args.steps)?;
        let ref_ns = ref_wall * 1e9 / ship_steps;
        out["reference_ns_per_ship_step"] = json!(r3(ref_ns));
        out["reference_cpu_ns_per_ship_step"] = json!(r3(ref_cpu * 1e9 / ship_steps));
        out["speedup_vs_reference"] = json!(r3(ref_ns / ns));
    }
    print(&out, args.json);
    Ok(())
}

/// Wall and CPU seconds of `steps` steps of every ship of `fleet` by the scalar
/// reference integrator, ship after ship on this thread.
fn time_reference(fleet: &mut Fleet, env: &Environment, steps: u32) -> anyhow::Result<(f64, f64)> {
    let cpu0 = cpu_seconds()?;
    let t0 = Instant::now();
    for _ in 0..steps {
        for i in 0..fleet.len() {
            match reference::rk4_step(
                &fleet.models[i],
                &fleet.states[i],
                &fleet.controls[i],
                env,
                DEFAULT_DT_S,
            ) {
                Ok(next) => fleet.states[i] = next,
                Err(_) => bail!("ship {i} froze in the reference integrator"),
            }
        }
    }
    let wall = t0.elapsed().as_secs_f64();
    let cpu = cpu_seconds()? - cpu0;
    std::hint::black_box(&fleet.states);
    Ok((wall, cpu))
}
