//! `GET /api/v1/fleet`: the compact summary of every ship (id, position, heading, speed
//! over the ground), rebuilt at most once a second however many clients ask, for charts
//! of fleets too large to follow state by state.

use axum::extract::State;
use axum::http::{header, HeaderMap};
use axum::response::IntoResponse;

use crate::error::ApiError;
use crate::http::ApiState;

pub async fn get(
    State(api): State<ApiState>,
    headers: HeaderMap,
) -> Result<impl IntoResponse, ApiError> {
    let credential = headers
        .get(header::AUTHORIZATION)
        .map(|v| v.to_str().unwrap_or("<not text>"));
    api.access.authenticate(credential)?;
    let frame = api.latest.borrow().clone();
    let json = api.stations.fleet_json(&frame);
    Ok((
        [(header::CONTENT_TYPE, "application/json")],
        json.to_string(),
    ))
}

/// `GET /api/v1/stations`: whether signing in is needed, and which bridge steers which
/// ships (names only: the tokens never leave the server).
pub async fn info(
    State(api): State<ApiState>,
    headers: HeaderMap,
) -> Result<axum::Json<client_proto::StationsInfo>, ApiError> {
    let credential = headers
        .get(header::AUTHORIZATION)
        .map(|v| v.to_str().unwrap_or("<not text>"));
    api.access.authenticate(credential)?;
    let bridges = api
        .access
        .bridges()
        .into_iter()
        .map(|(name, ships)| client_proto::BridgeAssignment { name, ships })
        .collect();
    Ok(axum::Json(client_proto::StationsInfo {
        open: api.access.is_open(),
        bridges,
    }))
}
