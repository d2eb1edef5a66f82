//! The standard IMO manoeuvres run offline on the physics.
