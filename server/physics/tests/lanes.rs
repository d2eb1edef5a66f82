//! The batched lane code: a ship's trajectory is the same bits whatever its company (alone,
//! in any lane, at any index of any fleet, with any thread count, stepped one step per call
//! or many), and the lane code reproduces the scalar reference to the last few bits.

use std::sync::Arc;

use wheelhouse_physics::current::CurrentGrid;
use wheelhouse_physics::reference;
use wheelhouse_physics::spec::{Family, GammaRule, SlipForm};
use wheelhouse_physics::{
    rk4_step, step_fleet, step_fleet_in, Controls, Environment, EnvironmentField, EnvironmentSpec,
    Fleet, ShipModel, ShipSpec, ShipState, DEFAULT_DT_S,
};

const PRESETS: [&str; 4] = [
    include_str!("../../../config/ships/esso-osaka-3m.toml"),
    include_str!("../../../config/ships/esso-osaka.toml"),
    include_str!("../../../config/ships/kvlcc2-l7.toml"),
    include_str!("../../../config/ships/kvlcc2.toml"),
];

fn spec(i: usize) -> ShipSpec {
    toml::from_str(PRESETS[i]).expect("preset parses")
}

fn model(spec: ShipSpec) -> Arc<ShipModel> {
    Arc::new(ShipModel::new(spec).expect("valid"))
}

/// The four presets, and the paper model with every switch of its ship file turned the
/// other way, and one without windage.
fn models() -> Vec<Arc<ShipModel>> {
    let mut out: Vec<_> = (0..4).map(|i| model(spec(i))).collect();
    let mut s = spec(0);
    s.id = "esso-switched".into();
    if let Family::Paper(c) = &mut s.hydro {
        c.slip = SlipForm::PropellerInflow;
        c.gamma_rule = GammaRule::InflowSign;
    }
    out.push(model(s));
    let mut s = spec(0);
    s.id = "esso-literal".into();
    if let Family::Paper(c) = &mut s.hydro {
        c.rudder_inflow_u2 = false;
    }
    out.push(model(s));
    let mut s = spec(2);
    s.id = "kvlcc2-bare".into();
    s.windage = None;
    out.push(model(s));
    out
}

/// A ship under way at its approach revolutions, varied by `k` so neighbours differ.
fn start(m: &ShipModel, k: usize) -> (ShipState, Controls) {
    let rps = m.spec.approach.rps;
    let u = wheelhouse_physics::equilibrium::steady_surge_speed(m, rps);
    let f = 1.0 - 0.07 * (k % 5) as f64;
    (
        ShipState {
            x_m: 10.0 * k as f64,
            y_m: -3.0 * k as f64,
            psi_rad: 0.3 * k as f64,
            u_mps: f * u,
            v_mps: 0.01 * u * (k % 3) as f64,
            rps: rps * f,
            ..ShipState::default()
        },
        Controls {
            rudder_order_rad: (5.0 * (k % 7) as f64 - 15.0).to_radians(),
            rps_order: rps,
        },
    )
}

/// The target's orders at step `k`: hard over, reversed, midships, an engine change.
fn orders(m: &ShipModel, k: usize) -> Controls {
    let rps = m.spec.approach.rps;
    let (rudder, n) = match (k / 150) % 4 {
        0 => (35.0, rps),
        1 => (-20.0, rps),
        2 => (0.0, 0.5 * rps),
        _ => (10.0, -0.5 * rps),
    };
    Controls {
        rudder_order_rad: f64::to_radians(rudder),
        rps_order: n,
    }
}

fn windy() -> Environment {
    Environment {
        current_north_mps: 0.3,
        current_east_mps: -0.2,
        wind_north_mps: -8.0,
        wind_east_mps: 5.0,
    }
}

fn bits(s: &ShipState) -> [u64; 8] {
    s.bits()
}

/// The target alone, with `rk4_step`, for `steps` steps.
fn alone(m: &ShipModel, env: &Environment, steps: usize) -> Vec<[u64; 8]> {
    let (mut s, _) = start(m, 0);
    (0..steps)
        .map(|k| {
            s = rk4_step(m, &s, &orders(m, k), env, DEFAULT_DT_S).expect("finite");
            bits(&s)
        })
        .collect()
}

#[test]
fn a_ship_alone_and_in_any_lane_of_any_fleet_gives_the_same_bits() {
    const STEPS: usize = 1000;
    let all = models();
    for env in [Environment::CALM, windy()] {
        for target in [&all[0], &all[2], &all[4]] {
            let expected = alone(target, &env, STEPS);
            for size in 1..=9 {
                for pos in 0..size {
                    let mut fleet = Fleet::default();
                    for i in 0..size {
                        if i == pos {
                            let (s, c) = start(target, 0);
                            fleet.push(target.clone(), s, c);
                        } else {
                            // Same-family and other-family neighbours, the target's own
                            // model among them, so groups are both broadcast and gathered.
                            let m = all[(i * 3 + size) % all.len()].clone();
                            let (s, c) = start(&m, i + 1);
                            fleet.push(m, s, c);
                        }
                    }
                    for (k, want) in expected.iter().enumerate() {
                        fleet.controls[pos] = orders(target, k);
                        let stats = step_fleet(&mut fleet, &env, DEFAULT_DT_S, 1, 1);
                        assert!(stats.newly_frozen.is_empty());
                        assert_eq!(
                            &bits(&fleet.states[pos]),
                            want,
                            "{} at {pos} of {size}, step {k}",
                            target.id()
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn thread_count_chunking_and_steps_per_call_do_not_change_a_bit() {
    let all = models();
    let n = 2 * 512 + 37;
    let make = || {
        let mut fleet = Fleet::default();
        for i in 0..n {
            let m = all[(i * 5) % all.len()].clone();
            let (s, c) = start(&m, i);
            fleet.push(m, s, c);
        }
        fleet
    };
    let env = windy();
    let mut one = make();
    for _ in 0..40 {
        step_fleet(&mut one, &env, DEFAULT_DT_S, 1, 1);
    }
    for threads in [2, 3] {
        let mut many = make();
        for _ in 0..4 {
            step_fleet(&mut many, &env, DEFAULT_DT_S, 10, threads);
        }
        for i in 0..n {
            assert_eq!(
                bits(&one.states[i]),
                bits(&many.states[i]),
                "ship {i}, {threads} threads"
            );
        }
    }
    // And each ship as the single-ship path integrates it.
    for i in [0, 1, 511, 512, 513, 1023, n - 1] {
        let (mut s, c) = start(&one.models[i], i);
        for _ in 0..40 {
            s = rk4_step(&one.models[i], &s, &c, &env, DEFAULT_DT_S).unwrap();
        }
        assert_eq!(bits(&s), bits(&one.states[i]), "ship {i}");
    }
}

#[test]
fn a_field_with_a_current_grid_and_gusts_samples_each_lane_at_its_own_position() {
    let grid = CurrentGrid {
        origin_north_m: -500.0,
        origin_east_m: -500.0,
        spacing_m: 250.0,
        rows: 5,
        cols: 5,
        north_mps: (0..25).map(|k| 0.05 * (k % 7) as f64).collect(),
        east_mps: (0..25).map(|k| -0.04 * (k % 5) as f64).collect(),
    };
    let field = EnvironmentField::new(EnvironmentSpec {
        wind_speed_mps: 12.0,
        wind_from_deg: 300.0,
        gust: Some(Default::default()),
        current_speed_mps: 0.4,
        current_toward_deg: 80.0,
        current_grid: Some(grid),
    });
    let all = models();
    let mut fleet = Fleet::default();
    for i in 0..7 {
        let m = all[i % all.len()].clone();
        let (s, c) = start(&m, i);
        fleet.push(m, s, c);
    }
    let steps = 200;
    step_fleet_in(&mut fleet, &field, 3.0, DEFAULT_DT_S, steps, 1, &[]);
    for i in 0..7 {
        let m = &fleet.models[i];
        let (mut s, c) = start(m, i);
        for k in 0..steps {
            let env = field.at(field.wind_at(3.0 + k as f64 * DEFAULT_DT_S), s.x_m, s.y_m);
            s = rk4_step(m, &s, &c, &env, DEFAULT_DT_S).unwrap();
        }
        assert_eq!(bits(&s), bits(&fleet.states[i]), "ship {i}");
    }
}

#[test]
fn skipped_ships_are_untouched_and_the_others_step_as_if_alone() {
    let field = EnvironmentField::new(EnvironmentSpec {
        wind_speed_mps: 8.0,
        wind_from_deg: 40.0,
        ..Default::default()
    });
    let all = models();
    let make = || {
        let mut fleet = Fleet::default();
        for i in 0..9 {
            let m = all[i % all.len()].clone();
            let (s, c) = start(&m, i);
            fleet.push(m, s, c);
        }
        fleet
    };
    let skip: Vec<bool> = (0..9).map(|i| i % 3 == 1).collect();
    let mut masked = make();
    let before = masked.states.clone();
    let stats = step_fleet_in(&mut masked, &field, 1.0, DEFAULT_DT_S, 20, 2, &skip);
    assert!(stats.newly_frozen.is_empty());
    let mut whole = make();
    step_fleet_in(&mut whole, &field, 1.0, DEFAULT_DT_S, 20, 1, &[]);
    for i in 0..9 {
        if skip[i] {
            assert_eq!(
                bits(&masked.states[i]),
                bits(&before[i]),
                "skipped ship {i}"
            );
            assert!(!masked.frozen[i]);
        } else {
            assert_eq!(bits(&masked.states[i]), bits(&whole.states[i]), "ship {i}");
            assert_ne!(bits(&masked.states[i]), bits(&before[i]), "ship {i} moved");
        }
    }
}

#[test]
fn a_ship_that_blows_up_is_frozen_and_its_lane_mates_do_not_notice() {
    let all = models();
    let make = |bad: bool| {
        let mut fleet = Fleet::default();
        for i in 0..4 {
            let m = all[0].clone();
            let (s, mut c) = start(&m, i);
            if bad && i == 1 {
                c.rps_order = f64::NAN;
            }
            fleet.push(m, s, c);
        }
        fleet
    };
    let (mut good, mut mixed) = (make(false), make(true));
    let before = mixed.states[1];
    step_fleet(&mut good, &Environment::CALM, DEFAULT_DT_S, 50, 1);
    let stats = step_fleet(&mut mixed, &Environment::CALM, DEFAULT_DT_S, 50, 1);
    assert_eq!(stats.newly_frozen, vec![1]);
    assert!(mixed.frozen[1] && !mixed.frozen[0]);
    assert_eq!(bits(&mixed.states[1]), bits(&before));
    for i in [0, 2, 3] {
        assert_eq!(bits(&good.states[i]), bits(&mixed.states[i]), "ship {i}");
    }
}

#[test]
fn the_lane_code_reproduces_the_scalar_reference() {
    // Forces and derivatives over a grid of states, both models, every switch, ahead,
    // astern, at rest, reversed revolutions, with and without wind and current.
    for m in models() {
        let l = m.length_m();
        let u0 = wheelhouse_physics::equilibrium::steady_surge_speed(&m, m.spec.approach.rps);
        let n0 = m.spec.approach.rps;
        let mut checked = 0;
        for u in [-0.6 * u0, -1e-3 * u0, 0.0, 0.1 * u0, u0] {
            for v in [-0.3 * u0, 0.0, 0.05 * u0] {
                for r in [-0.5 * u0 / l, 0.0, 0.2 * u0 / l, 3.0 * u0 / l] {
                    for d in [-35f64, -5.0, 0.0, 20.0] {
                        for n in [-0.7 * n0, 0.0, 0.3 * n0, n0] {
                            let a = m.forces(u, v, r, d.to_radians(), n);
                            let b = m.scalar_forces(u, v, r, d.to_radians(), n);
                            let scale = 1.0 + b.x.abs() + b.y.abs() + b.n.abs() / l;
                            for (p, q) in [(a.x, b.x), (a.y, b.y), (a.n / l, b.n / l)] {
                                assert!(
                                    (p - q).abs() <= 1e-12 * scale,
                                    "{} u={u} v={v} r={r} δ={d} n={n}: {a:?} vs {b:?}",
                                    m.id()
                                );
                            }
                            for env in [Environment::CALM, windy()] {
                                let s = [1.0, 2.0, 0.7, u, v, r];
                                let k = m.derivatives(&s, d.to_radians(), n, &env);
                                let h = libm::sincos(s[2]);
                                let helm =
                                    wheelhouse_physics::kinematics::Helm::new(d.to_radians());
                                let e = m.scalar_derivatives_at(&s, h, &helm, n, &env);
                                for i in 0..6 {
                                    assert!(
                                        (k[i] - e[i]).abs() <= 1e-12 * (1.0 + e[i].abs()),
                                        "{} {i}: {k:?} vs {e:?}",
                                        m.id()
                                    );
                                }
                            }
                            checked += 1;
                        }
                    }
                }
            }
        }
        assert_eq!(checked, 5 * 3 * 4 * 4 * 4);
    }
}

#[test]
fn a_full_turn_follows_the_scalar_trajectory_to_a_micrometre_per_ship_length() {
    // 600 s of a 35° turn and back, every model, calm and windy: the lane code and the
    // scalar reference stay together far below any figure the validation quotes. (Not
    // the literal print of the paper's u_R², which diverges in this sequence in both codes:
    // its forces are checked above.)
    for m in models().into_iter().filter(|m| m.id() != "esso-literal") {
        for env in [Environment::CALM, windy()] {
            let (mut a, _) = start(&m, 0);
            let mut b = a;
            let steps = (600.0 / DEFAULT_DT_S) as usize;
            let mut worst: f64 = 0.0;
            for k in 0..steps {
                let c = orders(&m, k);
                let (p, q) = (
                    rk4_step(&m, &a, &c, &env, DEFAULT_DT_S),
                    reference::rk4_step(&m, &b, &c, &env, DEFAULT_DT_S),
                );
                match (p, q) {
                    (Ok(p), Ok(q)) => (a, b) = (p, q),
                    (p, q) => panic!("{} step {k}: {p:?} vs {q:?} from {a:?}", m.id()),
                }
                worst = worst.max((a.x_m - b.x_m).hypot(a.y_m - b.y_m));
            }
            assert!(worst < 1e-6 * m.length_m(), "{}: {worst} m apart", m.id());
            println!("{}: at most {worst:.3e} m (L = {})", m.id(), m.length_m());
        }
    }
}

/// An external force (a bank, a passing ship) acts on its own lane only: a fleet where one
/// ship has one steps every other ship exactly as without it, and that ship exactly as
/// `rk4_step_with` alone; a sway force to starboard sets it to starboard.
#[test]
fn an_external_force_acts_on_its_own_ship_only_and_alone_gives_the_same_bits() {
    use wheelhouse_physics::{rk4_step_with, ExternalForce};
    let ms = models();
    let kvlcc2 = &ms[3];
    let push = ExternalForce {
        x_n: -2.0e4,
        y_n: 3.0e5,
        n_nm: -4.0e7,
    };
    let mut with = Fleet::default();
    let mut without = Fleet::default();
    for k in 0..9 {
        let m = &ms[k % ms.len()];
        let (s, c) = start(m, k);
        with.push(m.clone(), s, c);
        without.push(m.clone(), s, c);
    }
    let target = 3; // a kvlcc2, in one lane group with the other MMG-standard ships
    assert!(Arc::ptr_eq(&with.models[target], kvlcc2));
    with.external[target] = push;
    let env = windy();
    let (mut alone, c) = start(kvlcc2, target);
    let steps = 40;
    step_fleet(&mut with, &env, DEFAULT_DT_S, steps, 1);
    step_fleet(&mut without, &env, DEFAULT_DT_S, steps, 1);
    for _ in 0..steps {
        alone = rk4_step_with(kvlcc2, &alone, &c, &env, &push, DEFAULT_DT_S).expect("finite");
    }
    for k in 0..with.len() {
        if k == target {
            assert_eq!(bits(&with.states[k]), bits(&alone));
            assert_ne!(bits(&with.states[k]), bits(&without.states[k]));
        } else {
            assert_eq!(bits(&with.states[k]), bits(&without.states[k]), "ship {k}");
        }
    }
    // In the ship's own axes the push is to starboard: it sways more to starboard.
    assert!(with.states[target].v_mps > without.states[target].v_mps);
    // A zero force is no force, bit for bit, through the lone step too.
    let (s, c) = start(kvlcc2, 1);
    let a = rk4_step(kvlcc2, &s, &c, &env, DEFAULT_DT_S).unwrap();
    let b = rk4_step_with(kvlcc2, &s, &c, &env, &ExternalForce::ZERO, DEFAULT_DT_S).unwrap();
    assert_eq!(bits(&a), bits(&b));
}
