//! The first-quadrant torque envelope: the propeller's C_Q* over the range where the ship's
//! own K_T polynomial gives the thrust, as a polynomial P in t = V_A/(0.7πnD) with a bound
//! E such that every value the lane code can compute there lies in P(t) ± E.
//!
//! Why: a governed engine needs the propeller's torque only to find ṅ, and ṅ's bits can
//! be known without it. The governor asks for Q_prop + 2πI·a (a its acceleration); within
//! the torque limits the engine gives exactly that, so 2πI ṅ = fl(Q_prop + 2πI·a) − Q_prop.
//! Where Q_prop and the sum lie in one binade [2^e, 2^(e+1)), that difference is 2πI·a
//! rounded to the binade's grid, whatever Q_prop's own bits are (docs/physics.md §10,
//! session 22). Knowing Q_prop to a part in a thousand is then enough, and this
//! polynomial gives it for a tenth of the series' cost (an atan2, a sin_cos and 21 or 31
//! terms of a recurrence, every RK4 stage; a quarter of the step).
//!
//! The bound is proved, not estimated: P is checked against the series at
//! [`SAMPLES`] points, the gaps between them are covered by bounds on the second
//! derivatives of the series (from Σ k²(|A_Q(k)| + |B_Q(k)|)) and of P, and a safety term of 10⁻⁹
//! of the coefficients' sum covers every rounding (the lane code's atan2, sin_cos and
//! sums, and P's own evaluation, each err by ~10⁻¹⁴ of it at most). Rounding is monotonic,
//! so a torque formed from P ± E by the same products as the series' torque bounds the
//! series' torque as computed.

use std::f64::consts::PI;

use super::FourQuadrantPropeller;

/// Degree of P (the form of [`estrin`] is written for it).
pub const DEGREE: usize = 14;

/// Points at which P is checked against the series.
pub const SAMPLES: usize = 16385;

/// C_Q*(t) ≈ P(x), x = t·`x_scale` − 1 ∈ [−1, 1] for t ∈ [0, `t_max`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorqueEnvelope {
    /// The range covered, a little past the ship's zero-thrust t₀ = J₀/0.7π (rounding
    /// can put the lane code's t an ulp past it).
    pub t_max: f64,
    /// 2/`t_max`.
    pub x_scale: f64,
    /// P's coefficients in x, constant term first (Horner from the top).
    pub coef: [f64; DEGREE + 1],
    /// E: |C_Q* − P| ≤ E on [0, `t_max`], the lane code's rounding included.
    pub err: f64,
}

impl TorqueEnvelope {
    /// The envelope of `p`'s torque coefficient, or `None` where it cannot bound the
    /// torque by monotonic rounding (a scale that is not positive and finite).
    pub fn of(p: &FourQuadrantPropeller) -> Option<TorqueEnvelope> {
        if !(p.s_q > 0.0 && p.s_q.is_finite() && p.torque_area > 0.0) {
            return None;
        }
        let t_max = p.j_zero / (0.7 * PI) * (1.0 + 1e-9);
        let x_scale = 2.0 / t_max;
        let cq = |t: f64| p.series.coefficients(p.series_angle(libm::atan(t))).1;

        // Interpolation at the Chebyshev nodes, converted to powers of x.
        let nodes = DEGREE + 1;
        let mut cheb = [0.0; DEGREE + 1];
        for j in 0..nodes {
            let theta = PI * (j as f64 + 0.5) / nodes as f64;
            let x = libm::cos(theta);
            let f = cq((x + 1.0) / x_scale);
            for (k, c) in cheb.iter_mut().enumerate() {
                *c += f * libm::cos(k as f64 * theta);
            }
        }
        for (k, c) in cheb.iter_mut().enumerate() {
            *c *= if k == 0 { 1.0 } else { 2.0 } / nodes as f64;
        }
        // T_k in powers of x: T_0 = 1, T_1 = x, T_{k+1} = 2x T_k − T_{k−1}.
        let mut t_polys = [[0.0; DEGREE + 1]; DEGREE + 1];
        t_polys[0][0] = 1.0;
        t_polys[1][1] = 1.0;
        for k in 2..=DEGREE {
            for i in 0..=DEGREE {
                let up = if i > 0 {
                    2.0 * t_polys[k - 1][i - 1]
                } else {
                    0.0
                };
                t_polys[k][i] = up - t_polys[k - 2][i];
            }
        }
        let mut coef = [0.0; DEGREE + 1];
        for (a, t_k) in cheb.iter().zip(&t_polys) {
            for (c, t) in coef.iter_mut().zip(t_k) {
                *c += a * t;
            }
        }
        let mut env = TorqueEnvelope {
            t_max,
            x_scale,
            coef,
            err: 0.0,
        };

        // The bound: the worst sampled error, the gaps between samples, the rounding.
        let h = t_max / (SAMPLES - 1) as f64;
        let mut worst: f64 = 0.0;
        for i in 0..SAMPLES {
            let t = (i as f64 * h).min(t_max);
            worst = worst.max((cq(t) - env.p(t)).abs());
        }
        // Between two samples, where |C_Q* − P| ≤ `worst`, it exceeds `worst` by at most
        // h²/8 · sup|(C_Q* − P)''|. C_Q*(t) = C(s·atan t): |C''| ≤ s²·Σk²c_k +
        // s·Σk·c_k·sup|atan''| (c_k = |A_Q(k)| + |B_Q(k)|, |atan'| ≤ 1, |atan''| ≤ 3√3/8).
        let terms = p.series.a_q.len();
        let c_k = |k: usize| p.series.a_q[k].abs() + p.series.b_q[k].abs();
        let sum: f64 = (0..terms).map(c_k).sum();
        let d1: f64 = (0..terms).map(|k| k as f64 * c_k(k)).sum();
        let d2: f64 = (0..terms).map(|k| (k * k) as f64 * c_k(k)).sum();
        let s = p.stretch_low().max(p.stretch_high());
        let series_2 = s * s * d2 + s * d1 * (3.0 * 3f64.sqrt() / 8.0);
        let p_2: f64 = (2..=DEGREE)
            .map(|k| (k * (k - 1)) as f64 * coef[k].abs())
            .sum::<f64>()
            * x_scale
            * x_scale;
        let coef_sum: f64 = coef.iter().map(|c| c.abs()).sum();
        let err = worst + h * h / 8.0 * (series_2 + p_2) + 1e-9 * (sum + coef_sum);
        env.err = err * (1.0 + 1e-6);
        env.err.is_finite().then_some(env)
    }

    /// P(t), evaluated as the lane code does.
    pub fn p(&self, t: f64) -> f64 {
        estrin(&self.coef, t * self.x_scale - 1.0)
    }
}

/// Σ c_k x^k by Estrin's scheme: pairs, then pairs of pairs, with x², x⁴, x⁸, a chain of
/// four multiply-adds where Horner's rule has fourteen (the lane code's step is a chain of
/// dependent operations, so its depth is its time). Its rounding differs from Horner's by
/// a few ulps of Σ|c_k|, inside E's allowance.
#[inline(always)]
pub fn estrin<T>(c: &[T; DEGREE + 1], x: T) -> T
where
    T: Copy + std::ops::Add<Output = T> + std::ops::Mul<Output = T>,
{
    let x2 = x * x;
    let x4 = x2 * x2;
    let x8 = x4 * x4;
    let pair = |i: usize| c[i] + c[i + 1] * x;
    let q0 = pair(0) + pair(2) * x2;
    let q1 = pair(4) + pair(6) * x2;
    let q2 = pair(8) + pair(10) * x2;
    let q3 = pair(12) + c[14] * x2;
    (q0 + q1 * x4) + (q2 + q3 * x4) * x8
}
