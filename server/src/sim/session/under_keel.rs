//! The water under each keel: the chart's depth acting on the hull's forces (issue 21).
//!
//! As the keel nears the bottom the hull's sway and yaw damping rise, the wake grows and
//! the ship turns wider and answers its helm later (docs/physics.md §7.4). The MMG
//! standard family's shallow-water corrections are a coefficient set per depth, evaluated
//! once into a model of its own (`physics::shallow_water::in_depth`, the same set that
//! `wheelhouse manoeuvre --depth-m` uses), so the step itself is unchanged: what changes is
//! which model a ship is stepped with.
//!
//! A depth area has one depth (tide included), so the depth under a ship changes only when
//! it crosses an area's edge: the session keeps one model per (ship model, depth) and
//! swaps a ship's fleet model at a tick boundary when the depth under it changed. The
//! rules, each chosen so that the same recording re-simulates to the same bits:
//! - the depth is read at the ship's midship position at the start of every tick, after
//!   the tick's actions (a re-placed ship is corrected for its new place), and holds for
//!   all the tick's integrator steps;
//! - deep water, the ship's own model: no chart, off every depth area, on land (the
//!   grounding pass holds the ship there), h ≥ 4T, or a paper-family model, which has no
//!   shallow-water correction yet;
//! - between the draught and 1.2 T, the corrections of 1.2 T, the shallowest depth the
//!   regressions were fitted to (the ship grounds once its under-keel clearance, less
//!   squat, is gone).
//!
//! Without a chart nothing here runs, so no open-sea bit moves.

use std::collections::HashMap;
use std::sync::Arc;

use crate::chart::{Chart, Depth};
use crate::physics::shallow_water::{in_depth, DEEP_DEPTH_RATIO, MIN_DEPTH_RATIO};
use crate::physics::{Family, ShipModel};

use super::roster::Roster;

/// The depth a ship's model is corrected for: `None` is deep water (its own model).
pub(super) type Corrected = Option<f64>;

/// The shallow-water models made so far, by ship model and depth, and the depth each
/// ship's model was last chosen for.
#[derive(Debug, Default)]
pub(super) struct UnderKeel {
    /// Keyed by the address of the ship's own model (kept alive in the value, so the
    /// address is never reused while the entry exists) and the depth's bits.
    models: HashMap<(usize, u64), (Arc<ShipModel>, Arc<ShipModel>)>,
    /// The depth (its [`depth_key`]) each ship's model was chosen for at the last tick,
    /// by fleet index, and the roster's generation then: while the same ship is at the
    /// index (no ship added or removed) and the depth under it is the same, its model
    /// stays, and the roster's entry is not read at all (most ships, most ticks).
    chosen_for: Vec<u64>,
    generation: Option<u64>,
    /// The depths under the ships this tick, by fleet index (kept for its memory).
    depths: Vec<Depth>,
    /// The ships whose depth changed this tick (kept for its memory).
    changed: Vec<usize>,
}

/// Models kept before the cache is emptied: charts have tens of depth areas, not this.
const MAX_MODELS: usize = 4096;

impl UnderKeel {
    /// A new chart: its depths are not the old one's.
    pub fn chart_changed(&mut self) {
        self.models.clear();
        self.generation = None;
    }

    /// Gives every ship of `roster` the model of the depth under it on `chart`, and
    /// returns those depths (for the forces of confined water, read at the same moment).
    /// `read(i, at)` is the depth already read at `at` for ship `i`, if it was.
    pub fn before_step(
        &mut self,
        chart: &Chart,
        roster: &mut Roster,
        read: impl Fn(usize, [f64; 2]) -> Option<Depth>,
    ) -> &[Depth] {
        let n = roster.len();
        if self.generation != Some(roster.generation()) || self.chosen_for.len() != n {
            // Another ship may be at an index now: every model is chosen afresh.
            self.chosen_for.clear();
            self.chosen_for.resize(n, UNCHOSEN);
            self.generation = Some(roster.generation());
        }
        // First every depth, in one tight pass over the fleet (every ship, every tick;
        // slices of the fleet's length, so that no index is checked), then the few ships
        // whose depth changed, in index order.
        self.depths.clear();
        self.depths.resize(n, Depth::Unknown);
        let mut changed = std::mem::take(&mut self.changed);
        changed.clear();
        let states = &roster.fleet().states[..n];
        let (depths, chosen_for) = (&mut self.depths[..n], &mut self.chosen_for[..n]);
        for i in 0..n {
            let s = &states[i];
            let at = [s.x_m, s.y_m];
            let depth = read(i, at).unwrap_or_else(|| chart.index.depth_at(at));
            depths[i] = depth;
            let key = depth_key(depth);
            if chosen_for[i] != key {
                chosen_for[i] = key;
                changed.push(i);
            }
        }
        // The last model made or found, kept at hand: when the depths change all at once
        // (the first tick on a chart), ships of one model over one depth sit together,
        // and each would otherwise hash its way to the same model.
        let mut last: Option<((*const ShipModel, u64), Arc<ShipModel>)> = None;
        for &i in &changed {
            let entry = roster.entry(i);
            let want = corrected_depth(&entry.model, self.depths[i]);
            if want == entry.corrected {
                continue;
            }
            let own = entry.model.clone();
            let model = match want {
                None => own.clone(),
                Some(h) => {
                    let key = (Arc::as_ptr(&own), h.to_bits());
                    match &last {
                        Some((k, m)) if *k == key => m.clone(),
                        _ => {
                            let m = self.model(&own, h);
                            last = Some((key, m.clone()));
                            m
                        }
                    }
                }
            };
            roster.fleet_mut().models[i] = model;
            roster.entry_mut(i).corrected = want;
        }
        self.changed = changed;
        &self.depths
    }

    /// `own` corrected for water `depth_m` deep, made once.
    fn model(&mut self, own: &Arc<ShipModel>, depth_m: f64) -> Arc<ShipModel> {
        let key = (Arc::as_ptr(own) as usize, depth_m.to_bits());
        if let Some((_, m)) = self.models.get(&key) {
            return m.clone();
        }
        if self.models.len() >= MAX_MODELS {
            self.models.clear();
        }
        let spec = in_depth(&own.spec, depth_m, "depth_m")
            .expect("corrected_depth gives a depth the corrections cover");
        let model = Arc::new(ShipModel::new(spec).expect("a corrected built model is valid"));
        self.models.insert(key, (own.clone(), model.clone()));
        model
    }
}

/// No depth chosen for yet (a NaN's bits, which no [`depth_key`] gives).
const UNCHOSEN: u64 = u64::MAX;

/// `depth` as one number, the same for the same depth: a charted depth's bits (a finite
/// depth, never NaN), land and unknown as two NaNs.
fn depth_key(depth: Depth) -> u64 {
    match depth {
        Depth::Charted(h) => h.to_bits(),
        Depth::Land => u64::MAX - 1,
        Depth::Unknown => u64::MAX - 2,
    }
}

/// The depth `own`'s corrections are taken at, for `depth` under its midship.
pub(super) fn corrected_depth(own: &ShipModel, depth: Depth) -> Corrected {
    let Depth::Charted(h) = depth else {
        return None;
    };
    if !matches!(own.spec.hydro, Family::MmgStandard(_)) {
        return None;
    }
    let t = own.spec.particulars.draught_m;
    if h >= DEEP_DEPTH_RATIO * t {
        return None;
    }
    Some(h.max(MIN_DEPTH_RATIO * t))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ships::ShipRegistry;

    #[test]
    fn the_corrected_depth_follows_the_rules() {
        let registry = ShipRegistry::builtin();
        let kvlcc2 = registry.get("kvlcc2").unwrap();
        let t = kvlcc2.spec.particulars.draught_m;
        assert_eq!(corrected_depth(&kvlcc2, Depth::Unknown), None);
        assert_eq!(corrected_depth(&kvlcc2, Depth::Land), None);
        assert_eq!(corrected_depth(&kvlcc2, Depth::Charted(4.0 * t)), None);
        assert_eq!(corrected_depth(&kvlcc2, Depth::Charted(90.0)), None);
        assert_eq!(corrected_depth(&kvlcc2, Depth::Charted(50.0)), Some(50.0));
        assert_eq!(
            corrected_depth(&kvlcc2, Depth::Charted(t + 1.0)),
            Some(1.2 * t)
        );
        let paper = registry.get("esso-osaka").unwrap();
        assert_eq!(corrected_depth(&paper, Depth::Charted(30.0)), None);
    }

    #[test]
    fn one_model_is_made_per_ship_model_and_depth() {
        let kvlcc2 = ShipRegistry::builtin().get("kvlcc2").unwrap();
        let mut keels = UnderKeel::default();
        let a = keels.model(&kvlcc2, 30.0);
        let b = keels.model(&kvlcc2, 30.0);
        let c = keels.model(&kvlcc2, 40.0);
        assert!(Arc::ptr_eq(&a, &b));
        assert!(!Arc::ptr_eq(&a, &c));
        assert_eq!(a.id(), "kvlcc2");
        // Corrected: the sway damping is larger than the deep model's.
        let (Family::MmgStandard(deep), Family::MmgStandard(shallow)) =
            (&kvlcc2.spec.hydro, &a.spec.hydro)
        else {
            panic!("MMG standard family");
        };
        assert!(
            shallow.y_v.abs() > deep.y_v.abs() * 1.2,
            "{} {}",
            shallow.y_v,
            deep.y_v
        );
        keels.chart_changed();
        assert!(!Arc::ptr_eq(&a, &keels.model(&kvlcc2, 30.0)));
    }
}
