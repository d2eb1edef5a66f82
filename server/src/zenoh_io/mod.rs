//! The Zenoh transport: states out, helm orders in, presence by liveliness.
//!
//! For every ship this process owns: its state every tick, on `{prefix}/ships/{id}/state`
//! for the first `per_ship_state_keys` ships and batched on `{prefix}/fleet/state` beyond
//! (a queryable on `ships/*/state` answers with the latest of every ship), helm orders on
//! `{prefix}/ships/{id}/helm` (put, or get for an acknowledgement), ship events on
//! `{prefix}/ships/{id}/events`, the liveliness token `{prefix}/ships/{id}` (for the ships
//! with a state key of their own), and the process's list of ships on
//! `{prefix}/directory/{process}`; for the session, the instructor's
//! `{prefix}/environment`. All payloads are the JSON of `client-proto`, the same as over
//! HTTP, and the same tokens guard them (the attachment `bearer <token>`).
//!
//! The state and helm keys are served by one wildcard queryable and subscriber per process
//! rather than per ship: zenoh's declaration cost grows with the keys already declared,
//! which made a 20 000-ship fleet take minutes to come online. Publishing one sample per
//! state is likewise what a large fleet cannot afford, hence the fleet key.

mod config;
mod credential;
mod directory;
mod environment;
mod fleet;
mod fleet_frames;
mod forward;
mod handle;
mod helm;
mod keys;
mod latest_state;
mod own_list;
mod presence;
mod processes;
mod publish;
pub mod session_clock;
mod sink;
mod start;
mod state_keys;

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

pub use config::zenoh_config;
pub use directory::Directory;
pub use handle::ZenohHandle;
pub use helm::ACK_TIMEOUT;
pub use keys::Keys;
pub use start::{open, start, start_on, ClusterInputs, ZenohInputs, FRAME_QUEUE};

/// The `[zenoh]` table of the server configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ZenohSettings {
    pub enabled: bool,
    /// `peer` (default), `client` or `router`.
    pub mode: String,
    /// Endpoints to listen on, e.g. `tcp/127.0.0.1:7447`.
    pub listen: Vec<String>,
    /// Endpoints to connect to (other peers or a router).
    pub connect: Vec<String>,
    /// First chunk(s) of every key expression.
    pub prefix: String,
    /// Off by default and in every shipped config (the network rule): only explicit
    /// endpoints are used.
    pub multicast_scouting: bool,
    pub gossip_scouting: bool,
    /// This server's own user name for Zenoh's user/password authentication, presented
    /// when it connects to another peer or a router. Give `password` with it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub user: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub password: Option<String>,
    /// A file of accepted `user:password` lines, one a line: with it, a session that
    /// connects to this server must authenticate as one of them or is refused.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dictionary_file: Option<PathBuf>,
    /// A Zenoh JSON5 configuration (e.g. an `access_control` section) loaded first; the
    /// settings above are applied on top of it and win for every key they set.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub config_file: Option<PathBuf>,
    /// Ships (the first seen) whose states go on their own `{prefix}/ships/{id}/state`;
    /// the states of the others are batched on `{prefix}/fleet/state`. 0 puts every ship
    /// on the fleet key.
    pub per_ship_state_keys: usize,
    /// Batches (64 KiB each) of each link's transmission queue for data, 1 to 16
    /// (zenoh's `transport/link/tx/queue/size/data`, whose default is 2): a tick's burst
    /// of states waits there for the socket instead of being dropped.
    pub tx_queue_batches: u8,
    /// Most milliseconds a put with congestion control *drop* waits for room in a link's
    /// queue before it is dropped, 0 to 1000 (zenoh's
    /// `transport/link/tx/queue/congestion_control/drop/wait_before_drop`, whose default is
    /// 1 ms). Once a link has dropped, its later samples drop at once until its queue
    /// drains, so a stalled subscriber costs the publishing task this wait once, not per
    /// sample.
    pub wait_before_drop_ms: u32,
}

impl Default for ZenohSettings {
    fn default() -> Self {
        ZenohSettings {
            enabled: true,
            mode: "peer".into(),
            listen: vec!["tcp/127.0.0.1:7447".into()],
            connect: vec![],
            prefix: "wheelhouse".into(),
            multicast_scouting: false,
            gossip_scouting: false,
            user: None,
            password: None,
            dictionary_file: None,
            config_file: None,
            per_ship_state_keys: 1000,
            tx_queue_batches: 16,
            wait_before_drop_ms: 10,
        }
    }
}
