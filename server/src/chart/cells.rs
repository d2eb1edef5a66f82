//! A coarse grid over the chart that answers most lookups without a ray test.
//!
//! Every ship asks the chart at every tick: the depth under it (for its shallow-water
//! model and its under-keel clearance) and whether its hull outline reaches land (a walk
//! of a few dozen points). A band of the index holds tens to hundreds of edges, so that
//! was most of the chart's cost per ship. But away from the coast and from the edges of
//! depth areas the answer is the same all around: a cell of the grid that no polygon
//! edge comes near (within one cell) has one answer for every point in it, and so has
//! every connected region of such cells: the chart's load finds it with one exact test
//! per region and fills the region. A lookup in such a cell is an index computation;
//! anywhere else (and for the cells an edge crosses) the exact test answers as before, so
//! the grid never changes an answer, only how fast it comes. Outside the grid, which
//! spans every edge of the chart, no polygon reaches: no land, no charted depth.
//!
//! Each cell also knows its clearance from land in cells, so that a hull far from any
//! coast is cleared in one lookup (`clear_around`), without its outline.

use super::index::Depth;
use super::local::Xy;

/// At most this many cells a side.
const MAX_SIDE: usize = 1024;
/// Cells are at least this large, metres.
const MIN_CELL_M: f64 = 25.0;

/// A cell whose answer is "an edge is near: ask the exact test".
const NEAR: u16 = u16::MAX;
/// At most this many distinct answers (a chart has tens of depths).
const MAX_ANSWERS: usize = NEAR as usize - 1;

/// The grid (cells by north row, then east column).
///
/// A cell holds an index into `answers` (the distinct depths of the cells no edge comes
/// near, found once) or [`NEAR`]: two bytes a cell, so the largest grid (1026²) is 2 MB
/// where 16-byte answers would take 17 MB, and a harbour's stays in cache while the fleet
/// is looked up. `clear` holds, for each cell, how many
/// cells around it (Chebyshev distance) are certainly off land: a hull within that many
/// cells of its own cell needs no outline at all.
#[derive(Debug, Default)]
pub(super) struct Cells {
    n0: f64,
    e0: f64,
    size_m: f64,
    /// 1 / `size_m`: lookups multiply (a point on a cell's edge may fall in either
    /// cell, and both give the same answer: an answered cell has no edge within a cell).
    per_m: f64,
    rows: usize,
    cols: usize,
    /// The same as floats, for the in-grid test every ship makes every tick (a `usize`
    /// to `f64` conversion is several instructions on x86-64).
    rows_f: f64,
    cols_f: f64,
    cells: Vec<u16>,
    answers: Vec<Depth>,
    clear: Vec<u16>,
}

/// One caller's last cell of the grid and what the grid holds for it (see
/// [`ChartIndex::sound`](super::ChartIndex::sound)): a ship stays in a cell for many ticks, so a fleet's lookups read
/// their own memo, in fleet order, instead of the grid at random.
///
/// The memo holds the cell's bounds, in cells from the grid's corner (north, east): a
/// point whose place falls within them is in the cell, which four comparisons say, where
/// finding the cell's index takes two saturating casts and a product (every ship, every
/// tick, and a ship changes cells every few seconds).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sounding {
    /// The cell's first place and the next cell's, north and east: the cell holds the
    /// places `lo ≤ i < hi` (integers, exact as floats). NaN before any lookup, which
    /// holds no place.
    lo: [f64; 2],
    hi: [f64; 2],
    /// What [`Cells::sound`] answers in the cell, kept as it answers it (no table to
    /// read, no product to take, on a lookup in the same cell).
    depth: Option<Depth>,
    clear_m: f64,
}

impl Default for Sounding {
    fn default() -> Self {
        Sounding {
            lo: [f64::NAN; 2],
            hi: [f64::NAN; 2],
            depth: None,
            clear_m: -1.0,
        }
    }
}

impl Cells {
    /// The grid over the chart's land and depth-area edges: each cell no edge comes near
    /// answered by `exact` at its centre, and each cell's clearance from land (cells no
    /// land edge comes near, off land by `exact_on_land` at their centre, are water).
    pub fn build(
        land_edges: &[(Xy, Xy)],
        depth_edges: &[(Xy, Xy)],
        exact: impl Fn(Xy) -> Depth,
        exact_on_land: impl Fn(Xy) -> bool,
    ) -> Cells {
        let edges: Vec<(Xy, Xy)> = land_edges.iter().chain(depth_edges).copied().collect();
        if edges.is_empty() {
            return Cells::default();
        }
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for (a, b) in &edges {
            for p in [a, b] {
                for k in 0..2 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
        }
        let extent = (hi[0] - lo[0]).max(hi[1] - lo[1]);
        let size_m = (extent / (MAX_SIDE - 2) as f64).max(MIN_CELL_M);
        // One cell of margin on every side, so that every edge is inside the grid.
        let (n0, e0) = (lo[0] - size_m, lo[1] - size_m);
        let rows = (((hi[0] - n0) / size_m) as usize + 2).min(MAX_SIDE + 2);
        let cols = (((hi[1] - e0) / size_m) as usize + 2).min(MAX_SIDE + 2);
        let near = marks(&edges, n0, e0, size_m, rows, cols);
        // Land alone, for the clearance: a cell near only a depth area's edge is water.
        let near_land = marks(land_edges, n0, e0, size_m, rows, cols);
        let mut answers: Vec<Depth> = Vec::new();
        // Unanswered cells (not near) hold UNSET until their region is filled.
        const UNSET: u16 = NEAR - 1;
        let mut cells: Vec<u16> = near.iter().map(|&n| if n { NEAR } else { UNSET }).collect();
        // Two side-by-side cells that no edge comes near have the same answer (the line
        // between their centres crosses no edge), so each connected region of them is
        // answered by one exact test, at the centre of its first cell, and filled.
        let mut stack = Vec::new();
        for k0 in 0..rows * cols {
            if cells[k0] != UNSET {
                continue;
            }
            let (r, c) = (k0 / cols, k0 % cols);
            let d = exact([
                n0 + (r as f64 + 0.5) * size_m,
                e0 + (c as f64 + 0.5) * size_m,
            ]);
            // Compared by bits: the answer given back must be the exact test's.
            let same = |a: &Depth| match (a, &d) {
                (Depth::Charted(x), Depth::Charted(y)) => x.to_bits() == y.to_bits(),
                (a, d) => a == d,
            };
            let index = match answers.iter().position(same) {
                Some(i) => i as u16,
                None if answers.len() < MAX_ANSWERS => {
                    answers.push(d);
                    (answers.len() - 1) as u16
                }
                // More distinct depths than the table holds: the exact test answers.
                None => NEAR,
            };
            cells[k0] = index;
            stack.push(k0);
            while let Some(k) = stack.pop() {
                let (r, c) = (k / cols, k % cols);
                let mut visit = |k: usize| {
                    if cells[k] == UNSET {
                        cells[k] = index;
                        stack.push(k);
                    }
                };
                if r > 0 {
                    visit(k - cols);
                }
                if r + 1 < rows {
                    visit(k + cols);
                }
                if c > 0 {
                    visit(k - 1);
                }
                if c + 1 < cols {
                    visit(k + 1);
                }
            }
        }
        cells.shrink_to_fit();
        let centre = |k: usize| {
            let (r, c) = (k / cols, k % cols);
            [
                n0 + (r as f64 + 0.5) * size_m,
                e0 + (c as f64 + 0.5) * size_m,
            ]
        };
        // Certainly water: no land edge near, and (so wholly on one side of every land
        // ring) off land at its centre.
        let water: Vec<bool> = (0..rows * cols)
            .map(|k| {
                !near_land[k]
                    && match cells[k] {
                        NEAR => !exact_on_land(centre(k)),
                        a => answers[a as usize] != Depth::Land,
                    }
            })
            .collect();
        let clear = clearance(&water, rows, cols);
        Cells {
            n0,
            e0,
            size_m,
            per_m: 1.0 / size_m,
            rows,
            cols,
            rows_f: rows as f64,
            cols_f: cols as f64,
            cells,
            answers,
            clear,
        }
    }

    /// Whether every point within `radius_m` of `p` is certainly off land, from `p`'s
    /// cell alone; `false` means "ask further", not "on land".
    pub fn clear_around(&self, p: Xy, radius_m: f64) -> bool {
        radius_m <= self.sound(p, &mut Sounding::default()).1
    }

    /// What the grid says at `p`: the depth, if the cell knows it without the exact test,
    /// and a distance within which every point is certainly off land (negative when
    /// none is certain). `memo` is the caller's last cell (on this grid: a memo is
    /// for one chart): a lookup in the same cell reuses its answer without reading the
    /// grid, and a lookup elsewhere refills it.
    ///
    /// Inlined into the contacts' loop, the lookup in the grid (every ship, every tick)
    /// saves a call; the rest, rare, is a call of its own ([`Self::sound_outside`]).
    #[inline(always)]
    pub fn sound(&self, p: Xy, memo: &mut Sounding) -> (Option<Depth>, f64) {
        let (i, j) = ((p[0] - self.n0) * self.per_m, (p[1] - self.e0) * self.per_m);
        // The memo's cell (filled only in this grid; a NaN is in no cell).
        if i >= memo.lo[0] && i < memo.hi[0] && j >= memo.lo[1] && j < memo.hi[1] {
            return (memo.depth, memo.clear_m);
        }
        if self.cells.is_empty() {
            return (Some(Depth::Unknown), f64::INFINITY);
        }
        // In the grid (which a NaN is not), truncation is the floor; the bounds are
        // compared as floats, which costs less than a saturating cast, and the grid's
        // sides are small integers, exact as floats. Within them the cast to `i32` (at
        // most `MAX_SIDE + 2`) is exact, and cheaper than one to `usize`, which x86-64
        // has no instruction for.
        if i >= 0.0 && j >= 0.0 && i < self.rows_f && j < self.cols_f {
            let (r, c) = (i as i32, j as i32);
            let k = r as usize * self.cols + c as usize;
            let lo = [f64::from(r), f64::from(c)];
            *memo = Sounding {
                lo,
                hi: [lo[0] + 1.0, lo[1] + 1.0],
                depth: match self.cells[k] {
                    NEAR => None,
                    a => Some(self.answers[a as usize]),
                },
                clear_m: self.clear_m(self.clear[k] as f64),
            };
            return (memo.depth, memo.clear_m);
        }
        self.sound_outside(i, j, memo)
    }

    /// [`Self::sound`] outside the grid, or for a point that is not a number (`i`, `j`
    /// its place in cells from the grid's corner).
    #[cold]
    #[inline(never)]
    fn sound_outside(&self, i: f64, j: f64, memo: &mut Sounding) -> (Option<Depth>, f64) {
        *memo = Sounding::default();
        let (i, j) = (libm::floor(i), libm::floor(j));
        if !(i.is_finite() && j.is_finite()) {
            return (Some(Depth::Unknown), -1.0);
        }
        // Outside the grid (all water), the nearest grid cell c bounds the distance from
        // p's cell v to every cell w of the grid: per coordinate c lies between v and w,
        // so d(v, w) ≥ max(d(v, c), d(c, w)).
        let (ci, cj) = (
            i.clamp(0.0, (self.rows - 1) as f64),
            j.clamp(0.0, (self.cols - 1) as f64),
        );
        let outside = (i - ci).abs().max((j - cj).abs());
        let clear = (self.clear[ci as usize * self.cols + cj as usize] as f64).max(outside);
        (Some(Depth::Unknown), self.clear_m(clear))
    }

    /// The radius about any point of a cell whose clearance is `clear` cells within which
    /// every point is certainly off land. A circle of radius r about a point reaches at
    /// most ⌈r / size⌉ cells beyond the point's own, wherever the point is in it, and a
    /// clearance of k says the cells fewer than k away are water: r ≤ (k − 1) size will
    /// do, taken a billionth of a cell short so that no rounding of the product can
    /// reach the k-th cell.
    fn clear_m(&self, clear: f64) -> f64 {
        if clear < 1.0 {
            return -1.0;
        }
        (clear - 1.0 - 1e-9) * self.size_m
    }

    /// The cell of `p` (an answer's index or [`NEAR`]): `Err(())` outside the grid
    /// (where no polygon reaches).
    fn cell(&self, p: Xy) -> Result<u16, ()> {
        let (i, j) = ((p[0] - self.n0) * self.per_m, (p[1] - self.e0) * self.per_m);
        if i >= 0.0 && j >= 0.0 && (i as usize) < self.rows && (j as usize) < self.cols {
            Ok(self.cells[i as usize * self.cols + j as usize])
        } else {
            Err(())
        }
    }

    /// The depth at `p` if the grid knows it without the exact test.
    pub fn depth(&self, p: Xy) -> Option<Depth> {
        if self.cells.is_empty() {
            return Some(Depth::Unknown);
        }
        match self.cell(p) {
            Err(()) => Some(Depth::Unknown),
            Ok(NEAR) => None,
            Ok(k) => Some(self.answers[k as usize]),
        }
    }

    /// Whether every point within the rectangle `lo..hi` (north, east) is certainly off
    /// land; `false` means "ask the exact test", not "on land".
    pub fn clear_of_land(&self, lo: Xy, hi: Xy) -> bool {
        if self.cells.is_empty() {
            return true;
        }
        let index = |v: f64, o: f64, n: usize| ((v - o) / self.size_m).clamp(-1.0, n as f64);
        let (i0, i1) = (
            index(lo[0], self.n0, self.rows),
            index(hi[0], self.n0, self.rows),
        );
        let (j0, j1) = (
            index(lo[1], self.e0, self.cols),
            index(hi[1], self.e0, self.cols),
        );
        // Wholly outside the grid on one side: no polygon there.
        if i1 < 0.0 || j1 < 0.0 || i0 >= self.rows as f64 || j0 >= self.cols as f64 {
            return true;
        }
        let (i0, j0) = (i0.max(0.0) as usize, j0.max(0.0) as usize);
        let (i1, j1) = (
            (i1 as usize).min(self.rows - 1),
            (j1 as usize).min(self.cols - 1),
        );
        (i0..=i1).all(|i| {
            self.cells[i * self.cols + j0..=i * self.cols + j1]
                .iter()
                .all(|&c| self.is_water(c))
        })
    }

    fn is_water(&self, c: u16) -> bool {
        c != NEAR && matches!(self.answers[c as usize], Depth::Charted(_) | Depth::Unknown)
    }
}

/// For each cell, the Chebyshev distance in cells to the nearest cell that is not
/// certainly water (near a land edge, or on land), capped at `u16::MAX − 1`; cells beyond the
/// grid are water (no polygon reaches them). Two passes of the chamfer transform with the
/// eight neighbours at distance 1, which is exact for the Chebyshev metric.
fn clearance(water: &[bool], rows: usize, cols: usize) -> Vec<u16> {
    let cap = u16::MAX - 1;
    let mut d: Vec<u16> = water.iter().map(|&w| if w { cap } else { 0 }).collect();
    let at = |r: usize, c: usize| r * cols + c;
    for r in 0..rows {
        for c in 0..cols {
            let mut best = d[at(r, c)];
            if r > 0 {
                best = best.min(d[at(r - 1, c)].saturating_add(1));
                if c > 0 {
                    best = best.min(d[at(r - 1, c - 1)].saturating_add(1));
                }
                if c + 1 < cols {
                    best = best.min(d[at(r - 1, c + 1)].saturating_add(1));
                }
            }
            if c > 0 {
                best = best.min(d[at(r, c - 1)].saturating_add(1));
            }
            d[at(r, c)] = best.min(cap);
        }
    }
    for r in (0..rows).rev() {
        for c in (0..cols).rev() {
            let mut best = d[at(r, c)];
            if r + 1 < rows {
                best = best.min(d[at(r + 1, c)].saturating_add(1));
                if c > 0 {
                    best = best.min(d[at(r + 1, c - 1)].saturating_add(1));
                }
                if c + 1 < cols {
                    best = best.min(d[at(r + 1, c + 1)].saturating_add(1));
                }
            }
            if c + 1 < cols {
                best = best.min(d[at(r, c + 1)].saturating_add(1));
            }
            d[at(r, c)] = best.min(cap);
        }
    }
    d
}

/// The cells within one cell of a point of some edge, the points along each edge at most
/// half a cell apart: every cell an edge passes through is marked, and its neighbours.
fn marks(edges: &[(Xy, Xy)], n0: f64, e0: f64, size_m: f64, rows: usize, cols: usize) -> Vec<bool> {
    let mut near = vec![false; rows * cols];
    let mut mark = |p: Xy| {
        let i = ((p[0] - n0) / size_m) as isize;
        let j = ((p[1] - e0) / size_m) as isize;
        for di in -1..=1 {
            for dj in -1..=1 {
                let (r, c) = (i + di, j + dj);
                if r >= 0 && c >= 0 && (r as usize) < rows && (c as usize) < cols {
                    near[r as usize * cols + c as usize] = true;
                }
            }
        }
    };
    for (a, b) in edges {
        let (dn, de) = (b[0] - a[0], b[1] - a[1]);
        let len = libm::sqrt(dn * dn + de * de);
        let parts = ((2.0 * len / size_m) as usize + 1).min(1 << 20);
        for s in 0..=parts {
            let t = s as f64 / parts as f64;
            mark([a[0] + t * dn, a[1] + t * de]);
        }
    }
    near
}
