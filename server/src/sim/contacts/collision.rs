//! Collisions: hull outlines overlapping, found through a grid broad phase.
//!
//! Each hull is the model's length × beam rectangle about the ship's position, turned to
//! its heading (the outline `/scene` draws). The broad phase sorts the ships by the cell
//! of a grid (cells as large as the longest hull) and tests only ships in the same or a
//! neighbouring cell, so a fleet spread over the sea costs one sort per tick, not n²
//! pairs; the narrow phase is the separating-axis test of two rectangles.

use serde_json::json;

use super::event;
use crate::physics::{ShipModel, ShipState};
use client_proto::ShipEventKind;

/// The four corners (north, east) of a hull: bow starboard, bow port, stern port,
/// stern starboard.
pub fn outline(x: f64, y: f64, psi: f64, length: f64, beam: f64) -> [[f64; 2]; 4] {
    let (sin, cos) = (libm::sin(psi), libm::cos(psi));
    let f = [cos * 0.5 * length, sin * 0.5 * length];
    let s = [-sin * 0.5 * beam, cos * 0.5 * beam];
    [
        [x + f[0] + s[0], y + f[1] + s[1]],
        [x + f[0] - s[0], y + f[1] - s[1]],
        [x - f[0] - s[0], y - f[1] - s[1]],
        [x - f[0] + s[0], y - f[1] + s[1]],
    ]
}

/// Two ships (fleet indices, `a < b`) whose outlines overlap.
#[derive(Debug, Clone, PartialEq)]
pub struct Overlap {
    pub a: usize,
    pub b: usize,
    pub point: [f64; 2],
    /// Speed of b relative to a over the water, m/s.
    pub relative_speed_mps: f64,
}

fn earth_velocity(s: &ShipState) -> [f64; 2] {
    let (sin, cos) = (libm::sin(s.psi_rad), libm::cos(s.psi_rad));
    [s.u_mps * cos - s.v_mps * sin, s.u_mps * sin + s.v_mps * cos]
}

fn project(c: &[[f64; 2]; 4], axis: [f64; 2]) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for p in c {
        let d = p[0] * axis[0] + p[1] * axis[1];
        lo = lo.min(d);
        hi = hi.max(d);
    }
    (lo, hi)
}

/// Whether `p` is inside the rectangle `c` (corners in order).
fn inside(c: &[[f64; 2]; 4], p: [f64; 2]) -> bool {
    let mut sign = 0.0f64;
    for k in 0..4 {
        let (a, b) = (c[k], c[(k + 1) % 4]);
        let cross = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
        if cross != 0.0 {
            if sign != 0.0 && (cross > 0.0) != (sign > 0.0) {
                return false;
            }
            sign = cross;
        }
    }
    true
}

/// The contact point of two overlapping rectangles: a corner of one inside the other,
/// else (crossing outlines) the midpoint of their centres.
fn contact(a: &[[f64; 2]; 4], b: &[[f64; 2]; 4]) -> [f64; 2] {
    if let Some(p) = a.iter().find(|p| inside(b, **p)) {
        return *p;
    }
    if let Some(p) = b.iter().find(|p| inside(a, **p)) {
        return *p;
    }
    let mid = |c: &[[f64; 2]; 4]| [(c[0][0] + c[2][0]) * 0.5, (c[0][1] + c[2][1]) * 0.5];
    let (ma, mb) = (mid(a), mid(b));
    [(ma[0] + mb[0]) * 0.5, (ma[1] + mb[1]) * 0.5]
}

fn separated(a: &[[f64; 2]; 4], b: &[[f64; 2]; 4]) -> bool {
    for c in [a, b] {
        for k in 0..2 {
            let e = [c[k + 1][0] - c[k][0], c[k + 1][1] - c[k][1]];
            let axis = [-e[1], e[0]];
            let (alo, ahi) = project(a, axis);
            let (blo, bhi) = project(b, axis);
            if ahi < blo || bhi < alo {
                return true;
            }
        }
    }
    false
}

/// What the broad phase keeps from tick to tick: its sort order (ships change cells
/// seldom, so last tick's order is nearly sorted already, which a stable sort makes
/// short work of) and its working list.
#[derive(Debug, Default)]
pub struct BroadPhase {
    /// (north cell, east cell, fleet index) of the ships tested, sorted.
    order: Vec<(i64, i64, u32)>,
    /// Which fleet indices `order` holds, while it is refilled.
    listed: Vec<bool>,
    candidates: Vec<u32>,
}

/// The neighbouring cells each cell is tested against (with its own): the forward half,
/// so that each pair is met once.
const FORWARD: [(i64, i64); 4] = [(0, 1), (1, -1), (1, 0), (1, 1)];

/// Every overlapping pair, in (a, b) order.
///
/// The ships are sorted by cell (the key includes the index, so the order is the same
/// whatever order they come in); cells are visited in that order, and each neighbour
/// cell's run is found by a cursor that only moves forward (the neighbour of a later cell
/// is a later cell), so the broad phase is one sort and a linear walk. Two ships whose
/// centres are farther apart than half the sum of their lengths and beams (which bounds
/// their half-diagonals) cannot overlap and are passed over before their outlines are
/// drawn.
pub fn overlapping(
    models: &[std::sync::Arc<ShipModel>],
    states: &[ShipState],
    skip: &[bool],
    broad: &mut BroadPhase,
) -> Vec<Overlap> {
    let n = states.len();
    if n < 2 {
        broad.order.clear();
        return Vec::new();
    }
    let mut cell_m = 1.0f64;
    for m in models {
        let p = &m.spec.particulars;
        cell_m = cell_m.max(p.length_m + p.beam_m);
    }
    let cell = |v: f64| libm::floor(v / cell_m) as i64;
    let tested = |i: usize| !skip[i] && states[i].x_m.is_finite() && states[i].y_m.is_finite();
    let key = |i: usize| (cell(states[i].x_m), cell(states[i].y_m), i as u32);
    // Last tick's order first (the ships still tested, with their new cells), then the
    // rest.
    let mut order = std::mem::take(&mut broad.order);
    let listed = &mut broad.listed;
    listed.clear();
    listed.resize(n, false);
    order.retain_mut(|o| {
        let i = o.2 as usize;
        let keep = i < n && !listed[i] && tested(i);
        if keep {
            listed[i] = true;
            *o = key(i);
        }
        keep
    });
    order.extend((0..n).filter(|&i| !listed[i] && tested(i)).map(key));
    // A stable sort finds the runs of a nearly sorted order and merges them (the unstable
    // one sorts it as if it were shuffled); the keys are unique, so the order is the same.
    order.sort();
    let corners = |i: usize| {
        let p = &models[i].spec.particulars;
        let s = &states[i];
        outline(s.x_m, s.y_m, s.psi_rad, p.length_m, p.beam_m)
    };
    let half_span = |i: usize| {
        let p = &models[i].spec.particulars;
        0.5 * (p.length_m + p.beam_m)
    };
    let candidates = &mut broad.candidates;
    let mut found = Vec::new();
    let mut cursors = [0usize; FORWARD.len()];
    let cell_of = |k: usize| (order[k].0, order[k].1);
    let mut k = 0;
    while k < order.len() {
        let (cn, ce) = cell_of(k);
        let mut end = k + 1;
        while end < order.len() && cell_of(end) == (cn, ce) {
            end += 1;
        }
        let mut runs = [(0usize, 0usize); FORWARD.len()];
        for (r, (dn, de)) in FORWARD.iter().enumerate() {
            let target = (cn + dn, ce + de);
            let c = &mut cursors[r];
            while *c < order.len() && cell_of(*c) < target {
                *c += 1;
            }
            let mut e = *c;
            while e < order.len() && cell_of(e) == target {
                e += 1;
            }
            runs[r] = (*c, e);
        }
        for m in k..end {
            let i = order[m].2;
            // The same cell after this ship, then the forward neighbours' runs.
            candidates.clear();
            candidates.extend(order[m + 1..end].iter().map(|o| o.2));
            for &(a, b) in &runs {
                candidates.extend(order[a..b].iter().map(|o| o.2));
            }
            if candidates.is_empty() {
                continue;
            }
            let own = &states[i as usize];
            let mut ci = None;
            for &j in candidates.iter() {
                let other = &states[j as usize];
                let (dn, de) = (other.x_m - own.x_m, other.y_m - own.y_m);
                let reach = half_span(i as usize) + half_span(j as usize);
                // A billionth to spare: only pairs certainly apart are passed over.
                if dn * dn + de * de > reach * reach * (1.0 + 1e-9) {
                    continue;
                }
                let ci = *ci.get_or_insert_with(|| corners(i as usize));
                let cj = corners(j as usize);
                if separated(&ci, &cj) {
                    continue;
                }
                let (a, b) = if i < j { (i, j) } else { (j, i) };
                let (ca, cb) = if i < j { (&ci, &cj) } else { (&cj, &ci) };
                let (va, vb) = (
                    earth_velocity(&states[a as usize]),
                    earth_velocity(&states[b as usize]),
                );
                let (dn, de) = (vb[0] - va[0], vb[1] - va[1]);
                found.push(Overlap {
                    a: a as usize,
                    b: b as usize,
                    point: contact(ca, cb),
                    relative_speed_mps: libm::sqrt(dn * dn + de * de),
                });
            }
        }
        k = end;
    }
    broad.order = order;
    found.sort_by_key(|o| (o.a, o.b));
    found
}

impl Overlap {
    /// The `collision` event of ship `id` with `other`.
    pub fn event(
        &self,
        id: &str,
        other: &str,
        tick: u64,
        sim_time_s: f64,
    ) -> client_proto::ShipEvent {
        event(
            id,
            ShipEventKind::Collision,
            format!(
                "ship {id:?} collided with {other:?} at {sim_time_s:.1} s, relative speed {:.2} m/s",
                self.relative_speed_mps
            ),
            tick,
            json!({
                "other": other,
                "sim_time_s": sim_time_s,
                "relative_speed_mps": self.relative_speed_mps,
                "x_m": self.point[0],
                "y_m": self.point[1],
            }),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rectangles_overlap_or_not() {
        let a = outline(0.0, 0.0, 0.0, 100.0, 20.0);
        // Side by side, 25 m apart centre to centre: clear by 5 m.
        assert!(separated(&a, &outline(0.0, 25.0, 0.0, 100.0, 20.0)));
        assert!(!separated(&a, &outline(0.0, 15.0, 0.0, 100.0, 20.0)));
        // Crossing at right angles, centres 55 m apart on the first's axis: the second's
        // beam reaches 45..65, the first's bow ends at 50.
        let b = outline(55.0, 0.0, std::f64::consts::FRAC_PI_2, 100.0, 20.0);
        assert!(!separated(&a, &b));
        let p = contact(&a, &b);
        assert!(inside(&b, p), "{p:?}");
        // Diagonal: corners near but the outlines apart (an AABB test would say overlap).
        let c = outline(70.0, 70.0, std::f64::consts::FRAC_PI_4, 100.0, 20.0);
        assert!(separated(&a, &c));
    }

    /// Over ticks of a crowd sailing through itself (ships meeting, overtaking, crossing,
    /// some skipped, one leaving), the broad phase with its order kept from tick to tick
    /// finds exactly the pairs that testing every pair finds, with the same contact
    /// points and speeds.
    #[test]
    fn the_broad_phase_misses_no_pair() {
        use crate::ships::ShipRegistry;
        let registry = ShipRegistry::builtin();
        let kinds = [
            registry.get("kvlcc2").unwrap(),
            registry.get("esso-osaka-3m").unwrap(),
        ];
        let n = 120;
        let mut models: Vec<_> = (0..n).map(|i| kinds[i % 2].clone()).collect();
        let mut states: Vec<ShipState> = (0..n)
            .map(|i| ShipState {
                x_m: (i / 12) as f64 * 260.0 - 1_300.0,
                y_m: (i % 12) as f64 * 240.0 - 1_400.0,
                psi_rad: i as f64 * 0.77,
                u_mps: 3.0 + (i % 5) as f64,
                ..ShipState::default()
            })
            .collect();
        let mut skip = vec![false; n];
        let mut broad = BroadPhase::default();
        let mut total = 0;
        for tick in 0..200 {
            if tick == 50 {
                skip[7] = true;
            }
            if tick == 120 {
                // A ship leaves: the last one takes its index.
                models.swap_remove(30);
                states.swap_remove(30);
                skip.swap_remove(30);
            }
            for s in states.iter_mut() {
                let (sin, cos) = (libm::sin(s.psi_rad), libm::cos(s.psi_rad));
                s.x_m += 2.0 * s.u_mps * cos;
                s.y_m += 2.0 * s.u_mps * sin;
            }
            let got = overlapping(&models, &states, &skip, &mut broad);
            let mut want = Vec::new();
            for a in 0..states.len() {
                for b in a + 1..states.len() {
                    if skip[a] || skip[b] {
                        continue;
                    }
                    let corners = |i: usize| {
                        let p = &models[i].spec.particulars;
                        let s = &states[i];
                        outline(s.x_m, s.y_m, s.psi_rad, p.length_m, p.beam_m)
                    };
                    let (ca, cb) = (corners(a), corners(b));
                    if !separated(&ca, &cb) {
                        let (va, vb) = (earth_velocity(&states[a]), earth_velocity(&states[b]));
                        let (dn, de) = (vb[0] - va[0], vb[1] - va[1]);
                        want.push(Overlap {
                            a,
                            b,
                            point: contact(&ca, &cb),
                            relative_speed_mps: libm::sqrt(dn * dn + de * de),
                        });
                    }
                }
            }
            assert_eq!(got, want, "tick {tick}");
            total += got.len();
        }
        // The crowd does meet: many pairs overlap over the run.
        assert!(total > 100, "{total}");
    }
}
