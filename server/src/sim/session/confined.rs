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
//!   looked at (charts with banks are channels of a few edges). Most ships are far from
//!   every bank, and they are passed over at the cost of a product: the sweep (below)
//!   finds each ship's distance to the nearest bank and folds it, less the most the ship
//!   can move before the next sweep, into one bound on u²/h (`physics::bank::reach_limit`)
//!   below which no bank can be within its reach; a ship over it is looked at as before.
//!   Passing over a ship gives the zero force looking at it would give, so no bit moves.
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

mod sweep;
use sweep::Neighbours;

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
    /// Each ship's length by fleet index (its own model's), found with `ship_hulls`: the
    /// longest ship taking part is read from it every tick.
    ship_lengths: Vec<f64>,
    /// A tick's working lists, kept so that their memory is reused tick after tick.
    scratch: Scratch,
    /// The last sweep's candidates.
    neighbours: Neighbours,
    /// Whether the fleet's external forces may hold a force this module set (false: all
    /// zero, as a fleet starts and as [`clear`] leaves them), so that a tick on a chart
    /// without banks need not look at every ship's force to know there is none to clear.
    forces_set: bool,
}

/// What [`Confined::before_step`] builds each tick, emptied and refilled.
#[derive(Debug, Default)]
struct Scratch {
    /// The ships by cell, kept from tick to tick (see the module comment).
    order: Vec<(i64, usize)>,
    /// Which ships `order` already holds, while it is refilled.
    listed: Vec<bool>,
    eligible: Vec<bool>,
    cells: Vec<(i64, usize, usize)>,
    /// The sweep's pairs (ship, candidate).
    found: Vec<(usize, usize)>,
    /// The ships whose bank force is looked at this tick (see [`Confined::survey`]).
    near: Vec<usize>,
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
            if std::mem::take(&mut self.forces_set) {
                clear(roster);
            }
            self.neighbours.valid = false;
            return;
        }
        self.forces_set = true;
        let mut forces = std::mem::take(&mut roster.fleet_mut().external);
        forces.clear();
        forces.resize(n, ExternalForce::ZERO);
        self.hulls_for(roster);
        // One pass over the fleet finds who is eligible, whether the list still holds and,
        // by its bounds, which ships may be near a bank; a sweep (every few seconds) makes
        // the list and the bounds afresh, and the ships near a bank are found again.
        let (reach_m, moved) = self.survey(roster.fleet(), part, depths, banks);
        let fleet = roster.fleet();
        if moved
            || !self
                .neighbours
                .holds(roster.generation(), &self.scratch.eligible, reach_m)
        {
            let eligible = std::mem::take(&mut self.scratch.eligible);
            self.sweep(chart, fleet, &eligible, reach_m, roster.generation());
            self.scratch.eligible = eligible;
            self.find_near(fleet, part, depths, banks);
        }
        // The ships the bounds did not pass over: as close as the last sweep allows, from
        // how far each has moved since, and then by the distance itself.
        for &i in &self.scratch.near {
            let depth = charted(depths[i]);
            if !(self.scratch.eligible[i] && self.clear_of_banks(roster, i, depth)) {
                forces[i] = self.bank(chart, roster, i, depth);
            }
        }
        if ships {
            self.ships(roster, reach_m, depths, &mut forces);
        }
        roster.fleet_mut().external = forces;
    }

    /// Each ship's hull (`ship_hulls`) and length, found again when the roster's ships
    /// changed.
    fn hulls_for(&mut self, roster: &Roster) {
        let n = roster.len();
        if self.ship_hulls_for == Some(roster.generation()) && self.ship_hulls.len() == n {
            return;
        }
        // Ships of one model are usually listed together: the last model's hull is kept
        // at hand rather than looked up again.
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
        self.ship_lengths.clear();
        self.ship_lengths.extend(
            ship_hulls
                .iter()
                .map(|&k| self.hull_list[k].0.spec.particulars.length_m),
        );
        self.ship_hulls = ship_hulls;
        self.ship_hulls_for = Some(roster.generation());
    }

    /// The tick's one pass over the fleet: whether each ship takes part with a finite
    /// position (`scratch.eligible`), whether an eligible ship has moved [`MARGIN_M`]/2
    /// or more north or east since the last sweep (or there is no list: then the list
    /// does not hold), and, by the list's bounds, the ships that may be near a bank
    /// (`scratch.near`, meaningful only while the list holds). Returns the widest range,
    /// north or east, of any pair, and whether a ship moved so.
    ///
    /// One pass rather than three, each over the whole fleet: this runs for every ship
    /// at every tick, and most ships need nothing else.
    fn survey(
        &mut self,
        fleet: &Fleet,
        part: &[bool],
        depths: &[Depth],
        banks: bool,
    ) -> (f64, bool) {
        let n = fleet.len();
        let states = &fleet.states[..n];
        let (part, depths) = (&part[..n], &depths[..n]);
        let lengths = &self.ship_lengths[..n];
        let nb = &self.neighbours;
        self.scratch.eligible.clear();
        self.scratch.eligible.resize(n, false);
        // (A slice, not the vector: its length known here, the loop checks no index.)
        let eligible = &mut self.scratch.eligible[..n];
        let near = &mut self.scratch.near;
        near.clear();
        let mut longest: f64 = 1.0;
        let listed = nb.valid && nb.at.len() == n && nb.bank_limit.len() == n;
        if !listed {
            for i in 0..n {
                let s = &states[i];
                eligible[i] = part[i] && finite(s.x_m, s.y_m);
                if part[i] && lengths[i] > longest {
                    longest = lengths[i];
                }
            }
            return (range_m(longest), true);
        }
        let (at, limits) = (&nb.at[..n], &nb.bank_limit[..n]);
        let half = 0.5 * MARGIN_M;
        let mut moved = false;
        for i in 0..n {
            let s = &states[i];
            let takes_part = part[i];
            // Within half the margin of where it was at the sweep (a finite place), and so
            // finite itself: most ships, which need no test of their own for that.
            let [x, y] = at[i];
            let still = (s.x_m - x).abs() < half && (s.y_m - y).abs() < half;
            let e = takes_part && (still || finite(s.x_m, s.y_m));
            eligible[i] = e;
            // (`f64::max` without its NaN handling: a length is a positive number.)
            if takes_part && lengths[i] > longest {
                longest = lengths[i];
            }
            moved |= e && !still;
            if looks_near(banks, takes_part, e, limits[i], s.u_mps, depths[i]) {
                near.push(i);
            }
        }
        (range_m(longest), moved)
    }

    /// The ships that may be near a bank by the list's bounds (`scratch.near`), after a
    /// sweep.
    fn find_near(&mut self, fleet: &Fleet, part: &[bool], depths: &[Depth], banks: bool) {
        let nb = &self.neighbours;
        let near = &mut self.scratch.near;
        near.clear();
        for (i, s) in fleet.states.iter().enumerate() {
            let limit = nb.bank_limit[i];
            if looks_near(
                banks,
                part[i],
                self.scratch.eligible[i],
                limit,
                s.u_mps,
                depths[i],
            ) {
                near.push(i);
            }
        }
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
}

/// No pair farther apart than this in north or east is in range (the widest of
/// `physics::interaction`'s ranges for two ships of length `longest`): such pairs are
/// passed over here, as `interaction_force` would return zero for them.
fn range_m(longest: f64) -> f64 {
    2.0 * longest * LONGITUDINAL_RANGE.max(LATERAL_RANGE)
}

/// Whether a ship's bank force must be looked at: the effect acts, the ship takes part,
/// and it is not an eligible ship that its bound (`Neighbours::bank_limit`, one product)
/// passes over as beyond every bank's reach.
fn looks_near(
    banks: bool,
    part: bool,
    eligible: bool,
    limit: f64,
    u_mps: f64,
    depth: Depth,
) -> bool {
    banks
        && part
        && !(eligible && crate::physics::bank::reach_limit_holds(limit, u_mps, charted(depth)))
}

/// Whether `x` and `y` are both finite: x − x is 0 for a finite x and NaN for an infinite
/// one or a NaN (two subtractions and a comparison, where `is_finite` tests each one's
/// bits: this is asked of every ship at every tick).
#[inline]
#[allow(clippy::eq_op)] // x − x is the point: 0 or NaN.
fn finite(x: f64, y: f64) -> bool {
    (x - x) + (y - y) == 0.0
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
