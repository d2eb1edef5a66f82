use super::*;
use crate::shallow_water::in_depth;
use crate::{ShipModel, ShipSpec};

const RHO: f64 = 1025.0;
const KNOT: f64 = 1852.0 / 3600.0;

fn kvlcc2_spec() -> ShipSpec {
    toml::from_str(include_str!("../../../../config/ships/kvlcc2.toml")).unwrap()
}

fn kvlcc2_at(u: f64) -> BankShip {
    BankShip {
        length_m: 320.0,
        beam_m: 58.0,
        draught_m: 20.8,
        u_mps: u,
    }
}

/// The steady straight run at surge `u` and revolutions `n` with the external force `e`
/// and no yaw rate: the drift v and rudder δ that balance sway and yaw (Newton, central
/// differences). Returns (v, δ).
fn check_helm(model: &ShipModel, u: f64, n: f64, e: &ExternalForce) -> Option<(f64, f64)> {
    let g = |v: f64, d: f64| {
        let f = model.forces(u, v, 0.0, d, n);
        [f.y + e.y_n, f.n + e.n_nm]
    };
    let (mut v, mut d) = (0.0, 0.1);
    for _ in 0..50 {
        let r = g(v, d);
        let (hv, hd) = (1e-5, 1e-6);
        let (a, b) = (g(v + hv, d), g(v - hv, d));
        let (c, e2) = (g(v, d + hd), g(v, d - hd));
        let j = [
            [(a[0] - b[0]) / (2.0 * hv), (c[0] - e2[0]) / (2.0 * hd)],
            [(a[1] - b[1]) / (2.0 * hv), (c[1] - e2[1]) / (2.0 * hd)],
        ];
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        let dv = (-r[0] * j[1][1] + r[1] * j[0][1]) / det;
        let dd = (-r[1] * j[0][0] + r[0] * j[1][0]) / det;
        v += dv;
        d += dd;
        if dv.abs() < 1e-12 && dd.abs() < 1e-12 {
            break;
        }
    }
    let r = g(v, d);
    (r[0].abs() < 1e-3 * e.y_n.abs().max(1.0) && r[1].abs() < 1e-3 * e.n_nm.abs().max(1.0))
        .then_some((v, d))
}

/// The calibration: `kvlcc2` with its shallow-water coefficients at h/T = 1.2, 8 kn
/// through the water at the revolutions that hold 8 kn, a bank 0.27 L to starboard, needs
/// 35° of check helm (Yasukawa 2019's figure for his car carrier), starboard helm, toward the
/// bank, to hold her heading; and a bank farther off needs less.
#[test]
fn kvlcc2_check_helm_is_the_calibration() {
    let h = 1.2 * 20.8;
    let model = ShipModel::new(in_depth(&kvlcc2_spec(), h, "depth").unwrap()).unwrap();
    let u = 8.0 * KNOT;
    let n = crate::equilibrium::steady_rps(&model, u, 5.0).expect("within 5 rps");
    let ship = kvlcc2_at(u);
    let at = |d: f64| {
        let banks = Banks {
            port_m: None,
            starboard_m: Some(d),
        };
        let e = bank_force(&ship, &banks, Some(h), RHO);
        check_helm(&model, u, n, &e).unwrap().1.to_degrees()
    };
    let delta = at(0.27 * 320.0);
    assert!((delta - 35.0).abs() < 1.0, "{delta}");
    let farther = at(0.4 * 320.0);
    assert!(farther > 5.0 && farther < 0.7 * delta, "{farther}");
    // The non-dimensional sway force there: Y′ = C_Y·D·f ≈ 0.040 (docs/confined-water.md §3.3).
    let e = bank_force(
        &ship,
        &Banks {
            port_m: None,
            starboard_m: Some(0.27 * 320.0),
        },
        Some(h),
        RHO,
    );
    let y_nd = e.y_n / (0.5 * RHO * 320.0 * 20.8 * u * u);
    assert!((y_nd - 0.0403).abs() < 0.0005, "{y_nd}");
}

fn starboard(d: f64) -> Banks {
    Banks {
        port_m: None,
        starboard_m: Some(d),
    }
}

fn port(d: f64) -> Banks {
    Banks {
        port_m: Some(d),
        starboard_m: None,
    }
}

/// A bank to starboard pulls the ship to starboard (+Y) and turns her bow to port (−N): the
/// stern is drawn in; to port, the mirror image, to the bit.
#[test]
fn suction_toward_the_bank_and_bow_away() {
    let ship = kvlcc2_at(4.0);
    let s = bank_force(&ship, &starboard(100.0), Some(30.0), RHO);
    assert!(s.y_n > 0.0 && s.n_nm < 0.0, "{s:?}");
    assert_eq!(s.x_n, 0.0);
    // The point of action is abaft midship.
    assert!(s.n_nm / s.y_n < 0.0);
    let p = bank_force(&ship, &port(100.0), Some(30.0), RHO);
    assert_eq!((p.y_n, p.n_nm), (-s.y_n, -s.n_nm));
    // Astern the pull is the same and the moment reverses.
    let a = bank_force(&kvlcc2_at(-4.0), &starboard(100.0), Some(30.0), RHO);
    assert_eq!((a.y_n, a.n_nm), (s.y_n, -s.n_nm));
}

/// A centred ship in a symmetric channel feels nothing, exactly; off centre she is drawn to
/// the nearer bank.
#[test]
fn a_symmetric_channel_cancels_exactly() {
    let ship = kvlcc2_at(4.0);
    for d in [29.0, 60.0, 100.0, 200.0, 1e4] {
        let both = Banks {
            port_m: Some(d),
            starboard_m: Some(d),
        };
        assert_eq!(
            bank_force(&ship, &both, Some(25.0), RHO),
            ExternalForce::ZERO
        );
    }
    let off = Banks {
        port_m: Some(120.0),
        starboard_m: Some(80.0),
    };
    let f = bank_force(&ship, &off, Some(25.0), RHO);
    assert!(f.y_n > 0.0 && f.n_nm < 0.0, "{f:?}");
    // Less than the nearer bank alone: the far bank pulls back.
    assert!(f.y_n < bank_force(&ship, &starboard(80.0), Some(25.0), RHO).y_n);
}

/// Closer and shallower is stronger; the force grows as the speed squared.
#[test]
fn grows_as_the_bank_nears_and_the_keel_nears_the_bottom() {
    let ship = kvlcc2_at(4.0);
    let mut last = 0.0;
    for d in [300.0, 200.0, 150.0, 100.0, 60.0, 40.0, 29.0] {
        let y = bank_force(&ship, &starboard(d), Some(30.0), RHO).y_n;
        assert!(y > last, "{d}: {y}");
        last = y;
    }
    let mut last = 0.0;
    for ratio in [8.0, 4.0, 2.0, 1.5, 1.2, 1.1, 1.06] {
        let y = bank_force(&ship, &starboard(100.0), Some(ratio * 20.8), RHO).y_n;
        assert!(y > last, "{ratio}: {y}");
        last = y;
    }
    // The depth factor doubles from h/T = 1.5 to 1.2 (its anchor).
    let ratio = depth_factor(20.8, Some(1.2 * 20.8)) / depth_factor(20.8, Some(1.5 * 20.8));
    assert!((ratio - 2.0).abs() < 1e-12, "{ratio}");
    assert_eq!(depth_factor(20.8, None), 1.0);
    let slow = bank_force(&kvlcc2_at(2.0), &starboard(100.0), None, RHO).y_n;
    let fast = bank_force(&kvlcc2_at(4.0), &starboard(100.0), None, RHO).y_n;
    assert!((fast / slow - 4.0).abs() < 1e-12, "{}", fast / slow);
}

/// Beyond d_∞ nothing, exactly; inside it the force falls continuously to zero at d_∞.
#[test]
fn zero_beyond_the_influence_distance() {
    let ship = kvlcc2_at(4.0);
    let d_inf = influence_distance_m(&ship, Some(25.0));
    assert!(d_inf > 5.0 * 58.0 && d_inf < 7.0 * 58.0, "{d_inf}");
    assert_eq!(
        bank_force(&ship, &starboard(d_inf), Some(25.0), RHO),
        ExternalForce::ZERO
    );
    assert_eq!(
        bank_force(&ship, &starboard(2.0 * d_inf), Some(25.0), RHO),
        ExternalForce::ZERO
    );
    let just_inside = bank_force(&ship, &starboard(0.999 * d_inf), Some(25.0), RHO).y_n;
    let near = bank_force(&ship, &starboard(0.5 * d_inf), Some(25.0), RHO).y_n;
    assert!(just_inside > 0.0 && just_inside < 0.01 * near);
    assert_eq!(
        bank_force(&ship, &Banks::default(), Some(25.0), RHO),
        ExternalForce::ZERO
    );
    assert_eq!(
        bank_force(&kvlcc2_at(0.0), &starboard(50.0), Some(25.0), RHO),
        ExternalForce::ZERO
    );
}

/// Any input gives a finite force: a bank at or inside the hull's side, the keel on (or
/// below) the bottom, zero or non-finite dimensions and speeds.
#[test]
fn finite_everywhere() {
    let depths = [
        None,
        Some(0.0),
        Some(-5.0),
        Some(20.8),
        Some(21.0),
        Some(f64::NAN),
        Some(f64::INFINITY),
    ];
    let distances = [
        Some(0.0),
        Some(-10.0),
        Some(1.0),
        Some(29.0),
        Some(f64::NAN),
        Some(f64::INFINITY),
        None,
    ];
    for depth in depths {
        for d in distances {
            for u in [0.0, -3.0, 8.0, 1e3, f64::NAN] {
                let f = bank_force(&kvlcc2_at(u), &starboard_opt(d), depth, RHO);
                assert!(
                    f.x_n.is_finite() && f.y_n.is_finite() && f.n_nm.is_finite(),
                    "{depth:?} {d:?} {u}: {f:?}"
                );
            }
        }
    }
    // Held at the ship's side: nearer than B/2 is B/2.
    let ship = kvlcc2_at(4.0);
    assert_eq!(
        bank_force(&ship, &starboard(1.0), Some(25.0), RHO),
        bank_force(&ship, &starboard(29.0), Some(25.0), RHO)
    );
    let zero = BankShip::default();
    assert_eq!(
        bank_force(&zero, &starboard(10.0), None, RHO),
        ExternalForce::ZERO
    );
}

fn starboard_opt(d: Option<f64>) -> Banks {
    Banks {
        port_m: None,
        starboard_m: d,
    }
}

/// `beyond_reach` never says so of a distance within the influence distance, and says so
/// of distances a little beyond it: over speeds from astern to 20 kn and depths from h/T
/// 1.05 to deep water, on a grid of distances around the influence distance.
#[test]
fn beyond_reach_is_never_wrong_and_rarely_unsure() {
    let mut said = 0;
    for ku in -40..=40 {
        let u = f64::from(ku) * 0.25 * KNOT;
        for depth in [
            Some(21.9),
            Some(25.0),
            Some(31.2),
            Some(60.0),
            Some(400.0),
            None,
        ] {
            let ship = kvlcc2_at(u);
            let reach = influence_distance_m(&ship, depth);
            for k in -200..=200 {
                let clear = reach * (1.0 + f64::from(k) * 1e-3);
                if beyond_reach(&ship, clear, depth) {
                    said += 1;
                    assert!(clear > reach, "u {u}, h {depth:?}: {clear} within {reach}");
                    // And with no bank within reach the force is exactly zero there.
                    let f = bank_force(&ship, &starboard(clear), depth, RHO);
                    assert!(f.is_zero(), "u {u}, h {depth:?}, {clear} m: {f:?}");
                } else {
                    // Unsure only within a hair of the influence distance.
                    assert!(
                        clear < reach * 1.001 + 0.001,
                        "u {u}, h {depth:?}: {clear} of {reach}"
                    );
                }
            }
        }
    }
    assert!(said > 0);
    // Nothing non-finite is beyond reach.
    let ship = kvlcc2_at(f64::NAN);
    assert!(!beyond_reach(&ship, 1e6, Some(30.0)));
    assert!(!beyond_reach(&kvlcc2_at(5.0), f64::NAN, Some(30.0)));
}

/// `reach_limit` says a ship is beyond reach only where `beyond_reach` does (so only
/// where no bank is within the influence distance), and says so of distances a little
/// beyond it: the same grid of speeds, depths and distances.
#[test]
fn the_reach_limit_implies_beyond_reach() {
    let mut said = 0;
    for ku in -40..=40 {
        let u = f64::from(ku) * 0.25 * KNOT;
        for depth in [
            Some(21.9),
            Some(25.0),
            Some(31.2),
            Some(60.0),
            Some(400.0),
            None,
            // Depths no chart gives: the bound is never less sure than `beyond_reach`.
            Some(f64::INFINITY),
            Some(0.0),
            Some(-3.0),
            Some(f64::NAN),
        ] {
            let odd = depth.is_some_and(|h| !(h.is_finite() && h > 0.0));
            let ship = kvlcc2_at(u);
            let reach = influence_distance_m(&ship, depth);
            for k in -200..=200 {
                let clear = reach * (1.0 + f64::from(k) * 1e-3);
                let limit = reach_limit(ship.beam_m, clear);
                if reach_limit_holds(limit, u, depth) {
                    said += 1;
                    assert!(
                        beyond_reach(&ship, clear, depth),
                        "u {u}, h {depth:?}, {clear}"
                    );
                } else if !odd {
                    assert!(
                        clear < reach * 1.001 + 0.001,
                        "u {u}, h {depth:?}: {clear} of {reach}"
                    );
                }
            }
        }
    }
    assert!(said > 0);
    // Nothing non-finite is beyond reach.
    let limit = reach_limit(kvlcc2_at(0.0).beam_m, 1e6);
    assert!(!reach_limit_holds(limit, f64::NAN, Some(30.0)));
    assert!(!reach_limit_holds(limit, f64::INFINITY, None));
    assert!(!reach_limit_holds(
        reach_limit(f64::NAN, 1e6),
        1.0,
        Some(30.0)
    ));
    assert!(!reach_limit_holds(reach_limit(58.0, f64::NAN), 1.0, None));
    assert!(!reach_limit_holds(
        reach_limit(58.0, f64::INFINITY),
        1.0,
        None
    ));
}
