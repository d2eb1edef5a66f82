//! Bank effect: the sway force that draws a ship toward a nearby bank and the yaw moment
//! that turns her bow away from it (docs/confined-water.md §3).
//!
//! Water squeezed between hull and bank runs faster, so the pressure on the bank side
//! falls: the ship is sucked toward the bank, most strongly at the stern, and her bow is
//! pushed off (Norrbin 1974; Lataire, Vantorre & Eloot 2009; Lataire & Vantorre, IJME 391). The
//! force grows with the speed through the water squared, as the under-keel clearance
//! shrinks and as the bank comes closer, and vanishes beyond an influence distance. The
//! form used here is of that family, in the non-dimensional form of the manoeuvring
//! models, summed over the two banks with their sides' signs:
//!
//! - Y = ½ρ u² L T · C_Y · D(h) · Σ sᵢ f(dᵢ),
//! - N = ½ρ u|u| L² T · (x_B/L) · C_Y · D(h) · Σ sᵢ f(dᵢ),
//!
//! sᵢ = +1 for the starboard bank and −1 for the port bank, dᵢ the distance from the ship's
//! centreline to that bank, f(d) = B/d − B/d_∞ for d < d_∞ and 0 beyond, d held at B/2 or
//! more (the ship's side on the bank), d_∞ = 5B(1 + F_nh) the influence distance, F_nh =
//! |u|/√(gh); D(h) = h/(h − T), the under-keel blockage factor (1 in deep water, 6 at
//! h/T = 1.2, held at 21 below h/T = 1.05); x_B/L = −0.25 the point of action, a quarter
//! length abaft midship (stern suction on the longer lever).
//!
//! What is taken from where (docs/confined-water.md §3.2):
//! - the 1/d distance law, the influence distance and the growth with speed, depth and
//!   proximity: the structure of Lataire & Vantorre's formulation as its abstracts describe
//!   it; d_∞ = 5B(1 + F_nh) is recalled, not read, and is flagged as such;
//! - D(h) = h/(h − T) = 1 + z with z = T/(h − T), the depth variable of van Berlekom &
//!   Goddard (1972): the one-constant form in z that doubles the force from h/T = 1.5 to
//!   1.2, as a summary of the Flanders Hydraulics tests reports (the papers' own numbers
//!   could not be read);
//! - x_B/L = −0.25: an assumption (stern suction dominates);
//! - C_Y: a **calibration**, so that `kvlcc2` (its shallow-water coefficients) at h/T = 1.2,
//!   8 kn and a bank 0.27 L off to one side needs 35° of check helm, the figure Yasukawa
//!   (2019) measured for a car carrier at the same h/T and η₀/L (the test
//!   `kvlcc2_check_helm_is_the_calibration` solves the steady balance).
//!
//! Going astern (u < 0) the force still draws the ship to the bank and the moment
//! reverses (the stern now leads). The propeller's share (Lataire's tests show the effect
//! growing with propeller loading) is not modelled apart from the calibration being at the
//! self-propulsion point; no constants for it could be found.
//!
//! Pure, no allocation, `+ − × ÷` and `sqrt` only.

use crate::interaction::ExternalForce;

/// C_Y, the calibration above (docs/confined-water.md §3.3).
pub const SWAY_COEFFICIENT: f64 = 0.0131;
/// x_B/L: the bank force's point of action, aft of midship.
pub const LEVER_OVER_LENGTH: f64 = -0.25;
/// d_∞ = INFLUENCE_BEAMS · B · (1 + F_nh).
pub const INFLUENCE_BEAMS: f64 = 5.0;
/// The shallowest h/T the depth factor is evaluated at (D = 21 there and below).
pub const MIN_DEPTH_RATIO: f64 = 1.05;
const GRAVITY: f64 = 9.80665;

/// The ship as the bank sees it: length between perpendiculars, beam, draught (m) and the
/// surge speed through the water (m/s).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BankShip {
    pub length_m: f64,
    pub beam_m: f64,
    pub draught_m: f64,
    pub u_mps: f64,
}

/// The distance (m) from the ship's centreline to the nearest bank on each side, measured
/// square to her heading; `None` where no bank is within influence.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Banks {
    pub port_m: Option<f64>,
    pub starboard_m: Option<f64>,
}

/// d_∞ (m): beyond it a bank has no effect, 5B(1 + F_nh) (deep water: 5B).
pub fn influence_distance_m(ship: &BankShip, depth_m: Option<f64>) -> f64 {
    let f_nh = match depth_m {
        Some(h) if h.is_finite() && h > 0.0 => ship.u_mps.abs() / (GRAVITY * h).sqrt(),
        _ => 0.0,
    };
    INFLUENCE_BEAMS * ship.beam_m * (1.0 + f_nh)
}

/// Whether every bank at least `clear_m` from the ship is beyond its influence distance
/// ([`influence_distance_m`]) with room to spare: a millimetre, and 0.01 % of the speed. A
/// test with no square root, for passing over the ships far from every bank; `false` when
/// in doubt (any non-finite input).
pub fn beyond_reach(ship: &BankShip, clear_m: f64, depth_m: Option<f64>) -> bool {
    let kb = INFLUENCE_BEAMS * ship.beam_m;
    // The distance's excess over K B: K B F_nh may reach it. (Products only: this runs
    // for every ship near a channel at every tick.)
    let excess = clear_m - 0.001 - kb;
    if !(excess >= 0.0 && excess.is_finite() && kb.is_finite() && ship.u_mps.is_finite()) {
        return false;
    }
    match depth_m {
        // K B F_nh = K B |u|/√(g h) < excess, squared.
        Some(h) if h.is_finite() && h > 0.0 => {
            1.0001 * ship.u_mps * ship.u_mps * kb * kb < excess * excess * GRAVITY * h
        }
        _ => excess > 0.0,
    }
}

/// [`beyond_reach`] folded into one number for a ship of beam `beam_m` that stays at
/// least `clear_m` from every bank while its speed and the depth change: the bound on
/// u²/h (s⁻² m⁻¹ · m², u the surge speed, h the depth) below which every bank is beyond
/// its reach, for [`reach_limit_holds`]. The session works it out once per ship when it
/// measures the distances, and then passes over a ship far from every bank with one
/// product a tick instead of [`beyond_reach`]'s tests. Zero when no speed will do (the
/// ship may be within reach, or an input is not finite): never negative, so that no
/// depth of the wrong sign turns it into a bound.
///
/// It asks a little more than [`beyond_reach`] does (1.0002 for its 1.0001), which
/// covers the roundings of the quotient taken here: a bound that holds implies that
/// [`beyond_reach`] holds, and so that no bank is within the influence distance.
pub fn reach_limit(beam_m: f64, clear_m: f64) -> f64 {
    let kb = INFLUENCE_BEAMS * beam_m;
    let excess = clear_m - 0.001 - kb;
    if !(excess > 0.0 && excess.is_finite() && kb.is_finite()) {
        return 0.0;
    }
    // K B |u|/√(g h) < excess ⟺ u² < excess² g / (K B)² · h (with the margin).
    excess * excess * GRAVITY / (1.0002 * kb * kb)
}

/// Whether a ship at speed `u_mps` over `depth_m` is beyond the reach of every bank, by
/// its [`reach_limit`] `limit` (`false` when in doubt: a speed whose square is not
/// finite, a limit or depth that is not a positive number). In deep water (`None`) there
/// is no depth Froude number, so any positive limit will do, as in
/// [`influence_distance_m`].
#[inline]
pub fn reach_limit_holds(limit: f64, u_mps: f64, depth_m: Option<f64>) -> bool {
    match depth_m {
        // No test of h on its own (this runs for every ship at every tick): the limit is
        // never negative, so a depth that is not a positive number gives no positive
        // bound (zero, a negative number or NaN), so `false`; an infinite one gives ∞ for
        // a positive limit, and then a finite speed is beyond reach, as in deep water.
        Some(h) => u_mps * u_mps < limit * h,
        None => limit > 0.0 && u_mps * u_mps < f64::INFINITY,
    }
}

/// D(h) = h/(h − T), held at h/T = [`MIN_DEPTH_RATIO`]; 1 in deep water (`None`).
pub fn depth_factor(draught_m: f64, depth_m: Option<f64>) -> f64 {
    match depth_m {
        Some(h) if h.is_finite() && draught_m > 0.0 => {
            let ratio = (h / draught_m).max(MIN_DEPTH_RATIO);
            ratio / (ratio - 1.0)
        }
        _ => 1.0,
    }
}

/// The bank force and moment on the ship (body axes, at midship): sway toward the nearer
/// bank, yaw turning the bow away from it. [`ExternalForce::ZERO`] with no bank within
/// influence, with the banks in balance (equal distances: exactly zero), at rest, or for
/// any non-finite input. The surge component is zero (the added resistance of a channel is
/// not modelled here).
pub fn bank_force(ship: &BankShip, banks: &Banks, depth_m: Option<f64>, rho: f64) -> ExternalForce {
    bank_force_with(ship, banks, depth_m, rho, SWAY_COEFFICIENT)
}

/// [`bank_force`] with the sway coefficient `c_y` given (the calibration's search).
pub(crate) fn bank_force_with(
    ship: &BankShip,
    banks: &Banks,
    depth_m: Option<f64>,
    rho: f64,
    c_y: f64,
) -> ExternalForce {
    let (l, b, t, u) = (ship.length_m, ship.beam_m, ship.draught_m, ship.u_mps);
    if !(l > 0.0 && b > 0.0 && t > 0.0 && u.is_finite() && rho.is_finite()) {
        return ExternalForce::ZERO;
    }
    let d_inf = influence_distance_m(ship, depth_m);
    let f = |d: Option<f64>| match d {
        Some(d) if d.is_finite() && d < d_inf => b / d.max(0.5 * b) - b / d_inf,
        _ => 0.0,
    };
    // Starboard pulls to +y, port to −y; equal distances cancel to the bit.
    let sides = f(banks.starboard_m) - f(banks.port_m);
    if sides == 0.0 {
        return ExternalForce::ZERO;
    }
    let common = 0.5 * rho * l * t * c_y * depth_factor(t, depth_m) * sides;
    ExternalForce {
        x_n: 0.0,
        y_n: common * u * u,
        n_nm: common * u * u.abs() * l * LEVER_OVER_LENGTH,
    }
}

#[cfg(test)]
mod tests;
