//! Criterion benchmarks of a whole session tick (`Session::advance`: actions, the fleet
//! step, the contacts, the frame) for 20 000 ships, on the open sea and on charts: what a
//! chart costs per ship and tick beyond the physics (issue 21's "within 10 % of the
//! physics"). The physics alone is `wheelhouse bench physics`.
//!
//! - open sea: no chart (CPA off in every case, so that only the chart differs);
//! - chart: one 40 m depth area over the fleet (kvlcc2 at h/T 1.9, so every ship sails
//!   its shallow-water model) and 400 small islands between the ships, no banks;
//! - channel: the same with one bank line, so that the bank effect and the ship–ship
//!   interaction's broad phase run for every ship (the bank is out of every ship's reach
//!   and the ships are 1 km apart, out of each other's: the cost of looking);
//! - channel, ships in pairs: the same chart, the ships in 10 000 pairs running abeam
//!   150 m apart (centre to centre), each pair 1.4 km from the next: every ship has one
//!   neighbour in range, integrated with the fine rule (the cost of one interaction).
//!
//! Each measured tick belongs to a session at most [`FRESH_TICKS`] ticks old: a session is
//! rebuilt (outside the timing) when it reaches that age, so every sample sees the same
//! layout. Left to run on, the varied headings of the first three cases carry ships into
//! each other's range and then into collision, and the case measured would change as the
//! iterations go (which the session-12 figures suffered from).
//!
//! One physics thread, 10 Hz, two RK4 steps a tick. Run with
//! `cargo bench -p wheelhouse --bench session`; compare medians, not single figures.

use std::hint::black_box;
use std::sync::Arc;
use std::time::{Duration, Instant};

use client_proto::CreateShip;
use criterion::{criterion_group, criterion_main, Criterion};
use wheelhouse::ships::ShipRegistry;
use wheelhouse::sim::contacts::ContactSettings;
use wheelhouse::sim::geo::SessionPlane;
use wheelhouse::sim::{Session, SessionSettings};

const SHIPS: usize = 20_000;
const SPACING_M: f64 = 1000.0;
/// The oldest session (in ticks after its first two) a measured tick may come from.
const FRESH_TICKS: u64 = 20;
/// The pairs' layout: partner abeam at this distance, pairs this far apart.
const PARTNER_M: f64 = 150.0;
const PAIR_SPACING_M: f64 = 1400.0;

/// Where the ships go.
#[derive(Clone, Copy)]
enum Layout {
    /// A square grid [`SPACING_M`] apart, headings and speeds varied.
    Grid,
    /// Pairs abeam [`PARTNER_M`] apart on a grid [`PAIR_SPACING_M`] apart, all heading
    /// north at the same speed.
    Pairs,
}

/// The chart: a depth area over everything, islands between the ships, and `bank` lines.
fn chart_text(plane: &SessionPlane, bank: bool) -> String {
    let mut features = vec![
        r#"{"type":"Feature","properties":{"kind":"depth_area","depth_m":40},"geometry":{"type":"Polygon","coordinates":[[[139.0,34.6],[140.6,34.6],[140.6,36.2],[139.0,36.2],[139.0,34.6]]]}}"#
            .to_owned(),
    ];
    for i in 0..20 {
        for j in 0..20 {
            let (lat, lon) = plane.to_geodetic(
                i as f64 * 7000.0 - 70_000.0 + 500.0,
                j as f64 * 7000.0 - 70_000.0 + 500.0,
            );
            let d = 0.001;
            features.push(format!(
                r#"{{"type":"Feature","properties":{{"kind":"land"}},"geometry":{{"type":"Polygon","coordinates":[[[{a},{b}],[{c},{b}],[{c},{e}],[{a},{e}],[{a},{b}]]]}}}}"#,
                a = lon,
                b = lat,
                c = lon + d,
                e = lat + d
            ));
        }
    }
    if bank {
        features.push(
            r#"{"type":"Feature","properties":{"kind":"bank"},"geometry":{"type":"LineString","coordinates":[[139.05,34.65],[139.05,36.15]]}}"#
                .to_owned(),
        );
    }
    format!(
        r#"{{"type":"FeatureCollection","features":[{}]}}"#,
        features.join(",")
    )
}

/// A session of 20 000 kvlcc2 laid out as `layout`, on `chart` (if any), already past its
/// first tick (every ship stepped).
fn session(chart: Option<bool>, layout: Layout) -> Session {
    let settings = SessionSettings {
        max_ships: SHIPS,
        physics_threads: 1,
        contacts: ContactSettings {
            cpa_range_m: 0.0,
            ..ContactSettings::default()
        },
        ..SessionSettings::default()
    };
    let mut s = Session::new(&settings, Arc::new(ShipRegistry::builtin())).unwrap();
    let plane = SessionPlane::new(settings.origin_lat_deg, settings.origin_lon_deg);
    if let Some(bank) = chart {
        let chart = s.parse_chart(&chart_text(&plane, bank)).unwrap();
        s.set_chart_by(Arc::new(chart), "bench");
    }
    let place = |i: usize| -> (f64, f64, f64, f64) {
        match layout {
            Layout::Grid => {
                let side = (SHIPS as f64).sqrt().ceil() as usize;
                let half = 0.5 * side as f64 * SPACING_M;
                (
                    (i / side) as f64 * SPACING_M - half,
                    (i % side) as f64 * SPACING_M - half,
                    (i as f64 * 40.1) % 360.0,
                    5.0 + (i % 7) as f64 * 0.3,
                )
            }
            Layout::Pairs => {
                let pairs = SHIPS / 2;
                let side = (pairs as f64).sqrt().ceil() as usize;
                let half = 0.5 * side as f64 * PAIR_SPACING_M;
                let p = i / 2;
                (
                    (p / side) as f64 * PAIR_SPACING_M - half,
                    (p % side) as f64 * PAIR_SPACING_M - half + (i % 2) as f64 * PARTNER_M,
                    0.0,
                    6.0,
                )
            }
        }
    };
    for i in 0..SHIPS {
        let (north, east, heading, speed) = place(i);
        let (lat, lon) = plane.to_geodetic(north, east);
        s.create(CreateShip {
            id: Some(format!("s{i:05}")),
            model: "kvlcc2".into(),
            lat_deg: Some(lat),
            lon_deg: Some(lon),
            heading_deg: Some(heading),
            speed_mps: Some(speed),
            rps: Some(1.2),
            ..Default::default()
        })
        .unwrap();
    }
    s.advance(0, false);
    s.advance(0, false);
    s
}

fn ticks(c: &mut Criterion) {
    for (name, chart, layout) in [
        ("session tick/20k ships, open sea", None, Layout::Grid),
        ("session tick/20k ships, chart", Some(false), Layout::Grid),
        (
            "session tick/20k ships, channel chart",
            Some(true),
            Layout::Grid,
        ),
        (
            "session tick/20k ships, channel chart, ships in pairs",
            Some(true),
            Layout::Pairs,
        ),
    ] {
        let mut s = session(chart, layout);
        let mut age = 0;
        c.bench_function(name, |b| {
            b.iter_custom(|iters| {
                let mut timed = Duration::ZERO;
                for _ in 0..iters {
                    if age == FRESH_TICKS {
                        s = session(chart, layout);
                        age = 0;
                    }
                    let start = Instant::now();
                    black_box(s.advance(0, false));
                    timed += start.elapsed();
                    age += 1;
                }
                timed
            })
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = ticks
}
criterion_main!(benches);
