//! The loop itself: serve requests until the tick's deadline, advance the session, hand
//! the frame to every sink, and keep to the deadline grid.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::sync::Arc;
use std::time::{Duration, Instant};

use tokio::sync::watch;

use super::grid::{self, UnixTimeBase};
use super::recycle::Recycler;
use super::stats::SimStats;
use super::throttle::Throttle;
use crate::sim::frame::{FrameSink, TickFrame};
use crate::sim::request::messages::Request;
use crate::sim::session::{Retime, Session};
use crate::wall_time::unix_ms_now;

/// How often a paused loop looks up from its requests (for a stop).
const PAUSED_POLL: Duration = Duration::from_millis(50);

pub(super) struct TickLoop {
    pub(super) session: Session,
    pub(super) wall: UnixTimeBase,
    pub(super) first_due_unix_ns: Option<u64>,
    pub(super) anchor_out: watch::Sender<client_proto::GridAnchor>,
    pub(super) queue_capacity: usize,
    pub(super) inbox: Receiver<Request>,
    pub(super) latest: watch::Sender<Arc<TickFrame>>,
    pub(super) sinks: Vec<Box<dyn FrameSink>>,
    pub(super) stats: Arc<SimStats>,
    pub(super) stop: Arc<AtomicBool>,
    pub(super) late_log: Throttle,
    pub(super) refusal_log: Throttle,
    /// The last frames handed out, whose states come back once no sink holds them.
    pub(super) recycler: Recycler,
}

/// Marks the loop as ended however it ends, panics included.
struct RunningFlag(Arc<SimStats>);

impl Drop for RunningFlag {
    fn drop(&mut self) {
        self.0.running.store(false, Ordering::Relaxed);
    }
}

impl TickLoop {
    pub(super) fn run(mut self) -> Arc<TickFrame> {
        let _running = RunningFlag(self.stats.clone());
        let first = self.latest.borrow().clone();
        self.offer(&first);
        self.recycler.hold(&first);
        // Deadlines are offsets from an anchor (a tick and the instant it is due), re-set
        // whenever the instructor pauses, resumes or rescales the clock.
        let mut period = self.session.clock().period();
        let start = self
            .first_due_unix_ns
            .map_or_else(Instant::now, |ns| self.wall.instant(ns));
        let mut anchor = (start, first.tick);
        loop {
            let last = self.stop.load(Ordering::Acquire);
            if let Some(due) = self.session.take_due_clock_change() {
                period = self.retime_scheduled(&mut anchor, period, due);
            }
            if self.session.clock().paused() && !last {
                // Nothing is stepped while paused; requests are still answered.
                self.serve_until(Instant::now() + PAUSED_POLL);
                if self.session.take_clock_changed() {
                    period = self.retime(&mut anchor);
                }
                continue;
            }
            let tick = self.session.next_tick();
            let behind = u32::try_from(tick - anchor.1).unwrap_or(u32::MAX);
            let deadline = anchor.0 + period.saturating_mul(behind);
            self.serve_until(deadline);
            if self.session.take_clock_changed() {
                period = self.retime(&mut anchor);
                if !self.stop.load(Ordering::Acquire) {
                    continue;
                }
            }
            if self.session.clock_change_due() && !self.stop.load(Ordering::Acquire) {
                continue;
            }
            let now = Instant::now();
            self.stats
                .lateness
                .record(now.saturating_duration_since(deadline));
            let late = now
                .checked_duration_since(deadline)
                .filter(|late| *late > period / 10);
            if let Some(late) = late {
                self.stats.late_ticks.fetch_add(1, Ordering::Relaxed);
                if let Some(count) = self.late_log.allow(now) {
                    tracing::warn!(
                        tick,
                        late_ms = late.as_secs_f64() * 1e3,
                        late_ticks = count,
                        "the tick loop is behind its clock; catching up"
                    );
                }
            }
            let last = self.stop.load(Ordering::Acquire);
            if let Some((states, names)) = self.recycler.reclaim() {
                self.session.recycle(states, names);
            }
            let frame = Arc::new(self.session.advance(unix_ms_now(), last));
            self.stats.tick.store(frame.tick, Ordering::Relaxed);
            self.stats.behind_ticks.store(
                grid::behind(anchor, period, frame.tick, Instant::now()),
                Ordering::Relaxed,
            );
            self.publish_anchor(anchor, period);
            self.latest.send_replace(frame.clone());
            self.offer(&frame);
            self.recycler.hold(&frame);
            let busy = u64::try_from(now.elapsed().as_nanos()).unwrap_or(u64::MAX);
            self.stats.busy_ns.fetch_add(busy, Ordering::Relaxed);
            if last {
                return frame;
            }
        }
    }

    /// Answers requests as they come until `deadline`, then those already queued (only
    /// those, so that a flood of requests cannot hold the tick back).
    fn serve_until(&mut self, deadline: Instant) {
        loop {
            let wait = deadline.saturating_duration_since(Instant::now());
            if wait.is_zero() {
                break;
            }
            match self.inbox.recv_timeout(wait) {
                Ok(req) => self.handle(req),
                Err(RecvTimeoutError::Timeout) => break,
                Err(RecvTimeoutError::Disconnected) => {
                    std::thread::sleep(wait);
                    break;
                }
            }
        }
        for _ in 0..self.queue_capacity {
            match self.inbox.try_recv() {
                Ok(req) => self.handle(req),
                Err(_) => break,
            }
        }
    }

    /// Takes the clock's new period: the next tick is due one period from now.
    fn retime(&mut self, anchor: &mut (Instant, u64)) -> Duration {
        let clock = self.session.clock();
        self.stats.paused.store(clock.paused(), Ordering::Relaxed);
        *anchor = (Instant::now(), self.session.next_tick().saturating_sub(1));
        let period = clock.period();
        self.publish_anchor(*anchor, period);
        period
    }

    /// Takes a change scheduled for every process of the session: the grid goes on from
    /// the tick it took effect at (due when it was due on the old grid), or, for a
    /// resume, from the instant the change gave, the same in every process.
    fn retime_scheduled(
        &mut self,
        anchor: &mut (Instant, u64),
        old_period: Duration,
        due: Retime,
    ) -> Duration {
        let tick = self.session.next_tick();
        let start = match due.resume_at_unix_ns {
            Some(ns) => self.wall.instant(ns),
            None => grid::due(*anchor, old_period, tick),
        };
        *anchor = (start, tick);
        let clock = self.session.clock();
        self.stats.paused.store(clock.paused(), Ordering::Relaxed);
        self.stats
            .late_clock_changes
            .store(self.session.late_clock_changes(), Ordering::Relaxed);
        let period = clock.period();
        self.publish_anchor(*anchor, period);
        period
    }

    /// Tells whoever answers other processes' clock queries where the grid stands: the
    /// latest tick produced and when it was due.
    fn publish_anchor(&self, anchor: (Instant, u64), period: Duration) {
        let latest = self.session.next_tick().saturating_sub(1);
        let due = self.wall.unix_ns(anchor.0) as i128
            + (latest as i128 - anchor.1 as i128) * period.as_nanos() as i128;
        let due = u64::try_from(due.max(0)).unwrap_or(u64::MAX);
        let clock = self.session.clock();
        self.anchor_out
            .send_replace(clock.anchor(self.session.process_id(), latest, due));
    }

    fn handle(&mut self, req: Request) {
        self.stats.requests.fetch_add(1, Ordering::Relaxed);
        self.session.handle(req);
    }

    fn offer(&mut self, frame: &Arc<TickFrame>) {
        for (sink, counters) in self.sinks.iter_mut().zip(&self.stats.sinks) {
            counters.offered.fetch_add(1, Ordering::Relaxed);
            if sink.offer(frame.clone()) {
                continue;
            }
            counters.refused.fetch_add(1, Ordering::Relaxed);
            if frame.last {
                tracing::warn!(
                    sink = sink.name(),
                    tick = frame.tick,
                    "sink refused the last frame"
                );
            } else if let Some(count) = self.refusal_log.allow(Instant::now()) {
                tracing::warn!(
                    sink = sink.name(),
                    tick = frame.tick,
                    refused = count,
                    "a sink is not keeping up; frames refused"
                );
            }
        }
    }
}
