//! The lane code compiled a third time at sixteen lanes, two AVX-512 registers a value: a
//! fleet steps sixteen ships at a time where the CPU has AVX-512 ([`crate::lanes::cpu`]).
//!
//! These are the same source files as the four-lane code, included again by path with
//! `width16.rs` for `width4.rs`: the width is the only difference, so the operations of a
//! lane, and therefore its bits, are the same in any copy (lanes never mix, see
//! [`crate::lanes::simd`]). The constant records are shared; their lane forms are the
//! same generic types at the other width ([`consts`]). What the fleet does not call at
//! this width (the single-ship step's helpers) is compiled but unused here.
#![allow(dead_code)]
// Each file below is also a module of `crate::lanes`: loading it twice is the point.
#![allow(clippy::duplicate_mod)]

#[path = "width16.rs"]
mod width;

#[path = "lane.rs"]
pub mod lane;

#[path = "simd.rs"]
pub mod simd;

#[path = "lane_math.rs"]
pub mod lane_math;

#[path = "shaft.rs"]
pub mod shaft;

#[path = "batch.rs"]
pub mod batch;

#[path = "batch_step.rs"]
pub mod batch_step;

#[path = "group.rs"]
pub(crate) mod group;

pub use super::cpu;

/// The shared constant records and their lane forms at sixteen lanes.
pub mod consts {
    pub use crate::lanes::consts::{
        flag, FourierConsts, GearConsts, HydroConsts, LaneVec, ModelConsts, PaperConsts,
        PropConsts, StandardConsts, WindConsts, FOURIER_TERMS,
    };

    use super::lane::F;
    pub type GearLanes = crate::lanes::consts::GearLanes<F>;
    pub type PaperLanes = crate::lanes::consts::PaperLanes<F>;
    pub type StandardLanes = crate::lanes::consts::StandardLanes<F>;
    pub type WindLanes = crate::lanes::consts::WindLanes<F>;
    pub type PropLanes = crate::lanes::consts::PropLanes<F>;
    pub type FourierLanes = crate::lanes::consts::FourierLanes<F>;
}
