//! Plain SVG charts of manoeuvres: trajectories with ship outlines, time histories.
//!
//! Hand-written rather than a plotting crate: the charts need only lines, polygons,
//! axes with "nice" ticks and a legend, and this keeps the output small, deterministic and
//! free of fonts or system libraries.

use std::fmt::Write;

use super::run::Run;
use super::stopping::StoppingResult;
use super::turning::TurningResult;
use super::zigzag::ZigzagResult;

const WIDTH: f64 = 820.0;
const HEIGHT: f64 = 620.0;
const MARGIN_L: f64 = 80.0;
const MARGIN_R: f64 = 30.0;
const MARGIN_T: f64 = 50.0;
const MARGIN_B: f64 = 60.0;
pub const COLOURS: [&str; 8] = [
    "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf",
];

/// A chart in data coordinates, rendered to SVG text by [`Chart::render`].
pub struct Chart {
    title: String,
    x_label: String,
    y_label: String,
    x: (f64, f64),
    y: (f64, f64),
    /// Same scale on both axes, for tracks.
    equal_aspect: bool,
    elements: Vec<Element>,
    legend: Vec<(String, String)>,
}

impl Chart {
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Self {
        Chart {
            title: title.to_owned(),
            x_label: x_label.to_owned(),
            y_label: y_label.to_owned(),
            x: (f64::INFINITY, f64::NEG_INFINITY),
            y: (f64::INFINITY, f64::NEG_INFINITY),
            equal_aspect: false,
            elements: Vec::new(),
            legend: Vec::new(),
        }
    }

    pub fn equal_aspect(mut self) -> Self {
        self.equal_aspect = true;
        self
    }

    /// Widens the axes to include `(x, y)`.
    pub fn include(&mut self, x: f64, y: f64) {
        if x.is_finite() && y.is_finite() {
            self.x = (self.x.0.min(x), self.x.1.max(x));
            self.y = (self.y.0.min(y), self.y.1.max(y));
        }
    }

    /// Shapes stay in data coordinates until rendering, when the axes are known.
    fn push(&mut self, element: Element) {
        self.elements.push(element);
    }

    pub fn line(&mut self, points: &[(f64, f64)], colour: &str, width: f64, label: Option<&str>) {
        for &(x, y) in points {
            self.include(x, y);
        }
        self.push(Element::Line {
            points: points.to_vec(),
            colour: colour.to_owned(),
            width,
            dashed: false,
        });
        if let Some(label) = label {
            self.legend.push((label.to_owned(), colour.to_owned()));
        }
    }

    pub fn dashed(&mut self, points: &[(f64, f64)], colour: &str, label: Option<&str>) {
        self.push(Element::Line {
            points: points.to_vec(),
            colour: colour.to_owned(),
            width: 1.2,
            dashed: true,
        });
        if let Some(label) = label {
            self.legend.push((label.to_owned(), colour.to_owned()));
        }
    }

    pub fn polygon(&mut self, points: &[(f64, f64)], colour: &str) {
        for &(x, y) in points {
            self.include(x, y);
        }
        self.push(Element::Polygon {
            points: points.to_vec(),
            colour: colour.to_owned(),
        });
    }

    pub fn text(&mut self, at: (f64, f64), text: &str, colour: &str) {
        self.push(Element::Text {
            at,
            text: text.to_owned(),
            colour: colour.to_owned(),
        });
    }

    pub fn render(&self) -> String {
        let (mut x0, mut x1) = padded(self.x);
        let (mut y0, mut y1) = padded(self.y);
        let plot_w = WIDTH - MARGIN_L - MARGIN_R;
        let plot_h = HEIGHT - MARGIN_T - MARGIN_B;
        if self.equal_aspect {
            let scale = ((x1 - x0) / plot_w).max((y1 - y0) / plot_h);
            let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
            (x0, x1) = (cx - 0.5 * scale * plot_w, cx + 0.5 * scale * plot_w);
            (y0, y1) = (cy - 0.5 * scale * plot_h, cy + 0.5 * scale * plot_h);
        }
        let sx = |x: f64| MARGIN_L + (x - x0) / (x1 - x0) * plot_w;
        let sy = |y: f64| MARGIN_T + (y1 - y) / (y1 - y0) * plot_h;
        let mut out = String::new();
        let _ = writeln!(
            out,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{HEIGHT}" viewBox="0 0 {WIDTH} {HEIGHT}" font-family="sans-serif" font-size="12">"#
        );
        let _ = writeln!(out, r#"<rect width="100%" height="100%" fill="white"/>"#);
        let _ = writeln!(
            out,
            r#"<text x="{}" y="28" text-anchor="middle" font-size="16">{}</text>"#,
            WIDTH / 2.0,
            escape(&self.title)
        );
        for t in ticks(x0, x1) {
            let _ = writeln!(
                out,
                r##"<line x1="{0:.1}" y1="{1}" x2="{0:.1}" y2="{2}" stroke="#ddd"/><text x="{0:.1}" y="{3}" text-anchor="middle">{4}</text>"##,
                sx(t),
                MARGIN_T,
                MARGIN_T + plot_h,
                MARGIN_T + plot_h + 18.0,
                tick_label(t)
            );
        }
        for t in ticks(y0, y1) {
            let _ = writeln!(
                out,
                r##"<line x1="{1}" y1="{0:.1}" x2="{2}" y2="{0:.1}" stroke="#ddd"/><text x="{3}" y="{4:.1}" text-anchor="end">{5}</text>"##,
                sy(t),
                MARGIN_L,
                MARGIN_L + plot_w,
                MARGIN_L - 6.0,
                sy(t) + 4.0,
                tick_label(t)
            );
        }
        let _ = writeln!(
            out,
            r#"<rect x="{MARGIN_L}" y="{MARGIN_T}" width="{plot_w}" height="{plot_h}" fill="none" stroke="black"/>"#
        );
        let _ = writeln!(
            out,
            r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
            MARGIN_L + plot_w / 2.0,
            HEIGHT - 15.0,
            escape(&self.x_label)
        );
        let _ = writeln!(
            out,
            r#"<text x="18" y="{0}" text-anchor="middle" transform="rotate(-90 18 {0})">{1}</text>"#,
            MARGIN_T + plot_h / 2.0,
            escape(&self.y_label)
        );
        let _ = writeln!(
            out,
            r#"<clipPath id="plot"><rect x="{MARGIN_L}" y="{MARGIN_T}" width="{plot_w}" height="{plot_h}"/></clipPath><g clip-path="url(#plot)">"#
        );
        for element in &self.elements {
            match element {
                Element::Line {
                    points,
                    colour,
                    width,
                    dashed,
                } => {
                    let dash = if *dashed {
                        r#" stroke-dasharray="6 4""#
                    } else {
                        ""
                    };
                    let _ = writeln!(
                        out,
                        r#"<polyline fill="none" stroke="{colour}" stroke-width="{width}"{dash} points="{}"/>"#,
                        path(points, &sx, &sy)
                    );
                }
                Element::Polygon { points, colour } => {
                    let _ = writeln!(
                        out,
                        r#"<polygon fill="none" stroke="{colour}" stroke-width="1" points="{}"/>"#,
                        path(points, &sx, &sy)
                    );
                }
                Element::Text { at, text, colour } => {
                    let _ = writeln!(
                        out,
                        r#"<text x="{:.1}" y="{:.1}" fill="{colour}">{}</text>"#,
                        sx(at.0) + 4.0,
                        sy(at.1) - 4.0,
                        escape(text)
                    );
                }
            }
        }
        let _ = writeln!(out, "</g>");
        for (i, (label, colour)) in self.legend.iter().enumerate() {
            let y = MARGIN_T + 16.0 + 18.0 * i as f64;
            let x = MARGIN_L + plot_w - 210.0;
            let _ = writeln!(
                out,
                r#"<line x1="{x}" y1="{y}" x2="{}" y2="{y}" stroke="{colour}" stroke-width="3"/><text x="{}" y="{}">{}</text>"#,
                x + 24.0,
                x + 30.0,
                y + 4.0,
                escape(label)
            );
        }
        out.push_str("</svg>\n");
        out
    }
}

enum Element {
    Line {
        points: Vec<(f64, f64)>,
        colour: String,
        width: f64,
        dashed: bool,
    },
    Polygon {
        points: Vec<(f64, f64)>,
        colour: String,
    },
    Text {
        at: (f64, f64),
        text: String,
        colour: String,
    },
}

fn padded((lo, hi): (f64, f64)) -> (f64, f64) {
    if !lo.is_finite() || !hi.is_finite() {
        return (0.0, 1.0);
    }
    let span = (hi - lo).max(1e-9);
    (lo - 0.05 * span, hi + 0.05 * span)
}

/// Tick positions at 1, 2 or 5 × 10ⁿ, about eight across the range.
fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    let raw = (hi - lo) / 8.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

fn tick_label(t: f64) -> String {
    let s = format!("{:.3}", t);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_owned()
    } else {
        s.to_owned()
    }
}

fn path(points: &[(f64, f64)], sx: &dyn Fn(f64) -> f64, sy: &dyn Fn(f64) -> f64) -> String {
    let mut s = String::with_capacity(points.len() * 14);
    for &(x, y) in points {
        let _ = write!(s, "{:.1},{:.1} ", sx(x), sy(y));
    }
    s
}

pub fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// A ship's waterline outline (pointed bow, square stern) at a position and heading, in
/// chart coordinates (east, north).
pub fn hull_outline(north: f64, east: f64, psi: f64, length: f64, beam: f64) -> Vec<(f64, f64)> {
    let (l, b) = (0.5 * length, 0.5 * beam);
    let body = [
        (l, 0.0),
        (0.6 * l, b),
        (-l, b),
        (-l, -b),
        (0.6 * l, -b),
        (l, 0.0),
    ];
    let (s, c) = (psi.sin(), psi.cos());
    body.iter()
        .map(|&(x, y)| (east + x * s + y * c, north + x * c - y * s))
        .collect()
}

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
    let (lo, hi) = (chart.y.0, chart.y.1);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round() {
        assert_eq!(ticks(0.0, 10.0), vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]);
        assert_eq!(tick_label(-0.0), "0");
        assert_eq!(tick_label(2.5), "2.5");
    }

    #[test]
    fn outline_points_forward() {
        let h = hull_outline(0.0, 0.0, std::f64::consts::FRAC_PI_2, 10.0, 2.0);
        // Heading east: the bow (first point) is 5 m east.
        assert!((h[0].0 - 5.0).abs() < 1e-12 && h[0].1.abs() < 1e-12);
    }
}
