//! The ship physics: MMG manoeuvring models, their actuators and the fixed-step integrator.
//!
//! This module tree is pure. A ship model is data ([`ShipSpec`], compiled once into a
//! [`ShipModel`]) plus functions from `(state, controls, environment)` to derivatives,
//! advanced by a classical RK4 step of fixed length. Nothing here does I/O, spawns threads
//! of its own accord, reads clocks or imports tokio, axum, zenoh or mcap, so the same
//! inputs always give the same trajectory.
//!
//! Determinism is bit-for-bit for a given build target: every ship is integrated by one
//! implementation, the batched lane code of [`lanes::batch`] and [`lanes::batch_step`]
//! (four ships per [`lanes::lane::F`], a lone ship in all four lanes; the same files
//! compiled at eight lanes in [`lanes::wide8`] for a fleet on an AVX2 CPU and at sixteen in
//! [`lanes::wide16`] on an AVX-512 one), whose
//! lanes never mix, so a ship's trajectory is the same bits alone, in any lane, at any
//! fleet index, at any width and on any thread count. Transcendental functions are `wide`'s polynomials, ported operation for
//! operation ([`lanes::lane_math`]; not the platform's libm, which glibc switches between FMA
//! and non-FMA code at run time), and Rust never contracts `a * b + c` into a fused
//! multiply-add on its own. The step is compiled twice, for the baseline target and with
//! AVX2 (no FMA), and picked at run time: both are the same IEEE operations, so every
//! x86-64 CPU gives the same bits (see [`lanes::lane`] and [`lanes::simd`]). The scalar
//! formulation ([`reference`](mod@reference), the `scalar_*` methods of [`ShipModel`]) is kept as the
//! tests' oracle and the benchmark's baseline: it is never on the path a session steps.
//!
//! Layout, after rapier: [`Fleet`] holds the data of many ships and [`step_fleet`]
//! advances it, with every input (models, controls, environment,
//! step length) passed explicitly so that the step is testable and benchmarkable alone.

pub mod actuators;
pub mod current;
pub mod environment;
pub mod equilibrium;
pub mod forces;
pub mod gust;
pub mod kinematics;
pub mod lanes;
pub mod model;
mod non_finite;
pub mod paper;
pub mod propeller;
pub mod reference;
pub mod shallow_water;
pub mod spec;
pub mod standard;
pub mod state;
pub mod wind;

// Issue 20: the four-quadrant propeller, the reversing diesel and the reversed propeller's
// side force, scalar here and in the lane code (docs/engine.md, docs/physics.md §6.5).
pub mod engine;
pub mod four_quadrant;
pub mod side_force;

// Issue 21: the forces of confined water, pure functions the session adds per ship
// (docs/confined-water.md).
pub mod bank;
pub mod interaction;

pub use environment::{EnvironmentField, EnvironmentSpec};
pub use lanes::fleet::{step_fleet, step_fleet_in, threads_used, Fleet, StepStats};
pub use lanes::integrator::{rk4_step, rk4_step_with, StepError};
pub use model::ShipModel;
pub use spec::{Family, ShipSpec, SpecError};
pub use state::{Controls, Environment, ExternalForce, ShipState};

/// Default integrator step, seconds. Halving it changes the 35° turning circles of every
/// built-in ship by far less than 0.1 % of L (see `tests/physics_validation.rs`).
pub const DEFAULT_DT_S: f64 = 0.05;
