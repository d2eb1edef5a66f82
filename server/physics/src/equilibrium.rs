//! Steady straight running: the surge speed at which thrust balances resistance.
//!
//! This is the paper's speed test (Fig. 13) and the approach condition of every standard
//! manoeuvre. With v = r = δ = 0 the surge force decreases monotonically with u for the
//! models here, so bisection on a bracket finds the one root, deterministically.

use super::model::ShipModel;

/// The steady speed through the water at constant revolutions `rps` (negative: astern).
pub fn steady_surge_speed(model: &ShipModel, rps: f64) -> f64 {
    let surge = |u: f64| model.forces(u, 0.0, 0.0, 0.0, rps).x;
    let mut hi = 1.0;
    while surge(hi) > 0.0 && hi < 1e4 {
        hi *= 2.0;
    }
    let mut lo = -1.0;
    while surge(lo) < 0.0 && lo > -1e4 {
        lo *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if surge(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}
