//! The tick loop: a dedicated thread that owns the session and advances it on the clock.
//!
//! It runs on its own `std::thread` (never on a tokio worker, whose other tasks could
//! delay a tick) and waits for requests with `recv_timeout` up to the next deadline, so a
//! request is answered as soon as it arrives while the tick still starts on time. After
//! each tick it hands one shared frame to every sink, which must take it or refuse it at
//! once: the loop never waits on a client, the network or the disk. A tick that starts
//! late is counted and logged and the loop catches up on the fixed deadline grid; no tick
//! is ever skipped.
//!
//! - this file: [`Simulation`], a session ready to run (its first frame built, its
//!   channels open), and [`Simulation::spawn`], which starts the thread;
//! - `run.rs`: the loop itself (serve requests until the deadline, advance, offer);
//! - `grid.rs`: the deadline grid against the wall clock, and joining another
//!   process's grid; `lateness.rs`: how late ticks start;
//! - `stats.rs`: [`SimStats`], the counters `/health` reads; `handle.rs`: [`SimHandle`],
//!   which stops the loop and returns its [`SimReport`]; `throttle.rs`: rate-limited logs;
//! - `recycle.rs`: the last frames, whose states go back to the session to be written
//!   over once no sink holds them.

use std::sync::atomic::AtomicBool;
use std::sync::mpsc::{sync_channel, Receiver};
use std::sync::Arc;

use anyhow::Context as _;
use client_proto::CreateShip;
use tokio::sync::watch;

use super::schedule::TickSchedule;
use super::session::{ClusterLink, Session};
use super::settings::SessionSettings;
use crate::ships::ShipRegistry;
use crate::sim::frame::{FrameSink, TickFrame};
use crate::sim::request::messages::{Request, Requests};
use crate::wall_time::unix_ns_now;

mod grid;
mod handle;
mod lateness;
mod recycle;
mod run;
mod stats;
#[cfg(test)]
mod tests;
mod throttle;

use grid::UnixTimeBase;
pub use handle::{SimHandle, SimReport};
use run::TickLoop;
pub use stats::{SimStats, StatsSnapshot};
use throttle::Throttle;

/// Where a session's clock starts, besides tick 0 of its own.
#[derive(Debug, Default)]
pub struct SessionStart {
    /// The other processes of the session.
    pub link: Option<ClusterLink>,
    /// The running session's clock, as another process answered: this process's first
    /// tick is on that grid.
    pub join: Option<client_proto::GridAnchor>,
    /// `serve --resume` alone: the recording's last tick and its sim time, where the
    /// clock goes on from (ignored when joining a running session).
    pub resume_at: Option<(u64, f64)>,
}

/// A session ready to run: its first frame is built and its channels exist, so that the
/// transports can be started (with [`Simulation::requests`] and [`Simulation::latest`])
/// before the clock starts with [`Simulation::spawn`].
pub struct Simulation {
    session: Session,
    started_unix_ns: u64,
    /// When the first frame's tick was due, for a process that joined a running session.
    first_due_unix_ns: Option<u64>,
    anchor: watch::Sender<client_proto::GridAnchor>,
    queue_capacity: usize,
    requests: Requests,
    inbox: Receiver<Request>,
    latest: watch::Sender<Arc<TickFrame>>,
}

impl Simulation {
    /// A session with `initial` ships in its first frame (tick 0). An initial ship that
    /// fails the checks every client's request passes is an error naming it and the field.
    pub fn new(
        settings: &SessionSettings,
        registry: Arc<ShipRegistry>,
        initial: &[CreateShip],
    ) -> anyhow::Result<Self> {
        Self::new_with(settings, registry, initial, |_| Ok(()))
    }

    /// [`Simulation::new`], with `setup` given the session after the initial ships are
    /// queued and before its first frame (`serve --resume` queues the resumed ships).
    pub fn new_with(
        settings: &SessionSettings,
        registry: Arc<ShipRegistry>,
        initial: &[CreateShip],
        setup: impl FnOnce(&mut Session) -> anyhow::Result<()>,
    ) -> anyhow::Result<Self> {
        Self::in_session(settings, registry, initial, SessionStart::default(), setup)
    }

    /// A process of a session spread over several, or one that resumes a recording:
    /// where its clock starts (see `SessionStart`), then [`Simulation::new_with`].
    pub fn in_session(
        settings: &SessionSettings,
        registry: Arc<ShipRegistry>,
        initial: &[CreateShip],
        start: SessionStart,
        setup: impl FnOnce(&mut Session) -> anyhow::Result<()>,
    ) -> anyhow::Result<Self> {
        let mut session = Session::new(settings, registry).context("[session]")?;
        let SessionStart {
            link,
            join,
            resume_at,
        } = start;
        let mut first_due_unix_ns = None;
        if let Some(anchor) = &join {
            let start = grid::join(session.clock(), anchor, unix_ns_now()).map_err(|e| {
                anyhow::anyhow!("joining the session's clock: {}", e.body.error.message)
            })?;
            tracing::info!(
                from = %anchor.process,
                tick = start.tick,
                sim_time_s = start.clock.sim_time_s(),
                "joined the session's clock"
            );
            first_due_unix_ns = Some(start.due_unix_ns);
            session.start_at(start.tick, start.clock);
        } else if let Some((tick, sim_time_s)) = resume_at {
            // Alone, a resumed session goes on from its recording's last tick.
            let clock = session.clock().resumed_at(sim_time_s);
            tracing::info!(tick, sim_time_s, "the clock continues from the recording");
            session.start_at(tick, clock);
        }
        if let Some(link) = link {
            session.link(link);
        }
        for (i, ship) in initial.iter().enumerate() {
            session.create(ship.clone()).map_err(|e| {
                let at = match &e.body.error.field {
                    Some(field) => format!("ships[{i}].{field}"),
                    None => format!("ships[{i}]"),
                };
                anyhow::anyhow!("{at}: {}", e.body.error.message)
            })?;
        }
        setup(&mut session)?;
        let started_unix_ns = unix_ns_now();
        let first = Arc::new(session.advance(started_unix_ns / 1_000_000, false));
        let (requests, inbox) = sync_channel(settings.request_queue);
        let (latest, _) = watch::channel(first.clone());
        let due = first_due_unix_ns.unwrap_or(started_unix_ns);
        let (anchor, _) = watch::channel(session.clock().anchor(
            session.process_id(),
            first.tick,
            due,
        ));
        Ok(Simulation {
            session,
            started_unix_ns,
            first_due_unix_ns,
            anchor,
            queue_capacity: settings.request_queue,
            requests,
            inbox,
            latest,
        })
    }

    /// The queue into the tick loop, for a transport.
    pub fn requests(&self) -> Requests {
        self.requests.clone()
    }

    /// The latest frame, updated after every tick.
    pub fn latest(&self) -> watch::Receiver<Arc<TickFrame>> {
        self.latest.subscribe()
    }

    /// The clock as a process joining the session needs it, updated after every tick and
    /// every clock change.
    pub fn clock_anchor(&self) -> watch::Receiver<client_proto::GridAnchor> {
        self.anchor.subscribe()
    }

    pub fn schedule(&self) -> TickSchedule {
        *self.session.schedule()
    }

    /// Wall-clock time of tick 0, ns since the Unix epoch: the session's start.
    pub fn started_unix_ns(&self) -> u64 {
        self.started_unix_ns
    }

    /// Starts the clock: the first frame goes to every sink, then a tick every period
    /// until [`SimHandle::stop`].
    pub fn spawn(self, sinks: Vec<Box<dyn FrameSink>>) -> anyhow::Result<SimHandle> {
        let stats = Arc::new(SimStats::new(sinks.iter().map(|s| s.name())));
        let stop = Arc::new(AtomicBool::new(false));
        // The loop holds no sender of its own: once every transport has gone, it simply
        // ticks on without requests.
        let Simulation {
            session,
            started_unix_ns: _,
            first_due_unix_ns,
            anchor,
            queue_capacity,
            requests: _,
            inbox,
            latest,
        } = self;
        let tick_loop = TickLoop {
            session,
            wall: UnixTimeBase::now(),
            first_due_unix_ns,
            anchor_out: anchor,
            queue_capacity,
            inbox,
            latest,
            sinks,
            stats: stats.clone(),
            stop: stop.clone(),
            late_log: Throttle::default(),
            refusal_log: Throttle::default(),
            recycler: recycle::Recycler::default(),
        };
        let thread = std::thread::Builder::new()
            .name("tick-loop".into())
            .spawn(move || tick_loop.run())
            .context("cannot start the tick loop thread")?;
        Ok(SimHandle {
            stop,
            thread: Some(thread),
            stats,
        })
    }
}
