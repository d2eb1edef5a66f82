//! The inbox: the changes accepted since the last tick, waiting for the next tick
//! boundary, and where the session is between two ticks.
//!
//! The two belong together because every answer a request gets is about them: the tick
//! an accepted change will show in is the inbox's next tick, and a rejected order is
//! recorded as received during its current one. At the boundary the inbox hands its
//! actions over in the one order they are applied in ([`Action::rank`]), which a
//! recording can give back, so that `replay --verify` applies a tick's actions as the
//! session did.

use super::action::Action;
use super::outbox::Ticks;

/// Accepted changes for the next tick boundary, and the ticks done.
#[derive(Debug, Default)]
pub(super) struct Inbox {
    /// Accepted changes, in arrival order.
    pending: Vec<Action>,
    /// The last tick produced, `None` before the first frame.
    produced: Option<u64>,
    /// The first frame's tick: 0, or the running session's tick this process joined at.
    first_tick: u64,
}

impl Inbox {
    /// The tick whose frame will show what is accepted now.
    pub fn next_tick(&self) -> u64 {
        self.produced.map_or(self.first_tick, |t| t + 1)
    }

    /// The last tick completed, during which requests arriving now are received.
    pub fn current_tick(&self) -> u64 {
        self.produced.unwrap_or(self.first_tick)
    }

    /// Whether a frame is out yet.
    pub fn started(&self) -> bool {
        self.produced.is_some()
    }

    /// Where the session is between ticks.
    pub fn ticks(&self) -> Ticks {
        Ticks {
            current: self.current_tick(),
            next: self.next_tick(),
            started: self.started(),
        }
    }

    /// Queues `action` for the next tick boundary; the answer is the tick that shows it.
    pub fn push(&mut self, action: Action) -> u64 {
        self.pending.push(action);
        self.next_tick()
    }

    /// Everything accepted since the last tick, in the order it is applied: by
    /// [`Action::rank`], actions of one rank in their order of arrival.
    pub fn take(&mut self) -> Vec<Action> {
        let mut pending = std::mem::take(&mut self.pending);
        // Stable: actions of one kind keep their order of arrival.
        pending.sort_by_key(Action::rank);
        pending
    }

    /// Tick `tick` is out.
    pub fn produced(&mut self, tick: u64) {
        self.produced = Some(tick);
    }

    /// Makes the first frame tick `tick` (joining a running session). Only before the
    /// first frame.
    pub fn start_at(&mut self, tick: u64) {
        debug_assert!(self.produced.is_none(), "start_at after the first frame");
        self.first_tick = tick;
    }
}
