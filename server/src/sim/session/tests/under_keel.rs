//! The depth under the keel acting on a ship's model in a session (`under_keel.rs`).

use super::*;

/// A chart of depth areas `(north, east, side, depth_m)`: squares `side` metres wide from
/// their south-west corner, in the plane of `s` (the shallowest area is the depth).
fn areas_chart(s: &Session, areas: &[(f64, f64, f64, f64)]) -> Arc<crate::chart::Chart> {
    let p = |n: f64, e: f64| {
        let (lat, lon) = s.plane.to_geodetic(n, e);
        serde_json::json!([lon, lat])
    };
    let features: Vec<_> = areas
        .iter()
        .map(|&(n0, e0, side, depth_m)| {
            let ring = [
                (0.0, 0.0),
                (0.0, side),
                (side, side),
                (side, 0.0),
                (0.0, 0.0),
            ];
            let coords: Vec<_> = ring.iter().map(|&(n, e)| p(n0 + n, e0 + e)).collect();
            serde_json::json!({
                "type": "Feature", "properties": {"kind": "depth_area", "depth_m": depth_m},
                "geometry": {"type": "Polygon", "coordinates": [coords]}})
        })
        .collect();
    let text = serde_json::json!({"type": "FeatureCollection", "features": features}).to_string();
    Arc::new(s.parse_chart(&text).unwrap())
}

/// A chart of one depth area `depth_m` deep, 20 km around the origin of `s`.
fn depth_chart(s: &Session, depth_m: f64) -> Arc<crate::chart::Chart> {
    areas_chart(s, &[(-2e4, -2e4, 4e4, depth_m)])
}

/// kvlcc2 at its approach speed with 35° of rudder from tick 1, for `ticks` ticks, on
/// `chart` (none: the open sea): its frames' headings, and the session.
fn turn_kvlcc2(chart: Option<f64>, ticks: usize) -> (Vec<f64>, Session) {
    let mut s = session();
    if let Some(depth_m) = chart {
        let chart = depth_chart(&s, depth_m);
        s.set_chart_by(chart, "test");
    }
    s.create(CreateShip {
        id: Some("v".into()),
        model: "kvlcc2".into(),
        speed_mps: Some(7.97),
        rps: Some(1.7503),
        ..Default::default()
    })
    .unwrap();
    s.advance(0, false);
    let order = HelmOrder {
        rudder_deg: Some(35.0),
        rps: None,
    };
    s.helm("v", order, OrderSource::Http, true).unwrap();
    let headings = (0..ticks)
        .map(|_| state(&s.advance(0, false), "v").unwrap().heading_deg)
        .collect();
    (headings, s)
}

/// The depth the grounding check read is reused by the next tick's shallow-water model
/// when the ship has not moved (`Contacts::depth_read_at`), but never across a new chart:
/// a ship at rest, whose position keeps its bits, takes the new chart's depth at once.
#[test]
fn a_ship_at_rest_takes_a_new_charts_depth_at_the_next_tick() {
    let mut s = session();
    s.set_chart_by(depth_chart(&s, 90.0), "test");
    s.create(CreateShip {
        id: Some("v".into()),
        model: "kvlcc2".into(),
        speed_mps: Some(0.0),
        rps: Some(0.0),
        ..Default::default()
    })
    .unwrap();
    let at = |s: &Session| {
        let st = &s.roster.fleet().states[s.roster.index_of("v").unwrap()];
        [st.x_m.to_bits(), st.y_m.to_bits()]
    };
    s.advance(0, false);
    s.advance(0, false);
    let still = at(&s);
    s.set_chart_by(depth_chart(&s, 30.0), "test");
    s.advance(0, false);
    // At rest: the position read before the new chart is the one the tick starts from.
    assert_eq!(at(&s), still);
    let i = s.roster.index_of("v").unwrap();
    assert_eq!(s.roster.entry(i).corrected, Some(30.0));
}

#[test]
fn the_charted_depth_acts_on_the_forces_and_deep_water_moves_no_bit() {
    let ticks = 1200; // 120 s at the default 10 Hz
    let (open_sea, _) = turn_kvlcc2(None, ticks);
    // 90 m is deeper than 4 × kvlcc2's 20.8 m draught: deep water, the same bits.
    let (deep, s) = turn_kvlcc2(Some(90.0), ticks);
    assert_eq!(open_sea, deep);
    let i = s.roster.index_of("v").unwrap();
    assert!(Arc::ptr_eq(
        &s.roster.fleet().models[i],
        &s.roster.entry(i).model
    ));
    // 30 m (h/T 1.44): more course-stable, so it turns more slowly...
    let (shallow, mut s) = turn_kvlcc2(Some(30.0), ticks);
    let turned = |h: &[f64]| (h[h.len() - 1] - h[0]).rem_euclid(360.0);
    assert!(
        turned(&shallow) < 0.9 * turned(&deep),
        "shallow {} deep {}",
        turned(&shallow),
        turned(&deep)
    );
    let i = s.roster.index_of("v").unwrap();
    assert_eq!(s.roster.entry(i).corrected, Some(30.0));
    assert!(!Arc::ptr_eq(
        &s.roster.fleet().models[i],
        &s.roster.entry(i).model
    ));
    // ...and a deeper chart gives it its own model back at the next tick.
    let chart = depth_chart(&s, 200.0);
    s.set_chart_by(chart, "test");
    s.advance(0, false);
    let i = s.roster.index_of("v").unwrap();
    assert_eq!(s.roster.entry(i).corrected, None);
    assert!(Arc::ptr_eq(
        &s.roster.fleet().models[i],
        &s.roster.entry(i).model
    ));
}

/// The shallow-water model is chosen again only where the depth under a ship changed
/// (`UnderKeel::chosen_for`): a ship placed onto a shallow patch of the same chart, with
/// no ship added or removed, takes the patch's model at the next tick, and its own model
/// back when placed off it again.
#[test]
fn a_ship_placed_onto_a_shoal_takes_its_depth_at_the_next_tick() {
    let mut s = session();
    // 90 m deep all round, a 30 m shoal 2 km square 5 km north-east.
    let chart = areas_chart(&s, &[(-2e4, -2e4, 4e4, 90.0), (5e3, 5e3, 2e3, 30.0)]);
    s.set_chart_by(chart, "test");
    s.create(CreateShip {
        id: Some("v".into()),
        model: "kvlcc2".into(),
        speed_mps: Some(0.0),
        rps: Some(0.0),
        ..Default::default()
    })
    .unwrap();
    let corrected = |s: &Session| s.roster.entry(s.roster.index_of("v").unwrap()).corrected;
    let place = |s: &mut Session, n: f64, e: f64| {
        let (lat, lon) = s.plane.to_geodetic(n, e);
        s.place(
            "v".into(),
            client_proto::PlaceShip {
                lat_deg: Some(lat),
                lon_deg: Some(lon),
                ..Default::default()
            },
            "test".into(),
        )
        .unwrap();
    };
    for _ in 0..3 {
        s.advance(0, false);
    }
    assert_eq!(corrected(&s), None);
    let generation = s.roster.generation();
    place(&mut s, 6e3, 6e3);
    s.advance(0, false);
    assert_eq!(s.roster.generation(), generation);
    assert_eq!(corrected(&s), Some(30.0));
    s.advance(0, false);
    assert_eq!(corrected(&s), Some(30.0));
    place(&mut s, 0.0, 0.0);
    s.advance(0, false);
    assert_eq!(corrected(&s), None);
}
