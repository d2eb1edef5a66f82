//! The production integrator: four ships at a time, one per lane of a 4-wide f64 vector
//! (eight at a time in [`wide8`] where the CPU has AVX-512).
//!
//! Everything a session steps goes through here; the scalar models beside this folder
//! (`paper`, `standard`, `wind`, `reference`) state the equations one ship at a time and
//! are the oracle these lanes are tested against bit for bit.
//!
//! - [`lane`]: the 4-wide type `F` and its IEEE operations; [`simd`]: the lane helpers
//!   (select, clamp, ...) built on it; [`lane_math`]: sin, cos, atan2, exp, ... ported
//!   operation for operation from `wide` so every CPU gives the same bits.
//! - [`consts`]: a model's constants splatted into lanes, once per model.
//! - [`batch`]: the forces and derivatives of four ships; [`batch_step`]: the RK4 step
//!   of four ships, compiled for the baseline target and for AVX2 ([`cpu`] chooses).
//! - [`wide8`]: the same files compiled again at eight lanes for AVX-512 (the width is
//!   `width4.rs` / `width8.rs`, the one file that differs).
//! - [`shaft`]: the four-quadrant propeller's thrust and torque and the reversing diesel's
//!   shaft, for ships whose file has them.
//! - [`integrator`]: the single-ship step (the ship in every lane); [`fleet`]: many
//!   ships' data and the step that advances them all, on threads if asked.

pub mod batch;
pub mod batch_step;
pub mod consts;
pub mod cpu;
pub mod fleet;
mod group;
pub mod integrator;
pub mod lane;
pub mod lane_math;
pub mod shaft;
pub mod simd;
pub mod wide8;
#[path = "width4.rs"]
mod width;
