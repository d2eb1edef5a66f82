//! The lane width of [`crate::lanes::wide16`]: sixteen `f64` lanes, two 512-bit AVX-512
//! registers (where the CPU has no AVX-512, four AVX2 registers or eight SSE2 pairs). It
//! stands in for `width4.rs` in the same lane code.
//!
//! Why two registers a value: one group's step is a long chain of dependent operations
//! (divisions, square roots, the polynomial sine and arctangent), so eight lanes in one
//! register leave the CPU waiting on latency; two independent halves let it overlap them.
//! Measured in docs/performance.md ("Session 20"): about a fifth of the time off the
//! eight-lane step in one register; thirty-two lanes were slower than sixteen.
//!
//! Only what depends on the width lives here: the lane type's storage and alignment, the
//! macro that builds a value lane by lane, and the reductions of a mask. Everything else
//! of [`F`] is in [`crate::lanes::lane`], written once for every width.

/// Lanes in a group.
pub const LANES: usize = 16;

/// Sixteen `f64` lanes.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C, align(64))]
pub struct F(pub(super) [f64; LANES]);

// `lanes!` (the macro is in `lanes/mod.rs`).
declare_lanes!($ 0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15);

/// A model's constants in this width's lanes, made once with the model.
#[inline]
pub(super) fn model_lanes(m: &crate::model::ShipModel) -> &super::batch::ModelLanes {
    m.lanes16()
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
        b.iter().fold(0, |a, b| a | b) >> 63 != 0
    }

    /// Whether every lane of a mask is set.
    #[inline(always)]
    pub fn all(self) -> bool {
        let b = self.to_bits();
        b.iter().fold(u64::MAX, |a, b| a & b) >> 63 != 0
    }
}

// The width's vector copy of the step (the macro is in `lanes/mod.rs`).
vector_copy!(
    runs_avx512,
    "avx512f,avx512dq,avx512vl",
    "The step compiled with AVX-512's 512-bit registers and mask registers (foundation, \
     doubleword and quadword, vector length). Not FMA: AVX-512 implies the FMA \
     instructions, but the code never asks for a fused multiply-add and Rust never \
     contracts `a * b + c`, so the rounding is that of the other copies."
);
