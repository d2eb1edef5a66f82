//! The session's core cycle: requests checked at once, applied at the tick, frames.

use super::*;
use client_proto::{HelmRecord, SessionEvent, ShipEventKind, ShipStatus};

// Banks and passing ships (issue 21).
mod confined;
// The depth under the keel acting on the model (issue 21).
mod under_keel;

fn session() -> Session {
    Session::new(
        &SessionSettings::default(),
        Arc::new(ShipRegistry::builtin()),
    )
    .unwrap()
}

fn ship(id: &str) -> CreateShip {
    CreateShip {
        id: Some(id.into()),
        model: "esso-osaka-3m".into(),
        ..Default::default()
    }
}

/// Gives ship `id` a speed whose forces overflow, so that its next step is not finite.
fn overspeed(s: &mut Session, id: &str) {
    let i = s.roster.index_of(id).expect("a ship of the test");
    s.roster.fleet_mut().states[i].u_mps = 1e200;
}

fn state<'a>(frame: &'a TickFrame, id: &str) -> Option<&'a ShipState> {
    frame.states.iter().find(|s| s.id == id)
}

#[test]
fn first_frame_is_tick_zero_with_the_initial_states() {
    let mut s = session();
    let reply = s
        .create(CreateShip {
            speed_mps: Some(1.0),
            heading_deg: Some(90.0),
            ..ship("a")
        })
        .unwrap();
    assert_eq!((reply.tick, reply.seq), (0, 0));
    let f = s.advance(1, false);
    assert_eq!(f.tick, 0);
    assert_eq!(f.sim_time_s, 0.0);
    let a = state(&f, "a").unwrap();
    assert_eq!((a.seq, a.x_m, a.y_m, a.u_mps), (0, 0.0, 0.0, 1.0));
    assert_eq!(a.heading_deg, 90.0);
    let f = s.advance(2, false);
    let a = state(&f, "a").unwrap();
    assert_eq!((f.tick, a.seq), (1, 1));
    assert!(a.y_m > 0.09, "moved east: {}", a.y_m);
}

#[test]
fn new_ships_appear_unstepped_and_seq_counts_from_zero() {
    let mut s = session();
    s.create(CreateShip {
        speed_mps: Some(1.0),
        ..ship("a")
    })
    .unwrap();
    s.advance(0, false);
    s.advance(0, false);
    let reply = s
        .create(CreateShip {
            speed_mps: Some(1.0),
            ..ship("b")
        })
        .unwrap();
    assert_eq!((reply.tick, reply.seq), (2, 0));
    let f = s.advance(0, false);
    assert_eq!(f.tick, 2);
    assert_eq!(state(&f, "a").unwrap().seq, 2);
    let b = state(&f, "b").unwrap();
    assert_eq!((b.seq, b.x_m), (0, 0.0));
    assert_eq!(
        b,
        &ShipState {
            wall_time_unix_ms: 0,
            ..reply
        }
    );
    let f = s.advance(0, false);
    let b = state(&f, "b").unwrap();
    assert_eq!(b.seq, 1);
    assert!(b.x_m > 0.0);
    assert!((f.sim_time_s - 0.3).abs() < 1e-12);
}

#[test]
fn orders_apply_at_the_next_tick_in_arrival_order() {
    let mut s = session();
    s.create(ship("a")).unwrap();
    s.advance(0, false);
    let order = |rudder| HelmOrder {
        rudder_deg: Some(rudder),
        rps: None,
    };
    let ack = s.helm("a", order(10.0), OrderSource::Http, true).unwrap();
    assert_eq!(ack.applied_tick, 1);
    s.helm("a", order(-5.0), OrderSource::Zenoh, true).unwrap();
    let f = s.advance(0, false);
    assert_eq!(state(&f, "a").unwrap().rudder_order_deg, -5.0);
    assert_eq!(f.helm.len(), 2);
    assert_eq!(f.helm[0].received_tick, 0);
    assert_eq!(f.helm[0].applied_tick, Some(1));
    assert_eq!(f.helm[1].source, OrderSource::Zenoh);
    assert!(s.advance(0, false).helm.is_empty());
}

#[test]
fn rejected_orders_change_nothing_and_are_recorded() {
    let mut s = session();
    s.create(ship("a")).unwrap();
    let before = s.advance(0, false);
    let bad = HelmOrder {
        rudder_deg: Some(90.0),
        rps: None,
    };
    let e = s.helm("a", bad, OrderSource::Http, true).unwrap_err();
    assert_eq!(e.status, 422);
    let e = s.helm("nope", bad, OrderSource::Zenoh, false).unwrap_err();
    assert_eq!(e.body.error.code, "unknown_ship");
    let f = s.advance(0, false);
    assert_eq!(
        state(&f, "a").unwrap().rudder_order_deg,
        state(&before, "a").unwrap().rudder_order_deg
    );
    assert_eq!(f.helm.len(), 2);
    assert!(f
        .helm
        .iter()
        .all(|h| !h.accepted && h.applied_tick.is_none()));
    // Only the order nobody was waiting for becomes an event.
    assert_eq!(f.events.len(), 1);
    assert_eq!(f.events[0].kind, "order_rejected");
    assert_eq!(f.events[0].id, "nope");
    assert_eq!(f.events[0].error.as_ref().unwrap().code, "unknown_ship");
}

#[test]
fn create_is_checked_against_accepted_requests() {
    let mut s = session();
    s.create(ship("a")).unwrap();
    let e = s.create(ship("a")).unwrap_err();
    assert_eq!(
        (e.status, e.body.error.code.as_str()),
        (409, "duplicate_id")
    );
    let e = s
        .create(CreateShip {
            model: "titanic".into(),
            ..ship("t")
        })
        .unwrap_err();
    assert_eq!(e.status, 404);
    assert_eq!(e.body.error.field.as_deref(), Some("model"));
    // An order for a ship accepted but not yet in a frame is valid.
    assert!(s
        .helm(
            "a",
            HelmOrder {
                rudder_deg: Some(5.0),
                rps: None
            },
            OrderSource::Http,
            true
        )
        .is_ok());
    let f = s.advance(0, false);
    assert_eq!(f.states.len(), 1);
    assert_eq!(f.states[0].rudder_order_deg, 5.0);
    assert_eq!(f.states[0].rudder_deg, 0.0);
}

#[test]
fn generated_ids_skip_taken_ones() {
    let mut s = session();
    s.create(ship("esso-osaka-3m-1")).unwrap();
    let st = s
        .create(CreateShip {
            model: "esso-osaka-3m".into(),
            ..Default::default()
        })
        .unwrap();
    assert_eq!(st.id, "esso-osaka-3m-2");
}

#[test]
fn removal() {
    let mut s = session();
    s.create(ship("a")).unwrap();
    s.create(ship("b")).unwrap();
    s.create(ship("c")).unwrap();
    s.advance(0, false);
    s.remove("a").unwrap();
    assert_eq!(s.remove("a").unwrap_err().status, 404);
    // Its id stays taken until the removal is published.
    assert_eq!(s.create(ship("a")).unwrap_err().status, 409);
    let order = HelmOrder {
        rudder_deg: Some(1.0),
        rps: None,
    };
    assert_eq!(
        s.helm("a", order, OrderSource::Http, true)
            .unwrap_err()
            .status,
        404
    );
    let f = s.advance(0, false);
    assert_eq!(f.removed, vec!["a".to_owned()]);
    assert!(f
        .events
        .iter()
        .any(|e| e.kind == ShipEventKind::Removed && e.id == "a"));
    let ids: Vec<_> = f.states.iter().map(|s| s.id.as_str()).collect();
    assert_eq!(ids, ["b", "c"]);
    // The moved ship keeps its own physics and orders.
    s.helm("c", order, OrderSource::Http, true).unwrap();
    let f = s.advance(0, false);
    assert_eq!(state(&f, "c").unwrap().rudder_order_deg, 1.0);
    assert_eq!(state(&f, "b").unwrap().rudder_order_deg, 0.0);
    assert!(s.create(ship("a")).is_ok());
}

#[test]
fn a_ship_created_and_removed_between_ticks_never_appears() {
    let mut s = session();
    s.advance(0, false);
    s.create(ship("a")).unwrap();
    s.remove("a").unwrap();
    let f = s.advance(0, false);
    assert!(f.states.is_empty());
    assert!(f.removed.is_empty());
}

#[test]
fn the_fleet_size_is_capped() {
    let settings = SessionSettings {
        max_ships: 2,
        ..Default::default()
    };
    let mut s = Session::new(&settings, Arc::new(ShipRegistry::builtin())).unwrap();
    s.create(ship("a")).unwrap();
    s.create(ship("b")).unwrap();
    let e = s.create(ship("c")).unwrap_err();
    assert_eq!((e.status, e.body.error.code.as_str()), (409, "fleet_full"));
    s.remove("b").unwrap();
    assert!(s.create(ship("c")).is_ok());
}

#[test]
fn a_frozen_ship_is_reported_and_the_others_go_on() {
    let mut s = session();
    for id in ["a", "b"] {
        s.create(CreateShip {
            speed_mps: Some(1.0),
            ..ship(id)
        })
        .unwrap();
    }
    s.advance(0, false);
    overspeed(&mut s, "a");
    let f = s.advance(0, false);
    assert_eq!(state(&f, "a").unwrap().status, ShipStatus::Frozen);
    assert_eq!(state(&f, "b").unwrap().status, ShipStatus::Ok);
    assert!(f.events.iter().any(|e| e.kind == "frozen" && e.id == "a"));
    let e = s
        .helm(
            "a",
            HelmOrder {
                rudder_deg: Some(1.0),
                rps: None,
            },
            OrderSource::Http,
            true,
        )
        .unwrap_err();
    assert_eq!(e.body.error.code, "ship_frozen");
    let f2 = s.advance(0, false);
    assert_eq!(state(&f2, "a").unwrap().seq, 2);
    assert!(state(&f2, "b").unwrap().x_m > state(&f, "b").unwrap().x_m);
    assert!(f2.events.is_empty());
}

/// Everything a frame records but wall time, as text (f64 printed exactly by serde).
fn recorded(frame: &TickFrame) -> String {
    let mut out = format!("{} {:?}\n", frame.tick, frame.sim_time_s.to_bits());
    for s in &frame.states {
        let s = ShipState {
            wall_time_unix_ms: 0,
            ..s.clone()
        };
        out += &serde_json::to_string(&s).unwrap();
    }
    for h in &frame.helm {
        let h = HelmRecord {
            wall_time_unix_ms: 0,
            ..h.clone()
        };
        out += &serde_json::to_string(&h).unwrap();
    }
    for e in &frame.session_events {
        let e = SessionEvent {
            wall_time_unix_ms: 0,
            ..e.clone()
        };
        out += &serde_json::to_string(&e).unwrap();
    }
    out += &serde_json::to_string(&frame.events).unwrap();
    out
}

/// A training run: an autopilot, three scripted manoeuvres (one cancelled by a helm
/// order), a placed ship and a fixed-order ship, in wind and current, through a time-scale
/// change. Returns every frame as recorded, and an FNV-1a digest of them.
fn training_run() -> (Vec<String>, u64) {
    let mut s = session();
    for (id, model, speed, rps) in [
        ("ap", "kvlcc2-l7", 1.0, 10.0),
        ("turn", "esso-osaka-3m", 0.8, 10.0),
        ("zig", "kvlcc2-l7", 0.0, 0.0),
        ("stop", "esso-osaka-3m", 1.0, 10.0),
        ("fixed", "kvlcc2-l7", 1.0, 10.0),
    ] {
        s.create(CreateShip {
            id: Some(id.into()),
            model: model.into(),
            speed_mps: Some(speed),
            rps: Some(rps),
            ..Default::default()
        })
        .unwrap();
    }
    s.set_environment(EnvironmentSpec {
        wind_speed_mps: 8.0,
        wind_from_deg: 200.0,
        current_speed_mps: 0.1,
        current_toward_deg: 90.0,
        ..Default::default()
    })
    .unwrap();
    let mut frames = Vec::new();
    for t in 0..600u64 {
        match t {
            2 => {
                s.engage("ap", 40.0, Some(11.0), OrderSource::Http, true)
                    .unwrap();
                let turning = client_proto::ManoeuvreSpec::Turning {
                    rudder_deg: 20.0,
                    rps: None,
                    approach: client_proto::Approach::Current,
                };
                s.start_manoeuvre("turn", turning, "test").unwrap();
                let zigzag = client_proto::ManoeuvreSpec::Zigzag {
                    rudder_deg: 10.0,
                    heading_deg: 10.0,
                    first: client_proto::FirstSide::Port,
                    rps: None,
                    approach: client_proto::Approach::Steady,
                };
                s.start_manoeuvre("zig", zigzag, "test").unwrap();
                s.helm("fixed", rudder(5.0), OrderSource::Http, true)
                    .unwrap();
            }
            40 => {
                let stopping = client_proto::ManoeuvreSpec::Stopping {
                    rps: None,
                    rps_astern: None,
                    approach: client_proto::Approach::Current,
                };
                s.start_manoeuvre("stop", stopping, "test").unwrap();
            }
            120 => {
                s.update_clock(
                    &client_proto::SimUpdate {
                        time_scale: Some(3.0),
                        ..Default::default()
                    },
                    "test",
                )
                .unwrap();
                s.place(
                    "fixed".into(),
                    client_proto::PlaceShip {
                        heading_deg: Some(270.0),
                        speed_mps: Some(0.5),
                        ..Default::default()
                    },
                    "test".into(),
                )
                .unwrap();
            }
            300 => {
                // A helm order ends the turning circle; the autopilot takes a new heading.
                s.helm("turn", rudder(0.0), OrderSource::Http, true)
                    .unwrap();
                s.engage("ap", 350.0, None, OrderSource::Http, true)
                    .unwrap();
            }
            _ => {}
        }
        frames.push(recorded(&s.advance(t, false)));
    }
    // How the manoeuvres ended (the turning circle cancelled, the others with results).
    for (ship, mid) in [("turn", "m1"), ("zig", "m2"), ("stop", "m3")] {
        let status = s.manoeuvre(ship, mid, None).unwrap();
        frames.push(serde_json::to_string(&status).unwrap());
    }
    let mut digest: u64 = 0xcbf2_9ce4_8422_2325;
    for byte in frames.iter().flat_map(|f| f.bytes()) {
        digest = (digest ^ u64::from(byte)).wrapping_mul(0x0100_0000_01b3);
    }
    (frames, digest)
}

fn rudder(deg: f64) -> HelmOrder {
    HelmOrder {
        rudder_deg: Some(deg),
        rps: None,
    }
}

#[test]
fn a_training_run_with_pilots_reproduces_bit_for_bit() {
    let (first, digest) = training_run();
    let (second, again) = training_run();
    eprintln!(
        "training run digest {digest:016x} over {} frames",
        first.len()
    );
    // The run must exercise what it claims to: every pilot gave orders, the clock changed.
    let all = first.concat();
    for needle in [
        "\"manoeuvre_started\"",
        "\"autopilot\"",
        "\"place_ship\"",
        "\"time_scale\"",
        "\"source\":\"scenario\"",
        "\"engaged\":true",
        "\"state\":\"cancelled\"",
        "\"state\":\"done\"",
    ] {
        assert!(all.contains(needle), "the run never recorded {needle}");
    }
    assert_eq!(first.len(), second.len());
    for (i, (a, b)) in first.iter().zip(&second).enumerate() {
        assert_eq!(a, b, "frame {i} differs between two identical runs");
    }
    assert_eq!(digest, again);
}

/// A live steady approach in wind orders the check helm of the steady run on the ship's
/// heading, settles on it and starts the manoeuvre from there.
#[test]
fn a_live_steady_approach_in_wind_holds_the_check_helm() {
    let mut s = session();
    s.create(CreateShip {
        id: Some("w".into()),
        model: "kvlcc2-l7".into(),
        speed_mps: Some(1.14),
        rps: Some(11.8516),
        ..Default::default()
    })
    .unwrap();
    // 15 m/s from 040° at full scale, Froude-scaled to the 7 m model.
    s.set_environment(EnvironmentSpec {
        wind_speed_mps: 15.0 * (7.0f64 / 320.0).sqrt(),
        wind_from_deg: 40.0,
        ..Default::default()
    })
    .unwrap();
    s.advance(0, false);
    let turning = client_proto::ManoeuvreSpec::Turning {
        rudder_deg: 35.0,
        rps: None,
        approach: client_proto::Approach::Steady,
    };
    let mid = s.start_manoeuvre("w", turning, "test").unwrap().id;
    let first = s.advance(1, false);
    let check = first
        .helm
        .iter()
        .find_map(|h| h.order.rudder_deg)
        .expect("the approach's orders are recorded");
    // The same check helm as the offline approach (heading 000°, the wind on the
    // starboard bow): a little port rudder.
    assert!(check < 0.0 && check > -1.0, "check helm {check}");
    let mut t = 2;
    let status = loop {
        s.advance(t, false);
        let status = s.manoeuvre("w", &mid, None).unwrap();
        if status.state != client_proto::ManoeuvreState::Approach {
            break status;
        }
        assert!(t < 20_000, "still approaching after {t} ticks");
        t += 1;
    };
    assert_eq!(
        status.state,
        client_proto::ManoeuvreState::Running,
        "{status:?}"
    );
    while s.manoeuvre("w", &mid, None).unwrap().state == client_proto::ManoeuvreState::Running {
        s.advance(t, false);
        t += 1;
        assert!(t < 100_000);
    }
    let done = s.manoeuvre("w", &mid, None).unwrap();
    let result = done.result.expect("a turning circle's figures");
    assert_eq!(result["approach_steady"], true, "{result}");
    assert!(
        result["approach_drift_deg"].as_f64().unwrap() > 0.0,
        "{result}"
    );
    let helm = result["approach_rudder_deg"].as_f64().unwrap();
    assert!((helm - check).abs() < 1e-3, "{result}");
}

/// Frames written over the states of earlier ones (as the tick loop recycles them) are
/// the frames a session makes afresh, bit for bit, while ships come and go (so that
/// the ids move between slots and the vector grows and shrinks) and an autopilot
/// engages.
#[test]
fn recycled_frames_are_the_frames_made_afresh() {
    let script = |s: &mut Session, tick: u64| match tick {
        0 => {
            for id in ["m", "c", "x"] {
                s.create(CreateShip {
                    speed_mps: Some(1.0),
                    ..ship(id)
                })
                .unwrap();
            }
        }
        3 => {
            // Sorts first: every slot's id changes.
            s.create(ship("a")).unwrap();
            s.engage("m", 45.0, Some(0.5), OrderSource::Http, true)
                .unwrap();
        }
        6 => s.remove("c").unwrap(),
        8 => {
            s.remove("a").unwrap();
            s.remove("x").unwrap();
        }
        10 => {
            s.create(CreateShip {
                model: "kvlcc2".into(),
                ..ship("z-longer-than-the-others")
            })
            .unwrap();
        }
        _ => {}
    };
    let (mut fresh, mut recycled) = (session(), session());
    let mut spare: Vec<(Vec<ShipState>, Option<crate::sim::frame::Names>)> = Vec::new();
    // The frames' names: the same exactly while the ids are (and never across sessions).
    let ids = |f: &TickFrame| f.states.iter().map(|s| s.id.clone()).collect::<Vec<_>>();
    let mut last: Option<(Option<crate::sim::frame::Names>, Vec<String>)> = None;
    let (mut kept, mut changed) = (0, 0);
    for tick in 0..14 {
        script(&mut fresh, tick);
        script(&mut recycled, tick);
        let want = fresh.advance(tick, false);
        if let Some((states, names)) = spare.pop() {
            recycled.recycle(states, names);
        }
        let got = recycled.advance(tick, false);
        assert!(
            got.names.is_some() && !got.same_names(want.names),
            "tick {tick}"
        );
        if let Some((seen, seen_ids)) = &last {
            if got.same_names(*seen) {
                assert_eq!(&ids(&got), seen_ids, "tick {tick}");
                kept += 1;
            } else {
                changed += 1;
            }
        }
        last = Some((got.names, ids(&got)));
        let bits = |f: &TickFrame| serde_json::to_string(&f.states).unwrap();
        assert_eq!(bits(&got), bits(&want), "tick {tick}");
        assert_eq!(got.states, want.states, "tick {tick}");
        // Two frames in flight, as with a sink one frame behind.
        spare.insert(0, (got.states, got.names));
    }
    // Ticks 3, 6, 8 and 10 change the ships (the frame after each shows the change).
    assert_eq!((kept, changed), (9, 4));
    let last = recycled.advance(99, false);
    assert_eq!(
        last.states
            .iter()
            .map(|s| s.id.as_str())
            .collect::<Vec<_>>(),
        ["m", "z-longer-than-the-others"]
    );
    assert_eq!(last.states[1].model, "kvlcc2");
    assert!(last.states[0].autopilot.engaged);
}
