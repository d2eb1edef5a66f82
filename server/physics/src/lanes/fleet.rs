//! Many ships' data, and the step that advances them all.
//!
//! The data ([`Fleet`]) is kept apart from the step ([`step_fleet`]), and the step takes
//! everything it reads as arguments: the ships' models, states and orders, the shared
//! environment, the step length and the number of steps. Ships are independent within a
//! step, so the fleet is split across threads in contiguous chunks whose boundaries fall
//! on multiples of the lane count (each thread writes its own contiguous range of the
//! state vector; only the cache line at a boundary is shared, and it is written once per
//! call).
//!
//! Within a chunk, ships are taken sixteen at a time where the CPU runs the AVX-512 copy
//! ([`crate::lanes::wide16`]), eight where it runs the AVX2 copy ([`crate::lanes::wide8`]),
//! four elsewhere (the groups' code is `lanes/group.rs`) into lane groups
//! of one model family (in one pass over the chunk, each family's ships in index order,
//! a group of each filling beside the other); a last, partial group of each is padded
//! with copies of its first ship. A
//! group whose ships share one `Arc<ShipModel>` broadcasts its constants, otherwise they
//! are gathered per lane. Lanes never mix ([`crate::lanes::simd`]), so none of this — which group, which lane,
//! which thread, the padding — changes a ship's trajectory by a bit; the fleet tests
//! check exactly that.

use std::sync::Arc;

use crate::environment::EnvironmentField;
use crate::model::ShipModel;
use crate::state::{Controls, Environment, ExternalForce, ShipState};

/// Structure of arrays: index `i` of every vector is ship `i`.
#[derive(Debug, Clone, Default)]
pub struct Fleet {
    pub models: Vec<Arc<ShipModel>>,
    pub states: Vec<ShipState>,
    pub controls: Vec<Controls>,
    /// A frozen ship's physics produced a non-finite state: it keeps its last good state
    /// and is no longer stepped.
    pub frozen: Vec<bool>,
    /// Forces from outside each ship (banks, passing ships: [`ExternalForce`]), held for
    /// every step until the caller changes them, as rapier's user forces; zero for a new
    /// ship.
    pub external: Vec<ExternalForce>,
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
        self.external.push(ExternalForce::ZERO);
        self.states.len() - 1
    }

    /// Removes ship `i`, moving the last ship into its place (as `Vec::swap_remove`).
    pub fn swap_remove(&mut self, i: usize) {
        self.models.swap_remove(i);
        self.states.swap_remove(i);
        self.controls.swap_remove(i);
        self.frozen.swap_remove(i);
        self.external.swap_remove(i);
    }
}

/// What a fleet step reports besides the new states.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StepStats {
    /// Indices of ships frozen by this step.
    pub newly_frozen: Vec<usize>,
}

/// Chunks start on multiples of this (the wider copy's lanes), so that only a thread's
/// last group can be partial.
const GROUP_ALIGN: usize = super::wide16::simd::LANES;

/// Below this many ships a second thread costs more than it saves.
pub const SHIPS_PER_THREAD_MIN: usize = 512;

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
    step_with(fleet, &field, dt, steps, threads, &[])
}

/// Advances every ship of `fleet` by `steps` RK4 steps of `dt` seconds from session time
/// `t0_s`, each ship sampling `field` at its position at the start of each step. Ships
/// with `skip[i]` set sit this call out, untouched (the caller steps them some other way,
/// or not at all); `skip` is empty or one entry per ship.
pub fn step_fleet_in(
    fleet: &mut Fleet,
    field: &EnvironmentField,
    t0_s: f64,
    dt: f64,
    steps: u32,
    threads: usize,
    skip: &[bool],
) -> StepStats {
    assert!(
        skip.is_empty() || skip.len() == fleet.len(),
        "the skip mask has one entry per ship"
    );
    // The wind of each step is the same for every ship: computed once, not per ship.
    let winds: Vec<(f64, f64)> = (0..steps)
        .map(|k| field.wind_at(t0_s + k as f64 * dt))
        .collect();
    let sampler = Sampler::Field { field, winds };
    step_with(fleet, &sampler, dt, steps, threads, skip)
}

/// Where a step's environment comes from.
pub(crate) enum Sampler<'a> {
    Uniform(Environment),
    Field {
        field: &'a EnvironmentField,
        winds: Vec<(f64, f64)>,
    },
}

impl Sampler<'_> {
    #[inline]
    pub(crate) fn at(&self, step: usize, s: &ShipState) -> Environment {
        match self {
            Sampler::Uniform(env) => *env,
            Sampler::Field { field, winds } => field.at(winds[step], s.x_m, s.y_m),
        }
    }
}

/// How many threads a step of `ships` ships asked to use `threads` actually uses: at
/// least one, and no more than one per [`SHIPS_PER_THREAD_MIN`] ships.
pub fn threads_used(ships: usize, threads: usize) -> usize {
    threads.clamp(1, (ships / SHIPS_PER_THREAD_MIN).max(1))
}

fn step_with(
    fleet: &mut Fleet,
    env: &Sampler<'_>,
    dt: f64,
    steps: u32,
    threads: usize,
    skip: &[bool],
) -> StepStats {
    let n = fleet.len();
    let threads = threads_used(n, threads);
    let Fleet {
        models,
        states,
        controls,
        frozen,
        external,
    } = fleet;
    // Only a fleet with an external force anywhere looks at them.
    let external: &[ExternalForce] = if external.iter().all(ExternalForce::is_zero) {
        &[]
    } else {
        external
    };
    let mut stats = StepStats::default();
    if threads == 1 {
        step_chunk(
            models,
            states,
            controls,
            frozen,
            skip,
            external,
            env,
            dt,
            steps,
            0,
            &mut stats.newly_frozen,
        );
        stats.newly_frozen.sort_unstable();
        return stats;
    }
    // Chunk boundaries on whole lane groups, so that only the last chunk can end in a
    // partial group; the calling thread takes the last chunk instead of idling.
    let chunk = n.div_ceil(threads).div_ceil(GROUP_ALIGN) * GROUP_ALIGN;
    let mut per_thread: Vec<Vec<usize>> = Vec::new();
    std::thread::scope(|scope| {
        let mut parts = models
            .chunks(chunk)
            .zip(states.chunks_mut(chunk))
            .zip(controls.chunks(chunk))
            .zip(frozen.chunks_mut(chunk))
            .enumerate()
            .collect::<Vec<_>>();
        let (k_last, (((m_l, s_l), c_l), f_l)) = parts.pop().expect("n > 0 with threads > 1");
        let handles: Vec<_> = parts
            .into_iter()
            .map(|(k, (((m, s), c), f))| {
                scope.spawn(move || {
                    let mut out = Vec::new();
                    step_chunk(
                        m,
                        s,
                        c,
                        f,
                        skip,
                        external,
                        env,
                        dt,
                        steps,
                        k * chunk,
                        &mut out,
                    );
                    out
                })
            })
            .collect();
        let mut last = Vec::new();
        step_chunk(
            m_l,
            s_l,
            c_l,
            f_l,
            skip,
            external,
            env,
            dt,
            steps,
            k_last * chunk,
            &mut last,
        );
        per_thread = handles
            .into_iter()
            .map(|h| h.join().expect("physics threads do not panic"))
            .collect();
        per_thread.push(last);
    });
    stats.newly_frozen = per_thread.into_iter().flatten().collect();
    stats.newly_frozen.sort_unstable();
    stats
}

/// One chunk's step, sixteen ships to a group where the CPU runs the AVX-512 copy
/// ([`crate::lanes::wide16`]), eight where it runs the AVX2 copy ([`crate::lanes::wide8`]),
/// four (portable) elsewhere: the same trajectories either way.
#[allow(clippy::too_many_arguments)]
fn step_chunk(
    models: &[Arc<ShipModel>],
    states: &mut [ShipState],
    controls: &[Controls],
    frozen: &mut [bool],
    skip: &[bool],
    external: &[ExternalForce],
    env: &Sampler<'_>,
    dt: f64,
    steps: u32,
    offset: usize,
    newly_frozen: &mut Vec<usize>,
) {
    let step = if super::cpu::runs_avx512() {
        super::wide16::group::step_chunk
    } else if super::cpu::runs_avx2() {
        super::wide8::group::step_chunk
    } else {
        super::group::step_chunk
    };
    step(
        models,
        states,
        controls,
        frozen,
        skip,
        external,
        env,
        dt,
        steps,
        offset,
        newly_frozen,
    );
}
