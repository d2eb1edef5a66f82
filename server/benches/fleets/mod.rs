//! The fleets and charts the session benches tick (`session.rs`, `chart_cost.rs`): 20 000
//! kvlcc2 on the open sea, on a chart of open water (a 40 m depth area over everything and
//! 400 small islands between the ships) and on the same chart with a bank line (a channel
//! chart: the bank effect and the ship–ship interaction act), the chart from `islands`.

use std::sync::Arc;

use client_proto::CreateShip;
use wheelhouse::ships::ShipRegistry;
use wheelhouse::sim::contacts::ContactSettings;
use wheelhouse::sim::geo::SessionPlane;
use wheelhouse::sim::{Session, SessionSettings};

pub const SHIPS: usize = 20_000;
const SPACING_M: f64 = 1000.0;
/// The pairs' layout: partner abeam at this distance, pairs this far apart.
const PARTNER_M: f64 = 150.0;
const PAIR_SPACING_M: f64 = 1400.0;

/// Where the ships go.
#[derive(Clone, Copy)]
pub enum Layout {
    /// A square grid [`SPACING_M`] apart, headings and speeds varied.
    Grid,
    /// Pairs abeam [`PARTNER_M`] apart on a grid [`PAIR_SPACING_M`] apart, all heading
    /// north at the same speed.
    Pairs,
}

/// A session of 20 000 kvlcc2 laid out as `layout`, on `chart` (if any), already past its
/// first tick (every ship stepped).
pub fn session(chart: Option<bool>, layout: Layout) -> Session {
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
        let chart = s
            .parse_chart(&crate::islands::chart_text(&plane, bank))
            .unwrap();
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
