//! Assembling a running server: tick loop, transports and recorder, started and stopped together.
