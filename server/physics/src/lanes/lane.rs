//! The lane type of the batched physics: four `f64` lanes, one ship each (eight and
//! sixteen in [`crate::lanes::wide8`] and [`crate::lanes::wide16`]; the width is `width4.rs`, `width8.rs` or
//! `width16.rs`), written as plain
//! lane-by-lane Rust so that the compiler picks the vector instructions.
//!
//! Why our own type rather than `wide::f64x4`: `wide` chooses its instructions when the
//! crate is compiled (SSE2 pairs on the default x86-64 target), so a portable binary could
//! never use the 256-bit registers every current x86-64 CPU has. Here every operation is
//! an `#[inline(always)]` function over `[f64; LANES]`; [`crate::lanes::batch_step`] compiles the
//! whole RK4 step twice, once for the baseline target and once inside a function with
//! AVX2 enabled, and picks one at run time. Both copies are the same IEEE-754 operations
//! in the same order (add, subtract, multiply, divide, square root, compare, bitwise
//! select; FMA is a separate CPU feature that stays off, and Rust never contracts
//! `a * b + c`), so they give the same bits: which copy runs changes the time, never a
//! result.
//!
//! One exception, invisible outside: the sign and payload of a NaN may differ between
//! the copies (x86 passes an operand's NaN on, and the compiler may order the operands
//! of a commutative operation differently in each). No finite value depends on them
//! (comparisons treat every NaN alike) and a step whose result is not finite is refused
//! by every caller, so no state that leaves the physics ever carries one.
//!
//! Masks are lanes whose bits are all ones (true) or all zeros (false), as comparisons
//! return them; `&`, `|` and `!` combine them and [`F::select`] blends by them.

use std::ops::{Add, BitAnd, BitAndAssign, BitOr, BitXor, Div, Mul, Neg, Not, Sub};

pub(crate) use super::width::lanes;
pub use super::width::{F, LANES};

const TRUE_BITS: u64 = u64::MAX;

#[inline(always)]
fn mask(b: bool) -> f64 {
    f64::from_bits(if b { TRUE_BITS } else { 0 })
}

impl F {
    pub const ZERO: F = F([0.0; LANES]);
    pub const ONE: F = F([1.0; LANES]);

    #[inline(always)]
    pub const fn new(v: [f64; LANES]) -> Self {
        F(v)
    }

    #[inline(always)]
    pub const fn splat(x: f64) -> Self {
        F([x; LANES])
    }

    #[inline(always)]
    pub fn as_array(&self) -> &[f64; LANES] {
        &self.0
    }

    /// The lanes' bits.
    #[inline(always)]
    pub fn to_bits(self) -> [u64; LANES] {
        // A loop, not `map`: at sixteen lanes the compiler may leave `map` a call.
        let mut b = [0; LANES];
        for (b, x) in b.iter_mut().zip(&self.0) {
            *b = x.to_bits();
        }
        b
    }

    #[inline(always)]
    pub fn from_bits(b: [u64; LANES]) -> Self {
        lanes!(|i| f64::from_bits(b[i]))
    }

    /// Clears the sign bit.
    #[inline(always)]
    pub fn abs(self) -> Self {
        lanes!(|i| f64::from_bits(self.0[i].to_bits() & !(1u64 << 63)))
    }

    /// IEEE-754 square root, correctly rounded.
    #[inline(always)]
    pub fn sqrt(self) -> Self {
        lanes!(|i| self.0[i].sqrt())
    }

    #[inline(always)]
    pub fn simd_eq(self, o: Self) -> Self {
        lanes!(|i| mask(self.0[i] == o.0[i]))
    }

    /// True where unordered too (NaN), as `!=`.
    #[inline(always)]
    pub fn simd_ne(self, o: Self) -> Self {
        lanes!(|i| mask(self.0[i] != o.0[i]))
    }

    #[inline(always)]
    pub fn simd_lt(self, o: Self) -> Self {
        lanes!(|i| mask(self.0[i] < o.0[i]))
    }

    #[inline(always)]
    pub fn simd_le(self, o: Self) -> Self {
        lanes!(|i| mask(self.0[i] <= o.0[i]))
    }

    #[inline(always)]
    pub fn simd_gt(self, o: Self) -> Self {
        lanes!(|i| mask(self.0[i] > o.0[i]))
    }

    #[inline(always)]
    pub fn simd_ge(self, o: Self) -> Self {
        lanes!(|i| mask(self.0[i] >= o.0[i]))
    }

    /// `self` is a mask: `if_true` where it is set, `if_false` elsewhere. Read by the
    /// sign bit (all a mask's bits are equal), which compiles to one blend instruction.
    #[inline(always)]
    pub fn select(self, if_true: Self, if_false: Self) -> Self {
        lanes!(|i| if (self.0[i].to_bits() as i64) < 0 {
            if_true.0[i]
        } else {
            if_false.0[i]
        })
    }

    /// A mask: the lane is neither infinite nor NaN.
    #[inline(always)]
    #[allow(clippy::eq_op)]
    pub fn is_finite(self) -> Self {
        // x − x is +0 for every finite x and NaN for ±∞ and NaN: two float operations
        // where the bit test would need integer lanes.
        (self - self).simd_eq(F::ZERO)
    }

    /// A mask: the lane is ±∞.
    #[inline(always)]
    pub fn is_inf(self) -> Self {
        self.abs().simd_eq(F::splat(f64::INFINITY))
    }

    /// A mask: the lane is NaN.
    #[inline(always)]
    pub fn is_nan(self) -> Self {
        self.simd_ne(self)
    }

    /// A mask: the sign bit is set (−0.0 and negative NaNs included).
    #[inline(always)]
    pub fn is_sign_negative(self) -> Self {
        lanes!(|i| mask(self.0[i].to_bits() >> 63 == 1))
    }

    /// Round half to even, for |x| ≤ 2⁵² by adding and removing 2⁵² (the current rounding
    /// mode is the default, to nearest) with x's sign kept (−0.4 gives −0.0); larger
    /// values are integers already and NaN stays itself, as in `wide`.
    #[inline(always)]
    pub fn round_ties_even(self) -> Self {
        let magic = F::splat(4503599627370496.0); // 2⁵²
        let sign = self & F::splat(-0.0);
        let m = magic | sign;
        let r = ((self + m) - m).abs() | sign;
        self.abs().simd_le(magic).select(r, self)
    }

    /// 1/x, exactly, for x a power of two 2^e with |e| ≤ 1022 (a normal number whose
    /// fraction is zero): the exponent field of 2^−e is 2046 less that of 2^e, an integer
    /// subtraction of the bits, where a division would take tens of cycles.
    #[inline(always)]
    pub fn pow2_recip(self) -> Self {
        lanes!(|i| f64::from_bits((2046u64 << 52).wrapping_sub(self.0[i].to_bits())))
    }

    /// `self ^ (sign & −0.0)`: flips the sign where `sign`'s sign bit is set.
    #[inline(always)]
    pub fn flip_signs(self, sign: Self) -> Self {
        self ^ (sign & F::splat(-0.0))
    }
}

impl super::consts::LaneVec for F {
    const LANES: usize = LANES;

    #[inline(always)]
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        F::new(std::array::from_fn(f))
    }

    #[inline(always)]
    fn splat(x: f64) -> Self {
        F::splat(x)
    }
}

macro_rules! binary {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for F {
            type Output = F;
            #[inline(always)]
            fn $f(self, o: F) -> F {
                lanes!(|i| self.0[i] $op o.0[i])
            }
        }
    };
}
binary!(Add, add, +);
binary!(Sub, sub, -);
binary!(Mul, mul, *);
binary!(Div, div, /);

macro_rules! bitwise {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for F {
            type Output = F;
            #[inline(always)]
            fn $f(self, o: F) -> F {
                lanes!(|i| f64::from_bits(self.0[i].to_bits() $op o.0[i].to_bits()))
            }
        }
    };
}
bitwise!(BitAnd, bitand, &);
bitwise!(BitOr, bitor, |);
bitwise!(BitXor, bitxor, ^);

impl BitAndAssign for F {
    #[inline(always)]
    fn bitand_assign(&mut self, o: F) {
        *self = *self & o;
    }
}

impl Not for F {
    type Output = F;
    #[inline(always)]
    fn not(self) -> F {
        lanes!(|i| f64::from_bits(!self.0[i].to_bits()))
    }
}

impl Neg for F {
    type Output = F;
    /// Flips the sign bit, as IEEE negation does (`wide` too): −(+0.0) is −0.0.
    #[inline(always)]
    fn neg(self) -> F {
        lanes!(|i| -self.0[i])
    }
}

#[cfg(test)]
mod tests {
    use super::{F, LANES};
    use wide::f64x4 as W;

    /// `wide` has four lanes: an `F` of this width is made of copies of four values, and
    /// each of its groups of four is compared with `wide`'s result.
    fn f4(v: [f64; 4]) -> F {
        F::new(std::array::from_fn(|i| v[i % 4]))
    }

    fn same(a: F, b: W) -> bool {
        let w = b.to_array().map(f64::to_bits);
        (0..LANES).all(|i| a.to_bits()[i] == w[i % 4])
    }

    /// A four-lane bitmask repeated over this width's lanes.
    fn mask4(m: u32) -> u32 {
        (0..LANES / 4).fold(0, |acc, k| acc | m << (4 * k))
    }

    const SAMPLES: [f64; 14] = [
        0.0,
        -0.0,
        1.0,
        -2.5,
        0.5,
        1.5,
        2.5,
        -3.5,
        1e300,
        -1e-310,
        4503599627370497.0,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
    ];

    #[test]
    fn every_operation_gives_the_bits_wide_gives() {
        for a in SAMPLES.chunks(2) {
            for b in SAMPLES.chunks(2) {
                let (xs, ys) = ([a[0], a[1], b[0], b[1]], [b[1], a[0], a[1], b[0]]);
                let (x, y) = (f4(xs), f4(ys));
                let (p, q) = (W::new(xs), W::new(ys));
                assert!(same(x + y, p + q));
                assert!(same(x - y, p - q));
                assert!(same(x * y, p * q));
                assert!(same(x / y, p / q));
                assert!(same(-x, -p));
                assert!(same(x.abs(), p.abs()));
                assert!(same(x.sqrt(), p.sqrt()));
                assert!(same(x.simd_eq(y), p.simd_eq(q)));
                assert!(same(x.simd_ne(y), p.simd_ne(q)));
                assert!(same(x.simd_lt(y), p.simd_lt(q)));
                assert!(same(x.simd_le(y), p.simd_le(q)));
                assert!(same(x.simd_gt(y), p.simd_gt(q)));
                assert!(same(x.simd_ge(y), p.simd_ge(q)));
                assert!(same(x.is_finite(), p.is_finite()));
                assert!(same(x.is_nan(), p.is_nan()));
                assert!(same(x.is_inf(), p.is_inf()));
                assert!(same(x.is_sign_negative(), p.is_sign_negative()));
                assert!(same(x.flip_signs(y), p.flip_signs(q)));
                assert!(same(x.round_ties_even(), p.round_ties_even()));
                let m = x.simd_lt(y);
                assert!(same(m.select(x, y), p.simd_lt(q).select(p, q)));
                assert_eq!(m.to_bitmask(), mask4(p.simd_lt(q).to_bitmask()));
                assert_eq!(m.any(), p.simd_lt(q).any());
                assert_eq!(m.all(), p.simd_lt(q).all());
            }
        }
    }
}
