//! The queryable on a ship's state key: a late joiner's `get` on `ships/*/state` gets
//! every ship's latest state at once, without waiting for the next tick.
//!
//! The answer comes from the latest frame. Finding a ship in a frame of thousands must not
//! scan it for every query, so the publishing task notes where the ship sat in the frame it
//! last published, and the lookup checks that slot first.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

use client_proto::ShipState;
use tokio::sync::watch;
use zenoh::bytes::Encoding;
use zenoh::query::Query;
use zenoh::Wait;

use crate::sim::messages::TickFrame;

pub struct LatestState {
    pub id: String,
    pub state_key: String,
    pub latest: watch::Receiver<Arc<TickFrame>>,
    /// The ship's index in the last frame published.
    pub slot: Arc<AtomicUsize>,
}

impl LatestState {
    pub fn on_query(&self, query: Query) {
        let frame = self.latest.borrow().clone();
        let Some(state) = self.find(&frame.states) else {
            // Not in the latest frame yet (just created) or any more (just removed).
            return;
        };
        let json = serde_json::to_vec(state).expect("states serialise");
        let sent = query
            .reply(self.state_key.as_str(), json)
            .encoding(Encoding::APPLICATION_JSON)
            .wait();
        if let Err(e) = sent {
            tracing::warn!(key = %self.state_key, "cannot reply to a state query: {e}");
        }
    }

    fn find<'a>(&self, states: &'a [ShipState]) -> Option<&'a ShipState> {
        let slot = self.slot.load(Ordering::Relaxed);
        match states.get(slot) {
            Some(state) if state.id == self.id => Some(state),
            _ => states.iter().find(|s| s.id == self.id),
        }
    }
}
