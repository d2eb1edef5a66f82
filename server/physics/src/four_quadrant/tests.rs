use super::*;
use crate::paper::PaperModel;
use crate::spec::{Family, ShipSpec};
use crate::standard::StandardModel;

fn deg(d: f64) -> f64 {
    d.to_radians()
}

/// Check values of both sets: sums of all their terms at a few angles, as tabulated with
/// the sets (C_T* to 4 decimals, C_Q* to 5 for set A; 4 and 5 for set B).
#[test]
fn fourier_sums_match_the_check_values() {
    let table: [(f64, f64, f64, f64, f64); 7] = [
        (0.0, 0.2344, 0.03507, 0.3121, 0.06711),
        (20.0, 0.0577, 0.01137, 0.1566, 0.03434),
        (90.0, -0.7701, -0.11488, -0.6547, -0.13626),
        (135.0, -0.5602, -0.08267, -0.6331, -0.12943),
        (180.0, -0.1828, -0.03307, -0.2511, -0.06328),
        (-90.0, 0.7081, 0.09626, 0.5986, 0.15479),
        (-20.0, 0.3592, 0.05114, 0.4191, 0.08535),
    ];
    for (b, at, aq, bt, bq) in table {
        let (ct, cq) = B4_70_PD10.coefficients(deg(b));
        assert!((ct - at).abs() <= 0.6e-4, "A C_T*({b}°) = {ct}, table {at}");
        assert!((cq - aq).abs() <= 0.6e-5, "A C_Q*({b}°) = {cq}, table {aq}");
        let (ct, cq) = B4_70_PD14.coefficients(deg(b));
        assert!((ct - bt).abs() <= 0.6e-4, "B C_T*({b}°) = {ct}, table {bt}");
        assert!((cq - bq).abs() <= 0.6e-5, "B C_Q*({b}°) = {cq}, table {bq}");
    }
}

#[test]
fn sets_identify_as_b4_70_at_their_pitch() {
    // Set A: K_T(0) 0.445 and K_Q(0) 0.0666 (the values printed with it), zero thrust
    // at J ≈ 1.025; set B: 0.593, 0.127, J ≈ 1.47.
    let (kt, kq) = B4_70_PD10.bollard();
    assert!((kt - 0.4451).abs() < 5e-4, "{kt}");
    assert!((kq - 0.0666).abs() < 5e-4, "{kq}");
    let j0 = 0.7 * PI * libm::tan(B4_70_PD10.zero_thrust_angle());
    assert!((j0 - 1.025).abs() < 0.01, "{j0}");
    let (kt, kq) = B4_70_PD14.bollard();
    assert!((kt - 0.593).abs() < 2e-3, "{kt}");
    assert!((kq - 0.127).abs() < 2e-3, "{kq}");
    let j0 = 0.7 * PI * libm::tan(B4_70_PD14.zero_thrust_angle());
    assert!((j0 - 1.47).abs() < 0.02, "{j0}");
    assert_eq!(set_by_id("b4-70-pd1.0"), Some(&B4_70_PD10));
    assert_eq!(set_by_id("b4-70-pd0.7"), None);
}

#[test]
fn astern_bollard_is_about_four_fifths_of_ahead() {
    // Set A's own KT0r/KT0 = 0.347/0.445 = 0.780; torque 0.0628/0.0666 = 0.94.
    let (t0, q0) = B4_70_PD10.coefficients(0.0);
    let (t1, q1) = B4_70_PD10.coefficients(PI);
    assert!((-t1 / t0 - 0.780).abs() < 0.005, "{}", -t1 / t0);
    assert!((-q1 / q0 - 0.943).abs() < 0.005, "{}", -q1 / q0);
    let (t0, _) = B4_70_PD14.coefficients(0.0);
    let (t1, _) = B4_70_PD14.coefficients(PI);
    assert!((-t1 / t0 - 0.80).abs() < 0.01, "{}", -t1 / t0);
}

fn preset(name: &str) -> ShipSpec {
    let path = format!(
        "{}/../../config/ships/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn kvlcc2() -> (StandardModel, FourQuadrantPropeller) {
    let spec = preset("kvlcc2");
    let Family::MmgStandard(c) = &spec.hydro else {
        panic!("kvlcc2 is an MMG-standard ship")
    };
    let p = &spec.particulars;
    let fq = FourQuadrantPropeller::new(
        &B4_70_PD10,
        [c.k_0, c.k_1, c.k_2],
        p.water_density_kgpm3,
        c.t_p,
        p.propeller_diameter_m,
        None,
    )
    .unwrap();
    (StandardModel::new(p, c, &spec.low_speed), fq)
}

/// Where the ship's polynomial is fitted the thrust is the ship model's own, to the bit,
/// for both families: the pinned first-quadrant figures cannot move.
#[test]
fn first_quadrant_is_the_ship_polynomial_bit_for_bit() {
    let (model, fq) = kvlcc2();
    let spec = preset("esso-osaka");
    let Family::Paper(c) = &spec.hydro else {
        panic!("esso-osaka is a paper ship")
    };
    let p = &spec.particulars;
    let paper = PaperModel::new(p, c, &spec.low_speed);
    let fq_paper = FourQuadrantPropeller::new(
        &B4_70_PD10,
        [c.c1, c.c2, c.c3],
        p.water_density_kgpm3,
        c.t,
        p.propeller_diameter_m,
        None,
    )
    .unwrap();
    let mut checked = 0;
    for i in 0..=40 {
        let n = 0.05 + 0.07 * i as f64;
        for j in 0..=50 {
            let jj = fq.j_zero * j as f64 / 50.0;
            let u_p = jj * n * 9.86;
            if fq.in_ship_range(u_p, n) {
                assert_eq!(
                    fq.load(u_p, n).surge_n.to_bits(),
                    model.propeller_thrust(u_p, n).to_bits()
                );
                checked += 1;
            }
            let u_p = fq_paper.j_zero * (j as f64 / 50.0) * n * p.propeller_diameter_m;
            assert!(fq_paper.in_ship_range(u_p, n));
            assert_eq!(
                fq_paper.load(u_p, n).surge_n.to_bits(),
                paper.propeller_thrust(u_p, n).to_bits()
            );
        }
    }
    assert!(checked > 1500, "{checked}");
    assert!((fq.j_zero - 0.768).abs() < 1e-3, "{}", fq.j_zero);
    assert!(
        (fq_paper.j_zero - 0.727).abs() < 1e-3,
        "{}",
        fq_paper.j_zero
    );
}

/// Thrust and torque sampled round the whole circle at constant V_A² + (0.7πnD)² change
/// little between neighbours: no step at J₀, β = ±π/2 (n = 0) or β = 0, ±π.
#[test]
fn thrust_and_torque_are_continuous_round_the_circle() {
    let (_, fq) = kvlcc2();
    let d = 9.86;
    let radius = 10.0; // m/s of √(V_A² + (0.7πnD)²)
    let steps = 20_000;
    let at = |k: i32| {
        let b = -PI + 2.0 * PI * k as f64 / steps as f64;
        let (s, c) = libm::sincos(b);
        fq.load(radius * s, radius * c / (0.7 * PI * d))
    };
    let first = at(0);
    let scale_t = first.surge_n.abs();
    let scale_q = first.torque_nm.abs();
    let mut prev = first;
    let mut worst: (f64, f64) = (0.0, 0.0);
    for k in 1..=steps {
        let next = at(k);
        worst.0 = worst.0.max((next.surge_n - prev.surge_n).abs() / scale_t);
        worst.1 = worst
            .1
            .max((next.torque_nm - prev.torque_nm).abs() / scale_q);
        prev = next;
    }
    // The smooth series changes by ~2π·|dC/dβ|/steps ≈ 1e-3 of its bollard value per
    // sample; a jump at a seam would be tens of per cent.
    assert!(worst.0 < 5e-3, "largest thrust step {}", worst.0);
    assert!(worst.1 < 5e-3, "largest torque step {}", worst.1);
    // Through n = 0 at speed: the stopped propeller's drag from both sides.
    let a = fq.load(5.0, 1e-9);
    let b = fq.load(5.0, -1e-9);
    assert!((a.surge_n - b.surge_n).abs() < 1e-6 * a.surge_n.abs());
    assert!(
        a.surge_n < 0.0 && a.torque_nm < 0.0,
        "{a:?}: drag, and windmilling ahead"
    );
}

#[test]
fn bollard_and_rest() {
    let (_, fq) = kvlcc2();
    let n = 1.2;
    let rho_d4 = 1025.0 * 9.86f64.powi(4);
    let ahead = fq.load(0.0, n);
    let expect = (1.0 - 0.22) * rho_d4 * n * n * 0.2931;
    assert!((ahead.surge_n - expect).abs() < 1e-9 * expect);
    let astern = fq.load(0.0, -n);
    assert!((astern.surge_n / ahead.surge_n + 0.780).abs() < 0.005);
    assert!(astern.torque_nm < 0.0 && ahead.torque_nm > 0.0);
    assert_eq!(fq.load(0.0, 0.0).surge_n, 0.0);
    assert_eq!(fq.load(0.0, 0.0).torque_nm, 0.0);
}

/// The crash-back quadrant: at the same |n| a reversed propeller on a ship with way on
/// brakes and loads the shaft several times harder than at the astern bollard
/// (set A: thrust 6.1 and torque 5.0 times at β = 135°).
#[test]
fn crash_back_needs_several_times_the_bollard_torque() {
    let (_, fq) = kvlcc2();
    let n: f64 = -1.0;
    let nd = 0.7 * PI * n.abs() * 9.86;
    let bollard = fq.load(0.0, n);
    let crash = fq.load(nd, n); // V_A = 0.7π|n|D: β = 135°
    let rt = crash.surge_n / bollard.surge_n;
    let rq = crash.torque_nm / bollard.torque_nm;
    assert!((rt - 6.13).abs() < 0.05, "{rt}");
    assert!((rq - 5.00).abs() < 0.05, "{rq}");
}

#[test]
fn a_polynomial_without_zero_thrust_is_refused() {
    let e = FourQuadrantPropeller::new(&B4_70_PD10, [0.3, 0.1, 0.1], 1025.0, 0.2, 5.0, None);
    assert!(matches!(e, Err(FourQuadrantError::NoZeroThrust(_))));
    let e = FourQuadrantPropeller::new(&B4_70_PD10, [0.0, -0.3, -0.1], 1025.0, 0.2, 5.0, None);
    assert!(matches!(e, Err(FourQuadrantError::BollardThrust(_))));
    assert_eq!(positive_root(1.0, -1.0, 0.0), Some(1.0));
}

#[test]
fn advance_angle_covers_the_circle() {
    assert_eq!(advance_angle(0.0, 1.0, 1.0), 0.0);
    assert!((advance_angle(1.0, 0.0, 1.0) - FRAC_PI_2).abs() < 1e-15);
    assert!((advance_angle(0.0, -1.0, 1.0) - PI).abs() < 1e-15);
    assert!((advance_angle(-1.0, 0.0, 1.0) + FRAC_PI_2).abs() < 1e-15);
    assert!(advance_angle(1.0, -1.0, 1.0) > FRAC_PI_2);
}

/// The torque envelope of every preset: P ± E holds C_Q* at points between the samples
/// it was proved on, and E is small against C_Q* there (a part in ten thousand), so a
/// governed engine's ṅ is resolved without the series nearly everywhere.
#[test]
fn the_torque_envelope_holds_the_series_and_is_tight() {
    let (_, kvlcc2) = kvlcc2();
    // The other set, on the KVLCC2's polynomial (no preset uses it).
    let pd14 = FourQuadrantPropeller {
        series: &B4_70_PD14,
        ..kvlcc2.clone()
    };
    let pd14 = FourQuadrantPropeller {
        beta_zero_series: B4_70_PD14.zero_thrust_angle(),
        ..pd14
    };
    let esso = crate::ShipModel::new(preset("esso-osaka")).unwrap();
    let esso = esso
        .four_quadrant()
        .expect("a four-quadrant propeller")
        .clone();
    for (name, p) in [
        ("esso-osaka", &esso),
        ("kvlcc2", &kvlcc2),
        ("kvlcc2, B4-70 P/D 1.4", &pd14),
    ] {
        let env = TorqueEnvelope::of(p).expect("an envelope");
        let mut smallest = f64::INFINITY;
        let mut worst: f64 = 0.0;
        for i in 0..=10_000 {
            // Off the sample grid: (i + 1/π)/10 000 of the range.
            let t = ((i as f64 + 1.0 / PI) / 10_000.0 * env.t_max).min(env.t_max);
            let cq = p.series.coefficients(p.series_angle(libm::atan(t))).1;
            worst = worst.max((cq - env.p(t)).abs());
            smallest = smallest.min(cq.abs());
        }
        println!(
            "{name}: E {:.3e}, worst seen {worst:.3e}, smallest C_Q* {smallest:.4}",
            env.err
        );
        assert!(worst <= env.err, "{name}: {worst} > E {}", env.err);
        assert!(env.err < 2e-3 * smallest, "{name}: E {} too loose", env.err);
    }
}
