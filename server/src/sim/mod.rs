//! The tick loop: the one authoritative state of every ship in the session.

pub mod decode;
pub mod messages;
