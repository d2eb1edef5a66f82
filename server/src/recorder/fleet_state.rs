//! The `/fleet/state` message, written from the frame's state JSON.
//!
//! Each state's JSON is made once per frame for every sink ([`TickFrame::state_json`]);
//! the fleet message of the ships beyond the per-ship channels is those bytes joined, in
//! the envelope serde would write, so the recorder does not serialise the states again.

use crate::sim::frame::TickFrame;

/// A `/fleet/state` message: one tick's states of the ships on the fleet channels (what
/// `fleet_state_json` writes; the struct is kept as the test's reference).
#[cfg(test)]
#[derive(serde::Serialize)]
#[serde(bound(serialize = "I: Iterator<Item = &'a client_proto::ShipState>"))]
struct FleetState<'a, I: Iterator<Item = &'a client_proto::ShipState>> {
    tick: u64,
    sim_time_s: f64,
    wall_time_unix_ms: u64,
    states: super::json_seq::Seq<I>,
}

/// A `/fleet/state` message, `{"tick","sim_time_s","wall_time_unix_ms","states":[...]}`
/// of the states at `indices`, into `out`: the bytes serde writes for the struct of that
/// shape (the test's `FleetState`), made from the frame's state JSON.
pub fn fleet_state_json(frame: &TickFrame, indices: &[usize], out: &mut Vec<u8>) {
    use std::io::Write;
    out.clear();
    write!(out, "{{\"tick\":{},\"sim_time_s\":", frame.tick).expect("a Vec takes writes");
    serde_json::to_writer(&mut *out, &frame.sim_time_s).expect("numbers serialise");
    write!(
        out,
        ",\"wall_time_unix_ms\":{},\"states\":[",
        frame.wall_time_unix_ms
    )
    .expect("a Vec takes writes");
    for (k, &i) in indices.iter().enumerate() {
        if k > 0 {
            out.push(b',');
        }
        out.extend_from_slice(frame.state_json(i));
    }
    out.extend_from_slice(b"]}");
}

#[cfg(test)]
mod tests {
    use super::*;
    use client_proto::ShipState;

    /// The fleet message made from the frame's state JSON is the bytes serde writes for
    /// the struct, and each state's JSON is the state's own.
    #[test]
    fn the_fleet_message_is_what_serde_writes() {
        let mut frame = TickFrame {
            tick: 42,
            sim_time_s: 4.2,
            wall_time_unix_ms: 1_797_525_948_346,
            ..TickFrame::default()
        };
        for (i, id) in ["a", "b\"q", "c", "d"].iter().enumerate() {
            let mut s = ShipState::at_rest(id, "kvlcc2");
            s.x_m = i as f64 * 0.1 + 1e-7;
            s.heading_deg = 359.999_999_9;
            frame.states.push(s);
        }
        let indices = [1, 3];
        let mut out = Vec::new();
        fleet_state_json(&frame, &indices, &mut out);
        let want = serde_json::to_vec(&FleetState {
            tick: frame.tick,
            sim_time_s: frame.sim_time_s,
            wall_time_unix_ms: frame.wall_time_unix_ms,
            states: super::super::json_seq::Seq::new(indices.iter().map(|&i| &frame.states[i])),
        })
        .unwrap();
        assert_eq!(
            String::from_utf8(out).unwrap(),
            String::from_utf8(want).unwrap()
        );
        for (i, s) in frame.states.iter().enumerate() {
            assert_eq!(
                frame.state_json(i),
                serde_json::to_vec(s).unwrap().as_slice()
            );
        }
        // A clone starts without the bytes, so a changed copy is written as it is.
        let mut copy = frame.clone();
        copy.states[0].x_m = 5.0;
        assert_eq!(
            copy.state_json(0),
            serde_json::to_vec(&copy.states[0]).unwrap().as_slice()
        );
    }
}
