//! The samples on `{prefix}/fleet/state`: the states of the ships beyond
//! `per_ship_state_keys`, batched, JSON `{"tick","sim_time_s","states":[ShipState...]}`
//! with the same `ShipState` JSON as the per-ship keys.
//!
//! A tick's fleet states are split into samples of at most [`FLEET_SAMPLE_STATES`] states
//! (a few hundred kilobytes), so that no sample is a tick's worth of megabytes that a
//! subscriber must buffer whole, and zenoh's bounded transmission queue (with
//! `CongestionControl::Drop`) never has to hold one. Every state of the tick is in exactly
//! one of its samples, in the frame's order.

use std::io::Write;

/// Most states in one fleet sample.
pub const FLEET_SAMPLE_STATES: usize = 500;

/// One fleet sample being written; reused from sample to sample.
#[derive(Default)]
pub struct FleetSample {
    buf: Vec<u8>,
    states: usize,
}

impl FleetSample {
    /// Adds a state (its JSON, as the frame made it once for every sink), opening a new
    /// sample for tick `tick` if none is open.
    pub fn push(&mut self, tick: u64, sim_time_s: f64, state_json: &[u8]) {
        if self.states == 0 {
            self.buf.clear();
            write!(self.buf, "{{\"tick\":{tick},\"sim_time_s\":").expect("a Vec takes writes");
            serde_json::to_writer(&mut self.buf, &sim_time_s).expect("numbers serialise");
            self.buf.extend_from_slice(b",\"states\":[");
        } else {
            self.buf.push(b',');
        }
        self.buf.extend_from_slice(state_json);
        self.states += 1;
    }

    pub fn is_full(&self) -> bool {
        self.states >= FLEET_SAMPLE_STATES
    }

    /// Closes the open sample and gives its payload, or `None` if there is none; the next
    /// [`push`](Self::push) opens a new one.
    pub fn finish(&mut self) -> Option<&[u8]> {
        if self.states == 0 {
            return None;
        }
        self.states = 0;
        self.buf.extend_from_slice(b"]}");
        Some(&self.buf)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use client_proto::ShipState;

    #[derive(serde::Deserialize)]
    struct Fleet {
        tick: u64,
        sim_time_s: f64,
        states: Vec<ShipState>,
    }

    #[test]
    fn samples_are_json_with_every_state_once() {
        let mut sample = FleetSample::default();
        assert!(sample.finish().is_none());
        let states: Vec<ShipState> = (0..FLEET_SAMPLE_STATES + 3)
            .map(|i| ShipState::at_rest(&format!("s{i}"), "kvlcc2"))
            .collect();
        let mut seen = Vec::new();
        for state in &states {
            sample.push(7, 0.7, &serde_json::to_vec(state).unwrap());
            if sample.is_full() {
                seen.push(sample.finish().unwrap().to_vec());
            }
        }
        seen.push(sample.finish().unwrap().to_vec());
        assert!(sample.finish().is_none());
        let parsed: Vec<Fleet> = seen
            .iter()
            .map(|p| serde_json::from_slice(p).unwrap())
            .collect();
        assert_eq!(parsed.len(), 2);
        assert_eq!(parsed[0].states.len(), FLEET_SAMPLE_STATES);
        assert_eq!(parsed[1].states.len(), 3);
        assert!(parsed.iter().all(|f| f.tick == 7 && f.sim_time_s == 0.7));
        let all: Vec<ShipState> = parsed.into_iter().flat_map(|f| f.states).collect();
        assert_eq!(all, states);
    }
}
