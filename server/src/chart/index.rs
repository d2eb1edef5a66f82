//! The chart's spatial index: land and depth at a point, land under a hull outline.
//!
//! Each layer (land, depth areas) cuts the plane into horizontal bands (by metres
//! north) and keeps, per band, the polygon edges that reach into it, grouped by polygon.
//! A point is inside a polygon when a ray from it eastwards crosses the polygon's edges
//! an odd number of times (the even-odd rule, so holes work); every edge that can cross
//! the ray is in the point's band, so a lookup reads one band's edges instead of the
//! whole coast. Only `+ − × ÷` and comparisons: the same answer on every build. In front
//! of it a coarse grid ([`Cells`]) answers for the cells no edge comes near, which is
//! most of the sea, with the exact answer found once at load.

use super::cells::{Cells, Sounding};
use super::local::{LocalChart, LocalPolygon, Xy};

/// The depth at a point, as the chart has it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Depth {
    /// On land.
    Land,
    /// Inside a depth area: the shallowest area's depth (metres, tide included).
    Charted(f64),
    /// Not charted: open water of unknown depth (no grounding on depth).
    Unknown,
}

#[derive(Debug, Clone, Copy)]
struct Edge {
    poly: u32,
    a: Xy,
    b: Xy,
}

/// One layer: bands of edges.
#[derive(Debug, Default)]
struct Layer {
    n0: f64,
    band_m: f64,
    bands: Vec<Vec<Edge>>,
    depths: Vec<Option<f64>>,
}

impl Layer {
    fn build(polys: &[LocalPolygon]) -> Layer {
        let edges: Vec<Edge> = polys
            .iter()
            .enumerate()
            .flat_map(|(p, poly)| {
                poly.rings.iter().flat_map(move |r| {
                    r.windows(2).map(move |w| Edge {
                        poly: p as u32,
                        a: w[0],
                        b: w[1],
                    })
                })
            })
            .collect();
        let depths = polys.iter().map(|p| p.depth_m).collect();
        if edges.is_empty() {
            return Layer {
                depths,
                ..Layer::default()
            };
        }
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for e in &edges {
            lo = lo.min(e.a[0]).min(e.b[0]);
            hi = hi.max(e.a[0]).max(e.b[0]);
        }
        let count = (edges.len() / 4).clamp(1, 4096);
        let band_m = ((hi - lo) / count as f64).max(1.0);
        let mut bands = vec![Vec::new(); count];
        let band = |n: f64| (((n - lo) / band_m) as usize).min(count - 1);
        for e in &edges {
            let (a, b) = (band(e.a[0].min(e.b[0])), band(e.a[0].max(e.b[0])));
            for list in &mut bands[a..=b] {
                list.push(*e);
            }
        }
        Layer {
            n0: lo,
            band_m,
            bands,
            depths,
        }
    }

    /// Calls `inside(poly)` for every polygon containing `p`.
    fn containing(&self, p: Xy, mut inside: impl FnMut(usize)) {
        if self.bands.is_empty() {
            return;
        }
        let rel = (p[0] - self.n0) / self.band_m;
        if !(rel >= 0.0 && rel <= self.bands.len() as f64) {
            return;
        }
        let band = &self.bands[(rel as usize).min(self.bands.len() - 1)];
        let mut current = u32::MAX;
        let mut odd = false;
        for e in band {
            if e.poly != current {
                if odd {
                    inside(current as usize);
                }
                current = e.poly;
                odd = false;
            }
            if crosses(e, p) {
                odd = !odd;
            }
        }
        if odd {
            inside(current as usize);
        }
    }
}

/// Whether the ray from `p` towards +east crosses edge `e` (half-open in north, so a
/// vertex on the ray counts once).
fn crosses(e: &Edge, p: Xy) -> bool {
    let (a, b) = (e.a, e.b);
    if (a[0] > p[0]) == (b[0] > p[0]) {
        return false;
    }
    let east = a[1] + (p[0] - a[0]) * (b[1] - a[1]) / (b[0] - a[0]);
    p[1] < east
}

/// Land and depth lookups over a chart in the session plane.
#[derive(Debug, Default)]
pub struct ChartIndex {
    land: Layer,
    depth: Layer,
    /// The answers of the cells no edge comes near ([`Cells`]).
    cells: Cells,
    /// The banks' segments (for the bank effect).
    banks: Vec<(Xy, Xy)>,
}

impl ChartIndex {
    pub fn build(chart: &LocalChart) -> ChartIndex {
        let mut index = ChartIndex {
            land: Layer::build(&chart.land),
            depth: Layer::build(&chart.depth_areas),
            cells: Cells::default(),
            banks: chart
                .banks
                .iter()
                .flat_map(|l| l.windows(2).map(|w| (w[0], w[1])))
                .collect(),
        };
        let edges_of = |polygons: &[LocalPolygon]| -> Vec<(Xy, Xy)> {
            polygons
                .iter()
                .flat_map(|p| p.rings.iter())
                .flat_map(|r| r.windows(2).map(|w| (w[0], w[1])))
                .collect()
        };
        let land = edges_of(&chart.land);
        let depth = edges_of(&chart.depth_areas);
        index.cells = Cells::build(
            &land,
            &depth,
            |p| index.exact_depth_at(p),
            |p| index.exact_on_land(p),
        );
        index
    }

    /// Every segment of the chart's banks.
    pub fn bank_segments(&self) -> &[(Xy, Xy)] {
        &self.banks
    }

    /// Whether `p` (metres north, east) is on land.
    pub fn on_land(&self, p: Xy) -> bool {
        match self.cells.depth(p) {
            Some(d) => d == Depth::Land,
            None => self.exact_on_land(p),
        }
    }

    /// The charted depth at `p`.
    pub fn depth_at(&self, p: Xy) -> Depth {
        self.cells
            .depth(p)
            .unwrap_or_else(|| self.exact_depth_at(p))
    }

    /// Whether no land lies within `radius_m` of `p`, answered by the grid alone in a
    /// lookup; `false` means "look closer" (a hull outline that fits in the circle then
    /// needs [`Self::outline_on_land`]), not "land is near".
    pub fn clear_around(&self, p: Xy, radius_m: f64) -> bool {
        self.cells.clear_around(p, radius_m)
    }

    /// The charted depth at `p` and a distance within which every point is certainly
    /// off land (negative when the grid is not sure of any), with `memo` the caller's
    /// last lookup: what the contacts ask of every ship at every tick. The depth is
    /// [`Self::depth_at`]'s, and a hull that fits in the circle is off land, as
    /// [`Self::clear_around`] would say.
    #[inline(always)]
    pub fn sound(&self, p: Xy, memo: &mut Sounding) -> (Depth, f64) {
        let (depth, clear_m) = self.cells.sound(p, memo);
        (depth.unwrap_or_else(|| self.exact_depth_at(p)), clear_m)
    }

    /// [`Self::on_land`] by the ray test alone.
    fn exact_on_land(&self, p: Xy) -> bool {
        let mut land = false;
        self.land.containing(p, |_| land = true);
        land
    }

    /// [`Self::depth_at`] by the ray test alone.
    fn exact_depth_at(&self, p: Xy) -> Depth {
        if self.exact_on_land(p) {
            return Depth::Land;
        }
        let mut least: Option<f64> = None;
        self.depth.containing(p, |i| {
            if let Some(d) = self.depth.depths[i] {
                least = Some(least.map_or(d, |l: f64| l.min(d)));
            }
        });
        least.map_or(Depth::Unknown, Depth::Charted)
    }

    /// The first point of `outline` (closed or not) found on land, the outline walked at
    /// most `step_m` apart.
    pub fn outline_on_land(&self, outline: &[Xy], step_m: f64) -> Option<Xy> {
        // Most hulls are far from any coast: the grid says so without the walk.
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in outline {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        if self.cells.clear_of_land(lo, hi) {
            return None;
        }
        walk(outline, step_m, |p| self.on_land(p))
    }
}

/// The first point of `outline` for which `on_land` holds, the outline walked at most
/// `step_m` apart (at most 64 points an edge).
fn walk(outline: &[Xy], step_m: f64, on_land: impl Fn(Xy) -> bool) -> Option<Xy> {
    let n = outline.len();
    for k in 0..n {
        let (a, b) = (outline[k], outline[(k + 1) % n]);
        let (dn, de) = (b[0] - a[0], b[1] - a[1]);
        let len = libm::sqrt(dn * dn + de * de);
        let parts = ((len / step_m) as usize).clamp(1, 64);
        for s in 0..parts {
            let t = s as f64 / parts as f64;
            let p = [a[0] + t * dn, a[1] + t * de];
            if on_land(p) {
                return Some(p);
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(n0: f64, e0: f64, size: f64, depth: Option<f64>) -> LocalPolygon {
        LocalPolygon {
            rings: vec![vec![
                [n0, e0],
                [n0, e0 + size],
                [n0 + size, e0 + size],
                [n0 + size, e0],
                [n0, e0],
            ]],
            depth_m: depth,
        }
    }

    #[test]
    fn land_depth_and_holes() {
        let mut island = square(0.0, 0.0, 100.0, None);
        // A lagoon: a hole in the island.
        island.rings.push(vec![
            [40.0, 40.0],
            [40.0, 60.0],
            [60.0, 60.0],
            [60.0, 40.0],
            [40.0, 40.0],
        ]);
        let chart = LocalChart {
            land: vec![island],
            depth_areas: vec![
                square(-500.0, -500.0, 1000.0, Some(20.0)),
                square(-300.0, -300.0, 100.0, Some(5.0)),
            ],
            banks: vec![],
        };
        let index = ChartIndex::build(&chart);
        assert_eq!(index.depth_at([10.0, 10.0]), Depth::Land);
        assert_eq!(index.depth_at([50.0, 50.0]), Depth::Charted(20.0));
        assert_eq!(index.depth_at([-250.0, -250.0]), Depth::Charted(5.0));
        assert_eq!(index.depth_at([200.0, 200.0]), Depth::Charted(20.0));
        assert_eq!(index.depth_at([900.0, 0.0]), Depth::Unknown);
        assert_eq!(index.depth_at([0.0, 900.0]), Depth::Unknown);
        // A hull across the island's edge reaches land; one clear of it does not.
        let hull = [[110.0, 20.0], [110.0, 30.0], [90.0, 30.0], [90.0, 20.0]];
        assert!(index.outline_on_land(&hull, 5.0).is_some());
        let clear = [[130.0, 20.0], [130.0, 30.0], [110.0, 30.0], [110.0, 20.0]];
        assert_eq!(index.outline_on_land(&clear, 5.0), None);
    }

    #[test]
    fn agrees_with_a_plain_scan_on_a_jagged_coast() {
        // A star-shaped island of 400 vertices, checked point by point against the
        // crossing test over all of its edges.
        let mut ring = Vec::new();
        for k in 0..400 {
            let a = k as f64 * std::f64::consts::TAU / 400.0;
            let r = if k % 2 == 0 {
                1000.0
            } else {
                700.0 + (k % 7) as f64 * 30.0
            };
            ring.push([r * libm::cos(a), r * libm::sin(a)]);
        }
        ring.push(ring[0]);
        let poly = LocalPolygon {
            rings: vec![ring.clone()],
            depth_m: None,
        };
        let index = ChartIndex::build(&LocalChart {
            land: vec![poly],
            depth_areas: vec![],
            banks: vec![],
        });
        let mut inside = 0;
        for i in -30..=30 {
            for j in -30..=30 {
                let p = [i as f64 * 37.1, j as f64 * 36.7];
                let plain = ring
                    .windows(2)
                    .filter(|w| {
                        crosses(
                            &Edge {
                                poly: 0,
                                a: w[0],
                                b: w[1],
                            },
                            p,
                        )
                    })
                    .count()
                    % 2
                    == 1;
                assert_eq!(index.on_land(p), plain, "{p:?}");
                inside += plain as usize;
            }
        }
        assert!(inside > 1000, "{inside}");
    }

    #[test]
    fn a_ship_s_sounding_memo_gives_the_grid_s_answers() {
        // A ship's path across an island, a shallow patch's edge and out of the grid, a
        // few metres a lookup (several lookups a cell, so the memo is reused): each
        // lookup gives the depth the index gives without a memo, and a land clearance
        // that the grid's own test agrees with and that holds no land.
        let chart = LocalChart {
            land: vec![square(0.0, 0.0, 400.0, None)],
            depth_areas: vec![
                square(-3_000.0, -3_000.0, 6_000.0, Some(25.0)),
                square(1_000.0, -500.0, 300.0, Some(8.0)),
            ],
            banks: vec![],
        };
        let index = ChartIndex::build(&chart);
        let mut memo = Sounding::default();
        let (mut reused, mut clear, mut charted) = (0, 0, 0);
        let (mut land, mut shallow) = (0, 0);
        for k in 0..8_000 {
            // East along 200 m north across the island, then south at 1 150 m east
            // across the shallow patch and out of the grid.
            let t = (k % 4_000) as f64 * 1.3;
            let p = if k < 4_000 {
                [-4_000.0 + t, 200.0]
            } else {
                [1_150.0, 1_000.0 - t]
            };
            let before = memo;
            let (depth, clear_m) = index.sound(p, &mut memo);
            reused += (before == memo && before != Sounding::default()) as usize;
            assert_eq!(depth, index.depth_at(p), "{p:?}");
            assert_eq!(index.sound(p, &mut Sounding::default()), (depth, clear_m));
            if clear_m >= 0.0 {
                clear += 1;
                assert!(index.clear_around(p, clear_m), "{p:?} {clear_m}");
                for a in 0..16 {
                    let (s, c) = libm::sincos(a as f64 * std::f64::consts::FRAC_PI_8);
                    let rim = [p[0] + clear_m * c, p[1] + clear_m * s];
                    assert!(!index.exact_on_land(rim), "{p:?} {rim:?}");
                }
            }
            charted += matches!(depth, Depth::Charted(_)) as usize;
            land += (depth == Depth::Land) as usize;
            shallow += (depth == Depth::Charted(8.0)) as usize;
        }
        // About 6 400 lookups fall in the grid (25 m cells), most of them in the cell of
        // the last; most of the path is clear of land and charted, and it crosses the
        // island (land) and the shallow patch.
        assert!(reused > 5_000, "{reused}");
        assert!(clear > 5_000, "{clear}");
        assert!(charted > 5_000, "{charted}");
        assert!(land > 200 && shallow > 200, "{land} {shallow}");
    }

    #[test]
    fn the_grid_never_changes_an_answer() {
        // A jagged island inside a depth area with a shallow patch: every point of a
        // fine lattice (cells near edges and far from them, inside and outside the grid)
        // and every hull outline get the exact test's answer.
        let mut ring = Vec::new();
        for k in 0..120 {
            let a = k as f64 * std::f64::consts::TAU / 120.0;
            let r = if k % 2 == 0 { 1500.0 } else { 900.0 };
            ring.push([r * libm::cos(a), r * libm::sin(a)]);
        }
        ring.push(ring[0]);
        let chart = LocalChart {
            land: vec![LocalPolygon {
                rings: vec![ring],
                depth_m: None,
            }],
            depth_areas: vec![
                square(-20_000.0, -20_000.0, 40_000.0, Some(30.0)),
                square(5_000.0, 5_000.0, 3_000.0, Some(12.0)),
            ],
            banks: vec![],
        };
        let index = ChartIndex::build(&chart);
        let (mut known, mut clear, mut unsure) = (0, 0, 0);
        for i in -130..=130 {
            for j in -130..=130 {
                let p = [i as f64 * 173.3 + 0.37, j as f64 * 171.1 - 0.21];
                assert_eq!(index.depth_at(p), index.exact_depth_at(p), "{p:?}");
                assert_eq!(index.on_land(p), index.exact_on_land(p), "{p:?}");
                known += index.cells.depth(p).is_some() as usize;
                let hull = [
                    [p[0] - 160.0, p[1] - 29.0],
                    [p[0] - 160.0, p[1] + 29.0],
                    [p[0] + 160.0, p[1] + 29.0],
                    [p[0] + 160.0, p[1] - 29.0],
                ];
                let walked = walk(&hull, 29.0, |q| index.exact_on_land(q));
                assert_eq!(index.outline_on_land(&hull, 29.0), walked, "{p:?}");
                // A circle the grid calls clear holds no land: hulls inside it at any
                // heading walk clear, and the circle's own rim is off land.
                if index.clear_around(p, 162.6) {
                    clear += 1;
                    for k in 0..8 {
                        let a = k as f64 * 0.39;
                        let (s, c) = (libm::sin(a), libm::cos(a));
                        let f = [c * 160.0, s * 160.0];
                        let w = [-s * 29.0, c * 29.0];
                        let hull = [
                            [p[0] + f[0] + w[0], p[1] + f[1] + w[1]],
                            [p[0] + f[0] - w[0], p[1] + f[1] - w[1]],
                            [p[0] - f[0] - w[0], p[1] - f[1] - w[1]],
                            [p[0] - f[0] + w[0], p[1] - f[1] + w[1]],
                        ];
                        assert_eq!(walk(&hull, 29.0, |q| index.exact_on_land(q)), None);
                        let rim = [p[0] + 162.6 * c, p[1] + 162.6 * s];
                        assert!(!index.exact_on_land(rim), "{p:?} {rim:?}");
                    }
                } else if walked.is_none() {
                    unsure += 1;
                }
            }
        }
        // Most of the sea is answered by the grid alone, and most hulls are cleared by a
        // lookup (those the grid is unsure of, though clear, lie near the island).
        assert!(known > 261 * 261 * 8 / 10, "{known}");
        assert!(clear > 261 * 261 * 8 / 10, "{clear}");
        assert!(unsure < 261 * 261 / 10, "{unsure}");
    }
}
