//! The production integrator: a group of ships at a time, one per lane of an f64 vector:
//! sixteen in [`wide16`] where the CPU has AVX-512, eight in [`wide8`] where it has AVX2,
//! four elsewhere and for a ship stepped alone.
//!
//! Everything a session steps goes through here; the scalar models beside this folder
//! (`paper`, `standard`, `wind`, `reference`) state the equations one ship at a time and
//! are the oracle these lanes are tested against bit for bit.
//!
//! - [`lane`]: the 4-wide type `F` and its IEEE operations; [`simd`]: the lane helpers
//!   (select, clamp, ...) built on it; [`lane_math`]: sin, cos, atan2, exp, ... ported
//!   operation for operation from `wide` so every CPU gives the same bits.
//! - [`consts`]: a model's constants splatted into lanes, once per model;
//!   [`model_lanes`]: all of them a group's step reads, with its engine's.
//! - [`batch`]: the forces and derivatives of four ships; [`batch_step`]: the RK4 step
//!   of four ships, compiled for the baseline target and for AVX2 ([`cpu`] chooses).
//! - [`wide8`] and [`wide16`]: the same files compiled again at eight lanes for AVX2 and
//!   at sixteen for AVX-512, two registers a value (the width is `width4.rs`,
//!   `width8.rs` or `width16.rs`, the one file that differs).
//! - [`shaft`]: the four-quadrant propeller's thrust and torque and the reversing diesel's
//!   shaft, for ships whose file has them; [`governor`]: the governed shaft's ṅ found from
//!   the torque envelope where the series' bits allow.
//! - [`integrator`]: the single-ship step (the ship in every lane); [`fleet`]: many
//!   ships' data and the step that advances them all, on threads if asked.

/// Declares, in a width's file (`width4.rs`, `width8.rs`, `width16.rs`), the copy of the step compiled
/// with that width's vector features: `runs_vector` (whether the CPU runs it, by the
/// named test of [`cpu`]) and `rk4_lanes_vector`, which [`batch_step::rk4_lanes`] calls
/// only when `runs_vector` says so. Written once here, so the two copies differ only in
/// the features named.
macro_rules! vector_copy {
    ($runs:ident, $features:literal, $doc:literal) => {
        #[cfg(target_arch = "x86_64")]
        mod vector {
            use super::super::batch::{EnvLanes, ModelLanes};
            use super::super::batch_step::{rk4_body, ControlLanes, StateLanes};
            use super::super::shaft::EngineLanes;
            use super::F;

            /// Whether the CPU runs this width's vector copy of the step.
            #[inline]
            pub(in super::super) fn runs_vector() -> bool {
                super::super::cpu::$runs()
            }

            #[doc = $doc]
            #[target_feature(enable = $features)]
            pub(in super::super) fn rk4_lanes_vector(
                model: &ModelLanes,
                s: &StateLanes,
                c: &ControlLanes,
                env: &EnvLanes,
                engine: Option<&EngineLanes>,
                dt: f64,
            ) -> (StateLanes, F) {
                rk4_body(model, s, c, env, engine, dt)
            }
        }
        #[cfg(target_arch = "x86_64")]
        pub(super) use vector::{rk4_lanes_vector, runs_vector};
    };
}

/// Declares, in a width's file, `lanes!`: `lanes!(|i| expr)` builds an `F` from an
/// expression of the lane index with each lane written out, what the compiler turns into
/// one vector operation. The width's file names its lane indices; the leading `$` is
/// passed in so that the inner macro can name its own arguments.
macro_rules! declare_lanes {
    ($d:tt $($n:literal)+) => {
        /// Builds an `F` from an expression of the lane index, each lane written out
        /// (what the compiler turns into one vector operation).
        macro_rules! lanes {
            (|$d i:ident| $d e:expr) => {{
                F::new([$({
                    let $d i = $n;
                    $d e
                }),+])
            }};
        }
        pub(crate) use lanes;
    };
}

/// Declares, in a wider copy's file (`wide8.rs`, `wide16.rs`), the lane code's modules
/// again from the same source files, with `$width` (`width8.rs`, `width16.rs`) for
/// `width4.rs`, and the aliases of the shared constant records at that width. Written once
/// here, so the copies differ only in their width file.
macro_rules! wider_copy {
    ($width:literal) => {
        #[path = $width]
        mod width;

        #[path = "lane.rs"]
        pub mod lane;

        #[path = "simd.rs"]
        pub mod simd;

        #[path = "lane_math.rs"]
        pub mod lane_math;

        #[path = "shaft.rs"]
        pub mod shaft;

        #[path = "governor.rs"]
        pub mod governor;

        #[path = "batch.rs"]
        pub mod batch;

        #[path = "model_lanes.rs"]
        pub mod model_lanes;

        #[path = "batch_step.rs"]
        pub mod batch_step;

        #[path = "group.rs"]
        pub(crate) mod group;

        pub use super::cpu;

        /// The shared constant records and their lane forms at this width.
        pub mod consts {
            pub use crate::lanes::consts::{
                flag, EnvelopeConsts, FourierConsts, GearConsts, HydroConsts, LaneVec, ModelConsts,
                PaperConsts, PropConsts, StandardConsts, WindConsts, ENVELOPE_TERMS, FOURIER_TERMS,
            };

            use super::lane::F;
            pub type GearLanes = crate::lanes::consts::GearLanes<F>;
            pub type PaperLanes = crate::lanes::consts::PaperLanes<F>;
            pub type StandardLanes = crate::lanes::consts::StandardLanes<F>;
            pub type WindLanes = crate::lanes::consts::WindLanes<F>;
            pub type PropLanes = crate::lanes::consts::PropLanes<F>;
            pub type FourierLanes = crate::lanes::consts::FourierLanes<F>;
            pub type EnvelopeLanes = crate::lanes::consts::EnvelopeLanes<F>;
        }
    };
}

pub mod batch;
pub mod batch_step;
pub mod consts;
pub mod cpu;
pub mod fleet;
pub mod governor;
mod group;
pub mod integrator;
pub mod lane;
pub mod lane_math;
pub mod model_lanes;
pub mod shaft;
pub mod simd;
pub mod wide16;
pub mod wide8;
#[path = "width4.rs"]
mod width;
#[cfg(test)]
mod width_tests;
