//! The four-quadrant propeller: thrust and torque for every sign of revolutions and
//! inflow, from the Wageningen B-series four-quadrant Fourier fits, joined to the ship's
//! own first-quadrant K_T polynomial (issue 20, item 1; `docs/engine.md`).
//!
//! The advance angle β = atan2(V_A, 0.7πnD) runs over the whole circle (−π, π]: β ∈
//! [0, π/2] ahead (n ≥ 0, V_A ≥ 0), (π/2, π] crash-back (ship ahead, propeller reversed),
//! [−π, −π/2) backing, [−π/2, 0) crash-ahead. Van Lammeren, van Manen & Oosterveld (1969)
//! fitted the open-water tests of the series as Fourier sums,
//! C_T*(β) = Σ A_T(k) cos kβ + B_T(k) sin kβ, the same for C_Q*, with
//! T = ½ρ C_T* (V_A² + (0.7πnD)²)(π/4)D² and Q = ½ρ C_Q* (V_A² + (0.7πnD)²)(π/4)D³, which
//! stay finite when n = 0 (the stopped propeller's drag is C_T*(±π/2)) and when V_A = 0.
//!
//! The join. Where the ship's polynomial is fitted — n > 0 and 0 ≤ V_A ≤ J₀nD, J₀ its
//! zero-thrust advance ratio — the thrust is *exactly* [`Propeller::thrust`], the same
//! expression as before, so no first-quadrant figure moves. Everywhere else the series
//! is used, scaled by s_T = K_T,ship(0)/K_T,series(0) (bollard ahead continuous) and, in
//! the first quadrant only, with its angle stretched so that its zero-thrust angle lands on
//! the ship's β₀ = atan(J₀/0.7π) (thrust continuous at J₀, where both are zero) and
//! π/2 stays put (continuous with the crash-back quadrant). The ship models carry no
//! K_Q, so the torque is the series' everywhere, stretched the same way and scaled by
//! s_Q = K_Q,ship(0)/K_Q,series(0) when K_Q(0) is known, else by s_T.
//!
//! [`TorqueEnvelope`] bounds that torque over the fitted range by a polynomial with a proved
//! error: not a second torque, only what a governed shaft's ṅ needs to know of the series'
//! own (its binade; `lanes/governor.rs`, `governed_n_dot`).
//!
//! Sign conventions: thrust positive ahead; torque positive when the water resists the
//! ahead rotation, so the shaft obeys 2πI ṅ = Q_engine − Q_prop. Everything is `libm` or
//! IEEE arithmetic: the same bits on every x86-64 build.

use std::f64::consts::{FRAC_PI_2, PI};

use super::propeller::Propeller;

pub(crate) mod envelope;
pub use envelope::TorqueEnvelope;

/// One propeller's four-quadrant Fourier fit: C_T* and C_Q* themselves (a table printed as
/// 100·C_T* and −1000·C_Q* is divided out when it is transcribed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FourierSet {
    /// Short name, as a ship file would select it.
    pub id: &'static str,
    pub blades: u32,
    pub area_ratio: f64,
    /// P/D (at 0.7R).
    pub pitch_ratio: f64,
    pub source: &'static str,
    pub a_t: &'static [f64],
    pub b_t: &'static [f64],
    pub a_q: &'static [f64],
    pub b_q: &'static [f64],
}

/// Wageningen B4-70, P/D ≈ 1.0, 21 terms (k = 0..20), values as C_T*, C_Q*.
///
/// The four-quadrant B-series fit of van Lammeren et al. (1969) as tabulated by Roddy, Hess
/// & Faller (2006); these numbers as used in Smogeli's thruster model (Smogeli 2006, NTNU
/// thesis; transcribed in NTNU-MCS MarPowSim). P/D is not printed with them: their K_T(0)
/// = 0.445, 10K_Q(0) = 0.666 and K_T = 0 at J ≈ 1.03 match the B4-70 open-water polynomial
/// of Oosterveld & van Oossanen (1975) at P/D 1.0 (0.455, 0.675, 1.06), not at 0.8.
pub const B4_70_PD10: FourierSet = FourierSet {
    id: "b4-70-pd1.0",
    blades: 4,
    area_ratio: 0.70,
    pitch_ratio: 1.0,
    source: "van Lammeren, van Manen & Oosterveld (1969) SNAME Trans. 77; Roddy, Hess & Faller (2006) NSWCCD-50-TR-2006/004; values of Smogeli (2006)",
    a_t: &[
        2.5350E-02, 1.7820E-01, 1.4674E-02, 2.8054E-02, -1.6328E-02, -5.3041E-02, 6.0605E-04,
        3.6823E-02, -2.5429E-03, -1.7680E-02, 2.7331E-03, 2.1436E-02, -2.4782E-03, 1.2317E-03,
        5.0980E-03, 7.8076E-03, -3.7816E-03, 3.5353E-03, 5.3014E-03, 2.1940E-03, -2.8306E-03,
    ],
    b_t: &[
        0.0, -7.4777E-01, -1.3822E-02, 1.0077E-01, -1.1318E-02, 4.7186E-02, 1.0666E-02,
        -9.0239E-03, -7.8452E-03, 2.3941E-02, 8.0787E-03, -1.4942E-04, -3.1925E-03, 9.2620E-03,
        1.5527E-03, -6.5683E-03, -6.1655E-04, 5.1033E-03, -6.0263E-04, -8.2244E-03, -6.3789E-04,
    ],
    a_q: &[
        2.4645E-03, 2.6718E-02, 1.6056E-03, 6.5822E-03, -2.2497E-03, -7.8062E-03, 2.4126E-04,
        6.1475E-03, -1.6065E-03, -3.3291E-03, 1.2311E-03, 3.1123E-03, -1.2559E-03, 1.3948E-03,
        8.8397E-04, 5.0358E-05, -7.9990E-04, 1.3345E-03, 1.1928E-03, -1.3556E-04, -7.0825E-04,
    ],
    b_q: &[
        0.0, -1.1081E-01, 1.5909E-04, 1.6455E-02, -2.0601E-03, 8.5343E-03, 8.7856E-04,
        -3.1327E-03, -9.6650E-04, 4.3190E-03, 1.2453E-03, 9.5986E-05, -7.9986E-04, 1.5073E-03,
        2.4595E-04, -1.6918E-03, 5.1603E-04, 1.1504E-03, -4.7976E-04, -1.4566E-03, 2.3280E-04,
    ],
};

/// Wageningen B4-70, P/D ≈ 1.4, 31 terms (k = 0..30), three significant figures.
///
/// Roddy, Hess & Faller (2006), Appendix B, as transcribed (100·C_T*, −1000·C_Q*) in the
/// University of Michigan UMFullStop data; divided out here. P/D is not printed with them:
/// K_T(0) = 0.593, 10K_Q(0) = 1.27 and K_T = 0 at J ≈ 1.47 match the B4-70 polynomial at
/// P/D 1.4 (0.624, 1.283, 1.49). Kept to show the sensitivity to the series member.
pub const B4_70_PD14: FourierSet = FourierSet {
    id: "b4-70-pd1.4",
    blades: 4,
    area_ratio: 0.70,
    pitch_ratio: 1.4,
    source: "van Lammeren, van Manen & Oosterveld (1969) SNAME Trans. 77; Roddy, Hess & Faller (2006) NSWCCD-50-TR-2006/004, App. B",
    a_t: &[
        1.89E-02, 2.80E-01, 1.89E-02, 6.00E-03, -1.09E-02, -6.44E-02, -1.56E-03, 5.03E-02,
        -6.39E-04, -2.03E-02, 6.09E-03, 1.89E-02, -4.19E-03, 6.72E-03, 6.42E-03, 7.27E-03,
        -1.75E-03, 1.75E-03, 3.55E-03, 7.97E-04, -9.91E-04, 2.20E-03, -4.75E-04, -5.25E-03,
        5.35E-04, 9.95E-04, -1.62E-03, -3.42E-03, 2.52E-04, 4.63E-05, -2.04E-03,
    ],
    b_t: &[
        0.0, -6.57E-01, -2.31E-03, 7.44E-02, -1.24E-02, 4.79E-02, 7.17E-03, 3.43E-04, -2.94E-03,
        2.01E-02, 2.71E-03, 1.65E-03, -1.80E-03, 1.10E-02, -1.63E-03, -1.31E-02, -3.06E-05,
        4.66E-03, -4.00E-03, -7.46E-03, 1.86E-04, -9.19E-04, -4.17E-03, -3.05E-03, 1.42E-03,
        6.35E-04, -2.74E-03, 9.27E-05, 1.11E-03, -1.78E-04, 6.47E-05,
    ],
    a_q: &[
        6.27E-03, 5.91E-02, -3.48E-03, 4.40E-03, 4.05E-04, -1.18E-02, -3.09E-03, 1.31E-02,
        1.41E-03, -5.68E-03, -2.61E-04, 4.59E-03, 5.81E-04, 1.24E-04, 1.65E-03, 4.35E-03,
        -9.56E-04, -2.01E-03, 6.78E-04, 2.09E-03, -1.00E-04, -1.43E-03, 4.02E-04, 3.48E-04,
        -1.12E-03, -1.82E-03, 3.42E-04, 6.79E-04, -9.00E-04, -8.46E-04, 8.46E-05,
    ],
    b_q: &[
        0.0, -1.37E-01, 6.02E-05, 2.06E-02, -3.36E-03, 8.96E-03, 2.66E-03, 9.82E-04, -2.25E-03,
        8.73E-04, 3.17E-03, 3.32E-03, -2.13E-03, 1.08E-03, 1.36E-03, -2.08E-03, -2.02E-03,
        -3.30E-04, 1.04E-03, -1.34E-03, -1.26E-03, -3.93E-04, 1.53E-04, -1.26E-03, -1.11E-03,
        7.67E-04, 7.11E-04, -7.81E-05, -7.05E-04, 6.64E-04, 6.18E-04,
    ],
};

/// The sets known by id.
pub const SETS: [&FourierSet; 2] = [&B4_70_PD10, &B4_70_PD14];

/// The set with this id.
pub fn set_by_id(id: &str) -> Option<&'static FourierSet> {
    SETS.iter().copied().find(|s| s.id == id)
}

/// (π/8)(0.7π)²: K_T = C_T* × this at J = 0.
const BOLLARD_FACTOR: f64 = 0.125 * PI * (0.49 * PI * PI);

impl FourierSet {
    /// (C_T*, C_Q*) at advance angle β (radians). cos kβ and sin kβ by the angle-addition
    /// recurrence from one `sincos`: deterministic, and one transcendental call per
    /// evaluation (the lane code will want that).
    pub fn coefficients(&self, beta: f64) -> (f64, f64) {
        let (s1, c1) = libm::sincos(beta);
        let (mut s, mut c) = (0.0, 1.0);
        let (mut ct, mut cq) = (0.0, 0.0);
        for k in 0..self.a_t.len() {
            ct += self.a_t[k] * c + self.b_t[k] * s;
            cq += self.a_q[k] * c + self.b_q[k] * s;
            let next_c = c * c1 - s * s1;
            s = s * c1 + c * s1;
            c = next_c;
        }
        (ct, cq)
    }

    /// K_T and K_Q at bollard ahead (J = 0).
    pub fn bollard(&self) -> (f64, f64) {
        let (ct, cq) = self.coefficients(0.0);
        (ct * BOLLARD_FACTOR, cq * BOLLARD_FACTOR)
    }

    /// The zero-thrust advance angle in (0, π/2), by bisection (C_T* falls through zero
    /// once there for every B-series member).
    pub fn zero_thrust_angle(&self) -> f64 {
        let (mut lo, mut hi) = (0.0, FRAC_PI_2);
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if self.coefficients(mid).0 > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }
}

/// β = atan2(V_A, 0.7πnD), the advance angle over the full circle.
#[inline]
pub fn advance_angle(v_a: f64, n: f64, diameter: f64) -> f64 {
    libm::atan2(v_a, 0.7 * PI * n * diameter)
}

/// What is wrong with a four-quadrant propeller definition.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FourQuadrantError {
    #[error("the ship's K_T polynomial (k_0, k_1, k_2 = {0:?}) has no zero at positive J")]
    NoZeroThrust([f64; 3]),
    #[error("K_T(0) = k_0 must be positive, got {0}")]
    BollardThrust(f64),
}

/// The propeller's surge force and shaft torque at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PropellerLoad {
    /// X_P = (1 − t)T, N, positive ahead.
    pub surge_n: f64,
    /// Q, N·m, positive when resisting ahead rotation.
    pub torque_nm: f64,
}

/// A ship's propeller over all four quadrants: its own K_T polynomial where it is fitted,
/// the scaled series elsewhere.
#[derive(Debug, Clone, PartialEq)]
pub struct FourQuadrantPropeller {
    pub series: &'static FourierSet,
    /// The ship's first-quadrant propeller, unchanged.
    pub ship: Propeller,
    diameter: f64,
    /// ½ρ(π/4)D², times (1 − t) for the thrust.
    thrust_area: f64,
    /// ½ρ(π/4)D³.
    torque_area: f64,
    pub j_zero: f64,
    pub s_t: f64,
    pub s_q: f64,
    beta_zero_ship: f64,
    beta_zero_series: f64,
    /// The side force and yaw moment when turning astern, if the ship file gives them.
    pub side: Option<crate::side_force::ReversedSideForce>,
}

impl FourQuadrantPropeller {
    /// `k` is the ship's K_T = k₀ + k₁J + k₂J², `t` its thrust deduction, `kq0` its K_Q(0)
    /// if known (else the torque is scaled as the thrust).
    pub fn new(
        series: &'static FourierSet,
        k: [f64; 3],
        rho: f64,
        t: f64,
        diameter: f64,
        kq0: Option<f64>,
    ) -> Result<Self, FourQuadrantError> {
        let [k0, k1, k2] = k;
        if k0.is_nan() || k0 <= 0.0 {
            return Err(FourQuadrantError::BollardThrust(k0));
        }
        let j_zero = positive_root(k0, k1, k2).ok_or(FourQuadrantError::NoZeroThrust(k))?;
        let (kt_series, kq_series) = series.bollard();
        let s_t = k0 / kt_series;
        let s_q = kq0.map_or(s_t, |q| q / kq_series);
        let area = 0.5 * rho * 0.25 * PI * diameter * diameter;
        Ok(FourQuadrantPropeller {
            series,
            // The astern ratio of the minimal model is never reached through this type.
            ship: Propeller::new(k, rho, t, diameter, 0.0),
            diameter,
            thrust_area: (1.0 - t) * area,
            torque_area: area * diameter,
            j_zero,
            s_t,
            s_q,
            beta_zero_ship: libm::atan(j_zero / (0.7 * PI)),
            beta_zero_series: series.zero_thrust_angle(),
            side: None,
        })
    }

    /// The same propeller with (or without) the side force it gives turning astern.
    pub fn with_side_force(self, side: Option<crate::side_force::ReversedSideForce>) -> Self {
        FourQuadrantPropeller { side, ..self }
    }

    /// True where the ship's own polynomial gives the thrust: n > 0, 0 ≤ V_A ≤ J₀nD.
    #[inline]
    pub fn in_ship_range(&self, v_a: f64, n: f64) -> bool {
        n > 0.0 && v_a >= 0.0 && v_a <= self.j_zero * n * self.diameter
    }

    /// The series angle that stands for the ship's β: stretched in the first quadrant so
    /// that the zero-thrust angles coincide, the identity elsewhere.
    #[inline]
    pub fn series_angle(&self, beta: f64) -> f64 {
        let (b0, s0) = (self.beta_zero_ship, self.beta_zero_series);
        if !(0.0..=FRAC_PI_2).contains(&beta) {
            beta
        } else if beta <= b0 {
            beta * (s0 / b0)
        } else {
            s0 + (beta - b0) * ((FRAC_PI_2 - s0) / (FRAC_PI_2 - b0))
        }
    }

    /// The batched code's constants (see [`crate::lanes::consts::PropConsts`]).
    pub(crate) fn lane_consts(&self) -> crate::lanes::consts::PropConsts {
        let (b0, s0) = (self.beta_zero_ship, self.beta_zero_series);
        crate::lanes::consts::PropConsts {
            on: 1.0,
            diameter: self.diameter,
            j_zero: self.j_zero,
            s_t: self.s_t,
            s_q: self.s_q,
            thrust_area: self.thrust_area,
            torque_area: self.torque_area,
            beta_zero_ship: b0,
            beta_zero_series: s0,
            stretch_low: self.stretch_low(),
            stretch_high: self.stretch_high(),
            ..self.side_lane_consts()
        }
    }

    /// The first-quadrant stretch's slope below the ship's β₀, s₀/β₀.
    fn stretch_low(&self) -> f64 {
        self.beta_zero_series / self.beta_zero_ship
    }

    /// The slope above β₀, (π/2 − s₀)/(π/2 − β₀).
    fn stretch_high(&self) -> f64 {
        (FRAC_PI_2 - self.beta_zero_series) / (FRAC_PI_2 - self.beta_zero_ship)
    }

    /// The side force's part of [`Self::lane_consts`] (zeros, `side_on` 0, without one).
    fn side_lane_consts(&self) -> crate::lanes::consts::PropConsts {
        let Some(sf) = &self.side else {
            return crate::lanes::consts::PropConsts::default();
        };
        crate::lanes::consts::PropConsts {
            side_on: 1.0,
            side_y1: sf.y[0],
            side_y2: sf.y[1],
            side_y3: sf.y[2],
            side_y4: sf.y[3],
            side_y5: sf.y[4],
            side_n1: sf.n[0],
            side_n2: sf.n[1],
            side_n3: sf.n[2],
            side_n4: sf.n[3],
            side_n5: sf.n[4],
            side_j_low: sf.j_low,
            side_j_high: sf.j_high,
            side_diameter: sf.diameter,
            side_y_scale: sf.y_scale,
            side_n_scale: sf.n_scale,
            side_moment_x: sf.moment_x,
            ..crate::lanes::consts::PropConsts::default()
        }
    }

    /// Surge force and torque for axial inflow `v_a` at the disc and revolutions `n`.
    pub fn load(&self, v_a: f64, n: f64) -> PropellerLoad {
        let nd = 0.7 * PI * n * self.diameter;
        let v2 = v_a * v_a + nd * nd;
        if v2 == 0.0 {
            return PropellerLoad {
                surge_n: 0.0,
                torque_nm: 0.0,
            };
        }
        let (ct, cq) = self
            .series
            .coefficients(self.series_angle(libm::atan2(v_a, nd)));
        let torque_nm = self.s_q * cq * v2 * self.torque_area;
        let surge_n = if self.in_ship_range(v_a, n) {
            self.ship.thrust(v_a, n)
        } else {
            self.s_t * ct * v2 * self.thrust_area
        };
        PropellerLoad { surge_n, torque_nm }
    }
}

/// The smallest positive root of k₀ + k₁J + k₂J² (k₀ > 0).
fn positive_root(k0: f64, k1: f64, k2: f64) -> Option<f64> {
    if k2 == 0.0 {
        return (k1 < 0.0).then(|| -k0 / k1);
    }
    let disc = k1 * k1 - 4.0 * k2 * k0;
    if disc < 0.0 {
        return None;
    }
    let sq = disc.sqrt();
    // Both roots, the cancellation-free way.
    let q = -0.5 * (k1 + if k1 >= 0.0 { sq } else { -sq });
    let roots = [q / k2, if q != 0.0 { k0 / q } else { f64::NAN }];
    roots
        .into_iter()
        .filter(|j| *j > 0.0)
        .min_by(|a, b| a.total_cmp(b))
}

#[cfg(test)]
mod tests;
