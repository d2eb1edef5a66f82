//! The physics pinned against docs/physics.md §8 and against its own invariants:
//! every published figure, mirror symmetry, Froude similarity, step convergence,
//! behaviour at rest, astern and with reversed revolutions, and determinism.

use std::sync::Arc;

use wheelhouse::manoeuvre::drive::{stopping, turning, zigzag};
use wheelhouse::manoeuvre::turning::TurningResult;
use wheelhouse::manoeuvre::zigzag::Side;
use wheelhouse::manoeuvre::Conditions;
use wheelhouse::physics::equilibrium::steady_surge_speed;
use wheelhouse::physics::spec::Family;
use wheelhouse::physics::{
    rk4_step, step_fleet, Controls, Environment, Fleet, ShipModel, ShipState, DEFAULT_DT_S,
};
use wheelhouse::ships::ShipRegistry;

fn model(id: &str) -> Arc<ShipModel> {
    ShipRegistry::builtin().get(id).expect("preset exists")
}

fn turn(id: &str, rudder: f64) -> TurningResult {
    turning(model(id), &Conditions::default(), rudder)
        .unwrap()
        .0
}

/// Lengths within 1 % of L (docs/physics.md §8's tolerance).
fn assert_length(what: &str, got_m: f64, expected_l: f64, l: f64) {
    let got_l = got_m / l;
    assert!(
        (got_l - expected_l).abs() <= 0.01,
        "{what}: {got_l:.4} L, expected {expected_l} L"
    );
}

fn assert_angle(what: &str, got: f64, expected: f64) {
    assert!(
        (got - expected).abs() <= 0.3,
        "{what}: {got:.3}°, expected {expected}°"
    );
}

#[test]
fn esso_osaka_speed_test_matches_the_table() {
    let m = model("esso-osaka-3m");
    let table = [
        (5.0, 0.17781),
        (8.0, 0.28450),
        (10.0, 0.35563),
        (12.0, 0.42675),
        (15.0, 0.53344),
        (16.67, 0.59283),
        (20.0, 0.71126),
    ];
    for (n, u) in table {
        let got = steady_surge_speed(&m, n);
        assert!(
            (got - u).abs() < 6e-6,
            "n = {n}: {got:.6} m/s, expected {u}"
        );
        // J = 0.22396 at every n: u(1 − w_P0)/(nD).
        let j = got * (1.0 - 0.471) / (n * 0.084);
        assert!((j - 0.22396).abs() < 1e-5, "J = {j}");
    }
}

#[test]
fn esso_osaka_35_degree_turn() {
    let r = turn("esso-osaka-3m", 35.0);
    let l = r.length_m;
    assert!((r.approach_speed_mps - 0.35563).abs() < 1e-5);
    assert!((r.advance_m - 8.254).abs() <= 0.01 * l);
    assert_length("advance", r.advance_m, 2.7512, l);
    assert_length("transfer", r.transfer_m, 1.1568, l);
    assert_length("tactical diameter", r.tactical_diameter_m, 2.6974, l);
    assert!(
        (r.steady_speed_ratio - 0.409).abs() < 0.002,
        "{}",
        r.steady_speed_ratio
    );
    assert!((r.time_to_90_s - 32.19).abs() < 0.05, "{}", r.time_to_90_s);
    assert!(r.imo.iter().all(|c| c.pass));
}

#[test]
fn esso_osaka_port_turn_is_the_notes_figure() {
    // docs/physics.md §3 h (computed there with the same resolution): 2.69 / 1.11 / 2.56 L.
    let r = turn("esso-osaka-3m", -35.0);
    assert_length("advance", r.advance_m, 2.69, r.length_m);
    assert_length("transfer", r.transfer_m, 1.11, r.length_m);
    assert_length("tactical diameter", r.tactical_diameter_m, 2.56, r.length_m);
}

#[test]
fn esso_osaka_10_10_zigzag() {
    let (z, _) = zigzag(
        model("esso-osaka-3m"),
        &Conditions::default(),
        10.0,
        10.0,
        Side::Starboard,
    )
    .unwrap();
    assert_angle("first overshoot", z.first_overshoot_deg, 3.69);
    assert_angle("second overshoot", z.second_overshoot_deg, 6.59);
    assert!((z.initial_turning_time_s - 14.72).abs() < 0.05);
}

#[test]
fn esso_osaka_20_20_zigzag_is_the_notes_figure() {
    // docs/physics.md §3 h: 7.6° / 9.9°.
    let (z, _) = zigzag(
        model("esso-osaka-3m"),
        &Conditions::default(),
        20.0,
        20.0,
        Side::Starboard,
    )
    .unwrap();
    assert_angle("first overshoot", z.first_overshoot_deg, 7.6);
    assert_angle("second overshoot", z.second_overshoot_deg, 9.9);
}

#[test]
fn kvlcc2_35_degree_turn() {
    let r = turn("kvlcc2-l7", 35.0);
    let l = r.length_m;
    assert!(
        (r.approach_speed_mps - 1.179).abs() < 1e-4,
        "{}",
        r.approach_speed_mps
    );
    assert!((r.advance_m - 21.566).abs() <= 0.01 * l);
    assert_length("advance", r.advance_m, 3.0808, l);
    assert_length("transfer", r.transfer_m, 1.3315, l);
    assert_length("tactical diameter", r.tactical_diameter_m, 3.1183, l);
    assert!((r.time_to_90_s - 25.81).abs() < 0.05, "{}", r.time_to_90_s);
    // docs/physics.md §4.5: steady U/U0 0.38, port turn 3.09 / 1.33 / 3.10 L.
    assert!((r.steady_speed_ratio - 0.38).abs() < 0.01);
    let p = turn("kvlcc2-l7", -35.0);
    assert_length("port advance", p.advance_m, 3.09, l);
    assert_length("port transfer", p.transfer_m, 1.33, l);
    assert_length("port tactical diameter", p.tactical_diameter_m, 3.10, l);
}

#[test]
fn kvlcc2_zigzags() {
    let cond = Conditions::default();
    let (z, _) = zigzag(model("kvlcc2-l7"), &cond, 10.0, 10.0, Side::Starboard).unwrap();
    assert_angle("first overshoot", z.first_overshoot_deg, 4.95);
    assert_angle("second overshoot", z.second_overshoot_deg, 13.60);
    assert!((z.initial_turning_time_s - 10.60).abs() < 0.05);
    // docs/physics.md §4.5: 7.0° / 8.8° starting to port; 20/20: 10.5°/15.7° and 13.6°/11.6°.
    let (z, _) = zigzag(model("kvlcc2-l7"), &cond, 10.0, 10.0, Side::Port).unwrap();
    assert_angle("port first overshoot", z.first_overshoot_deg, 7.0);
    assert_angle("port second overshoot", z.second_overshoot_deg, 8.8);
    let (z, _) = zigzag(model("kvlcc2-l7"), &cond, 20.0, 20.0, Side::Starboard).unwrap();
    assert_angle("20/20 first", z.first_overshoot_deg, 10.5);
    assert_angle("20/20 second", z.second_overshoot_deg, 15.7);
    let (z, _) = zigzag(model("kvlcc2-l7"), &cond, 20.0, 20.0, Side::Port).unwrap();
    assert_angle("20/20 port first", z.first_overshoot_deg, 13.6);
    assert_angle("20/20 port second", z.second_overshoot_deg, 11.6);
}

#[test]
fn full_scale_ships_give_the_models_figures_in_lengths() {
    // The Esso Osaka is scaled exactly from the model (only the rudder rate is rounded);
    // the full-scale KVLCC2 uses its published particulars, which are not exactly the
    // model's × 45.714 (draught 20.8 m against 21.03 m, x_G 11.2 m against 11.43 m).
    for (full, scale_model, tol) in [
        ("esso-osaka", "esso-osaka-3m", 0.001),
        ("kvlcc2", "kvlcc2-l7", 0.02),
    ] {
        for rudder in [35.0, -35.0] {
            let a = turn(full, rudder);
            let b = turn(scale_model, rudder);
            for (what, x, y) in [
                (
                    "advance",
                    a.advance_m / a.length_m,
                    b.advance_m / b.length_m,
                ),
                (
                    "transfer",
                    a.transfer_m / a.length_m,
                    b.transfer_m / b.length_m,
                ),
                (
                    "tactical diameter",
                    a.tactical_diameter_m / a.length_m,
                    b.tactical_diameter_m / b.length_m,
                ),
            ] {
                assert!(
                    (x - y).abs() < tol,
                    "{full} vs {scale_model} {what}: {x} vs {y}"
                );
            }
        }
    }
}

#[test]
fn steady_turning_diameter_does_not_depend_on_revolutions() {
    for (id, revs) in [
        ("esso-osaka-3m", [8.0, 10.0, 14.0]),
        ("kvlcc2-l7", [9.0, 11.8516, 15.0]),
    ] {
        let d: Vec<f64> = revs
            .iter()
            .map(|&n| {
                let cond = Conditions {
                    rps: Some(n),
                    ..Conditions::default()
                };
                let (r, _) = turning(model(id), &cond, 35.0).unwrap();
                r.steady_turning_diameter_m / r.length_m
            })
            .collect();
        for x in &d {
            assert!((x - d[0]).abs() < 0.005, "{id}: {d:?}");
        }
    }
}

/// A copy of a preset with its port/starboard asymmetries removed.
fn symmetric(id: &str) -> Arc<ShipModel> {
    let mut spec = model(id).spec.clone();
    match &mut spec.hydro {
        Family::Paper(c) => {
            c.gamma_port = 0.21;
            c.gamma_stbd = 0.21;
        }
        Family::MmgStandard(c) => {
            c.gamma_r_minus = 0.5;
            c.gamma_r_plus = 0.5;
            c.c_2_minus = 1.3;
            c.c_2_plus = 1.3;
        }
    }
    Arc::new(ShipModel::new(spec).unwrap())
}

#[test]
fn symmetric_hulls_turn_as_mirror_images() {
    for id in ["esso-osaka-3m", "kvlcc2-l7"] {
        let m = symmetric(id);
        let cond = Conditions::default();
        let (s, _) = turning(m.clone(), &cond, 35.0).unwrap();
        let (p, _) = turning(m.clone(), &cond, -35.0).unwrap();
        let l = s.length_m;
        assert!((s.advance_m - p.advance_m).abs() < 1e-9 * l, "{id}");
        assert!((s.transfer_m - p.transfer_m).abs() < 1e-9 * l, "{id}");
        assert!(
            (s.tactical_diameter_m - p.tactical_diameter_m).abs() < 1e-9 * l,
            "{id}"
        );
        let (zs, _) = zigzag(m.clone(), &cond, 10.0, 10.0, Side::Starboard).unwrap();
        let (zp, _) = zigzag(m, &cond, 10.0, 10.0, Side::Port).unwrap();
        assert!(
            (zs.first_overshoot_deg - zp.first_overshoot_deg).abs() < 1e-9,
            "{id}"
        );
    }
}

#[test]
fn halving_the_step_changes_the_turning_circle_by_under_a_thousandth_of_l() {
    for id in ["esso-osaka-3m", "esso-osaka", "kvlcc2-l7", "kvlcc2"] {
        let coarse = turn(id, 35.0);
        let cond = Conditions {
            dt_s: DEFAULT_DT_S / 2.0,
            ..Conditions::default()
        };
        let (fine, _) = turning(model(id), &cond, 35.0).unwrap();
        let l = coarse.length_m;
        for (what, a, b) in [
            ("advance", coarse.advance_m, fine.advance_m),
            ("transfer", coarse.transfer_m, fine.transfer_m),
            (
                "tactical diameter",
                coarse.tactical_diameter_m,
                fine.tactical_diameter_m,
            ),
        ] {
            assert!((a - b).abs() < 1e-3 * l, "{id} {what}: {a} vs {b}");
        }
    }
}

fn step(m: &ShipModel, s: ShipState, c: Controls, seconds: f64) -> ShipState {
    let mut s = s;
    let steps = (seconds / DEFAULT_DT_S).round() as usize;
    for _ in 0..steps {
        s = rk4_step(m, &s, &c, &Environment::CALM, DEFAULT_DT_S).expect("finite");
    }
    s
}

#[test]
fn at_rest_with_the_engine_stopped_a_ship_stays_exactly_at_rest() {
    for m in ShipRegistry::builtin().models() {
        let c = Controls {
            rudder_order_rad: 35f64.to_radians(),
            rps_order: 0.0,
        };
        let s = step(m, ShipState::default(), c, 60.0);
        assert_eq!((s.x_m, s.y_m, s.psi_rad), (0.0, 0.0, 0.0), "{}", m.id());
        assert_eq!((s.u_mps, s.v_mps, s.r_radps), (0.0, 0.0, 0.0), "{}", m.id());
        assert_eq!(s.rudder_rad, 35f64.to_radians());
    }
}

#[test]
fn from_rest_the_paper_model_accelerates_as_expected() {
    let m = model("esso-osaka-3m");
    let s0 = ShipState {
        rps: 10.0,
        ..ShipState::default()
    };
    let c = Controls {
        rudder_order_rad: 0.0,
        rps_order: 10.0,
    };
    let k = m.derivatives(&[0.0; 6], 0.0, 10.0, &Environment::CALM);
    assert!((k[3] - 0.00487).abs() < 5e-6, "du/dt = {}", k[3]);
    // Smooth: speed rises monotonically, reaching 90 % of 0.3556 m/s after ≈ 114 s.
    let mut s = s0;
    let mut t = 0.0;
    let mut last_u = 0.0;
    while s.u_mps < 0.9 * 0.35563 {
        s = step(&m, s, c, DEFAULT_DT_S);
        t += DEFAULT_DT_S;
        assert!(s.u_mps > last_u, "speed fell at t = {t}");
        last_u = s.u_mps;
        assert!(t < 200.0);
    }
    assert!((t - 114.0).abs() < 2.0, "t90 = {t}");
}

#[test]
fn forces_are_finite_and_sensible_at_low_speed_astern_and_with_reversed_revolutions() {
    for m in ShipRegistry::builtin().models() {
        let id = m.id();
        let l = m.length_m();
        let u0 = steady_surge_speed(m, m.spec.approach.rps);
        let n_ahead = m.spec.approach.rps;
        let n_astern = m.spec.limits.rps_max_astern;
        // Straight astern, engine stopped: resistance opposes the motion, no side force.
        let f = m.forces(-0.5 * u0, 0.0, 0.0, 0.0, 0.0);
        assert!(f.x > 0.0 && f.y == 0.0 && f.n == 0.0, "{id}: {f:?}");
        // Reversed revolutions while going ahead: thrust opposes the motion.
        let f = m.forces(u0, 0.0, 0.0, 0.0, n_astern);
        let resistance = m.forces(u0, 0.0, 0.0, 0.0, 0.0).x;
        assert!(f.x < resistance && f.x < 0.0, "{id}: {f:?}");
        // Going astern with reversed revolutions: astern thrust pushes astern.
        let f = m.forces(-0.1 * u0, 0.0, 0.0, 0.0, n_astern);
        assert!(f.x < 0.0, "{id}: {f:?}");
        // Ahead thrust with no way on: bollard pull ahead.
        assert!(m.forces(0.0, 0.0, 0.0, 0.0, n_ahead).x > 0.0, "{id}");
        // A sweep over every corner of the state space stays finite.
        let speeds = [-u0, -1e-9, 0.0, 1e-9, 0.3 * u0, u0, 2.0 * u0];
        let rates = [-0.5 * u0 / l, -1e-6, 0.0, 1e-6, 0.5 * u0 / l, 5.0 * u0 / l];
        let revs = [
            n_astern,
            -1e-6,
            0.0,
            1e-6,
            n_ahead,
            m.spec.limits.rps_max_ahead,
        ];
        for &u in &speeds {
            for &v in &speeds {
                for &r in &rates {
                    for &n in &revs {
                        for d in [-35f64, 0.0, 35.0] {
                            let f = m.forces(u, v, r, d.to_radians(), n);
                            assert!(
                                f.x.is_finite() && f.y.is_finite() && f.n.is_finite(),
                                "{id}: u={u} v={v} r={r} n={n} δ={d}: {f:?}"
                            );
                        }
                    }
                }
            }
        }
        // Pure rotation at zero speed is damped, not driven.
        let f = m.forces(0.0, 0.0, 0.1 * u0 / l, 0.0, 0.0);
        assert!(f.n < 0.0, "{id}: {f:?}");
    }
}

#[test]
fn thrust_is_continuous_through_zero_revolutions() {
    for m in ShipRegistry::builtin().models() {
        let u = steady_surge_speed(m, m.spec.approach.rps);
        let below = m.forces(u, 0.0, 0.0, 0.1, -1e-9).x;
        let at = m.forces(u, 0.0, 0.0, 0.1, 0.0).x;
        let above = m.forces(u, 0.0, 0.0, 0.1, 1e-9).x;
        let scale = m.forces(u, 0.0, 0.0, 0.0, 0.0).x.abs();
        assert!(
            (below - at).abs() < 1e-6 * scale && (above - at).abs() < 1e-6 * scale,
            "{}",
            m.id()
        );
    }
}

#[test]
fn crash_stops_end_finite_and_swing_only_with_a_reversed_side_force() {
    for m in ShipRegistry::builtin().models() {
        let (r, run) = stopping(m.clone(), &Conditions::default(), None).unwrap();
        assert!(
            r.track_reach_m > 0.0 && r.track_reach_m.is_finite(),
            "{}",
            m.id()
        );
        let side_force = m
            .spec
            .propeller
            .as_ref()
            .is_some_and(|p| p.reversed_side_force.is_some());
        if side_force {
            // A right-handed screw astern: the bow swings to starboard (docs/physics.md §6.5).
            assert!(
                r.heading_change_deg > 10.0 && r.lateral_deviation_m.abs() > 0.01 * r.length_m,
                "{}: heading change {} deg, lateral deviation {} m",
                m.id(),
                r.heading_change_deg,
                r.lateral_deviation_m
            );
        } else {
            // Nothing breaks the symmetry with the rudder amidships.
            assert!(
                r.lateral_deviation_m.abs() < 1e-9 * r.length_m,
                "{}",
                m.id()
            );
        }
        // Within 1e-6 of the approach speed: a ship that swings reaches u = 0 with sway and
        // yaw, where the hull's fore-aft mirror (docs/physics.md §6.4) changes the surge
        // force by a step, so the bisection lands within a step's rounding, not exactly.
        assert!(
            run.state.u_mps.abs() < 1e-6 * r.approach_speed_mps,
            "{}: u {} at the stop",
            m.id(),
            run.state.u_mps
        );
        // Then the ship gathers sternway smoothly under the astern engine.
        let c = run.controls;
        let later = step(m, run.state, c, 60.0);
        assert!(later.u_mps < 0.0 && later.is_finite(), "{}", m.id());
    }
}

#[test]
fn a_ship_is_integrated_the_same_wherever_it_is_in_a_fleet() {
    let reg = ShipRegistry::builtin();
    let subject = reg.get("kvlcc2").unwrap();
    let start = ShipState {
        u_mps: 7.9,
        rps: 1.75,
        ..ShipState::default()
    };
    let controls = Controls {
        rudder_order_rad: 0.3,
        rps_order: 2.0,
    };
    let alone = {
        let mut f = Fleet::default();
        f.push(subject.clone(), start, controls);
        step_fleet(&mut f, &Environment::CALM, DEFAULT_DT_S, 400, 1);
        f.states[0]
    };
    // The same ship at index 1733 of a mixed fleet of 3000, stepped on two threads.
    let mut f = Fleet::default();
    let ids: Vec<&str> = reg.ids().collect();
    for i in 0..3000usize {
        let m = reg.get(ids[i % ids.len()]).unwrap();
        let s = ShipState {
            u_mps: 0.1 * (i % 7) as f64,
            rps: 1.0,
            ..ShipState::default()
        };
        f.push(
            m,
            s,
            Controls {
                rudder_order_rad: -0.2,
                rps_order: 1.0,
            },
        );
    }
    f.models[1733] = subject;
    f.states[1733] = start;
    f.controls[1733] = controls;
    step_fleet(&mut f, &Environment::CALM, DEFAULT_DT_S, 400, 2);
    assert_eq!(f.states[1733], alone);
    assert_eq!(f.states[1733].x_m.to_bits(), alone.x_m.to_bits());
}

#[test]
fn a_non_finite_ship_is_frozen_and_the_others_go_on() {
    let m = model("kvlcc2-l7");
    let mut f = Fleet::default();
    let good = ShipState {
        u_mps: 1.0,
        rps: 11.0,
        ..ShipState::default()
    };
    let c = Controls {
        rudder_order_rad: 0.0,
        rps_order: 11.0,
    };
    f.push(m.clone(), good, c);
    f.push(
        m.clone(),
        ShipState {
            v_mps: f64::NAN,
            ..good
        },
        c,
    );
    f.push(m, good, c);
    let stats = step_fleet(&mut f, &Environment::CALM, DEFAULT_DT_S, 10, 1);
    assert_eq!(stats.newly_frozen, vec![1]);
    assert_eq!(f.frozen, vec![false, true, false]);
    assert!(f.states[0].x_m > 0.0 && f.states[2].x_m > 0.0);
    assert_eq!(f.states[0], f.states[2]);
    // A frozen ship is not stepped again and not reported again.
    let stats = step_fleet(&mut f, &Environment::CALM, DEFAULT_DT_S, 10, 1);
    assert!(stats.newly_frozen.is_empty());
}

#[test]
fn a_uniform_current_carries_a_drifting_ship_at_its_own_velocity() {
    let m = model("kvlcc2-l7");
    let env = Environment {
        current_north_mps: 0.3,
        current_east_mps: -0.4,
        ..Environment::CALM
    };
    let mut s = ShipState::default();
    let c = Controls::default();
    for _ in 0..200 {
        s = rk4_step(&m, &s, &c, &env, DEFAULT_DT_S).unwrap();
    }
    assert!(
        (s.x_m - 3.0).abs() < 1e-9 && (s.y_m + 4.0).abs() < 1e-9,
        "{s:?}"
    );
    assert_eq!((s.u_mps, s.v_mps), (0.0, 0.0));
}
