//! CPA/TCPA: each ship's closest point of approach to the ships within range, each
//! second.
//!
//! For ships at p₁, p₂ with velocities v₁, v₂ over the water (a current moves both
//! alike, so it cancels), d = p₂ − p₁ and w = v₂ − v₁:
//! TCPA = −(d·w)/|w|² and CPA = |d + w·TCPA| (with |w| = 0: TCPA 0, CPA |d|). A negative
//! TCPA means the pair is opening: the closest point is behind them. Pairs are found
//! through a grid of cells a quarter of the range across, sorted by cell.
//!
//! Each ship keeps its nearest `max_targets` others within range, as an ARPA tracks a
//! bounded number of targets (IMO MSC.192(79) §5.25.2: 40 for the largest ships); that
//! bounds the table at `max_targets` entries per ship however dense the fleet, which a
//! 20 000-ship bench fleet 1 km apart, with ~270 ships within 5 nm of each, needs
//! (`docs/performance.md`).
//!
//! The table is kept compact, by fleet index ([`Cpa`]); the wire types (the recorder's
//! and the stream's [`CpaTable`], the API's [`CpaReply`]) are made from it when asked.
//! It is built from a snapshot taken at the second's first tick, [`SLICE`] own ships per
//! tick ([`CpaWork`]), so that a large fleet spreads the work over the ticks and no tick
//! pays for all of it.

pub use client_proto::{CpaEntry, CpaReply, CpaTable, CpaTarget};
use serde::ser::{SerializeSeq, SerializeStruct};
use serde::{Serialize, Serializer};

use crate::physics::ShipState;

/// Own ships whose targets one tick computes: a fleet up to this size gets its table in
/// the tick the second starts; a larger one over ⌈n / SLICE⌉ ticks.
pub const SLICE: usize = 2000;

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

/// One target of one own ship.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Target {
    other: u32,
    range_m: f64,
    cpa_m: f64,
    tcpa_s: f64,
}

/// One second's table, by fleet index of the snapshot it was made from.
#[derive(Debug, Default)]
pub struct Cpa {
    pub tick: u64,
    pub sim_time_s: f64,
    pub range_m: f64,
    pub max_targets: u32,
    /// The snapshot's ids, by fleet index.
    ids: Vec<String>,
    /// Fleet indices ordered by id.
    by_id: Vec<u32>,
    /// Own ship i's targets are `targets[start[i]..start[i + 1]]`, closest CPA first.
    start: Vec<u32>,
    targets: Vec<Target>,
    /// By fleet index, the range² of own ship i's farthest target when it had more
    /// candidates in range than `max_targets` (infinite otherwise): where the next
    /// table starts looking ([`CpaWork::start`]).
    kept_d2: Vec<f64>,
}

impl Cpa {
    /// Whether no ship has a target.
    pub fn is_empty(&self) -> bool {
        self.targets.is_empty()
    }

    /// Entries in the table (targets over every own ship).
    pub fn len(&self) -> usize {
        self.targets.len()
    }

    fn index_of(&self, id: &str) -> Option<usize> {
        let k = self
            .by_id
            .partition_point(|&i| self.ids[i as usize].as_str() < id);
        let i = *self.by_id.get(k)? as usize;
        (self.ids[i] == id).then_some(i)
    }

    fn targets_of(&self, i: usize) -> &[Target] {
        &self.targets[self.start[i] as usize..self.start[i + 1] as usize]
    }

    /// Ship `id`'s part, as `GET /api/v1/ships/{id}/cpa` and `{prefix}/ships/{id}/cpa`
    /// give it (no targets for a ship not in the table).
    pub fn reply(&self, id: &str) -> CpaReply {
        let targets = match self.index_of(id) {
            None => Vec::new(),
            Some(i) => self
                .targets_of(i)
                .iter()
                .map(|t| CpaTarget {
                    other: self.ids[t.other as usize].clone(),
                    range_m: t.range_m,
                    cpa_m: t.cpa_m,
                    tcpa_s: t.tcpa_s,
                })
                .collect(),
        };
        CpaReply {
            id: id.to_owned(),
            tick: self.tick,
            sim_time_s: self.sim_time_s,
            range_m: self.range_m,
            max_targets: self.max_targets,
            targets,
        }
    }

    /// The own ships that have targets, in id order, with their fleet index.
    pub fn ships(&self) -> impl Iterator<Item = (usize, &str)> + '_ {
        self.by_id
            .iter()
            .map(|&i| i as usize)
            .filter(|&i| self.start[i] != self.start[i + 1])
            .map(|i| (i, self.ids[i].as_str()))
    }

    /// The table as a [`CpaTable`] would serialise, for the own ships `wanted` picks
    /// (given the fleet index and id), written straight from the compact form.
    pub fn table<'a>(&'a self, wanted: &'a dyn Fn(usize, &str) -> bool) -> TableView<'a> {
        TableView { cpa: self, wanted }
    }

    /// The whole table as the wire type (tests and small fleets; the sinks use
    /// [`Cpa::table`], which copies nothing).
    pub fn to_table(&self) -> CpaTable {
        let json = serde_json::to_vec(&self.table(&|_, _| true)).expect("a table serialises");
        serde_json::from_slice(&json).expect("a table reads back")
    }
}

/// A [`Cpa`] serialised as a [`CpaTable`], field for field, for the own ships chosen.
pub struct TableView<'a> {
    cpa: &'a Cpa,
    wanted: &'a dyn Fn(usize, &str) -> bool,
}

impl TableView<'_> {
    /// Whether the view lists no entry.
    pub fn is_empty(&self) -> bool {
        !self.cpa.ships().any(|(i, id)| (self.wanted)(i, id))
    }
}

impl Serialize for TableView<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let c = self.cpa;
        let mut t = serializer.serialize_struct("CpaTable", 5)?;
        t.serialize_field("tick", &c.tick)?;
        t.serialize_field("sim_time_s", &c.sim_time_s)?;
        t.serialize_field("range_m", &c.range_m)?;
        t.serialize_field("max_targets", &c.max_targets)?;
        t.serialize_field("entries", &Entries(self))?;
        t.end()
    }
}

struct Entries<'a, 'b>(&'b TableView<'a>);

/// One entry as [`CpaEntry`] serialises.
#[derive(Serialize)]
struct EntryRef<'a> {
    id: &'a str,
    other: &'a str,
    range_m: f64,
    cpa_m: f64,
    tcpa_s: f64,
}

impl Serialize for Entries<'_, '_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let view = self.0;
        let c = view.cpa;
        let mut seq = serializer.serialize_seq(None)?;
        for (i, id) in c.ships().filter(|&(i, id)| (view.wanted)(i, id)) {
            for t in c.targets_of(i) {
                seq.serialize_element(&EntryRef {
                    id,
                    other: &c.ids[t.other as usize],
                    range_m: t.range_m,
                    cpa_m: t.cpa_m,
                    tcpa_s: t.tcpa_s,
                })?;
            }
        }
        seq.end()
    }
}

/// What a table is built from: the fleet at the second's first tick.
#[derive(Debug)]
struct Snapshot {
    ids: Vec<String>,
    pos: Vec<[f64; 2]>,
    vel: Vec<[f64; 2]>,
    /// Ships that take part (not skipped, position finite).
    active: Vec<bool>,
    /// The side of the grid's cells, metres.
    cell_m: f64,
    /// (cell north, cell east, fleet index) of the active ships, sorted.
    grid: Vec<(i64, i64, u32)>,
    /// The position of each entry of `grid`, in its order: an own ship's candidates are
    /// read in one sweep of memory, not at random by fleet index.
    grid_pos: Vec<[f64; 2]>,
    /// By fleet index, the range² within which the last table found more than
    /// `max_targets` candidates for the same ship, widened by [`HINT_MARGIN_M`]
    /// (infinite: no hint).
    hint_d2: Vec<f64>,
}

/// How far beyond its last table's farthest target an own ship first looks. Two ships
/// close at most ~30 m/s between tables a second or a few apart; a wider margin only
/// keeps more candidates, a narrower one sends more ships round the whole range again.
const HINT_MARGIN_M: f64 = 500.0;

/// Cells of the grid a range across: a ship's look over the whole range reads the cells
/// of a square 2.25 ranges across (5.06 range² where range-sized cells read 9), and a
/// look as far as its hint far fewer.
const CELLS_PER_RANGE: f64 = 4.0;

/// A table being built, own ship by own ship.
#[derive(Debug)]
pub struct CpaWork {
    snap: Snapshot,
    out: Cpa,
    /// Scratch: (range², other) of one own ship's candidates.
    near: Vec<(f64, u32)>,
    /// An old table's id order, written over when the table is finished.
    spare_by_id: Vec<u32>,
    adopted: bool,
}

impl CpaWork {
    /// Starts the table of the fleet as it is at the end of `tick` (sim time
    /// `sim_time_s`), from `last`, the table before it, if any (where each ship starts
    /// looking; the table is the same without it).
    pub fn start(
        ids: &[&str],
        states: &[ShipState],
        skip: &[bool],
        range_m: f64,
        max_targets: u32,
        (tick, sim_time_s): (u64, f64),
        last: Option<&Cpa>,
    ) -> Self {
        let cell_m = range_m / CELLS_PER_RANGE;
        let cell = |v: f64| libm::floor(v / cell_m) as i64;
        let active: Vec<bool> = (0..states.len())
            .map(|i| !skip[i] && states[i].x_m.is_finite() && states[i].y_m.is_finite())
            .collect();
        let mut grid: Vec<(i64, i64, u32)> = (0..states.len())
            .filter(|&i| active[i])
            .map(|i| (cell(states[i].x_m), cell(states[i].y_m), i as u32))
            .collect();
        grid.sort_unstable();
        let grid_pos = grid
            .iter()
            .map(|&(_, _, i)| [states[i as usize].x_m, states[i as usize].y_m])
            .collect();
        // The last table's reach for the same ship at the same index, under the same
        // range and count. Only where to look first: a ship that finds fewer than
        // `max_targets` within it looks over the whole range (`own_ship`).
        let same = |c: &&Cpa| c.range_m == range_m && c.max_targets == max_targets;
        let hint_d2 = match last.filter(same) {
            Some(c) => (0..states.len())
                .map(|i| match (c.ids.get(i), c.kept_d2.get(i)) {
                    (Some(id), Some(&d2)) if id == ids[i] && d2.is_finite() => {
                        let reach = libm::sqrt(d2) + HINT_MARGIN_M;
                        reach * reach
                    }
                    _ => f64::INFINITY,
                })
                .collect(),
            None => vec![f64::INFINITY; states.len()],
        };
        let mut start = Vec::with_capacity(states.len() + 1);
        start.push(0);
        CpaWork {
            snap: Snapshot {
                ids: ids.iter().map(|s| (*s).to_owned()).collect(),
                pos: states.iter().map(|s| [s.x_m, s.y_m]).collect(),
                vel: states.iter().map(velocity).collect(),
                active,
                cell_m,
                grid,
                grid_pos,
                hint_d2,
            },
            out: Cpa {
                tick,
                sim_time_s,
                range_m,
                max_targets,
                start,
                kept_d2: vec![f64::INFINITY; states.len()],
                ..Cpa::default()
            },
            near: Vec::new(),
            spare_by_id: Vec::new(),
            adopted: false,
        }
    }

    /// Gives the work an old table to write its targets and id order over (the targets
    /// made so far are copied into it): their vectors keep the memory they had. At 20 000
    /// ships the targets are ~25 MB; grown afresh each second they were mapped and
    /// page-faulted in anew, 8 % of the tick loop's thread (perf, docs/performance.md,
    /// session 18). The table made is the same either way.
    pub fn adopt(&mut self, old: Cpa) {
        let Cpa {
            mut targets,
            mut by_id,
            ..
        } = old;
        targets.clear();
        targets.extend_from_slice(&self.out.targets);
        by_id.clear();
        self.out.targets = targets;
        self.spare_by_id = by_id;
        self.adopted = true;
    }

    /// Whether the work has been given an old table ([`CpaWork::adopt`]).
    pub fn adopted(&self) -> bool {
        self.adopted
    }

    /// Computes the targets of the next `count` own ships; the finished table once every
    /// ship has had its turn.
    pub fn advance(&mut self, count: usize) -> Option<Cpa> {
        let n = self.snap.ids.len();
        let from = self.out.start.len() - 1;
        for i in from..from.saturating_add(count).min(n) {
            self.own_ship(i);
            self.out.start.push(self.out.targets.len() as u32);
        }
        if self.out.start.len() - 1 < n {
            return None;
        }
        let mut out = std::mem::take(&mut self.out);
        out.ids = std::mem::take(&mut self.snap.ids);
        let mut by_id = std::mem::take(&mut self.spare_by_id);
        by_id.extend(0..n as u32);
        by_id.sort_unstable_by(|&a, &b| out.ids[a as usize].cmp(&out.ids[b as usize]));
        out.by_id = by_id;
        Some(out)
    }

    /// Ship i's nearest `max_targets` within range, closest CPA first.
    ///
    /// A ship of a dense fleet first looks only as far as its last table's farthest
    /// target and a margin: when at least `max_targets` candidates are that near, the
    /// nearest `max_targets` are among them, exactly those a look over the whole range
    /// keeps, and far fewer are sorted (a 20 000-ship bench fleet 1 km apart has ~270
    /// within 5 nm for 40 targets). Otherwise it looks over the whole range.
    fn own_ship(&mut self, i: usize) {
        let s = &self.snap;
        if !s.active[i] {
            return;
        }
        let range = self.out.range_m;
        let cap = self.out.max_targets as usize;
        let whole = range * range;
        let hint = s.hint_d2[i];
        self.gather(i, hint.min(whole));
        if hint < whole && self.near.len() < cap {
            self.gather(i, whole);
        }
        let s = &self.snap;
        let nearer = |a: &(f64, u32), b: &(f64, u32)| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1));
        if cap == 0 {
            self.near.clear();
        } else if self.near.len() >= cap {
            if self.near.len() > cap {
                self.near.select_nth_unstable_by(cap - 1, nearer);
                self.near.truncate(cap);
            }
            let farthest = self.near.iter().map(|n| n.0).fold(0.0, f64::max);
            self.out.kept_d2[i] = farthest;
        }
        let first = self.out.targets.len();
        for &(d2, j) in &self.near {
            let j = j as usize;
            let (cpa, tcpa) = cpa_tcpa(s.pos[i], s.vel[i], s.pos[j], s.vel[j]);
            self.out.targets.push(Target {
                other: j as u32,
                range_m: libm::sqrt(d2),
                cpa_m: cpa,
                tcpa_s: tcpa,
            });
        }
        let ids = &s.ids;
        self.out.targets[first..].sort_unstable_by(|a, b| {
            a.cpa_m
                .total_cmp(&b.cpa_m)
                .then_with(|| ids[a.other as usize].cmp(&ids[b.other as usize]))
        });
    }

    /// Ship i's candidates within range² `reach_d2` into `near`, as (range², index).
    fn gather(&mut self, i: usize, reach_d2: f64) {
        let s = &self.snap;
        let [x, y] = s.pos[i];
        // Every ship within the reach is in these cells: the square around it, widened
        // by far more than the rounding of the range² test.
        let reach = libm::sqrt(reach_d2) * (1.0 + 1e-9) + 1e-6;
        let cell = |v: f64| libm::floor(v / s.cell_m) as i64;
        let (east_lo, east_hi) = (cell(y - reach), cell(y + reach));
        self.near.clear();
        // The grid is sorted by (north cell, east cell): a row's cells are one run of it.
        for row in cell(x - reach)..=cell(x + reach) {
            let from = s.grid.partition_point(|&(n, e, _)| (n, e) < (row, east_lo));
            let to = from + s.grid[from..].partition_point(|&(n, e, _)| (n, e) <= (row, east_hi));
            // Written whether kept or not, and kept by counting: whether a candidate is
            // in range is a coin toss for a branch (a third of them are).
            let base = self.near.len();
            self.near.resize(base + (to - from), (0.0, 0));
            let mut kept = base;
            for (&(_, _, j), &[xj, yj]) in s.grid[from..to].iter().zip(&s.grid_pos[from..to]) {
                let (dx, dy) = (xj - x, yj - y);
                let d2 = dx * dx + dy * dy;
                self.near[kept] = (d2, j);
                kept += usize::from((d2 <= reach_d2) & (j as usize != i));
            }
            self.near.truncate(kept);
        }
    }
}

#[cfg(test)]
mod tests;
