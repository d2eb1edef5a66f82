//! The MMG standard method (Yasukawa & Yoshimura 2015, J Mar Sci Technol 20:37–52), as
//! transcribed in docs/physics.md §4.1, origin at midship.
//!
//! - Equations of motion with the CG offset x_G (docs/physics.md §4.1).
//! - Hull: X′_H = −R′₀ + X′_vv v′² + X′_vr v′r′ + X′_rr r′² + X′_vvvv v′⁴ and the odd cubic
//!   polynomials in v′, r′ for Y′_H and N′_H, on ½ρLdU² and ½ρL²dU².
//! - Propeller: X_P = (1−t_P)ρn²D⁴K_T(J_P), wake (1−w_P)/(1−w_P0) =
//!   1 + (1 − e^{−C₁|β_P|})(C₂ − 1), β_P = β − x′_P r′, C₂ = C₂⁺ for β_P > 0, else C₂⁻.
//!   (The grouping matters: one public code misplaces the parentheses, docs/physics.md §4.4.)
//! - Rudder: u_R = εu(1−w_P)√(η{1 + κ(√(1 + 8K_T/(πJ²)) − 1)}² + 1 − η), written in the
//!   low-speed form of the Osaka code, v_R = Uγ_Rβ_R with β_R = β − l′_R r′ and γ_R = γ_R⁺
//!   for β_R > 0, γ_R⁻ otherwise; F_N = ½ρA_R f_α U_R² sin α_R, α_R = δ − atan(v_R/u_R).
//!
//! Low speed (docs/physics.md §6.1): every hull term is multiplied out by U², v′ is bounded by 1
//! and held at the fitted drift, and r′ is held at `low_speed.max_polynomial_yaw_rate`
//! (above any manoeuvre's r′), which makes the cubic U²r′³ = (rL)²r′ finite at U = 0;
//! yaw beyond that is damped by cross-flow drag, as for the paper's model. Astern and reversed revolutions use the minimal
//! model of docs/physics.md §6.4, as for the paper's model.

use super::forces::Forces;
use super::four_quadrant::FourQuadrantPropeller;
use super::kinematics::{clamp_abs, saturated_ratio, yaw_rate_split, Helm, Motion};
use super::lanes::consts::StandardConsts;
use super::propeller::Propeller;
use super::spec::{LowSpeed, Particulars, StandardCoefficients};

#[derive(Debug, Clone, PartialEq)]
pub struct StandardModel {
    c: StandardCoefficients,
    length: f64,
    diameter: f64,
    half_rho_l_d: f64,
    half_rho_l2_d: f64,
    mass: f64,
    surge_mass: f64,
    inv_surge_mass: f64,
    sway_mass: f64,
    x_g: f64,
    /// Inverse of the sway–yaw mass matrix [[m+m_y, x_G m], [x_G m, I_zG + x_G²m + J_z]].
    inv_sway_yaw: [[f64; 2]; 2],
    propeller: Propeller,
    rudder_scale: f64,
    eta: f64,
    max_drift_sin: f64,
    max_yaw_rate: f64,
    crossflow_cd: f64,
    reversed_flow_factor: f64,
}

impl StandardModel {
    pub fn new(p: &Particulars, c: &StandardCoefficients, low: &LowSpeed) -> Self {
        let rho = p.water_density_kgpm3;
        let l = p.length_m;
        let d = p.draught_m;
        let mass_scale = 0.5 * rho * l * l * d;
        let m = rho * c.displacement_m3;
        let i_zg = m * (c.k_zz * l) * (c.k_zz * l);
        let j_z = c.j_z * mass_scale * l * l;
        let sway_mass = m + c.m_y * mass_scale;
        let x_g = c.x_g_m;
        let sway_yaw =
            nalgebra::Matrix2::new(sway_mass, x_g * m, x_g * m, i_zg + x_g * x_g * m + j_z);
        let inv = sway_yaw
            .try_inverse()
            .unwrap_or_else(nalgebra::Matrix2::zeros);
        let dp = p.propeller_diameter_m;
        StandardModel {
            c: c.clone(),
            length: l,
            diameter: dp,
            half_rho_l_d: 0.5 * rho * l * d,
            half_rho_l2_d: 0.5 * rho * l * l * d,
            mass: m,
            surge_mass: m + c.m_x * mass_scale,
            inv_surge_mass: 1.0 / (m + c.m_x * mass_scale),
            sway_mass,
            x_g,
            inv_sway_yaw: [[inv[(0, 0)], inv[(0, 1)]], [inv[(1, 0)], inv[(1, 1)]]],
            propeller: Propeller::new(
                [c.k_0, c.k_1, c.k_2],
                rho,
                c.t_p,
                dp,
                low.astern_thrust_ratio,
            ),
            rudder_scale: 0.5 * rho * p.rudder_area_m2 * c.f_alpha,
            eta: dp / p.rudder_height_m,
            max_drift_sin: libm::sin(low.max_polynomial_drift_deg.to_radians()),
            max_yaw_rate: low.max_polynomial_yaw_rate,
            crossflow_cd: low.crossflow_drag_coefficient,
            reversed_flow_factor: low.reversed_flow_rudder_factor,
        }
    }

    /// (u̇, v̇_m, ṙ) from the equations of motion about midship.
    #[inline]
    pub fn accelerations(
        &self,
        motion: &Motion,
        helm: &Helm,
        n: f64,
        external: Option<&Forces>,
    ) -> [f64; 3] {
        self.accelerations_with(motion, helm, n, external, None).0
    }

    /// [`Self::accelerations`] with a four-quadrant propeller, and its torque.
    #[inline]
    pub fn accelerations_with(
        &self,
        motion: &Motion,
        helm: &Helm,
        n: f64,
        external: Option<&Forces>,
        fq: Option<&FourQuadrantPropeller>,
    ) -> ([f64; 3], f64) {
        let (mut f, torque) = self.forces_and_torque(motion, helm, n, fq);
        // Added only when present, so that calm water is bit for bit the calm result.
        if let Some(e) = external {
            f.x += e.x;
            f.y += e.y;
            f.n += e.n;
        }
        let (u, v, r) = (motion.u, motion.v, motion.r);
        let m = self.mass;
        let u_dot = (f.x + self.sway_mass * v * r + self.x_g * m * r * r) * self.inv_surge_mass;
        let rhs_y = f.y - self.surge_mass * u * r;
        let rhs_n = f.n - self.x_g * m * u * r;
        let a = &self.inv_sway_yaw;
        let acc = [
            u_dot,
            a[0][0] * rhs_y + a[0][1] * rhs_n,
            a[1][0] * rhs_y + a[1][1] * rhs_n,
        ];
        (acc, torque)
    }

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
        let u_p = m.u * wake;
        let (x_p, torque) = match fq {
            None => (self.propeller_thrust(u_p, n), 0.0),
            Some(fq) => {
                let load = fq.load(u_p, n);
                (load.surge_n, load.torque_nm)
            }
        };
        let rudder = self.rudder(m, helm, n, u_p);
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

    /// Hull forces; astern by the fore-aft mirror of docs/physics.md §6.4.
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

    fn hull_ahead(&self, m: &Motion, r: f64) -> Forces {
        let c = &self.c;
        let (v, speed) = (m.v, m.speed);
        let u2 = speed * speed;
        // v′ = v/U is at most 1 in magnitude; beyond the fitted drift it is held.
        let vp = clamp_abs(saturated_ratio(v, speed, 1.0), self.max_drift_sin);
        let (rl, n_crossflow) =
            yaw_rate_split(r * self.length, speed, self.max_yaw_rate, self.crossflow_cd);
        // r′ itself, for U²r′³ = (rL)²r′; bounded by the hold above.
        let rs = saturated_ratio(rl, speed, self.max_yaw_rate);
        let v_u2 = vp * u2;
        let r_u2 = rl * speed;
        let rr_u2 = rl * rl;
        let x = -c.r_0 * u2
            + c.x_vv * vp * v_u2
            + c.x_vr * vp * r_u2
            + c.x_rr * rr_u2
            + c.x_vvvv * vp * vp * vp * v_u2;
        let y = c.y_v * v_u2
            + c.y_r * r_u2
            + c.y_vvv * vp * vp * v_u2
            + c.y_vvr * vp * vp * r_u2
            + c.y_vrr * vp * rr_u2
            + c.y_rrr * rr_u2 * rs;
        let nn = c.n_v * v_u2
            + c.n_r * r_u2
            + c.n_vvv * vp * vp * v_u2
            + c.n_vvr * vp * vp * r_u2
            + c.n_vrr * vp * rr_u2
            + c.n_rrr * rr_u2 * rs
            + n_crossflow;
        Forces {
            x: self.half_rho_l_d * x,
            y: self.half_rho_l_d * y,
            n: self.half_rho_l2_d * nn,
        }
    }

    /// 1 − w_P, exponential form; β_P = β − x′_P r′ formed as (βU − x′_P rL)/U and held at
    /// ±π at low speed, where e^{−C₁|β_P|} is negligible anyway. No hull wake astern.
    #[inline]
    pub fn wake_factor(&self, m: &Motion) -> f64 {
        if m.u < 0.0 {
            return 1.0;
        }
        let c = &self.c;
        let beta_p = saturated_ratio(
            m.beta * m.speed - c.x_p * m.r * self.length,
            m.speed,
            std::f64::consts::PI,
        );
        let c_2 = if beta_p > 0.0 {
            c.c_2_plus
        } else {
            c.c_2_minus
        };
        (1.0 - c.w_p0) * (1.0 + (1.0 - libm::exp(-c.c_1 * beta_p.abs())) * (c_2 - 1.0))
    }

    /// X_P = (1−t_P)ρn²D⁴K_T(J_P) (see [`Propeller::thrust`] for every sign of n and u_p).
    #[inline]
    pub fn propeller_thrust(&self, u_p: f64, n: f64) -> f64 {
        self.propeller.thrust(u_p, n)
    }

    fn rudder(&self, m: &Motion, helm: &Helm, n: f64, u_p: f64) -> Forces {
        let c = &self.c;
        let (u, r, speed, beta) = (m.u, m.r, m.speed, m.beta);
        let (u_r, r_m, flow_sign, factor) = if u >= 0.0 {
            // √(u_p² + 8K_T n²D²/π) with K_T n²D² = k₀n²D² + k₁nDu_p + k₂u_p²; for n ≤ 0
            // the race is evaluated at n = 0 (no race, continuous through n = 0).
            let n_race = n.max(0.0);
            let nd = n_race * self.diameter;
            let kt_n2d2 = c.k_0 * nd * nd + c.k_1 * nd * u_p + c.k_2 * u_p * u_p;
            let jet = (u_p * u_p + (8.0 / std::f64::consts::PI) * kt_n2d2)
                .max(0.0)
                .sqrt();
            let inner = u_p + c.kappa * (jet - u_p);
            let u_r = c.epsilon * (self.eta * inner * inner + (1.0 - self.eta) * u_p * u_p).sqrt();
            (u_r, r, 1.0, 1.0)
        } else {
            // Reversed inflow: no race; |u_R| with the inflow-angle term reversed.
            let u_r = c.epsilon * u_p.abs();
            (u_r, -r, -1.0, self.reversed_flow_factor)
        };
        // v_R = Uγ_Rβ_R = γ_R(βU − l′_R rL): no division by U.
        let beta_r_u = beta * speed - c.l_r * r_m * self.length;
        let gamma = if beta_r_u > 0.0 {
            c.gamma_r_plus
        } else {
            c.gamma_r_minus
        };
        let v_r = gamma * beta_r_u;
        let (sin_d, cos_d) = (helm.sin, helm.cos);
        // U_R² sin α_R = U_R (u_R sin δ − v_R cos δ), α_R = δ − atan(v_R/u_R).
        let u_r_total = (u_r * u_r + v_r * v_r).sqrt();
        let f_n = factor * self.rudder_scale * u_r_total * (u_r * sin_d - flow_sign * v_r * cos_d);
        Forces {
            x: -(1.0 - c.t_r) * f_n * sin_d,
            y: -(1.0 + c.a_h) * f_n * cos_d,
            n: -(c.x_r + c.a_h * c.x_h) * self.length * f_n * cos_d,
        }
    }

    /// The constants of the batched formulas ([`crate::lanes::batch`]), folded as the formulas
    /// above combine them.
    pub(crate) fn lane_consts(&self) -> StandardConsts {
        let c = &self.c;
        let p = &self.propeller;
        let a = &self.inv_sway_yaw;
        StandardConsts {
            minus_r_0: -c.r_0,
            x_vv: c.x_vv,
            x_vr: c.x_vr,
            x_rr: c.x_rr,
            x_vvvv: c.x_vvvv,
            y_v: c.y_v,
            y_r: c.y_r,
            y_vvv: c.y_vvv,
            y_vvr: c.y_vvr,
            y_vrr: c.y_vrr,
            y_rrr: c.y_rrr,
            n_v: c.n_v,
            n_r: c.n_r,
            n_vvv: c.n_vvv,
            n_vvr: c.n_vvr,
            n_vrr: c.n_vrr,
            n_rrr: c.n_rrr,
            one_w_p0: 1.0 - c.w_p0,
            minus_c_1: -c.c_1,
            c_2_plus_m1: c.c_2_plus - 1.0,
            c_2_minus_m1: c.c_2_minus - 1.0,
            x_p: c.x_p,
            l_r: c.l_r,
            gamma_r_plus: c.gamma_r_plus,
            gamma_r_minus: c.gamma_r_minus,
            kappa: c.kappa,
            epsilon: c.epsilon,
            rudder_x: -(1.0 - c.t_r),
            rudder_y: -(1.0 + c.a_h),
            rudder_n: -(c.x_r + c.a_h * c.x_h) * self.length,
            length: self.length,
            diameter: self.diameter,
            half_rho_l_d: self.half_rho_l_d,
            half_rho_l2_d: self.half_rho_l2_d,
            sway_mass: self.sway_mass,
            surge_mass: self.surge_mass,
            inv_surge_mass: self.inv_surge_mass,
            x_g_m: self.x_g * self.mass,
            inv_00: a[0][0],
            inv_01: a[0][1],
            inv_10: a[1][0],
            inv_11: a[1][1],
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
            one_eta: 1.0 - self.eta,
            max_drift_sin: self.max_drift_sin,
            max_yaw_rate: self.max_yaw_rate,
            crossflow_cd: self.crossflow_cd,
        }
    }
}
