//! The typed requests transports send the tick loop.
//!
//! Transports (HTTP, Zenoh) never touch the physics: they turn what clients send into a
//! [`Request`] for the tick loop and get the answer back on a oneshot channel. What the
//! loop hands back after every tick is a [`TickFrame`](crate::sim::frame::TickFrame).

use client_proto::{
    CreateShip, HelmAck, HelmOrder, ManoeuvreSpec, ManoeuvreStatus, OrderSource, PlaceShip,
    ShipState, SimStatus, SimUpdate,
};
use tokio::sync::oneshot;

use super::validate::AutopilotHeading;
use crate::error::ApiError;

pub type Reply<T> = oneshot::Sender<Result<T, ApiError>>;

/// What a transport asks of the tick loop.
#[derive(Debug)]
pub enum Request {
    /// The instructor's chart (parsed and indexed by the transport, off the loop), in
    /// force from the next tick; the reply is that tick.
    SetChart {
        chart: std::sync::Arc<crate::chart::Chart>,
        author: String,
        reply: Reply<u64>,
    },
    /// `author`: the principal's name, recorded in the session event.
    CreateShip {
        req: CreateShip,
        author: String,
        reply: Reply<ShipState>,
    },
    RemoveShip {
        id: String,
        author: String,
        reply: Reply<()>,
    },
    /// A helm order. `reply` is `None` for fire-and-forget puts (Zenoh `put`): a rejection
    /// is then reported as a `ShipEvent` instead.
    Helm {
        id: String,
        order: HelmOrder,
        /// A telegraph position ordered instead of `order.rps` (the session resolves it).
        telegraph: Option<client_proto::Telegraph>,
        source: OrderSource,
        reply: Option<Reply<HelmAck>>,
    },
    /// The instructor's new wind, gusts and current, applied at the next tick; the reply
    /// is that tick.
    SetEnvironment {
        /// As the transport decoded it; the session converts it (`sim::wire`).
        environment: client_proto::Environment,
        source: OrderSource,
        author: String,
        reply: Option<Reply<u64>>,
    },
    /// The session clock: `update` `None` reads it; otherwise pause, resume, time scale or
    /// tick rate, in force from the next tick, answered with the new clock.
    Sim {
        update: Option<SimUpdate>,
        author: String,
        reply: Reply<SimStatus>,
    },
    /// A clock change another process of the session announced, for tick `at_tick`.
    ScheduledClockChange {
        change: client_proto::ScheduledClockChange,
    },
    /// The instructor places, turns or re-speeds a ship at the next tick; the reply is
    /// that tick.
    PlaceShip {
        id: String,
        place: PlaceShip,
        author: String,
        reply: Reply<u64>,
    },
    /// Engages the heading-hold autopilot on `heading` (with a revolutions order if
    /// `rps` is set) at the next tick.
    Autopilot {
        id: String,
        /// Checked in [0, 360) where the request was made.
        heading: AutopilotHeading,
        rps: Option<f64>,
        telegraph: Option<client_proto::Telegraph>,
        source: OrderSource,
        reply: Option<Reply<HelmAck>>,
    },
    /// Starts a scripted manoeuvre on a ship at the next tick.
    StartManoeuvre {
        id: String,
        spec: ManoeuvreSpec,
        author: String,
        reply: Reply<ManoeuvreStatus>,
    },
    /// A manoeuvre's progress (`cancel`: cancels it first, if it is still running).
    Manoeuvre {
        id: String,
        mid: String,
        cancel: Option<String>,
        reply: Reply<ManoeuvreStatus>,
    },
}

/// The bounded queue into the tick loop. Bounded so a flood of orders is refused with a
/// clear error instead of growing memory without limit.
pub type Requests = std::sync::mpsc::SyncSender<Request>;

/// Queues `req` for the tick loop without waiting: a full queue is 503 `server_busy`, a
/// loop that has stopped is 503 `shutting_down`.
pub fn submit(requests: &Requests, req: Request) -> Result<(), ApiError> {
    use std::sync::mpsc::TrySendError;
    requests.try_send(req).map_err(|e| match e {
        TrySendError::Full(_) => ApiError::new(
            503,
            "server_busy",
            "the simulation's request queue is full; retry shortly",
            None,
        ),
        TrySendError::Disconnected(_) => ApiError::new(
            503,
            "shutting_down",
            "the simulation is shutting down",
            None,
        ),
    })
}
