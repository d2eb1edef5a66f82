//! The processes of the session: each announces itself with a liveliness token
//! `{prefix}/processes/{process}` (whether it owns ships or not) and puts how it keeps up
//! on `{prefix}/processes/{process}/status` about once a second.
//!
//! Watching the tokens tells the session whether it is alone (clock changes then apply at
//! the next tick) or has peers (changes are scheduled ahead for all of them). The status
//! is how a process that falls behind the session's grid says so, to monitors and in its
//! own log.

use std::collections::BTreeSet;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use anyhow::Context;
use client_proto::ProcessStatus;
use tokio::sync::watch;
use zenoh::bytes::Encoding;
use zenoh::liveliness::LivelinessToken;
use zenoh::qos::CongestionControl;
use zenoh::sample::SampleKind;
use zenoh::Session;

use super::keys::Keys;
use crate::sim::frame::TickFrame;
use crate::sim::SimStats;

const STATUS_INTERVAL: Duration = Duration::from_secs(1);

/// Keeps `peers` at the number of other processes of the session.
pub async fn watch_peers(
    session: &Session,
    keys: &Keys,
    process: &str,
    peers: Arc<AtomicUsize>,
) -> anyhow::Result<()> {
    let seen: Arc<Mutex<BTreeSet<String>>> = Arc::default();
    let watcher = keys.clone();
    let own = process.to_owned();
    session
        .liveliness()
        .declare_subscriber(keys.all_processes())
        .history(true)
        .callback(move |sample| {
            let Some(other) = watcher.process_of(sample.key_expr().as_str()) else {
                return;
            };
            if other == own {
                return;
            }
            let mut seen = seen.lock().unwrap_or_else(|e| e.into_inner());
            let changed = match sample.kind() {
                SampleKind::Put => seen.insert(other.to_owned()),
                SampleKind::Delete => seen.remove(other),
            };
            if changed {
                peers.store(seen.len(), Ordering::Relaxed);
                tracing::info!(
                    process = other,
                    present = sample.kind() == SampleKind::Put,
                    peers = seen.len(),
                    "session processes changed"
                );
            }
        })
        .background()
        .await
        .map_err(anyhow::Error::from_boxed)
        .context("cannot watch the session's processes")
}

/// Declares this process's token: every process has one, alone or not, since its list of
/// ships (`{prefix}/directory/{process}`) is in force while it lives.
pub async fn declare_token(
    session: &Session,
    keys: &Keys,
    process: &str,
) -> anyhow::Result<LivelinessToken> {
    session
        .liveliness()
        .declare_token(keys.process(process))
        .await
        .map_err(anyhow::Error::from_boxed)
        .context("cannot announce this process")
}

/// Puts this process's status every second until the session closes, and logs when the
/// process falls behind the session's grid.
pub fn report_status(
    session: Session,
    keys: Keys,
    process: String,
    stats: Arc<SimStats>,
    latest: watch::Receiver<Arc<TickFrame>>,
) {
    tokio::spawn(async move {
        let key = keys.process_status(&process);
        let mut interval = tokio::time::interval(STATUS_INTERVAL);
        let mut was_behind = 0;
        loop {
            interval.tick().await;
            if session.is_closed() {
                return;
            }
            let frame = latest.borrow().clone();
            let status = ProcessStatus {
                process: process.clone(),
                tick: frame.tick,
                sim_time_s: frame.sim_time_s,
                paused: stats.paused(),
                behind_ticks: stats.behind_ticks(),
                late_ticks: stats.late_ticks(),
                late_clock_changes: stats.late_clock_changes(),
                ships: frame.states.len(),
            };
            if status.behind_ticks > 0 && was_behind == 0 {
                tracing::warn!(
                    behind_ticks = status.behind_ticks,
                    tick = status.tick,
                    "this process is behind the session's clock"
                );
            } else if status.behind_ticks == 0 && was_behind > 0 {
                tracing::info!(
                    tick = status.tick,
                    "this process is back in step with the session"
                );
            }
            was_behind = status.behind_ticks;
            let json = serde_json::to_vec(&status).expect("statuses serialise");
            let _ = session
                .put(&key, json)
                .encoding(Encoding::APPLICATION_JSON)
                .congestion_control(CongestionControl::Drop)
                .await;
        }
    });
}
