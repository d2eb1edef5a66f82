//! The session's side of a clock shared by several processes.
//!
//! One tick index must mean one sim time in every process of a session, so a clock
//! change cannot take effect "at the next tick" of whichever process the instructor
//! asked: the others would take it a tick later, and from then on their ships would be
//! one tick apart. When other processes are present, a change is instead scheduled
//! [`LEAD`] ahead, at a tick every process can still reach, and announced to them through
//! the outbox (the Zenoh transport puts it on `{prefix}/session/clock`); each process
//! applies it when its own next tick is that tick. A resume carries the wall-clock instant
//! of its first tick, so paused processes restart together. Alone, a process keeps the
//! immediate behaviour.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Duration;

use client_proto::{ScheduledClockChange, SimStatus, SimUpdate};
use tokio::sync::mpsc;

use super::outbox::{Outbox, Ticks};
use super::training::InstructorClock;
use crate::error::ApiError;
use crate::sim::clock::SimClock;
use crate::wall_time::unix_ns_now;

/// How far ahead a clock change is scheduled: enough for a Zenoh put to reach every
/// process on a LAN many times over, short enough that the instructor sees it at once.
pub const LEAD: Duration = Duration::from_millis(250);

/// What ties this session to the other processes of the session.
#[derive(Debug, Clone)]
pub struct ClusterLink {
    /// How many other processes are present (kept up to date by the transport).
    pub peers: Arc<AtomicUsize>,
    /// Where the changes this process schedules go, to be announced to the others.
    pub outbox: mpsc::Sender<ScheduledClockChange>,
}

/// A scheduled change that is due: the tick loop re-times from it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Retime {
    /// For a resume: when the first tick is due, ns since the Unix epoch.
    pub resume_at_unix_ns: Option<u64>,
}

/// The clock changes of a session spread over several processes: the link to the
/// others and the changes waiting for their tick.
#[derive(Debug, Default)]
pub(super) struct Cluster {
    /// The other processes of the session, if any.
    link: Option<ClusterLink>,
    /// Clock changes waiting for their tick, in tick order.
    scheduled: Vec<ScheduledClockChange>,
    late_clock_changes: u64,
}

impl Cluster {
    pub fn link(&mut self, link: ClusterLink) {
        self.link = Some(link);
    }

    /// Clock changes from other processes that arrived after their tick.
    pub fn late_clock_changes(&self) -> u64 {
        self.late_clock_changes
    }

    /// Ticks ahead a change is scheduled at `clock`'s rate, when other processes are
    /// present.
    fn lead_ticks(&self, clock: &SimClock) -> Option<u64> {
        let link = self.link.as_ref()?;
        if link.peers.load(Ordering::Relaxed) == 0 {
            return None;
        }
        let ticks = (LEAD.as_secs_f64() * clock.effective_tick_hz()).ceil() as u64;
        Some(ticks.max(2))
    }

    /// The instructor's change to `clock`, asked of process `process`: scheduled for
    /// every process when there are others, applied at once (and recorded in `outbox`)
    /// when alone. The reply is the clock as it will be.
    pub fn update(
        &mut self,
        clock: &mut InstructorClock,
        update: &SimUpdate,
        author: &str,
        process: &str,
        ticks: Ticks,
        outbox: &mut Outbox,
    ) -> Result<SimStatus, ApiError> {
        match self.schedule_own(clock.clock(), update, author, process, ticks) {
            Some(scheduled) => scheduled,
            None => clock.apply(update, author, ticks, outbox),
        }
    }

    /// Applies the first scheduled change to `clock` if it is due (recording it in
    /// `outbox` like an immediate one, with the tick it took effect at).
    pub fn apply_due(
        &mut self,
        clock: &mut InstructorClock,
        ticks: Ticks,
        outbox: &mut Outbox,
    ) -> Option<Retime> {
        let change = self.take_due(ticks.next)?;
        if let Err(e) = clock.apply(&change.update, &change.author, ticks, outbox) {
            tracing::warn!(
                ?change,
                "clock change could not be applied: {}",
                e.body.error.message
            );
        }
        clock.forget_change();
        Some(Retime {
            resume_at_unix_ns: change.resume_at_unix_ns,
        })
    }

    /// The instructor's change to `clock`, scheduled for every process (`None` when
    /// alone: the caller applies it at once).
    fn schedule_own(
        &mut self,
        clock: &SimClock,
        update: &SimUpdate,
        author: &str,
        process: &str,
        ticks: Ticks,
    ) -> Option<Result<SimStatus, ApiError>> {
        let (current_tick, next_tick) = (ticks.current, ticks.next);
        let lead = self.lead_ticks(clock)?;
        let next = match clock.updated(update) {
            Ok(next) => next,
            Err(e) => return Some(Err(e)),
        };
        let status = next.status(current_tick);
        if next == *clock {
            return Some(Ok(status));
        }
        // No tick runs while paused, so every paused process is at the same next tick.
        let (at_tick, resume_at_unix_ns) = if clock.paused() {
            let resume = !next.paused();
            let at = unix_ns_now() + LEAD.as_nanos() as u64;
            (next_tick, resume.then_some(at))
        } else {
            (next_tick + lead, None)
        };
        let change = ScheduledClockChange {
            process: process.to_owned(),
            author: author.to_owned(),
            at_tick,
            update: *update,
            resume_at_unix_ns,
        };
        if let Some(link) = &self.link {
            if let Err(e) = link.outbox.try_send(change.clone()) {
                tracing::warn!(
                    ?change,
                    "cannot announce a clock change to the session: {e}"
                );
            }
        }
        tracing::info!(at_tick, author, "clock change scheduled for every process");
        self.insert(change);
        Some(Ok(status))
    }

    /// A change announced by another process, for a session whose clock is `clock` and
    /// whose next tick is `next_tick`.
    pub fn schedule(&mut self, clock: &SimClock, change: ScheduledClockChange, next_tick: u64) {
        if let Err(e) = clock.updated(&change.update) {
            tracing::warn!(?change, "clock change refused: {}", e.body.error.message);
            return;
        }
        if change.at_tick < next_tick {
            self.late_clock_changes += 1;
            tracing::warn!(
                at_tick = change.at_tick,
                next_tick,
                from = %change.process,
                "a clock change arrived after its tick: applied at the next tick, so this \
                 process is now out of step with the session"
            );
        }
        self.insert(change);
    }

    fn insert(&mut self, change: ScheduledClockChange) {
        let at = self
            .scheduled
            .partition_point(|c| c.at_tick <= change.at_tick);
        self.scheduled.insert(at, change);
    }

    /// Whether a scheduled change is due before tick `next_tick` runs.
    pub fn due(&self, next_tick: u64) -> bool {
        self.scheduled
            .first()
            .is_some_and(|c| c.at_tick <= next_tick)
    }

    /// The first scheduled change, if it is due before tick `next_tick` runs.
    fn take_due(&mut self, next_tick: u64) -> Option<ScheduledClockChange> {
        self.due(next_tick).then(|| self.scheduled.remove(0))
    }
}
