//! `/api/v1/ships`: list, create, read, remove and steer ships.
//!
//! A write is answered by the tick loop at once but takes effect at the next tick, so
//! create and delete wait (a tick at most) until the latest frame shows the change before
//! replying: a client that has its 201 or 204 finds the ship there, or gone, on its next
//! GET (at once while the session is paused: nothing is published then). A helm order
//! is acknowledged at once with the tick at which it applies. The instructor places a
//! ship with PUT; reads carry each ship's autopilot state.

use std::future::Future;
use std::sync::Arc;

use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::{Path, State};
use axum::http::{header, HeaderMap, StatusCode};
use axum::response::IntoResponse;
use axum::Json;
use client_proto::{
    CreateShip, HelmAck, HelmCommand, OrderSource, PlaceReply, PlaceShip, ShipState,
};
use serde::Serialize;
use tokio::sync::oneshot;

use super::auth::principal;
use super::client::{take_order, Peer};
use super::error::body_bytes;
use super::ApiState;
use crate::error::ApiError;
use crate::remote::RemoteShips;
use crate::sim::frame::TickFrame;
use crate::sim::request::decode::decode_json;
use crate::sim::request::helm_command::helm_request;
use crate::sim::request::messages::{submit, Request};

/// A ship's state as the HTTP API shows it: the state message, whose `autopilot` the
/// session fills in (the same message Zenoh publishes and the recorder writes).
#[derive(Debug, Serialize)]
#[serde(transparent)]
pub struct ShipView {
    pub state: ShipState,
}

fn view(state: &ShipState) -> ShipView {
    ShipView {
        state: state.clone(),
    }
}

/// Every ship of the session: this process's from its latest frame, and those other
/// processes own from their answers (ordered by id either way).
pub async fn list(
    State(api): State<ApiState>,
    headers: HeaderMap,
) -> Result<Json<Vec<ShipView>>, ApiError> {
    principal(&api, &headers)?;
    let frame = api.latest.borrow().clone();
    let mut ships: Vec<ShipView> = frame.states.iter().map(view).collect();
    if let Some(remote) = &api.remote {
        let others = remote.states(credential(&headers)).await;
        ships.extend(others.into_iter().map(|state| ShipView { state }));
        ships.sort_by(|a, b| a.state.id.cmp(&b.state.id));
    }
    Ok(Json(ships))
}

pub async fn get_one(
    State(api): State<ApiState>,
    Path(id): Path<String>,
    headers: HeaderMap,
) -> Result<Json<ShipView>, ApiError> {
    principal(&api, &headers)?;
    let frame = api.latest.borrow().clone();
    if let Some(state) = find(&frame, &id) {
        return Ok(Json(view(state)));
    }
    if let Some(remote) = remote_owner(&api, &id) {
        if let Some(state) = remote.state(&id, credential(&headers)).await {
            return Ok(Json(ShipView { state }));
        }
    }
    Err(ApiError::unknown_ship(&id))
}

/// The `Authorization` header as received, which the owner of a ship checks again when
/// a request is forwarded to it.
fn credential(headers: &HeaderMap) -> Option<String> {
    headers
        .get(header::AUTHORIZATION)
        .and_then(|v| v.to_str().ok())
        .map(str::to_owned)
}

/// The other processes, when one of them owns ship `id`.
fn remote_owner<'a>(api: &'a ApiState, id: &str) -> Option<&'a Arc<dyn RemoteShips>> {
    api.remote
        .as_ref()
        .filter(|remote| remote.owner_elsewhere(id).is_some())
}

/// Instructor actions on a ship are taken by its owner's API only.
fn refuse_if_owned_elsewhere(api: &ApiState, id: &str) -> Result<(), ApiError> {
    let owner = api.remote.as_ref().and_then(|r| r.owner_elsewhere(id));
    match owner {
        Some(owner) => Err(ApiError::new(
            409,
            "owned_elsewhere",
            format!(
                "ship {id:?} is simulated by process {owner:?}: send this request to that \
                 process's API (helm orders are forwarded from any process)"
            ),
            None,
        )),
        None => Ok(()),
    }
}

/// `PUT /api/v1/ships/{id}`: the instructor places, turns or re-speeds a ship; the
/// reply is its state from the tick that shows the change.
pub async fn place(
    State(api): State<ApiState>,
    Path(id): Path<String>,
    headers: HeaderMap,
    body: Result<Bytes, BytesRejection>,
) -> Result<Json<PlaceReply>, ApiError> {
    let who = principal(&api, &headers)?;
    who.may_instruct()?;
    refuse_if_owned_elsewhere(&api, &id)?;
    let place: PlaceShip = decode_json(&body_bytes(body, api.body_limit)?)?;
    let target = id.clone();
    let tick = ask(&api, |reply| Request::PlaceShip {
        id: target,
        place,
        author: who.name,
        reply,
    })
    .await?;
    let shown = wait_for_frame(&api, |f| f.tick >= tick).await;
    let state = shown.as_deref().and_then(|f| find(f, &id).map(view));
    Ok(Json(PlaceReply {
        id,
        applied_tick: tick,
        place,
        state: state.map(|v| v.state),
    }))
}

pub async fn create(
    State(api): State<ApiState>,
    headers: HeaderMap,
    body: Result<Bytes, BytesRejection>,
) -> Result<impl IntoResponse, ApiError> {
    let who = principal(&api, &headers)?;
    who.may_instruct()?;
    let req: CreateShip = decode_json(&body_bytes(body, api.body_limit)?)?;
    // The AIS identity (issue 18): checked here, kept by the NMEA outputs.
    crate::nmea::identity::check_fields(req.mmsi, req.name.as_deref(), req.call_sign.as_deref())
        .map_err(|(field, reason)| ApiError::new(422, "invalid_field", reason, Some(field)))?;
    let identity = (req.mmsi, req.name.clone(), req.call_sign.clone());
    let author = who.name;
    let state = ask(&api, |reply| Request::CreateShip { req, author, reply }).await?;
    if let Some(nmea) = &api.nmea {
        let (mmsi, name, call_sign) = identity;
        nmea.identities()
            .record(&state.id, mmsi, name.as_deref(), call_sign.as_deref());
    }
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
    headers: HeaderMap,
) -> Result<StatusCode, ApiError> {
    let who = principal(&api, &headers)?;
    who.may_instruct()?;
    refuse_if_owned_elsewhere(&api, &id)?;
    let target = id.clone();
    let author = who.name;
    ask(&api, |reply| Request::RemoveShip {
        id: target,
        author,
        reply,
    })
    .await?;
    // Absent from the latest frame means removed: the id cannot be reused before the
    // frame that publishes its removal.
    wait_for_frame(&api, |f| find(f, &id).is_none()).await;
    Ok(StatusCode::NO_CONTENT)
}

pub async fn helm(
    State(api): State<ApiState>,
    Path(id): Path<String>,
    Peer(peer): Peer,
    headers: HeaderMap,
    body: Result<Bytes, BytesRejection>,
) -> Result<(StatusCode, Json<serde_json::Value>), ApiError> {
    let who = principal(&api, &headers)?;
    who.may_steer(&id)?;
    // Before decoding: a flood of garbage costs its sender its tokens too.
    take_order(&api, &who, peer)?;
    let body = body_bytes(body, api.body_limit)?;
    let command: HelmCommand = decode_json(&body)?;
    if let Some(remote) = remote_owner(&api, &id) {
        // The owner decodes and checks it again: the reply is its own.
        let ack = remote
            .helm(&id, body.to_vec(), credential(&headers))
            .await?;
        return Ok((StatusCode::ACCEPTED, Json(ack)));
    }
    let ack = submit_helm(&api, id, command, OrderSource::Http).await?;
    let ack = serde_json::to_value(&ack).expect("acks serialise");
    Ok((StatusCode::ACCEPTED, Json(ack)))
}

/// A helm command as the tick loop takes it: a plain order, or the autopilot. The reply
/// is the `HelmAck` (with `order.heading_deg` for the autopilot).
pub async fn submit_helm(
    api: &ApiState,
    id: String,
    command: HelmCommand,
    source: OrderSource,
) -> Result<HelmAck, ApiError> {
    try_ask(api, |reply| helm_request(id, command, source, Some(reply))).await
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
    try_ask(api, |reply| Ok(request(reply))).await
}

/// [`ask`], for a request that may be refused while it is being made.
pub(super) async fn try_ask<T>(
    api: &ApiState,
    request: impl FnOnce(oneshot::Sender<Result<T, ApiError>>) -> Result<Request, ApiError>,
) -> Result<T, ApiError> {
    let (tx, rx) = oneshot::channel();
    submit(&api.requests, request(tx)?)?;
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
    // No frame comes while the session is paused.
    let paused = api.stats.paused();
    let patience = api.tick_period * 5 + std::time::Duration::from_secs(1);
    async move {
        if paused {
            return None;
        }
        let wait = latest.wait_for(|f| ready(f));
        match tokio::time::timeout(patience, wait).await {
            Ok(Ok(frame)) => Some(frame.clone()),
            _ => None,
        }
    }
}
