//! A manoeuvre's history, and reading values off it between samples.

use crate::physics::{Controls, ShipState};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    pub t: f64,
    pub state: ShipState,
    pub controls: Controls,
    pub distance_m: f64,
}

/// The first time the heading change (signed toward `side`, +1 starboard / −1 port)
/// reaches `angle_rad`, and the interpolated sample there.
pub fn first_heading_crossing(samples: &[Sample], side: f64, angle_rad: f64) -> Option<Sample> {
    let psi0 = samples.first()?.state.psi_rad;
    let change = |s: &Sample| side * (s.state.psi_rad - psi0);
    samples.windows(2).find_map(|w| {
        let (a, b) = (change(&w[0]), change(&w[1]));
        (a < angle_rad && b >= angle_rad).then(|| lerp(&w[0], &w[1], (angle_rad - a) / (b - a)))
    })
}

/// Linear interpolation of position, time and distance between two samples.
fn lerp(a: &Sample, b: &Sample, f: f64) -> Sample {
    let mix = |x: f64, y: f64| x + f * (y - x);
    let mut s = *a;
    s.t = mix(a.t, b.t);
    s.distance_m = mix(a.distance_m, b.distance_m);
    s.state.x_m = mix(a.state.x_m, b.state.x_m);
    s.state.y_m = mix(a.state.y_m, b.state.y_m);
    s.state.psi_rad = mix(a.state.psi_rad, b.state.psi_rad);
    s.state.u_mps = mix(a.state.u_mps, b.state.u_mps);
    s.state.v_mps = mix(a.state.v_mps, b.state.v_mps);
    s.state.r_radps = mix(a.state.r_radps, b.state.r_radps);
    s
}

/// The time series as CSV, one row per integrator step.
pub fn to_csv(samples: &[Sample]) -> String {
    let mut out = String::from(
        "t_s,x_m,y_m,heading_deg,u_mps,v_mps,r_degps,speed_mps,rudder_deg,rudder_order_deg,rps,rps_order,distance_m\n",
    );
    for s in samples {
        let st = &s.state;
        out.push_str(&format!(
            "{:.3},{:.4},{:.4},{:.4},{:.6},{:.6},{:.6},{:.6},{:.4},{:.4},{:.5},{:.5},{:.4}\n",
            s.t,
            st.x_m,
            st.y_m,
            st.psi_rad.to_degrees(),
            st.u_mps,
            st.v_mps,
            st.r_radps.to_degrees(),
            st.speed_mps(),
            st.rudder_rad.to_degrees(),
            s.controls.rudder_order_rad.to_degrees(),
            st.rps,
            s.controls.rps_order,
            s.distance_m
        ));
    }
    out
}
