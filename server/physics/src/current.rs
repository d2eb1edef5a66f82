//! A current that varies over the area: a grid of current vectors in the session's local
//! plane, interpolated bilinearly at each ship's position (a tidal stream along a channel,
//! an eddy off a breakwater).
//!
//! The field is taken to vary slowly on the scale of a ship length, so each ship sees the
//! current at its origin, constant over one integrator step.

use serde::{Deserialize, Serialize};

/// A regular grid of current vectors. Points are stored row by row from the south-west
/// corner: row `i` is `origin_north_m + i·spacing_m` north, column `j` is
/// `origin_east_m + j·spacing_m` east. Outside the grid the nearest edge value holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurrentGrid {
    pub origin_north_m: f64,
    pub origin_east_m: f64,
    pub spacing_m: f64,
    pub rows: usize,
    pub cols: usize,
    /// Current velocity components (the direction it sets toward), `rows × cols` each.
    pub north_mps: Vec<f64>,
    pub east_mps: Vec<f64>,
}

impl CurrentGrid {
    /// Checks the grid's shape and values; the error names the field.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        if self.rows < 2 || self.cols < 2 {
            return Err(("rows", "the grid needs at least 2 × 2 points".into()));
        }
        if !(self.spacing_m.is_finite() && self.spacing_m > 0.0) {
            return Err(("spacing_m", "must be a positive number".into()));
        }
        if !(self.origin_north_m.is_finite() && self.origin_east_m.is_finite()) {
            return Err(("origin_north_m", "must be finite".into()));
        }
        for (name, v) in [("north_mps", &self.north_mps), ("east_mps", &self.east_mps)] {
            if v.len() != self.rows * self.cols {
                return Err((
                    name,
                    format!(
                        "has {} values, rows × cols = {}",
                        v.len(),
                        self.rows * self.cols
                    ),
                ));
            }
            if let Some(bad) = v.iter().find(|x| !x.is_finite() || x.abs() > 20.0) {
                return Err((name, format!("{bad} is not a current speed (|c| ≤ 20 m/s)")));
            }
        }
        Ok(())
    }

    /// The current (north, east) at a point, m/s.
    pub fn at(&self, north_m: f64, east_m: f64) -> (f64, f64) {
        let fi =
            ((north_m - self.origin_north_m) / self.spacing_m).clamp(0.0, (self.rows - 1) as f64);
        let fj =
            ((east_m - self.origin_east_m) / self.spacing_m).clamp(0.0, (self.cols - 1) as f64);
        // NaN positions (never from a finite ship) fall to the corner rather than panic.
        let i = (fi as usize).min(self.rows - 2);
        let j = (fj as usize).min(self.cols - 2);
        let (ti, tj) = (fi - i as f64, fj - j as f64);
        let lerp = |v: &[f64]| {
            let k = i * self.cols + j;
            let south = v[k] + tj * (v[k + 1] - v[k]);
            let north = v[k + self.cols] + tj * (v[k + self.cols + 1] - v[k + self.cols]);
            south + ti * (north - south)
        };
        (lerp(&self.north_mps), lerp(&self.east_mps))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn channel() -> CurrentGrid {
        // 3 × 2: the stream runs north at 1 m/s on the west side, 0 on the east.
        CurrentGrid {
            origin_north_m: 0.0,
            origin_east_m: 0.0,
            spacing_m: 100.0,
            rows: 3,
            cols: 2,
            north_mps: vec![1.0, 0.0, 1.0, 0.0, 1.0, 0.0],
            east_mps: vec![0.0; 6],
        }
    }

    #[test]
    fn interpolates_between_points_and_holds_outside() {
        let g = channel();
        g.validate().unwrap();
        assert_eq!(g.at(50.0, 0.0), (1.0, 0.0));
        assert_eq!(g.at(150.0, 25.0), (0.75, 0.0));
        assert_eq!(g.at(-1e6, 1e6), (0.0, 0.0));
        assert_eq!(g.at(1e6, -1e6), (1.0, 0.0));
    }

    #[test]
    fn bad_grids_are_named() {
        let mut g = channel();
        g.east_mps.pop();
        assert_eq!(g.validate().unwrap_err().0, "east_mps");
        let mut g = channel();
        g.north_mps[0] = f64::NAN;
        assert_eq!(g.validate().unwrap_err().0, "north_mps");
    }
}
