//! A ship definition as data: what a `config/ships/*.toml` file holds.
//!
//! Particulars and limits are dimensional (SI, degrees for angles); hydrodynamic
//! coefficients are the non-dimensional values of the sources, on ½ρLdU² for forces,
//! ½ρL²dU² for moments, ½ρL²d for masses and ½ρL⁴d for inertias, exactly as tabulated,
//! so a file can be checked line by line against its paper. Which equations read them is
//! chosen by the `family` of the `[hydro]` table.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShipSpec {
    pub id: String,
    pub name: String,
    /// Where the numbers come from, for the reader of the file.
    #[serde(default)]
    pub source: String,
    /// Model scale λ relative to the full-scale ship (1 for a full-scale ship).
    #[serde(default = "one")]
    pub scale: f64,
    pub particulars: Particulars,
    pub limits: Limits,
    pub approach: Approach,
    pub hydro: Family,
    #[serde(default)]
    pub low_speed: LowSpeed,
    /// Above-water geometry for wind forces; without it the ship feels no wind.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub windage: Option<crate::wind::Windage>,
    /// The propeller beyond its first quadrant (docs/engine.md §1); without it, the
    /// minimal astern model of docs/physics.md §6.4.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub propeller: Option<PropellerSpec>,
    /// A reversing diesel on a torque-limited shaft (docs/engine.md §2); without it the
    /// revolutions follow their order by the first-order lag of `limits`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub engine: Option<crate::engine::EngineSpec>,
}

/// The ship file's `[propeller]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PropellerSpec {
    /// Id of the four-quadrant Fourier set ([`crate::four_quadrant::SETS`]), joined to the
    /// model's own first-quadrant K_T polynomial.
    pub four_quadrant: String,
    /// The side force and yaw moment of the propeller turning astern
    /// ([`crate::side_force`]); absent: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reversed_side_force: Option<ReversedSideForceSpec>,
}

/// `[propeller.reversed_side_force]`: the piecewise-linear coefficients of
/// [`crate::side_force`], on ½ρLd(nD)² and ½ρL²d(nD)².
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReversedSideForceSpec {
    /// Where the coefficients come from.
    pub source: String,
    /// c₁ … c₅ of the side force Y′.
    pub y: [f64; 5],
    /// c₁ … c₅ of the yaw moment N′ (about `moment_reference_x_m`).
    pub n: [f64; 5],
    /// J_syn < J_syn0 < 0, the two breaks in J_s = u/(nD).
    pub j_breaks: [f64; 2],
    /// Where the moment's coefficients are taken, m forward of the model's origin (the
    /// midship of a paper model whose origin is the centre of gravity: −x_G).
    pub moment_reference_x_m: f64,
}

fn one() -> f64 {
    1.0
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Particulars {
    /// Length between perpendiculars, the model's reference length.
    pub length_m: f64,
    /// Length overall, for AIS dimensions and displays; absent: `length_m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length_overall_m: Option<f64>,
    pub beam_m: f64,
    pub draught_m: f64,
    pub water_density_kgpm3: f64,
    pub propeller_diameter_m: f64,
    pub rudder_area_m2: f64,
    /// Rudder span (height); η = D_P / h_R.
    pub rudder_height_m: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Limits {
    pub max_rudder_deg: f64,
    /// Steering gear rate: 2.32 °/s at full scale (SOLAS II-1/29), × √λ for models.
    pub rudder_rate_degps: f64,
    pub rps_max_ahead: f64,
    /// Most negative revolutions allowed (astern), ≤ 0.
    pub rps_max_astern: f64,
    /// First-order lag of the revolutions toward their order.
    pub engine_time_constant_s: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Approach {
    /// Revolutions of the standard approach condition (steady straight running).
    pub rps: f64,
}

/// Constants of the defined behaviour outside the fitted range (docs/physics.md §6.4). They are
/// engineering choices, not fitted data, and are kept in the ship file for that reason.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LowSpeed {
    /// Astern bollard thrust as a fraction of the ahead bollard thrust K_T(0).
    pub astern_thrust_ratio: f64,
    /// Rudder normal force factor in reversed inflow (going astern).
    pub reversed_flow_rudder_factor: f64,
    /// Drift angle beyond which the hull polynomials are not extrapolated, degrees. The
    /// fits cover small drift; their quartic terms grow without physical meaning beyond.
    pub max_polynomial_drift_deg: f64,
    /// Largest |r′| = |r|L/U fed to the hull polynomials. Near rest r′ grows without
    /// bound and the fits mean nothing there (the paper's N′_rr r′|r′| even drives a
    /// spinning ship); above every manoeuvre's r′ (≈ 1 in a 35° turn).
    pub max_polynomial_yaw_rate: f64,
    /// Cross-flow drag coefficient of the hull sections, damping the part of the yaw rate
    /// beyond `max_polynomial_yaw_rate`: N = −½ρdC_D L⁴/32 (r|r| − r_s|r_s|).
    pub crossflow_drag_coefficient: f64,
}

impl Default for LowSpeed {
    fn default() -> Self {
        LowSpeed {
            astern_thrust_ratio: 0.7,
            reversed_flow_rudder_factor: 0.5,
            max_polynomial_drift_deg: 40.0,
            max_polynomial_yaw_rate: 1.5,
            crossflow_drag_coefficient: 0.8,
        }
    }
}

/// The model family and its coefficients.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "family", rename_all = "kebab-case")]
pub enum Family {
    /// The paper's model (docs/physics.md §2, eqs. 1–9, Table 2), origin at the CG.
    Paper(PaperCoefficients),
    /// The MMG standard method (Yasukawa & Yoshimura 2015), origin at midship.
    MmgStandard(StandardCoefficients),
}

/// Table 2 of the paper, with the switches that resolve its ambiguities (docs/physics.md §3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PaperCoefficients {
    pub m: f64,
    pub m_x: f64,
    pub m_y: f64,
    pub i_zz: f64,
    pub j_zz: f64,
    pub x_uu: f64,
    pub x_bb: f64,
    pub x_br: f64,
    pub x_rr: f64,
    pub x_bbbb: f64,
    pub y_b: f64,
    pub y_r: f64,
    pub y_bb: f64,
    pub y_rr: f64,
    pub y_bbr: f64,
    pub y_brr: f64,
    pub n_b: f64,
    pub n_r: f64,
    pub n_bb: f64,
    pub n_rr: f64,
    pub n_bbr: f64,
    pub n_brr: f64,
    /// Thrust deduction t.
    pub t: f64,
    pub w_p0: f64,
    pub x_p: f64,
    pub c1: f64,
    pub c2: f64,
    pub c3: f64,
    pub tau: f64,
    pub c_p: f64,
    pub t_r: f64,
    pub a_h: f64,
    /// x′_R, the rudder's moment arm in N_R (−0.5, the text's −L/2: docs/physics.md §3 c).
    pub x_r: f64,
    pub x_h: f64,
    /// l′_R in β′_R = β − l′_R r′ (−1.0 = 2x′_R as the text writes β′_R; Table 2's −0.82
    /// is the alternative).
    pub l_r: f64,
    pub w_r0: f64,
    pub gamma_port: f64,
    pub gamma_stbd: f64,
    /// Rudder aspect ratio Λ for Fujii's f_α = 6.13Λ/(2.25 + Λ).
    pub aspect_ratio: f64,
    /// Propeller pitch P, m (slip ratio s uses nP).
    pub pitch_m: f64,
    /// C in u_R² = (1−w_R)²u²{1 + C g(s)}, starboard and port rudder (docs/physics.md §3 b).
    pub c_stbd: f64,
    pub c_port: f64,
    /// Slip ratio form: `paper` s = 1 − (1−w_R)U cos β/(nP), or `propeller-inflow`
    /// s = 1 − (1−w_P)u/(nP) (docs/physics.md §3 e).
    #[serde(default)]
    pub slip: SlipForm,
    /// Rule choosing γ: by the side of the rudder (sign of δ, default) or by the sign of
    /// β′_R as the MMG standard does (docs/physics.md §3 f).
    #[serde(default)]
    pub gamma_rule: GammaRule,
    /// Keep the u² factor in u_R² (default true). `false` reproduces the paper as printed,
    /// which is dimensionally wrong and gives absurd turning circles (docs/physics.md §3 a).
    #[serde(default = "yes")]
    pub rudder_inflow_u2: bool,
}

fn yes() -> bool {
    true
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum SlipForm {
    #[default]
    Paper,
    PropellerInflow,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum GammaRule {
    #[default]
    RudderSide,
    InflowSign,
}

/// MMG standard coefficients (docs/physics.md §4.1, §4.3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StandardCoefficients {
    /// Displacement volume ∇, m³; m = ρ∇.
    pub displacement_m3: f64,
    /// Longitudinal CG position from midship, m, forward positive.
    pub x_g_m: f64,
    /// Yaw radius of gyration about the CG as a fraction of L; I_zG = m (k L)².
    pub k_zz: f64,
    pub m_x: f64,
    pub m_y: f64,
    pub j_z: f64,
    pub r_0: f64,
    pub x_vv: f64,
    pub x_vr: f64,
    pub x_rr: f64,
    pub x_vvvv: f64,
    pub y_v: f64,
    pub y_r: f64,
    pub y_vvv: f64,
    pub y_vvr: f64,
    pub y_vrr: f64,
    pub y_rrr: f64,
    pub n_v: f64,
    pub n_r: f64,
    pub n_vvv: f64,
    pub n_vvr: f64,
    pub n_vrr: f64,
    pub n_rrr: f64,
    pub t_p: f64,
    pub w_p0: f64,
    pub k_0: f64,
    pub k_1: f64,
    pub k_2: f64,
    pub x_p: f64,
    /// Wake (1−w_P)/(1−w_P0) = 1 + (1 − e^{−C₁|β_P|})(C₂ − 1).
    pub c_1: f64,
    pub c_2_plus: f64,
    pub c_2_minus: f64,
    pub t_r: f64,
    pub a_h: f64,
    pub x_h: f64,
    pub x_r: f64,
    pub gamma_r_minus: f64,
    pub gamma_r_plus: f64,
    pub l_r: f64,
    pub epsilon: f64,
    pub kappa: f64,
    pub f_alpha: f64,
}

/// What is wrong with a ship definition, naming the key.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{key}: {reason}")]
pub struct SpecError {
    pub key: String,
    pub reason: String,
}

impl ShipSpec {
    /// Checks the values a ship file can get wrong in ways the parser cannot see.
    pub fn validate(&self) -> Result<(), SpecError> {
        let err = |key: &str, reason: &str| {
            Err(SpecError {
                key: key.to_owned(),
                reason: reason.to_owned(),
            })
        };
        if let Some(key) = crate::non_finite::first_non_finite(self) {
            return err(&key, "must be a finite number");
        }
        let p = &self.particulars;
        let positive = [
            ("scale", self.scale),
            ("particulars.length_m", p.length_m),
            ("particulars.beam_m", p.beam_m),
            ("particulars.draught_m", p.draught_m),
            ("particulars.water_density_kgpm3", p.water_density_kgpm3),
            ("particulars.propeller_diameter_m", p.propeller_diameter_m),
            ("particulars.rudder_area_m2", p.rudder_area_m2),
            ("particulars.rudder_height_m", p.rudder_height_m),
            ("limits.max_rudder_deg", self.limits.max_rudder_deg),
            ("limits.rudder_rate_degps", self.limits.rudder_rate_degps),
            ("limits.rps_max_ahead", self.limits.rps_max_ahead),
            (
                "limits.engine_time_constant_s",
                self.limits.engine_time_constant_s,
            ),
            (
                "low_speed.max_polynomial_drift_deg",
                self.low_speed.max_polynomial_drift_deg,
            ),
            (
                "low_speed.max_polynomial_yaw_rate",
                self.low_speed.max_polynomial_yaw_rate,
            ),
            (
                "low_speed.crossflow_drag_coefficient",
                self.low_speed.crossflow_drag_coefficient,
            ),
        ];
        for (key, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return err(key, &format!("must be a positive number, got {value}"));
            }
        }
        if let Some(loa) = p.length_overall_m {
            if !(loa.is_finite() && loa >= p.length_m) {
                return err(
                    "particulars.length_overall_m",
                    &format!("must be a number ≥ length_m ({}), got {loa}", p.length_m),
                );
            }
        }
        if self.limits.max_rudder_deg > 90.0 {
            return err("limits.max_rudder_deg", "must not exceed 90");
        }
        if !(self.limits.rps_max_astern.is_finite() && self.limits.rps_max_astern <= 0.0) {
            return err("limits.rps_max_astern", "must be a number ≤ 0");
        }
        let a = self.approach.rps;
        if !(a.is_finite() && a > 0.0 && a <= self.limits.rps_max_ahead) {
            return err(
                "approach.rps",
                "must be positive and within limits.rps_max_ahead",
            );
        }
        for (key, value) in [
            (
                "low_speed.astern_thrust_ratio",
                self.low_speed.astern_thrust_ratio,
            ),
            (
                "low_speed.reversed_flow_rudder_factor",
                self.low_speed.reversed_flow_rudder_factor,
            ),
        ] {
            if !(value.is_finite() && (0.0..=1.0).contains(&value)) {
                return err(key, "must be between 0 and 1");
            }
        }
        if let Some(w) = &self.windage {
            for (key, value) in [
                ("windage.length_overall_m", w.length_overall_m),
                ("windage.frontal_area_m2", w.frontal_area_m2),
                ("windage.lateral_area_m2", w.lateral_area_m2),
                ("windage.bridge_height_m", w.bridge_height_m),
                (
                    "windage.lateral_centroid_height_m",
                    w.lateral_centroid_height_m,
                ),
            ] {
                if !(value.is_finite() && value > 0.0) {
                    return err(key, &format!("must be a positive number, got {value}"));
                }
            }
            if !(w.superstructure_area_m2 >= 0.0 && w.superstructure_area_m2 <= w.lateral_area_m2) {
                return err(
                    "windage.superstructure_area_m2",
                    &format!(
                        "must be between 0 and windage.lateral_area_m2 ({}), got {}",
                        w.lateral_area_m2, w.superstructure_area_m2
                    ),
                );
            }
            if w.lateral_centroid_x_m.abs() > 0.5 * w.length_overall_m {
                return err(
                    "windage.lateral_centroid_x_m",
                    &format!(
                        "must lie within the ship's length: |{}| > windage.length_overall_m / 2 = {}",
                        w.lateral_centroid_x_m,
                        0.5 * w.length_overall_m
                    ),
                );
            }
        }
        if let Some(p) = &self.propeller {
            if let Some(sf) = &p.reversed_side_force {
                let key = "propeller.reversed_side_force";
                for (name, values) in [("y", &sf.y), ("n", &sf.n)] {
                    if let Some(v) = values.iter().find(|v| !v.is_finite()) {
                        return err(
                            &format!("{key}.{name}"),
                            &format!("must be finite, not {v}"),
                        );
                    }
                }
                let [low, high] = sf.j_breaks;
                if !(low.is_finite() && high.is_finite() && low < high && high < 0.0) {
                    return err(
                        &format!("{key}.j_breaks"),
                        &format!(
                            "must be [J_syn, J_syn0] with J_syn < J_syn0 < 0, not [{low}, {high}]"
                        ),
                    );
                }
                let half = 0.5 * self.particulars.length_m;
                if sf.moment_reference_x_m.is_nan() || sf.moment_reference_x_m.abs() > half {
                    return err(
                        &format!("{key}.moment_reference_x_m"),
                        &format!(
                            "must lie within the ship's length: |{}| > particulars.length_m / 2 = {half}",
                            sf.moment_reference_x_m
                        ),
                    );
                }
            }
            if crate::four_quadrant::set_by_id(&p.four_quadrant).is_none() {
                let known: Vec<&str> = crate::four_quadrant::SETS.iter().map(|s| s.id).collect();
                return err(
                    "propeller.four_quadrant",
                    &format!(
                        "unknown set {:?}; known: {}",
                        p.four_quadrant,
                        known.join(", ")
                    ),
                );
            }
        }
        if let Some(e) = &self.engine {
            if let Err(e) = e.validate() {
                return Err(SpecError {
                    key: format!("engine.{}", e.key),
                    reason: e.reason,
                });
            }
            if self.propeller.is_none() {
                return err(
                    "engine",
                    "an engine needs the propeller's torque: give [propeller] four_quadrant too",
                );
            }
            if a > e.mcr_rps {
                return err(
                    "approach.rps",
                    &format!("must not exceed engine.mcr_rps {}", e.mcr_rps),
                );
            }
        }
        match &self.hydro {
            Family::Paper(c) => {
                for (key, value) in [
                    ("hydro.m", c.m),
                    ("hydro.i_zz", c.i_zz),
                    ("hydro.aspect_ratio", c.aspect_ratio),
                    ("hydro.pitch_m", c.pitch_m),
                ] {
                    if !(value.is_finite() && value > 0.0) {
                        return err(key, &format!("must be a positive number, got {value}"));
                    }
                }
                if !(c.w_p0 < 1.0 && c.w_p0 > 0.0) {
                    return err("hydro.w_p0", "must be between 0 and 1");
                }
                if c.c_p >= 0.0 {
                    return err(
                        "hydro.c_p",
                        "must be negative (the wake parabola opens down)",
                    );
                }
            }
            Family::MmgStandard(c) => {
                for (key, value) in [
                    ("hydro.displacement_m3", c.displacement_m3),
                    ("hydro.k_zz", c.k_zz),
                    ("hydro.f_alpha", c.f_alpha),
                    ("hydro.epsilon", c.epsilon),
                ] {
                    if !(value.is_finite() && value > 0.0) {
                        return err(key, &format!("must be a positive number, got {value}"));
                    }
                }
                if !(c.w_p0 < 1.0 && c.w_p0 >= 0.0) {
                    return err("hydro.w_p0", "must be in [0, 1)");
                }
            }
        }
        Ok(())
    }
}
