//! The constants the batched force formulas read, one flat record per ship model, and
//! their lane form.
//!
//! Each record is plain `f64`s (switches of the ship file become 0.0/1.0 flags, tested as
//! lane masks), built once per [`crate::ShipModel`] from the same precomputed values the
//! scalar model structs hold, so every coefficient's origin is documented where it is
//! computed: [`crate::paper::PaperModel::new`], [`crate::standard::StandardModel::new`],
//! [`crate::wind::WindModel::new`], [`crate::actuators::Actuators::from_limits`].
//!
//! Why per-lane parameters rather than one model per group: a fleet mixes models freely
//! (the server's traffic), and grouping by model would leave partial groups for every
//! model in every chunk. A group only has to share the *family* (which formulas run);
//! its lanes may hold different models. When all four lanes share one model (the common
//! case, and always the single-ship path) the record is broadcast with `splat`, which
//! gives the same lane values as the gather, so the choice never changes a result.

use super::simd::F;

/// What a record's lane form is made of: [`F`], four lanes, or the eight and sixteen lanes
/// of the `F` of [`crate::lanes::wide8`] and [`crate::lanes::wide16`]. The records and their lane forms are declared
/// once here for every width (the wider copies of the lane code name them through aliases), so
/// a model's constants are made once whichever copy steps it.
pub trait LaneVec: Copy + std::fmt::Debug {
    /// Lanes in the vector.
    const LANES: usize;
    /// Lane `i` holds `f(i)`.
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self;
    /// Every lane holds `x`.
    fn splat(x: f64) -> Self;
}

/// Declares a record of `f64` constants and its lane form with `gather` and `splat`.
macro_rules! lane_record {
    ($(#[$m:meta])* $scalar:ident => $lanes:ident { $($(#[$fm:meta])* $f:ident),* $(,)? }) => {
        $(#[$m])*
        #[derive(Debug, Clone, Copy, PartialEq, Default)]
        pub struct $scalar { $($(#[$fm])* pub $f: f64),* }

        /// Lane form: lane `i` holds the constants of the ship in lane `i`.
        #[derive(Debug, Clone, Copy)]
        pub struct $lanes<V = F> { $(pub $f: V),* }

        impl<V: LaneVec> $lanes<V> {
            /// Lane `i` from `p[i]`; `p` has one record per lane.
            #[inline]
            pub fn gather(p: &[&$scalar]) -> Self {
                assert_eq!(p.len(), V::LANES, "one record per lane");
                $lanes { $($f: V::from_fn(|i| p[i].$f)),* }
            }

            #[inline]
            pub fn splat(p: &$scalar) -> Self {
                $lanes { $($f: V::splat(p.$f)),* }
            }
        }
    };
}

lane_record! {
    /// Steering gear and engine (see [`crate::actuators`]).
    GearConsts => GearLanes {
        max_rudder_rad, rudder_rate_radps, rps_max_ahead, rps_max_astern,
        engine_time_constant_s,
    }
}

lane_record! {
    /// The paper's model (see [`crate::paper`]); products of constants that the scalar
    /// formulas form left to right are folded here in the same order, so the lane code
    /// rounds exactly as the scalar reference does.
    PaperConsts => PaperLanes {
        x_uu, x_bb, x_br, x_rr, x_bbbb,
        y_b, y_r, y_bb, y_rr, y_bbr, y_brr,
        n_b, n_r, n_bb, n_rr, n_bbr, n_brr,
        /// 1 − w_P0.
        one_w_p0,
        /// x′_P L.
        x_p_l,
        tau, c_p,
        /// −(1 − t_R), −(1 + a_H), −(x′_R + a_H x′_H) L.
        rudder_x, rudder_y, rudder_n,
        /// l′_R (times r, then L, as the scalar formula).
        l_r,
        gamma_port, gamma_stbd, pitch_m, c_stbd, c_port,
        /// 1.0: slip from the propeller inflow; 0.0: the paper's form.
        slip_propeller_inflow,
        /// 1.0: γ by the sign of β′_R; 0.0: by the side of the rudder.
        gamma_by_inflow,
        /// 1.0: keep u² in u_R² (default); 0.0: the literal print.
        rudder_inflow_u2,
        length, half_rho_l_d, half_rho_l2_d,
        inv_surge_mass, inv_sway_mass, inv_yaw_inertia, surge_mass, sway_mass,
        rudder_wake_ratio,
        k0, k1, k2, thrust_scale, inv_diameter, inv_diameter2, astern_ratio,
        /// ½ρA_R f_α ahead, and times the reversed-flow factor astern.
        rudder_scale, rudder_scale_astern,
        eta, wake_arg_max, max_drift_rad, max_yaw_rate, crossflow_cd,
    }
}

lane_record! {
    /// The MMG standard model (see [`crate::standard`]).
    StandardConsts => StandardLanes {
        /// −R′₀.
        minus_r_0,
        x_vv, x_vr, x_rr, x_vvvv,
        y_v, y_r, y_vvv, y_vvr, y_vrr, y_rrr,
        n_v, n_r, n_vvv, n_vvr, n_vrr, n_rrr,
        /// 1 − w_P0, −C₁, C₂⁺ − 1, C₂⁻ − 1.
        one_w_p0, minus_c_1, c_2_plus_m1, c_2_minus_m1,
        x_p, l_r, gamma_r_plus, gamma_r_minus, kappa, epsilon,
        /// −(1 − t_R), −(1 + a_H), −(x′_R + a_H x′_H) L.
        rudder_x, rudder_y, rudder_n,
        length, diameter, half_rho_l_d, half_rho_l2_d,
        sway_mass, surge_mass, inv_surge_mass,
        /// x_G m.
        x_g_m,
        inv_00, inv_01, inv_10, inv_11,
        k0, k1, k2, thrust_scale, inv_diameter, inv_diameter2, astern_ratio,
        rudder_scale, rudder_scale_astern,
        /// η and 1 − η.
        eta, one_eta,
        max_drift_sin, max_yaw_rate, crossflow_cd,
    }
}

lane_record! {
    /// Fujiwara's wind regression (see [`crate::wind`]); `present` is 0.0 for a ship file
    /// without `[windage]`, whose other constants are then zero and never used.
    WindConsts => WindLanes {
        present,
        c_over_l, c_cf,
        head_lf, head_xli, head_alf, head_yli,
        stern_lf, stern_xli, stern_alf, stern_yli,
        x_scale, y_scale, n_scale,
    }
}

lane_record! {
    /// The four-quadrant propeller (see [`crate::four_quadrant::FourQuadrantPropeller`]);
    /// `on` is 0.0 for a ship file without `[propeller]`, whose other constants are then
    /// zero and never used.
    PropConsts => PropLanes {
        on,
        diameter,
        /// J₀: the polynomial is fitted for 0 ≤ V_A ≤ J₀nD.
        j_zero,
        s_t, s_q,
        /// ½ρ(π/4)D²(1 − t) and ½ρ(π/4)D³.
        thrust_area, torque_area,
        /// β₀ of the ship and of the series, and the two slopes of the first-quadrant
        /// stretch, s₀/β₀ and (π/2 − s₀)/(π/2 − β₀).
        beta_zero_ship, beta_zero_series, stretch_low, stretch_high,
        /// The reversed propeller's side force ([`crate::side_force::ReversedSideForce`]);
        /// `side_on` is 0.0 without one, and its constants are then zero and never used.
        side_on,
        side_y1, side_y2, side_y3, side_y4, side_y5,
        side_n1, side_n2, side_n3, side_n4, side_n5,
        side_j_low, side_j_high, side_diameter, side_y_scale, side_n_scale, side_moment_x,
    }
}

/// The most Fourier terms of any set ([`crate::four_quadrant::SETS`]); shorter sets are
/// padded with zeros, whose terms add exactly nothing.
pub const FOURIER_TERMS: usize = 31;

/// A four-quadrant set's coefficients, zero-padded to [`FOURIER_TERMS`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FourierConsts {
    pub a_t: [f64; FOURIER_TERMS],
    pub b_t: [f64; FOURIER_TERMS],
    pub a_q: [f64; FOURIER_TERMS],
    pub b_q: [f64; FOURIER_TERMS],
    /// The leading terms that carry a coefficient (0 without a set): past them all four
    /// are the +0.0 padding. Counted once here, since a group of different models is
    /// gathered every step; see [`FourierLanes::terms`].
    pub terms: usize,
}

impl Default for FourierConsts {
    fn default() -> Self {
        FourierConsts {
            a_t: [0.0; FOURIER_TERMS],
            b_t: [0.0; FOURIER_TERMS],
            a_q: [0.0; FOURIER_TERMS],
            b_q: [0.0; FOURIER_TERMS],
            terms: 0,
        }
    }
}

impl FourierConsts {
    pub fn of(set: &crate::four_quadrant::FourierSet) -> Self {
        let pad = |c: &[f64]| {
            let mut out = [0.0; FOURIER_TERMS];
            out[..c.len()].copy_from_slice(c);
            out
        };
        let mut c = FourierConsts {
            a_t: pad(set.a_t),
            b_t: pad(set.b_t),
            a_q: pad(set.a_q),
            b_q: pad(set.b_q),
            terms: 0,
        };
        // Bits, not `!= 0.0`: a −0.0 coefficient is not padding and is kept.
        let used = |k: usize| {
            [c.a_t[k], c.b_t[k], c.a_q[k], c.b_q[k]]
                .iter()
                .any(|x| x.to_bits() != 0)
        };
        c.terms = (0..FOURIER_TERMS)
            .rev()
            .find(|&k| used(k))
            .map_or(0, |k| k + 1);
        c
    }
}

/// Lane form of [`FourierConsts`].
#[derive(Debug, Clone, Copy)]
pub struct FourierLanes<V = F> {
    pub a_t: [V; FOURIER_TERMS],
    pub b_t: [V; FOURIER_TERMS],
    pub a_q: [V; FOURIER_TERMS],
    pub b_q: [V; FOURIER_TERMS],
    /// How many leading terms the series must sum: past them every coefficient of every
    /// lane is +0.0, the zero padding of a shorter set (21 terms of B4-70 P/D 1.0 among
    /// 31), whose terms add exactly nothing (see [`crate::lanes::shaft::series_load`]).
    /// At least 2, so a NaN angle still reaches the sums as it did.
    pub terms: usize,
}

impl<V: LaneVec> FourierLanes<V> {
    /// Lane `i` from `p[i]`; `p` has one record per lane.
    pub fn gather(p: &[&FourierConsts]) -> Self {
        assert_eq!(p.len(), V::LANES, "one record per lane");
        let g = |f: fn(&FourierConsts) -> &[f64; FOURIER_TERMS]| {
            std::array::from_fn(|k| V::from_fn(|i| f(p[i])[k]))
        };
        let terms = p.iter().map(|c| c.terms).max().unwrap_or(0).max(2);
        FourierLanes {
            a_t: g(|c| &c.a_t),
            b_t: g(|c| &c.b_t),
            a_q: g(|c| &c.a_q),
            b_q: g(|c| &c.b_q),
            terms,
        }
    }

    pub fn splat(p: &FourierConsts) -> Self {
        Self::gather(&vec![p; V::LANES])
    }
}

/// The terms of the torque envelope's polynomial
/// ([`crate::four_quadrant::TorqueEnvelope`]).
pub const ENVELOPE_TERMS: usize = crate::four_quadrant::envelope::DEGREE + 1;

/// The first-quadrant torque envelope of a ship's four-quadrant propeller
/// ([`crate::four_quadrant::TorqueEnvelope`]); `on` is 0.0 without one, and the other
/// constants are then zero and never used.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EnvelopeConsts {
    pub on: f64,
    pub t_max: f64,
    pub x_scale: f64,
    pub err: f64,
    pub coef: [f64; ENVELOPE_TERMS],
}

impl EnvelopeConsts {
    pub fn of(e: Option<&crate::four_quadrant::TorqueEnvelope>) -> Self {
        e.map_or(EnvelopeConsts::default(), |e| EnvelopeConsts {
            on: 1.0,
            t_max: e.t_max,
            x_scale: e.x_scale,
            err: e.err,
            coef: e.coef,
        })
    }
}

/// Lane form of [`EnvelopeConsts`].
#[derive(Debug, Clone, Copy)]
pub struct EnvelopeLanes<V = F> {
    pub on: V,
    pub t_max: V,
    pub x_scale: V,
    pub err: V,
    pub coef: [V; ENVELOPE_TERMS],
}

impl<V: LaneVec> EnvelopeLanes<V> {
    /// Lane `i` from `p[i]`; `p` has one record per lane.
    pub fn gather(p: &[&EnvelopeConsts]) -> Self {
        assert_eq!(p.len(), V::LANES, "one record per lane");
        EnvelopeLanes {
            on: V::from_fn(|i| p[i].on),
            t_max: V::from_fn(|i| p[i].t_max),
            x_scale: V::from_fn(|i| p[i].x_scale),
            err: V::from_fn(|i| p[i].err),
            coef: std::array::from_fn(|k| V::from_fn(|i| p[i].coef[k])),
        }
    }

    pub fn splat(p: &EnvelopeConsts) -> Self {
        Self::gather(&vec![p; V::LANES])
    }
}

/// The constants of one model for the batched code.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelConsts {
    pub gear: GearConsts,
    pub wind: WindConsts,
    pub hydro: HydroConsts,
    pub prop: PropConsts,
    pub fourier: FourierConsts,
    pub envelope: EnvelopeConsts,
}

/// Which formulas a model runs; a lane group shares this.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum HydroConsts {
    Paper(PaperConsts),
    Standard(StandardConsts),
}

/// 1.0 or 0.0, for the switches.
pub fn flag(b: bool) -> f64 {
    if b {
        1.0
    } else {
        0.0
    }
}
