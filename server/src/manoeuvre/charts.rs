//! The manoeuvre CLI's `--svg` charts: trajectories with ship outlines, time histories,
//! drawn with `crate::svg::Chart`.

use super::run::Run;
use super::speed::SpeedResult;
use super::stopping::StoppingResult;
use super::turning::TurningResult;
use super::zigzag::ZigzagResult;
use crate::svg::{hull_outline, Chart, COLOURS};

/// The track of a run in chart coordinates (east, north).
fn track(run: &Run) -> Vec<(f64, f64)> {
    run.samples
        .iter()
        .map(|s| (s.state.y_m, s.state.x_m))
        .collect()
}

/// Draws outlines at `count` evenly spaced times along the run.
fn outlines(chart: &mut Chart, run: &Run, count: usize, colour: &str) {
    let p = &run.model.spec.particulars;
    let n = run.samples.len();
    for k in 0..count {
        let s = &run.samples[(k * (n - 1)) / (count - 1).max(1)];
        let hull = hull_outline(
            s.state.x_m,
            s.state.y_m,
            s.state.psi_rad,
            p.length_m,
            p.beam_m,
        );
        chart.polygon(&hull, colour);
    }
}

pub fn turning_svg(run: &Run, r: &TurningResult) -> String {
    let mut chart = Chart::new(
        &format!("{} turning circle, rudder {:+}°", r.ship, r.rudder_deg),
        "east (m)",
        "north (m)",
    )
    .equal_aspect();
    chart.line(&track(run), COLOURS[0], 2.0, Some("track"));
    outlines(&mut chart, run, 16, "#555");
    let side = r.rudder_deg.signum();
    let (lo, hi) = chart.y_extent();
    chart.dashed(
        &[(0.0, r.advance_m), (side * r.transfer_m, r.advance_m)],
        COLOURS[1],
        Some(&format!(
            "advance {:.1} m ({:.2} L)",
            r.advance_m,
            r.advance_m / r.length_m
        )),
    );
    let td = side * r.tactical_diameter_m;
    chart.dashed(
        &[(td, lo), (td, hi)],
        COLOURS[2],
        Some(&format!(
            "tactical diameter {:.1} m ({:.2} L)",
            r.tactical_diameter_m,
            r.tactical_diameter_m / r.length_m
        )),
    );
    chart.render()
}

pub fn zigzag_svg(run: &Run, r: &ZigzagResult) -> String {
    let mut chart = Chart::new(
        &format!("{} zigzag {}°/{}°", r.ship, r.rudder_deg, r.heading_deg),
        "time (s)",
        "angle (deg)",
    );
    let psi0 = run.samples[0].state.psi_rad;
    let heading: Vec<_> = run
        .samples
        .iter()
        .map(|s| (s.t, (s.state.psi_rad - psi0).to_degrees()))
        .collect();
    let rudder: Vec<_> = run
        .samples
        .iter()
        .map(|s| (s.t, s.state.rudder_rad.to_degrees()))
        .collect();
    chart.line(&heading, COLOURS[0], 2.0, Some("heading change"));
    chart.line(&rudder, COLOURS[1], 1.5, Some("rudder angle"));
    let t_end = run.t;
    for h in [r.heading_deg, -r.heading_deg] {
        chart.dashed(&[(0.0, h), (t_end, h)], "#888", None);
    }
    chart.render()
}

pub fn stopping_svg(run: &Run, r: &StoppingResult) -> String {
    let mut chart = Chart::new(
        &format!("{} crash stop ({} rps astern)", r.ship, r.rps_astern),
        "east (m)",
        "north (m)",
    )
    .equal_aspect();
    chart.line(&track(run), COLOURS[0], 2.0, Some("track"));
    outlines(&mut chart, run, 8, "#555");
    chart.text(
        (r.lateral_deviation_m, r.head_reach_m),
        &format!(
            "stopped: track reach {:.0} m ({:.2} L)",
            r.track_reach_m,
            r.track_reach_m / r.length_m
        ),
        COLOURS[1],
    );
    chart.render()
}

pub fn speed_svg(run: &Run, r: &SpeedResult) -> String {
    let mut chart = Chart::new(
        &format!("{} steady speed at {} rps", r.ship, r.rps),
        "time (s)",
        "speed through the water (m/s)",
    );
    let speed: Vec<_> = run
        .samples
        .iter()
        .map(|s| (s.t, s.state.u_mps.signum() * s.state.speed_mps()))
        .collect();
    chart.line(&speed, COLOURS[0], 2.0, Some("speed"));
    chart.dashed(
        &[(0.0, r.speed_mps), (run.t, r.speed_mps)],
        COLOURS[1],
        Some(&format!("steady {:.4} m/s", r.speed_mps)),
    );
    chart.render()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::manoeuvre::{drive, Conditions};
    use crate::ships::ShipRegistry;

    #[test]
    fn a_turning_chart_draws_the_track_and_names_the_figures() {
        let model = ShipRegistry::builtin().get("esso-osaka-3m").unwrap();
        let (r, run) = drive::turning(model, &Conditions::default(), 35.0).unwrap();
        let svg = turning_svg(&run, &r);
        assert!(svg.starts_with("<svg") && svg.ends_with("</svg>\n"));
        assert!(svg.contains(">track<") && svg.contains("tactical diameter"));
    }
}
