//! The publishing task: turns each tick frame into Zenoh traffic.
//!
//! Per frame it publishes the events, undeclares removed ships, declares ships seen for the
//! first time and publishes every state through the ship's own publisher. The per-tick path
//! serialises into one reused buffer and allocates only the payload Zenoh takes ownership of.

use std::collections::{HashMap, HashSet};
use std::sync::atomic::Ordering;
use std::sync::Arc;

use tokio::sync::{mpsc, oneshot};
use zenoh::bytes::Encoding;
use zenoh::qos::CongestionControl;

use super::ship::{Shared, ShipEndpoints};
use crate::sim::messages::TickFrame;

pub struct Publishing {
    shared: Shared,
    ships: HashMap<String, ShipEndpoints>,
    /// Ships whose declarations failed: not retried every tick (the failure is logged once).
    undeclarable: HashSet<String>,
    buf: Vec<u8>,
}

impl Publishing {
    pub fn new(shared: Shared) -> Self {
        Publishing {
            shared,
            ships: HashMap::new(),
            undeclarable: HashSet::new(),
            buf: Vec::with_capacity(1024),
        }
    }

    /// Publishes frames until `shutdown` fires or the sink is dropped, then undeclares
    /// every ship. Frames already queued at shutdown (the loop's last tick) still go out.
    pub async fn run(
        mut self,
        mut frames: mpsc::Receiver<Arc<TickFrame>>,
        mut shutdown: oneshot::Receiver<()>,
    ) {
        loop {
            tokio::select! {
                frame = frames.recv() => match frame {
                    Some(frame) => self.publish(&frame).await,
                    None => break,
                },
                _ = &mut shutdown => {
                    while let Ok(frame) = frames.try_recv() {
                        self.publish(&frame).await;
                    }
                    break;
                }
            }
        }
        for (id, ship) in self.ships.drain() {
            if let Err(e) = ship.undeclare().await {
                tracing::warn!(ship = %id, "cannot undeclare a ship on zenoh: {e}");
            }
        }
    }

    async fn publish(&mut self, frame: &TickFrame) {
        // Events first: a removed ship's last events go out before its publishers close.
        for event in &frame.events {
            self.buf.clear();
            serde_json::to_writer(&mut self.buf, event).expect("events serialise");
            let sent = match self.ships.get(&event.id) {
                Some(ship) => ship.events.put(self.buf.as_slice()).await,
                None => {
                    self.shared
                        .session
                        .put(self.shared.keys.events(&event.id), self.buf.as_slice())
                        .congestion_control(CongestionControl::Drop)
                        .encoding(Encoding::APPLICATION_JSON)
                        .await
                }
            };
            if let Err(e) = sent {
                tracing::warn!(ship = %event.id, "cannot publish an event: {e}");
            }
        }
        for id in &frame.removed {
            self.undeclarable.remove(id);
            if let Some(ship) = self.ships.remove(id) {
                if let Err(e) = ship.undeclare().await {
                    tracing::warn!(ship = %id, "cannot undeclare a removed ship: {e}");
                }
            }
        }
        for (slot, state) in frame.states.iter().enumerate() {
            if !self.ships.contains_key(&state.id) && !self.declare(&state.id, slot).await {
                continue;
            }
            let ship = &self.ships[&state.id];
            ship.slot.store(slot, Ordering::Relaxed);
            self.buf.clear();
            serde_json::to_writer(&mut self.buf, state).expect("states serialise");
            if let Err(e) = ship.state.put(self.buf.as_slice()).await {
                tracing::warn!(ship = %state.id, "cannot publish a state: {e}");
            }
        }
    }

    /// Declares ship `id`; false if it cannot be (already reported).
    async fn declare(&mut self, id: &str, slot: usize) -> bool {
        if self.undeclarable.contains(id) {
            return false;
        }
        match ShipEndpoints::declare(&self.shared, id, slot).await {
            Ok(ship) => {
                tracing::debug!(ship = %id, "declared on zenoh");
                self.ships.insert(id.to_owned(), ship);
                true
            }
            Err(e) => {
                tracing::error!(ship = %id, "cannot declare the ship on zenoh: {e}");
                self.undeclarable.insert(id.to_owned());
                false
            }
        }
    }
}
