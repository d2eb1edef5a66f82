//! The side force and yaw moment of a reversed propeller: why a single-screw ship's bow
//! swings in a crash stop.
//!
//! A right-handed screw turning astern throws its race unevenly onto the stern; the
//! stern is pushed to port and the bow swings to starboard (the seamanship rule; docs/
//! physics.md §6.5). The MMG equations of the paper and of the standard carry no such
//! term, so a crash stop with the rudder amidships ran dead straight. This is the
//! piecewise-linear model of the Osaka University low-speed MMG code for the Esso Osaka
//! (docs/physics.md §6.5 gives the source), for revolutions astern (n < 0) only, with the
//! apparent advance ratio J_s = u/(nD) of the ship's own surge speed:
//!
//! ```text
//! Y_P = ½ρLd (nD)² C_Y(J_s),   N_P = ½ρL²d (nD)² C_N(J_s)
//! C(J_s) = c₁ + c₂J_s   for J_syn ≤ J_s ≤ J_syn0     (e.g. −0.35 … −0.06)
//!          c₃ + c₄J_s   for J_s < J_syn               (headway, little astern)
//!          c₅           for J_s > J_syn0              (nearly stopped, or going astern)
//! ```
//!
//! Multiplied out, (nD)²(c₁ + c₂J_s) = c₁(nD)² + c₂u·nD: no division, and the force
//! vanishes continuously as n → 0. The regions are compared without dividing either:
//! with nD < 0, J_s > J_syn0 ⇔ u < J_syn0·nD. The moment is taken about the point the
//! coefficients were measured about (`moment_reference_x_m` from the model's origin) and
//! moved to the origin, N = N_ref + x_ref·Y.
//!
//! A ship ahead (n ≥ 0) gets nothing here, so every first-quadrant figure keeps its bits.

use crate::spec::{Particulars, ReversedSideForceSpec};

/// The side force of one ship's reversed propeller, folded for the step.
#[derive(Debug, Clone, PartialEq)]
pub struct ReversedSideForce {
    /// c₁ … c₅ of the side force and of the moment.
    pub y: [f64; 5],
    pub n: [f64; 5],
    /// J_syn and J_syn0 (both negative, J_syn < J_syn0).
    pub j_low: f64,
    pub j_high: f64,
    pub diameter: f64,
    /// ½ρLd and ½ρL²d.
    pub y_scale: f64,
    pub n_scale: f64,
    /// Where the moment's coefficients are taken, forward of the model's origin, m.
    pub moment_x: f64,
}

impl ReversedSideForce {
    pub fn new(spec: &ReversedSideForceSpec, p: &Particulars) -> Self {
        let half_rho_l_d = 0.5 * p.water_density_kgpm3 * p.length_m * p.draught_m;
        ReversedSideForce {
            y: spec.y,
            n: spec.n,
            j_low: spec.j_breaks[0],
            j_high: spec.j_breaks[1],
            diameter: p.propeller_diameter_m,
            y_scale: half_rho_l_d,
            n_scale: half_rho_l_d * p.length_m,
            moment_x: spec.moment_reference_x_m,
        }
    }

    /// (Y_P, N_P about the model's origin) at surge speed `u` and revolutions `n`;
    /// `None` for n ≥ 0 (nothing is added, so the sums keep their bits).
    #[inline]
    pub fn forces(&self, u: f64, n: f64) -> Option<(f64, f64)> {
        if n >= 0.0 {
            return None;
        }
        let a = n * self.diameter;
        let a2 = a * a;
        let ua = u * a;
        let (y, m) = (&self.y, &self.n);
        let (cy, cn) = if u < self.j_high * a {
            (y[4] * a2, m[4] * a2)
        } else if u <= self.j_low * a {
            (y[0] * a2 + y[1] * ua, m[0] * a2 + m[1] * ua)
        } else {
            (y[2] * a2 + y[3] * ua, m[2] * a2 + m[3] * ua)
        };
        let side = self.y_scale * cy;
        Some((side, self.n_scale * cn + self.moment_x * side))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Esso Osaka model's coefficients (the ship file's), at full scale.
    fn osaka() -> ReversedSideForce {
        ReversedSideForce {
            y: [-0.000079, 0.00799, -0.00493, -0.00587, -0.000558],
            n: [0.000035, -0.00317, 0.00196, 0.00233, 0.000225],
            j_low: -0.35,
            j_high: -0.06,
            diameter: 9.1,
            y_scale: 0.5 * 1025.0 * 325.0 * 21.8,
            n_scale: 0.5 * 1025.0 * 325.0 * 21.8 * 325.0,
            moment_x: 0.0,
        }
    }

    #[test]
    fn nothing_ahead_or_stopped() {
        let s = osaka();
        assert_eq!(s.forces(5.0, 0.5), None);
        assert_eq!(s.forces(5.0, 0.0), None);
        assert_eq!(s.forces(-1.0, 0.0), None);
    }

    /// Continuous to the data's own rounding: the published c's are given to three
    /// figures, so at J_syn0 the middle line gives −0.0005584 where c₅ is −0.000558
    /// (0.07 %), and 0.0002252 against 0.000225 for the moment (0.1 %).
    #[test]
    fn continuous_across_both_breaks() {
        let s = osaka();
        let n = -1.0;
        let a = n * s.diameter;
        for j in [s.j_low, s.j_high] {
            let u = j * a;
            let below = s.forces(u * (1.0 - 1e-12), n).unwrap();
            let above = s.forces(u * (1.0 + 1e-12), n).unwrap();
            for (x, y) in [(below.0, above.0), (below.1, above.1)] {
                assert!((x - y).abs() <= 2e-3 * x.abs(), "J {j}: {x} vs {y}");
            }
        }
    }

    #[test]
    fn the_bow_swings_to_starboard_as_the_ship_comes_to_rest() {
        // Nearly stopped, full astern: J_s = 0.5/(−1·9.1) ≈ −0.055 > J_syn0: c₅.
        let (y, n) = osaka().forces(0.5, -1.0).unwrap();
        assert!(y < 0.0, "the stern is pushed to port: Y {y}");
        assert!(n > 0.0, "the bow swings to starboard: N {n}");
        // Midway, J_s = −0.2: c₁ + c₂J_s = −0.000079 − 0.001598 for Y.
        let a: f64 = -9.1;
        let (y, _) = osaka().forces(-0.2 * a, -1.0).unwrap();
        let want = 0.5 * 1025.0 * 325.0 * 21.8 * (-0.000079 * a * a + 0.00799 * (-0.2 * a) * a);
        assert!((y - want).abs() <= 1e-9 * want.abs(), "{y} vs {want}");
    }

    #[test]
    fn the_moment_moves_to_the_origin() {
        let mut s = osaka();
        let (y0, n0) = s.forces(2.0, -1.0).unwrap();
        s.moment_x = -10.0;
        let (y1, n1) = s.forces(2.0, -1.0).unwrap();
        assert_eq!(y0, y1);
        assert_eq!(n1, n0 - 10.0 * y0);
    }

    #[test]
    fn a_bad_table_is_refused_naming_its_key() {
        let text = include_str!("../../../config/ships/kvlcc2.toml");
        let good: crate::ShipSpec = toml::from_str(text).unwrap();
        good.validate().unwrap();
        let with = |f: &dyn Fn(&mut ReversedSideForceSpec)| {
            let mut spec = good.clone();
            f(spec
                .propeller
                .as_mut()
                .and_then(|p| p.reversed_side_force.as_mut())
                .unwrap());
            spec.validate().unwrap_err().key
        };
        let key = "propeller.reversed_side_force";
        assert_eq!(
            with(&|s| s.j_breaks = [-0.06, -0.35]),
            format!("{key}.j_breaks")
        );
        assert_eq!(
            with(&|s| s.j_breaks = [-0.35, 0.1]),
            format!("{key}.j_breaks")
        );
        assert_eq!(with(&|s| s.y[2] = f64::NAN), format!("{key}.y"));
        assert_eq!(with(&|s| s.n[4] = f64::INFINITY), format!("{key}.n"));
        assert_eq!(
            with(&|s| s.moment_reference_x_m = 200.0),
            format!("{key}.moment_reference_x_m")
        );
    }
}
