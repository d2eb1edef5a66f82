//! The publishing task: turns each tick frame into Zenoh traffic.
//!
//! Per frame it publishes the events, publishes every state (on its ship's own state key,
//! or batched on the fleet key: see [`state_keys`]), puts the process's list of ships when
//! it changed (see [`own_list`]), and declares the liveliness tokens of the ships with
//! keys of their own seen for the first time (undeclaring those of removed ships). The
//! per-tick path serialises into reused buffers and allocates only the payloads Zenoh
//! takes ownership of.
//!
//! A liveliness token needs one declaration, whose cost in zenoh 1.10 grows with the keys
//! already declared, so a frame spends at most [`DECLARE_BUDGET`] on them and leaves the
//! rest for the next frames.
//!
//! [`state_keys`]: super::state_keys
//! [`own_list`]: super::own_list

use std::collections::{HashMap, HashSet, VecDeque};
use std::sync::Arc;
use std::time::{Duration, Instant};

use tokio::sync::{mpsc, oneshot};
use zenoh::bytes::Encoding;
use zenoh::key_expr::KeyExpr;
use zenoh::qos::CongestionControl;
use zenoh::Session;

use super::directory::Directory;
use super::fleet::FleetSample;
use super::fleet_frames::FleetFrames;
use super::keys::Keys;
use super::own_list::OwnList;
use super::presence::Presence;
use super::state_keys::{Route, StateKeys};
use crate::sim::frame::{Names, TickFrame};

/// Time a frame may spend declaring the presence of ships seen for the first time.
pub const DECLARE_BUDGET: Duration = Duration::from_millis(40);

pub struct Publishing {
    session: Session,
    keys: Keys,
    declare_budget: Duration,
    state_keys: StateKeys,
    /// This process's list of ships, and the session's directory it goes into first.
    list: OwnList,
    directory: Directory,
    /// The declared token of every ship that has one.
    ships: HashMap<String, Presence>,
    /// Ships with keys of their own whose tokens are still to be declared, in order.
    pending: VecDeque<String>,
    buf: Vec<u8>,
    fleet: FleetSample,
    /// Every state again, binary, while someone subscribes (declared on the first frame).
    frames: Option<FleetFrames>,
    /// More frames were queued when this one was taken: declare presence sparingly.
    behind: bool,
    /// The declared `{prefix}/ships/{id}/cpa` keys: a put on an undeclared key is matched
    /// against the whole routing tree, every ship's tokens included (at 20 000 ships,
    /// the 1 000 CPA puts a second took most of a core).
    cpa_keys: HashMap<String, KeyExpr<'static>>,
    /// Each state's route by index, for the frames of `routed_names`
    /// ([`TickFrame::same_names`]): looked up by id only when the ships change.
    routes: Vec<Route>,
    routed_names: Option<Names>,
    /// The names of the last frame the list was made from.
    listed_names: Option<Names>,
}

impl Publishing {
    /// `per_ship_state_keys`: how many ships get a state key and a liveliness token of
    /// their own (the rest go on the fleet key, and are only in the list).
    pub fn new(
        session: Session,
        keys: Keys,
        list: OwnList,
        directory: Directory,
        declare_budget: Duration,
        per_ship_state_keys: usize,
    ) -> Self {
        Publishing {
            session,
            state_keys: StateKeys::new(keys.clone(), per_ship_state_keys),
            keys,
            list,
            directory,
            declare_budget,
            ships: HashMap::new(),
            pending: VecDeque::new(),
            buf: Vec::with_capacity(1024),
            fleet: FleetSample::default(),
            frames: None,
            behind: false,
            cpa_keys: HashMap::new(),
            routes: Vec::new(),
            routed_names: None,
            listed_names: None,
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
                        let serialised = frame.serialise_spent();
                        let ((), polled) = crate::stages::polled(self.publish(&frame)).await;
                        // The states' JSON it made is the serialise stage's (another
                        // sink's meanwhile is taken out too: a profiling figure).
                        let made = frame.serialise_spent().saturating_sub(serialised);
                        crate::stages::add(
                            crate::stages::Stage::Zenoh,
                            polled.saturating_sub(made),
                        );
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
        self.list.clear();
        self.put_list().await;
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
        self.publish_states(frame).await;
        self.update_list(frame).await;
        self.declare_presence().await;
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

    /// Every state once: on its ship's own key, or in one of the tick's fleet samples
    /// (while someone subscribes to them); and every state again in the binary frames
    /// (likewise).
    async fn publish_states(&mut self, frame: &TickFrame) {
        let fleet_wanted = self.state_keys.fleet_wanted(&self.session).await;
        let same_names = frame.same_names(self.routed_names.take());
        if !same_names {
            self.routes.clear();
        }
        for (i, state) in frame.states.iter().enumerate() {
            let route = match self.routes.get(i) {
                Some(route) if same_names => route.clone(),
                _ => {
                    let route = self.state_keys.route(&self.session, &state.id).await;
                    self.routes.push(route.clone());
                    route
                }
            };
            match route {
                Route::Own(key) => {
                    put(&self.session, key, frame.state_json(i), &state.id).await;
                }
                Route::Fleet if !fleet_wanted => {}
                Route::Fleet => {
                    self.fleet
                        .push(frame.tick, frame.sim_time_s, frame.state_json(i));
                    if self.fleet.is_full() {
                        self.put_fleet().await;
                    }
                }
            }
        }
        self.routed_names = frame.names;
        self.put_fleet().await;
        let frames = match &mut self.frames {
            Some(frames) => frames,
            None => self
                .frames
                .insert(FleetFrames::declare(&self.session, &self.keys).await),
        };
        frames
            .publish(
                frame.tick,
                frame.sim_time_s,
                frame.wall_time_unix_ms,
                &frame.states,
                self.behind,
            )
            .await;
    }

    /// Sends the open fleet sample, if any.
    async fn put_fleet(&mut self) {
        let Some(payload) = self.fleet.finish() else {
            return;
        };
        if let Some(publisher) = self.state_keys.fleet(&self.session).await {
            if let Err(e) = publisher.put(payload).await {
                tracing::warn!("cannot publish a fleet sample: {e}");
            }
        }
    }

    /// Makes the process's list the frame's ships: when that changes it, the directory
    /// takes the new list, the removed ships' tokens are undeclared, the new ships with
    /// keys of their own wait for theirs, and the list is put.
    async fn update_list(&mut self, frame: &TickFrame) {
        // The same ships as the list was last made from: nothing to compare.
        if frame.same_names(self.listed_names) {
            return;
        }
        self.listed_names = frame.names;
        let Some(change) = self.list.update(&frame.states) else {
            return;
        };
        if !change.removed.is_empty() {
            let removed: HashSet<&str> = change.removed.iter().map(String::as_str).collect();
            self.pending.retain(|id| !removed.contains(id.as_str()));
            for id in &change.removed {
                if let Some(presence) = self.ships.remove(id) {
                    if let Err(e) = presence.undeclare().await {
                        tracing::warn!(ship = %id, "cannot undeclare a removed ship: {e}");
                    }
                }
            }
        }
        for id in change.added {
            if self.state_keys.has_own(&id) && !self.ships.contains_key(&id) {
                self.pending.push_back(id);
            }
        }
        self.directory.on_list(self.list.list().clone());
        self.put_list().await;
    }

    /// The list, put with congestion control *block*: it changes seldom, and a watcher
    /// that missed it would hold a wrong directory until the next change.
    async fn put_list(&mut self) {
        let json = self.list.json();
        let sent = self
            .session
            .put(
                self.keys.directory(&self.list.list().process),
                json.as_slice(),
            )
            .congestion_control(CongestionControl::Block)
            .encoding(Encoding::APPLICATION_JSON)
            .await;
        if let Err(e) = sent {
            tracing::warn!("cannot publish the process's list of ships: {e}");
        }
    }

    /// Declares the waiting tokens for at most the budget (and at least one, so that even
    /// a slow fleet comes online); only one when frames are waiting, so that declaring
    /// never costs states.
    async fn declare_presence(&mut self) {
        let declare_until = Instant::now() + self.declare_budget;
        let mut declared = 0;
        while let Some(id) = self.pending.front() {
            if declared > 0 && (self.behind || Instant::now() >= declare_until) {
                tracing::debug!(
                    waiting = self.pending.len(),
                    "ship tokens left to declare on zenoh at the next frame"
                );
                break;
            }
            let id = id.clone();
            self.pending.pop_front();
            declared += 1;
            match Presence::declare(&self.session, &self.keys, &id).await {
                Ok(presence) => {
                    tracing::debug!(ship = %id, "declared on zenoh");
                    self.ships.insert(id, presence);
                }
                Err(e) => {
                    // Not retried (the failure is logged once); the ship's states are
                    // still published and it is in the list.
                    tracing::error!(ship = %id, "cannot declare the ship on zenoh: {e}");
                }
            }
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
            OwnList::new("p1"),
            Directory::new("p1"),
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

    /// The next list put on `wheelhouse/directory/*`.
    async fn next_list(
        lists: &zenoh::pubsub::Subscriber<
            zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>,
        >,
    ) -> client_proto::ShipDirectory {
        let sample = tokio::time::timeout(Duration::from_secs(10), lists.recv_async())
            .await
            .expect("a list within 10 s")
            .unwrap();
        assert_eq!(sample.key_expr().as_str(), "wheelhouse/directory/p1");
        serde_json::from_slice(&sample.payload().to_bytes()).unwrap()
    }

    #[tokio::test(flavor = "multi_thread", worker_threads = 1)]
    async fn every_ship_is_in_the_list_and_only_those_with_keys_have_tokens() {
        let settings = ZenohSettings {
            listen: vec![],
            ..ZenohSettings::default()
        };
        let session = zenoh::open(zenoh_config(&settings).unwrap()).await.unwrap();
        let lists = session
            .declare_subscriber("wheelhouse/directory/*")
            .await
            .unwrap();
        let directory = Directory::new("p1");
        let mut publishing = Publishing::new(
            session.clone(),
            Keys::new("wheelhouse").unwrap(),
            OwnList::new("p1"),
            directory.clone(),
            DECLARE_BUDGET,
            2,
        );
        publishing.publish(&frame(0, &["a", "b", "c"])).await;
        let first = next_list(&lists).await;
        assert_eq!(first.process, "p1");
        assert_eq!(first.ships, ["a", "b", "c"]);
        assert_eq!(publishing.present(), 2);
        assert_eq!(alive(&session).await, 2);
        assert_eq!(directory.owners_of("c"), ["p1"]);
        // The same ships: no new list.
        publishing.publish(&frame(1, &["a", "b", "c"])).await;
        // A ship removed, and one added beyond the keys' limit.
        publishing.publish(&frame(2, &["a", "c", "d"])).await;
        let second = next_list(&lists).await;
        assert_eq!(second.version, first.version + 1, "no list between");
        assert_eq!(second.ships, ["a", "c", "d"]);
        assert_eq!(publishing.present(), 1, "b's token went with it");
        assert_eq!(alive(&session).await, 1);
        assert!(directory.owners_of("b").is_empty());
        assert_eq!(directory.owners_of("d"), ["p1"]);
        session.close().await.unwrap();
    }

    /// The routes kept by index follow the frame's names: with the same names the kept
    /// route is the ship's, and with new names (here the same ships in another order) they
    /// are looked up again, so each state goes on its own ship's key.
    #[tokio::test(flavor = "multi_thread", worker_threads = 1)]
    async fn routes_kept_by_index_follow_the_names() {
        let settings = ZenohSettings {
            listen: vec![],
            ..ZenohSettings::default()
        };
        let session = zenoh::open(zenoh_config(&settings).unwrap()).await.unwrap();
        let states = session
            .declare_subscriber("wheelhouse/ships/*/state")
            .await
            .unwrap();
        // One ship with a key of its own: the first seen, "a".
        let mut publishing = Publishing::new(
            session.clone(),
            Keys::new("wheelhouse").unwrap(),
            OwnList::new("p1"),
            Directory::new("p1"),
            DECLARE_BUDGET,
            1,
        );
        let named = |tick: u64, ids: &[&str], generation: u64| TickFrame {
            names: Some(Names {
                roster: 1,
                generation,
            }),
            ..frame(tick, ids)
        };
        for (tick, ids, generation) in [
            (0, &["a", "b"][..], 5),
            (1, &["a", "b"][..], 5),
            (2, &["b", "a"][..], 6),
            (3, &["b", "a"][..], 6),
        ] {
            publishing.publish(&named(tick, ids, generation)).await;
            let sample = tokio::time::timeout(Duration::from_secs(10), states.recv_async())
                .await
                .expect("a state within 10 s")
                .unwrap();
            assert_eq!(sample.key_expr().as_str(), "wheelhouse/ships/a/state");
            let state: client_proto::ShipState =
                serde_json::from_slice(&sample.payload().to_bytes()).unwrap();
            assert_eq!((state.id.as_str(), state.tick), ("a", tick), "tick {tick}");
        }
        // "b" is on the fleet key only: nothing else came on a state key.
        assert!(states.try_recv().unwrap().is_none());
        session.close().await.unwrap();
    }
}
