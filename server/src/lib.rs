//! Wheelhouse: a networked real-time ship bridge simulation server.
//!
//! - [`physics`]: the pure MMG ship models and their integrator (no I/O).
//! - [`ships`]: ship definitions loaded from `config/ships/*.toml` and the built-in presets.
//! - [`manoeuvre`]: the standard IMO manoeuvres (turning, zigzag, stopping, speed) and
//!   their metrics, run offline on the physics.

pub mod physics;
pub mod ships;
