//! The publishing task: turns each tick frame into Zenoh traffic.
//!
//! Per frame it publishes the events, undeclares removed ships, declares ships seen for the
//! first time and publishes every state through the ship's own publisher. The per-tick path
//! serialises into one reused buffer and allocates only the payload Zenoh takes ownership of.
//!
//! Declaring is the expensive part: in zenoh 1.10 each declaration costs time proportional
//! to the keys already declared (measured: 16 000 publishers took 9 s, 16 000 subscribers
//! 21 s, in a debug build). So a frame spends at most [`DECLARE_BUDGET`] declaring new ships
//! and leaves the rest for the next frames: the ships already declared keep their states
//! flowing at the tick rate while a large fleet comes online.

use std::collections::{HashMap, HashSet};
use std::sync::atomic::Ordering;
use std::sync::Arc;
use std::time::{Duration, Instant};

use tokio::sync::{mpsc, oneshot};
use zenoh::bytes::Encoding;
use zenoh::qos::CongestionControl;

use super::ship::{Shared, ShipEndpoints};
use crate::sim::messages::TickFrame;

/// Time a frame may spend declaring ships seen for the first time.
pub const DECLARE_BUDGET: Duration = Duration::from_millis(40);

pub struct Publishing {
    shared: Shared,
    declare_budget: Duration,
    ships: HashMap<String, ShipEndpoints>,
    /// Ships whose declarations failed: not retried every tick (the failure is logged once).
    undeclarable: HashSet<String>,
    buf: Vec<u8>,
}

impl Publishing {
    pub fn new(shared: Shared, declare_budget: Duration) -> Self {
        Publishing {
            shared,
            declare_budget,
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

    pub async fn publish(&mut self, frame: &TickFrame) {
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
        let declare_until = Instant::now() + self.declare_budget;
        let mut declared = 0;
        let mut waiting = 0;
        for (slot, state) in frame.states.iter().enumerate() {
            if !self.ships.contains_key(&state.id) {
                // At least one declaration per frame, so even a slow fleet comes online.
                if declared > 0 && Instant::now() >= declare_until {
                    waiting += 1;
                    continue;
                }
                declared += 1;
                if !self.declare(&state.id, slot).await {
                    continue;
                }
            }
            let ship = &self.ships[&state.id];
            ship.slot.store(slot, Ordering::Relaxed);
            self.buf.clear();
            serde_json::to_writer(&mut self.buf, state).expect("states serialise");
            if let Err(e) = ship.state.put(self.buf.as_slice()).await {
                tracing::warn!(ship = %state.id, "cannot publish a state: {e}");
            }
        }
        if waiting > 0 {
            tracing::debug!(waiting, "ships left to declare on zenoh at the next frame");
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

#[cfg(test)]
mod tests {
    use tokio::sync::watch;

    use super::*;
    use crate::zenoh_io::{zenoh_config, Keys, ZenohSettings};

    fn frame(tick: u64, ids: &[&str]) -> TickFrame {
        let state: client_proto::ShipState = serde_json::from_value(serde_json::json!({
            "id": "", "model": "m", "tick": tick, "seq": tick, "sim_time_s": 0.0,
            "wall_time_unix_ms": 0, "lat_deg": 0.0, "lon_deg": 0.0, "x_m": 0.0, "y_m": 0.0,
            "heading_deg": 0.0, "u_mps": 0.0, "v_mps": 0.0, "r_degps": 0.0, "speed_mps": 0.0,
            "sog_kn": 0.0, "cog_deg": 0.0, "drift_deg": 0.0, "rudder_deg": 0.0,
            "rudder_order_deg": 0.0, "rps": 0.0, "rps_order": 0.0, "status": "ok"
        }))
        .unwrap();
        TickFrame {
            tick,
            states: ids
                .iter()
                .map(|id| client_proto::ShipState {
                    id: (*id).to_owned(),
                    ..state.clone()
                })
                .collect(),
            ..TickFrame::default()
        }
    }

    async fn alive(session: &zenoh::Session) -> usize {
        let replies = session
            .liveliness()
            .get("wheelhouse/ships/*")
            .await
            .unwrap();
        let mut n = 0;
        while replies.recv_async().await.is_ok() {
            n += 1;
        }
        n
    }

    // Zenoh refuses tokio's current-thread scheduler.
    #[tokio::test(flavor = "multi_thread", worker_threads = 1)]
    async fn a_frame_over_its_budget_leaves_ships_for_the_next() {
        // No endpoints at all: a session on its own, nothing leaves the process.
        let settings = ZenohSettings {
            listen: vec![],
            ..ZenohSettings::default()
        };
        let session = zenoh::open(zenoh_config(&settings).unwrap()).await.unwrap();
        let (requests, _queue) = std::sync::mpsc::sync_channel(1);
        let (_latest, latest) = watch::channel(Arc::new(TickFrame::default()));
        let shared = Shared {
            session: session.clone(),
            keys: Keys::new("wheelhouse").unwrap(),
            requests,
            latest,
            runtime: tokio::runtime::Handle::current(),
        };
        let mut publishing = Publishing::new(shared, Duration::ZERO);
        let ids = ["a", "b", "c"];
        for tick in 0..3 {
            publishing.publish(&frame(tick, &ids)).await;
            assert_eq!(publishing.ships.len(), tick as usize + 1);
            assert_eq!(alive(&session).await, tick as usize + 1);
        }
        publishing.publish(&frame(3, &ids)).await;
        assert_eq!(publishing.ships.len(), 3);
        let mut removal = frame(4, &["a", "c"]);
        removal.removed.push("b".into());
        publishing.publish(&removal).await;
        assert_eq!(publishing.ships.len(), 2);
        assert_eq!(alive(&session).await, 2);
        session.close().await.unwrap();
    }
}
