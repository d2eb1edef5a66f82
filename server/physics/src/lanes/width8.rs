//! The lane width of [`crate::lanes::wide8`]: eight `f64` lanes, two 256-bit AVX2
//! registers (four SSE2 pairs where the CPU has no AVX2). It stands in for `width4.rs` in
//! the same lane code.
//!
//! Why two registers a value: one group's step is a long chain of dependent operations,
//! so four lanes in one register leave the CPU waiting on latency; two independent halves
//! let it overlap them (docs/performance.md, "Session 20": 13–30 % off the four-lane AVX2
//! step's time; sixteen lanes, four registers, were slower than eight).
//!
//! Only what depends on the width lives here: the lane type's storage and alignment, the
//! macro that builds a value lane by lane, and the reductions of a mask. Everything else
//! of [`F`] is in [`crate::lanes::lane`], written once for every width.

/// Lanes in a group.
pub const LANES: usize = 8;

/// Eight `f64` lanes.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C, align(64))]
pub struct F(pub(super) [f64; LANES]);

// `lanes!` (the macro is in `lanes/mod.rs`).
declare_lanes!($ 0 1 2 3 4 5 6 7);

/// A model's constants in this width's lanes, made once with the model.
#[inline]
pub(super) fn model_lanes(m: &crate::model::ShipModel) -> &super::batch::ModelLanes {
    m.lanes8()
}

impl F {
    /// Bit `i` is the sign bit of lane `i` (of a mask: whether it is set).
    #[inline(always)]
    pub fn to_bitmask(self) -> u32 {
        let b = self.to_bits();
        let mut m = 0;
        for (i, b) in b.iter().enumerate() {
            m |= ((b >> 63) as u32) << i;
        }
        m
    }

    /// Whether any lane of a mask is set (its sign bit; an OR reduction, cheaper than
    /// assembling the bitmask).
    #[inline(always)]
    pub fn any(self) -> bool {
        let b = self.to_bits();
        (b[0] | b[1] | b[2] | b[3] | b[4] | b[5] | b[6] | b[7]) >> 63 != 0
    }

    /// Whether every lane of a mask is set.
    #[inline(always)]
    pub fn all(self) -> bool {
        let b = self.to_bits();
        (b[0] & b[1] & b[2] & b[3] & b[4] & b[5] & b[6] & b[7]) >> 63 != 0
    }
}

// The width's vector copy of the step (the macro is in `lanes/mod.rs`).
vector_copy!(
    runs_avx2,
    "avx2",
    "The step compiled with AVX2's 256-bit registers, float and integer, two to a value. \
     Not FMA: that is a feature of its own, left off, since fusing would change the \
     rounding."
);
