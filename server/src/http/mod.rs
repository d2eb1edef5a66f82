//! The JSON HTTP API (axum) under `/api/v1`, plus `/health`.
//!
//! The handlers never touch the physics: reads come from the latest tick frame (a
//! `watch`), writes become [`Request`](crate::sim::request::messages::Request)s for the tick loop,
//! checked there by the rules every transport shares. Bodies are read as bytes and
//! decoded as JSON whatever their `Content-Type`, so `curl -d '{...}'` works, and every
//! error, the framework's own included, is the shared JSON error body.
//!
//! Overload: helm orders and manoeuvre starts take a token from the shared
//! [`RateLimiter`] (per token, or per connection without tokens: 429 `rate_limited`),
//! and [`serve`] caps the open connections (503 `too_many_connections` beyond).

mod auth;
// The chart and CPA routes (issue 21).
mod chart;
mod client;
mod connections;
mod environment;
mod error;
mod guard;
mod info;
mod manoeuvres;
mod nmea;
mod openapi;
mod settings;
mod ships;
mod sim;
pub(crate) mod stations;

use std::sync::Arc;
use std::time::{Duration, Instant};

use axum::extract::DefaultBodyLimit;
use axum::routing::{delete, get, post, put, MethodRouter};
use axum::Router;
use client_proto::ModelInfo;
use tokio::sync::watch;

use crate::access::Access;
use crate::limits::RateLimiter;
use crate::ships::ShipRegistry;
use crate::sim::frame::TickFrame;
use crate::sim::request::messages::Requests;
use crate::sim::SimStats;

pub use crate::sim::wire::model_info;
pub use connections::{ClientAddr, LimitedListener};
pub use guard::{cors_layer, validate as validate_web_settings, WebGuard};
pub use openapi::document as openapi_document;
pub use settings::{HttpSettings, DEFAULT_CHART_LIMIT_BYTES};

/// A component's status for `/health` (the recorder's, say), read on each request.
pub type StatusFn = Arc<dyn Fn() -> serde_json::Value + Send + Sync>;

/// What the handlers share.
#[derive(Clone)]
pub struct ApiState {
    pub requests: Requests,
    pub latest: watch::Receiver<Arc<TickFrame>>,
    pub stats: Arc<SimStats>,
    pub models: Arc<Vec<ModelInfo>>,
    pub process_id: String,
    pub started: Instant,
    /// How long a write waits for the tick that shows it (read-your-writes).
    pub tick_period: Duration,
    pub body_limit: usize,
    /// Extra entries of `/health`, by key.
    pub status: Vec<(&'static str, StatusFn)>,
    /// The token table (open: everything allowed).
    pub access: Arc<Access>,
    /// Helm orders per client (unlimited unless set from `[limits]`).
    pub limiter: Arc<RateLimiter>,
    /// The ships other processes of the session own (`None`: this process is alone).
    pub remote: Option<Arc<dyn crate::remote::RemoteShips>>,
    /// Which `Host` and `Origin` headers are accepted (set from the bound address and
    /// `[http]`; the default accepts only loopback names at port 0, i.e. nothing real).
    pub guard: Arc<WebGuard>,
    /// CORS for `[http] allowed_origins` (none: no CORS headers).
    pub cors: Option<tower_http::cors::CorsLayer>,
    /// The browser stations' events and fleet summary (issue 17).
    pub stations: stations::StationsHub,
    /// The NMEA outputs (issue 18); `None`: not available (tests of the API alone).
    pub nmea: Option<crate::nmea::NmeaHandle>,
    // --- charted waters (issue 21) ---
    /// Largest chart `PUT /api/v1/chart` accepts (`[http] chart_limit_bytes`).
    pub chart_limit: usize,
    /// The session plane an uploaded chart is indexed in (the session's origin).
    pub plane: crate::sim::geo::SessionPlane,
}

impl ApiState {
    pub fn new(
        requests: Requests,
        latest: watch::Receiver<Arc<TickFrame>>,
        stats: Arc<SimStats>,
        registry: &ShipRegistry,
        process_id: String,
        tick_period: Duration,
        body_limit: usize,
    ) -> Self {
        ApiState {
            requests,
            latest,
            stats,
            models: Arc::new(registry.models().map(|m| model_info(m)).collect()),
            process_id,
            started: Instant::now(),
            tick_period,
            body_limit,
            status: Vec::new(),
            access: Arc::new(Access::default()),
            limiter: Arc::new(RateLimiter::unlimited()),
            remote: None,
            guard: Arc::new(WebGuard::new(
                std::net::SocketAddr::from(([127, 0, 0, 1], 0)),
                &HttpSettings::default(),
            )),
            cors: None,
            stations: stations::StationsHub::new(),
            nmea: None,
            chart_limit: DEFAULT_CHART_LIMIT_BYTES,
            plane: crate::sim::SessionSettings::default().plane(),
        }
    }
}

/// Every route: method, path, handler. The router and the OpenAPI document's test both
/// read this one table, so no route can be served undocumented.
pub fn routes() -> Vec<(&'static str, &'static str, MethodRouter<ApiState>)> {
    vec![
        ("GET", "/health", get(info::health)),
        ("GET", "/api/v1/models", get(info::models)),
        ("GET", "/api/v1/ships", get(ships::list)),
        ("POST", "/api/v1/ships", post(ships::create)),
        ("GET", "/api/v1/ships/{id}", get(ships::get_one)),
        ("PUT", "/api/v1/ships/{id}", put(ships::place)),
        ("DELETE", "/api/v1/ships/{id}", delete(ships::remove)),
        ("POST", "/api/v1/ships/{id}/helm", post(ships::helm)),
        (
            "POST",
            "/api/v1/ships/{id}/manoeuvres",
            post(manoeuvres::start),
        ),
        (
            "GET",
            "/api/v1/ships/{id}/manoeuvres/{mid}",
            get(manoeuvres::get_one),
        ),
        (
            "DELETE",
            "/api/v1/ships/{id}/manoeuvres/{mid}",
            delete(manoeuvres::cancel),
        ),
        ("GET", "/api/v1/sim", get(sim::get)),
        ("PUT", "/api/v1/sim", put(sim::put)),
        ("GET", "/api/v1/environment", get(environment::get)),
        ("PUT", "/api/v1/environment", put(environment::put)),
        ("GET", "/api/v1/openapi.json", get(info::openapi)),
        // The browser stations' live data (issue 17).
        ("GET", "/api/v1/stream", get(stations::stream)),
        ("GET", "/api/v1/fleet", get(stations::fleet)),
        ("GET", "/api/v1/stations", get(stations::stations_info)),
        // NMEA 0183 / AIS outputs (issue 18).
        ("GET", "/api/v1/nmea", get(nmea::list)),
        ("POST", "/api/v1/nmea", post(nmea::create)),
        ("DELETE", "/api/v1/nmea/{id}", delete(nmea::remove)),
        // Charts and CPA/TCPA (issue 21); the chart's own body limit is applied in its
        // handler (`chart_limit`), not by the API-wide layer.
        ("GET", "/api/v1/chart", get(chart::get)),
        (
            "PUT",
            "/api/v1/chart",
            put(chart::put).layer(DefaultBodyLimit::disable()),
        ),
        ("GET", "/api/v1/ships/{id}/cpa", get(chart::cpa)),
        ("GET", "/api/v1/ships/{id}/depth", get(chart::depth)),
        // The JSON Schemas of the messages, generated from client-proto (issue 16).
        ("GET", "/api/v1/schemas/{name}", get(info::schema)),
    ]
}

/// The API, ready to serve.
pub fn router(state: ApiState) -> Router {
    let body_limit = state.body_limit;
    let guard = state.guard.clone();
    let cors = state.cors.clone();
    let app = routes()
        .into_iter()
        .fold(Router::new(), |router, (_, path, handler)| {
            router.route(path, handler)
        })
        // The station pages and their assets (issue 17).
        .merge(stations::pages())
        .fallback(error::not_found)
        .layer(DefaultBodyLimit::max(body_limit));
    // CORS inside the guard (a preflight is Host-checked too), the guard outermost but
    // for the JSON error rewrite, so a refused request never reaches a handler.
    let app = match cors {
        Some(cors) => app.layer(cors),
        None => app,
    };
    app.layer(axum::middleware::from_fn_with_state(guard, guard::guard))
        .layer(axum::middleware::map_response(error::json_errors))
        .with_state(state)
}

/// Serves `app` on `listener` until `shutdown` resolves, with at most `max_connections`
/// open connections at once (0: no cap) and each request's peer address known to the
/// rate limiter.
pub async fn serve(
    listener: tokio::net::TcpListener,
    app: Router,
    max_connections: usize,
    shutdown: impl std::future::Future<Output = ()> + Send + 'static,
) -> std::io::Result<()> {
    let listener = LimitedListener::new(listener, max_connections);
    axum::serve(
        listener,
        app.into_make_service_with_connect_info::<ClientAddr>(),
    )
    .with_graceful_shutdown(shutdown)
    .await
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeSet;

    #[test]
    fn the_openapi_document_describes_exactly_the_routes() {
        let doc: serde_json::Value = serde_json::from_str(openapi_document()).unwrap();
        assert_eq!(doc["openapi"], "3.1.0");
        let documented: BTreeSet<(String, String)> = doc["paths"]
            .as_object()
            .unwrap()
            .iter()
            .flat_map(|(path, item)| {
                item.as_object()
                    .unwrap()
                    .keys()
                    .filter(|k| ["get", "post", "put", "patch", "delete"].contains(&k.as_str()))
                    .map(move |m| (m.to_uppercase(), path.clone()))
            })
            .collect();
        let served: BTreeSet<(String, String)> = routes()
            .into_iter()
            .map(|(m, p, _)| (m.to_owned(), p.to_owned()))
            .collect();
        assert_eq!(documented, served);
        assert_eq!(openapi::documented_routes(), served);
    }
}
