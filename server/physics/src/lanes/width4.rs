//! The lane width of [`crate::lanes`]: four `f64` lanes, a 256-bit AVX2 register (two
//! SSE2 pairs on the baseline target). [`crate::lanes::wide8`] and [`crate::lanes::wide16`] compile the same lane
//! code with `width8.rs` and `width16.rs` in this file's place.
//!
//! Only what depends on the width lives here: the lane type's storage and alignment, the
//! macro that builds a value lane by lane, and the reductions of a mask. Everything else
//! of [`F`] is in [`crate::lanes::lane`], written once for both widths.

/// Lanes in a group.
pub const LANES: usize = 4;

/// Four `f64` lanes.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C, align(32))]
pub struct F(pub(super) [f64; LANES]);

// `lanes!` (the macro is in `lanes/mod.rs`).
declare_lanes!($ 0 1 2 3);

/// A model's constants in this width's lanes, made once with the model.
#[inline]
pub(super) fn model_lanes(m: &crate::model::ShipModel) -> &super::batch::ModelLanes {
    m.lanes()
}

impl F {
    /// Bit `i` is the sign bit of lane `i` (of a mask: whether it is set).
    #[inline(always)]
    pub fn to_bitmask(self) -> u32 {
        let b = self.to_bits();
        ((b[0] >> 63) | (b[1] >> 63) << 1 | (b[2] >> 63) << 2 | (b[3] >> 63) << 3) as u32
    }

    /// Whether any lane of a mask is set (its sign bit; an OR reduction, cheaper than
    /// assembling the bitmask).
    #[inline(always)]
    pub fn any(self) -> bool {
        let b = self.to_bits();
        (b[0] | b[1] | b[2] | b[3]) >> 63 != 0
    }

    /// Whether every lane of a mask is set.
    #[inline(always)]
    pub fn all(self) -> bool {
        let b = self.to_bits();
        (b[0] & b[1] & b[2] & b[3]) >> 63 != 0
    }
}

// The width's vector copy of the step (the macro is in `lanes/mod.rs`).
vector_copy!(
    runs_avx2,
    "avx2",
    "The step compiled with AVX2's 256-bit registers, float and integer. Not FMA: that is \
     a feature of its own, left off, since fusing would change the rounding."
);
