//! The forces of banks and passing ships in a session (`confined.rs`).

use super::*;

/// The chart `near_banks` sails on: 25 m deep over 40 km square, and a bank line from
/// 5 km south to 5 km north at each of `banks_e` east of the origin.
fn chart_text(s: &Session, banks_e: &[f64]) -> String {
    let p = |n: f64, e: f64| {
        let (lat, lon) = s.plane.to_geodetic(n, e);
        serde_json::json!([lon, lat])
    };
    let ring: Vec<_> = [
        (-2e4, -2e4),
        (-2e4, 2e4),
        (2e4, 2e4),
        (2e4, -2e4),
        (-2e4, -2e4),
    ]
    .iter()
    .map(|&(n, e)| p(n, e))
    .collect();
    let mut features = vec![serde_json::json!({
        "type": "Feature", "properties": {"kind": "depth_area", "depth_m": 25.0},
        "geometry": {"type": "Polygon", "coordinates": [ring]}})];
    for &e in banks_e {
        features.push(serde_json::json!({
            "type": "Feature", "properties": {"kind": "bank"},
            "geometry": {"type": "LineString", "coordinates": [p(-5000.0, e), p(5000.0, e)]}}));
    }
    serde_json::json!({"type": "FeatureCollection", "features": features}).to_string()
}

/// A session on a chart of 25 m of water with bank lines running north at `banks_e`
/// metres east of the origin, its contact settings `contacts`, and kvlcc2 `v` heading
/// north at the origin at 4 m/s with its revolutions for it.
fn near_banks(banks_e: &[f64], contacts: crate::sim::contacts::ContactSettings) -> Session {
    let settings = SessionSettings {
        contacts,
        ..SessionSettings::default()
    };
    let mut s = Session::new(&settings, Arc::new(ShipRegistry::builtin())).unwrap();
    let text = chart_text(&s, banks_e);
    let chart = Arc::new(s.parse_chart(&text).unwrap());
    s.set_chart_by(chart, "test");
    abeam(&mut s, "v", 0.0);
    s
}

/// A kvlcc2 `id` heading north at 4 m/s with its revolutions for it, `east_m` east of the
/// origin.
fn abeam(s: &mut Session, id: &str, east_m: f64) {
    let (lat, lon) = s.plane.to_geodetic(0.0, east_m);
    s.create(CreateShip {
        id: Some(id.into()),
        model: "kvlcc2".into(),
        lat_deg: Some(lat),
        lon_deg: Some(lon),
        speed_mps: Some(4.0),
        rps: Some(0.9),
        ..Default::default()
    })
    .unwrap();
}

#[test]
fn a_bank_draws_the_ship_to_it_and_turns_its_bow_away() {
    use crate::sim::contacts::ContactSettings;
    let run = |banks: &[f64], contacts: ContactSettings| {
        let mut s = near_banks(banks, contacts);
        let mut last = None;
        for _ in 0..300 {
            last = Some(s.advance(0, false));
        }
        let i = s.roster.index_of("v").unwrap();
        (
            state(&last.unwrap(), "v").unwrap().clone(),
            s.roster.fleet().external[i],
        )
    };
    let on = ContactSettings::default();
    let off = ContactSettings {
        bank_effect: false,
        ..ContactSettings::default()
    };
    // A bank 90 m to starboard (0.28 L, the ship's side 61 m off it), 30 s.
    let (near, force) = run(&[90.0], on);
    let (free, none) = run(&[90.0], off);
    assert!(force.y_n > 0.0 && force.n_nm < 0.0, "{force:?}");
    assert!(none.is_zero(), "{none:?}");
    // The bow turned away, to port; without the effect the ship held 000.
    let turned = |s: &ShipState| ((s.heading_deg + 180.0).rem_euclid(360.0)) - 180.0;
    assert!(turned(&near) < -0.5, "{}", near.heading_deg);
    assert!(turned(&free).abs() < 1e-9, "{}", free.heading_deg);
    // Two banks at equal distances cancel exactly: the same bits as none within reach.
    let (centred, f) = run(&[90.0, -90.0], on);
    let (far, _) = run(&[5000.0], on);
    assert!(f.is_zero(), "{f:?}");
    assert_eq!(centred, far);
}

#[test]
fn ships_abeam_on_a_chart_attract_and_only_there() {
    use crate::sim::contacts::ContactSettings;
    let forces = |contacts: ContactSettings, chart: bool| {
        let mut s = if chart {
            // A bank far out of reach: the chart is a channel, the bank acts on no one.
            near_banks(&[9000.0], contacts)
        } else {
            let mut s = session();
            abeam(&mut s, "v", 0.0);
            s
        };
        // A second kvlcc2 150 m east of `v`, abeam on the same course.
        abeam(&mut s, "w", 150.0);
        s.advance(0, false);
        s.advance(0, false);
        let f = |id: &str| s.roster.fleet().external[s.roster.index_of(id).unwrap()];
        (f("v"), f("w"))
    };
    let (v, w) = forces(ContactSettings::default(), true);
    // Each is drawn toward the other: v (west) to starboard, w (east) to port.
    assert!(v.y_n > 0.0 && w.y_n < 0.0, "{v:?} {w:?}");
    // Switched off, or on the open sea: no force at all.
    let off = ContactSettings {
        ship_interaction: false,
        ..ContactSettings::default()
    };
    let (v, w) = forces(off, true);
    assert!(v.is_zero() && w.is_zero(), "{v:?} {w:?}");
    let (v, w) = forces(ContactSettings::default(), false);
    assert!(v.is_zero() && w.is_zero(), "{v:?} {w:?}");
    // On a chart with no banks at all (open water), neither: only the depth acts.
    let mut s = near_banks(&[], ContactSettings::default());
    abeam(&mut s, "w", 150.0);
    s.advance(0, false);
    s.advance(0, false);
    assert!(s.roster.fleet().external.iter().all(|f| f.is_zero()));
}

/// The grid finds every pair in range: in a crowd of kvlcc2s and esso-osakas 400 m apart on
/// a channel (each within range of its neighbours, at every node count of the quadrature),
/// each ship's force has the very bits of the sum over every other ship in index order.
#[test]
fn the_broad_phase_finds_every_pair_in_range() {
    use crate::sim::contacts::ContactSettings;
    // The bank 9 km off acts on no one; the chart is a channel, so the ships interact.
    let mut s = near_banks(&[9000.0], ContactSettings::default());
    let mut k = 0u32;
    for row in -4..=4 {
        for col in -4..=4 {
            k += 1;
            // Headings and a jitter of up to ±60 m from a small hash of the index.
            let h = k.wrapping_mul(2_654_435_761);
            let (dn, de) = (f64::from(h % 121) - 60.0, f64::from((h >> 8) % 121) - 60.0);
            let (lat, lon) = s.plane.to_geodetic(
                f64::from(row) * 400.0 + dn,
                1000.0 + f64::from(col) * 400.0 + de,
            );
            s.create(CreateShip {
                id: Some(format!("c{k}")),
                model: if k.is_multiple_of(3) {
                    "esso-osaka"
                } else {
                    "kvlcc2"
                }
                .into(),
                lat_deg: Some(lat),
                lon_deg: Some(lon),
                heading_deg: Some(f64::from(h % 360)),
                speed_mps: Some(3.0 + f64::from(k % 4)),
                rps: Some(1.0),
                ..Default::default()
            })
            .unwrap();
        }
    }
    s.advance(0, false);
    s.advance(0, false);
    let fleet = s.roster.fleet().clone();
    s.advance(0, false);
    let (expected, in_range) = every_pair(&s, &fleet);
    let n = s.roster.len();
    for (i, total) in expected.iter().enumerate() {
        assert_eq!(s.roster.fleet().external[i], *total, "ship {i}");
    }
    // Most ships have several neighbours in range.
    assert!(
        in_range > 3 * n,
        "{in_range} pairs in range among {n} ships"
    );
}

/// Each ship's interaction force summed over every other ship of `s` (all taking part)
/// at the positions of `fleet`, by brute force at 25 m (the charts' depth), in index
/// order; and how many pairs were in range.
fn every_pair(
    s: &Session,
    fleet: &crate::physics::Fleet,
) -> (Vec<crate::physics::ExternalForce>, usize) {
    use crate::physics::interaction::{interaction_force, ShipMotion, SlenderHull};
    use crate::physics::ExternalForce;
    use crate::sim::contacts::block_coefficient;
    let n = s.roster.len();
    let hull = |i: usize| {
        let model = &s.roster.entry(i).model;
        let p = &model.spec.particulars;
        SlenderHull::new(p.length_m, p.beam_m, p.draught_m, block_coefficient(model))
    };
    let hulls: Vec<SlenderHull> = (0..n).map(hull).collect();
    let motion = |i: usize| ShipMotion::from(&fleet.states[i]);
    let mut in_range = 0;
    let forces = (0..n)
        .map(|i| {
            let rho = s.roster.entry(i).model.spec.particulars.water_density_kgpm3;
            let mut total = ExternalForce::ZERO;
            for j in (0..n).filter(|&j| j != i) {
                let f = interaction_force(
                    &motion(i),
                    &hulls[i],
                    &motion(j),
                    &hulls[j],
                    Some(25.0),
                    rho,
                );
                if !f.is_zero() {
                    in_range += 1;
                    total = total.plus(f);
                }
            }
            total
        })
        .collect();
    (forces, in_range)
}

/// The neighbour list is kept over ticks (confined.rs): ships on meeting courses that
/// start off each other's list must still meet every pair's force on the tick they come
/// into range, tick after tick, as a brute-force sum gives it.
#[test]
fn the_neighbour_list_misses_no_pair_coming_into_range() {
    use crate::sim::contacts::ContactSettings;
    let mut s = near_banks(&[9000.0], ContactSettings::default());
    // Two lines of kvlcc2 300 m apart on opposite courses, 1 100 m to 1 400 m from the
    // nearest ship of the other line: out of range and off each other's list at first
    // (and 3 km north of `near_banks`'s own ship).
    for k in 0..6 {
        for (line, north, east, heading) in [("e", 3000.0, 0.0, 90.0), ("w", 3300.0, 1100.0, 270.0)]
        {
            let (lat, lon) = s
                .plane
                .to_geodetic(north, east + 2500.0 * f64::from(k) - 6000.0);
            s.create(CreateShip {
                id: Some(format!("{line}{k}")),
                model: "kvlcc2".into(),
                lat_deg: Some(lat),
                lon_deg: Some(lon),
                heading_deg: Some(heading),
                speed_mps: Some(8.0),
                rps: Some(1.5),
                ..Default::default()
            })
            .unwrap();
        }
    }
    s.advance(0, false);
    let mut first_in_range = None;
    for tick in 0..300 {
        let fleet = s.roster.fleet().clone();
        s.advance(0, false);
        let (expected, in_range) = every_pair(&s, &fleet);
        for (i, total) in expected.iter().enumerate() {
            assert_eq!(
                s.roster.fleet().external[i],
                *total,
                "tick {tick}, ship {i}"
            );
        }
        if in_range > 0 && first_in_range.is_none() {
            first_in_range = Some(tick);
        }
    }
    // The pairs came into range during the run, not at its start.
    let first = first_in_range.expect("the lines met");
    assert!(first > 10, "in range from tick {first}");
}

/// A ship far from every bank is passed over until it may be within reach (confined.rs,
/// `clear_of_banks`): a ship closing a bank from well beyond its reach must feel, tick
/// after tick, the very bits of the bank force computed from its distance each tick.
#[test]
fn a_ship_closing_a_bank_feels_it_from_the_first_tick_in_reach() {
    use crate::physics::bank::{bank_force, influence_distance_m, BankShip, Banks};
    use crate::physics::ExternalForce;
    use crate::sim::contacts::ContactSettings;
    let contacts = ContactSettings {
        ship_interaction: false,
        ..ContactSettings::default()
    };
    let mut s = near_banks(&[300.0], contacts);
    let chart = s.parse_chart(&chart_text(&s, &[300.0])).unwrap();
    let segments = chart.index.bank_segments().to_vec();
    // 600 m west of the bank (beyond its reach of about 440 m), 3 km south of `v`,
    // closing it at 60 degrees.
    let (lat, lon) = s.plane.to_geodetic(-3000.0, -300.0);
    s.create(CreateShip {
        id: Some("a".into()),
        model: "kvlcc2".into(),
        lat_deg: Some(lat),
        lon_deg: Some(lon),
        heading_deg: Some(60.0),
        speed_mps: Some(8.0),
        rps: Some(1.5),
        ..Default::default()
    })
    .unwrap();
    s.advance(0, false);
    let (mut out, mut felt) = (0, 0);
    for tick in 0..500 {
        let fleet = s.roster.fleet().clone();
        s.advance(0, false);
        for i in 0..s.roster.len() {
            let p = &s.roster.entry(i).model.spec.particulars;
            let st = &fleet.states[i];
            let ship = BankShip {
                length_m: p.length_m,
                beam_m: p.beam_m,
                draught_m: p.draught_m,
                u_mps: st.u_mps,
            };
            let reach = influence_distance_m(&ship, Some(25.0));
            let mut near = Banks::default();
            for &(a, b) in &segments {
                // The point of the segment nearest the ship, as confined.rs finds it.
                let (dn, de) = (b[0] - a[0], b[1] - a[1]);
                let t = (((st.x_m - a[0]) * dn + (st.y_m - a[1]) * de) / (dn * dn + de * de))
                    .clamp(0.0, 1.0);
                let q = [a[0] + t * dn, a[1] + t * de];
                let (qn, qe) = (q[0] - st.x_m, q[1] - st.y_m);
                let d = libm::sqrt(qn * qn + qe * qe);
                if d >= reach {
                    continue;
                }
                let side = -qn * libm::sin(st.psi_rad) + qe * libm::cos(st.psi_rad);
                let slot = if side >= 0.0 {
                    &mut near.starboard_m
                } else {
                    &mut near.port_m
                };
                if slot.is_none_or(|old| d < old) {
                    *slot = Some(d);
                }
            }
            let expected = bank_force(&ship, &near, Some(25.0), p.water_density_kgpm3);
            assert_eq!(
                s.roster.fleet().external[i],
                expected,
                "tick {tick}, ship {i}"
            );
            if s.roster.entry(i).id == "a" {
                if expected == ExternalForce::ZERO {
                    out += 1;
                } else {
                    felt += 1;
                }
            }
        }
    }
    // Ship a was out of reach first, then felt the bank.
    assert!(
        out > 50 && felt > 50,
        "{out} ticks out of reach, {felt} in it"
    );
}
