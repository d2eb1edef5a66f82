//! Frames given back to the session once every sink is done with them.
//!
//! A frame of 20 000 ships is a 5 MB vector of states with two strings each. Made afresh
//! every tick, it cost the tick loop an allocation large enough to be mapped (and so page
//! faults over all of it) and 40 000 small ones, and whichever sink dropped it last the
//! same number of frees. The loop keeps a handle on its last few frames; once a frame's
//! handle is the only one left, its states go back to the session, which writes the next
//! frame over them ([`Session::recycle`](crate::sim::session::Session::recycle)). A sink
//! that holds a frame longer is never waited for: past [`HELD`] frames the loop lets its
//! handle go, and that frame is freed by its last holder as before.

use std::collections::VecDeque;
use std::sync::Arc;

use client_proto::ShipState;

use crate::sim::frame::{Names, TickFrame};

/// Frames the loop keeps a handle on, newest last.
const HELD: usize = 4;

#[derive(Default)]
pub(super) struct Recycler {
    held: VecDeque<Arc<TickFrame>>,
}

impl Recycler {
    /// Keeps a handle on a frame just handed to the sinks.
    pub(super) fn hold(&mut self, frame: &Arc<TickFrame>) {
        self.held.push_back(frame.clone());
    }

    /// The states of the oldest frame held, if no sink holds it any more, with its
    /// [`TickFrame::names`].
    pub(super) fn reclaim(&mut self) -> Option<(Vec<ShipState>, Option<Names>)> {
        let oldest = self.held.pop_front()?;
        match Arc::try_unwrap(oldest) {
            Ok(frame) => Some((frame.states, frame.names)),
            Err(still_held) => {
                if self.held.len() < HELD {
                    self.held.push_front(still_held);
                }
                None
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(tick: u64) -> Arc<TickFrame> {
        Arc::new(TickFrame {
            tick,
            states: vec![ShipState::at_rest("a", "kvlcc2")],
            names: Some(Names {
                roster: 7,
                generation: tick,
            }),
            ..TickFrame::default()
        })
    }

    #[test]
    fn a_frame_comes_back_only_when_no_one_else_holds_it() {
        let mut r = Recycler::default();
        let first = frame(1);
        r.hold(&first);
        // A sink (here `first`) still has it.
        assert!(r.reclaim().is_none());
        drop(first);
        let (states, names) = r.reclaim().expect("the last handle is the recycler's");
        assert_eq!(states[0].id, "a");
        assert_eq!(
            names.map(|n| n.generation),
            Some(1),
            "the frame's names with it"
        );
        assert!(r.reclaim().is_none(), "nothing more is held");
    }

    #[test]
    fn a_frame_held_too_long_is_let_go() {
        let mut r = Recycler::default();
        let kept_by_a_sink = frame(0);
        r.hold(&kept_by_a_sink);
        for tick in 1..=HELD as u64 {
            r.hold(&frame(tick));
        }
        // The oldest is still held elsewhere and the recycler is over its count: it
        // lets it go rather than wait, and the next one comes back.
        assert!(r.reclaim().is_none());
        assert_eq!(Arc::strong_count(&kept_by_a_sink), 1);
        assert!(r.reclaim().is_some());
    }
}
