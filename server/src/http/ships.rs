//! `/api/v1/ships`: list, create, read, remove and steer ships.
//!
//! A write is answered by the tick loop at once but takes effect at the next tick, so
//! create and delete wait (a tick at most) until the latest frame shows the change before
//! replying: a client that has its 201 or 204 finds the ship there, or gone, on its next
//! GET. A helm order is acknowledged at once with the tick at which it applies.

use std::future::Future;
use std::sync::Arc;

use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::{Path, State};
use axum::http::{header, StatusCode};
use axum::response::IntoResponse;
use axum::Json;
use client_proto::{CreateShip, HelmAck, HelmOrder, OrderSource, ShipState};
use tokio::sync::oneshot;

use super::error::body_bytes;
use super::ApiState;
use crate::sim::decode::decode_json;
use crate::sim::messages::{submit, ApiError, Request, TickFrame};

pub async fn list(State(api): State<ApiState>) -> Json<Vec<ShipState>> {
    let frame = api.latest.borrow().clone();
    Json(frame.states.clone())
}

pub async fn get_one(
    State(api): State<ApiState>,
    Path(id): Path<String>,
) -> Result<Json<ShipState>, ApiError> {
    let frame = api.latest.borrow().clone();
    find(&frame, &id)
        .cloned()
        .map(Json)
        .ok_or_else(|| ApiError::new(404, "unknown_ship", format!("no ship with id {id:?}"), None))
}

pub async fn create(
    State(api): State<ApiState>,
    body: Result<Bytes, BytesRejection>,
) -> Result<impl IntoResponse, ApiError> {
    let req: CreateShip = decode_json(&body_bytes(body, api.body_limit)?)?;
    let state = ask(&api, |reply| Request::CreateShip { req, reply }).await?;
    let shown = wait_for_frame(&api, |f| f.tick >= state.tick).await;
    let state = shown
        .as_deref()
        .and_then(|f| find(f, &state.id).cloned())
        .unwrap_or(state);
    let location = format!("/api/v1/ships/{}", state.id);
    Ok((
        StatusCode::CREATED,
        [(header::LOCATION, location)],
        Json(state),
    ))
}

pub async fn remove(
    State(api): State<ApiState>,
    Path(id): Path<String>,
) -> Result<StatusCode, ApiError> {
    let target = id.clone();
    ask(&api, |reply| Request::RemoveShip { id: target, reply }).await?;
    // Absent from the latest frame means removed: the id cannot be reused before the
    // frame that publishes its removal.
    wait_for_frame(&api, |f| find(f, &id).is_none()).await;
    Ok(StatusCode::NO_CONTENT)
}

pub async fn helm(
    State(api): State<ApiState>,
    Path(id): Path<String>,
    body: Result<Bytes, BytesRejection>,
) -> Result<(StatusCode, Json<HelmAck>), ApiError> {
    let order: HelmOrder = decode_json(&body_bytes(body, api.body_limit)?)?;
    let ack = ask(&api, |reply| Request::Helm {
        id,
        order,
        source: OrderSource::Http,
        reply: Some(reply),
    })
    .await?;
    Ok((StatusCode::ACCEPTED, Json(ack)))
}

fn find<'a>(frame: &'a TickFrame, id: &str) -> Option<&'a ShipState> {
    // Frames list ships ordered by id.
    frame
        .states
        .binary_search_by(|s| s.id.as_str().cmp(id))
        .ok()
        .map(|i| &frame.states[i])
}

/// Sends a request to the tick loop and waits for its answer.
pub(super) async fn ask<T>(
    api: &ApiState,
    request: impl FnOnce(oneshot::Sender<Result<T, ApiError>>) -> Request,
) -> Result<T, ApiError> {
    let (tx, rx) = oneshot::channel();
    submit(&api.requests, request(tx))?;
    // The loop answers between ticks; a loop that does not answer within many ticks is
    // stuck, and the client is better told so than left waiting.
    let patience = api.tick_period * 20 + std::time::Duration::from_secs(2);
    match tokio::time::timeout(patience, rx).await {
        Ok(Ok(answer)) => answer,
        Ok(Err(_)) => Err(ApiError::new(
            503,
            "shutting_down",
            "the simulation stopped before answering",
            None,
        )),
        Err(_) => Err(ApiError::new(
            503,
            "sim_unresponsive",
            "the simulation did not answer in time",
            None,
        )),
    }
}

/// The first frame, from the latest on, that satisfies `ready`: `None` if none does
/// within a few ticks (the loop stopped, or the ship changed again meanwhile).
fn wait_for_frame(
    api: &ApiState,
    ready: impl Fn(&TickFrame) -> bool,
) -> impl Future<Output = Option<Arc<TickFrame>>> {
    let mut latest = api.latest.clone();
    let patience = api.tick_period * 5 + std::time::Duration::from_secs(1);
    async move {
        let wait = latest.wait_for(|f| ready(f));
        match tokio::time::timeout(patience, wait).await {
            Ok(Ok(frame)) => Some(frame.clone()),
            _ => None,
        }
    }
}
