//! `exp`, `atan2` and `sin_cos` of the lane type, operation for operation the
//! polynomials of `wide` 1.7 (after Agner Fog's vector class library, itself after
//! Cephes), on its non-FMA path.
//!
//! Why a port rather than a call: `wide`'s functions run on `wide`'s own type, whose
//! instructions are fixed when `wide` is compiled (see [`crate::lanes::lane`]). These are the
//! same sequences of IEEE-754 operations written on [`F`], so they inline into either
//! copy of the step and give, lane by lane, exactly the bits `wide` gives; the tests
//! below check that on ordinary, tiny, huge, signed-zero, infinite and NaN inputs, so
//! the trajectories are those of the code that used `wide` directly. `a.mul_add(b, c)`
//! is `a * b + c` rounded twice and `a.mul_neg_add(b, c)` is `c − a * b`, as `wide`
//! computes them without FMA.

// The coefficients as Cephes and `wide` print them, digits beyond an f64 included.
#![allow(clippy::excessive_precision)]

use super::lane::{lanes, F, LANES};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, LOG2_E, PI};

#[inline(always)]
fn ma(a: F, b: F, c: F) -> F {
    a * b + c
}

/// `polynomial_5!(x2, …)` of `wide`. A function, not a closure: a closure called twice
/// was left a call at sixteen lanes, compiled without the vector copy's features.
#[inline(always)]
fn polynomial_5(x2: F, c: &[F; 6]) -> F {
    let x4 = x2 * x2;
    let x8 = x4 * x4;
    ma(
        ma(c[3], x2, c[2]),
        x4,
        ma(ma(c[5], x2, c[4]), x8, ma(c[1], x2, c[0])),
    )
}

#[inline(always)]
fn mna(a: F, b: F, c: F) -> F {
    c - a * b
}

#[inline(always)]
fn s(x: f64) -> F {
    F::splat(x)
}

/// `wide`'s polynomial_13!(x, P2, …, P13) of `exp`: c13 x¹³ + … + c2 x² + x. A function,
/// not a closure (see [`polynomial_5`]).
#[inline(always)]
fn exp_poly(x: F, p: &[F; 12]) -> F {
    let x2 = x * x;
    let x4 = x2 * x2;
    let x8 = x4 * x4;
    ma(
        x8,
        ma(
            x4,
            ma(x, p[11], p[10]),
            ma(x2, ma(x, p[9], p[8]), ma(x, p[7], p[6])),
        ),
        ma(
            x4,
            ma(x2, ma(x, p[5], p[4]), ma(x, p[3], p[2])),
            ma(x2, ma(x, p[1], p[0]), x),
        ),
    )
}

/// 2ⁿ for integral `n` in [−1022, 1023]: [`pow2n`]'s result where it is normal.
#[inline(always)]
fn pow2n_normal(n: F) -> F {
    let a = n + s(1023.0 + 4503599627370496.0);
    let a_bits = a.to_bits();
    lanes!(|i| f64::from_bits(a_bits[i] << 52))
}

/// 2ⁿ for integral `n` (`wide`'s `vm_pow2n`), subnormal results included.
#[inline(always)]
fn pow2n(n: F) -> F {
    let std_result = pow2n_normal(n);
    let is_sub = n.simd_lt(s(-1022.0));
    if is_sub.any() {
        let valid = n.simd_ge(s(-1074.0));
        let shift_f = *(n + s(1074.0)).as_array();
        let valid_m = valid.to_bits();
        let sub = F::new(std::array::from_fn(|i| {
            let shift = if valid_m[i] != 0 {
                shift_f[i] as i64
            } else {
                0
            };
            f64::from_bits(1u64.wrapping_shl(shift as u32))
        }));
        let sub = valid.select(sub, F::ZERO);
        is_sub.select(sub, std_result)
    } else {
        std_result
    }
}

impl F {
    /// eˣ lane by lane.
    #[inline(always)]
    pub fn exp(self) -> Self {
        const P: [F; 12] = [
            F::splat(1.0 / 2.0),
            F::splat(1.0 / 6.0),
            F::splat(1.0 / 24.0),
            F::splat(1.0 / 120.0),
            F::splat(1.0 / 720.0),
            F::splat(1.0 / 5040.0),
            F::splat(1.0 / 40320.0),
            F::splat(1.0 / 362880.0),
            F::splat(1.0 / 3628800.0),
            F::splat(1.0 / 39916800.0),
            F::splat(1.0 / 479001600.0),
            F::splat(1.0 / 6227020800.0),
        ];
        let p = P;
        let ln2_hi = s(0.693145751953125);
        let ln2_lo = s(1.42860682030941723212E-6);
        let in_range = self.simd_ge(s(-708.0)) & self.simd_le(s(709.0));
        if in_range.all() {
            // Every lane finite within [−708, 709] (the wake's exponent, the engine lag's):
            // r = round(x·log₂e) lies in [−1021, 1023], so the general path below has no
            // excess (its scale is 2⁰ = 1, and (z + 1)·1 is z + 1 exactly), no subnormal
            // 2ʳ, and none of its special-case selects applies. Those operations alone,
            // the same bits (docs/performance.md, session 23).
            let r = (self * s(LOG2_E)).round_ties_even();
            let x = mna(r, ln2_lo, mna(r, ln2_hi, self));
            return (exp_poly(x, &p) + F::ONE) * pow2n_normal(r);
        }
        let finite = self.is_finite();
        let neg_underflow = self.simd_lt(s(-744.79)) & finite;
        if neg_underflow.all() {
            return F::ZERO;
        }
        let max_r = s(1023.0);
        let r = (self * s(LOG2_E)).round_ties_even();
        let big = r.simd_gt(max_r);
        let r_safe = big.select(max_r, r);
        let excess = big.select(r - max_r, F::ZERO);
        let scale = pow2n(excess);
        let x = mna(r, ln2_hi, self);
        let x = mna(r, ln2_lo, x);
        let z = exp_poly(x, &p);
        let n2 = pow2n(r_safe);
        let z = (z + F::ONE) * scale * n2;
        let nan_mask = self.is_nan();
        let nan_pow = F::splat(f64::from_bits(0x7FF8000000000000 | 0x101 << 29));
        let inf = F::splat(f64::INFINITY);
        let mut result = nan_mask.select(nan_pow, z);
        let pos_overflow = self.simd_gt(s(709.783)) & finite;
        result = pos_overflow.select(inf, result);
        result = neg_underflow.select(F::ZERO, result);
        let neg = self.is_sign_negative();
        let pos_inf = !finite & !neg & !nan_mask;
        result = pos_inf.select(inf, result);
        let neg_inf = !finite & neg & !nan_mask;
        neg_inf.select(F::ZERO, result)
    }

    /// atan2(self, x) lane by lane, in (−π, π].
    #[inline(always)]
    pub fn atan2(self, x: Self) -> Self {
        let more_bits = s(6.123233995736765886130E-17);
        let more_bits_o2 = s(6.123233995736765886130E-17 * 0.5);
        let t3po8 = s(std::f64::consts::SQRT_2 + 1.0);
        const P: [F; 5] = [
            F::splat(-6.485021904942025371773E1),
            F::splat(-1.228866684490136173410E2),
            F::splat(-7.500855792314704667340E1),
            F::splat(-1.615753718733365076637E1),
            F::splat(-8.750608600031904122785E-1),
        ];
        let p = P;
        const Q: [F; 5] = [
            F::splat(1.945506571482613964425E2),
            F::splat(4.853903996359136964868E2),
            F::splat(4.328810604912902668951E2),
            F::splat(1.650270098316988542046E2),
            F::splat(2.485846490142306297962E1),
        ];
        let q = Q;
        let y = self;
        let x1 = x.abs();
        let y1 = y.abs();
        let swapxy = y1.simd_gt(x1);
        let mut x2 = swapxy.select(y1, x1);
        let mut y2 = swapxy.select(x1, y1);
        let both_infinite = x.is_inf() & y.is_inf();
        if both_infinite.any() {
            let minus_one = -F::ONE;
            x2 = both_infinite.select(x2 & minus_one, x2);
            y2 = both_infinite.select(y2 & minus_one, y2);
        }
        let t = y2 / x2;
        let notbig = t.simd_le(t3po8);
        let notsmal = t.simd_ge(s(0.66));
        // Where every lane's t (the smaller of |y|, |x| over the larger, after the swap)
        // is below 0.66 (the drift angle of a ship under way, the usual case), the general
        // reduction's values are known: a = t, b = 1, so z = t / 1 = t exactly, and the
        // shift sh + fac = +0 + +0; the swap and the signs are applied below as before.
        // Taken as such, the same bits without the division (docs/performance.md,
        // session 23).
        let (z, shift) = if (notbig & !notsmal).all() {
            (t, F::ZERO)
        } else {
            let sh = notsmal & notbig.select(s(FRAC_PI_4), s(FRAC_PI_2));
            let fac = notsmal & notbig.select(more_bits_o2, more_bits);
            let a = notbig & t;
            let a = notsmal.select(a - F::ONE, a);
            let b = notbig & F::ONE;
            let b = notsmal.select(b + t, b);
            (a / b, sh + fac)
        };
        let zz = z * z;
        // polynomial_4!(zz, P0…P4) and polynomial_5n!(zz, Q0…Q4).
        let px = {
            let x2 = zz * zz;
            let x4 = x2 * x2;
            ma(ma(p[3], zz, p[2]), x2, ma(p[1], zz, p[0])) + p[4] * x4
        };
        let qx = {
            let x2 = zz * zz;
            let x4 = x2 * x2;
            ma(
                x2,
                ma(zz, q[3], q[2]),
                ma(x4, q[4] + zz, ma(zz, q[1], q[0])),
            )
        };
        let mut re = ma(px / qx, z * zz, z);
        re = re + shift;
        re = swapxy.select(s(FRAC_PI_2) - re, re);
        re = (x | y).simd_eq(F::ZERO).select(F::ZERO, re);
        re = x.is_sign_negative().select(s(PI) - re, re);
        y.is_sign_negative().select(-re, re)
    }

    /// (sin, cos) lane by lane.
    #[inline(always)]
    pub fn sin_cos(self) -> (Self, Self) {
        const PS: [F; 6] = [
            F::splat(-1.66666666666666307295E-1),
            F::splat(8.33333333332211858878E-3),
            F::splat(-1.98412698295895385996E-4),
            F::splat(2.75573136213857245213E-6),
            F::splat(-2.50507477628578072866E-8),
            F::splat(1.58962301576546568060E-10),
        ];
        let ps = PS;
        const PC: [F; 6] = [
            F::splat(4.16666666666665929218E-2),
            F::splat(-1.38888888888730564116E-3),
            F::splat(2.48015872888517045348E-5),
            F::splat(-2.75573141792967388112E-7),
            F::splat(2.08757008419747316778E-9),
            F::splat(-1.13585365213876817300E-11),
        ];
        let pc = PC;
        let dp1 = s(7.853981554508209228515625E-1 * 2.);
        let dp2 = s(7.94662735614792836714E-9 * 2.);
        let dp3 = s(3.06161699786838294307E-17 * 2.);
        let xa = self.abs();
        let y = (xa * s(2.0 / PI)).round_ties_even();
        if y.simd_eq(F::ZERO).all() {
            // Every lane within π/4 of 0 (a rudder angle, an angle of attack): quadrant
            // q = 0, so the reduction below leaves x = xa − 0·DP = xa, the sine takes the
            // sine polynomial and the argument's sign, the cosine the cosine's and no
            // sign, and the angle is finite. Those operations alone, the same bits
            // (docs/performance.md, session 23).
            let x2 = xa * xa;
            let sn = ma(xa * x2, polynomial_5(x2, &ps), xa);
            let cs = ma(x2 * x2, polynomial_5(x2, &pc), mna(x2, s(0.5), F::ONE));
            return (sn.flip_signs(self), cs);
        }
        // `wide`'s round_int, q = y as i64 (y is integral already; `as` saturates, NaN
        // gives 0), of which only the two low bits and q > 2⁵⁵ are used. Below 2⁵² the
        // low bits of y + 2⁵² are q's (exact: y is a whole number), which keeps the
        // lanes in vector registers; otherwise (huge, infinite or NaN angles) the
        // conversion itself, lane by lane.
        let two_52 = s(4503599627370496.0);
        let small = y.simd_lt(two_52).all();
        let q: [u64; LANES] = if small {
            (y + two_52).to_bits()
        } else {
            let mut q = [0; LANES];
            for (q, y) in q.iter_mut().zip(y.as_array()) {
                *q = *y as i64 as u64;
            }
            q
        };
        let x = mna(y, dp3, mna(y, dp2, mna(y, dp1, xa)));
        let x2 = x * x;
        let mut sn = polynomial_5(x2, &ps);
        let mut cs = polynomial_5(x2, &pc);
        sn = ma(x * x2, sn, x);
        cs = ma(x2 * x2, cs, mna(x2, s(0.5), F::ONE));
        // Masks from q's bits as whole-lane operations (all ones where the bit is set);
        // a closure mapped over the lanes was left a call at sixteen lanes.
        let swap = lanes!(|i| f64::from_bits((q[i] & 1).wrapping_neg()));
        if !small {
            let overflow = lanes!(|i| f64::from_bits(
                u64::from(q[i] as i64 > 0x80000000000000).wrapping_neg()
            )) & xa.is_finite();
            sn = overflow.select(F::ZERO, sn);
            cs = overflow.select(F::ONE, cs);
        }
        let bits = self.to_bits();
        let sign_sin = lanes!(|i| f64::from_bits((q[i] << 62) ^ bits[i]));
        let sin1 = swap.select(cs, sn).flip_signs(sign_sin);
        let sign_cos = lanes!(|i| f64::from_bits((q[i].wrapping_add(1) & 2) << 62));
        let cos1 = swap.select(sn, cs) ^ sign_cos;
        let finite = self.is_finite();
        let nan = F::splat(f64::NAN);
        (finite.select(sin1, nan), finite.select(cos1, nan))
    }
}

#[cfg(test)]
mod tests {
    use super::{F, LANES};
    use wide::f64x4 as W;

    fn bits(x: F) -> [u64; LANES] {
        x.to_bits()
    }

    /// `wide`'s four lanes repeated over this width's (see [`f4`]).
    fn wbits(x: W) -> [u64; LANES] {
        let w = x.to_array().map(f64::to_bits);
        std::array::from_fn(|i| w[i % 4])
    }

    /// An `F` of copies of four values: `wide` has four lanes.
    fn f4(v: [f64; 4]) -> F {
        F::new(std::array::from_fn(|i| v[i % 4]))
    }

    /// Ordinary values over the ranges the physics uses, and every special case.
    fn inputs() -> Vec<f64> {
        let mut v: Vec<f64> = (-4000..=4000).map(|k| k as f64 * 0.00173).collect();
        v.extend((-300..=300).map(|k| k as f64 * 0.731));
        v.extend((0..60).map(|k| 1e-300 * 10f64.powi(k * 10)));
        v.extend([
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            -5e-324,
            1e-310,
            700.0,
            709.78,
            709.79,
            -708.0,
            -744.0,
            -745.0,
            -1e4,
            1e4,
            1e15,
            4503599627370497.0,
            1e17,
            -1e19,
            1e300,
            f64::MAX,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -f64::NAN,
        ]);
        let negated: Vec<f64> = v.iter().map(|x| -x).collect();
        v.extend(negated);
        v
    }

    #[test]
    fn exp_and_sin_cos_give_wides_bits() {
        let v = inputs();
        for c in v.chunks_exact(4) {
            let x = f4([c[0], c[1], c[2], c[3]]);
            let w = W::new([c[0], c[1], c[2], c[3]]);
            assert_eq!(bits(x.exp()), wbits(w.exp()), "exp {c:?}");
            let (s, co) = x.sin_cos();
            let (ws, wc) = w.sin_cos();
            assert_eq!(bits(s), wbits(ws), "sin {c:?}");
            assert_eq!(bits(co), wbits(wc), "cos {c:?}");
        }
    }

    /// The shortcuts, on inputs that take them: `sin_cos` with every lane within π/4 of
    /// 0 (signed zeros, subnormals, the edge), `atan2` with every ratio |y|/|x| below 0.66
    /// (either sign of x and y, zeros of y), `exp` over [−708, 709], against `wide` bit
    /// for bit; and groups mixing
    /// such lanes with one that is not, which take the general path, likewise.
    #[test]
    fn the_small_angle_shortcuts_give_wides_bits() {
        let quarter = std::f64::consts::FRAC_PI_4;
        let in_octant = |x: f64| (x.abs() * (2.0 / std::f64::consts::PI)).round_ties_even() == 0.0;
        let edge = [
            0.0,
            -0.0,
            5e-324,
            -1e-310,
            1e-9,
            quarter,
            -quarter,
            0.9995 * quarter,
            -0.9999 * quarter,
        ];
        let (mut sin_short, mut atan_short, mut exp_short) = (0, 0, 0);
        for k in 0..20_000u64 {
            // Quasi-random fractions in [0, 1).
            let f = |j: u64| ((k * 4 + j) as f64 * 0.618_033_988_749_895).fract();
            let mut a = [f(0), f(1), f(2), f(3)].map(|u| (u - 0.5) * (2.0 * 0.9999 * quarter));
            a[(k % 4) as usize] = edge[(k % edge.len() as u64) as usize];
            if k % 7 == 0 {
                // One lane out of the octant: the general path for the group.
                a[3] = 0.8 + f(3);
            }
            // exp over [−708, 709] (the shortcut), its ends, and beyond for one lane
            // in seven groups.
            let mut e = [f(0), f(1), f(2), f(3)].map(|u| (u - 0.5) * 1417.0 + 0.5);
            e[(k % 4) as usize] = [-708.0, 709.0, -0.0, 1e-300][(k / 4 % 4) as usize];
            if k % 7 == 3 {
                e[2] = [709.5, -720.0, -746.0, f64::NAN][(k / 7 % 4) as usize];
            }
            assert_eq!(bits(f4(e).exp()), wbits(W::new(e).exp()), "exp {e:?}");
            exp_short += usize::from(e.iter().all(|x| (-708.0..=709.0).contains(x)));
            let (s, c) = f4(a).sin_cos();
            let (ws, wc) = W::new(a).sin_cos();
            assert_eq!(bits(s), wbits(ws), "sin {a:?}");
            assert_eq!(bits(c), wbits(wc), "cos {a:?}");
            sin_short += usize::from(a.iter().all(|&x| in_octant(x)));

            let xs = [f(0), f(1), f(2), f(3)].map(|u| (u - 0.5) * 40.0 + 1e-3);
            let mut ys: [f64; 4] = std::array::from_fn(|j| xs[j] * (f(j as u64 + 1) - 0.5) * 1.3);
            if k % 5 == 0 {
                ys[(k % 4) as usize] = [0.0, -0.0][(k % 2) as usize];
            }
            if k % 11 == 0 {
                ys[1] = 3.0 * xs[1];
            }
            let got = f4(ys).atan2(f4(xs));
            assert_eq!(
                bits(got),
                wbits(W::new(ys).atan2(W::new(xs))),
                "atan2 {ys:?} {xs:?}"
            );
            atan_short += usize::from((0..4).all(|j| ys[j].abs() / xs[j].abs() < 0.66));
        }
        assert!(
            sin_short > 15_000,
            "{sin_short} groups took the sin_cos shortcut"
        );
        assert!(
            atan_short > 15_000,
            "{atan_short} groups took the atan2 shortcut"
        );
        assert!(
            exp_short > 15_000,
            "{exp_short} groups took the exp shortcut"
        );
    }

    #[test]
    fn atan2_gives_wides_bits() {
        let v = inputs();
        // Every pairing of a coarse subset, and neighbours of the fine one.
        let coarse: Vec<f64> = v.iter().copied().step_by(97).collect();
        for &y in &coarse {
            for c in coarse.chunks(4) {
                let xs = [c[0], c[c.len().min(2) - 1], c[c.len() - 1], y];
                let ys = [y, -y, y * 0.5, c[0]];
                let (a, b) = (f4(ys), f4(xs));
                assert_eq!(
                    bits(a.atan2(b)),
                    wbits(W::new(ys).atan2(W::new(xs))),
                    "atan2 {ys:?} {xs:?}"
                );
            }
        }
        for c in v.windows(5).step_by(3) {
            let ys = [c[0], c[1], c[2], c[3]];
            let xs = [c[4], c[0].abs(), c[2], -c[1]];
            assert_eq!(
                bits(f4(ys).atan2(f4(xs))),
                wbits(W::new(ys).atan2(W::new(xs))),
                "atan2 {ys:?} {xs:?}"
            );
        }
    }
}
