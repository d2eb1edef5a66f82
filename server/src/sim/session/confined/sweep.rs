//! The sweep: every eligible ship's candidates for the ship–ship interaction and its
//! distance to the nearest bank, listed through a grid of cells and kept while they hold
//! ([`Neighbours::holds`]), so that most ticks need no sweep.

use crate::chart::Chart;
use crate::physics::Fleet;

use super::{offset_to_segment, Confined, MARGIN_M};

/// Each ship's candidates from the last sweep, and what they were listed for.
#[derive(Debug, Default)]
pub(super) struct Neighbours {
    /// False before the first sweep, after a new chart, and after a tick when neither
    /// effect acted (the list is not kept up then).
    pub(super) valid: bool,
    /// The roster's generation at the sweep.
    pub(super) generation: u64,
    /// Who took part (with a finite position) at the sweep.
    pub(super) eligible: Vec<bool>,
    /// The range (north or east) the candidates were listed for, plus [`MARGIN_M`].
    pub(super) listed_to_m: f64,
    /// Each ship's position at the sweep.
    pub(super) at: Vec<[f64; 2]>,
    /// Each ship's distance at the sweep to the nearest bank (infinite with none).
    pub(super) bank_clear: Vec<f64>,
    /// Each ship's bound on u²/h ([`crate::physics::bank::reach_limit`]) while the list
    /// holds: from its distance to the nearest bank at the sweep less the most it can
    /// have moved while the list holds (it moves less than [`MARGIN_M`]/2 north and east,
    /// so less than 1.5 × [`MARGIN_M`]/2).
    pub(super) bank_limit: Vec<f64>,
    /// Ship `i`'s candidates are `list[start[i]..start[i + 1]]`, in index order.
    pub(super) start: Vec<usize>,
    pub(super) list: Vec<usize>,
    /// The ships with any candidate, in index order.
    pub(super) listed: Vec<usize>,
}

impl Neighbours {
    /// Whether the list still holds every pair within `reach_m` of each other, given
    /// that no eligible ship has moved [`MARGIN_M`]/2 or more north or east since the
    /// sweep ([`Confined::survey`] looks): made for the same ships and range (two ships
    /// closing by less than the margin cannot have come into range from off the list).
    pub(super) fn holds(&self, generation: u64, eligible: &[bool], reach_m: f64) -> bool {
        self.valid
            && self.generation == generation
            && self.eligible == eligible
            && self.listed_to_m == reach_m + MARGIN_M
    }
}

impl Confined {
    /// Lists every eligible ship's candidates: the eligible ships within `reach_m` +
    /// [`MARGIN_M`] of it north and east, in index order, through a grid of cells that wide;
    /// and its distance to the nearest bank of `chart`.
    pub(super) fn sweep(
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
        // The list holds while no eligible ship has moved MARGIN_M/2 north or east: so
        // less than √2 × MARGIN_M/2 < 1.5 × MARGIN_M/2 (as `clear_of_banks` takes it).
        let moves_m = 1.5 * (0.5 * MARGIN_M);
        let (hulls, hull_list) = (&self.ship_hulls, &self.hull_list);
        nb.bank_limit.clear();
        nb.bank_limit
            .extend(nb.bank_clear.iter().zip(hulls).map(|(&clear_m, &k)| {
                let beam_m = hull_list[k].0.spec.particulars.beam_m;
                crate::physics::bank::reach_limit(beam_m, clear_m - moves_m)
            }));
        let listed_to_m = reach_m + MARGIN_M;
        let cell_m = listed_to_m;
        // A cell's key (see [`cell_key`]).
        let cell = |i: usize| {
            let s = &fleet.states[i];
            cell_key(s.x_m / cell_m, s.y_m / cell_m)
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
        let mut found = std::mem::take(&mut self.scratch.found);
        found.clear();
        // For each row of neighbouring cells (north −1, 0, +1) a cursor into `cells` that
        // only moves forward: the cells are visited in key order, so the first neighbour
        // (n + dn, e − 1) of each row only grows. The whole sweep is linear in the cells.
        let mut cursor = [0usize; 3];
        for &(key, from, to) in &cells {
            // A row's three cells are neighbours in key order, and their ships one run of
            // `order`: each row is a range of it (gathering them into a list cost more
            // than the rest of the sweep in a fleet spread one ship a cell).
            let mut rows = [(0usize, 0usize); 3];
            for (row, dn) in (-1i64..=1).enumerate() {
                let first = key + dn * CELL_ROW - 1;
                let last = key + dn * CELL_ROW + 1;
                let c = &mut cursor[row];
                while *c < cells.len() && cells[*c].0 < first {
                    *c += 1;
                }
                let mut end = *c;
                while end < cells.len() && cells[end].0 <= last {
                    end += 1;
                }
                if end > *c {
                    rows[row] = (cells[*c].1, cells[end - 1].2);
                }
            }
            for &(_, i) in &order[from..to] {
                let own = &fleet.states[i];
                for &(a, b) in &rows {
                    for &(_, j) in &order[a..b] {
                        let s = &fleet.states[j];
                        if j != i
                            && (s.x_m - own.x_m).abs() <= listed_to_m
                            && (s.y_m - own.y_m).abs() <= listed_to_m
                        {
                            found.push((i, j));
                        }
                    }
                }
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
        self.scratch.found = found;
    }
}

/// The key of a cell of the sweep's grid: [`CELL_ROW`] × its row north plus its column
/// east, which orders the cells as the pairs (row, column) would, in one comparison
/// (the sweep compares keys for every cell it visits). `n` and `e` are a ship's place in
/// cells; rows and columns are held within ±2³⁰ (a billion cells, beyond any chart),
/// so that a neighbour's column never reaches another row: cells beyond merge, and the
/// pairs there are still all found, as their distances decide.
fn cell_key(n: f64, e: f64) -> i64 {
    const HELD: f64 = (1u64 << 30) as f64;
    let row = libm::floor(n).clamp(-HELD, HELD) as i64;
    let column = libm::floor(e).clamp(-HELD, HELD) as i64;
    row * CELL_ROW + column
}

/// One row of the sweep's grid in a cell's key ([`cell_key`]).
const CELL_ROW: i64 = 1 << 32;
