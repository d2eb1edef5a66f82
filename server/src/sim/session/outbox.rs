//! What a tick reports besides the ships' states: the orders received (accepted or not),
//! the ships' events, the ships removed and the session's events. Everything the
//! session does between two frames is put here, and [`Outbox::drain`] hands it to the
//! next `TickFrame` in the order it happened.

use client_proto::{HelmRecord, SessionEvent, SessionEventKind, ShipEvent, ShipEventKind};

use crate::wall_time::unix_ms_now;

/// When something the session does takes effect: the tick whose frame shows it, and that
/// tick's sim time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct At {
    pub tick: u64,
    pub sim_time_s: f64,
}

/// Where the session is between two ticks (when a request arrives, a clock changes).
#[derive(Debug, Clone, Copy)]
pub(super) struct Ticks {
    /// The last tick completed (during which the change is received).
    pub current: u64,
    /// The tick whose frame will show the change.
    pub next: u64,
    /// Whether a frame is out yet.
    pub started: bool,
}

/// The records waiting for the next frame.
#[derive(Debug, Default)]
pub(super) struct Outbox {
    helm: Vec<HelmRecord>,
    events: Vec<ShipEvent>,
    removed: Vec<String>,
    session_events: Vec<SessionEvent>,
}

/// One frame's worth of records, taken out of the outbox.
pub(super) struct Drained {
    pub helm: Vec<HelmRecord>,
    pub events: Vec<ShipEvent>,
    pub removed: Vec<String>,
    pub session_events: Vec<SessionEvent>,
}

impl Outbox {
    /// An order as received, accepted or rejected: every one is recorded.
    pub fn helm(&mut self, record: HelmRecord) {
        self.helm.push(record);
    }

    /// An order as received (`record`), and for a rejection nobody waits to hear of
    /// (`acknowledged` false) an `order_rejected` event of tick `tick` too.
    pub fn order(&mut self, record: HelmRecord, tick: u64, acknowledged: bool) {
        if let (Some(error), false) = (&record.error, acknowledged) {
            self.events.push(ShipEvent {
                id: record.id.clone(),
                kind: ShipEventKind::OrderRejected,
                message: error.message.clone(),
                tick,
                error: Some(error.clone()),
                detail: None,
            });
        }
        self.helm.push(record);
    }

    pub fn ship_event(&mut self, event: ShipEvent) {
        self.events.push(event);
    }

    /// A ship that left the session after a frame had shown it.
    pub fn removed(&mut self, id: String) {
        self.removed.push(id);
    }

    pub fn session_event(&mut self, event: SessionEvent) {
        self.session_events.push(event);
    }

    /// A session event of `kind` by `author`, taking effect `at`.
    pub fn event(
        &mut self,
        at: At,
        author: &str,
        kind: SessionEventKind,
        detail: serde_json::Value,
    ) {
        self.session_event(SessionEvent {
            tick: at.tick,
            sim_time_s: at.sim_time_s,
            wall_time_unix_ms: unix_ms_now(),
            author: author.to_owned(),
            kind,
            detail,
        });
    }

    /// Everything since the last frame, for the next one.
    pub fn drain(&mut self) -> Drained {
        Drained {
            helm: std::mem::take(&mut self.helm),
            events: std::mem::take(&mut self.events),
            removed: std::mem::take(&mut self.removed),
            session_events: std::mem::take(&mut self.session_events),
        }
    }
}
