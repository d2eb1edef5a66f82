//! One chunk of a fleet's step, a lane group at a time: the part of
//! [`crate::lanes::fleet`] that depends on the lane width, compiled again at eight and
//! sixteen lanes in [`crate::lanes::wide8`] and [`crate::lanes::wide16`].

use std::sync::Arc;

use super::batch::{EnvLanes, ModelLanes};
use super::batch_step::{rk4_lanes, ControlLanes, StateLanes};
use super::consts::HydroConsts;
use super::shaft::EngineLanes;
use super::simd::{F, LANES};
use crate::lanes::fleet::Sampler;
use crate::model::ShipModel;
use crate::state::{Controls, Environment, ExternalForce, ShipState};

/// Steps the chunk's ships (see [`crate::lanes::fleet`] for the grouping and padding).
#[allow(clippy::too_many_arguments)]
pub(crate) fn step_chunk(
    models: &[Arc<ShipModel>],
    states: &mut [ShipState],
    controls: &[Controls],
    frozen: &mut [bool],
    // The whole fleet's mask and external forces (or empty); this chunk starts at `offset`.
    skip: &[bool],
    external: &[ExternalForce],
    env: &Sampler<'_>,
    dt: f64,
    steps: u32,
    offset: usize,
    newly_frozen: &mut Vec<usize>,
) {
    let skipped = |i: usize| skip.get(offset + i).copied().unwrap_or(false);
    let paper = |m: &ShipModel| matches!(m.consts().hydro, HydroConsts::Paper(_));
    // One surroundings for the whole chunk when they are uniform, splatted once.
    let uniform = match env {
        Sampler::Uniform(e) => Some(EnvLanes::splat(e)),
        Sampler::Field { .. } => None,
    };
    // One pass in index order, each ship's family read once: a group of each family
    // fills beside the other and is stepped when full; the last, partial ones are padded
    // with copies of their first ship, a valid state.
    let mut pending = [([0usize; LANES], 0usize); 2];
    let step = |idx: [usize; LANES],
                len: usize,
                states: &mut [ShipState],
                frozen: &mut [bool],
                newly_frozen: &mut Vec<usize>| {
        let mut idx = idx;
        let g0 = idx[0];
        for slot in &mut idx[len..] {
            *slot = g0;
        }
        let g = Group {
            models,
            controls,
            external,
            offset,
            idx,
            len,
        };
        g.step(
            states,
            frozen,
            env,
            uniform.as_ref(),
            dt,
            steps,
            offset,
            newly_frozen,
        );
    };
    for i in 0..states.len() {
        if frozen[i] || skipped(i) {
            continue;
        }
        let (group, len) = &mut pending[usize::from(!paper(&models[i]))];
        group[*len] = i;
        *len += 1;
        if *len == LANES {
            step(*group, LANES, states, frozen, newly_frozen);
            *len = 0;
        }
    }
    for (group, len) in pending {
        if len > 0 {
            step(group, len, states, frozen, newly_frozen);
        }
    }
}

/// Up to [`LANES`] ships of one family, by index into the chunk; lanes `len..` are
/// padding.
struct Group<'a> {
    models: &'a [Arc<ShipModel>],
    controls: &'a [Controls],
    /// The whole fleet's external forces (or empty), the chunk starting at `offset`.
    external: &'a [ExternalForce],
    offset: usize,
    idx: [usize; LANES],
    len: usize,
}

impl Group<'_> {
    #[allow(clippy::too_many_arguments)]
    fn step(
        &self,
        states: &mut [ShipState],
        frozen: &mut [bool],
        env: &Sampler<'_>,
        // The chunk's surroundings splatted, where they are uniform.
        uniform: Option<&EnvLanes>,
        dt: f64,
        steps: u32,
        offset: usize,
        newly_frozen: &mut Vec<usize>,
    ) {
        let idx = self.idx;
        let first = &self.models[idx[0]];
        let gathered;
        let one_model = idx.iter().all(|&i| Arc::ptr_eq(&self.models[i], first));
        let model: &ModelLanes = if one_model {
            super::width::model_lanes(first)
        } else {
            gathered = ModelLanes::gather(idx.map(|i| self.models[i].consts()));
            &gathered
        };
        let controls = ControlLanes::gather_at(self.controls, &idx);
        let engines = if one_model {
            [first.spec.engine.as_ref(); LANES]
        } else {
            idx.map(|i| self.models[i].spec.engine.as_ref())
        };
        let orders = *controls.rps_order.as_array();
        let mut s = StateLanes::gather_at(states, &idx);
        // Each lane's engine phase, advanced before every step (see `gather_at`).
        let mut phases = [None; LANES];
        for (p, &i) in phases.iter_mut().zip(&idx) {
            *p = states[i].engine;
        }
        let external =
            (!self.external.is_empty()).then(|| idx.map(|i| self.external[self.offset + i]));
        let with_external = |e: EnvLanes| match &external {
            Some(f) => e.with_external(std::array::from_fn(|j| &f[j])),
            None => e,
        };
        // Uniform surroundings are the chunk's, by reference, unless a lane has an
        // external force.
        let uniform_external = match (uniform, &external) {
            (Some(e), Some(_)) => Some(with_external(*e)),
            _ => None,
        };
        let uniform = uniform_external.as_ref().or(uniform);
        // Lanes still being stepped (all true to start).
        let mut alive = F::ZERO.simd_eq(F::ZERO);
        for k in 0..steps as usize {
            let sampled;
            let env_k: &EnvLanes = match uniform {
                Some(e) => e,
                None => {
                    let e: [Environment; LANES] =
                        std::array::from_fn(|j| env.at(k, &s.lane(j, phases[j])));
                    sampled = with_external(EnvLanes::gather(std::array::from_fn(|j| &e[j])));
                    &sampled
                }
            };
            // The engine's phase moves once per step, before it (docs/engine.md §2).
            let rps = *s.rps.as_array();
            let engine =
                EngineLanes::prepare(model.engine.as_ref(), engines, &mut phases, orders, rps, dt);
            let (next, finite) = rk4_lanes(model, &s, &controls, env_k, engine.as_ref(), dt);
            let keep = alive & finite;
            let failed = (alive & !finite).to_bitmask();
            if failed != 0 {
                for j in 0..self.len {
                    if failed & (1 << j) != 0 {
                        frozen[idx[j]] = true;
                        newly_frozen.push(offset + idx[j]);
                    }
                }
            }
            // Every lane kept (the usual case): the new states as they are, the same bits
            // as the select, without it.
            s = if keep.all() {
                next
            } else {
                StateLanes::select(keep, &next, &s)
            };
            alive = keep;
            if alive.to_bitmask() & ((1 << self.len) - 1) == 0 {
                break;
            }
        }
        for j in 0..self.len {
            states[idx[j]] = s.lane(j, phases[j]);
        }
    }
}
