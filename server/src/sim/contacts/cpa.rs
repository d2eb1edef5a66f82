//! CPA/TCPA: the closest point of approach of every pair within range, each second.
//!
//! For ships at p₁, p₂ with velocities v₁, v₂ over the water (a current moves both
//! alike, so it cancels), d = p₂ − p₁ and w = v₂ − v₁:
//! TCPA = −(d·w)/|w|² and CPA = |d + w·TCPA| (with |w| = 0: TCPA 0, CPA |d|). A negative
//! TCPA means the pair is opening: the closest point is behind them. Pairs are found
//! through a grid of range-sized cells, as the collisions are.

pub use client_proto::{CpaEntry, CpaTable};

use crate::physics::ShipState;

fn velocity(s: &ShipState) -> [f64; 2] {
    let (sin, cos) = (libm::sin(s.psi_rad), libm::cos(s.psi_rad));
    [s.u_mps * cos - s.v_mps * sin, s.u_mps * sin + s.v_mps * cos]
}

/// CPA and TCPA of ship 2 relative to ship 1.
pub fn cpa_tcpa(p1: [f64; 2], v1: [f64; 2], p2: [f64; 2], v2: [f64; 2]) -> (f64, f64) {
    let d = [p2[0] - p1[0], p2[1] - p1[1]];
    let w = [v2[0] - v1[0], v2[1] - v1[1]];
    let w2 = w[0] * w[0] + w[1] * w[1];
    let t = if w2 > 0.0 {
        -(d[0] * w[0] + d[1] * w[1]) / w2
    } else {
        0.0
    };
    let c = [d[0] + w[0] * t, d[1] + w[1] * t];
    (libm::sqrt(c[0] * c[0] + c[1] * c[1]), t)
}

pub fn table(
    ids: &[&str],
    states: &[ShipState],
    skip: &[bool],
    range_m: f64,
    tick: u64,
    sim_time_s: f64,
) -> CpaTable {
    let cell = |v: f64| libm::floor(v / range_m) as i64;
    let mut order: Vec<(i64, i64, u32)> = (0..states.len())
        .filter(|&i| !skip[i] && states[i].x_m.is_finite() && states[i].y_m.is_finite())
        .map(|i| (cell(states[i].x_m), cell(states[i].y_m), i as u32))
        .collect();
    order.sort_unstable();
    let start_of = |cn: i64, ce: i64| order.partition_point(|&(n, e, _)| (n, e) < (cn, ce));
    let mut entries = Vec::new();
    for (k, &(cn, ce, i)) in order.iter().enumerate() {
        let i = i as usize;
        let mut others: Vec<usize> = order[k + 1..]
            .iter()
            .take_while(|&&(n, e, _)| (n, e) == (cn, ce))
            .map(|&(_, _, j)| j as usize)
            .collect();
        for (dn, de) in [(0, 1), (1, -1), (1, 0), (1, 1)] {
            let from = start_of(cn + dn, ce + de);
            others.extend(
                order[from..]
                    .iter()
                    .take_while(|&&(n, e, _)| (n, e) == (cn + dn, ce + de))
                    .map(|&(_, _, j)| j as usize),
            );
        }
        let (si, vi) = (&states[i], velocity(&states[i]));
        for j in others {
            let sj = &states[j];
            let (dn, de) = (sj.x_m - si.x_m, sj.y_m - si.y_m);
            let range = libm::sqrt(dn * dn + de * de);
            if range > range_m {
                continue;
            }
            let (cpa, tcpa) = cpa_tcpa([si.x_m, si.y_m], vi, [sj.x_m, sj.y_m], velocity(sj));
            for (a, b) in [(i, j), (j, i)] {
                entries.push(CpaEntry {
                    id: ids[a].to_owned(),
                    other: ids[b].to_owned(),
                    range_m: range,
                    cpa_m: cpa,
                    tcpa_s: tcpa,
                });
            }
        }
    }
    entries.sort_by(|a, b| {
        a.id.cmp(&b.id)
            .then(a.cpa_m.total_cmp(&b.cpa_m))
            .then(a.other.cmp(&b.other))
    });
    CpaTable {
        tick,
        sim_time_s,
        range_m,
        entries,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_hand_calculation() {
        // Own ship at the origin heading north at 5 m/s; the other 4000 m north and
        // 3000 m east, heading west at 5 m/s. d = (4000, 3000), w = (−5, −5):
        // TCPA = −(−20000 − 15000)/50 = 700 s; d + w·700 = (500, −500): CPA = 707.107 m.
        let (cpa, tcpa) = cpa_tcpa([0.0, 0.0], [5.0, 0.0], [4000.0, 3000.0], [0.0, -5.0]);
        assert!((tcpa - 700.0).abs() < 1e-9, "{tcpa}");
        assert!((cpa - 500.0 * 2f64.sqrt()).abs() < 1e-9, "{cpa}");
        // Same velocity: TCPA 0, CPA the range.
        assert_eq!(
            cpa_tcpa([0.0, 0.0], [1.0, 1.0], [3.0, 4.0], [1.0, 1.0]),
            (5.0, 0.0)
        );
    }

    #[test]
    fn only_pairs_in_range_and_sorted() {
        let at = |x: f64, y: f64, psi: f64, u: f64| ShipState {
            x_m: x,
            y_m: y,
            psi_rad: psi,
            u_mps: u,
            ..Default::default()
        };
        let states = [
            at(0.0, 0.0, 0.0, 5.0),
            at(4000.0, 3000.0, -std::f64::consts::FRAC_PI_2, 5.0),
            at(50_000.0, 0.0, 0.0, 5.0),
            at(-9000.0, 0.0, 0.0, 5.0),
        ];
        let t = table(
            &["a", "b", "far", "astern"],
            &states,
            &[false; 4],
            9260.0,
            7,
            1.0,
        );
        let a: Vec<_> = t.of("a").map(|e| e.other.as_str()).collect();
        assert_eq!(a, ["b", "astern"]);
        let ab = t.of("a").next().unwrap();
        assert!((ab.range_m - 5000.0).abs() < 1e-9);
        assert!((ab.tcpa_s - 700.0).abs() < 1e-6, "{}", ab.tcpa_s);
        assert_eq!(t.of("far").count(), 0);
        assert_eq!(t.of("b").count(), 1);
        // The ship astern at the same speed: range and CPA 9000, TCPA 0.
        let astern = t.of("astern").next().unwrap();
        assert_eq!((astern.cpa_m, astern.tcpa_s), (9000.0, 0.0));
    }
}
