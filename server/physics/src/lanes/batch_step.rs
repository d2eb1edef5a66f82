//! One classical RK4 step of four ships at once (eight and sixteen in
//! [`crate::lanes::wide8`] and [`crate::lanes::wide16`]): the
//! production form of the integrator
//! ([`crate::lanes::integrator`] keeps the single-ship entry point, which runs this with the
//! ship in every lane; [`crate::reference`] keeps the scalar formulation as the oracle).
//!
//! As in the scalar step, the orders are held over the step and the actuators are
//! evaluated in closed form at each stage's time (see [`crate::actuators`]). Costly parts
//! that the scalar code skips when they are not needed (the engine lag's exponential when
//! the revolutions stand on their order, a second rudder sine when the rudder does not
//! move, the library sine for a large heading change) are computed when *any* lane needs
//! them and selected per lane, so each lane's value is the same whichever its neighbours.

use super::batch::{derivatives_with_shaft, EnvLanes, HelmLanes, ModelLanes, StageInputs};
use super::lane::lanes;
use super::shaft::EngineLanes;
use super::simd::{all_finite, clamp, sel, splat, F, LANES};
use crate::engine::EngineState;

/// Four ships' state, one lane each (the fields of [`crate::ShipState`]).
#[derive(Debug, Clone, Copy)]
pub struct StateLanes {
    pub x: F,
    pub y: F,
    pub psi: F,
    pub u: F,
    pub v: F,
    pub r: F,
    pub rudder: F,
    pub rps: F,
}

impl StateLanes {
    pub fn gather(s: [&crate::ShipState; LANES]) -> Self {
        Self::gather_at(&s.map(|s| *s), &std::array::from_fn(|i| i))
    }

    /// Lane `i` from `states[idx[i]]`. Each field written out lane by lane (`lanes!`):
    /// mapping a function pointer over the lanes was left sixteen calls a field.
    ///
    /// The engine's phase (discrete, [`crate::ShipState::engine`]) is not in the lanes:
    /// [`EngineLanes::prepare`] advances it before a step, which carries it unchanged, and
    /// copying sixteen of them through every step's result was a twentieth of a group's
    /// time outside the step (perf, docs/performance.md session 21).
    #[inline]
    pub fn gather_at(states: &[crate::ShipState], idx: &[usize; LANES]) -> Self {
        StateLanes {
            x: lanes!(|i| states[idx[i]].x_m),
            y: lanes!(|i| states[idx[i]].y_m),
            psi: lanes!(|i| states[idx[i]].psi_rad),
            u: lanes!(|i| states[idx[i]].u_mps),
            v: lanes!(|i| states[idx[i]].v_mps),
            r: lanes!(|i| states[idx[i]].r_radps),
            rudder: lanes!(|i| states[idx[i]].rudder_rad),
            rps: lanes!(|i| states[idx[i]].rps),
        }
    }

    /// Lane `i` as a ship state, with its engine's phase `engine`.
    pub fn lane(&self, i: usize, engine: Option<EngineState>) -> crate::ShipState {
        crate::ShipState {
            x_m: self.x.as_array()[i],
            y_m: self.y.as_array()[i],
            psi_rad: self.psi.as_array()[i],
            u_mps: self.u.as_array()[i],
            v_mps: self.v.as_array()[i],
            r_radps: self.r.as_array()[i],
            rudder_rad: self.rudder.as_array()[i],
            rps: self.rps.as_array()[i],
            engine,
        }
    }

    /// `if mask { a } else { b }` lane by lane.
    pub fn select(mask: F, a: &Self, b: &Self) -> Self {
        StateLanes {
            x: sel(mask, a.x, b.x),
            y: sel(mask, a.y, b.y),
            psi: sel(mask, a.psi, b.psi),
            u: sel(mask, a.u, b.u),
            v: sel(mask, a.v, b.v),
            r: sel(mask, a.r, b.r),
            rudder: sel(mask, a.rudder, b.rudder),
            rps: sel(mask, a.rps, b.rps),
        }
    }
}

/// Four ships' orders (the fields of [`crate::Controls`]).
#[derive(Debug, Clone, Copy)]
pub struct ControlLanes {
    pub rudder_order: F,
    pub rps_order: F,
}

impl ControlLanes {
    pub fn gather(c: [&crate::Controls; LANES]) -> Self {
        ControlLanes {
            rudder_order: lanes!(|i| c[i].rudder_order_rad),
            rps_order: lanes!(|i| c[i].rps_order),
        }
    }

    /// Lane `i` from `controls[idx[i]]`.
    #[inline]
    pub fn gather_at(controls: &[crate::Controls], idx: &[usize; LANES]) -> Self {
        ControlLanes {
            rudder_order: lanes!(|i| controls[idx[i]].rudder_order_rad),
            rps_order: lanes!(|i| controls[idx[i]].rps_order),
        }
    }
}

/// Advances a group of ships (four; eight and sixteen in [`crate::lanes::wide8`] and [`crate::lanes::wide16`]) by
/// `dt` seconds.
/// Returns the new states and the mask of lanes whose new state is finite; a lane that is
/// not keeps nothing of its result (the caller keeps the previous state, as
/// [`crate::StepError`] says).
///
/// Runs the copy of the step compiled for the width's vector registers where the CPU has
/// them (AVX2 for four and eight lanes, AVX-512 for sixteen; see [`crate::lanes::cpu`]), the portable
/// copy elsewhere: the same operations in the same order, so the same bits (see
/// [`crate::lanes::lane`]; the lane tests compare the copies).
#[inline]
pub fn rk4_lanes(
    model: &ModelLanes,
    s: &StateLanes,
    c: &ControlLanes,
    env: &EnvLanes,
    engine: Option<&EngineLanes>,
    dt: f64,
) -> (StateLanes, F) {
    #[cfg(target_arch = "x86_64")]
    if super::width::runs_vector() {
        #[allow(unsafe_code)] // The one unsafe block of the workspace (see the lints).
        // SAFETY: the CPU has the features the width's vector copy is compiled with
        // (AVX2, or the AVX-512 subsets), checked by `runs_vector`.
        return unsafe { super::width::rk4_lanes_vector(model, s, c, env, engine, dt) };
    }
    rk4_lanes_portable(model, s, c, env, engine, dt)
}

/// The step for the build's baseline target (SSE2 pairs on x86-64); public so that the
/// tests can check it against the copy [`rk4_lanes`] picks.
pub fn rk4_lanes_portable(
    model: &ModelLanes,
    s: &StateLanes,
    c: &ControlLanes,
    env: &EnvLanes,
    engine: Option<&EngineLanes>,
    dt: f64,
) -> (StateLanes, F) {
    rk4_body(model, s, c, env, engine, dt)
}

/// The step, inlined into each copy (the width's vector copy is in `width4.rs` and
/// `width8.rs`).
#[inline(always)]
pub(super) fn rk4_body(
    model: &ModelLanes,
    s: &StateLanes,
    c: &ControlLanes,
    env: &EnvLanes,
    engine: Option<&EngineLanes>,
    dt: f64,
) -> (StateLanes, F) {
    let gear = &model.gear;
    let half = splat(0.5 * dt);
    let dt_v = splat(dt);

    // Actuators in closed form (`Actuators::rudder_at`, `rps_at`).
    let rps_order = clamp(c.rps_order, gear.rps_max_astern, gear.rps_max_ahead);
    let target = clamp(c.rudder_order, -gear.max_rudder_rad, gear.max_rudder_rad);
    let delta_0 = s.rudder;
    let rate = gear.rudder_rate_radps;
    let delta_half = rudder_at(target, delta_0, rate, half);
    let delta_1 = rudder_at(target, delta_0, rate, dt_v);
    let settled = s.rps.simd_eq(rps_order);
    let (n_0, n_half, n_1) = if settled.all() {
        (rps_order, rps_order, rps_order)
    } else {
        let lag = gear.engine_time_constant_s;
        (
            sel(settled, rps_order, s.rps),
            rps_at(settled, rps_order, s.rps, lag, half),
            rps_at(settled, rps_order, s.rps, lag, dt_v),
        )
    };

    let y0 = [s.x, s.y, s.psi, s.u, s.v, s.r];
    // One sine and cosine per distinct rudder angle (equal angles give equal bits, so
    // reusing them is exact), and the heading's stages rotated from the step's start.
    let helm_0 = HelmLanes::new(delta_0);
    let helm_half = if delta_half.simd_eq(delta_0).all() {
        helm_0
    } else {
        HelmLanes::new(delta_half)
    };
    let helm_1 = if delta_1.simd_eq(delta_half).all() {
        helm_half
    } else {
        HelmLanes::new(delta_1)
    };
    let (sin_psi, cos_psi) = s.psi.sin_cos();
    let stage = |sc: (F, F), helm: HelmLanes, n: F| StageInputs {
        sin_psi: sc.0,
        cos_psi: sc.1,
        helm,
        n,
    };
    // A lane with an engine integrates its revolutions (ṅ from the shaft); the others
    // take the lag's closed form as before.
    let (on, n_start) = match engine {
        Some(e) => (e.on, s.rps),
        None => (F::ZERO, s.rps),
    };
    let n_stage = |closed: F, h: F, kn: F| sel(on, n_start + h * kn, closed);
    let (k1, kn1) = derivatives_with_shaft(
        model,
        &y0,
        &stage((sin_psi, cos_psi), helm_0, sel(on, n_start, n_0)),
        env,
        engine,
    );
    let (k2, kn2) = derivatives_with_shaft(
        model,
        &axpy(&y0, half, &k1),
        &stage(
            rotated(sin_psi, cos_psi, half * k1[2]),
            helm_half,
            n_stage(n_half, half, kn1),
        ),
        env,
        engine,
    );
    let (k3, kn3) = derivatives_with_shaft(
        model,
        &axpy(&y0, half, &k2),
        &stage(
            rotated(sin_psi, cos_psi, half * k2[2]),
            helm_half,
            n_stage(n_half, half, kn2),
        ),
        env,
        engine,
    );
    let (k4, kn4) = derivatives_with_shaft(
        model,
        &axpy(&y0, dt_v, &k3),
        &stage(
            rotated(sin_psi, cos_psi, dt_v * k3[2]),
            helm_1,
            n_stage(n_1, dt_v, kn3),
        ),
        env,
        engine,
    );
    let sixth = splat(dt / 6.0);
    // Component by component, written out: as a loop over the six, the compiler
    // vectorised across the components and moved every lane through gathers and
    // scatters on the stack; as a closure, it was left a call compiled without the
    // vector copy's features (perf, docs/performance.md session 23). Same operations.
    let y = [
        rk4_sum(y0[0], k1[0], k2[0], k3[0], k4[0], sixth),
        rk4_sum(y0[1], k1[1], k2[1], k3[1], k4[1], sixth),
        rk4_sum(y0[2], k1[2], k2[2], k3[2], k4[2], sixth),
        rk4_sum(y0[3], k1[3], k2[3], k3[3], k4[3], sixth),
        rk4_sum(y0[4], k1[4], k2[4], k3[4], k4[4], sixth),
        rk4_sum(y0[5], k1[5], k2[5], k3[5], k4[5], sixth),
    ];
    let n_1 = sel(on, rk4_sum(n_start, kn1, kn2, kn3, kn4, sixth), n_1);
    let next = StateLanes {
        x: y[0],
        y: y[1],
        psi: y[2],
        u: y[3],
        v: y[4],
        r: y[5],
        rudder: delta_1,
        rps: n_1,
    };
    let finite = all_finite([y[0], y[1], y[2], y[3], y[4], y[5], delta_1, n_1]);
    (next, finite)
}

/// The rudder's angle `tau` seconds into the step, from `delta_0` towards `target` at
/// `rate` rad/s (`Actuators::rudder_at`). A function, not a closure: a closure called
/// twice was left a call, compiled without the vector copy's features.
#[inline(always)]
fn rudder_at(target: F, delta_0: F, rate: F, tau: F) -> F {
    let travel = rate * tau;
    let gap = target - delta_0;
    sel(
        gap.abs().simd_le(travel),
        target,
        sel(gap.simd_gt(F::ZERO), delta_0 + travel, delta_0 - travel),
    )
}

/// The revolutions `tau` seconds into the step under the engine lag of time constant
/// `lag` (`Actuators::rps_at`); lanes `settled` stand on their order.
#[inline(always)]
fn rps_at(settled: F, order: F, start: F, lag: F, tau: F) -> F {
    let d = (-tau / lag).exp();
    sel(settled, order, order + (start - order) * d)
}

/// (sin, cos) of ψ + Δ from those of ψ (see the scalar `rotated` in
/// [`crate::reference`]): short Taylor series for |Δ| ≤ 0.1, exact to well below an ulp
/// there (truncation < 3·10⁻¹⁹); larger changes, from extreme states, take `sin_cos`.
#[inline(always)]
fn rotated(sin_psi: F, cos_psi: F, delta: F) -> (F, F) {
    let one = F::ONE;
    let d2 = delta * delta;
    // Multiplications by the reciprocals (constant-folded) rather than divisions.
    let mut s = delta
        * (one
            - d2 * splat(1.0 / 6.0)
                * (one
                    - d2 * splat(1.0 / 20.0)
                        * (one - d2 * splat(1.0 / 42.0) * (one - d2 * splat(1.0 / 72.0)))));
    let mut c = one
        - d2 * splat(0.5)
            * (one
                - d2 * splat(1.0 / 12.0)
                    * (one
                        - d2 * splat(1.0 / 30.0)
                            * (one - d2 * splat(1.0 / 56.0) * (one - d2 * splat(1.0 / 90.0)))));
    let big = delta.abs().simd_gt(splat(0.1));
    if big.any() {
        let (bs, bc) = delta.sin_cos();
        s = sel(big, bs, s);
        c = sel(big, bc, c);
    }
    (sin_psi * c + cos_psi * s, cos_psi * c - sin_psi * s)
}

/// `y0 + h/6 · (k1 + 2 k2 + 2 k3 + k4)`, `sixth` being h/6.
#[inline(always)]
fn rk4_sum(y0: F, k1: F, k2: F, k3: F, k4: F, sixth: F) -> F {
    let two = splat(2.0);
    y0 + sixth * (k1 + two * k2 + two * k3 + k4)
}

/// `y + h k`, component by component, written out (as the step's last sum).
#[inline(always)]
fn axpy(y: &[F; 6], h: F, k: &[F; 6]) -> [F; 6] {
    [
        y[0] + h * k[0],
        y[1] + h * k[1],
        y[2] + h * k[2],
        y[3] + h * k[3],
        y[4] + h * k[4],
        y[5] + h * k[5],
    ]
}

#[cfg(test)]
mod tests {
    use super::super::batch::{EnvLanes, ModelLanes};
    use super::super::shaft::EngineLanes;
    use super::super::simd::{F, LANES};
    use super::{rk4_lanes, rk4_lanes_portable, ControlLanes, StateLanes};
    use crate::{Controls, Environment, ShipModel, ShipSpec, ShipState, DEFAULT_DT_S};

    fn preset(text: &str) -> ShipModel {
        let spec: ShipSpec = toml::from_str(text).expect("preset parses");
        ShipModel::new(spec).expect("valid")
    }

    /// Both copies of the step (of this width: the AVX2 or the AVX-512 copy against the
    /// portable one), different ships in the lanes (one family per group),
    /// through hard-over turns, engine changes, astern, wind and current, and lanes that
    /// blow up or carry headings far beyond a turn: the same finite-lane mask and the
    /// same bits in every finite lane, every step.
    #[test]
    fn the_dispatched_step_and_the_portable_step_give_the_same_bits() {
        let paper = [
            preset(include_str!("../../../../config/ships/esso-osaka-3m.toml")),
            preset(include_str!("../../../../config/ships/esso-osaka.toml")),
        ];
        let standard = [
            preset(include_str!("../../../../config/ships/kvlcc2-l7.toml")),
            preset(include_str!("../../../../config/ships/kvlcc2.toml")),
        ];
        let windy = Environment {
            current_north_mps: 0.3,
            current_east_mps: -0.2,
            wind_north_mps: -8.0,
            wind_east_mps: 5.0,
        };
        println!(
            "{LANES} lanes, vector copy run: {}",
            super::super::width::runs_vector()
        );
        for family in [&paper, &standard] {
            let m: [&ShipModel; LANES] = std::array::from_fn(|i| &family[[0, 1, 1, 0][i % 4]]);
            let lanes = ModelLanes::gather(m.map(|m| m.consts()));
            for env in [Environment::CALM, windy] {
                let env = EnvLanes::splat(&env);
                // Lanes past the fourth take the first four's starts, turned and slowed.
                let mut states: [ShipState; LANES] = std::array::from_fn(|i| {
                    let rps = m[i].spec.approach.rps;
                    let later = (i / 4) as f64;
                    ShipState {
                        psi_rad: [0.0, 1.0e3, -2.5, 7.0e15][i % 4] + 0.7 * later,
                        u_mps: [0.5, -0.2, 0.0, 1.0][i % 4] * m[i].length_m().sqrt()
                            / (1.0 + later),
                        rps: rps * [1.0, -0.5, 0.0, 0.7][i % 4],
                        ..ShipState::default()
                    }
                });
                for k in 0..800 {
                    let c: [Controls; LANES] = std::array::from_fn(|i| Controls {
                        rudder_order_rad: f64::to_radians(
                            [35.0, -20.0, 10.0, 0.0][((k + 37 * i) / 100 + i) % 4],
                        ),
                        rps_order: m[i].spec.approach.rps
                            * [1.0, -0.8, 0.3, 0.0][(k / 200 + i + i / 4) % 4],
                    });
                    let mut c = ControlLanes::gather(std::array::from_fn(|i| &c[i]));
                    if k == 500 {
                        // One lane's order becomes NaN: its state goes non-finite.
                        let mut o = *c.rps_order.as_array();
                        o[2] = f64::NAN;
                        c.rps_order = F::new(o);
                    }
                    let s = StateLanes::gather(std::array::from_fn(|i| &states[i]));
                    let mut phases = states.map(|s| s.engine);
                    let specs = m.map(|m| m.spec.engine.as_ref());
                    let orders = *c.rps_order.as_array();
                    let rps = *s.rps.as_array();
                    let e =
                        EngineLanes::prepare(None, specs, &mut phases, orders, rps, DEFAULT_DT_S);
                    let (a, fa) = rk4_lanes(&lanes, &s, &c, &env, e.as_ref(), DEFAULT_DT_S);
                    let (b, fb) =
                        rk4_lanes_portable(&lanes, &s, &c, &env, e.as_ref(), DEFAULT_DT_S);
                    assert_eq!(fa.to_bits(), fb.to_bits(), "step {k}");
                    if k == 500 {
                        let all = (1 << LANES) - 1;
                        assert_eq!(
                            fa.to_bitmask(),
                            all & !0b100,
                            "the NaN order blows lane 2 up"
                        );
                    }
                    for (i, state) in states.iter_mut().enumerate() {
                        let (p, q) = (a.lane(i, phases[i]), b.lane(i, phases[i]));
                        let bits = ShipState::bits;
                        // A non-finite lane is refused by every caller, so only the
                        // mask must agree there: the sign and payload of a NaN may differ
                        // (x86 passes an operand's NaN on, and the two copies may order
                        // a commutative operation's operands differently).
                        if fa.to_bits()[i] != 0 {
                            assert_eq!(bits(&p), bits(&q), "step {k} lane {i}");
                            *state = p;
                        }
                    }
                }
            }
        }
    }
}
