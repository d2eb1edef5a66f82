//! The MCAP recorder: every state, every order, every event, on its own thread.
//!
//! One file per server run, `wheelhouse-YYYYMMDD-HHMMSS.mcap`, written in place so that a
//! crashed run still leaves a readable file under its final name. Layout:
//! - `/ships/{id}/state` (`wheelhouse.ShipState`), `/ships/{id}/helm` (`wheelhouse.HelmRecord`),
//!   `/ships/{id}/location` (`foxglove.LocationFix`) for the first `per_ship_channel_limit` ships;
//! - `/fleet/state` (`wheelhouse.FleetState`, protobuf or JSON), `/fleet/geojson` (`foxglove.GeoJSON`) and
//!   `/fleet/helm` for the ships beyond it;
//! - `/tf` (`foxglove.FrameTransforms`, every ship every tick) and `/scene`
//!   (`foxglove.SceneUpdate`, the hulls to scale) for Foxglove's 3D panel;
//! - `/session/events` (`wheelhouse.ShipEvent`), `/session/actions` (`wheelhouse.SessionEvent`:
//!   instructor and session actions), `/session/log` (`foxglove.Log`: both, as text),
//!   `/session/environment` (`wheelhouse.EnvironmentRecord`, at tick 0 and every change),
//!   `/session/helm` (orders for unknown ships);
//! - metadata `wheelhouse.session`, `wheelhouse.model.{id}` and `wheelhouse.scenario`, and
//!   the scenario file as an attachment.
//!
//! All messages are JSON with a JSON schema but `/fleet/state`, which is protobuf by default
//! (`client_proto::fleet_proto`, `[recording] fleet_encoding`: nearly every state of a
//! large fleet is on it, and its JSON was most of the recorder's work); `log_time` is the
//! session start plus sim time.

mod file;
mod fleet_state;
mod foxglove;
mod handle;
mod json_seq;
mod layout;
mod log;
mod recording;
mod retention;
mod scenario;
mod scene;
pub mod schemas;
mod session;
mod sink;
mod status;
mod tf;
mod thread;

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

pub use file::base_name;
pub use foxglove::LocationFix;
pub use handle::RecorderHandle;
pub use layout::topics;
pub use log::Log;
pub use recording::{
    chart_attachment_name, chart_attachment_tick, compression_named, fleet_protobuf_named,
    hulls_of, EnvironmentRecord, RecorderReport, Recording, CHART_MEDIA_TYPE, CHUNK_INDEX_BYTES,
    CONTINUES_METADATA, INDEX_ENTRY_BYTES, SCENE_REFRESH_S,
};
pub use retention::{enforce_cap, RetentionReport};
pub use scenario::{Scenario, SCENARIO_MEDIA_TYPE, SCENARIO_METADATA};
pub use scene::{Hull, Hulls, SceneUpdate};
pub use schemas::{FLEET_STATE, GEOJSON, HELM_RECORD, LOCATION_FIX, SHIP_EVENT, SHIP_STATE};
pub use session::{log_time_ns, SessionInfo, MODEL_METADATA_PREFIX, SESSION_METADATA};
pub use status::{RecorderState, RecorderStatus};
pub use tf::{ship_frame, FrameTransforms, WORLD_FRAME};
pub use thread::{start, start_with, start_with_cap, FRAME_QUEUE};

/// `[recording] fleet_encoding`'s values.
pub const FLEET_PROTOBUF: &str = "protobuf";
pub const FLEET_JSON: &str = "json";

/// The `[recording]` table of the server configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RecorderSettings {
    pub enabled: bool,
    pub dir: PathBuf,
    /// `zstd`, `lz4` or `none`.
    pub compression: String,
    /// zstd's level, 1 (fastest) to 22 (smallest); not used by lz4 or none. 1, measured
    /// at 20 000 ships: a fifth less of the recorder thread's CPU than zstd's usual 3,
    /// and 10 % fewer bytes a state (docs/performance.md, session 13).
    pub compression_level: u32,
    pub chunk_size_bytes: u64,
    /// Chunks are closed at least this often, bounding what a crash can lose.
    pub flush_interval_s: f64,
    /// Ships beyond this many are recorded on the fleet channels instead of their own.
    pub per_ship_channel_limit: usize,
    /// Write MCAP message indexes after each chunk (on by default): Foxglove's indexed
    /// reader (`@mcap/core`'s `McapIndexedReader`) refuses a chunk index without them.
    /// The writer keeps every chunk's index until the file's summary, with an entry per
    /// channel per chunk when message indexes are on, so [`Self::roll_index_bytes`]
    /// bounds it.
    pub message_indexes: bool,
    /// Roll to a new file (closed with its summary; the next one starts with the
    /// session's metadata) once the writer keeps this many bytes of chunk indexes;
    /// 0: never. What the writer keeps is then bounded over any session length.
    pub roll_index_bytes: u64,
    /// How `/fleet/state` is written: `protobuf` (the default; schema
    /// `client_proto::fleet_proto`, which Foxglove decodes) or `json` (readable with any
    /// tool, at more of the recorder's CPU: docs/performance.md, session 16). Every
    /// other channel is JSON either way.
    pub fleet_encoding: String,
}

impl Default for RecorderSettings {
    fn default() -> Self {
        RecorderSettings {
            enabled: true,
            dir: PathBuf::from("recordings"),
            compression: "zstd".into(),
            compression_level: 1,
            chunk_size_bytes: 64 << 20,
            flush_interval_s: 1.0,
            per_ship_channel_limit: 1000,
            message_indexes: true,
            roll_index_bytes: 64 << 20,
            fleet_encoding: FLEET_PROTOBUF.into(),
        }
    }
}
