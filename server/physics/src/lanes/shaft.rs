//! The propeller shaft of four ships at once: the four-quadrant propeller's thrust and
//! torque ([`crate::four_quadrant`]) and the reversing diesel's shaft acceleration
//! ([`crate::engine`]), lane by lane.
//!
//! A ship whose file has an `[engine]` integrates its revolutions as a seventh state
//! component, ṅ = (Q_engine − Q_prop − Q_friction)/(2πI). The engine's phase is discrete
//! and changes only between steps ([`EngineLanes::prepare`], scalar, once per step, before
//! the RK4 stages), so within a step each lane's engine torque is a smooth function of n and
//! Q_prop, with the phase's constants held in [`EngineLanes`]. Every formula is the scalar
//! one of [`crate::four_quadrant`] and [`crate::engine`] in the same order of operations;
//! only the transcendental calls are the lane ports ([`crate::lanes::lane_math`]), which
//! differ from libm in the last bits.
//!
//! Why the bits of today's figures do not move: where the ship's own K_T polynomial is
//! fitted the thrust is selected from the unchanged polynomial, and a governor on its set
//! point asks for exactly the propeller's torque, so ṅ is exactly 0 and n stays on its
//! bits through every stage.

use std::f64::consts::{FRAC_PI_2, PI};

use super::consts::{FourierLanes, PropLanes, FOURIER_TERMS};
use super::lane::lanes;
use super::simd::{clamp, sel, splat, F, LANES};
use crate::engine::{torque_limit_fraction, Dir, EngineSpec, EngineState, Phase};

/// The mask where the ship's own polynomial gives the thrust instead of the series:
/// n > 0 and 0 ≤ V_A ≤ J₀nD ([`crate::four_quadrant::FourQuadrantPropeller::in_ship_range`]).
#[inline(always)]
pub fn in_ship_range(p: &PropLanes, v_a: F, n: F) -> F {
    let zero = F::ZERO;
    n.simd_gt(zero) & v_a.simd_ge(zero) & v_a.simd_le(p.j_zero * n * p.diameter)
}

/// Thrust (X_P = (1 − t)T, positive ahead) and torque (positive resisting ahead rotation)
/// of the series ([`crate::four_quadrant::FourQuadrantPropeller::load`]).
///
/// The thrust half of the sum is formed only `with_thrust`; without it the thrust returned
/// is 0 and must not be used. Why: the torque is needed in every lane with the propeller
/// (the governor balances it), the series thrust only where the ship's polynomial is not
/// fitted ([`in_ship_range`]), which ahead is nowhere, and the sums are a third of the step.
/// Both sums are accumulated independently, so leaving one out never changes the other.
#[inline(always)]
pub fn series_load(p: &PropLanes, f: &FourierLanes, v_a: F, n: F, with_thrust: bool) -> (F, F) {
    let zero = F::ZERO;
    let nd = splat(0.7 * PI) * n * p.diameter;
    let v2 = v_a * v_a + nd * nd;
    let beta = v_a.atan2(nd);
    let q1 = beta.simd_ge(zero) & beta.simd_le(splat(FRAC_PI_2));
    let stretched = sel(
        beta.simd_le(p.beta_zero_ship),
        beta * p.stretch_low,
        p.beta_zero_series + (beta - p.beta_zero_ship) * p.stretch_high,
    );
    let angle = sel(q1, stretched, beta);
    let (s1, c1) = angle.sin_cos();
    let (ct, cq) = if with_thrust {
        fourier_sums::<true>(f, s1, c1)
    } else {
        fourier_sums::<false>(f, s1, c1)
    };
    let still = v2.simd_eq(zero);
    let torque = sel(still, zero, p.s_q * cq * v2 * p.torque_area);
    let thrust = if with_thrust {
        sel(still, zero, p.s_t * ct * v2 * p.thrust_area)
    } else {
        zero
    };
    (thrust, torque)
}

/// (C_T*, C_Q*) of [`crate::four_quadrant::FourierSet::coefficients`] from sin β and cos β,
/// over the first [`FourierLanes::terms`] terms only (C_T* is 0 unless `THRUST`).
///
/// Why stopping there changes no bit: every later term has +0.0 for all four
/// coefficients in every lane, so it is ±0 while cos kβ and sin kβ are finite, and adding
/// ±0 leaves the sums as they are, since a sum that starts at +0.0 is never −0.0 (an IEEE
/// sum is −0 only of two −0s). Where the angle is NaN the recurrence is NaN from k = 1,
/// and both sums are NaN with or without the padding (terms ≥ 2).
#[inline(always)]
fn fourier_sums<const THRUST: bool>(f: &FourierLanes, s1: F, c1: F) -> (F, F) {
    let zero = F::ZERO;
    let (mut s, mut c) = (zero, F::ONE);
    let (mut ct, mut cq) = (zero, zero);
    for k in 0..f.terms.min(FOURIER_TERMS) {
        if THRUST {
            ct = ct + (f.a_t[k] * c + f.b_t[k] * s);
        }
        cq = cq + (f.a_q[k] * c + f.b_q[k] * s);
        let next_c = c * c1 - s * s1;
        s = s * c1 + c * s1;
        c = next_c;
    }
    (ct, cq)
}

/// What the propeller gives the shaft in one stage of a lane group.
#[derive(Debug, Clone, Copy)]
pub enum ShaftLoad {
    /// The propeller's torque (0 in lanes without a four-quadrant propeller), from which
    /// [`EngineLanes::shaft_acceleration`] finds ṅ.
    Torque(F),
    /// ṅ itself, found without the torque
    /// ([`governed_n_dot`](super::governor::governed_n_dot); 0 without an engine).
    NDot(F),
}

/// One step's engine constants of four ships, phase held: what
/// [`crate::engine::engine_torque`], [`crate::engine::friction_torque`] and
/// [`crate::engine::shaft_acceleration`] read, folded per lane.
#[derive(Debug, Clone, Copy)]
pub struct EngineLanes {
    /// Lanes whose revolutions are integrated (all bits set) or follow the lag (zero).
    pub on: F,
    /// The set point, [`EngineSpec::set_point`] of the order.
    pub set: F,
    /// Lanes whose engine is firing under its governor.
    pub governed: F,
    pub governor_time_constant_s: F,
    /// The load programme: above `load_up_from` rps ahead the rise is capped at
    /// `load_up_rps_per_s` (+∞ where it does not apply).
    pub load_up_from: F,
    pub load_up_rps_per_s: F,
    /// The governor's torque range (ahead: [0, limit]; astern: [−f·limit, 0]).
    pub torque_lo: F,
    pub torque_hi: F,
    /// The torque of a phase without governor: the starting air's, or 0 with the fuel cut.
    pub torque_fixed: F,
    /// Friction fraction × MCR torque, where the engine does not fire (0 where it does).
    pub friction_nm: F,
    pub mcr_rps: F,
    /// 2πI.
    pub two_pi_inertia: F,
}

impl EngineLanes {
    /// Advances each engine lane's phase by one step ([`EngineState::update`]) for its
    /// order and revolutions at the step's start, and folds the held phase into lane
    /// constants. `None` when no lane has an engine: the step then runs exactly as before
    /// the engine existed. A lane without an engine keeps `None` in `states`. A group
    /// running ahead on one engine is prepared whole (`running_ahead`), the same values.
    ///
    /// `steady` is the group's model's [`ModelLanes::engine`](super::batch::ModelLanes::engine)
    /// where the lanes share one model (else `None`): the constants `running_ahead` then
    /// copies instead of folding.
    pub fn prepare(
        steady: Option<&EngineLanes>,
        specs: [Option<&EngineSpec>; LANES],
        states: &mut [Option<EngineState>; LANES],
        orders: [f64; LANES],
        rps: [f64; LANES],
        dt: f64,
    ) -> Option<EngineLanes> {
        if specs.iter().all(Option::is_none) {
            return None;
        }
        if let Some(e) = Self::running_ahead(steady, specs, states, orders, dt) {
            return Some(e);
        }
        // Any other group (a first step, a lane without an engine, another engine, a phase
        // changing or loading up): each lane's phase by the sequence, its constants folded.
        for i in 0..LANES {
            if let Some(spec) = specs[i] {
                let st = states[i].get_or_insert_with(|| EngineState::running(rps[i]));
                st.update(spec, orders[i], rps[i], dt);
            }
        }
        Some(Self::folded(specs, states, orders))
    }

    /// The usual group, whole: every lane has one engine, running ahead on an order ahead
    /// at its full torque limit, where a step moves only the time in the phase
    /// ([`EngineState::update`]) and every constant but the set point is the engine's.
    /// Checked first and changed after, all in one, so that any other group is left as
    /// it was for the lane-by-lane sequence (`None`). The set points are the scalar
    /// [`EngineSpec::set_point`]'s clamp in lanes (the same values, NaN passing through).
    #[inline]
    fn running_ahead(
        steady: Option<&EngineLanes>,
        specs: [Option<&EngineSpec>; LANES],
        states: &mut [Option<EngineState>; LANES],
        orders: [f64; LANES],
        dt: f64,
    ) -> Option<EngineLanes> {
        let spec = specs[0]?;
        if !specs
            .iter()
            .all(|s| s.is_some_and(|s| std::ptr::eq(s, spec)))
        {
            return None;
        }
        let set = clamp(
            F::new(orders),
            splat(spec.astern_limit_rps()),
            splat(spec.mcr_rps),
        );
        let ahead = set.simd_gt(F::ZERO).all();
        let load_up = spec.reversal.load_up_after_start_s;
        let full = |st: &EngineState| !st.started_on_air || st.phase_s + dt >= load_up;
        let running = states.iter().all(|st| {
            st.as_ref()
                .is_some_and(|st| st.phase == Phase::Running(Dir::Ahead) && full(st))
        });
        if !(ahead && running) {
            return None;
        }
        let mut state = None;
        for st in states.iter_mut().flatten() {
            st.phase_s += dt;
            state = Some(*st);
        }
        let state = state?;
        debug_assert_eq!(torque_limit_fraction(spec, &state), 1.0);
        Some(match steady {
            Some(k) => {
                debug_assert_eq!(
                    k.two_pi_inertia.as_array()[0].to_bits(),
                    (2.0 * PI * spec.shaft_inertia_kgm2).to_bits(),
                    "the steady constants are another engine's"
                );
                EngineLanes { set, ..*k }
            }
            None => Self::steady(spec, &state, set),
        })
    }

    /// The constants of `running_ahead`'s groups (see [`EngineLanes::prepare`]) on `spec`, made once with
    /// the model: a phase running ahead at its full torque limit depends on nothing
    /// else (`set` is left 0, each group's own).
    pub fn running_ahead_constants(spec: &EngineSpec) -> EngineLanes {
        Self::steady(spec, &EngineState::running(1.0), F::ZERO)
    }

    /// Every lane running ahead on `spec` at its full torque limit, in phase `state`: the
    /// engine's constants splatted, and each lane's set point.
    fn steady(spec: &EngineSpec, state: &EngineState, set: F) -> EngineLanes {
        let l = LaneEngine::of(spec, state, set.as_array()[0]);
        EngineLanes {
            on: F::ZERO.simd_eq(F::ZERO),
            set,
            governed: F::ZERO.simd_eq(F::ZERO),
            governor_time_constant_s: splat(l.governor_time_constant_s),
            load_up_from: splat(l.load_up_from),
            load_up_rps_per_s: splat(l.load_up_rps_per_s),
            torque_lo: splat(l.torque_lo),
            torque_hi: splat(l.torque_hi),
            torque_fixed: splat(l.torque_fixed),
            friction_nm: splat(l.friction_nm),
            mcr_rps: splat(l.mcr_rps),
            two_pi_inertia: splat(l.two_pi_inertia),
        }
    }

    /// Each lane's constants folded from its own engine and phase.
    fn folded(
        specs: [Option<&EngineSpec>; LANES],
        states: &[Option<EngineState>; LANES],
        orders: [f64; LANES],
    ) -> EngineLanes {
        let mut lanes = [LaneEngine::OFF; LANES];
        for i in 0..LANES {
            if let (Some(spec), Some(st)) = (specs[i], &states[i]) {
                lanes[i] = LaneEngine::of(spec, st, orders[i]);
            }
        }
        // Each field written out lane by lane (`lanes!`): mapping a function pointer
        // over the lanes was left a call a lane.
        let mask = |f: F| f.simd_ne(F::ZERO);
        EngineLanes {
            on: mask(lanes!(|i| lanes[i].on as u8 as f64)),
            set: lanes!(|i| lanes[i].set),
            governed: mask(lanes!(|i| lanes[i].governed as u8 as f64)),
            governor_time_constant_s: lanes!(|i| lanes[i].governor_time_constant_s),
            load_up_from: lanes!(|i| lanes[i].load_up_from),
            load_up_rps_per_s: lanes!(|i| lanes[i].load_up_rps_per_s),
            torque_lo: lanes!(|i| lanes[i].torque_lo),
            torque_hi: lanes!(|i| lanes[i].torque_hi),
            torque_fixed: lanes!(|i| lanes[i].torque_fixed),
            friction_nm: lanes!(|i| lanes[i].friction_nm),
            mcr_rps: lanes!(|i| lanes[i].mcr_rps),
            two_pi_inertia: lanes!(|i| lanes[i].two_pi_inertia),
        }
    }

    /// ṅ, rps/s, for revolutions `n` and the propeller's torque `q_prop`
    /// ([`crate::engine::shaft_acceleration`] lane by lane; 0 in lanes without an engine).
    #[inline(always)]
    pub fn shaft_acceleration(&self, n: F, q_prop: F) -> F {
        let mut accel = (self.set - n) / self.governor_time_constant_s;
        let capped = n.simd_ge(self.load_up_from) & accel.simd_gt(self.load_up_rps_per_s);
        accel = sel(capped, self.load_up_rps_per_s, accel);
        let wanted = q_prop + self.two_pi_inertia * accel;
        let q_engine = sel(
            self.governed,
            clamp(wanted, self.torque_lo, self.torque_hi),
            self.torque_fixed,
        );
        let friction = sel(
            self.governed,
            F::ZERO,
            self.friction_nm * (n / self.mcr_rps),
        );
        let n_dot = (q_engine - q_prop - friction) / self.two_pi_inertia;
        // A non-finite order poisons the shaft, as it does the lag's closed form: the
        // ship is frozen rather than quietly stopped (transports refuse such orders).
        let n_dot = sel(self.set.is_nan(), self.set, n_dot);
        sel(self.on, n_dot, F::ZERO)
    }
}

/// One lane of [`EngineLanes`]; `OFF` for a lane without an engine (finite values, so a
/// masked lane computes nothing that could take a slow path).
#[derive(Debug, Clone, Copy)]
struct LaneEngine {
    on: bool,
    set: f64,
    governed: bool,
    governor_time_constant_s: f64,
    load_up_from: f64,
    load_up_rps_per_s: f64,
    torque_lo: f64,
    torque_hi: f64,
    torque_fixed: f64,
    friction_nm: f64,
    mcr_rps: f64,
    two_pi_inertia: f64,
}

impl LaneEngine {
    const OFF: LaneEngine = LaneEngine {
        on: false,
        set: 0.0,
        governed: false,
        governor_time_constant_s: 1.0,
        load_up_from: f64::INFINITY,
        load_up_rps_per_s: 1.0,
        torque_lo: 0.0,
        torque_hi: 0.0,
        torque_fixed: 0.0,
        friction_nm: 0.0,
        mcr_rps: 1.0,
        two_pi_inertia: 1.0,
    };

    fn of(spec: &EngineSpec, state: &EngineState, order: f64) -> LaneEngine {
        let q_mcr = spec.mcr_torque_nm();
        let limit = torque_limit_fraction(spec, state) * q_mcr;
        let (governed, lo, hi, fixed, load_up_from) = match state.phase {
            Phase::Running(Dir::Ahead) => (
                true,
                0.0,
                spec.overload_torque_fraction * limit,
                0.0,
                spec.telegraph.full_ahead,
            ),
            Phase::Running(Dir::Astern) => (
                true,
                -spec.astern_torque_fraction * limit,
                0.0,
                0.0,
                f64::INFINITY,
            ),
            Phase::FuelCut => (false, 0.0, 0.0, 0.0, f64::INFINITY),
            Phase::Air(d) => (
                false,
                0.0,
                0.0,
                d.sign() * spec.reversal.air_torque_fraction * q_mcr,
                f64::INFINITY,
            ),
        };
        LaneEngine {
            on: true,
            set: spec.set_point(order),
            governed,
            governor_time_constant_s: spec.governor_time_constant_s,
            load_up_from,
            load_up_rps_per_s: spec.load_up_rps_per_s,
            torque_lo: lo,
            torque_hi: hi,
            torque_fixed: fixed,
            friction_nm: if governed {
                0.0
            } else {
                spec.friction_torque_fraction * q_mcr
            },
            mcr_rps: spec.mcr_rps,
            two_pi_inertia: 2.0 * PI * spec.shaft_inertia_kgm2,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ShipModel, ShipSpec};

    fn bits(e: &EngineLanes) -> Vec<[u64; LANES]> {
        [
            e.on,
            e.set,
            e.governed,
            e.governor_time_constant_s,
            e.load_up_from,
            e.load_up_rps_per_s,
            e.torque_lo,
            e.torque_hi,
            e.torque_fixed,
            e.friction_nm,
            e.mcr_rps,
            e.two_pi_inertia,
        ]
        .iter()
        .map(|f| f.to_bits())
        .collect()
    }

    /// The splatted constants of a group running ahead on one engine are the lane-by-lane
    /// fold's, bit for bit, by the whole-group path too; a group that is not steady (a
    /// lane loading up after a start on air, a lane astern, a lane without an engine)
    /// takes the fold, and the whole-group path leaves it alone.
    #[test]
    fn a_steady_group_splats_what_the_fold_gives() {
        let spec: ShipSpec =
            toml::from_str(include_str!("../../../../config/ships/kvlcc2.toml")).unwrap();
        let model = ShipModel::new(spec).unwrap();
        let engine = model.spec.engine.as_ref().expect("kvlcc2 has an engine");
        let orders: [f64; LANES] = std::array::from_fn(|i| 0.3 + 0.2 * i as f64);
        let rps = orders;
        let specs = [Some(engine); LANES];
        let mut states = [None; LANES];
        let prepared = EngineLanes::prepare(None, specs, &mut states, orders, rps, 0.1).unwrap();
        let st = states[0].unwrap();
        assert_eq!(st.phase, Phase::Running(Dir::Ahead));
        assert!(states.iter().all(|s| *s == Some(st)));
        let set_points = lanes!(|i| engine.set_point(orders[i]));
        let folded = EngineLanes::folded(specs, &states, orders);
        // The whole-group path takes it, and moves each lane's phase as `update` does.
        let mut again = states;
        let whole = EngineLanes::running_ahead(None, specs, &mut again, orders, 0.1).unwrap();
        assert_eq!(bits(&whole), bits(&folded));
        let mut one = st;
        one.update(engine, orders[0], rps[0], 0.1);
        assert_eq!(again[0], Some(one));
        // And from the model's constants, made once (`ModelLanes::engine`): the same
        // bits, the same phases.
        let steady = super::super::width::model_lanes(&model).engine.as_ref();
        assert!(
            steady.is_some(),
            "the model's lanes carry its engine's constants"
        );
        let mut from_model = states;
        let copied = EngineLanes::running_ahead(steady, specs, &mut from_model, orders, 0.1);
        assert_eq!(bits(&copied.unwrap()), bits(&folded));
        assert_eq!(from_model, again);
        assert_eq!(bits(&prepared), bits(&folded));
        assert_eq!(
            bits(&EngineLanes::steady(engine, &st, set_points)),
            bits(&folded)
        );

        // Not steady: each lane's own constants.
        let mut loading = states;
        loading[1] = Some(EngineState {
            started_on_air: true,
            phase_s: 0.0,
            ..st
        });
        let mut astern = states;
        astern[2] = Some(EngineState::running(-1.0));
        let mut astern_orders = orders;
        astern_orders[2] = -0.5;
        let mut none = specs;
        none[3] = None;
        for (specs, mut states, orders) in [
            (specs, loading, orders),
            (specs, astern, astern_orders),
            (none, states, orders),
        ] {
            if specs[3].is_none() {
                states[3] = None;
            }
            // Not the whole-group path, which leaves the phases as they were.
            let mut untouched = states;
            let steady = super::super::width::model_lanes(&model).engine.as_ref();
            assert!(
                EngineLanes::running_ahead(steady, specs, &mut untouched, orders, 0.1).is_none()
            );
            assert_eq!(untouched, states);
            // The phases as prepare advances them, one lane at a time.
            let mut fold_states = states;
            let prepared =
                EngineLanes::prepare(steady, specs, &mut states, orders, rps, 0.1).unwrap();
            for (i, s) in fold_states.iter_mut().enumerate() {
                if let (Some(s), Some(spec)) = (s.as_mut(), specs[i]) {
                    s.update(spec, orders[i], rps[i], 0.1);
                }
            }
            assert_eq!(fold_states, states);
            assert_eq!(
                bits(&prepared),
                bits(&EngineLanes::folded(specs, &states, orders))
            );
            assert_ne!(
                bits(&prepared),
                bits(&EngineLanes::steady(engine, &st, set_points)),
                "a group that is not steady has constants of its own"
            );
        }
    }
}
