//! The Zenoh transport against a real Zenoh client session, on a free loopback port.
//!
//! A small fake tick loop stands in for the simulation: it answers helm requests (rudder
//! within ±35° accepted, anything else 422) and pushes a frame to the transport's sink
//! every 20 ms. The client is a separate session in client mode, as a trainee's station or
//! an instructor script would be.

use std::collections::{BTreeSet, HashMap};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{sync_channel, Receiver, Sender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;

use client_proto::{
    ErrorBody, HelmAck, HelmOrder, HelmRecord, OrderSource, ShipDirectory, ShipEvent, ShipState,
};
use tokio::sync::watch;
use wheelhouse::access::Access;
use wheelhouse::error::ApiError;
use wheelhouse::limits::RateLimiter;
use wheelhouse::sim::frame::{FrameSink, TickFrame};
use wheelhouse::sim::request::messages::Request;
use wheelhouse::zenoh_io::{self, zenoh_config, ZenohHandle, ZenohSettings};
use wheelhouse_tests::free_port;
use zenoh::sample::SampleKind;
use zenoh::Session;

const TICK: Duration = Duration::from_millis(20);
const PATIENCE: Duration = Duration::from_secs(10);

async fn within<T>(what: &str, future: impl std::future::Future<Output = T>) -> T {
    tokio::time::timeout(PATIENCE, future)
        .await
        .unwrap_or_else(|_| panic!("timed out waiting for {what}"))
}

/// An order as the fake loop saw it.
#[derive(Debug, Clone, PartialEq)]
struct SeenOrder {
    id: String,
    order: HelmOrder,
    source: OrderSource,
    wanted_reply: bool,
}

enum Control {
    Add(String),
    Remove(String),
}

struct FakeLoop {
    control: Sender<Control>,
    orders: Arc<Mutex<Vec<SeenOrder>>>,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<u64>>,
}

impl FakeLoop {
    fn spawn(
        sink: Box<dyn FrameSink>,
        requests: Receiver<Request>,
        latest: watch::Sender<Arc<TickFrame>>,
        ships: &[&str],
    ) -> Self {
        let (control, control_rx) = std::sync::mpsc::channel();
        for id in ships {
            control.send(Control::Add(id.to_string())).unwrap();
        }
        let orders = Arc::new(Mutex::new(Vec::new()));
        let stop = Arc::new(AtomicBool::new(false));
        let (o, s) = (orders.clone(), stop.clone());
        let thread = std::thread::spawn(move || run_loop(sink, requests, latest, control_rx, o, s));
        FakeLoop {
            control,
            orders,
            stop,
            thread: Some(thread),
        }
    }

    /// Runs the last tick (a frame marked `last`) and stops; returns that tick.
    fn stop(&mut self) -> u64 {
        self.stop.store(true, Ordering::Relaxed);
        self.thread.take().unwrap().join().unwrap()
    }

    fn orders(&self) -> Vec<SeenOrder> {
        self.orders.lock().unwrap().clone()
    }

    async fn wait_for_orders(&self, n: usize) -> Vec<SeenOrder> {
        within("orders to reach the loop", async {
            loop {
                let orders = self.orders();
                if orders.len() >= n {
                    return orders;
                }
                tokio::time::sleep(TICK).await;
            }
        })
        .await
    }
}

impl Drop for FakeLoop {
    fn drop(&mut self) {
        if self.thread.is_some() {
            self.stop();
        }
    }
}

fn state(id: &str, tick: u64, seq: u64, rudder_order_deg: f64) -> ShipState {
    ShipState {
        tick,
        seq,
        sim_time_s: tick as f64 * 0.1,
        lat_deg: 35.0,
        lon_deg: 139.7,
        rudder_order_deg,
        ..ShipState::at_rest(id, "kvlcc2")
    }
}

fn judge(
    ships: &HashMap<String, (u64, f64)>,
    id: &str,
    order: &HelmOrder,
    tick: u64,
) -> Result<HelmAck, ApiError> {
    if !ships.contains_key(id) {
        return Err(ApiError::new(
            404,
            "unknown_ship",
            format!("no ship {id}"),
            None,
        ));
    }
    match order.rudder_deg {
        Some(r) if r.abs() > 35.0 => Err(ApiError::new(
            422,
            "out_of_range",
            format!("rudder {r} beyond 35"),
            Some("rudder_deg"),
        )),
        _ => Ok(HelmAck {
            id: id.into(),
            order: (*order).into(),
            applied_tick: tick + 1,
        }),
    }
}

fn run_loop(
    mut sink: Box<dyn FrameSink>,
    requests: Receiver<Request>,
    latest: watch::Sender<Arc<TickFrame>>,
    control: Receiver<Control>,
    orders: Arc<Mutex<Vec<SeenOrder>>>,
    stop: Arc<AtomicBool>,
) -> u64 {
    // id -> (next seq, rudder order); a Vec keeps the frame order stable.
    let mut ships: HashMap<String, (u64, f64)> = HashMap::new();
    let mut order_of_ships: Vec<String> = Vec::new();
    let mut tick = 0;
    loop {
        let last = stop.load(Ordering::Relaxed);
        let mut frame = TickFrame {
            tick,
            sim_time_s: tick as f64 * 0.1,
            last,
            ..TickFrame::default()
        };
        while let Ok(c) = control.try_recv() {
            match c {
                Control::Add(id) => {
                    ships.insert(id.clone(), (0, 0.0));
                    order_of_ships.push(id);
                }
                Control::Remove(id) => {
                    ships.remove(&id);
                    order_of_ships.retain(|s| *s != id);
                    frame.removed.push(id);
                }
            }
        }
        while let Ok(request) = requests.try_recv() {
            let Request::Helm {
                id,
                order,
                source,
                reply,
                ..
            } = request
            else {
                panic!("the zenoh transport only sends helm requests");
            };
            let verdict = judge(&ships, &id, &order, tick);
            orders.lock().unwrap().push(SeenOrder {
                id: id.clone(),
                order,
                source,
                wanted_reply: reply.is_some(),
            });
            if let (Ok(_), Some(ship)) = (&verdict, ships.get_mut(&id)) {
                ship.1 = order.rudder_deg.unwrap_or(ship.1);
            }
            frame.helm.push(HelmRecord {
                id: id.clone(),
                source,
                order,
                telegraph: None,
                accepted: verdict.is_ok(),
                error: verdict.as_ref().err().map(|e| e.body.error.clone()),
                received_tick: tick,
                applied_tick: verdict.as_ref().ok().map(|a| a.applied_tick),
                sim_time_s: frame.sim_time_s,
                wall_time_unix_ms: 0,
            });
            match reply {
                Some(reply) => {
                    let _ = reply.send(verdict);
                }
                None => {
                    if let Err(e) = verdict {
                        frame.events.push(ShipEvent {
                            id,
                            kind: client_proto::ShipEventKind::OrderRejected,
                            message: e.body.error.message.clone(),
                            tick,
                            error: Some(e.body.error),
                            detail: None,
                        });
                    }
                }
            }
        }
        for id in &order_of_ships {
            let ship = ships.get_mut(id).unwrap();
            frame.states.push(state(id, tick, ship.0, ship.1));
            ship.0 += 1;
        }
        let frame = Arc::new(frame);
        latest.send_replace(frame.clone());
        sink.offer(frame);
        if last {
            return tick;
        }
        tick += 1;
        std::thread::sleep(TICK);
    }
}

struct Harness {
    client: Session,
    fake: FakeLoop,
    handle: Option<ZenohHandle>,
}

impl Harness {
    /// The transport with every ship's state key and token of its own, and each ship's
    /// token up.
    async fn start(ships: &[&str]) -> Self {
        let harness = Self::start_with(ships, ZenohSettings::default().per_ship_state_keys).await;
        for id in ships {
            harness.wait_until_alive(id).await;
        }
        harness
    }

    /// The transport with keys and tokens for the first `per_ship_state_keys` ships,
    /// started without waiting for any.
    async fn start_with(ships: &[&str], per_ship_state_keys: usize) -> Self {
        let endpoint = format!("tcp/127.0.0.1:{}", free_port());
        let settings = ZenohSettings {
            listen: vec![endpoint.clone()],
            per_ship_state_keys,
            ..ZenohSettings::default()
        };
        let (requests, requests_rx) = sync_channel(64);
        let (latest, latest_rx) = watch::channel(Arc::new(TickFrame::default()));
        let inputs = zenoh_io::ZenohInputs {
            requests,
            latest: latest_rx,
            access: Arc::new(Access::default()),
            limiter: Arc::new(RateLimiter::unlimited()),
            process_id: "p1".into(),
            cluster: None,
        };
        let (sink, handle) = zenoh_io::start(&settings, inputs).await.unwrap();
        assert_eq!(handle.listen_endpoints(), std::slice::from_ref(&endpoint));
        let fake = FakeLoop::spawn(sink, requests_rx, latest, ships);
        let client_settings = ZenohSettings {
            mode: "client".into(),
            listen: vec![],
            connect: vec![endpoint],
            ..ZenohSettings::default()
        };
        let client = zenoh::open(zenoh_config(&client_settings).unwrap())
            .await
            .unwrap();
        Harness {
            client,
            fake,
            handle: Some(handle),
        }
    }

    /// The lists of ships the processes answer a get on `wheelhouse/directory/*` with.
    async fn lists(&self) -> Vec<ShipDirectory> {
        let replies = self.client.get("wheelhouse/directory/*").await.unwrap();
        let mut lists = Vec::new();
        while let Ok(reply) = replies.recv_async().await {
            let sample = reply.result().expect("a list");
            assert_eq!(sample.key_expr().as_str(), "wheelhouse/directory/p1");
            lists.push(serde_json::from_slice(&sample.payload().to_bytes()).unwrap());
        }
        lists
    }

    /// Waits until the ship's liveliness token is visible: its declarations are in place.
    async fn wait_until_alive(&self, id: &str) {
        let key = format!("wheelhouse/ships/{id}");
        within(&format!("the liveliness token of {id}"), async {
            loop {
                let replies = self.client.liveliness().get(&key).await.unwrap();
                if replies.recv_async().await.is_ok() {
                    return;
                }
                tokio::time::sleep(TICK).await;
            }
        })
        .await
    }

    /// A publisher on the ship's helm key, once the server's helm subscriber matches it.
    async fn helm_publisher(&self, key: &str) -> zenoh::pubsub::Publisher<'static> {
        let publisher = self.client.declare_publisher(key.to_owned()).await.unwrap();
        within("the helm subscriber to match", async {
            while !publisher.matching_status().await.unwrap().matching() {
                tokio::time::sleep(TICK).await;
            }
        })
        .await;
        publisher
    }

    async fn helm_get(&self, id: &str, payload: &str) -> Result<HelmAck, ErrorBody> {
        let replies = self
            .client
            .get(format!("wheelhouse/ships/{id}/helm"))
            .payload(payload)
            .timeout(PATIENCE)
            .await
            .unwrap();
        let reply = within("a helm reply", replies.recv_async())
            .await
            .expect("one reply");
        match reply.result() {
            Ok(sample) => {
                assert_eq!(
                    sample.key_expr().as_str(),
                    format!("wheelhouse/ships/{id}/helm")
                );
                Ok(serde_json::from_slice(&sample.payload().to_bytes()).unwrap())
            }
            Err(e) => Err(serde_json::from_slice(&e.payload().to_bytes()).unwrap()),
        }
    }

    /// Closes the server's transport, keeping the client and the fake loop to watch what
    /// the closing sends.
    async fn close_transport(mut self) -> (Session, FakeLoop) {
        within(
            "the transport to close",
            self.handle.take().unwrap().close(),
        )
        .await
        .unwrap();
        (self.client, self.fake)
    }

    async fn close(mut self) {
        within(
            "the transport to close",
            self.handle.take().unwrap().close(),
        )
        .await
        .unwrap();
        self.client.close().await.unwrap();
    }
}

/// The binary fleet frames carry every ship's state, each field as the JSON key has it.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_binary_fleet_frames_carry_every_state_exactly() {
    // One ship on a key of its own, two on the JSON fleet key: the frames hold all three.
    let h = Harness::start_with(&["alpha", "bravo", "charlie"], 1).await;
    let frames = h
        .client
        .declare_subscriber("wheelhouse/fleet/frame")
        .await
        .unwrap();
    let per_ship = h
        .client
        .declare_subscriber("wheelhouse/ships/alpha/state")
        .await
        .unwrap();
    let frame = within("a fleet frame", frames.recv_async()).await.unwrap();
    assert_eq!(
        frame.encoding(),
        &zenoh::bytes::Encoding::APPLICATION_OCTET_STREAM
    );
    let frame = client_proto::fleet_frame::decode(&frame.payload().to_bytes()).unwrap();
    assert_eq!((frame.part.first, frame.part.total), (0, 3));
    let ids: Vec<&str> = frame.states.iter().map(|s| s.id.as_str()).collect();
    assert_eq!(ids, ["alpha", "bravo", "charlie"]);
    for s in &frame.states {
        assert_eq!(s.tick, frame.part.tick);
        assert_eq!(*s, state(&s.id, s.tick, s.seq, s.rudder_order_deg));
    }
    // The same tick's state of alpha on its JSON key is the frame's, field for field.
    let tick = frame.part.tick;
    within("alpha's state of a later frame's tick", async {
        loop {
            let next = frames.recv_async().await.unwrap();
            let next = client_proto::fleet_frame::decode(&next.payload().to_bytes()).unwrap();
            let json = loop {
                let sample = per_ship.recv_async().await.unwrap();
                let json: ShipState = serde_json::from_slice(&sample.payload().to_bytes()).unwrap();
                if json.tick >= next.part.tick {
                    break json;
                }
            };
            if json.tick == next.part.tick {
                assert_eq!(json, next.states[0]);
                assert!(next.part.tick > tick);
                return;
            }
        }
    })
    .await;
    h.close().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn states_are_published_every_tick_for_every_ship() {
    let h = Harness::start(&["alpha", "bravo"]).await;
    let subscriber = h
        .client
        .declare_subscriber("wheelhouse/ships/*/state")
        .await
        .unwrap();
    let mut seqs: HashMap<String, Vec<u64>> = HashMap::new();
    within("10 states of each ship", async {
        while seqs.len() < 2 || seqs.values().any(|s| s.len() < 10) {
            let sample = subscriber.recv_async().await.unwrap();
            let state: ShipState = serde_json::from_slice(&sample.payload().to_bytes()).unwrap();
            assert_eq!(
                sample.key_expr().as_str(),
                format!("wheelhouse/ships/{}/state", state.id)
            );
            assert_eq!(sample.encoding(), &zenoh::bytes::Encoding::APPLICATION_JSON);
            seqs.entry(state.id).or_default().push(state.seq);
        }
    })
    .await;
    assert_eq!(
        seqs.keys().cloned().collect::<BTreeSet<_>>(),
        BTreeSet::from(["alpha".to_owned(), "bravo".to_owned()])
    );
    for (id, list) in &seqs {
        // Nothing lost or reordered on loopback: each state follows the last.
        assert!(list.windows(2).all(|w| w[1] == w[0] + 1), "{id}: {list:?}");
    }
    h.close().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_helm_put_reaches_the_loop_and_a_rejected_one_is_reported() {
    let h = Harness::start(&["alpha"]).await;
    let events = h
        .client
        .declare_subscriber("wheelhouse/ships/alpha/events")
        .await
        .unwrap();
    let helm = h.helm_publisher("wheelhouse/ships/alpha/helm").await;
    helm.put(r#"{"rudder_deg": 15}"#).await.unwrap();
    let orders = h.fake.wait_for_orders(1).await;
    assert_eq!(
        orders,
        [SeenOrder {
            id: "alpha".into(),
            order: HelmOrder {
                rudder_deg: Some(15.0),
                rps: None
            },
            source: OrderSource::Zenoh,
            wanted_reply: false,
        }]
    );

    // The state reflects the order: it went through the loop.
    let subscriber = h
        .client
        .declare_subscriber("wheelhouse/ships/alpha/state")
        .await
        .unwrap();
    let sample = within("a state", subscriber.recv_async()).await.unwrap();
    let state: ShipState = serde_json::from_slice(&sample.payload().to_bytes()).unwrap();
    assert_eq!(state.rudder_order_deg, 15.0);

    // Not JSON: rejected by the transport, reported as an event, never sent to the loop.
    helm.put("{rudder").await.unwrap();
    let event = next_event(&events).await;
    assert_eq!(event.id, "alpha");
    assert_eq!(event.kind, "order_rejected");
    assert_eq!(event.error.unwrap().code, "malformed_json");

    // Well-formed but unknown field: same decoding rules as HTTP.
    helm.put(r#"{"rudder": 5}"#).await.unwrap();
    let error = next_event(&events).await.error.unwrap();
    assert_eq!(error.code, "invalid_field");
    assert_eq!(error.field.as_deref(), Some("rudder"));

    // Out of range: decoded, sent to the loop, which reports the rejection in a frame.
    helm.put(r#"{"rudder_deg": 40}"#).await.unwrap();
    let error = next_event(&events).await.error.unwrap();
    assert_eq!(error.code, "out_of_range");
    assert_eq!(
        h.fake.orders().len(),
        2,
        "only decodable orders reach the loop"
    );
    h.close().await;
}

async fn next_event(events: &Samples) -> ShipEvent {
    let sample = within("a ship event", events.recv_async()).await.unwrap();
    serde_json::from_slice(&sample.payload().to_bytes()).unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_helm_get_is_acknowledged_or_refused_with_the_http_error_body() {
    let h = Harness::start(&["alpha", "bravo"]).await;
    let ack = h
        .helm_get("alpha", r#"{"rudder_deg": -20, "rps": 2}"#)
        .await
        .unwrap();
    assert_eq!(ack.id, "alpha");
    assert_eq!(ack.order.rudder_deg, Some(-20.0));
    assert_eq!(ack.order.rps, Some(2.0));
    assert!(ack.applied_tick > 0);
    let seen = h.fake.orders();
    assert_eq!(seen.len(), 1);
    assert!(seen[0].wanted_reply);
    assert_eq!(seen[0].source, OrderSource::Zenoh);

    let refused = h
        .helm_get("bravo", r#"{"rudder_deg": 36}"#)
        .await
        .unwrap_err();
    assert_eq!(refused.error.code, "out_of_range");
    assert_eq!(refused.error.field.as_deref(), Some("rudder_deg"));

    let malformed = h.helm_get("bravo", "{rudder").await.unwrap_err();
    assert_eq!(malformed.error.code, "malformed_json");
    let empty = h.helm_get("bravo", "").await.unwrap_err();
    assert_eq!(empty.error.code, "malformed_json");
    assert_eq!(
        h.fake.orders().len(),
        2,
        "undecodable orders never reach the loop"
    );
    h.close().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn orders_on_a_wildcard_key_are_refused() {
    let h = Harness::start(&["alpha", "bravo"]).await;
    let replies = h
        .client
        .get("wheelhouse/ships/*/helm")
        .payload(r#"{"rudder_deg": 35}"#)
        .timeout(PATIENCE)
        .await
        .unwrap();
    let mut refusals = 0;
    while let Ok(reply) = within("helm replies", replies.recv_async()).await {
        let error: ErrorBody =
            serde_json::from_slice(&reply.result().unwrap_err().payload().to_bytes()).unwrap();
        assert_eq!(error.error.code, "wildcard_order");
        refusals += 1;
    }
    assert_eq!(refusals, 1, "the process refuses once, for all its ships");
    assert!(h.fake.orders().is_empty(), "no ship was steered");
    h.close().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_late_joiner_gets_every_latest_state_from_the_queryables() {
    let h = Harness::start(&["alpha", "bravo", "charlie"]).await;
    let replies = h
        .client
        .get("wheelhouse/ships/*/state")
        .timeout(PATIENCE)
        .await
        .unwrap();
    let mut ids = BTreeSet::new();
    while let Ok(reply) = within("state replies", replies.recv_async()).await {
        let sample = reply.result().expect("a state");
        let state: ShipState = serde_json::from_slice(&sample.payload().to_bytes()).unwrap();
        assert_eq!(
            sample.key_expr().as_str(),
            format!("wheelhouse/ships/{}/state", state.id)
        );
        ids.insert(state.id);
    }
    assert_eq!(
        ids,
        BTreeSet::from(["alpha".into(), "bravo".into(), "charlie".into()])
    );
    h.close().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn liveliness_tokens_follow_the_ships() {
    let h = Harness::start(&["alpha", "bravo"]).await;
    let presence = h
        .client
        .liveliness()
        .declare_subscriber("wheelhouse/ships/*")
        .history(true)
        .await
        .unwrap();
    let mut alive = BTreeSet::new();
    while alive.len() < 2 {
        let (kind, id) = next_change(&presence).await;
        assert_eq!(kind, SampleKind::Put);
        alive.insert(id);
    }
    h.fake.control.send(Control::Add("charlie".into())).unwrap();
    assert_eq!(
        next_change(&presence).await,
        (SampleKind::Put, "charlie".to_owned())
    );
    h.fake
        .control
        .send(Control::Remove("bravo".into()))
        .unwrap();
    assert_eq!(
        next_change(&presence).await,
        (SampleKind::Delete, "bravo".to_owned())
    );

    // A removed ship takes its helm with it: a get is told the ship is unknown.
    let error = h
        .helm_get("bravo", r#"{"rudder_deg": 1}"#)
        .await
        .unwrap_err();
    assert_eq!(error.error.code, "unknown_ship");

    // Closing the transport withdraws every token.
    let handle = h.handle.as_ref().unwrap();
    assert!(!handle.zid().is_empty());
    let (client, fake) = h.close_transport().await;
    let mut gone = BTreeSet::new();
    while gone.len() < 2 {
        let (kind, id) = next_change(&presence).await;
        assert_eq!(kind, SampleKind::Delete);
        gone.insert(id);
    }
    assert_eq!(gone, BTreeSet::from(["alpha".into(), "charlie".into()]));
    drop(fake);
    client.close().await.unwrap();
}

/// Beyond `per_ship_state_keys` a ship has no token of its own, but every ship is in its
/// process's list, which a late joiner gets and a watcher is sent at every change.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_ship_is_in_its_process_s_list_and_the_first_have_tokens() {
    let h = Harness::start_with(&["alpha", "bravo", "charlie"], 2).await;
    let mut lists = h.lists().await;
    within("a list of the three ships", async {
        while lists.first().map(|l| l.ships.len()) != Some(3) {
            tokio::time::sleep(TICK).await;
            lists = h.lists().await;
        }
    })
    .await;
    assert_eq!(lists.len(), 1, "one process, one list: {lists:?}");
    assert_eq!(lists[0].process, "p1");
    assert_eq!(lists[0].ships, ["alpha", "bravo", "charlie"]);
    let first_version = lists[0].version;
    h.wait_until_alive("alpha").await;
    h.wait_until_alive("bravo").await;
    let tokens = h
        .client
        .liveliness()
        .get("wheelhouse/ships/*")
        .await
        .unwrap();
    let mut alive = BTreeSet::new();
    while let Ok(reply) = tokens.recv_async().await {
        let key = reply.result().unwrap().key_expr().as_str().to_owned();
        alive.insert(key.rsplit('/').next().unwrap().to_owned());
    }
    assert_eq!(alive, BTreeSet::from(["alpha".into(), "bravo".into()]));

    let watcher = h
        .client
        .declare_subscriber("wheelhouse/directory/*")
        .await
        .unwrap();
    h.fake
        .control
        .send(Control::Remove("bravo".into()))
        .unwrap();
    let sample = within("the list without bravo", watcher.recv_async())
        .await
        .unwrap();
    let list: ShipDirectory = serde_json::from_slice(&sample.payload().to_bytes()).unwrap();
    assert_eq!(list.ships, ["alpha", "charlie"]);
    assert!(list.version > first_version);
    assert_eq!(h.lists().await, [list]);
    // Closing the transport empties the list.
    let (client, fake) = h.close_transport().await;
    let sample = within("the empty list", watcher.recv_async())
        .await
        .unwrap();
    let list: ShipDirectory = serde_json::from_slice(&sample.payload().to_bytes()).unwrap();
    assert!(list.ships.is_empty());
    drop(fake);
    client.close().await.unwrap();
}

type Samples =
    zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>>;

/// The next liveliness change: its kind and the ship id.
async fn next_change(presence: &Samples) -> (SampleKind, String) {
    let sample = within("a liveliness change", presence.recv_async())
        .await
        .unwrap();
    let id = sample.key_expr().as_str().rsplit('/').next().unwrap();
    (sample.kind(), id.to_owned())
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_last_tick_is_published_before_the_transport_closes() {
    let h = Harness::start(&["alpha"]).await;
    let subscriber = h
        .client
        .declare_subscriber("wheelhouse/ships/alpha/state")
        .await
        .unwrap();
    within("a first state", subscriber.recv_async())
        .await
        .unwrap();
    let Harness {
        client,
        mut fake,
        mut handle,
    } = h;
    let last_tick = fake.stop();
    // Close at once: the last frame may still be queued for the publishing task.
    within("the transport to close", handle.take().unwrap().close())
        .await
        .unwrap();
    within("the last tick's state", async {
        loop {
            let sample = subscriber.recv_async().await.unwrap();
            let state: ShipState = serde_json::from_slice(&sample.payload().to_bytes()).unwrap();
            if state.tick == last_tick {
                return;
            }
            assert!(state.tick < last_tick);
        }
    })
    .await;
    client.close().await.unwrap();
}
