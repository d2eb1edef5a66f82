//! `inspect --summary`: what an instructor asks in a debrief, from a recording.
//!
//! Per ship: the distance run (the polyline through its recorded positions), the time
//! under the heading autopilot, its rudder activity (accepted orders that set the rudder,
//! and the mean absolute rudder angle over its states), and its closest point of approach
//! to every other ship that came within a range (default 5 nm), with when. Then every
//! session action with its author. Everything comes from the recorded states, orders and
//! actions; nothing is re-simulated.
//!
//! The CPA is taken over the ticks both ships were recorded at (the recorded positions,
//! not an interpolation between ticks): one tick's motion is metres, well below what a
//! debrief discusses. The file is streamed once; per tick the positions are sorted by x
//! so that only ships less than the range apart in x are paired.

use std::collections::{BTreeMap, HashMap};
use std::fmt::Write as _;
use std::path::Path;

use client_proto::{HelmRecord, SessionEvent, ShipState};
use serde::Serialize;

use super::stream::{self, Decoded};

/// One nautical mile, metres.
pub const NAUTICAL_MILE_M: f64 = 1852.0;
/// The CPA range of `inspect --summary` unless told otherwise, nautical miles.
pub const DEFAULT_CPA_RANGE_NM: f64 = 5.0;

/// The closest approach of one ship to another.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Approach {
    pub other: String,
    pub distance_m: f64,
    pub distance_nm: f64,
    pub tick: u64,
    pub sim_time_s: f64,
}

/// One ship's debrief figures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ShipSummary {
    pub id: String,
    pub model: String,
    pub states: usize,
    pub first_tick: u64,
    pub last_tick: u64,
    pub distance_m: f64,
    pub distance_nm: f64,
    /// Sim time between consecutive states with the autopilot engaged at the first.
    pub autopilot_s: f64,
    /// Accepted orders that set the rudder.
    pub rudder_orders: usize,
    pub mean_abs_rudder_deg: f64,
    /// Every other ship that came within the range, closest first.
    pub cpa: Vec<Approach>,
}

/// A session action, as the debrief lists it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Action {
    pub tick: u64,
    pub sim_time_s: f64,
    pub author: String,
    pub kind: String,
    pub detail: serde_json::Value,
}

/// The debrief of one recording.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Debrief {
    pub cpa_range_nm: f64,
    pub ships: Vec<ShipSummary>,
    pub actions: Vec<Action>,
}

/// The debrief of the recording at `path` (one streamed pass), with CPAs reported
/// within `cpa_range_nm`.
pub fn debrief(path: &Path, cpa_range_nm: f64) -> anyhow::Result<Debrief> {
    let mut scan = stream::open(path, "inspect --summary")?;
    let mut builder = Builder::new(cpa_range_nm);
    while let Some(decoded) = scan.next_decoded(|_| {}) {
        match decoded {
            Decoded::States(states) => states.iter().for_each(|s| builder.state(s)),
            Decoded::Helm(h) => builder.helm(&h),
            Decoded::SessionEvent(e) => builder.action(&e),
            _ => {}
        }
    }
    Ok(builder.finish())
}

/// One ship's running figures.
struct Track {
    model: String,
    states: usize,
    first_tick: u64,
    /// The last state taken: tick, position, sim time, autopilot engaged.
    last: (u64, f64, f64, f64, bool),
    distance_m: f64,
    autopilot_s: f64,
    abs_rudder_sum: f64,
}

/// The debrief built as a recording streams by, in file (tick) order: per ship a few
/// running sums, per tick the positions not yet paired, per pair of ships that came
/// within the range its closest approach so far.
pub struct Builder {
    range_m: f64,
    cpa_range_nm: f64,
    index: HashMap<String, usize>,
    ids: Vec<String>,
    tracks: Vec<Track>,
    /// Positions by tick not yet paired: (ship, x, y, sim time).
    pending: BTreeMap<u64, Vec<(usize, f64, f64, f64)>>,
    newest: u64,
    /// The closest approach of each pair (lower index first) that came within range.
    closest: HashMap<(usize, usize), (f64, u64, f64)>,
    rudder_orders: HashMap<String, usize>,
    actions: Vec<Action>,
}

impl Builder {
    pub fn new(cpa_range_nm: f64) -> Self {
        Builder {
            range_m: cpa_range_nm * NAUTICAL_MILE_M,
            cpa_range_nm,
            index: HashMap::new(),
            ids: Vec::new(),
            tracks: Vec::new(),
            pending: BTreeMap::new(),
            newest: 0,
            closest: HashMap::new(),
            rudder_orders: HashMap::new(),
            actions: Vec::new(),
        }
    }

    /// A recorded state. A second state of a ship at a tick it was already recorded at
    /// (the per-ship and fleet channels may both hold it), or an older one, is skipped.
    pub fn state(&mut self, s: &ShipState) {
        let i = match self.index.get(&s.id) {
            Some(&i) => {
                let t = &mut self.tracks[i];
                let (tick, x, y, time, engaged) = t.last;
                if s.tick <= tick {
                    return;
                }
                t.distance_m += libm::hypot(s.x_m - x, s.y_m - y);
                if engaged {
                    t.autopilot_s += s.sim_time_s - time;
                }
                i
            }
            None => {
                let i = self.tracks.len();
                self.index.insert(s.id.clone(), i);
                self.ids.push(s.id.clone());
                self.tracks.push(Track {
                    model: s.model.clone(),
                    states: 0,
                    first_tick: s.tick,
                    last: (0, 0.0, 0.0, 0.0, false),
                    // From +0.0: an empty f64 sum is -0.0, printed "-0.0 s".
                    distance_m: 0.0,
                    autopilot_s: 0.0,
                    abs_rudder_sum: 0.0,
                });
                i
            }
        };
        let t = &mut self.tracks[i];
        t.states += 1;
        t.abs_rudder_sum += s.rudder_deg.abs();
        t.last = (s.tick, s.x_m, s.y_m, s.sim_time_s, s.autopilot.engaged);
        self.pending
            .entry(s.tick)
            .or_default()
            .push((i, s.x_m, s.y_m, s.sim_time_s));
        self.newest = self.newest.max(s.tick);
        // A tick is complete once one two ticks later has been read.
        while let Some(entry) = self.pending.first_entry() {
            if *entry.key() + 1 >= self.newest {
                break;
            }
            let (tick, positions) = entry.remove_entry();
            self.pair(tick, positions);
        }
    }

    /// The approaches within range at one tick: the positions sorted by x (north), so
    /// that only pairs less than the range apart in x are measured.
    fn pair(&mut self, tick: u64, mut positions: Vec<(usize, f64, f64, f64)>) {
        positions.sort_by(|a, b| a.1.total_cmp(&b.1));
        for (k, &(i, xi, yi, time)) in positions.iter().enumerate() {
            for &(j, xj, yj, _) in &positions[k + 1..] {
                if xj - xi > self.range_m {
                    break;
                }
                if i == j {
                    continue;
                }
                let d = libm::hypot(xi - xj, yi - yj);
                if d > self.range_m {
                    continue;
                }
                let best =
                    self.closest
                        .entry((i.min(j), i.max(j)))
                        .or_insert((f64::INFINITY, tick, time));
                // Ticks come in order: the first tick of the closest distance stays.
                if d < best.0 || (d == best.0 && tick < best.1) {
                    *best = (d, tick, time);
                }
            }
        }
    }

    /// A recorded order.
    pub fn helm(&mut self, h: &HelmRecord) {
        if h.accepted && h.order.rudder_deg.is_some() {
            *self.rudder_orders.entry(h.id.clone()).or_default() += 1;
        }
    }

    /// A recorded session action.
    pub fn action(&mut self, e: &SessionEvent) {
        self.actions.push(Action {
            tick: e.tick,
            sim_time_s: e.sim_time_s,
            author: e.author.clone(),
            kind: e.kind.as_str().to_owned(),
            detail: e.detail.clone(),
        });
    }

    /// The debrief, ships in id order.
    pub fn finish(mut self) -> Debrief {
        for (tick, positions) in std::mem::take(&mut self.pending) {
            self.pair(tick, positions);
        }
        let mut approaches: Vec<Vec<(usize, f64, u64, f64)>> = vec![Vec::new(); self.ids.len()];
        for (&(i, j), &(d, tick, time)) in &self.closest {
            approaches[i].push((j, d, tick, time));
            approaches[j].push((i, d, tick, time));
        }
        let mut order: Vec<usize> = (0..self.ids.len()).collect();
        order.sort_by(|&a, &b| self.ids[a].cmp(&self.ids[b]));
        let ships = order
            .iter()
            .map(|&i| {
                let t = &self.tracks[i];
                let mut mine = std::mem::take(&mut approaches[i]);
                // Others in id order, then closest first (a stable sort keeps ties so).
                mine.sort_by(|a, b| self.ids[a.0].cmp(&self.ids[b.0]));
                mine.sort_by(|a, b| a.1.total_cmp(&b.1));
                ShipSummary {
                    id: self.ids[i].clone(),
                    model: t.model.clone(),
                    states: t.states,
                    first_tick: t.first_tick,
                    last_tick: t.last.0,
                    distance_m: t.distance_m,
                    distance_nm: t.distance_m / NAUTICAL_MILE_M,
                    autopilot_s: t.autopilot_s,
                    rudder_orders: self.rudder_orders.get(&self.ids[i]).copied().unwrap_or(0),
                    mean_abs_rudder_deg: t.abs_rudder_sum / t.states as f64,
                    cpa: mine
                        .into_iter()
                        .map(|(j, d, tick, time)| Approach {
                            other: self.ids[j].clone(),
                            distance_m: d,
                            distance_nm: d / NAUTICAL_MILE_M,
                            tick,
                            sim_time_s: time,
                        })
                        .collect(),
                }
            })
            .collect();
        Debrief {
            cpa_range_nm: self.cpa_range_nm,
            ships,
            actions: self.actions,
        }
    }
}

impl Debrief {
    /// The debrief as text, one block per ship, then the actions.
    pub fn text(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "ships: {}", self.ships.len());
        for s in &self.ships {
            let _ = writeln!(
                out,
                "{} ({}): {:.3} nm run, {:.1} s under autopilot, {} rudder orders, mean |rudder| \
                 {:.2} deg (ticks {} to {})",
                s.id,
                s.model,
                s.distance_nm,
                s.autopilot_s,
                s.rudder_orders,
                s.mean_abs_rudder_deg,
                s.first_tick,
                s.last_tick
            );
            if s.cpa.is_empty() {
                let _ = writeln!(out, "  CPA: no ship within {} nm", self.cpa_range_nm);
            }
            for a in &s.cpa {
                let _ = writeln!(
                    out,
                    "  CPA {}: {:.0} m ({:.3} nm) at tick {}, {:.1} s",
                    a.other, a.distance_m, a.distance_nm, a.tick, a.sim_time_s
                );
            }
        }
        let _ = writeln!(out, "actions: {}", self.actions.len());
        for a in &self.actions {
            let _ = writeln!(
                out,
                "  tick {} ({:.1} s) {} by {}: {}",
                a.tick, a.sim_time_s, a.kind, a.author, a.detail
            );
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::replay::Recorded;
    use client_proto::{HelmOrder, OrderSource};

    /// The debrief of an in-memory recording, its states fed in tick order.
    fn debrief_of(rec: &Recorded, cpa_range_nm: f64) -> Debrief {
        let mut b = Builder::new(cpa_range_nm);
        let mut states: Vec<&ShipState> = rec.states.iter().collect();
        states.sort_by_key(|s| s.tick);
        states.into_iter().for_each(|s| b.state(s));
        rec.helm.iter().for_each(|h| b.helm(h));
        rec.session_events.iter().for_each(|e| b.action(e));
        b.finish()
    }

    fn state(id: &str, tick: u64, x: f64, y: f64, rudder: f64, autopilot: bool) -> ShipState {
        let mut s = ShipState::at_rest(id, "m");
        s.tick = tick;
        s.sim_time_s = tick as f64 * 0.5;
        s.x_m = x;
        s.y_m = y;
        s.rudder_deg = rudder;
        s.autopilot.engaged = autopilot;
        s
    }

    /// Two ships on known tracks: `a` runs 3-4-5 legs, `b` passes it at 100 m; `c` stays
    /// 20 km away.
    fn recording() -> Recorded {
        let states = vec![
            state("a", 0, 0.0, 0.0, 10.0, false),
            state("a", 1, 300.0, 400.0, -10.0, true),
            state("a", 2, 600.0, 800.0, 20.0, true),
            state("a", 3, 900.0, 1200.0, 0.0, false),
            state("b", 1, 300.0, 1000.0, 0.0, false),
            state("b", 2, 700.0, 800.0, 0.0, false),
            state("b", 3, 2000.0, 0.0, 0.0, false),
            state("c", 0, 20_000.0, 0.0, 0.0, false),
            state("c", 2, 20_000.0, 0.0, 0.0, false),
        ];
        let order = |id: &str, rudder: Option<f64>, accepted: bool| HelmRecord {
            id: id.into(),
            source: OrderSource::Http,
            order: HelmOrder {
                rudder_deg: rudder,
                rps: Some(5.0),
            },
            telegraph: None,
            accepted,
            error: None,
            received_tick: 0,
            applied_tick: accepted.then_some(1),
            sim_time_s: 0.0,
            wall_time_unix_ms: 0,
        };
        Recorded {
            states,
            helm: vec![
                order("a", Some(10.0), true),
                order("a", Some(99.0), false),
                order("a", None, true),
                order("a", Some(-10.0), true),
            ],
            session_events: vec![SessionEvent {
                tick: 2,
                sim_time_s: 1.0,
                wall_time_unix_ms: 0,
                author: "instructor-1".into(),
                kind: client_proto::SessionEventKind::Environment,
                detail: serde_json::json!({}),
            }],
            ..Recorded::default()
        }
    }

    #[test]
    fn figures_of_a_known_recording() {
        let d = debrief_of(&recording(), DEFAULT_CPA_RANGE_NM);
        let a = &d.ships[0];
        assert_eq!(a.id, "a");
        assert_eq!(a.distance_m, 1500.0);
        assert_eq!(a.distance_nm, 1500.0 / 1852.0);
        // Engaged at ticks 1 and 2: the two half-second steps after them.
        assert_eq!(a.autopilot_s, 1.0);
        // Rejected and rudder-less orders do not count.
        assert_eq!(a.rudder_orders, 2);
        assert_eq!(a.mean_abs_rudder_deg, 10.0);
        // b is 100 m from a at tick 2 (and 600 m at tick 1); c is beyond 5 nm.
        assert_eq!(a.cpa.len(), 1);
        assert_eq!(
            (a.cpa[0].other.as_str(), a.cpa[0].distance_m, a.cpa[0].tick),
            ("b", 100.0, 2)
        );
        assert_eq!(a.cpa[0].sim_time_s, 1.0);
        let b = &d.ships[1];
        assert_eq!((b.cpa[0].other.as_str(), b.cpa[0].distance_m), ("a", 100.0));
        assert!(d.ships[2].cpa.is_empty());
        // b never engaged its autopilot: zero, not minus zero.
        assert!(b.autopilot_s == 0.0 && b.autopilot_s.is_sign_positive());
        // A wider range reaches c (20 km ~ 10.8 nm).
        let wide = debrief_of(&recording(), 11.0);
        assert_eq!(wide.ships[2].cpa.len(), 2);
        assert_eq!(d.actions.len(), 1);
        assert_eq!(d.actions[0].author, "instructor-1");
        let text = d.text();
        assert!(text.contains("a (m): 0.810 nm run, 1.0 s under autopilot, 2 rudder orders"));
        assert!(
            text.contains("CPA b: 100 m (0.054 nm) at tick 2, 1.0 s"),
            "{text}"
        );
        assert!(
            text.contains("tick 2 (1.0 s) environment by instructor-1"),
            "{text}"
        );
        assert!(text.contains("c (m)") && text.contains("CPA: no ship within 5 nm"));
    }
}
