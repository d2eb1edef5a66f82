//! The Zenoh transport: states out, helm orders in, presence by liveliness.

use serde::{Deserialize, Serialize};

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
        }
    }
}
