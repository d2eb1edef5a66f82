//! The lane type of the batched physics and the branch-free forms of the scalar helpers.
//!
//! Every ship is integrated in a lane of a [`F`] ([`crate::lanes::lane`], four `f64` lanes).
//! Lanes never mix: every operation here is lane-wise (add, multiply, divide, square root,
//! compare, select, and the polynomial `atan2`, `exp`, `sin_cos` of [`crate::lanes::lane_math`],
//! which are built from lane-wise operations only), so a lane's result depends on that
//! lane's inputs alone, whatever the other three lanes hold. That is what makes a ship's
//! trajectory the same bits alone, in any lane, at any fleet index and on any thread
//! count.
//!
//! A branch of the scalar formulation becomes a [`sel`] between both arms, each computed
//! for every lane; an arm that is costly and rarely taken is computed only when some lane
//! needs it (`mask.any()`), which changes the time but never the selected lane's value.
//!
//! Rounding: `a * b + c` is always two operations, each rounded (no `mul_add` anywhere,
//! the polynomials included, and Rust never contracts on its own), so neither the
//! run-time choice between the portable and the AVX2 copy of the step nor building with
//! `-C target-feature=+fma` / `target-cpu=native` changes a bit.

/// The lane type, and its lanes in a group (four; eight and sixteen in
/// [`crate::lanes::wide8`] and [`crate::lanes::wide16`]).
pub use super::lane::{F, LANES};

#[inline(always)]
pub fn splat(x: f64) -> F {
    F::splat(x)
}

/// `if mask { a } else { b }`, lane by lane.
#[inline(always)]
pub fn sel(mask: F, a: F, b: F) -> F {
    mask.select(a, b)
}

/// [`crate::kinematics::saturated_ratio`] lane by lane: `num / den` saturated to
/// `[-limit, limit]`. The division is formed in every lane (at `den = 0` it gives an
/// infinity or NaN that the select discards).
#[inline(always)]
pub fn saturated_ratio(num: F, den: F, limit: F) -> F {
    let zero = F::ZERO;
    let q = num / den;
    let edge = sel(
        num.simd_gt(zero),
        limit,
        sel(num.simd_lt(zero), -limit, zero),
    );
    sel(num.abs().simd_lt(limit * den), q, edge)
}

/// `x.clamp(lo, hi)` lane by lane; NaN passes through as in `f64::clamp`.
#[inline(always)]
pub fn clamp(x: F, lo: F, hi: F) -> F {
    sel(x.simd_lt(lo), lo, sel(x.simd_gt(hi), hi, x))
}

/// `x.clamp(-limit, limit)` lane by lane.
#[inline(always)]
pub fn clamp_abs(x: F, limit: F) -> F {
    clamp(x, -limit, limit)
}

/// `x.max(0.0)` lane by lane, NaN giving 0 as `f64::max` does.
#[inline(always)]
pub fn max0(x: F) -> F {
    sel(x.simd_gt(F::ZERO), x, F::ZERO)
}

/// [`crate::kinematics::yaw_rate_split`] lane by lane: the held yaw term rL and the
/// cross-flow moment of the excess (times ½ρL²d).
#[inline(always)]
pub fn yaw_rate_split(rl: F, speed: F, max_r: F, crossflow_cd: F) -> (F, F) {
    let rl_s = saturated_ratio(rl, speed, max_r) * speed;
    let rl_s = sel(rl_s.abs().simd_lt(rl.abs()), rl_s, rl);
    // ∫ x·(xr)|xr| dx over the length: r|r|L⁴/32.
    let excess = -(crossflow_cd / splat(32.0)) * (rl * rl.abs() - rl_s * rl_s.abs());
    (rl_s, excess)
}

/// Whether every value of a lane is finite: a mask. Written out for the eight values
/// of a state: as a loop, the compiler vectorised across the values through scatters on
/// the stack.
#[inline(always)]
pub fn all_finite(v: [F; 8]) -> F {
    (v[0].is_finite() & v[1].is_finite() & v[2].is_finite() & v[3].is_finite())
        & (v[4].is_finite() & v[5].is_finite() & v[6].is_finite() & v[7].is_finite())
}
