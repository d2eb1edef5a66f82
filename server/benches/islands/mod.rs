//! The chart the contacts and session benches sail on: one 40 m depth area over the whole
//! fleet and 400 small islands 7 km apart between the ships (none under a ship of the
//! benches' grids), and, for a channel, one `bank` line west of them all.

use wheelhouse::sim::geo::SessionPlane;

/// The chart's GeoJSON on `plane`, with the bank line if `bank`.
pub fn chart_text(plane: &SessionPlane, bank: bool) -> String {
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
