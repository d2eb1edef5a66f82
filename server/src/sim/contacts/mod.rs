//! Contacts: groundings, collisions and CPA/TCPA (issue 21).
//!
//! The tick loop's session calls [`Contacts::after_step`] once per tick, after the
//! fleet has been stepped, with everything it needs passed in ([`Ships`]); no transport
//! touches it. It
//! - holds ships aground: a ship that grounded keeps its position and heading with no
//!   speed through the water, its engine and rudder still answering orders, until the
//!   instructor re-places it ([`Contacts::refloat`]);
//! - finds new groundings (`grounding`): under-keel clearance depth − draught − squat
//!   below zero, or the hull outline on land;
//! - finds new collisions (`collision`): two hull outlines overlapping, found through a
//!   grid broad phase;
//! - once a second of sim time, computes each ship's CPA/TCPA to its nearest
//!   `cpa_max_targets` others within range (`cpa`), spread over ticks for a large fleet.
//!
//! Everything here is `+ − × ÷`, comparisons, `libm` and sorted iteration, so a
//! recording re-simulates to the same bits (`replay --verify`).

mod collision;
mod cpa;
mod grounding;

use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;

use client_proto::{ShipEvent, ShipEventKind};
use serde::{Deserialize, Serialize};

use crate::chart::{Chart, Depth, Sounding};
use crate::physics::{ShipModel, ShipState};

pub use cpa::{Cpa, CpaEntry, CpaTable, TableView};
pub use grounding::{barrass_squat_m, block_coefficient, squat_m};

/// What the session does to two ships that collide.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CollisionResponse {
    /// Both ships lose their way (speed through the water and rate of turn set to
    /// zero at the tick of contact), orders unchanged.
    Stop,
    /// Nothing changes but the events: the instructor decides (the default, so that a
    /// session without a chart moves exactly as before).
    #[default]
    Continue,
}

/// The contact settings of a session (`[session.contacts]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContactSettings {
    pub collision: CollisionResponse,
    /// Pairs closer than this get a CPA/TCPA each second (default 5 nm); 0 turns it off.
    pub cpa_range_m: f64,
    /// Each ship's table keeps its nearest this many others (default 40, the tracking
    /// capacity IMO MSC.192(79) §5.25.2 asks of the largest ships' radars).
    pub cpa_max_targets: u32,
    /// On a chart with banks, the bank effect acts on the ships (default on).
    pub bank_effect: bool,
    /// On a chart, ships close by act on each other (passing, overtaking, meeting;
    /// default on).
    pub ship_interaction: bool,
}

impl Default for ContactSettings {
    fn default() -> Self {
        ContactSettings {
            collision: CollisionResponse::Continue,
            cpa_range_m: 5.0 * 1852.0,
            cpa_max_targets: 40,
            bank_effect: true,
            ship_interaction: true,
        }
    }
}

impl ContactSettings {
    pub fn is_default(&self) -> bool {
        *self == ContactSettings::default()
    }

    pub fn validate(&self) -> Result<(), String> {
        if !(self.cpa_range_m.is_finite() && (0.0..=100_000.0).contains(&self.cpa_range_m)) {
            return Err(format!(
                "cpa_range_m: {} must be in [0, 100000] m",
                self.cpa_range_m
            ));
        }
        if !(1..=10_000).contains(&self.cpa_max_targets) {
            return Err(format!(
                "cpa_max_targets: {} must be in [1, 10000]",
                self.cpa_max_targets
            ));
        }
        Ok(())
    }
}

/// The ships as the contacts see them, by fleet index.
pub struct Ships<'a> {
    pub ids: &'a [&'a str],
    pub models: &'a [std::sync::Arc<ShipModel>],
    pub states: &'a mut [ShipState],
    /// Ships that take no part (fresh this tick, frozen).
    pub skip: &'a [bool],
}

/// Where a grounded ship is held.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Held {
    x_m: f64,
    y_m: f64,
    psi_rad: f64,
}

/// The contacts' memory from tick to tick.
#[derive(Debug, Default)]
pub struct Contacts {
    settings: ContactSettings,
    aground: BTreeMap<String, Held>,
    /// Pairs (ids, in order) overlapping at the last check: a collision is reported
    /// when a pair starts to overlap, not every tick it stays so.
    touching: BTreeSet<(String, String)>,
    /// The last whole second of sim time a CPA table was started for.
    cpa_second: Option<i64>,
    /// The table being built, if its ships span more than this tick.
    cpa_work: Option<cpa::CpaWork>,
    cpa: std::sync::Arc<Cpa>,
    /// The table before `cpa`: the next table's work writes over it once no frame or
    /// reply holds it any more (the tick loop keeps its last frames a few ticks).
    cpa_spare: Option<std::sync::Arc<Cpa>>,
    /// The chart's depth under each ship at the last check, with the position it was read
    /// at (its bits): the next tick's shallow-water models start from the same positions
    /// unless a ship was placed, so `under_keel` reads it here instead of again.
    depths: Vec<Option<([u64; 2], Depth)>>,
    /// Each fleet index's last cell of the chart's grid (a cache of the grid, whichever
    /// ship is at the index; emptied with a new chart).
    soundings: Vec<Sounding>,
    /// The collision broad phase's order and lists, kept for the next tick.
    broad: collision::BroadPhase,
}

impl Contacts {
    pub fn new(settings: ContactSettings) -> Self {
        Contacts {
            settings,
            ..Contacts::default()
        }
    }

    pub fn settings(&self) -> &ContactSettings {
        &self.settings
    }

    /// Whether ship `id` is held aground.
    pub fn is_aground(&self, id: &str) -> bool {
        self.aground.contains_key(id)
    }

    /// Whether any ship is held aground.
    pub fn any_aground(&self) -> bool {
        !self.aground.is_empty()
    }

    /// Releases a ship the instructor re-placed; `true` if it was aground.
    pub fn refloat(&mut self, id: &str) -> bool {
        self.aground.remove(id).is_some()
    }

    /// The depth under ship `i` if it is where the last check read it, `at` (the same
    /// bits), on the chart in force then.
    #[inline]
    pub fn depth_read_at(&self, i: usize, at: [f64; 2]) -> Option<Depth> {
        match self.depths.get(i) {
            Some(Some((bits, depth))) if *bits == [at[0].to_bits(), at[1].to_bits()] => {
                Some(*depth)
            }
            _ => None,
        }
    }

    /// A new chart: the depths read on the old one are forgotten.
    pub fn chart_changed(&mut self) {
        self.depths.clear();
        self.soundings.clear();
    }

    /// Forgets a ship that left the session.
    pub fn forget(&mut self, id: &str) {
        self.aground.remove(id);
        self.touching.retain(|(a, b)| a != id && b != id);
    }

    /// The latest finished CPA/TCPA table (started once a second).
    pub fn cpa(&self) -> std::sync::Arc<Cpa> {
        self.cpa.clone()
    }

    /// Runs the contacts after a step; returns the events and whether a new CPA table
    /// was computed.
    pub fn after_step(
        &mut self,
        ships: Ships<'_>,
        chart: Option<&Chart>,
        tick: u64,
        sim_time_s: f64,
    ) -> (Vec<ShipEvent>, bool) {
        let mut events = Vec::new();
        // Held ships first: whatever the step did, they stay where they grounded.
        if !self.aground.is_empty() {
            for (i, id) in ships.ids.iter().enumerate() {
                if let Some(h) = self.aground.get(*id) {
                    let s = &mut ships.states[i];
                    s.x_m = h.x_m;
                    s.y_m = h.y_m;
                    s.psi_rad = h.psi_rad;
                    s.u_mps = 0.0;
                    s.v_mps = 0.0;
                    s.r_radps = 0.0;
                }
            }
        }
        match chart {
            None => self.depths.clear(),
            Some(_) => {
                // Every entry is written below: no need to clear them first.
                self.depths.resize(ships.ids.len(), None);
                self.soundings.resize(ships.ids.len(), Sounding::default());
            }
        }
        if let Some(chart) = chart {
            // The last model's constants, kept at hand (ships of one model sit together).
            let mut last: Option<(*const ShipModel, grounding::Hull)> = None;
            // (The map is empty in most sessions: no hash of the id then. A ship that
            // grounds below joins it, but the ids are unique: no later ship is that one.)
            let any_aground = !self.aground.is_empty();
            for (i, id) in ships.ids.iter().enumerate() {
                if ships.skip[i] || (any_aground && self.aground.contains_key(*id)) {
                    self.depths[i] = None;
                    continue;
                }
                let s = &mut ships.states[i];
                let sounded = chart.index.sound([s.x_m, s.y_m], &mut self.soundings[i]);
                self.depths[i] = Some(([s.x_m.to_bits(), s.y_m.to_bits()], sounded.0));
                let model = &ships.models[i];
                let hull = match last {
                    Some((m, hull)) if std::ptr::eq(m, Arc::as_ptr(model)) => hull,
                    _ => {
                        let hull = grounding::Hull::of(model);
                        last = Some((Arc::as_ptr(model), hull));
                        hull
                    }
                };
                if let Some(g) = grounding::check(chart, model, &hull, s, sounded) {
                    events.push(g.event(id, tick, sim_time_s));
                    self.aground.insert(
                        (*id).to_owned(),
                        Held {
                            x_m: s.x_m,
                            y_m: s.y_m,
                            psi_rad: s.psi_rad,
                        },
                    );
                    s.u_mps = 0.0;
                    s.v_mps = 0.0;
                    s.r_radps = 0.0;
                }
            }
        }
        let overlaps =
            collision::overlapping(ships.models, ships.states, ships.skip, &mut self.broad);
        let mut touching = BTreeSet::new();
        for c in overlaps {
            let (a, b) = (ships.ids[c.a], ships.ids[c.b]);
            let key = if a < b {
                (a.to_owned(), b.to_owned())
            } else {
                (b.to_owned(), a.to_owned())
            };
            if !self.touching.contains(&key) {
                events.push(c.event(a, b, tick, sim_time_s));
                events.push(c.event(b, a, tick, sim_time_s));
                if self.settings.collision == CollisionResponse::Stop {
                    for i in [c.a, c.b] {
                        let s = &mut ships.states[i];
                        s.u_mps = 0.0;
                        s.v_mps = 0.0;
                        s.r_radps = 0.0;
                    }
                }
            }
            touching.insert(key);
        }
        self.touching = touching;
        let second = libm::floor(sim_time_s) as i64;
        let mut fresh_cpa = false;
        if self.settings.cpa_range_m > 0.0 {
            // A new table starts with a new second once the last one is finished: a
            // fleet larger than SLICE × the ticks in a second gets one every few seconds.
            if self.cpa_work.is_none() && self.cpa_second != Some(second) {
                self.cpa_second = Some(second);
                self.cpa_work = Some(cpa::CpaWork::start(
                    ships.ids,
                    ships.states,
                    ships.skip,
                    self.settings.cpa_range_m,
                    self.settings.cpa_max_targets,
                    (tick, sim_time_s),
                    Some(&self.cpa),
                ));
            }
            if let Some(work) = &mut self.cpa_work {
                if !work.adopted() {
                    match self.cpa_spare.take().map(std::sync::Arc::try_unwrap) {
                        Some(Ok(old)) => work.adopt(old),
                        Some(Err(held)) => self.cpa_spare = Some(held),
                        None => {}
                    }
                }
                if let Some(table) = work.advance(cpa::SLICE) {
                    let old = std::mem::replace(&mut self.cpa, std::sync::Arc::new(table));
                    self.cpa_spare = Some(old);
                    self.cpa_work = None;
                    fresh_cpa = true;
                }
            }
        }
        (events, fresh_cpa)
    }
}

/// A ship event of the contacts.
fn event(
    id: &str,
    kind: ShipEventKind,
    message: String,
    tick: u64,
    detail: serde_json::Value,
) -> ShipEvent {
    ShipEvent {
        id: id.to_owned(),
        kind,
        message,
        tick,
        error: None,
        detail: Some(detail),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ships::ShipRegistry;

    /// A fleet larger than a slice gets its table over several ticks, marked fresh only
    /// when it is done, with the snapshot's tick; the next starts with the next second.
    #[test]
    fn a_large_fleet_spreads_its_table_over_ticks() {
        let n = 2 * cpa::SLICE + 500;
        let model = ShipRegistry::builtin().get("kvlcc2").unwrap();
        let models = vec![model; n];
        let ids: Vec<String> = (0..n).map(|i| format!("s{i:05}")).collect();
        let refs: Vec<&str> = ids.iter().map(String::as_str).collect();
        let mut states: Vec<ShipState> = (0..n)
            .map(|i| ShipState {
                x_m: (i / 50) as f64 * 800.0,
                y_m: (i % 50) as f64 * 800.0,
                psi_rad: i as f64,
                u_mps: 4.0,
                ..ShipState::default()
            })
            .collect();
        let skip = vec![false; n];
        let mut contacts = Contacts::new(ContactSettings::default());
        let mut fresh = Vec::new();
        for tick in 1..=13u64 {
            let t = tick as f64 * 0.1;
            let (_, f) = contacts.after_step(
                Ships {
                    ids: &refs,
                    models: &models,
                    states: &mut states,
                    skip: &skip,
                },
                None,
                tick,
                t,
            );
            fresh.push(f);
            if f {
                let table = contacts.cpa();
                assert!(table.len() > 30 * n, "{}", table.len());
                assert!(table.len() <= 40 * n);
                // Sim time 0.1 s is second 0, started at tick 1; 1.0 s is second 1 at
                // tick 10.
                assert!(table.tick == 1 || table.tick == 10, "{}", table.tick);
            }
        }
        let done: Vec<usize> = (0..fresh.len()).filter(|&k| fresh[k]).collect();
        // Three slices: ticks 1–3 (done at 3), then 10–12 (done at 12).
        assert_eq!(done, [2, 11]);
        assert_eq!(contacts.cpa().tick, 10);
    }
}
