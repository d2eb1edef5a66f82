//! The forces of confined water on each ship: a bank beside it and the ships passing it
//! (issue 21; the force models are `physics::bank` and `physics::interaction`,
//! docs/confined-water.md).
//!
//! Once a tick, before the fleet step and after the shallow-water models are chosen
//! (`under_keel`), each ship's external force (`Fleet::external`) is set from where
//! everything is at the tick's start, and held over the tick's integrator steps, as the
//! depth is. Both effects act only on a chart that has `bank` features (issue 21: "off
//! where the chart has no banks"; a session without a chart, or on a chart of open water,
//! moves no bit) and each has its switch, `[session.contacts] bank_effect` and
//! `ship_interaction` (on by default).
//!
//! - Banks: for each ship, the nearest bank point on each side within the influence
//!   distance, the distance taken from midship to the bank line (square to the heading
//!   when the bank runs with the ship, as the model assumes); every bank segment is
//!   looked at (charts with banks are channels of a few edges).
//! - Ships: pairs found through a grid of cells three lengths of the longest ship wide
//!   (the model's range is 1.5 (L₁ + L₂) along and (L₁ + L₂) across), each ship's force
//!   summed over its neighbours in index order, so the same positions give the same
//!   bits; out-of-range pairs cost a comparison. The grid is not swept every tick: a
//!   sweep lists each ship's candidates, the ships within the range plus a margin
//!   ([`MARGIN_M`]), and the list serves every tick until some ship has moved half the
//!   margin from where it was at the sweep (a Verlet list, as molecular dynamics keeps):
//!   until then no pair off the list can be in range, so the forces are the same bits as
//!   a sweep each tick would give. A ship added or removed, or one more or fewer taking
//!   part, sweeps again. The sweep sorts the ships into their cells starting from the last
//!   sweep's order, which a ship changes only when it crosses into another cell, so the
//!   sort has little to do (a stable sort finds the runs).
//!
//! Neglected here, and said in the docs: positions are the model's origin (midship for the
//! MMG standard family, the centre of gravity 10 m ahead of it for the paper's
//! `esso-osaka`), ships aground or new this tick neither feel nor exert a force, and the
//! water depth of a pair is the shallower of the two.

use std::collections::HashMap;
use std::sync::Arc;

use crate::chart::{Chart, Depth};
use crate::physics::bank::{bank_force, BankShip, Banks};
use crate::physics::interaction::{
    interaction_force, ShipMotion, SlenderHull, LATERAL_RANGE, LONGITUDINAL_RANGE,
};
use crate::physics::{ExternalForce, Fleet, ShipModel};
use crate::sim::contacts::block_coefficient;

use super::roster::Roster;

/// How much farther than the range (north or east, metres) a sweep lists candidates: the
/// list holds until a ship has moved half of it. A ship at 15 kn crosses 25 m in about 3 s,
/// so a fleet under way sweeps every 15 to 30 ticks at 10 Hz instead of every tick.
pub(super) const MARGIN_M: f64 = 25.0;

/// The slender-body hulls made so far, one per ship model.
#[derive(Debug, Default)]
pub(super) struct Confined {
    /// Each model's place in `hull_list`, keyed by the address of the ship's own model
    /// (kept alive in the list).
    hulls: HashMap<usize, usize>,
    hull_list: Vec<(Arc<ShipModel>, SlenderHull)>,
    /// Each ship's place in `hull_list` by fleet index (its own model's hull), and the
    /// roster's generation it was found for: the same ship stays at an index until a ship
    /// is added or removed, so the roster's entries are read only then.
    ship_hulls: Vec<usize>,
    ship_hulls_for: Option<u64>,
    /// A tick's working lists, kept so that their memory is reused tick after tick.
    scratch: Scratch,
    /// The last sweep's candidates.
    neighbours: Neighbours,
}

/// Each ship's candidates from the last sweep, and what they were listed for.
#[derive(Debug, Default)]
struct Neighbours {
    /// False before the first sweep, after a new chart, and after a tick when neither
    /// effect acted (the list is not kept up then).
    valid: bool,
    /// The roster's generation at the sweep.
    generation: u64,
    /// Who took part (with a finite position) at the sweep.
    eligible: Vec<bool>,
    /// The range (north or east) the candidates were listed for, plus [`MARGIN_M`].
    listed_to_m: f64,
    /// Each ship's position at the sweep.
    at: Vec<[f64; 2]>,
    /// Each ship's distance at the sweep to the nearest bank (infinite with none).
    bank_clear: Vec<f64>,
    /// Ship `i`'s candidates are `list[start[i]..start[i + 1]]`, in index order.
    start: Vec<usize>,
    list: Vec<usize>,
    /// The ships with any candidate, in index order.
    listed: Vec<usize>,
}

/// What [`Confined::before_step`] builds each tick, emptied and refilled.
#[derive(Debug, Default)]
struct Scratch {
    /// The ships by cell, kept from tick to tick (see the module comment).
    order: Vec<((i64, i64), usize)>,
    /// Which ships `order` already holds, while it is refilled.
    listed: Vec<bool>,
    eligible: Vec<bool>,
    cells: Vec<((i64, i64), usize, usize)>,
}

/// Which of the two effects act.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Switches {
    pub bank_effect: bool,
    pub ship_interaction: bool,
}

impl Confined {
    /// Sets every ship's external force for the coming tick; `part[i]` says whether ship
    /// `i` feels and exerts forces (not new, not frozen, not aground), `depths[i]` is the
    /// chart's depth under it at the tick's start (as `under_keel` read it).
    pub fn before_step(
        &mut self,
        chart: &Chart,
        switches: Switches,
        roster: &mut Roster,
        part: &[bool],
        depths: &[Depth],
    ) {
        let n = roster.len();
        // Issue 21: each effect is off where the chart has no banks; a chart without
        // them is open water, where only the depth acts.
        let charted_banks = !chart.index.bank_segments().is_empty();
        let banks = switches.bank_effect && charted_banks;
        let ships = switches.ship_interaction && charted_banks;
        if !banks && !ships {
            clear(roster);
            self.neighbours.valid = false;
            return;
        }
        let mut forces = std::mem::take(&mut roster.fleet_mut().external);
        // Every ship's force is written below: no need to clear them first.
        forces.resize(n, ExternalForce::ZERO);
        let reach_m = self.prepare(roster, part);
        let fleet = roster.fleet();
        let eligible = &self.scratch.eligible;
        if !self
            .neighbours
            .holds(roster.generation(), eligible, reach_m, fleet)
        {
            let eligible = std::mem::take(&mut self.scratch.eligible);
            self.sweep(chart, fleet, &eligible, reach_m, roster.generation());
            self.scratch.eligible = eligible;
        }
        for (i, force) in forces.iter_mut().enumerate() {
            let depth = charted(depths[i]);
            *force = if banks
                && part[i]
                && !(self.scratch.eligible[i] && self.clear_of_banks(roster, i, depth))
            {
                self.bank(chart, roster, i, depth)
            } else {
                ExternalForce::ZERO
            };
        }
        if ships {
            self.ships(roster, reach_m, depths, &mut forces);
        }
        roster.fleet_mut().external = forces;
    }

    /// Each ship's hull (`ship_hulls`) and whether it takes part with a finite position
    /// (`scratch.eligible`); returns the widest range, north or east, of any pair.
    fn prepare(&mut self, roster: &Roster, part: &[bool]) -> f64 {
        let n = roster.len();
        let fleet = roster.fleet();
        if self.ship_hulls_for != Some(roster.generation()) || self.ship_hulls.len() != n {
            // Ships of one model are usually listed together: the last model's hull is
            // kept at hand rather than looked up again.
            let mut last: Option<(*const ShipModel, usize)> = None;
            let mut ship_hulls = std::mem::take(&mut self.ship_hulls);
            ship_hulls.clear();
            for i in 0..n {
                let own = &roster.entry(i).model;
                let k = match last {
                    Some((model, k)) if std::ptr::eq(model, Arc::as_ptr(own)) => k,
                    _ => self.hull(own),
                };
                last = Some((Arc::as_ptr(own), k));
                ship_hulls.push(k);
            }
            self.ship_hulls = ship_hulls;
            self.ship_hulls_for = Some(roster.generation());
        }
        let mut longest: f64 = 1.0;
        let eligible = &mut self.scratch.eligible;
        eligible.clear();
        for ((&takes_part, s), &k) in part.iter().zip(&fleet.states).zip(&self.ship_hulls) {
            if takes_part {
                let own = &self.hull_list[k].0;
                longest = longest.max(own.spec.particulars.length_m);
            }
            eligible.push(takes_part && s.x_m.is_finite() && s.y_m.is_finite());
        }
        // No pair farther apart than this in north or east is in range (the widest of
        // `physics::interaction`'s ranges for two of the longest ships): such pairs are
        // passed over here, as `interaction_force` would return zero for them.
        2.0 * longest * LONGITUDINAL_RANGE.max(LATERAL_RANGE)
    }

    /// Whether eligible ship `i` is certainly beyond the reach of every bank: its distance
    /// to the nearest bank at the sweep, less the most it can have moved since, is beyond
    /// its influence distance (`physics::bank::beyond_reach`). Then [`Confined::bank`]
    /// would find no bank within reach and give zero.
    fn clear_of_banks(&self, roster: &Roster, i: usize, depth: Option<f64>) -> bool {
        let p = &self.own_model(i).spec.particulars;
        let s = &roster.fleet().states[i];
        let [x, y] = self.neighbours.at[i];
        // A move of d north and east at most is at most √2 d < 1.5 d.
        let moved = (s.x_m - x).abs().max((s.y_m - y).abs());
        let clear_m = self.neighbours.bank_clear[i] - 1.5 * moved;
        let ship = BankShip {
            length_m: p.length_m,
            beam_m: p.beam_m,
            draught_m: p.draught_m,
            u_mps: s.u_mps,
        };
        crate::physics::bank::beyond_reach(&ship, clear_m, depth)
    }

    /// Ship `i`'s own model (as [`Confined::prepare`] found it this tick).
    fn own_model(&self, i: usize) -> &ShipModel {
        &self.hull_list[self.ship_hulls[i]].0
    }

    /// A new chart: the neighbour list is swept again.
    pub fn chart_changed(&mut self) {
        self.neighbours.valid = false;
    }

    /// The place in `hull_list` of the hull of `own`, made on first use.
    fn hull(&mut self, own: &Arc<ShipModel>) -> usize {
        let key = Arc::as_ptr(own) as usize;
        if let Some(&k) = self.hulls.get(&key) {
            return k;
        }
        let p = &own.spec.particulars;
        let hull = SlenderHull::new(p.length_m, p.beam_m, p.draught_m, block_coefficient(own));
        self.hull_list.push((own.clone(), hull));
        self.hulls.insert(key, self.hull_list.len() - 1);
        self.hull_list.len() - 1
    }

    /// The bank force on ship `i`.
    fn bank(&self, chart: &Chart, roster: &Roster, i: usize, depth: Option<f64>) -> ExternalForce {
        let p = &self.own_model(i).spec.particulars;
        let s = &roster.fleet().states[i];
        let ship = BankShip {
            length_m: p.length_m,
            beam_m: p.beam_m,
            draught_m: p.draught_m,
            u_mps: s.u_mps,
        };
        let reach = crate::physics::bank::influence_distance_m(&ship, depth);
        // The heading's sine and cosine, once a bank is within reach.
        let mut heading = None;
        let mut near = Banks::default();
        for &(a, b) in chart.index.bank_segments() {
            let ([dn, de], d) = offset_to_segment([s.x_m, s.y_m], a, b);
            if d >= reach {
                continue;
            }
            let (sin, cos) =
                *heading.get_or_insert_with(|| (libm::sin(s.psi_rad), libm::cos(s.psi_rad)));
            // Its side: the bank point's offset square to the heading.
            let side = -dn * sin + de * cos;
            let slot = if side >= 0.0 {
                &mut near.starboard_m
            } else {
                &mut near.port_m
            };
            if slot.is_none_or(|old| d < old) {
                *slot = Some(d);
            }
        }
        bank_force(&ship, &near, depth, p.water_density_kgpm3)
    }

    /// Adds each ship's interaction with its neighbours (from the sweep's list, those
    /// within `reach_m` north and east) to `forces`.
    fn ships(
        &mut self,
        roster: &Roster,
        reach_m: f64,
        depths: &[Depth],
        forces: &mut [ExternalForce],
    ) {
        let fleet = roster.fleet();
        let hulls = &self.ship_hulls;
        let hull_list = &self.hull_list;
        let hull_of = |i: usize| &hull_list[hulls[i]].1;
        let motion = |i: usize| ShipMotion::from(&fleet.states[i]);
        let nb = &self.neighbours;
        for &i in &nb.listed {
            let candidates = &nb.list[nb.start[i]..nb.start[i + 1]];
            let own_state = &fleet.states[i];
            let mut near = candidates.iter().copied().filter(|&j| {
                let s = &fleet.states[j];
                (s.x_m - own_state.x_m).abs() <= reach_m && (s.y_m - own_state.y_m).abs() <= reach_m
            });
            let Some(first) = near.next() else {
                continue;
            };
            let (own, own_hull) = (motion(i), hull_of(i));
            let rho = hull_list[self.ship_hulls[i]]
                .0
                .spec
                .particulars
                .water_density_kgpm3;
            let mut total = forces[i];
            for j in std::iter::once(first).chain(near) {
                let h = match (charted(depths[i]), charted(depths[j])) {
                    (Some(a), Some(b)) => Some(a.min(b)),
                    (a, b) => a.or(b),
                };
                let f = interaction_force(&own, own_hull, &motion(j), hull_of(j), h, rho);
                if !f.is_zero() {
                    total = total.plus(f);
                }
            }
            forces[i] = total;
        }
    }

    /// Lists every eligible ship's candidates: the eligible ships within `reach_m` +
    /// [`MARGIN_M`] of it north and east, in index order, through a grid of cells that wide;
    /// and its distance to the nearest bank of `chart`.
    fn sweep(
        &mut self,
        chart: &Chart,
        fleet: &Fleet,
        eligible: &[bool],
        reach_m: f64,
        generation: u64,
    ) {
        let n = eligible.len();
        let nb = &mut self.neighbours;
        nb.bank_clear.clear();
        nb.bank_clear.extend(fleet.states.iter().map(|s| {
            let p = [s.x_m, s.y_m];
            chart
                .index
                .bank_segments()
                .iter()
                .map(|&(a, b)| offset_to_segment(p, a, b).1)
                .fold(f64::INFINITY, f64::min)
        }));
        let listed_to_m = reach_m + MARGIN_M;
        let cell_m = listed_to_m;
        let cell = |i: usize| {
            let s = &fleet.states[i];
            (
                libm::floor(s.x_m / cell_m) as i64,
                libm::floor(s.y_m / cell_m) as i64,
            )
        };
        // Last sweep's order first (the ships still there, with their new cells), then the
        // rest; sorted stably, which costs little when few ships changed cells.
        let mut order = std::mem::take(&mut self.scratch.order);
        let mut listed = std::mem::take(&mut self.scratch.listed);
        listed.clear();
        listed.resize(n, false);
        order.retain_mut(|(key, i)| {
            let keep = *i < n && !listed[*i] && eligible[*i];
            if keep {
                listed[*i] = true;
                *key = cell(*i);
            }
            keep
        });
        order.extend(
            (0..n)
                .filter(|&i| !listed[i] && eligible[i])
                .map(|i| (cell(i), i)),
        );
        order.sort_by_key(|&(key, _)| key);
        // The occupied cells in key order, each with its run of `order`.
        let mut cells = std::mem::take(&mut self.scratch.cells);
        cells.clear();
        for (k, &(key, _)) in order.iter().enumerate() {
            match cells.last_mut() {
                Some(last) if last.0 == key => last.2 = k + 1,
                _ => cells.push((key, k, k + 1)),
            }
        }
        // Each ship's candidates, gathered cell by cell, then laid out by ship.
        let mut found: Vec<(usize, usize)> = Vec::new();
        // For each row of neighbouring cells (north −1, 0, +1) a cursor into `cells` that
        // only moves forward: the cells are visited in key order, so the first neighbour
        // (n + dn, e − 1) of each row only grows. The whole sweep is linear in the cells.
        let mut cursor = [0usize; 3];
        let mut block = Vec::new();
        for &((cn, ce), from, to) in &cells {
            block.clear();
            for (row, dn) in (-1i64..=1).enumerate() {
                let first = (cn + dn, ce - 1);
                let last = (cn + dn, ce + 1);
                let c = &mut cursor[row];
                while *c < cells.len() && cells[*c].0 < first {
                    *c += 1;
                }
                for &(key, a, b) in &cells[*c..] {
                    if key > last {
                        break;
                    }
                    block.extend(order[a..b].iter().map(|&(_, j)| j));
                }
            }
            for &(_, i) in &order[from..to] {
                let own = &fleet.states[i];
                found.extend(
                    block
                        .iter()
                        .copied()
                        .filter(|&j| {
                            let s = &fleet.states[j];
                            j != i
                                && (s.x_m - own.x_m).abs() <= listed_to_m
                                && (s.y_m - own.y_m).abs() <= listed_to_m
                        })
                        .map(|j| (i, j)),
                );
            }
        }
        // By ship, each ship's candidates in index order: the order its force is summed in.
        found.sort_unstable();
        let nb = &mut self.neighbours;
        nb.start.clear();
        nb.list.clear();
        nb.listed.clear();
        let mut pairs = found.iter().peekable();
        for i in 0..n {
            nb.start.push(nb.list.len());
            if pairs.peek().is_some_and(|&&(a, _)| a == i) {
                nb.listed.push(i);
            }
            while let Some(&&(a, j)) = pairs.peek() {
                if a != i {
                    break;
                }
                nb.list.push(j);
                pairs.next();
            }
        }
        nb.start.push(nb.list.len());
        nb.at.clear();
        nb.at.extend(fleet.states.iter().map(|s| [s.x_m, s.y_m]));
        nb.eligible.clear();
        nb.eligible.extend_from_slice(eligible);
        nb.listed_to_m = listed_to_m;
        nb.generation = generation;
        nb.valid = true;
        self.scratch.order = order;
        self.scratch.listed = listed;
        self.scratch.cells = cells;
    }
}

impl Neighbours {
    /// Whether the list still holds every pair within `reach_m` of each other: made for
    /// the same ships and range, and no eligible ship has moved [`MARGIN_M`]/2 or more
    /// north or east since (two ships closing by less than the margin cannot have come
    /// into range from off the list).
    fn holds(&self, generation: u64, eligible: &[bool], reach_m: f64, fleet: &Fleet) -> bool {
        if !(self.valid
            && self.generation == generation
            && self.eligible == eligible
            && self.listed_to_m == reach_m + MARGIN_M)
        {
            return false;
        }
        let half = 0.5 * MARGIN_M;
        !fleet
            .states
            .iter()
            .zip(&self.at)
            .zip(eligible)
            .any(|((s, &[x, y]), &e)| e && !((s.x_m - x).abs() < half && (s.y_m - y).abs() < half))
    }
}

/// A charted depth's metres; `None` off every depth area (or on land).
fn charted(depth: Depth) -> Option<f64> {
    match depth {
        Depth::Charted(h) => Some(h),
        Depth::Land | Depth::Unknown => None,
    }
}

/// Every ship's external force back to zero (the effects switched off, or no chart).
pub(super) fn clear(roster: &mut Roster) {
    let external = &mut roster.fleet_mut().external;
    if external.iter().any(|f| !f.is_zero()) {
        external.fill(ExternalForce::ZERO);
    }
}

/// From `p` to the nearest point of segment `a`–`b`: the offset (north, east) and its
/// length.
fn offset_to_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> ([f64; 2], f64) {
    let q = closest_point(p, a, b);
    let (dn, de) = (q[0] - p[0], q[1] - p[1]);
    ([dn, de], libm::sqrt(dn * dn + de * de))
}

/// The point of segment `a`–`b` nearest `p`.
fn closest_point(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    let (dn, de) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dn * dn + de * de;
    if len2 <= 0.0 {
        return a;
    }
    let t = (((p[0] - a[0]) * dn + (p[1] - a[1]) * de) / len2).clamp(0.0, 1.0);
    [a[0] + t * dn, a[1] + t * de]
}
