//! `wheelhouse bench subscriber` (hidden): the server bench's Zenoh subscriber, in a
//! process of its own so that receiving does not share the server's CPU accounting.
//!
//! It connects as a Zenoh client to the given endpoint, subscribes to every ship's state
//! (the per-ship keys `{prefix}/ships/*/state`, one state a sample, and the fleet key
//! `{prefix}/fleet/state`, many) and prints one JSON line every `--report-ms`:
//! `{"t_s", "received", "distinct", "fleet_samples", "bad_samples", "alive"}` (time since
//! it subscribed, states received, distinct ships seen, fleet samples, samples that were
//! not the JSON expected, ships listed as present by the processes' lists on
//! `{prefix}/directory/*`). With the binary frames the line also has `"ticks"`, the states
//! received of each tick settled since the last line (`[[tick, states], ...]`; a tick is
//! settled once a frame of a tick [`SETTLE_TICKS`] later has come), and `"settled_through"`,
//! the last tick settled. A fleet sample is parsed to count its states, as any client would
//! have to; counting ships costs a set insertion per state, so it stops once `--expect`
//! ships have been seen. It exits when its standard input closes, so it never outlives the
//! bench that spawned it.

use std::collections::{BTreeMap, HashMap, HashSet};
use std::io::{Read, Write};
use std::sync::atomic::{AtomicBool, AtomicI64, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use anyhow::Context;
use client_proto::ShipDirectory;
use serde::de::IgnoredAny;
use serde::Deserialize;

use crate::zenoh_io::{zenoh_config, Keys, ZenohSettings};

#[derive(Debug, Clone, clap::Args)]
pub struct SubscriberArgs {
    /// The server's Zenoh endpoint, e.g. tcp/127.0.0.1:7447.
    #[arg(long, value_name = "ENDPOINT")]
    pub connect: String,
    /// The server's key prefix.
    #[arg(long, default_value = "wheelhouse")]
    pub prefix: String,
    /// Ships to expect (distinct ids are counted up to this many).
    #[arg(long, value_name = "N")]
    pub expect: u64,
    #[arg(long, value_name = "MS", default_value_t = 100)]
    pub report_ms: u64,
    /// `binary`: every state from the binary fleet frames on `{prefix}/fleet/frame`;
    /// `json`: from the JSON keys, per ship and batched.
    #[arg(long, value_name = "ENCODING", default_value = "binary", value_parser = ["binary", "json"])]
    pub encoding: String,
}

#[derive(Default)]
struct Counts {
    received: AtomicU64,
    distinct: AtomicU64,
    fleet_samples: AtomicU64,
    bad_samples: AtomicU64,
    alive: AtomicI64,
    all_seen: AtomicBool,
    ids: Mutex<HashSet<String>>,
    /// Each process's latest list: its version and how many ships it lists.
    lists: Mutex<HashMap<String, (u64, usize)>>,
    /// States received of each tick not yet settled, and the latest tick seen.
    ticks: Mutex<BTreeMap<u64, u64>>,
    latest_tick: AtomicU64,
}

/// A tick's frames are all in once a frame this many ticks later has come (they are spread
/// over less than one tick's interval).
pub const SETTLE_TICKS: u64 = 2;

impl Counts {
    fn saw(&self, id: &str, expect: u64) {
        if let Ok(mut ids) = self.ids.lock() {
            if !ids.contains(id) {
                ids.insert(id.to_owned());
                let n = ids.len() as u64;
                self.distinct.store(n, Ordering::Relaxed);
                if n >= expect {
                    self.all_seen.store(true, Ordering::Relaxed);
                }
            }
        }
    }

    /// A fleet sample: its states counted, their ids read while ships are still unseen.
    fn fleet(&self, payload: &[u8], expect: u64) {
        self.fleet_samples.fetch_add(1, Ordering::Relaxed);
        if self.all_seen.load(Ordering::Relaxed) {
            match serde_json::from_slice::<FleetSample<IgnoredAny>>(payload) {
                Ok(f) => self.add(f.states.len()),
                Err(_) => self.bad(),
            }
            return;
        }
        match serde_json::from_slice::<FleetSample<IdOnly>>(payload) {
            Ok(f) => {
                self.add(f.states.len());
                for s in &f.states {
                    self.saw(&s.id, expect);
                }
            }
            Err(_) => self.bad(),
        }
    }

    /// A process's list of ships (put, or a get's reply): `alive` is the ships of every
    /// process's latest list.
    fn list(&self, payload: &[u8]) {
        let Ok(list) = serde_json::from_slice::<ShipDirectory>(payload) else {
            return self.bad();
        };
        if let Ok(mut lists) = self.lists.lock() {
            let newer = lists
                .get(&list.process)
                .is_none_or(|(version, _)| *version < list.version);
            if newer {
                lists.insert(list.process, (list.version, list.ships.len()));
                let alive: usize = lists.values().map(|(_, n)| n).sum();
                self.alive.store(alive as i64, Ordering::Relaxed);
            }
        }
    }

    /// A binary fleet frame: decoded whole, as a client would, its states counted.
    fn frame(&self, payload: &[u8], expect: u64) {
        self.fleet_samples.fetch_add(1, Ordering::Relaxed);
        match client_proto::fleet_frame::decode(payload) {
            Ok(frame) => {
                self.add(frame.states.len());
                let tick = frame.part.tick;
                if let Ok(mut ticks) = self.ticks.lock() {
                    *ticks.entry(tick).or_default() += frame.states.len() as u64;
                }
                self.latest_tick.fetch_max(tick, Ordering::Relaxed);
                if !self.all_seen.load(Ordering::Relaxed) {
                    for s in &frame.states {
                        self.saw(&s.id, expect);
                    }
                }
            }
            Err(_) => self.bad(),
        }
    }

    /// The ticks settled since the last call, with their states received, and the last
    /// tick settled (0 before a frame of tick [`SETTLE_TICKS`] or later).
    fn settled(&self) -> (Vec<(u64, u64)>, u64) {
        let latest = self.latest_tick.load(Ordering::Relaxed);
        let Some(through) = latest.checked_sub(SETTLE_TICKS) else {
            return (Vec::new(), 0);
        };
        let mut ticks = self.ticks.lock().unwrap_or_else(|e| e.into_inner());
        let later = ticks.split_off(&(through + 1));
        let done = std::mem::replace(&mut *ticks, later);
        (done.into_iter().collect(), through)
    }

    fn add(&self, states: usize) {
        self.received.fetch_add(states as u64, Ordering::Relaxed);
    }

    fn bad(&self) {
        self.bad_samples.fetch_add(1, Ordering::Relaxed);
    }
}

/// `{"tick","sim_time_s","states":[...]}`: only the states are read.
#[derive(Deserialize)]
struct FleetSample<S> {
    states: Vec<S>,
}

#[derive(Deserialize)]
struct IdOnly {
    id: String,
}

pub fn run(args: SubscriberArgs) -> anyhow::Result<()> {
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .context("cannot start the async runtime")?;
    runtime.block_on(subscribe(args))
}

async fn subscribe(args: SubscriberArgs) -> anyhow::Result<()> {
    let keys = Keys::new(&args.prefix)?;
    let settings = ZenohSettings {
        mode: "client".into(),
        listen: vec![],
        connect: vec![args.connect.clone()],
        ..ZenohSettings::default()
    };
    let session = zenoh::open(zenoh_config(&settings)?)
        .await
        .map_err(anyhow::Error::from_boxed)
        .with_context(|| format!("cannot connect to {}", args.connect))?;
    let counts = Arc::new(Counts::default());
    let expect = args.expect;
    let mut subscribers = Vec::new();
    if args.encoding == "binary" {
        let sink = counts.clone();
        let frames = session
            .declare_subscriber(keys.fleet_frame())
            .callback(move |sample| sink.frame(&sample.payload().to_bytes(), expect))
            .await
            .map_err(anyhow::Error::from_boxed)?;
        subscribers.push(frames);
    } else {
        subscribers.extend(json_subscribers(&session, &keys, &counts, expect).await?);
    }

    // The lists on a session of their own, as the tokens were (`docs/zenoh.md`: a session
    // that also holds every ship's token matches every per-ship sample against them).
    let presence = zenoh::open(zenoh_config(&settings)?)
        .await
        .map_err(anyhow::Error::from_boxed)
        .with_context(|| format!("cannot connect to {}", args.connect))?;
    let sink = counts.clone();
    let _presence = presence
        .declare_subscriber(keys.all_directories())
        .callback(move |sample| sink.list(&sample.payload().to_bytes()))
        .await
        .map_err(anyhow::Error::from_boxed)?;
    let replies = presence
        .get(keys.all_directories())
        .await
        .map_err(anyhow::Error::from_boxed)?;
    while let Ok(reply) = replies.recv_async().await {
        if let Ok(sample) = reply.result() {
            counts.list(&sample.payload().to_bytes());
        }
    }
    let start = Instant::now();
    let closed = Arc::new(AtomicBool::new(false));
    let watcher = closed.clone();
    std::thread::spawn(move || {
        let mut sink = [0u8; 64];
        let mut stdin = std::io::stdin();
        while matches!(stdin.read(&mut sink), Ok(n) if n > 0) {}
        watcher.store(true, Ordering::Relaxed);
    });
    let mut stdout = std::io::stdout();
    let period = Duration::from_millis(args.report_ms.max(1));
    while !closed.load(Ordering::Relaxed) {
        tokio::time::sleep(period).await;
        let mut line = serde_json::json!({
            "t_s": start.elapsed().as_secs_f64(),
            "received": counts.received.load(Ordering::Relaxed),
            "distinct": counts.distinct.load(Ordering::Relaxed),
            "fleet_samples": counts.fleet_samples.load(Ordering::Relaxed),
            "bad_samples": counts.bad_samples.load(Ordering::Relaxed),
            "alive": counts.alive.load(Ordering::Relaxed),
        });
        if args.encoding == "binary" {
            let (ticks, through) = counts.settled();
            line["ticks"] = serde_json::json!(ticks);
            line["settled_through"] = serde_json::json!(through);
        }
        if writeln!(stdout, "{line}")
            .and_then(|()| stdout.flush())
            .is_err()
        {
            break; // The bench has gone.
        }
    }
    drop(subscribers);
    drop(_presence);
    let _ = presence.close().await;
    let _ = session.close().await;
    Ok(())
}

/// The per-ship state keys (one state a sample) and the JSON fleet key (many).
async fn json_subscribers(
    session: &zenoh::Session,
    keys: &Keys,
    counts: &Arc<Counts>,
    expect: u64,
) -> anyhow::Result<Vec<zenoh::pubsub::Subscriber<()>>> {
    let sink = counts.clone();
    let per_ship = session
        .declare_subscriber(keys.all_states())
        .callback(move |sample| {
            sink.add(1);
            if sink.all_seen.load(Ordering::Relaxed) {
                return;
            }
            // `{prefix}/ships/{id}/state`: the id is the next-to-last chunk.
            let id = sample.key_expr().as_str().rsplit('/').nth(1).unwrap_or("");
            sink.saw(id, expect);
        })
        .await
        .map_err(anyhow::Error::from_boxed)?;
    let sink = counts.clone();
    let fleet = session
        .declare_subscriber(keys.fleet_state())
        .callback(move |sample| sink.fleet(&sample.payload().to_bytes(), expect))
        .await
        .map_err(anyhow::Error::from_boxed)?;
    Ok(vec![per_ship, fleet])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(tick: u64, first: u32, n: usize) -> Vec<u8> {
        let states: Vec<client_proto::ShipState> = (0..n)
            .map(|i| client_proto::ShipState::at_rest(&format!("s{i}"), "kvlcc2"))
            .collect();
        let mut out = Vec::new();
        client_proto::fleet_frame::encode(
            client_proto::fleet_frame::FramePart {
                tick,
                sim_time_s: tick as f64 * 0.1,
                first,
                total: 2 * n as u32,
            },
            &states,
            &mut out,
        );
        out
    }

    #[test]
    fn a_tick_is_listed_once_settled_with_its_states() {
        let counts = Counts::default();
        assert_eq!(counts.settled(), (vec![], 0), "nothing yet");
        counts.frame(&frame(5, 0, 3), 6);
        counts.frame(&frame(5, 3, 3), 6);
        counts.frame(&frame(6, 0, 3), 6);
        assert_eq!(
            counts.settled(),
            (vec![], 4),
            "tick 5 is not settled by tick 6"
        );
        counts.frame(&frame(7, 0, 3), 6);
        assert_eq!(counts.settled(), (vec![(5, 6)], 5));
        assert_eq!(counts.settled(), (vec![], 5), "listed once");
        counts.frame(&frame(6, 3, 3), 6);
        counts.frame(&frame(9, 0, 3), 6);
        assert_eq!(counts.settled(), (vec![(6, 6), (7, 3)], 7));
        assert_eq!(counts.received.load(Ordering::Relaxed), 18);
    }
}
