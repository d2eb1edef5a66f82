//! The force formulas and the derivative function of both model families, four ships at
//! a time: the production form of [`crate::paper`], [`crate::standard`] and
//! [`crate::wind`].
//!
//! Layout: structure of arrays, one [`F`] (four `f64` lanes, eight and sixteen in
//! [`crate::lanes::wide8`] and [`crate::lanes::wide16`]) per quantity, one ship per
//! lane. One derivative evaluation is a long chain of dependent divisions, square roots
//! and transcendental calls; a lone ship is latency-bound, so running four independent
//! ships through the same instructions is what buys the speed (docs/physics.md §10:
//! 430–540 ns scalar, ≈ 150 ns per ship-step with `f64x4` lanes). Every formula is the
//! scalar one term for term, in the same order of operations, with each branch turned
//! into a per-lane select (see [`crate::lanes::simd`]); the scalar modules remain as the
//! documented reference and as the oracle of the tests, which check agreement to the last
//! few bits (the SIMD `atan2`/`exp`/`sin_cos` differ from libm there).
//!
//! A group of lanes shares a model *family* (which formulas run); the constants are per
//! lane ([`crate::lanes::consts`]).

use super::consts::{EnvelopeLanes, FourierLanes, PaperLanes, PropLanes, StandardLanes, WindLanes};
use super::governor::governed_n_dot;
use super::lane::lanes;
use super::shaft::{in_ship_range, series_load, EngineLanes, ShaftLoad};
use super::simd::{clamp, clamp_abs, max0, saturated_ratio, sel, splat, yaw_rate_split, F, LANES};
use std::f64::consts::{FRAC_PI_2, PI};

pub use super::model_lanes::{HydroLanes, ModelLanes};

/// The surroundings of four ships over one step (see [`crate::Environment`]).
#[derive(Debug, Clone, Copy)]
pub struct EnvLanes {
    pub current_north: F,
    pub current_east: F,
    pub wind_north: F,
    pub wind_east: F,
    /// The external forces ([`crate::ExternalForce`]) and the lanes that have one; `None`
    /// where no lane has.
    pub external: Option<(F, ForceLanes)>,
}

impl EnvLanes {
    pub fn splat(e: &crate::Environment) -> Self {
        EnvLanes {
            current_north: splat(e.current_north_mps),
            current_east: splat(e.current_east_mps),
            wind_north: splat(e.wind_north_mps),
            wind_east: splat(e.wind_east_mps),
            external: None,
        }
    }

    pub fn gather(e: [&crate::Environment; LANES]) -> Self {
        EnvLanes {
            current_north: lanes!(|i| e[i].current_north_mps),
            current_east: lanes!(|i| e[i].current_east_mps),
            wind_north: lanes!(|i| e[i].wind_north_mps),
            wind_east: lanes!(|i| e[i].wind_east_mps),
            external: None,
        }
    }

    /// These surroundings with the four lanes' external forces, if any is not zero.
    pub fn with_external(mut self, f: [&crate::ExternalForce; LANES]) -> Self {
        if f.iter().all(|f| f.is_zero()) {
            self.external = None;
            return self;
        }
        let live = lanes!(|i| if f[i].is_zero() { 0.0 } else { 1.0 }).simd_ne(F::ZERO);
        self.external = Some((
            live,
            ForceLanes {
                x: lanes!(|i| f[i].x_n),
                y: lanes!(|i| f[i].y_n),
                n: lanes!(|i| f[i].n_nm),
            },
        ));
        self
    }
}

/// X (N), Y (N), N (N·m), body axes at the model's origin.
#[derive(Debug, Clone, Copy)]
pub struct ForceLanes {
    pub x: F,
    pub y: F,
    pub n: F,
}

/// The rudder angle with its sine and cosine (see [`crate::kinematics::Helm`]).
#[derive(Debug, Clone, Copy)]
pub struct HelmLanes {
    pub delta: F,
    pub sin: F,
    pub cos: F,
}

impl HelmLanes {
    #[inline(always)]
    pub fn new(delta: F) -> Self {
        let (sin, cos) = delta.sin_cos();
        HelmLanes { delta, sin, cos }
    }
}

/// Through-water motion with its speed and drift angle atan2(−v, |u|) (see
/// [`crate::kinematics::Motion`]).
#[derive(Debug, Clone, Copy)]
pub struct MotionLanes {
    pub u: F,
    pub v: F,
    pub r: F,
    pub speed: F,
    pub beta: F,
}

impl MotionLanes {
    #[inline(always)]
    pub fn new(u: F, v: F, r: F) -> Self {
        MotionLanes {
            u,
            v,
            r,
            speed: (u * u + v * v).sqrt(),
            beta: (-v).atan2(u.abs()),
        }
    }
}

/// Hydrodynamic forces of four ships of one family.
#[inline(always)]
pub fn forces(h: &HydroLanes, m: &MotionLanes, helm: &HelmLanes, n: F) -> ForceLanes {
    forces_and_torque(h, None, m, helm, n, None).0
}

/// The four-quadrant propeller of a lane group, when any lane has one.
pub type PropRef<'a> = Option<(&'a PropLanes, &'a FourierLanes, &'a EnvelopeLanes)>;

/// Hydrodynamic forces and what the propeller gives the shaft: its torque (0 in lanes
/// without a four-quadrant propeller), or ṅ itself where `engine` lets it be found without
/// the torque ([`ShaftLoad`]). With `prop`, lanes that have one take the series' thrust
/// wherever their own polynomial is not fitted; the others, and every lane in the fitted
/// range, keep the polynomial's bits.
#[inline(always)]
pub fn forces_and_torque(
    h: &HydroLanes,
    prop: PropRef<'_>,
    m: &MotionLanes,
    helm: &HelmLanes,
    n: F,
    engine: Option<&EngineLanes>,
) -> (ForceLanes, ShaftLoad) {
    match h {
        HydroLanes::Paper(p) => paper_forces(p, prop, m, helm, n, engine),
        HydroLanes::Standard(s) => standard_forces(s, prop, m, helm, n, engine),
    }
}

/// The thrust of a lane group with the four-quadrant propeller joined where a lane has it,
/// and what it gives the shaft.
///
/// Where no lane takes the series' thrust, the series is summed only for the torque, and
/// the torque only for ṅ: without an engine ṅ is 0, and with one [`governed_n_dot`] finds
/// ṅ's bits from the torque envelope wherever every engine runs under its governor within
/// its limits. The series (a quarter of the step) is summed only where neither holds.
#[inline(always)]
fn joined_thrust(
    prop: PropRef<'_>,
    engine: Option<&EngineLanes>,
    polynomial: F,
    u_p: F,
    n: F,
) -> (F, ShaftLoad) {
    match prop {
        None => (polynomial, ShaftLoad::Torque(F::ZERO)),
        Some((p, f, envelope)) => {
            let on = p.on.simd_ne(F::ZERO);
            // The series' thrust is summed only when some lane takes it.
            let series_thrust = on & !in_ship_range(p, u_p, n);
            let with_thrust = series_thrust.any();
            if !with_thrust {
                match engine {
                    None => return (polynomial, ShaftLoad::NDot(F::ZERO)),
                    Some(e) => {
                        if let Some(n_dot) = governed_n_dot(e, p, envelope, u_p, n) {
                            return (polynomial, ShaftLoad::NDot(n_dot));
                        }
                    }
                }
            }
            let (thrust, torque) = series_load(p, f, u_p, n, with_thrust);
            let thrust = if with_thrust {
                sel(series_thrust, thrust, polynomial)
            } else {
                polynomial
            };
            (thrust, ShaftLoad::Torque(sel(on, torque, F::ZERO)))
        }
    }
}

/// `f` plus the reversed propeller's side force and moment in the lanes that have one and
/// turn astern ([`crate::side_force::ReversedSideForce::forces`], same operations); the
/// other lanes keep `f`'s bits.
#[inline(always)]
fn with_side_force(prop: PropRef<'_>, f: ForceLanes, u: F, n: F) -> ForceLanes {
    let Some((p, _, _)) = prop else {
        return f;
    };
    let zero = F::ZERO;
    let live = p.side_on.simd_ne(zero) & n.simd_lt(zero);
    // Ahead no lane turns astern: every lane would keep `f`'s bits, so skip the sums.
    if !live.any() {
        return f;
    }
    let a = n * p.side_diameter;
    let a2 = a * a;
    let ua = u * a;
    let still = u.simd_lt(p.side_j_high * a);
    let middle = u.simd_le(p.side_j_low * a);
    let cy = sel(
        still,
        p.side_y5 * a2,
        sel(
            middle,
            p.side_y1 * a2 + p.side_y2 * ua,
            p.side_y3 * a2 + p.side_y4 * ua,
        ),
    );
    let cn = sel(
        still,
        p.side_n5 * a2,
        sel(
            middle,
            p.side_n1 * a2 + p.side_n2 * ua,
            p.side_n3 * a2 + p.side_n4 * ua,
        ),
    );
    let side = p.side_y_scale * cy;
    let moment = p.side_n_scale * cn + p.side_moment_x * side;
    ForceLanes {
        x: f.x,
        y: sel(live, f.y + side, f.y),
        n: sel(live, f.n + moment, f.n),
    }
}

/// K_T thrust of [`crate::propeller::Propeller::thrust`], lane by lane.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn thrust(k0: F, k1: F, k2: F, scale: F, inv_d: F, inv_d2: F, astern: F, u_p: F, n: F) -> F {
    let zero = F::ZERO;
    let drag = sel(u_p.simd_gt(zero), k2 * u_p * u_p * inv_d2, zero);
    let ahead_inflow = scale * (k0 * n * n + k1 * n * u_p * inv_d + drag);
    let astern_inflow = scale * k0 * n * n;
    let reversed = scale * (-astern * k0 * n * n + drag);
    sel(
        n.simd_ge(zero),
        sel(u_p.simd_ge(zero), ahead_inflow, astern_inflow),
        reversed,
    )
}

/// [`crate::paper::PaperModel::forces_at`], lane by lane.
#[inline(always)]
fn paper_forces(
    c: &PaperLanes,
    prop: PropRef<'_>,
    m: &MotionLanes,
    helm: &HelmLanes,
    n: F,
    engine: Option<&EngineLanes>,
) -> (ForceLanes, ShaftLoad) {
    let zero = F::ZERO;
    let one = F::ONE;
    let (u, v, r, speed, beta) = (m.u, m.v, m.r, m.speed, m.beta);
    let ahead = u.simd_ge(zero);

    // Hull (eq. 3), astern by the fore-aft mirror.
    let r_h = sel(ahead, r, -r);
    let u2 = speed * speed;
    let b = clamp_abs(beta, c.max_drift_rad);
    let (rl, n_crossflow) = yaw_rate_split(r_h * c.length, speed, c.max_yaw_rate, c.crossflow_cd);
    let b_u2 = b * u2;
    let r_u2 = rl * speed;
    let rr_u2 = rl * rl;
    let hx = c.x_uu * u2
        + c.x_bb * b * b_u2
        + c.x_br * b * r_u2
        + c.x_rr * rr_u2
        + c.x_bbbb * b * b * b * b_u2;
    let hy = c.y_b * b_u2
        + c.y_r * r_u2
        + c.y_bb * b * b.abs() * u2
        + c.y_rr * rl * rl.abs()
        + c.y_bbr * b * b * r_u2
        + c.y_brr * b * rr_u2;
    let hn = c.n_b * b_u2
        + c.n_r * r_u2
        + c.n_bb * b * b.abs() * u2
        + c.n_rr * rl * rl.abs()
        + c.n_bbr * b * b * r_u2
        + c.n_brr * b * rr_u2
        + n_crossflow;
    let hull_x = c.half_rho_l_d * hx;
    let hull_y = c.half_rho_l_d * hy;
    let hull_n = c.half_rho_l2_d * hn;
    let hull_x = sel(ahead, hull_x, -hull_x);
    let hull_n = sel(ahead, hull_n, -hull_n);

    // Wake (eq. 5): no hull wake astern.
    let z = saturated_ratio(v + c.x_p_l * r, speed, c.wake_arg_max);
    let wake = sel(ahead, c.one_w_p0 + c.tau * z.abs() + c.c_p * z * z, one);

    let x_p = thrust(
        c.k0,
        c.k1,
        c.k2,
        c.thrust_scale,
        c.inv_diameter,
        c.inv_diameter2,
        c.astern_ratio,
        u * wake,
        n,
    );
    let (x_p, torque) = joined_thrust(prop, engine, x_p, u * wake, n);

    // Rudder (eqs. 6–9).
    let stbd = helm.delta.simd_ge(zero);
    let big_c = sel(stbd, c.c_stbd, c.c_port);
    let w_p = one - wake;
    let w_r = sel(ahead, c.rudder_wake_ratio * w_p, zero);
    let one_w_r = one - w_r;
    let bb = one_w_r * u;
    let inflow_u2 = c.rudder_inflow_u2.simd_ne(zero);
    let base = sel(inflow_u2, bb * bb, one_w_r * one_w_r);
    // The propeller race, [`crate::paper::PaperModel::race_term`].
    let race = {
        let np = n * c.pitch_m;
        let inflow = sel(c.slip_propeller_inflow.simd_ne(zero), wake * u, one_w_r * u);
        let s = clamp(one - inflow / np, zero, one);
        let k = splat(0.6) * wake / one_w_r;
        let race = c.eta * k * s * (splat(2.0) - (splat(2.0) - k) * s) * np * np;
        // The literal print's form, only where a lane takes it: with every lane on the
        // squared inflow it is never selected, and its division sits on the step's chain.
        let literal = if inflow_u2.all() {
            zero
        } else {
            let g_den = (one - s) * (one - s);
            sel(
                g_den.simd_gt(zero),
                one_w_r * one_w_r * race / (np * np * g_den),
                zero,
            )
        };
        sel(n.simd_le(zero), zero, sel(inflow_u2, race, literal))
    };
    let u_r2 = sel(ahead, base + big_c * race, bb * bb);
    let r_m = sel(ahead, r, -r);
    let flow_sign = sel(ahead, one, -one);
    let scale = sel(ahead, c.rudder_scale, c.rudder_scale_astern);
    let beta_r = saturated_ratio(
        beta * speed - c.l_r * r_m * c.length,
        speed,
        splat(FRAC_PI_2),
    );
    let gamma = sel(
        c.gamma_by_inflow.simd_ne(zero),
        sel(beta_r.simd_ge(zero), c.gamma_stbd, c.gamma_port),
        sel(stbd, c.gamma_stbd, c.gamma_port),
    );
    let (sin_g, cos_g) = (flow_sign * gamma * beta_r).sin_cos();
    let f_n = scale * u_r2 * (helm.sin * cos_g - helm.cos * sin_g);
    let f = ForceLanes {
        x: hull_x + x_p + c.rudder_x * f_n * helm.sin,
        y: hull_y + c.rudder_y * f_n * helm.cos,
        n: hull_n + c.rudder_n * f_n * helm.cos,
    };
    (with_side_force(prop, f, u, n), torque)
}

/// [`crate::standard::StandardModel::forces_at`], lane by lane.
#[inline(always)]
fn standard_forces(
    c: &StandardLanes,
    prop: PropRef<'_>,
    m: &MotionLanes,
    helm: &HelmLanes,
    n: F,
    engine: Option<&EngineLanes>,
) -> (ForceLanes, ShaftLoad) {
    let zero = F::ZERO;
    let one = F::ONE;
    let (u, v, r, speed, beta) = (m.u, m.v, m.r, m.speed, m.beta);
    let ahead = u.simd_ge(zero);

    // Hull, astern by the fore-aft mirror.
    let r_h = sel(ahead, r, -r);
    let u2 = speed * speed;
    let vp = clamp_abs(saturated_ratio(v, speed, one), c.max_drift_sin);
    let (rl, n_crossflow) = yaw_rate_split(r_h * c.length, speed, c.max_yaw_rate, c.crossflow_cd);
    let rs = saturated_ratio(rl, speed, c.max_yaw_rate);
    let v_u2 = vp * u2;
    let r_u2 = rl * speed;
    let rr_u2 = rl * rl;
    let hx = c.minus_r_0 * u2
        + c.x_vv * vp * v_u2
        + c.x_vr * vp * r_u2
        + c.x_rr * rr_u2
        + c.x_vvvv * vp * vp * vp * v_u2;
    let hy = c.y_v * v_u2
        + c.y_r * r_u2
        + c.y_vvv * vp * vp * v_u2
        + c.y_vvr * vp * vp * r_u2
        + c.y_vrr * vp * rr_u2
        + c.y_rrr * rr_u2 * rs;
    let hn = c.n_v * v_u2
        + c.n_r * r_u2
        + c.n_vvv * vp * vp * v_u2
        + c.n_vvr * vp * vp * r_u2
        + c.n_vrr * vp * rr_u2
        + c.n_rrr * rr_u2 * rs
        + n_crossflow;
    let hull_x = c.half_rho_l_d * hx;
    let hull_y = c.half_rho_l_d * hy;
    let hull_n = c.half_rho_l2_d * hn;
    let hull_x = sel(ahead, hull_x, -hull_x);
    let hull_n = sel(ahead, hull_n, -hull_n);

    // Wake, exponential form; none astern.
    let beta_p = saturated_ratio(beta * speed - c.x_p * r * c.length, speed, splat(PI));
    let c_2_m1 = sel(beta_p.simd_gt(zero), c.c_2_plus_m1, c.c_2_minus_m1);
    let wake = sel(
        ahead,
        c.one_w_p0 * (one + (one - (c.minus_c_1 * beta_p.abs()).exp()) * c_2_m1),
        one,
    );
    let u_p = u * wake;
    let x_p = thrust(
        c.k0,
        c.k1,
        c.k2,
        c.thrust_scale,
        c.inv_diameter,
        c.inv_diameter2,
        c.astern_ratio,
        u_p,
        n,
    );
    let (x_p, torque) = joined_thrust(prop, engine, x_p, u_p, n);

    // Rudder.
    let nd = max0(n) * c.diameter;
    let kt_n2d2 = c.k0 * nd * nd + c.k1 * nd * u_p + c.k2 * u_p * u_p;
    let jet = max0(u_p * u_p + splat(8.0 / PI) * kt_n2d2).sqrt();
    let inner = u_p + c.kappa * (jet - u_p);
    let u_r_ahead = c.epsilon * (c.eta * inner * inner + c.one_eta * u_p * u_p).sqrt();
    let u_r = sel(ahead, u_r_ahead, c.epsilon * u_p.abs());
    let r_m = sel(ahead, r, -r);
    let flow_sign = sel(ahead, one, -one);
    let scale = sel(ahead, c.rudder_scale, c.rudder_scale_astern);
    let beta_r_u = beta * speed - c.l_r * r_m * c.length;
    let gamma = sel(beta_r_u.simd_gt(zero), c.gamma_r_plus, c.gamma_r_minus);
    let v_r = gamma * beta_r_u;
    let u_r_total = (u_r * u_r + v_r * v_r).sqrt();
    let f_n = scale * u_r_total * (u_r * helm.sin - flow_sign * v_r * helm.cos);
    let f = ForceLanes {
        x: hull_x + x_p + c.rudder_x * f_n * helm.sin,
        y: hull_y + c.rudder_y * f_n * helm.cos,
        n: hull_n + c.rudder_n * f_n * helm.cos,
    };
    (with_side_force(prop, f, u, n), torque)
}

/// The wind's force ([`crate::ShipModel`]'s apparent wind and
/// [`crate::wind::WindModel::forces`]), and the mask of lanes it applies to: a ship with
/// windage in a wind that is not calm. `None` when no lane has wind, which skips the
/// evaluation.
#[inline(always)]
pub fn wind_forces(
    w: &WindLanes,
    u: F,
    v: F,
    sin_psi: F,
    cos_psi: F,
    env: &EnvLanes,
) -> Option<(F, ForceLanes)> {
    let zero = F::ZERO;
    let one = F::ONE;
    let calm = env.wind_north.simd_eq(zero) & env.wind_east.simd_eq(zero);
    let live = w.present.simd_ne(zero) & !calm;
    if !live.any() {
        return None;
    }
    let air_n = env.wind_north - env.current_north;
    let air_e = env.wind_east - env.current_east;
    let w_x = air_n * cos_psi + air_e * sin_psi - u;
    let w_y = -air_n * sin_psi + air_e * cos_psi - v;
    let u2 = w_x * w_x + w_y * w_y;
    // The air moving aft (w_x < 0) comes from ahead; moving to port, from starboard.
    let from = (-w_y).atan2(-w_x);
    let side = sel(from.simd_lt(zero), -one, one);
    let psi_a = from.abs();
    let head = psi_a.simd_le(splat(FRAC_PI_2));
    let c_lf = sel(head, w.head_lf, w.stern_lf);
    let c_xli = sel(head, w.head_xli, w.stern_xli);
    let c_alf = sel(head, w.head_alf, w.stern_alf);
    let c_yli = sel(head, w.head_yli, w.stern_yli);
    let (s, c) = psi_a.sin_cos();
    let half = splat(0.5);
    let c_x = c_lf * c + c_xli * (s - half * s * c * c) * s * c + c_alf * s * c * c * c;
    let c_y = w.c_cf * s * s + c_yli * (c + half * s * s * c) * s * c;
    let c_n = c_y * (splat(0.927) * w.c_over_l - splat(0.149) * (psi_a - splat(FRAC_PI_2)));
    // No apparent wind: no force (the scalar code returns zeros there).
    let still = u2.simd_eq(zero);
    let f = ForceLanes {
        x: sel(still, zero, w.x_scale * c_x * u2),
        y: sel(still, zero, -side * w.y_scale * c_y * u2),
        n: sel(still, zero, -side * w.n_scale * c_n * u2),
    };
    Some((live, f))
}

/// One stage's inputs besides the state: heading sine and cosine, the rudder, the
/// revolutions.
#[derive(Debug, Clone, Copy)]
pub struct StageInputs {
    pub sin_psi: F,
    pub cos_psi: F,
    pub helm: HelmLanes,
    pub n: F,
}

/// d/dt of `[x, y, ψ, u, v, r]` for four ships ([`crate::ShipModel::derivatives`]).
#[inline(always)]
pub fn derivatives(model: &ModelLanes, s: &[F; 6], k: &StageInputs, env: &EnvLanes) -> [F; 6] {
    derivatives_with_shaft(model, s, k, env, None).0
}

/// [`derivatives`] and ṅ, with `engine` for a lane group where any lane has an engine
/// (ṅ is 0 in the lanes without one, and everywhere when `engine` is `None`).
#[inline(always)]
pub fn derivatives_with_shaft(
    model: &ModelLanes,
    s: &[F; 6],
    k: &StageInputs,
    env: &EnvLanes,
    engine: Option<&EngineLanes>,
) -> ([F; 6], F) {
    let [_, _, _, u, v, r] = *s;
    let motion = MotionLanes::new(u, v, r);
    // The series is evaluated only for a group where a lane has a four-quadrant
    // propeller: every other group runs exactly the code it ran before.
    let prop = model.prop.on.simd_ne(F::ZERO).any().then_some((
        &model.prop,
        &model.fourier,
        &model.envelope,
    ));
    let (mut f, load) = forces_and_torque(&model.hydro, prop, &motion, &k.helm, k.n, engine);
    // Added only where present, so that calm water is bit for bit the calm result.
    if let Some((live, w)) = wind_forces(&model.wind, u, v, k.sin_psi, k.cos_psi, env) {
        f.x = sel(live, f.x + w.x, f.x);
        f.y = sel(live, f.y + w.y, f.y);
        f.n = sel(live, f.n + w.n, f.n);
    }
    // The same for the forces of confined water: only the lanes that have one.
    if let Some((live, e)) = &env.external {
        f.x = sel(*live, f.x + e.x, f.x);
        f.y = sel(*live, f.y + e.y, f.y);
        f.n = sel(*live, f.n + e.n, f.n);
    }
    let acc = accelerations(&model.hydro, &f, u, v, r);
    // A `match`, not `Option::map_or`: the generic `map_or` was not inlined, so the shaft
    // ran out of line in baseline (SSE2) code even in the AVX2 copy of the step.
    let n_dot = match (engine, load) {
        (Some(e), ShaftLoad::Torque(q)) => e.shaft_acceleration(k.n, q),
        (Some(_), ShaftLoad::NDot(n_dot)) => n_dot,
        (None, _) => F::ZERO,
    };
    (
        [
            u * k.cos_psi - v * k.sin_psi + env.current_north,
            u * k.sin_psi + v * k.cos_psi + env.current_east,
            r,
            acc[0],
            acc[1],
            acc[2],
        ],
        n_dot,
    )
}

/// The equations of motion of each family solved for (u̇, v̇, ṙ).
#[inline(always)]
fn accelerations(h: &HydroLanes, f: &ForceLanes, u: F, v: F, r: F) -> [F; 3] {
    match h {
        HydroLanes::Paper(c) => [
            (f.x + c.sway_mass * v * r) * c.inv_surge_mass,
            (f.y - c.surge_mass * u * r) * c.inv_sway_mass,
            f.n * c.inv_yaw_inertia,
        ],
        HydroLanes::Standard(c) => {
            let u_dot = (f.x + c.sway_mass * v * r + c.x_g_m * r * r) * c.inv_surge_mass;
            let rhs_y = f.y - c.surge_mass * u * r;
            let rhs_n = f.n - c.x_g_m * u * r;
            [
                u_dot,
                c.inv_00 * rhs_y + c.inv_01 * rhs_n,
                c.inv_10 * rhs_y + c.inv_11 * rhs_n,
            ]
        }
    }
}
