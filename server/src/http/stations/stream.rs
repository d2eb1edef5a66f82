//! `GET /api/v1/stream`: the session live, as Server-Sent Events.
//!
//! Events: `state` (a JSON array of ship states, the objects of `GET /api/v1/ships`),
//! `sim` (the `/api/v1/sim` object, when its clock changes), `event` (a ship's or the
//! session's event, see `StreamEvent`; groundings and collisions are ship events),
//! `cpa` (each second, `{"tick","sim_time_s","range_m","entries":[{id,other,range_m,
//! cpa_m,tcpa_s}]}` for the watched ships, issue 21), `fleet` (the
//! compact summary, with `summary=1`) and `lagged` (events skipped by a client too slow
//! to take them).
//!
//! The stream samples the latest frame at `hz` instead of queueing every frame, so a slow
//! client is sent the latest states when it is ready, never a backlog, and the tick loop
//! never waits for it: the `watch` it reads is written by the loop whatever the readers
//! do. Events come from the hub's bounded channel, which drops the oldest for a reader
//! that lags. The clock is asked of the tick loop at most twice a second.

use std::collections::VecDeque;
use std::convert::Infallible;
use std::sync::Arc;
use std::time::Duration;

use axum::extract::{RawQuery, State};
use axum::http::{header, HeaderMap};
use axum::response::sse::{Event, KeepAlive, Sse};
use axum::response::IntoResponse;
use client_proto::{SimStatus, StreamEvent};
use futures_util::stream;
use tokio::sync::{broadcast, oneshot, watch};
use tokio::time::{Instant, MissedTickBehavior};

use super::hub::FLEET_PERIOD;
use super::query::StreamQuery;
use crate::error::ApiError;
use crate::http::ApiState;
use crate::sim::frame::TickFrame;
use crate::sim::request::messages::{submit, Request};

/// How often the stream asks the tick loop for its clock (a `sim` event is sent only
/// when what it says changes).
const SIM_PERIOD: Duration = Duration::from_millis(500);

/// Who is asking: every role may watch, but the token must be good.
fn authenticate(api: &ApiState, headers: &HeaderMap) -> Result<String, ApiError> {
    let credential = headers
        .get(header::AUTHORIZATION)
        .map(|v| v.to_str().unwrap_or("<not text>"));
    Ok(api.access.authenticate(credential)?.name)
}

/// The tick rate the loop runs at, the most `state` events a second can carry.
pub fn max_hz(api: &ApiState) -> f64 {
    1.0 / api.tick_period.as_secs_f64().max(1e-6)
}

pub async fn stream(
    State(api): State<ApiState>,
    headers: HeaderMap,
    RawQuery(raw): RawQuery,
) -> Result<impl IntoResponse, ApiError> {
    let author = authenticate(&api, &headers)?;
    let query = StreamQuery::parse(raw.as_deref(), max_hz(&api))?;
    let streamer = Streamer::new(api, query, author);
    let events = stream::unfold(streamer, |mut s| async move {
        let event = s.next().await?;
        Some((Ok::<_, Infallible>(event), s))
    });
    // The keep-alive comment also tells a client on a paused session that it is alive;
    // `X-Accel-Buffering: no` keeps a reverse proxy from holding the events back.
    Ok((
        [
            (header::CACHE_CONTROL, "no-store"),
            (header::HeaderName::from_static("x-accel-buffering"), "no"),
        ],
        Sse::new(events).keep_alive(KeepAlive::new().interval(Duration::from_secs(10))),
    ))
}

/// One client's stream: when to send what, and what it sent last.
struct Streamer {
    api: ApiState,
    query: StreamQuery,
    author: String,
    latest: watch::Receiver<Arc<TickFrame>>,
    events: broadcast::Receiver<Arc<StreamEvent>>,
    states_every: tokio::time::Interval,
    next_sim: Instant,
    next_fleet: Instant,
    sent_tick: Option<u64>,
    /// The tick of the last CPA table sent (issue 21).
    sent_cpa: Option<u64>,
    sent_sim: Option<SimStatus>,
    pending: VecDeque<Event>,
    closed: bool,
}

impl Streamer {
    fn new(api: ApiState, query: StreamQuery, author: String) -> Self {
        let mut states_every = tokio::time::interval(Duration::from_secs_f64(1.0 / query.hz));
        // A client that was not ready for a while gets one send, not a burst.
        states_every.set_missed_tick_behavior(MissedTickBehavior::Skip);
        Streamer {
            latest: api.latest.clone(),
            events: api.stations.subscribe(),
            api,
            query,
            author,
            states_every,
            next_sim: Instant::now(),
            next_fleet: Instant::now(),
            sent_tick: None,
            sent_cpa: None,
            sent_sim: None,
            pending: VecDeque::new(),
            closed: false,
        }
    }

    /// The next event to send; `None` ends the stream (the server is shutting down).
    async fn next(&mut self) -> Option<Event> {
        loop {
            if let Some(e) = self.pending.pop_front() {
                return Some(e);
            }
            if self.closed {
                return None;
            }
            tokio::select! {
                _ = self.states_every.tick() => self.sample().await,
                received = self.events.recv() => match received {
                    Ok(e) => self.event(&e),
                    Err(broadcast::error::RecvError::Lagged(n)) => self.pending.push_back(
                        Event::default().event("lagged").data(format!("{{\"skipped_events\":{n}}}")),
                    ),
                    // The hub is gone: the server is stopping.
                    Err(broadcast::error::RecvError::Closed) => self.closed = true,
                },
            }
        }
    }

    /// What is due at a sampling instant: the clock (if it changed), the fleet summary
    /// (at most once a second), the states (if a tick ran since the last ones).
    async fn sample(&mut self) {
        let now = Instant::now();
        if now >= self.next_sim {
            self.next_sim = now + SIM_PERIOD;
            match self.ask_sim().await {
                Ok(status) if self.sim_changed(&status) => {
                    self.sent_sim = Some(status);
                    if let Ok(json) = serde_json::to_string(&status) {
                        self.pending
                            .push_back(Event::default().event("sim").data(json));
                    }
                }
                Ok(_) => {}
                Err(e) if e.body.error.code == "shutting_down" => self.closed = true,
                // Busy: the next sample asks again.
                Err(_) => {}
            }
        }
        let frame = self.latest.borrow().clone();
        if self.query.summary && now >= self.next_fleet {
            self.next_fleet = now + FLEET_PERIOD;
            let json = self.api.stations.fleet_json(&frame);
            self.pending
                .push_back(Event::default().event("fleet").data(&*json));
        }
        if self.query.sends_states() && self.sent_tick != Some(frame.tick) {
            self.sent_tick = Some(frame.tick);
            let states: Vec<_> = frame
                .states
                .iter()
                .filter(|s| self.query.wants(&s.id))
                .collect();
            if let Ok(json) = serde_json::to_string(&states) {
                self.pending
                    .push_back(Event::default().event("state").data(json));
            }
        }
        if self.query.sends_states() && self.sent_cpa != Some(frame.cpa.tick) {
            self.sent_cpa = Some(frame.cpa.tick);
            // The wanted ships' entries, written straight from the compact table.
            let query = &self.query;
            let wanted = |_: usize, id: &str| query.wants(id);
            let view = frame.cpa.table(&wanted);
            if !view.is_empty() {
                let body = serde_json::to_string(&view).expect("a CPA table serialises");
                self.pending
                    .push_back(Event::default().event("cpa").data(body));
            }
        }
        if frame.last {
            self.closed = true;
        }
    }

    /// Whether `status` differs from the last one sent in what the instructor sets (the
    /// clock's own advance is in every state).
    fn sim_changed(&self, status: &SimStatus) -> bool {
        self.sent_sim.is_none_or(|old| {
            old.paused != status.paused
                || old.time_scale != status.time_scale
                || old.tick_hz != status.tick_hz
                || old.steps_per_tick != status.steps_per_tick
        })
    }

    async fn ask_sim(&self) -> Result<SimStatus, ApiError> {
        let (reply, answer) = oneshot::channel();
        submit(
            &self.api.requests,
            Request::Sim {
                update: None,
                author: self.author.clone(),
                reply,
            },
        )?;
        match tokio::time::timeout(Duration::from_secs(2), answer).await {
            Ok(Ok(status)) => status,
            Ok(Err(_)) => Err(ApiError::new(503, "shutting_down", "stopped", None)),
            Err(_) => Err(ApiError::new(503, "sim_unresponsive", "no answer", None)),
        }
    }

    /// A ship's event for a ship the client watches, or any session event.
    fn event(&mut self, e: &StreamEvent) {
        let wanted = match e {
            StreamEvent::Ship(ship) => self.query.wants(&ship.id),
            StreamEvent::Session(_) => true,
        };
        if wanted {
            if let Ok(json) = serde_json::to_string(e) {
                self.pending
                    .push_back(Event::default().event("event").data(json));
            }
        }
    }
}
