//! The publishing task: turns each tick frame into Zenoh traffic.
//!
//! Per frame it publishes the events, undeclares removed ships' presence, publishes every
//! state (on its ship's own state key, or batched on the fleet key: see [`state_keys`]),
//! and declares the presence tokens of ships seen for the first time. The per-tick path
//! serialises into reused buffers and allocates only the payloads Zenoh takes ownership
//! of.
//!
//! The liveliness tokens need one declaration per ship, whose cost in zenoh 1.10 grows with
//! the keys already declared, so a frame spends at most [`DECLARE_BUDGET`] on them and
//! leaves the rest for the next frames: a large fleet's states flow from its first tick
//! while its presence comes online.
//!
//! [`state_keys`]: super::state_keys

use std::collections::{HashMap, HashSet};
use std::sync::Arc;
use std::time::{Duration, Instant};

use tokio::sync::{mpsc, oneshot};
use zenoh::bytes::Encoding;
use zenoh::key_expr::KeyExpr;
use zenoh::qos::CongestionControl;
use zenoh::Session;

use super::fleet::FleetSample;
use super::keys::Keys;
use super::presence::Presence;
use super::state_keys::{Route, StateKeys};
use crate::sim::frame::TickFrame;

/// Time a frame may spend declaring the presence of ships seen for the first time.
pub const DECLARE_BUDGET: Duration = Duration::from_millis(40);

pub struct Publishing {
    session: Session,
    keys: Keys,
    process: String,
    declare_budget: Duration,
    state_keys: StateKeys,
    /// The declared presence of every ship that has it.
    ships: HashMap<String, Presence>,
    /// Ships whose tokens failed: not retried every tick (the failure is logged once);
    /// their states are still published.
    undeclarable: HashSet<String>,
    buf: Vec<u8>,
    fleet: FleetSample,
    /// More frames were queued when this one was taken: declare presence sparingly.
    behind: bool,
    /// The declared `{prefix}/ships/{id}/cpa` keys: a put on an undeclared key is matched
    /// against the whole routing tree, every ship's tokens included (at 20 000 ships,
    /// the 1 000 CPA puts a second took most of a core).
    cpa_keys: HashMap<String, KeyExpr<'static>>,
}

impl Publishing {
    /// `per_ship_state_keys`: how many ships get a state key of their own (the rest go on
    /// the fleet key).
    pub fn new(
        session: Session,
        keys: Keys,
        process: &str,
        declare_budget: Duration,
        per_ship_state_keys: usize,
    ) -> Self {
        Publishing {
            session,
            state_keys: StateKeys::new(keys.clone(), per_ship_state_keys),
            keys,
            process: process.to_owned(),
            declare_budget,
            ships: HashMap::new(),
            undeclarable: HashSet::new(),
            buf: Vec::with_capacity(1024),
            fleet: FleetSample::default(),
            behind: false,
            cpa_keys: HashMap::new(),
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
                    Some(frame) => {
                        // Frames already waiting: the states come first, and presence
                        // gets one ship this frame (it still comes online).
                        self.behind = !frames.is_empty();
                        let start = std::time::Instant::now();
                        let serialised = frame.encode_states();
                        self.publish(&frame).await;
                        let spent = start.elapsed().saturating_sub(serialised);
                        crate::stages::add(crate::stages::Stage::Zenoh, spent);
                    }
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
        for (id, presence) in self.ships.drain() {
            if let Err(e) = presence.undeclare().await {
                tracing::warn!(ship = %id, "cannot undeclare a ship on zenoh: {e}");
            }
        }
    }

    pub async fn publish(&mut self, frame: &TickFrame) {
        // Events first: a removed ship's last events go out before its presence ends.
        for event in &frame.events {
            self.buf.clear();
            serde_json::to_writer(&mut self.buf, event).expect("events serialise");
            let sent = self
                .session
                .put(self.keys.events(&event.id), self.buf.as_slice())
                .congestion_control(CongestionControl::Drop)
                .encoding(Encoding::APPLICATION_JSON)
                .await;
            if let Err(e) = sent {
                tracing::warn!(ship = %event.id, "cannot publish an event: {e}");
            }
        }
        for id in &frame.removed {
            self.undeclarable.remove(id);
            if let Some(presence) = self.ships.remove(id) {
                if let Err(e) = presence.undeclare().await {
                    tracing::warn!(ship = %id, "cannot undeclare a removed ship: {e}");
                }
            }
        }
        self.publish_states(frame).await;
        self.declare_presence(frame).await;
        if frame.cpa_fresh {
            self.publish_cpa(frame).await;
        }
    }

    /// Each ship's CPA/TCPA entries of the second, on `{prefix}/ships/{id}/cpa` (issue 21):
    /// a `client_proto::CpaReply`, the body `GET /api/v1/ships/{id}/cpa` answers. Only the
    /// ships with a state key of their own (the first `per_ship_state_keys`) get one: the
    /// rest of a large fleet would be a put per ship per second with up to
    /// `cpa_max_targets` targets each; their tables are there over HTTP.
    async fn publish_cpa(&mut self, frame: &TickFrame) {
        let table = &frame.cpa;
        let ships: Vec<&str> = table
            .ships()
            .map(|(_, id)| id)
            .filter(|id| self.state_keys.has_own(id))
            .collect();
        for id in ships {
            let key = match self.cpa_keys.get(id) {
                Some(key) => key.clone(),
                None => match self.session.declare_keyexpr(self.keys.cpa(id)).await {
                    Ok(key) => {
                        self.cpa_keys.insert(id.to_owned(), key.clone());
                        key
                    }
                    Err(e) => {
                        tracing::warn!(ship = %id, "cannot declare a cpa key: {e}");
                        continue;
                    }
                },
            };
            let body = table.reply(id);
            self.buf.clear();
            serde_json::to_writer(&mut self.buf, &body).expect("cpa serialises");
            let sent = self
                .session
                .put(key, self.buf.as_slice())
                .congestion_control(CongestionControl::Drop)
                .encoding(Encoding::APPLICATION_JSON)
                .await;
            if let Err(e) = sent {
                tracing::warn!(ship = %id, "cannot publish a cpa: {e}");
            }
        }
    }

    /// Every state once: on its ship's own key, or in one of the tick's fleet samples.
    async fn publish_states(&mut self, frame: &TickFrame) {
        for (i, state) in frame.states.iter().enumerate() {
            match self.state_keys.route(&self.session, &state.id).await {
                Route::Own(key) => {
                    put(&self.session, key, frame.state_json(i), &state.id).await;
                }
                Route::Fleet => {
                    self.fleet
                        .push(frame.tick, frame.sim_time_s, frame.state_json(i));
                    if self.fleet.is_full() {
                        self.put_fleet().await;
                    }
                }
            }
        }
        self.put_fleet().await;
    }

    /// Sends the open fleet sample, if any.
    async fn put_fleet(&mut self) {
        let key = match self.state_keys.fleet(&self.session).await {
            Ok(key) => key,
            Err(e) => {
                tracing::error!("cannot make the fleet state key: {e}");
                let _ = self.fleet.finish();
                return;
            }
        };
        if let Some(payload) = self.fleet.finish() {
            put(&self.session, key, payload, "fleet").await;
        }
    }

    /// Declares the tokens of ships that have none yet, for at most the budget (and at
    /// least one ship, so that even a slow fleet comes online); only that one when frames
    /// are waiting, so that declaring never costs states (at 20 000 ships the budget,
    /// spent every frame, was 40 % of a core and the publisher refused half the frames).
    async fn declare_presence(&mut self, frame: &TickFrame) {
        let declare_until = Instant::now() + self.declare_budget;
        let mut declared = 0;
        let mut waiting = 0;
        for state in &frame.states {
            if self.ships.contains_key(&state.id) || self.undeclarable.contains(&state.id) {
                continue;
            }
            if declared > 0 && (self.behind || Instant::now() >= declare_until) {
                waiting += 1;
                continue;
            }
            declared += 1;
            match Presence::declare(&self.session, &self.keys, &state.id, &self.process).await {
                Ok(presence) => {
                    tracing::debug!(ship = %state.id, "declared on zenoh");
                    self.ships.insert(state.id.clone(), presence);
                }
                Err(e) => {
                    tracing::error!(ship = %state.id, "cannot declare the ship on zenoh: {e}");
                    self.undeclarable.insert(state.id.clone());
                }
            }
        }
        if waiting > 0 {
            tracing::debug!(waiting, "ships left to declare on zenoh at the next frame");
        }
    }

    #[cfg(test)]
    fn present(&self) -> usize {
        self.ships.len()
    }
}

/// A state sample out. Drop, not Block: a slow subscriber must never stall the publishing
/// task (the tick loop's offers are refused instead once its queue is full).
async fn put(session: &Session, key: KeyExpr<'static>, payload: &[u8], what: &str) {
    let sent = session
        .put(key, payload)
        .congestion_control(CongestionControl::Drop)
        .encoding(Encoding::APPLICATION_JSON)
        .await;
    if let Err(e) = sent {
        tracing::warn!(%what, "cannot publish a state: {e}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::zenoh_io::{zenoh_config, ZenohSettings};

    fn frame(tick: u64, ids: &[&str]) -> TickFrame {
        let state = client_proto::ShipState {
            tick,
            seq: tick,
            ..client_proto::ShipState::at_rest("", "m")
        };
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
        let mut publishing = Publishing::new(
            session.clone(),
            Keys::new("wheelhouse").unwrap(),
            "p1",
            Duration::ZERO,
            1000,
        );
        let ids = ["a", "b", "c"];
        for tick in 0..3 {
            publishing.publish(&frame(tick, &ids)).await;
            assert_eq!(publishing.present(), tick as usize + 1);
            assert_eq!(alive(&session).await, tick as usize + 1);
        }
        publishing.publish(&frame(3, &ids)).await;
        assert_eq!(publishing.present(), 3);
        let mut removal = frame(4, &["a", "c"]);
        removal.removed.push("b".into());
        publishing.publish(&removal).await;
        assert_eq!(publishing.present(), 2);
        assert_eq!(alive(&session).await, 2);
        session.close().await.unwrap();
    }
}
