//! The web guard: a web page in the instructor's browser must not be able to steer the fleet.
//!
//! A browser lets any page send a "simple" cross-origin request (a `POST` with a
//! `text/plain` body, no preflight) to `http://127.0.0.1:8080`, and with DNS rebinding a
//! page can even read the API under a name of its own. Two checks close both, the way
//! local developer servers do, in one layer in front of every route, before a byte of
//! the body is read:
//!
//! - **Host** (every route, GETs included): the `Host` header must name this server —
//!   its listen address, or for a loopback listener `localhost`, `127.0.0.1` or `[::1]`
//!   with its port — or one of `[http] allowed_hosts`. A rebound name fails this check:
//!   421 `forbidden_host`.
//! - **Origin** (state-changing methods: `POST`, `PUT`, `PATCH`, `DELETE`): a request
//!   that carries an `Origin` must come from the server's own origin (`http://` plus an
//!   accepted `Host`) or from one of `[http] allowed_origins`; `Origin: null` (sandboxed
//!   frames, `file://` pages) never does: 403 `forbidden_origin`. A request without an
//!   `Origin` is not a browser's cross-origin request (browsers always send it on
//!   these methods), so `curl -d` keeps working whatever its Content-Type.
//!
//! Cross-origin reads are left to the browser's same-origin policy: CORS headers are sent
//! only for `[http] allowed_origins` ([`cors_layer`]).

use std::net::{IpAddr, SocketAddr};
use std::sync::Arc;

use axum::extract::{Request, State};
use axum::http::{header, HeaderMap, HeaderValue, Method};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use tower_http::cors::{AllowOrigin, CorsLayer};

use super::settings::HttpSettings;
use crate::error::ApiError;

/// Which `Host` and `Origin` values the server accepts.
#[derive(Debug, Clone)]
pub struct WebGuard {
    listen: SocketAddr,
    /// `[http] allowed_hosts`, lower case: `name` (any port) or `name:port`.
    hosts: Vec<String>,
    /// `[http] allowed_origins`, lower case, e.g. `http://bridge.example:8000`.
    origins: Vec<String>,
}

impl WebGuard {
    /// The guard of a server listening on `listen` (the bound address, real port).
    pub fn new(listen: SocketAddr, settings: &HttpSettings) -> Self {
        WebGuard {
            listen,
            hosts: lower(&settings.allowed_hosts),
            origins: lower(&settings.allowed_origins),
        }
    }

    /// Whether a `Host` header value names this server.
    pub fn host_allowed(&self, host: &str) -> bool {
        let host = host.trim().to_ascii_lowercase();
        let Some((name, port)) = split_host(&host) else {
            return false;
        };
        let port_ok = port.unwrap_or(80) == self.listen.port();
        if self.hosts.iter().any(|h| match split_host(h) {
            Some((n, None)) => n == name,
            Some((n, Some(p))) => n == name && Some(p) == port,
            None => false,
        }) {
            return true;
        }
        if !port_ok {
            return false;
        }
        let listen_ip = self.listen.ip();
        let loopback_reachable = listen_ip.is_loopback() || listen_ip.is_unspecified();
        if loopback_reachable && matches!(name, "localhost" | "127.0.0.1" | "[::1]") {
            return true;
        }
        // An IP literal cannot be rebound: the listen address itself, or any address
        // of this machine when listening on all of them.
        match parse_ip(name) {
            Some(ip) => ip == listen_ip || listen_ip.is_unspecified(),
            None => false,
        }
    }

    /// Whether a state-changing request with this `Origin` (and an accepted `Host`) may
    /// proceed.
    pub fn origin_allowed(&self, origin: &str, host: Option<&str>) -> bool {
        let origin = origin.trim().to_ascii_lowercase();
        if origin == "null" {
            return false;
        }
        if self.origins.contains(&origin) {
            return true;
        }
        // Same origin: a page this server served, under the name the browser used.
        match (origin.strip_prefix("http://"), host) {
            (Some(authority), Some(host)) => {
                let host = host.trim().to_ascii_lowercase();
                same_authority(authority, &host) && self.host_allowed(authority)
            }
            _ => false,
        }
    }

    /// The refusal of a request, if it is refused.
    pub fn check(&self, method: &Method, headers: &HeaderMap) -> Result<(), ApiError> {
        let host = match headers.get(header::HOST) {
            None => None,
            Some(v) => match v.to_str() {
                Ok(h) if self.host_allowed(h) => Some(h),
                _ => {
                    return Err(ApiError::new(
                        421,
                        "forbidden_host",
                        format!(
                            "the Host header {:?} does not name this server (its listen \
                             address {}, localhost on a loopback listener, or \
                             [http] allowed_hosts); requests by another name are refused \
                             against DNS rebinding",
                            String::from_utf8_lossy(v.as_bytes()),
                            self.listen
                        ),
                        Some("Host"),
                    ))
                }
            },
        };
        let changes_state = !matches!(*method, Method::GET | Method::HEAD | Method::OPTIONS);
        if let (true, Some(origin)) = (changes_state, headers.get(header::ORIGIN)) {
            let text = String::from_utf8_lossy(origin.as_bytes());
            if !self.origin_allowed(&text, host) {
                return Err(ApiError::new(
                    403,
                    "forbidden_origin",
                    format!(
                        "{method} from the web origin {text:?} is refused: only the \
                         server's own origin and [http] allowed_origins may change state \
                         from a browser (requests without an Origin header, such as \
                         curl's, are accepted)"
                    ),
                    Some("Origin"),
                ));
            }
        }
        Ok(())
    }
}

/// The middleware: refuses what [`WebGuard::check`] refuses, before the route runs.
pub async fn guard(State(guard): State<Arc<WebGuard>>, request: Request, next: Next) -> Response {
    match guard.check(request.method(), request.headers()) {
        Ok(()) => next.run(request).await,
        Err(refusal) => refusal.into_response(),
    }
}

/// CORS for `[http] allowed_origins` only; `None` when there are none (no CORS headers
/// at all, so a browser keeps every other origin from reading the answers).
pub fn cors_layer(settings: &HttpSettings) -> Option<CorsLayer> {
    let origins: Vec<HeaderValue> = settings
        .allowed_origins
        .iter()
        .filter_map(|o| HeaderValue::from_str(o).ok())
        .collect();
    if origins.is_empty() {
        return None;
    }
    Some(
        CorsLayer::new()
            .allow_origin(AllowOrigin::list(origins))
            .allow_methods([Method::GET, Method::POST, Method::PUT, Method::DELETE])
            .allow_headers([header::CONTENT_TYPE, header::AUTHORIZATION]),
    )
}

/// Checks `[http] allowed_hosts` and `allowed_origins` at start, naming the bad entry.
pub fn validate(settings: &HttpSettings) -> Result<(), String> {
    for (i, h) in settings.allowed_hosts.iter().enumerate() {
        if split_host(&h.to_ascii_lowercase()).is_none() || h.contains('/') {
            return Err(format!(
                "allowed_hosts[{i}]: {h:?} is not a host name or name:port"
            ));
        }
    }
    for (i, o) in settings.allowed_origins.iter().enumerate() {
        let rest = o
            .strip_prefix("http://")
            .or_else(|| o.strip_prefix("https://"));
        let ok = rest.is_some_and(|r| !r.is_empty() && !r.contains('/'))
            && HeaderValue::from_str(o).is_ok();
        if !ok {
            return Err(format!(
                "allowed_origins[{i}]: {o:?} is not an origin such as http://name:port \
                 (scheme, host, optional port, no path)"
            ));
        }
    }
    Ok(())
}

fn lower(values: &[String]) -> Vec<String> {
    values
        .iter()
        .map(|v| v.trim().to_ascii_lowercase())
        .collect()
}

/// `name[:port]` or `[v6][:port]` into the name (brackets kept) and the port.
fn split_host(host: &str) -> Option<(&str, Option<u16>)> {
    let (name, port) = if host.starts_with('[') {
        let end = host.find(']')?;
        let (name, rest) = host.split_at(end + 1);
        match rest {
            "" => (name, None),
            r => (name, Some(r.strip_prefix(':')?)),
        }
    } else {
        match host.rsplit_once(':') {
            Some((name, port)) => (name, Some(port)),
            None => (host, None),
        }
    };
    if name.is_empty() || name.contains(':') && !name.starts_with('[') {
        return None;
    }
    let port = match port {
        None => None,
        Some(p) => Some(p.parse::<u16>().ok()?),
    };
    Some((name, port))
}

fn parse_ip(name: &str) -> Option<IpAddr> {
    name.strip_prefix('[')
        .and_then(|n| n.strip_suffix(']'))
        .unwrap_or(name)
        .parse()
        .ok()
}

/// Whether an origin's authority and a Host header name the same place (port 80 may be
/// left out of either).
fn same_authority(a: &str, b: &str) -> bool {
    match (split_host(a), split_host(b)) {
        (Some((na, pa)), Some((nb, pb))) => na == nb && pa.unwrap_or(80) == pb.unwrap_or(80),
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn guard(listen: &str, hosts: &[&str], origins: &[&str]) -> WebGuard {
        let settings = HttpSettings {
            allowed_hosts: hosts.iter().map(|s| s.to_string()).collect(),
            allowed_origins: origins.iter().map(|s| s.to_string()).collect(),
            ..HttpSettings::default()
        };
        WebGuard::new(listen.parse().unwrap(), &settings)
    }

    #[test]
    fn a_loopback_listener_accepts_its_loopback_names_at_its_port() {
        let g = guard("127.0.0.1:8080", &[], &[]);
        for ok in [
            "127.0.0.1:8080",
            "localhost:8080",
            "LOCALHOST:8080",
            "[::1]:8080",
        ] {
            assert!(g.host_allowed(ok), "{ok}");
        }
        for bad in [
            "127.0.0.1:8081",
            "localhost",
            "evil.example:8080",
            "127.0.0.1.evil.example:8080",
            "localhost.:8080",
            "10.0.0.1:8080",
            "",
            "[::1",
            "a:b:8080",
        ] {
            assert!(!g.host_allowed(bad), "{bad}");
        }
        let g = guard("127.0.0.1:80", &[], &[]);
        assert!(g.host_allowed("localhost"));
    }

    #[test]
    fn configured_hosts_and_non_loopback_listeners() {
        let g = guard("10.1.2.3:8080", &["bridge.lan", "sim.lan:443"], &[]);
        assert!(g.host_allowed("10.1.2.3:8080"));
        assert!(!g.host_allowed("localhost:8080"));
        assert!(g.host_allowed("bridge.lan:9999"));
        assert!(g.host_allowed("sim.lan:443"));
        assert!(!g.host_allowed("sim.lan:8080"));
        let g = guard("0.0.0.0:8080", &[], &[]);
        assert!(g.host_allowed("192.168.1.7:8080"));
        assert!(g.host_allowed("localhost:8080"));
        assert!(!g.host_allowed("rebound.example:8080"));
    }

    #[test]
    fn origins_own_configured_and_null() {
        let g = guard("127.0.0.1:8080", &[], &["http://instructor.lan:3000"]);
        let host = Some("127.0.0.1:8080");
        assert!(g.origin_allowed("http://127.0.0.1:8080", host));
        assert!(g.origin_allowed("http://instructor.lan:3000", host));
        assert!(!g.origin_allowed("null", host));
        assert!(!g.origin_allowed("http://127.0.0.1:9999", host));
        assert!(!g.origin_allowed("http://localhost:8080", host));
        assert!(g.origin_allowed("http://localhost:8080", Some("localhost:8080")));
        assert!(!g.origin_allowed("https://evil.example", host));
        assert!(!g.origin_allowed("http://127.0.0.1:8080", None));
    }

    #[test]
    fn check_refuses_before_anything_else() {
        let g = guard("127.0.0.1:8080", &[], &[]);
        let mut h = HeaderMap::new();
        h.insert(header::HOST, "127.0.0.1:8080".parse().unwrap());
        assert!(g.check(&Method::POST, &h).is_ok(), "no Origin: curl");
        h.insert(header::ORIGIN, "http://evil.example".parse().unwrap());
        let e = g.check(&Method::POST, &h).unwrap_err();
        assert_eq!(
            (e.status, e.body.error.code.as_str()),
            (403, "forbidden_origin")
        );
        assert!(
            g.check(&Method::GET, &h).is_ok(),
            "reads are the browser's to refuse"
        );
        h.insert(header::ORIGIN, "null".parse().unwrap());
        assert_eq!(g.check(&Method::DELETE, &h).unwrap_err().status, 403);
        h.insert(header::HOST, "evil.example:8080".parse().unwrap());
        let e = g.check(&Method::GET, &h).unwrap_err();
        assert_eq!(
            (e.status, e.body.error.code.as_str()),
            (421, "forbidden_host")
        );
    }

    #[test]
    fn bad_settings_name_the_entry() {
        let mut s = HttpSettings {
            allowed_origins: vec!["http://ok:1".into(), "evil.example".into()],
            ..HttpSettings::default()
        };
        assert!(validate(&s).unwrap_err().starts_with("allowed_origins[1]"));
        s.allowed_origins = vec!["http://a/path".into()];
        assert!(validate(&s).is_err());
        s.allowed_origins.clear();
        s.allowed_hosts = vec!["a:b:c".into()];
        assert!(validate(&s).unwrap_err().starts_with("allowed_hosts[0]"));
        s.allowed_hosts = vec!["sim.lan".into(), "[::1]:80".into()];
        assert!(validate(&s).is_ok());
    }
}
