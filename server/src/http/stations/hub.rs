//! What the stations' handlers share: the session's events as they happen, and the fleet
//! summary built at most once a second.
//!
//! The stream samples the latest tick frame (a `watch`) at its own rate, so it would miss
//! the events of the frames in between; the tick loop therefore hands each frame to
//! [`EventSink`], which copies its events, if any, into a bounded `broadcast` channel.
//! Sending never waits: a stream that falls more than [`EVENT_BACKLOG`] events behind
//! skips the oldest and is told how many it missed, and the tick loop is never slowed.

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use client_proto::{FleetEntry, FleetSummary, StreamEvent};
use tokio::sync::broadcast;

use crate::sim::frame::{FrameSink, TickFrame};

/// Events a stream may fall behind before it skips the oldest.
pub const EVENT_BACKLOG: usize = 1024;

/// The fleet summary is rebuilt at most this often, whoever asks.
pub const FLEET_PERIOD: Duration = Duration::from_secs(1);

/// The stations' shared state (cheap to clone).
#[derive(Clone)]
pub struct StationsHub {
    events: broadcast::Sender<Arc<StreamEvent>>,
    fleet: Arc<Mutex<Option<CachedFleet>>>,
}

struct CachedFleet {
    built: Instant,
    tick: u64,
    json: Arc<str>,
}

impl Default for StationsHub {
    fn default() -> Self {
        Self::new()
    }
}

impl StationsHub {
    pub fn new() -> Self {
        let (events, _) = broadcast::channel(EVENT_BACKLOG);
        StationsHub {
            events,
            fleet: Arc::new(Mutex::new(None)),
        }
    }

    /// The sink to hand to the tick loop.
    pub fn sink(&self) -> EventSink {
        EventSink {
            events: self.events.clone(),
        }
    }

    /// A receiver of every event from now on.
    pub fn subscribe(&self) -> broadcast::Receiver<Arc<StreamEvent>> {
        self.events.subscribe()
    }

    /// The fleet summary of `frame` as JSON: the cached one if it is less than
    /// `FLEET_PERIOD` old (or of the same tick), else built from `frame`.
    pub fn fleet_json(&self, frame: &TickFrame) -> Arc<str> {
        let mut cache = self.fleet.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(c) = cache.as_ref() {
            if c.tick == frame.tick || c.built.elapsed() < FLEET_PERIOD {
                return c.json.clone();
            }
        }
        let summary = fleet_summary(frame);
        let json: Arc<str> = serde_json::to_string(&summary)
            .expect("a fleet summary always serializes")
            .into();
        *cache = Some(CachedFleet {
            built: Instant::now(),
            tick: frame.tick,
            json: json.clone(),
        });
        json
    }
}

/// The summary of every ship of `frame`.
pub fn fleet_summary(frame: &TickFrame) -> FleetSummary {
    FleetSummary {
        tick: frame.tick,
        sim_time_s: frame.sim_time_s,
        ships: frame.states.iter().map(FleetEntry::of).collect(),
    }
}

/// The tick loop's side: copies each frame's events into the hub's channel.
pub struct EventSink {
    events: broadcast::Sender<Arc<StreamEvent>>,
}

impl FrameSink for EventSink {
    fn name(&self) -> &str {
        "stations"
    }

    fn offer(&mut self, frame: Arc<TickFrame>) -> bool {
        // No receiver (no stream open) is not a failure: there is nobody to tell.
        for e in &frame.events {
            let _ = self.events.send(Arc::new(StreamEvent::Ship(e.clone())));
        }
        for e in &frame.session_events {
            let _ = self.events.send(Arc::new(StreamEvent::Session(e.clone())));
        }
        true
    }
}
