//! The governed shaft's ṅ of a lane group found from the propeller's torque envelope
//! ([`crate::four_quadrant::TorqueEnvelope`]) instead of the four-quadrant series, with the
//! series' bits: the argument is in docs/physics.md §10 (session 22), the formulas it
//! stands in for in [`crate::lanes::shaft`].

use std::f64::consts::PI;

use super::consts::{EnvelopeLanes, PropLanes};
use super::shaft::{in_ship_range, EngineLanes};
use super::simd::{sel, splat, F};
use crate::four_quadrant::envelope::estrin;

/// ṅ of every lane, bit for bit what [`EngineLanes::shaft_acceleration`] gives with the
/// series' torque, found from the torque envelope
/// ([`crate::four_quadrant::TorqueEnvelope`]) instead of the series; `None` unless every
/// lane with an engine runs under its governor, inside its torque limits, in the range
/// where the ship's polynomial gives the thrust, and its torque is bounded within one
/// binade.
///
/// Why the bits are the same (docs/physics.md §10, session 22). The governor asks for
/// W = fl(Q + p), Q the propeller's torque as the series computes it and p = 2πI·a its
/// push, as `shaft_acceleration` forms it; inside the limits the engine gives W, and
/// 2πI ṅ = (W − Q) − 0. The envelope bounds C_Q* and, through the same products (IEEE
/// rounding is monotonic), Q ∈ [Q_lo, Q_hi]. Where both bounds lie in one binade
/// [b, 2b) of grid u = b·2⁻⁵² and so does every Q + p, Q is an integer multiple of u and
/// W = Q + u·k with k = p/u rounded to nearest (p/u exact: u is a power of two), whatever
/// Q's bits, unless p/u is exactly half-way between integers (then the tie goes by Q's last
/// bit, and this returns `None`). W − Q = u·k is exact, and +0 where k is 0, as Q − Q is.
/// The clamp leaves W alone because fl(Q_lo + p) ≤ W ≤ fl(Q_hi + p) lie inside the limits.
#[inline(always)]
pub fn governed_n_dot(
    e: &EngineLanes,
    p: &PropLanes,
    envelope: &EnvelopeLanes,
    v_a: F,
    n: F,
) -> Option<F> {
    let zero = F::ZERO;
    // The series' v² and the envelope's C_Q* ± E, into its torque's products.
    let nd = splat(0.7 * PI) * n * p.diameter;
    let v2 = v_a * v_a + nd * nd;
    let t = v_a / nd;
    let cq = estrin(&envelope.coef, t * envelope.x_scale - F::ONE);
    let q_lo = p.s_q * (cq - envelope.err) * v2 * p.torque_area;
    let q_hi = p.s_q * (cq + envelope.err) * v2 * p.torque_area;
    // b = 2^e of Q_lo (its exponent bits), the grid u = b·2⁻⁵² and 1/u, exact.
    let exponent = splat(f64::from_bits(0x7FF0_0000_0000_0000));
    let b = q_lo & exponent;
    let u = b * splat(f64::from_bits(0x3CB0_0000_0000_0000)); // 2⁻⁵²
    let inv_u = b.pow2_recip() * splat(4503599627370496.0); // 2⁵²
    let bounded = e.governed
        & p.on.simd_ne(zero)
        & envelope.on.simd_ne(zero)
        & in_ship_range(p, v_a, n)
        & t.simd_le(envelope.t_max)
        & b.simd_gt(zero)
        & b.simd_lt(splat(4503599627370496.0)) // u < 1, 1/u a normal number
        & (q_hi & exponent).simd_eq(b);
    let off = !e.on;
    if !(bounded | off).all() {
        return None;
    }
    // The usual case, a governor on (or an ulp-sized step from) its set point: every
    // |p| < u/4, so k = 0 and ṅ = +0 without the two divisions. |p| ≤ 2πI·|Δn|/τ·(1 + 2ε)
    // unless the load programme caps a (a > its cap ≥ 0 needs |Δn|/τ ≥ cap).
    let d = e.set - n;
    let quarter = u * splat(0.25);
    let tiny = (d.abs() * e.two_pi_inertia * splat(1.0 + 1e-12))
        .simd_lt(quarter * e.governor_time_constant_s)
        & (d.abs() + d.abs()).simd_lt(e.load_up_rps_per_s * e.governor_time_constant_s)
        & (q_lo - u).simd_ge(b + two(u))
        & (q_hi + u).simd_le((b + b) - two(u))
        & (q_lo - u).simd_gt(e.torque_lo)
        & (q_hi + u).simd_lt(e.torque_hi);
    if (tiny | off).all() {
        return Some(zero);
    }
    // The governor's push, as `shaft_acceleration` forms it.
    let mut accel = d / e.governor_time_constant_s;
    let capped = n.simd_ge(e.load_up_from) & accel.simd_gt(e.load_up_rps_per_s);
    accel = sel(capped, e.load_up_rps_per_s, accel);
    let push = e.two_pi_inertia * accel;
    let lo_sum = q_lo + push;
    let hi_sum = q_hi + push;
    let ratio = push * inv_u;
    let k = ratio.round_ties_even();
    let resolved = lo_sum.simd_ge(b + two(u))
        & hi_sum.simd_le((b + b) - two(u))
        & lo_sum.simd_gt(e.torque_lo)
        & hi_sum.simd_lt(e.torque_hi)
        & (ratio - k).abs().simd_ne(splat(0.5));
    if !(resolved | off).all() {
        return None;
    }
    // u·k, and +0 for k = ±0; the friction is 0 under the governor.
    let difference = u * k + zero;
    let n_dot = (difference - zero) / e.two_pi_inertia;
    Some(sel(e.on, n_dot, zero))
}

#[inline(always)]
fn two(x: F) -> F {
    x + x
}

#[cfg(test)]
mod tests {
    use super::super::lane::lanes;
    use super::super::shaft::series_load;
    use super::super::simd::LANES;
    use super::*;
    use crate::{ShipModel, ShipSpec};

    /// The series' ṅ of a lane group, as `derivatives_with_shaft` forms it without the
    /// envelope.
    fn series_n_dot(e: &EngineLanes, m: &super::super::batch::ModelLanes, v_a: F, n: F) -> F {
        let (_, q) = series_load(&m.prop, &m.fourier, v_a, n, false);
        e.shaft_acceleration(n, sel(m.prop.on.simd_ne(F::ZERO), q, F::ZERO))
    }

    /// Wherever the envelope resolves ṅ it is the series' ṅ bit for bit: governed engines
    /// ahead on their set points, an ulp or a few revolutions off them (the load programme
    /// capping some), over the whole fitted range of advance, in both presets. It resolves
    /// nearly all of those near their set point inside the torque limit, and declines
    /// where the limit clamps; a tie of the rounding and the −0 of a small negative
    /// push are taken where the series' bits need them.
    #[test]
    fn the_envelope_gives_the_series_n_dot_bit_for_bit() {
        for name in ["kvlcc2", "esso-osaka"] {
            let path = format!(
                "{}/../../config/ships/{name}.toml",
                env!("CARGO_MANIFEST_DIR")
            );
            let spec: ShipSpec = toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
            let model = ShipModel::new(spec).unwrap();
            let engine = model.spec.engine.as_ref().unwrap();
            let m = super::super::width::model_lanes(&model);
            let j_zero = m.prop.j_zero.as_array()[0];
            let diameter = m.prop.diameter.as_array()[0];
            let (mut resolved, mut tried, mut near, mut near_resolved) = (0, 0, 0, 0);
            for order in [0.3, 0.55, 0.8, 1.0].map(|f| f * engine.mcr_rps) {
                for off in [0.0, 1.0, -1.0, 1e-11, -3e-11, 1e-7, -1e-4, 0.02, -0.05, 0.3] {
                    // Lane i: n a little off the set point, V_A over [0, J₀nD].
                    let n = lanes!(|i| {
                        let n = order * (1.0 + off * (1.0 + i as f64 / 7.0));
                        if off.abs() == 1.0 {
                            f64::from_bits((order.to_bits() as i64 + off as i64) as u64)
                        } else {
                            n
                        }
                    });
                    for jf in [0.0, 0.13, 0.37, 0.61, 0.82, 0.97, 1.0] {
                        let v_a = lanes!(|i| {
                            let n = n.as_array()[i];
                            (jf * (1.0 - 0.01 * i as f64)).max(0.0) * j_zero * n * diameter
                        });
                        let mut states = [None; LANES];
                        let orders = [order; LANES];
                        let e = EngineLanes::prepare(
                            m.engine.as_ref(),
                            [Some(engine); LANES],
                            &mut states,
                            orders,
                            *n.as_array(),
                            0.1,
                        )
                        .unwrap();
                        let want = series_n_dot(&e, m, v_a, n);
                        tried += 1;
                        let got = governed_n_dot(&e, &m.prop, &m.envelope, v_a, n);
                        // Near the set point and inside the torque limit with room to
                        // spare, the envelope should resolve (unless Q straddles a power of
                        // two, a chance of a few in a thousand).
                        let (_, q) = series_load(&m.prop, &m.fourier, v_a, n, false);
                        let room = q.simd_lt(e.torque_hi * splat(0.999)).all();
                        if (off.abs() == 1.0 || off.abs() < 1e-9) && room {
                            near += 1;
                            near_resolved += usize::from(got.is_some());
                        }
                        if let Some(got) = got {
                            resolved += 1;
                            assert_eq!(got.to_bits(), want.to_bits(), "{name} {order} {off} {jf}");
                        }
                    }
                }
            }
            println!(
                "{name}: {resolved} of {tried} groups resolved; near the set point within the \
                 limit {near_resolved} of {near}"
            );
            assert!(near > 100 && near_resolved * 100 >= near * 95, "{name}");
            assert!(resolved * 2 >= tried, "{name}: {resolved} of {tried}");

            // One lane, an engine of unit inertia and time constant: the push is the
            // offset itself, placed on the torque's grid.
            let n = splat(0.8 * engine.mcr_rps);
            let v_a = splat(0.4 * j_zero) * n * m.prop.diameter;
            let mut states = [None; LANES];
            let e0 = EngineLanes::prepare(
                m.engine.as_ref(),
                [Some(engine); LANES],
                &mut states,
                *n.as_array(),
                *n.as_array(),
                0.1,
            )
            .unwrap();
            let e0 = EngineLanes {
                two_pi_inertia: F::ONE,
                governor_time_constant_s: F::ONE,
                ..e0
            };
            let (_, q) = series_load(&m.prop, &m.fourier, v_a, n, false);
            let q = q.as_array()[0];
            let u = f64::from_bits(q.to_bits() & 0x7FF0_0000_0000_0000) * 2f64.powi(-52);
            let at = |grid: f64| EngineLanes {
                set: n + splat(grid * u),
                ..e0
            };
            for grid in [0.0, 0.1, -0.375, 0.75, 1.25, -2.0, 37.3] {
                let e = at(grid);
                let got =
                    governed_n_dot(&e, &m.prop, &m.envelope, v_a, n).expect("resolved off a tie");
                assert_eq!(
                    got.to_bits(),
                    series_n_dot(&e, m, v_a, n).to_bits(),
                    "{grid}"
                );
            }
            assert!(
                series_n_dot(&at(-0.375), m, v_a, n).to_bits() == [0; LANES],
                "a small negative push rounds to +0, not −0"
            );
            for tie in [0.5, 1.5, -2.5] {
                assert!(
                    governed_n_dot(&at(tie), &m.prop, &m.envelope, v_a, n).is_none(),
                    "a tie ({tie} u) goes by the torque's own last bit"
                );
            }
            // A limit just under the torque: the clamp acts, and the envelope declines.
            let clamped = EngineLanes {
                torque_hi: splat(q * (1.0 - 1e-6)),
                ..at(0.0)
            };
            assert!(governed_n_dot(&clamped, &m.prop, &m.envelope, v_a, n).is_none());
            assert_ne!(
                series_n_dot(&clamped, m, v_a, n).to_bits(),
                F::ZERO.to_bits()
            );
        }
    }
}
