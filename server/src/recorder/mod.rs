//! The MCAP recorder: every state, every order, every event, on its own thread.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

/// The `[recording]` table of the server configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RecorderSettings {
    pub enabled: bool,
    pub dir: PathBuf,
    /// `zstd`, `lz4` or `none`.
    pub compression: String,
    pub chunk_size_bytes: u64,
    /// Chunks are closed at least this often, bounding what a crash can lose.
    pub flush_interval_s: f64,
    /// Ships beyond this many are recorded on the fleet channels instead of their own.
    pub per_ship_channel_limit: usize,
}

impl Default for RecorderSettings {
    fn default() -> Self {
        RecorderSettings {
            enabled: true,
            dir: PathBuf::from("recordings"),
            compression: "zstd".into(),
            chunk_size_bytes: 1 << 20,
            flush_interval_s: 1.0,
            per_ship_channel_limit: 1000,
        }
    }
}
