//! The paper's MMG model of the Esso Osaka 3 m tanker model (docs/physics.md §2, eqs. 1–9,
//! Table 2), origin at the centre of gravity.
//!
//! The paper's printing has gaps and typos; each is resolved here as in docs/physics.md §3,
//! with the alternatives kept as switches in the ship file ([`PaperCoefficients`]):
//!
//! - **u² in u_R²** (eq. 9): u_R² = (1−w_R)²u²{1 + C g(s)}. Without u² the equation is
//!   dimensionally wrong; `rudder_inflow_u2 = false` restores the print for comparison.
//! - **C** (eq. 9) is not given; C = 1 reproduces the area-weighted momentum model
//!   exactly, so both `c_stbd` and `c_port` default to 1.
//! - **x_R = −0.82 vs "x_R = −L/2"**: x′_R = −0.5 is the moment arm in N_R; the inflow
//!   angle uses a separate l′_R in β′_R = β − l′_R r′, −1.0 (= 2x′_R as the text writes it).
//! - **Cross terms of Y_H and N_H** (eq. 3) lack an r′: read (Y′_ββr β + Y′_βrr r′) β r′.
//! - **N_H on ½ρLdU²** is a typo for ½ρL²dU².
//! - **Λ = 1.539 (Table 1) vs λ = 1.599 (Table 2)**: Table 1's 1.539; h_R from Table 2.
//! - **Signs**: β = atan2(−v, u), r′ = rL/U; δ > 0 (starboard rudder) turns to starboard.
//! - **γ** by the side of the rudder: γ_stbd for δ ≥ 0, γ_port for δ < 0.
//! - **Slip ratio** as printed, s = 1 − (1−w_R)U cos β/(nP); the propeller-inflow form is a
//!   switch.
//! - **Wake** (eq. 5) as printed, with its argument v′ + x′_P r′ saturated at the
//!   parabola's vertex τ/(2|C′_P|) so that 1 − w_P never turns down or negative at low
//!   speed; 1 − w_P is *not* clipped at 1 (hard turns legitimately exceed it).
//!
//! Every term is formed dimensionally (U² multiplied into each polynomial term), which
//! keeps the forces finite down to U = 0 (docs/physics.md §6.1). Going astern and reversed
//! revolutions use the minimal defined model of docs/physics.md §6.4, whose constants live in
//! the ship file's `[low_speed]` table.

use super::forces::Forces;
use super::four_quadrant::FourQuadrantPropeller;
use super::kinematics::{clamp_abs, saturated_ratio, yaw_rate_split, Helm, Motion};
use super::lanes::consts::{flag, PaperConsts};
use super::propeller::Propeller;
use super::spec::{GammaRule, LowSpeed, PaperCoefficients, Particulars, SlipForm};

/// The paper's model with every dimensional constant precomputed.
#[derive(Debug, Clone, PartialEq)]
pub struct PaperModel {
    c: PaperCoefficients,
    length: f64,
    /// ½ρLd, the force scale (times U²).
    half_rho_l_d: f64,
    /// ½ρL²d, the moment scale (times U²).
    half_rho_l2_d: f64,
    pub inv_surge_mass: f64,
    pub inv_sway_mass: f64,
    pub inv_yaw_inertia: f64,
    surge_mass: f64,
    sway_mass: f64,
    rho: f64,
    /// w_R0 / w_P0 of w_R = w_R0 w_P / w_P0.
    rudder_wake_ratio: f64,
    propeller: Propeller,
    /// ½ρA_R f_α.
    rudder_scale: f64,
    /// η = D_P / h_R.
    eta: f64,
    /// Saturation of v′ + x′_P r′ at the wake parabola's vertex τ/(2|C′_P|).
    wake_arg_max: f64,
    max_drift_rad: f64,
    max_yaw_rate: f64,
    crossflow_cd: f64,
    reversed_flow_factor: f64,
}

impl PaperModel {
    pub fn new(p: &Particulars, c: &PaperCoefficients, low: &LowSpeed) -> Self {
        let rho = p.water_density_kgpm3;
        let l = p.length_m;
        let d = p.draught_m;
        // Table 2's masses are primed on ½ρL²d and the inertias on ½ρL⁴d.
        let mass_scale = 0.5 * rho * l * l * d;
        let inertia_scale = mass_scale * l * l;
        let m = c.m * mass_scale;
        let surge_mass = m + c.m_x * mass_scale;
        let sway_mass = m + c.m_y * mass_scale;
        let yaw_inertia = (c.i_zz + c.j_zz) * inertia_scale;
        // Fujii's formula, eq. 8.
        let f_alpha = 6.13 * c.aspect_ratio / (2.25 + c.aspect_ratio);
        let dp = p.propeller_diameter_m;
        PaperModel {
            c: c.clone(),
            length: l,
            half_rho_l_d: 0.5 * rho * l * d,
            half_rho_l2_d: 0.5 * rho * l * l * d,
            inv_surge_mass: 1.0 / surge_mass,
            inv_sway_mass: 1.0 / sway_mass,
            inv_yaw_inertia: 1.0 / yaw_inertia,
            surge_mass,
            sway_mass,
            rho,
            rudder_wake_ratio: c.w_r0 / c.w_p0,
            propeller: Propeller::new([c.c1, c.c2, c.c3], rho, c.t, dp, low.astern_thrust_ratio),
            rudder_scale: 0.5 * rho * p.rudder_area_m2 * f_alpha,
            eta: dp / p.rudder_height_m,
            wake_arg_max: c.tau / (2.0 * c.c_p.abs()),
            max_drift_rad: low.max_polynomial_drift_deg.to_radians(),
            max_yaw_rate: low.max_polynomial_yaw_rate,
            crossflow_cd: low.crossflow_drag_coefficient,
            reversed_flow_factor: low.reversed_flow_rudder_factor,
        }
    }

    /// Accelerations (u̇, v̇, ṙ) from eq. 1 for through-water motion and actuators.
    #[inline]
    pub fn accelerations(
        &self,
        m: &Motion,
        helm: &Helm,
        n: f64,
        external: Option<&Forces>,
    ) -> [f64; 3] {
        self.accelerations_with(m, helm, n, external, None).0
    }

    /// [`Self::accelerations`] with a four-quadrant propeller, and its torque.
    #[inline]
    pub fn accelerations_with(
        &self,
        m: &Motion,
        helm: &Helm,
        n: f64,
        external: Option<&Forces>,
        fq: Option<&FourQuadrantPropeller>,
    ) -> ([f64; 3], f64) {
        let (mut f, torque) = self.forces_and_torque(m, helm, n, fq);
        // Added only when present, so that calm water is bit for bit the calm result.
        if let Some(e) = external {
            f.x += e.x;
            f.y += e.y;
            f.n += e.n;
        }
        let (u, v, r) = (m.u, m.v, m.r);
        let acc = [
            (f.x + self.sway_mass * v * r) * self.inv_surge_mass,
            (f.y - self.surge_mass * u * r) * self.inv_sway_mass,
            f.n * self.inv_yaw_inertia,
        ];
        (acc, torque)
    }

    /// X, Y, N of eq. 2 (calm water: the disturbance terms are applied by the caller).
    pub fn forces(&self, u: f64, v: f64, r: f64, delta: f64, n: f64) -> Forces {
        self.forces_at(&Motion::new(u, v, r), &Helm::new(delta), n)
    }

    #[inline]
    pub fn forces_at(&self, m: &Motion, helm: &Helm, n: f64) -> Forces {
        self.forces_and_torque(m, helm, n, None).0
    }

    /// [`Self::forces_at`] with the four-quadrant propeller `fq` giving the thrust where
    /// the polynomial is not fitted, and its torque (0 without).
    #[inline]
    pub fn forces_and_torque(
        &self,
        m: &Motion,
        helm: &Helm,
        n: f64,
        fq: Option<&FourQuadrantPropeller>,
    ) -> (Forces, f64) {
        let hull = self.hull(m);
        let wake = self.wake_factor(m);
        let (x_p, torque) = match fq {
            None => (self.propeller_thrust(m.u * wake, n), 0.0),
            Some(fq) => {
                let load = fq.load(m.u * wake, n);
                (load.surge_n, load.torque_nm)
            }
        };
        let rudder = self.rudder(m, helm, n, wake);
        let mut f = Forces {
            x: hull.x + x_p + rudder.x,
            y: hull.y + rudder.y,
            n: hull.n + rudder.n,
        };
        // Astern revolutions: the reversed propeller's side force, added only then.
        if let Some((y_p, n_p)) = fq.and_then(|fq| fq.side.as_ref()?.forces(m.u, n)) {
            f.y += y_p;
            f.n += n_p;
        }
        (f, torque)
    }

    /// Hull forces, eq. 3. Going astern the hull is taken as fore-aft symmetric
    /// (docs/physics.md §6.4): mirroring through the midship plane maps (u, v, r) to
    /// (−u, v, −r) and (X, Y, N) to (−X, Y, −N).
    #[inline]
    pub fn hull(&self, m: &Motion) -> Forces {
        if m.u >= 0.0 {
            self.hull_ahead(m, m.r)
        } else {
            let f = self.hull_ahead(m, -m.r);
            Forces {
                x: -f.x,
                y: f.y,
                n: -f.n,
            }
        }
    }

    /// Eq. 3 multiplied out by U², so that every term is finite at U = 0: U²r′ = rLU,
    /// U²r′² = (rL)², U²βr′ = βrLU, U²βr′² = β(rL)². Drift and yaw rate are held at the
    /// edge of the fitted range (`[low_speed]`), and yaw beyond it is damped by cross-flow
    /// drag, so that a ship turning on the spot slows its turn.
    fn hull_ahead(&self, m: &Motion, r: f64) -> Forces {
        let c = &self.c;
        let speed = m.speed;
        let u2 = speed * speed;
        let b = clamp_abs(m.beta, self.max_drift_rad);
        let (rl, n_crossflow) =
            yaw_rate_split(r * self.length, speed, self.max_yaw_rate, self.crossflow_cd);
        // Products of the primed variables, each already multiplied by U².
        let b_u2 = b * u2;
        let r_u2 = rl * speed;
        let rr_u2 = rl * rl;
        let x = c.x_uu * u2
            + c.x_bb * b * b_u2
            + c.x_br * b * r_u2
            + c.x_rr * rr_u2
            + c.x_bbbb * b * b * b * b_u2;
        // Cross terms read (Y′_ββr β + Y′_βrr r′) β r′: the print lacks the second r′.
        let y = c.y_b * b_u2
            + c.y_r * r_u2
            + c.y_bb * b * b.abs() * u2
            + c.y_rr * rl * rl.abs()
            + c.y_bbr * b * b * r_u2
            + c.y_brr * b * rr_u2;
        let nn = c.n_b * b_u2
            + c.n_r * r_u2
            + c.n_bb * b * b.abs() * u2
            + c.n_rr * rl * rl.abs()
            + c.n_bbr * b * b * r_u2
            + c.n_brr * b * rr_u2
            + n_crossflow;
        Forces {
            x: self.half_rho_l_d * x,
            y: self.half_rho_l_d * y,
            // ½ρL²dU², not the printed ½ρLdU².
            n: self.half_rho_l2_d * nn,
        }
    }

    /// 1 − w_P, eq. 5, as printed, with its argument v′ + x′_P r′ saturated at the vertex
    /// of the parabola. Going astern the propeller sees no hull wake (w_P = 0).
    #[inline]
    pub fn wake_factor(&self, m: &Motion) -> f64 {
        if m.u < 0.0 {
            return 1.0;
        }
        let c = &self.c;
        let z = saturated_ratio(m.v + c.x_p * self.length * m.r, m.speed, self.wake_arg_max);
        (1.0 - c.w_p0) + c.tau * z.abs() + c.c_p * z * z
    }

    /// X_P, eqs. 4–5, for the axial inflow u_p = u(1−w_P) and revolutions n, with
    /// K_T = C₁ + C₂J + C₃J² (see [`Propeller::thrust`] for every sign of n and u_p).
    #[inline]
    pub fn propeller_thrust(&self, u_p: f64, n: f64) -> f64 {
        self.propeller.thrust(u_p, n)
    }

    /// Rudder forces, eqs. 6–9.
    fn rudder(&self, m: &Motion, helm: &Helm, n: f64, wake: f64) -> Forces {
        let c = &self.c;
        let (u, r, speed) = (m.u, m.r, m.speed);
        let stbd = helm.delta >= 0.0;
        let big_c = if stbd { c.c_stbd } else { c.c_port };
        // w_R = w_R0 w_P / w_P0 (eq. 9); with no hull wake astern, none at the rudder.
        let w_p = 1.0 - wake;
        let w_r = if u >= 0.0 {
            self.rudder_wake_ratio * w_p
        } else {
            0.0
        };
        let one_w_r = 1.0 - w_r;
        // b = (1−w_R)u, the rudder's inflow without the propeller race; u = U cos β.
        let b = one_w_r * u;
        let u_r2 = if u >= 0.0 {
            let base = if c.rudder_inflow_u2 {
                b * b
            } else {
                one_w_r * one_w_r
            };
            base + big_c * self.race_term(u, wake, one_w_r, n)
        } else {
            b * b
        };
        // β′_R = β − l′_R r′, formed as (βU − l′_R rL)/U saturated at ±π/2. Going astern
        // the kinematics are mirrored as for the hull, and the inflow-angle term changes
        // sign (reversed flow, docs/physics.md §6.4).
        let beta = m.beta;
        let (r_m, flow_sign, factor) = if u >= 0.0 {
            (r, 1.0, 1.0)
        } else {
            (-r, -1.0, self.reversed_flow_factor)
        };
        let beta_r = saturated_ratio(
            beta * speed - c.l_r * r_m * self.length,
            speed,
            std::f64::consts::FRAC_PI_2,
        );
        let gamma = match c.gamma_rule {
            GammaRule::RudderSide => {
                if stbd {
                    c.gamma_stbd
                } else {
                    c.gamma_port
                }
            }
            GammaRule::InflowSign => {
                if beta_r >= 0.0 {
                    c.gamma_stbd
                } else {
                    c.gamma_port
                }
            }
        };
        // sin α_R = sin δ cos(γβ′_R) − cos δ sin(γβ′_R), with δ's sine and cosine shared.
        let (sin_g, cos_g) = libm::sincos(flow_sign * gamma * beta_r);
        let (sin_d, cos_d) = (helm.sin, helm.cos);
        let f_n = factor * self.rudder_scale * u_r2 * (sin_d * cos_g - cos_d * sin_g);
        Forces {
            x: -(1.0 - c.t_r) * f_n * sin_d,
            y: -(1.0 + c.a_h) * f_n * cos_d,
            n: -(c.x_r + c.a_h * c.x_h) * self.length * f_n * cos_d,
        }
    }

    /// The propeller race's addition to u_R², (1−w_R)²u² C g(s) without the C, in the
    /// bollard-safe form η K s (2 − (2−K)s)(nP)² (docs/physics.md §6.1): (1−w_R)u = (1−s)nP
    /// cancels the (1−s)² of g(s). The slip is clamped to [0, 1]: below 0 the propeller
    /// is windmilling and adds nothing, so the term vanishes continuously as n → 0; for
    /// n ≤ 0 there is no race on the rudder.
    fn race_term(&self, u: f64, wake: f64, one_w_r: f64, n: f64) -> f64 {
        if n <= 0.0 {
            return 0.0;
        }
        let c = &self.c;
        let np = n * c.pitch_m;
        let inflow = match c.slip {
            SlipForm::Paper => one_w_r * u,
            SlipForm::PropellerInflow => wake * u,
        };
        let s = (1.0 - inflow / np).clamp(0.0, 1.0);
        let k = 0.6 * wake / one_w_r;
        let race = self.eta * k * s * (2.0 - (2.0 - k) * s) * np * np;
        if c.rudder_inflow_u2 {
            race
        } else {
            // The literal print: (1−w_R)² C g(s), dimensionless (docs/physics.md §3 a).
            let g_den = (1.0 - s) * (1.0 - s);
            if g_den > 0.0 {
                one_w_r * one_w_r * race / (np * np * g_den)
            } else {
                0.0
            }
        }
    }

    pub fn density(&self) -> f64 {
        self.rho
    }

    /// The constants of the batched formulas ([`crate::lanes::batch`]), folded as the formulas
    /// above combine them.
    pub(crate) fn lane_consts(&self) -> PaperConsts {
        let c = &self.c;
        let p = &self.propeller;
        PaperConsts {
            x_uu: c.x_uu,
            x_bb: c.x_bb,
            x_br: c.x_br,
            x_rr: c.x_rr,
            x_bbbb: c.x_bbbb,
            y_b: c.y_b,
            y_r: c.y_r,
            y_bb: c.y_bb,
            y_rr: c.y_rr,
            y_bbr: c.y_bbr,
            y_brr: c.y_brr,
            n_b: c.n_b,
            n_r: c.n_r,
            n_bb: c.n_bb,
            n_rr: c.n_rr,
            n_bbr: c.n_bbr,
            n_brr: c.n_brr,
            one_w_p0: 1.0 - c.w_p0,
            x_p_l: c.x_p * self.length,
            tau: c.tau,
            c_p: c.c_p,
            rudder_x: -(1.0 - c.t_r),
            rudder_y: -(1.0 + c.a_h),
            rudder_n: -(c.x_r + c.a_h * c.x_h) * self.length,
            l_r: c.l_r,
            gamma_port: c.gamma_port,
            gamma_stbd: c.gamma_stbd,
            pitch_m: c.pitch_m,
            c_stbd: c.c_stbd,
            c_port: c.c_port,
            slip_propeller_inflow: flag(c.slip == SlipForm::PropellerInflow),
            gamma_by_inflow: flag(c.gamma_rule == GammaRule::InflowSign),
            rudder_inflow_u2: flag(c.rudder_inflow_u2),
            length: self.length,
            half_rho_l_d: self.half_rho_l_d,
            half_rho_l2_d: self.half_rho_l2_d,
            inv_surge_mass: self.inv_surge_mass,
            inv_sway_mass: self.inv_sway_mass,
            inv_yaw_inertia: self.inv_yaw_inertia,
            surge_mass: self.surge_mass,
            sway_mass: self.sway_mass,
            rudder_wake_ratio: self.rudder_wake_ratio,
            k0: p.k[0],
            k1: p.k[1],
            k2: p.k[2],
            thrust_scale: p.thrust_scale,
            inv_diameter: p.inv_diameter,
            inv_diameter2: p.inv_diameter2,
            astern_ratio: p.astern_ratio,
            rudder_scale: self.rudder_scale,
            rudder_scale_astern: self.reversed_flow_factor * self.rudder_scale,
            eta: self.eta,
            wake_arg_max: self.wake_arg_max,
            max_drift_rad: self.max_drift_rad,
            max_yaw_rate: self.max_yaw_rate,
            crossflow_cd: self.crossflow_cd,
        }
    }
}
