//! Many ships' data, and the step that advances them all.
//!
//! The data ([`Fleet`]) is kept apart from the step ([`step_fleet`]), and the step takes
//! everything it reads as arguments: the ships' models, states and orders, the shared
//! environment, the step length and the number of steps. Ships are independent within a
//! step, so the fleet is split across threads in contiguous chunks; each ship is always
//! integrated by the same scalar code, so its trajectory does not depend on its index,
//! the fleet's size or the thread count.

use std::sync::Arc;

use super::environment::EnvironmentField;
use super::integrator::rk4_step;
use super::model::ShipModel;
use super::state::{Controls, Environment, ShipState};

/// Structure of arrays: index `i` of every vector is ship `i`.
#[derive(Debug, Clone, Default)]
pub struct Fleet {
    pub models: Vec<Arc<ShipModel>>,
    pub states: Vec<ShipState>,
    pub controls: Vec<Controls>,
    /// A frozen ship's physics produced a non-finite state: it keeps its last good state
    /// and is no longer stepped.
    pub frozen: Vec<bool>,
}

impl Fleet {
    pub fn len(&self) -> usize {
        self.states.len()
    }

    pub fn is_empty(&self) -> bool {
        self.states.is_empty()
    }

    /// Adds a ship and returns its index.
    pub fn push(&mut self, model: Arc<ShipModel>, state: ShipState, controls: Controls) -> usize {
        self.models.push(model);
        self.states.push(state);
        self.controls.push(controls);
        self.frozen.push(false);
        self.states.len() - 1
    }

    /// Removes ship `i`, moving the last ship into its place (as `Vec::swap_remove`).
    pub fn swap_remove(&mut self, i: usize) {
        self.models.swap_remove(i);
        self.states.swap_remove(i);
        self.controls.swap_remove(i);
        self.frozen.swap_remove(i);
    }
}

/// What a fleet step reports besides the new states.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StepStats {
    /// Indices of ships frozen by this step.
    pub newly_frozen: Vec<usize>,
}

/// Below this many ships a second thread costs more than it saves.
const SHIPS_PER_THREAD_MIN: usize = 512;

/// Advances every ship of `fleet` by `steps` RK4 steps of `dt` seconds in one uniform
/// environment.
pub fn step_fleet(
    fleet: &mut Fleet,
    env: &Environment,
    dt: f64,
    steps: u32,
    threads: usize,
) -> StepStats {
    let field = Sampler::Uniform(*env);
    step_with(fleet, &field, dt, steps, threads)
}

/// Advances every ship of `fleet` by `steps` RK4 steps of `dt` seconds from session time
/// `t0_s`, each ship sampling `field` at its position at the start of each step.
pub fn step_fleet_in(
    fleet: &mut Fleet,
    field: &EnvironmentField,
    t0_s: f64,
    dt: f64,
    steps: u32,
    threads: usize,
) -> StepStats {
    // The wind of each step is the same for every ship: computed once, not per ship.
    let winds: Vec<(f64, f64)> = (0..steps)
        .map(|k| field.wind_at(t0_s + k as f64 * dt))
        .collect();
    let sampler = Sampler::Field { field, winds };
    step_with(fleet, &sampler, dt, steps, threads)
}

/// Where a step's environment comes from.
enum Sampler<'a> {
    Uniform(Environment),
    Field {
        field: &'a EnvironmentField,
        winds: Vec<(f64, f64)>,
    },
}

impl Sampler<'_> {
    #[inline]
    fn at(&self, step: usize, s: &ShipState) -> Environment {
        match self {
            Sampler::Uniform(env) => *env,
            Sampler::Field { field, winds } => field.at(winds[step], s.x_m, s.y_m),
        }
    }
}

fn step_with(
    fleet: &mut Fleet,
    env: &Sampler<'_>,
    dt: f64,
    steps: u32,
    threads: usize,
) -> StepStats {
    let n = fleet.len();
    let threads = threads.clamp(1, (n / SHIPS_PER_THREAD_MIN).max(1));
    let Fleet {
        models,
        states,
        controls,
        frozen,
    } = fleet;
    let mut stats = StepStats::default();
    if threads == 1 {
        step_chunk(
            models,
            states,
            controls,
            frozen,
            env,
            dt,
            steps,
            0,
            &mut stats.newly_frozen,
        );
        return stats;
    }
    let chunk = n.div_ceil(threads);
    let mut per_thread: Vec<Vec<usize>> = Vec::new();
    std::thread::scope(|scope| {
        let handles: Vec<_> = models
            .chunks(chunk)
            .zip(states.chunks_mut(chunk))
            .zip(controls.chunks(chunk))
            .zip(frozen.chunks_mut(chunk))
            .enumerate()
            .map(|(k, (((m, s), c), f))| {
                scope.spawn(move || {
                    let mut out = Vec::new();
                    step_chunk(m, s, c, f, env, dt, steps, k * chunk, &mut out);
                    out
                })
            })
            .collect();
        per_thread = handles
            .into_iter()
            .map(|h| h.join().expect("physics threads do not panic"))
            .collect();
    });
    stats.newly_frozen = per_thread.into_iter().flatten().collect();
    stats
}

#[allow(clippy::too_many_arguments)]
fn step_chunk(
    models: &[Arc<ShipModel>],
    states: &mut [ShipState],
    controls: &[Controls],
    frozen: &mut [bool],
    env: &Sampler<'_>,
    dt: f64,
    steps: u32,
    offset: usize,
    newly_frozen: &mut Vec<usize>,
) {
    for i in 0..states.len() {
        if frozen[i] {
            continue;
        }
        let mut s = states[i];
        for k in 0..steps as usize {
            match rk4_step(&models[i], &s, &controls[i], &env.at(k, &s), dt) {
                Ok(next) => s = next,
                Err(_) => {
                    frozen[i] = true;
                    newly_frozen.push(offset + i);
                    break;
                }
            }
        }
        states[i] = s;
    }
}
