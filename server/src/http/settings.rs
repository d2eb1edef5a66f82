//! The `[http]` table of the server configuration: where the API listens, its body
//! limits and the web guard's allowed hosts and origins.
//!
//! It lives with the transport it configures (as `[zenoh]` does in `zenoh_io`), so the
//! configuration depends on the transport and never the other way round.

use std::net::SocketAddr;

use serde::Deserialize;

/// The `[http]` table.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HttpSettings {
    /// Address to listen on; port 0 picks a free port.
    pub listen: SocketAddr,
    /// Largest request body accepted.
    pub body_limit_bytes: usize,
    // --- web guard (issue 16): see http/guard.rs ---
    /// Extra names the `Host` header may carry (`name` at any port, or `name:port`),
    /// beyond the listen address (and localhost on a loopback listener).
    pub allowed_hosts: Vec<String>,
    /// Web origins (`http://name:port`) allowed to change state from a browser, and sent
    /// CORS headers; the server's own origin is always allowed.
    pub allowed_origins: Vec<String>,
    /// `serve --insecure-open`: listen beyond loopback with no tokens configured.
    #[serde(skip)]
    pub insecure_open: bool,
    /// Largest chart `PUT /api/v1/chart` accepts (issue 21); `body_limit_bytes` stays
    /// the limit of every other request.
    pub chart_limit_bytes: usize,
}

/// The default `[http] chart_limit_bytes`: 16 MiB.
pub const DEFAULT_CHART_LIMIT_BYTES: usize = 16 * 1024 * 1024;

impl Default for HttpSettings {
    fn default() -> Self {
        HttpSettings {
            listen: SocketAddr::from(([127, 0, 0, 1], 8080)),
            body_limit_bytes: 64 * 1024,
            allowed_hosts: Vec::new(),
            allowed_origins: Vec::new(),
            insecure_open: false,
            chart_limit_bytes: DEFAULT_CHART_LIMIT_BYTES,
        }
    }
}
