//! Shallow water: the MMG standard model's coefficients at a water depth h.
//!
//! As the keel nears the bottom the water under the hull can no longer pass beneath it,
//! so the hull's sway and yaw damping rise (two to four times by h/T = 1.2), the wake
//! grows and the rudder's flow straightening changes: the ship becomes more course-stable
//! and its turning circle grows. These are the Kijima-type empirical factors (Kijima,
//! Nakiri, Tsutsui & Matsunaga, MARSIM & ICSM 1990, as summarised by Taimuri et al.,
//! Ocean Engineering 2020, doi:10.1016/j.oceaneng.2020.108103, and implemented in
//! `nikpau/mmgdynamics`), docs/physics.md §7.4: deep value × factor, from the length L,
//! beam B, draught T, block coefficient C_b and depth h; and, because that set leaves the
//! resistance alone, R′₀ × (1 + 0.388λ²), λ = T/h (Furukawa et al. 2016, as the earlier
//! mmgdynamics had it).
//!
//! Two choices of ours, because the regressions are not exact at their ends:
//! - they are not 1 in deep water (KVLCC2's Y′_r factor is 0.87 at h/T = 4), so every
//!   factor is taken relative to its value at h = 4T, and h ≥ 4T is deep water — continuous
//!   at 4T, and exactly the deep model beyond it;
//! - the cubic fits leave their data between the sampled depths (KVLCC2's N′_vrr factor
//!   dips to 0.2 at h/T = 2), so each factor is held within [0.5, 6].
//!
//! The factors are evaluated once, for a given depth, into a new coefficient set (as the
//! published code does when a vessel is created): the step itself is unchanged. Depths
//! below h/T = 1.2, the shallowest case of the regressions' sources, are refused.

use crate::spec::{Family, ShipSpec, SpecError, StandardCoefficients};

/// The shallowest h/T the factors are used at.
pub const MIN_DEPTH_RATIO: f64 = 1.2;
/// From this h/T on the water is deep: every factor is 1.
pub const DEEP_DEPTH_RATIO: f64 = 4.0;
const FACTOR_RANGE: (f64, f64) = (0.5, 6.0);

/// The multipliers of the deep-water coefficients at one depth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Factors {
    /// Y′_v; Y′_r; N′_v; N′_r.
    pub y_v: f64,
    pub y_r: f64,
    pub n_v: f64,
    pub n_r: f64,
    /// X′_vv, X′_vvvv, Y′_vvv, N′_vvv, Y′_vvr, Y′_vrr.
    pub f_yv: f64,
    /// X′_rr.
    pub f_nr: f64,
    /// X′_vr.
    pub f_yr: f64,
    /// Y′_rrr, N′_rrr.
    pub g_nr: f64,
    pub n_vvr: f64,
    pub n_vrr: f64,
    /// w_P0.
    pub w_p0: f64,
    /// 1 − t_P.
    pub one_t_p: f64,
    /// γ_R (both sides).
    pub gamma_r: f64,
    /// R′₀: 1 + 0.388λ² (Furukawa et al. 2016, in `nikpau/mmgdynamics` before its Kijima
    /// set; the Kijima set leaves the resistance alone, and without it a ship at fixed
    /// revolutions would go faster in shallow water, not slower).
    pub r_0: f64,
}

impl Factors {
    pub const DEEP: Factors = Factors {
        y_v: 1.0,
        y_r: 1.0,
        n_v: 1.0,
        n_r: 1.0,
        f_yv: 1.0,
        f_nr: 1.0,
        f_yr: 1.0,
        g_nr: 1.0,
        n_vvr: 1.0,
        n_vrr: 1.0,
        w_p0: 1.0,
        one_t_p: 1.0,
        gamma_r: 1.0,
        r_0: 1.0,
    };

    /// The regressions as published, at depth `h` (no renormalisation, no bounds).
    pub fn kijima(l: f64, b: f64, t: f64, c_b: f64, h: f64) -> Factors {
        let ht = h / t - 1.0;
        let lam = t / h;
        let p = |x: f64, k: i32| libm::pow(x, f64::from(k));
        let k0 = 1.0 + 0.0775 / p(ht, 2) - 0.011 / p(ht, 3) + 0.000068 / p(ht, 5);
        let k1 = -0.0643 / ht + 0.0724 / p(ht, 2) - 0.0113 / p(ht, 3) + 0.0000767 / p(ht, 5);
        let k2 = if b / t <= 4.0 {
            0.0342 / ht
        } else {
            0.137 * b / (ht * t)
        };
        let q = c_b * b * (1.0 + b / l) * (1.0 + b / l) / t;
        let f_nr = k0 + 0.5 * k1 * q + k2 * q * q / 3.0;
        let cubic = |a: [f64; 3]| 1.0 + a[0] * lam + a[1] * lam * lam + a[2] * lam * lam * lam;
        let x = c_b * b / t;
        let y = c_b * t / b;
        let s = c_b * b / l;
        let q_w = c_b * l / t;
        let p_t = c_b * l / b;
        let gamma_r = if lam <= -0.332 * t / b + 0.581 {
            1.0 + (-541.0 / 4.0 + 2432.95 * s - 10137.7 * s * s) * libm::pow(lam, 4.81)
        } else {
            1.0 + (-5129.0 / 500.0 + 178.207 * s - (2745.0 / 4.0) * s * s)
                * (-1927.0 / 500.0 + 2733.0 * lam / 200.0 - 2617.0 * lam * lam / 250.0)
        };
        Factors {
            y_v: 1.0 / libm::pow(1.0 - lam, 0.4 * c_b * b / t) - lam,
            y_r: cubic([
                -5.5 * x * x + 26.0 * x - 31.5,
                37.0 * x * x - 185.0 * x + 230.0,
                -38.0 * x * x + 197.0 * x - 250.0,
            ]),
            n_v: k0 + k1 * q + k2 * q * q,
            n_r: 1.0 / libm::pow(1.0 - lam, -14.28 * t / l + 1.5) - lam,
            f_yv: 1.5 * f_nr - 0.5,
            f_nr,
            f_yr: k0 + 0.4 * k1 * q + (24.0 / 105.0) * k2 * q * q,
            g_nr: k0 + (8.0 / 15.0) * k1 * q + (40.0 / 105.0) * k2 * q * q,
            n_vvr: cubic([91.0 * y - 25.0, -515.0 * y + 144.0, 508.0 * y - 143.0]),
            n_vrr: cubic([40.0 * x - 88.0, -295.0 * x + 645.0, 312.0 * x - 678.0]),
            w_p0: 1.0 + (-4.932 + 0.6425 * q_w - 0.0165 * q_w * q_w) * libm::pow(lam, 1.655),
            one_t_p: 1.0
                + (29.495 - 14.089 * p_t + 1.6486 * p_t * p_t)
                    * (1.0 / 250.0 - 7.0 * lam / 200.0 - 13.0 * lam * lam / 125.0),
            gamma_r,
            r_0: 1.0 + 0.388 * lam * lam,
        }
    }

    /// The factors Wheelhouse applies at depth `h`: relative to h = 4T, each within
    /// [0.5, 6]; [`Factors::DEEP`] from 4T on.
    pub fn at_depth(l: f64, b: f64, t: f64, c_b: f64, h: f64) -> Factors {
        if h >= DEEP_DEPTH_RATIO * t {
            return Factors::DEEP;
        }
        let at = Factors::kijima(l, b, t, c_b, h);
        let deep = Factors::kijima(l, b, t, c_b, DEEP_DEPTH_RATIO * t);
        let r = |a: f64, d: f64| (a / d).clamp(FACTOR_RANGE.0, FACTOR_RANGE.1);
        Factors {
            y_v: r(at.y_v, deep.y_v),
            y_r: r(at.y_r, deep.y_r),
            n_v: r(at.n_v, deep.n_v),
            n_r: r(at.n_r, deep.n_r),
            f_yv: r(at.f_yv, deep.f_yv),
            f_nr: r(at.f_nr, deep.f_nr),
            f_yr: r(at.f_yr, deep.f_yr),
            g_nr: r(at.g_nr, deep.g_nr),
            n_vvr: r(at.n_vvr, deep.n_vvr),
            n_vrr: r(at.n_vrr, deep.n_vrr),
            w_p0: r(at.w_p0, deep.w_p0),
            one_t_p: r(at.one_t_p, deep.one_t_p),
            gamma_r: r(at.gamma_r, deep.gamma_r),
            r_0: r(at.r_0, deep.r_0),
        }
    }
}

impl StandardCoefficients {
    /// These coefficients with the shallow-water factors `f` applied.
    pub fn in_shallow_water(&self, f: &Factors) -> StandardCoefficients {
        StandardCoefficients {
            x_vv: self.x_vv * f.f_yv,
            x_vvvv: self.x_vvvv * f.f_yv,
            y_vvv: self.y_vvv * f.f_yv,
            n_vvv: self.n_vvv * f.f_yv,
            y_vvr: self.y_vvr * f.f_yv,
            y_vrr: self.y_vrr * f.f_yv,
            x_rr: self.x_rr * f.f_nr,
            x_vr: self.x_vr * f.f_yr,
            n_v: self.n_v * f.n_v,
            y_rrr: self.y_rrr * f.g_nr,
            n_rrr: self.n_rrr * f.g_nr,
            y_v: self.y_v * f.y_v,
            n_r: self.n_r * f.n_r,
            y_r: self.y_r * f.y_r,
            n_vvr: self.n_vvr * f.n_vvr,
            n_vrr: self.n_vrr * f.n_vrr,
            w_p0: self.w_p0 * f.w_p0,
            t_p: 1.0 - (1.0 - self.t_p) * f.one_t_p,
            gamma_r_minus: self.gamma_r_minus * f.gamma_r,
            gamma_r_plus: self.gamma_r_plus * f.gamma_r,
            r_0: self.r_0 * f.r_0,
            ..self.clone()
        }
    }
}

/// `spec` in water `depth_m` deep, with `key` naming the depth in a refusal. Deep water
/// (h ≥ 4T) returns the spec unchanged, so its figures keep their bits.
pub fn in_depth(spec: &ShipSpec, depth_m: f64, key: &str) -> Result<ShipSpec, SpecError> {
    let p = &spec.particulars;
    let t = p.draught_m;
    let refuse = |reason: String| SpecError {
        key: key.to_owned(),
        reason,
    };
    if !(depth_m.is_finite() && depth_m >= MIN_DEPTH_RATIO * t) {
        return Err(refuse(format!(
            "must be at least {MIN_DEPTH_RATIO} × the draught of {} ({:.2} m), the shallowest \
             depth the shallow-water corrections were fitted to; not {depth_m}",
            spec.id,
            MIN_DEPTH_RATIO * t
        )));
    }
    if depth_m >= DEEP_DEPTH_RATIO * t {
        return Ok(spec.clone());
    }
    let Family::MmgStandard(c) = &spec.hydro else {
        return Err(refuse(format!(
            "{} is a paper-family model, which has no shallow-water correction yet (only the \
             MMG standard family does); give a depth of at least {:.1} m (4 × draught) or none",
            spec.id,
            DEEP_DEPTH_RATIO * t
        )));
    };
    let c_b = c.displacement_m3 / (p.length_m * p.beam_m * t);
    let f = Factors::at_depth(p.length_m, p.beam_m, t, c_b, depth_m);
    let mut out = spec.clone();
    out.hydro = Family::MmgStandard(c.in_shallow_water(&f));
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    // KVLCC2 full scale (docs/physics.md §7.4).
    const L: f64 = 320.0;
    const B: f64 = 58.0;
    const T: f64 = 20.8;
    const CB: f64 = 0.81;

    #[test]
    fn the_regressions_reproduce_the_published_code_at_h_t_1_5_and_1_2() {
        // Values of the mmgdynamics formulas for KVLCC2 (C_b 0.81), to three figures.
        let close = |a: f64, b: f64| (a - b).abs() < 0.006 * b.abs();
        let f = Factors::kijima(L, B, T, CB, 1.5 * T);
        for (got, want) in [
            (f.y_v, 2.031),
            (f.y_r, 1.172),
            (f.n_v, 2.134),
            (f.n_r, 1.208),
            (f.f_yv, 1.849),
            (f.n_vvr, 0.820),
            (f.n_vrr, 1.007),
            (f.w_p0, 1.262),
            (f.one_t_p, 1.036),
            (f.gamma_r, 1.672),
        ] {
            assert!(close(got, want), "h/T 1.5: {got} vs {want}");
        }
        let f = Factors::kijima(L, B, T, CB, 1.2 * T);
        for (got, want) in [(f.y_v, 4.214), (f.n_r, 1.952), (f.gamma_r, 1.294)] {
            assert!(close(got, want), "h/T 1.2: {got} vs {want}");
        }
    }

    #[test]
    fn deep_from_four_draughts_and_continuous_there() {
        assert_eq!(Factors::at_depth(L, B, T, CB, 4.0 * T), Factors::DEEP);
        assert_eq!(Factors::at_depth(L, B, T, CB, 100.0 * T), Factors::DEEP);
        let near = Factors::at_depth(L, B, T, CB, 4.0 * T * (1.0 - 1e-9));
        for v in [near.y_v, near.y_r, near.n_r, near.n_vrr, near.gamma_r] {
            assert!((v - 1.0).abs() < 1e-6, "{v}");
        }
    }

    #[test]
    fn damping_rises_as_the_water_shoals_and_factors_stay_bounded() {
        let mut last = Factors::DEEP;
        for h_t in [3.0, 2.0, 1.5, 1.3, 1.2] {
            let f = Factors::at_depth(L, B, T, CB, h_t * T);
            assert!(f.y_v > last.y_v && f.n_v > last.n_v, "h/T {h_t}: {f:?}");
            for v in [
                f.y_v, f.y_r, f.n_v, f.n_r, f.f_yv, f.n_vvr, f.n_vrr, f.gamma_r,
            ] {
                assert!((0.5..=6.0).contains(&v), "h/T {h_t}: {f:?}");
            }
            last = f;
        }
    }
}
