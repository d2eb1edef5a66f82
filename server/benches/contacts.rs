//! Criterion benchmarks of the contacts pass (issue 21) over a 20 000-ship fleet: the
//! collision broad phase alone (no chart, CPA off), with the once-a-second CPA/TCPA table
//! (5 nm range, 5 km and 1 km apart), and with a chart (each ship's depth and hull outline looked up).
//!
//! Run with `cargo bench --workspace --bench contacts`. Compare medians, not single
//! figures: the machines are shared.

use std::hint::black_box;
use std::sync::Arc;

use criterion::{criterion_group, criterion_main, Criterion};
use wheelhouse::chart::Chart;
use wheelhouse::physics::{ShipModel, ShipState};
use wheelhouse::ships::ShipRegistry;
use wheelhouse::sim::contacts::{ContactSettings, Contacts, Ships};
use wheelhouse::sim::geo::SessionPlane;

mod islands;

const SHIPS: usize = 20_000;

/// A square grid of ships `spacing_m` apart, headings and speeds varied.
fn fleet(spacing_m: f64) -> (Vec<String>, Vec<Arc<ShipModel>>, Vec<ShipState>) {
    let model = ShipRegistry::builtin().get("kvlcc2").unwrap();
    let side = (SHIPS as f64).sqrt().ceil() as usize;
    let ids = (0..SHIPS).map(|i| format!("s{i:05}")).collect();
    let states = (0..SHIPS)
        .map(|i| ShipState {
            x_m: (i / side) as f64 * spacing_m - 0.5 * side as f64 * spacing_m,
            y_m: (i % side) as f64 * spacing_m - 0.5 * side as f64 * spacing_m,
            psi_rad: i as f64 * 0.7,
            u_mps: 5.0 + (i % 7) as f64 * 0.3,
            ..ShipState::default()
        })
        .collect();
    (ids, vec![model; SHIPS], states)
}

fn run(
    c: &mut Criterion,
    name: &str,
    spacing: f64,
    settings: ContactSettings,
    chart: Option<&Chart>,
) {
    let (ids, models, mut states) = fleet(spacing);
    let refs: Vec<&str> = ids.iter().map(String::as_str).collect();
    let skip = vec![false; SHIPS];
    let mut contacts = Contacts::new(settings);
    let mut t = 0.0;
    c.bench_function(name, |b| {
        b.iter(|| {
            t += 1.0;
            let out = contacts.after_step(
                Ships {
                    ids: &refs,
                    models: &models,
                    states: &mut states,
                    skip: &skip,
                },
                chart,
                t as u64,
                t,
            );
            black_box(out)
        })
    });
}

fn contacts(c: &mut Criterion) {
    let no_cpa = ContactSettings {
        cpa_range_m: 0.0,
        ..ContactSettings::default()
    };
    run(
        c,
        "contacts/20k ships, collisions only",
        1000.0,
        no_cpa,
        None,
    );
    run(
        c,
        "contacts/20k ships, collisions + cpa each call (5 km apart)",
        5000.0,
        ContactSettings::default(),
        None,
    );
    // The bench server's density: ~270 ships within 5 nm of each. Each call is a tick
    // of a new second, so this is the mean over the ticks that build a table (one
    // 2 000-ship slice each, a snapshot every tenth).
    run(
        c,
        "contacts/20k ships, collisions + cpa slice per call (1 km apart)",
        1000.0,
        ContactSettings::default(),
        None,
    );
    // A chart of 400 small islands between the ships and one depth area over all.
    let plane = SessionPlane::new(35.4, 139.8);
    let text = islands::chart_text(&plane, false);
    let chart = Chart::parse(&text, &plane).unwrap();
    run(
        c,
        "contacts/20k ships, collisions + chart",
        1000.0,
        no_cpa,
        Some(&chart),
    );
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = contacts
}
criterion_main!(benches);
