//! Which copy of the lane code this process runs, chosen once by the CPU: the sixteen-lane
//! copy compiled for AVX-512 ([`crate::lanes::wide16`]) where the CPU has it, else the
//! eight-lane copy compiled for AVX2 ([`crate::lanes::wide8`]), else the four-lane copy for
//! the baseline target. (A ship stepped alone runs the four-lane code, AVX2 where the CPU
//! has it.)
//!
//! Every copy is the same IEEE-754 operations in the same order, lane by lane, so the
//! choice changes the time and never a bit (the lane tests compare the copies, and
//! `replay --verify` can be told which to use). A process can be held to a lesser copy
//! ([`force_portable`], [`force_avx2`]): that is how a test shows it of a whole session,
//! and how one machine's copies are compared by hand.

use std::sync::atomic::{AtomicU8, Ordering};

const AUTO: u8 = 0;
const PORTABLE: u8 = 1;
const AVX2: u8 = 2;

/// What the process was held to: [`AUTO`] (by the CPU), [`PORTABLE`] or [`AVX2`].
static FORCED: AtomicU8 = AtomicU8::new(AUTO);

/// Makes the physics run the portable copy even on a CPU with AVX2 or AVX-512, for the
/// whole process (`false` goes back to choosing by the CPU).
pub fn force_portable(portable: bool) {
    FORCED.store(if portable { PORTABLE } else { AUTO }, Ordering::Relaxed);
}

/// Makes the physics run the AVX2 copies (a fleet eight lanes to a group) even on a CPU
/// with AVX-512, for the whole process; the portable copy where the CPU has no AVX2.
pub fn force_avx2() {
    FORCED.store(AVX2, Ordering::Relaxed);
}

/// Whether this CPU has AVX2.
pub fn cpu_has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        return true;
    }
    false
}

/// Whether this CPU has the AVX-512 subsets the sixteen-lane copy is compiled with
/// (foundation, doubleword and quadword, vector length).
pub fn cpu_has_avx512() -> bool {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx512f")
        && std::arch::is_x86_feature_detected!("avx512dq")
        && std::arch::is_x86_feature_detected!("avx512vl")
    {
        return true;
    }
    false
}

/// Whether the four- and eight-lane steps run their AVX2 copies.
#[inline]
pub fn runs_avx2() -> bool {
    cpu_has_avx2() && FORCED.load(Ordering::Relaxed) != PORTABLE
}

/// Whether a fleet steps sixteen ships at a time with the AVX-512 copy.
#[inline]
pub fn runs_avx512() -> bool {
    cpu_has_avx512() && FORCED.load(Ordering::Relaxed) == AUTO
}

/// Which copy a fleet steps with: `"avx512"`, `"avx2"` or `"portable"`.
pub fn lane_code() -> &'static str {
    if runs_avx512() {
        "avx512"
    } else if runs_avx2() {
        "avx2"
    } else {
        "portable"
    }
}
