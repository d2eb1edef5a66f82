//! `/api/v1/chart`, `/api/v1/ships/{id}/cpa` and `/api/v1/ships/{id}/depth` (issue 21):
//! the chart in force, the ships' closest points of approach and the water under them.
//!
//! A chart is uploaded whole with PUT (instructor): the body has its own limit,
//! `[http] chart_limit_bytes` (16 MiB by default; every other route keeps the API's
//! 64 KiB), and is parsed and indexed here, off the tick loop, in the session's plane;
//! the loop only swaps it in at the next tick. A refused chart is a 422 naming the
//! feature and the field. GET answers the GeoJSON text as it was given.

use axum::body::Body;
use axum::extract::{Path, State};
use axum::http::{header, HeaderMap};
use axum::response::{IntoResponse, Response};
use axum::Json;
use client_proto::{ChartReply, CpaReply, DepthReply, Sounding};

use super::auth::principal;
use super::ships::ask;
use super::ApiState;
use crate::chart::{Chart, Depth};
use crate::error::ApiError;
use crate::sim::request::messages::Request;
use crate::sim::session::chart_error;

pub async fn get(State(api): State<ApiState>, headers: HeaderMap) -> Result<Response, ApiError> {
    principal(&api, &headers)?;
    let frame = api.latest.borrow().clone();
    let Some(chart) = &frame.chart else {
        return Err(ApiError::new(
            404,
            "no_chart",
            "the session has no chart (open sea); PUT /api/v1/chart uploads one",
            None,
        ));
    };
    Ok((
        [(header::CONTENT_TYPE, "application/geo+json")],
        chart.text.to_string(),
    )
        .into_response())
}

pub async fn put(
    State(api): State<ApiState>,
    headers: HeaderMap,
    body: Body,
) -> Result<Json<ChartReply>, ApiError> {
    let who = principal(&api, &headers)?;
    who.may_instruct()?;
    let limit = api.chart_limit;
    let bytes = axum::body::to_bytes(body, limit).await.map_err(|_| {
        ApiError::new(
            413,
            "body_too_large",
            format!("the chart is larger than the limit of {limit} bytes (http.chart_limit_bytes)"),
            None,
        )
    })?;
    let text = std::str::from_utf8(&bytes).map_err(|_| {
        ApiError::new(
            400,
            "invalid_json",
            "the chart is not UTF-8 text",
            Some("chart"),
        )
    })?;
    let plane = api.plane;
    let text = text.to_owned();
    // Parsing and indexing a large chart takes a while: not on the async workers.
    let chart = tokio::task::spawn_blocking(move || Chart::parse(&text, &plane))
        .await
        .map_err(|_| ApiError::new(500, "internal", "the chart parser failed", None))?
        .map_err(|e| chart_error(&e))?;
    let chart = std::sync::Arc::new(chart);
    let summary = chart.summary();
    let tick = ask(&api, |reply| Request::SetChart {
        chart,
        author: who.name,
        reply,
    })
    .await?;
    Ok(Json(ChartReply { tick, summary }))
}

pub async fn cpa(
    State(api): State<ApiState>,
    Path(id): Path<String>,
    headers: HeaderMap,
) -> Result<Json<CpaReply>, ApiError> {
    principal(&api, &headers)?;
    let frame = api.latest.borrow().clone();
    if !frame.states.iter().any(|s| s.id == id) {
        return Err(ApiError::unknown_ship(&id));
    }
    Ok(Json(frame.cpa.reply(&id)))
}

/// The water under ship `id` at its last published state: the chart in force at its
/// position, its draught, its squat and the under-keel clearance, as the groundings
/// compute them (docs/charts.md), for the bridge console's sounder.
pub async fn depth(
    State(api): State<ApiState>,
    Path(id): Path<String>,
    headers: HeaderMap,
) -> Result<Json<DepthReply>, ApiError> {
    principal(&api, &headers)?;
    let frame = api.latest.borrow().clone();
    let unknown = || ApiError::unknown_ship(&id);
    let s = frame
        .states
        .iter()
        .find(|s| s.id == id)
        .ok_or_else(unknown)?;
    let model = api
        .models
        .iter()
        .find(|m| m.id == s.model)
        .ok_or_else(unknown)?;
    let squat = crate::sim::contacts::barrass_squat_m(model.block_coefficient, s.speed_mps);
    let (sounding, depth) = match &frame.chart {
        None => (Sounding::NoChart, None),
        Some(chart) => match chart.index.depth_at([s.x_m, s.y_m]) {
            Depth::Charted(d) => (Sounding::Charted, Some(d)),
            Depth::Land => (Sounding::Land, None),
            Depth::Unknown => (Sounding::Uncharted, None),
        },
    };
    Ok(Json(DepthReply {
        id: s.id.clone(),
        tick: s.tick,
        sounding,
        depth_m: depth,
        draught_m: model.draught_m,
        squat_m: squat,
        ukc_m: depth.map(|d| d - model.draught_m - squat),
        depth_to_draught: depth.map(|d| d / model.draught_m),
    }))
}
