//! NMEA 0183 and AIS outputs: every simulated ship as the sensor suite an ECDIS, radar
//! or conning display reads (issue 18).
//!
//! Encoders, pure functions of a ship's state and the session clock:
//! - [`framing`]: start character, checksum, the 82-character limit;
//! - [`fields`]: latitude/longitude to 1/10 000 minute, UTC time and date, numbers;
//! - [`gnss`] (RMC, GGA, VTG, ZDA), [`motion`] (HDT, ROT, VBW, VHW), [`steering`]
//!   (RSA, RPM, ROR, HTD), [`wind`] (MWV relative and true), [`depth`] (DPT, where the
//!   chart gives a depth);
//! - [`ais`]: message 1 and 5 payloads, armouring, `!AIVDM`/`!AIVDO` fragments, class A
//!   reporting intervals;
//! - [`identity`]: MMSI, name and call sign, given or derived.
//!
//! Outputs:
//! - [`plan`]: an output's settings (`[[nmea]]`, `--nmea-udp`, `POST /api/v1/nmea`)
//!   resolved and checked;
//! - [`encoder`]: which sentences one output sends for one tick frame;
//! - [`transport`]: UDP datagrams and TCP clients, neither ever waiting;
//! - `service`: the tick loop's sink, the sending task and the handle the HTTP API uses.

pub mod ais;
pub mod depth;
pub mod encoder;
pub mod fields;
pub mod framing;
pub mod gnss;
pub mod identity;
pub mod motion;
pub mod plan;
mod service;
pub mod steering;
pub mod transport;
pub mod wind;

pub use identity::{AisSettings, IdentityBook};
pub use service::{start, NmeaHandle, NmeaSink};
