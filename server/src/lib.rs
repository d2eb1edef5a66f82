//! Wheelhouse: a networked real-time ship bridge simulation server.
//!
//! The module map. Public modules are the ones another crate of the workspace uses (the
//! binary, the tests, the benches); the rest are private, written `like_this`.
//!
//! - [`physics`]: the pure MMG ship models and their integrator (no I/O), re-exported
//!   from the `wheelhouse-physics` crate.
//! - [`ships`]: ship definitions loaded from `config/ships/*.toml` and the built-in presets.
//! - [`manoeuvre`]: the standard IMO manoeuvres (turning, zigzag, stopping, speed) and
//!   their metrics, one step-driven engine for the CLI, the report and the live session;
//!   `report`: the paper's validation programme as a report with figures; `svg`: the
//!   one SVG builder both draw with.
//! - [`sim`]: the session and the tick loop that owns its ships, its typed messages
//!   (request → tick → frame) and its conversions to and from the wire types.
//! - [`chart`]: charts as data (land, depth areas, soundings, banks), read by the
//!   session's contacts; [`geodesy`]: the WGS-84 mapping of the session plane to
//!   latitude and longitude.
//! - The transports, each talking to the session through typed messages only:
//!   [`http`] (the JSON API, with its generated OpenAPI document, and under it
//!   `http::stations`, the bridge and instructor consoles in the browser and their live
//!   stream, which the API's router serves), [`zenoh_io`], `nmea` (NMEA 0183 and AIS for ECDIS and radar), `foxglove_live` (the
//!   live Foxglove WebSocket view); `remote`: ships other processes of the session
//!   own, as the HTTP API asks for them.
//! - [`recorder`]: the MCAP recorder; [`replay`]: reading recordings back (replay, exact
//!   re-simulation, inspection, recovery of damaged files); `message_schemas`: the JSON
//!   Schemas of the wire messages, generated from `client-proto`, for the recorder's
//!   channels and `GET /api/v1/schemas/{name}`.
//! - [`access`]: who may do what (instructor, bridge and observer tokens), checked by
//!   every transport; [`limits`]: the overload limits every transport shares (order rate
//!   per client, ...); [`error`]: [`error::ApiError`], the one rejection every transport
//!   returns.
//! - [`config`], [`server`]: the server's configuration and its assembly;
//!   [`scenario`]: training scenarios laid over the configuration; `shard`: which
//!   configured ships this process of a scaled-out session owns (`--shard K/N`).
//! - [`cli`]: the command line.
//! - `wall_time`: the one home of "Unix time now", what records carry beside sim time;
//!   `stages`: the time each stage of a frame's way takes, for `bench server
//!   --profile-stages`.

/// The pure physics, a crate of its own (`server/physics`) so that it cannot depend on
/// any transport.
pub use wheelhouse_physics as physics;

pub mod access;
pub mod chart;
pub mod cli;
pub mod config;
pub mod error;
pub mod geodesy;
pub mod http;
pub mod limits;
pub mod manoeuvre;
pub mod recorder;
pub mod replay;
pub mod scenario;
pub mod server;
pub mod ships;
pub mod sim;
mod stages;
pub mod zenoh_io;

mod foxglove_live;
mod message_schemas;
mod nmea;
mod remote;
mod report;
mod shard;
mod svg;
mod wall_time;
