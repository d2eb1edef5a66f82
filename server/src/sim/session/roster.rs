//! The roster: which ships the session has, under which ids, and which it will have once
//! the accepted requests are applied.
//!
//! Two views are kept because requests are answered before they take effect: `planned`
//! is the session as it will be after the pending actions (what a new request is checked
//! against: a second create of one id is a conflict even before the first is applied),
//! while the fleet and its entries are the ships as they are now, at the same index. An
//! id whose ship is leaving stays taken until the tick that removes it has been
//! published, so no frame lists one id as both removed and present.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::sync::Arc;

use client_proto::{AutopilotStatus, CreateShip, ShipState, ShipStatus};

use super::outbox::At;
use crate::error::ApiError;
use crate::physics::{
    self, equilibrium::steady_surge_speed, Controls, EnvironmentField, Fleet, ShipModel,
};
use crate::sim::frame::Names;
use crate::sim::geo::SessionPlane;
use crate::sim::request::validate::{check_create, check_ship_id};
use crate::sim::snapshot::{ship_state, ship_state_into, Orders, Stamp};
use crate::wall_time::unix_ms_now;

/// A new ship, accepted: its id, physics state and orders, and the state its first frame
/// will show.
pub(super) type Admitted = (String, physics::ShipState, Orders, ShipState);

/// What the session knows of a ship besides its physics (which lives in the [`Fleet`],
/// at the same index).
#[derive(Debug, Clone)]
pub(super) struct ShipEntry {
    pub id: String,
    pub seq: u64,
    pub orders: Orders,
    /// The ship's own model; the fleet's, at the same index, may be it corrected for
    /// shallow water (`under_keel`).
    pub model: Arc<ShipModel>,
    /// The depth the fleet's model is corrected for; `None`: deep water, its own model.
    pub corrected: Option<f64>,
}

/// One ship's model, state, controls and displayed orders, borrowed together: what a
/// pilot steers for one integrator step, and what an order or a placing changes.
pub(super) struct Helm<'a> {
    pub model: &'a ShipModel,
    pub state: &'a mut physics::ShipState,
    pub controls: &'a mut Controls,
    /// The orders frames show for the ship.
    pub orders: &'a mut Orders,
    /// The forces of confined water on it this tick.
    pub external: physics::ExternalForce,
}

/// The ships of the session, now and as planned.
#[derive(Debug, Default)]
pub(super) struct Roster {
    fleet: Fleet,
    ships: Vec<ShipEntry>,
    /// By index, the ships created since the last tick: shown unstepped in their first
    /// frame (apart from the entries, so that the passes over the fleet that ask only
    /// this read a byte a ship).
    fresh: Vec<bool>,
    /// Ship id to its index in `fleet` and `ships`.
    index: BTreeMap<String, usize>,
    /// The ships as they will be once the pending actions are applied.
    planned: BTreeMap<String, Arc<ShipModel>>,
    /// Existing ships whose removal is pending.
    leaving: BTreeSet<String>,
    generated_ids: u64,
    /// Counts the ships added and removed: the same count means the same ship at each
    /// index (what `confined`'s neighbour list is kept for).
    generation: u64,
    /// This roster's number ([`Names::new_roster`]): with `generation`, what the frame's
    /// [`TickFrame::names`](crate::sim::frame::TickFrame::names) are.
    uid: u64,
    /// The indices in id order (`index`'s values), as of `order_generation`: the frame's
    /// states are made in this order every tick, and walking the map's nodes for it was
    /// 60 % of that pass's own time at 20 000 ships (perf, docs/performance.md, session 18).
    order: Vec<usize>,
    order_generation: Option<u64>,
    max_ships: usize,
    /// Each model's steady speed at full ahead (what a requested speed is checked against).
    full_ahead_speed: HashMap<String, f64>,
}

impl Roster {
    pub fn new(max_ships: usize) -> Self {
        Roster {
            max_ships,
            uid: Names::new_roster(),
            ..Default::default()
        }
    }

    /// Ships of the session once the accepted requests are applied.
    pub fn planned_count(&self) -> usize {
        self.planned.len()
    }

    /// The model of ship `id` as the session will be once the accepted requests are
    /// applied.
    pub fn planned(&self, id: &str) -> Option<&Arc<ShipModel>> {
        self.planned.get(id)
    }

    fn taken(&self, id: &str) -> bool {
        self.planned.contains_key(id) || self.leaving.contains(id)
    }

    /// The steady speed of `model` at full ahead.
    pub fn full_ahead_speed(&mut self, model: &ShipModel) -> f64 {
        *self
            .full_ahead_speed
            .entry(model.id().to_owned())
            .or_insert_with(|| steady_surge_speed(model, model.spec.limits.rps_max_ahead))
    }

    /// Checks a new ship of `model` for the tick
    /// `at`: its id (or a generated one), where it starts on `plane`, in the surroundings
    /// `field`. Plan it with [`Roster::plan_create`] once it is queued.
    pub fn admit(
        &mut self,
        req: &CreateShip,
        model: &Arc<ShipModel>,
        plane: &SessionPlane,
        field: &EnvironmentField,
        at: At,
    ) -> Result<Admitted, ApiError> {
        if let Some(id) = &req.id {
            check_ship_id(id)?;
        }
        let full_ahead = self.full_ahead_speed(model);
        check_create(req, model, full_ahead)?;
        self.check_new(req.id.as_deref())?;
        let id = match &req.id {
            Some(id) => id.clone(),
            None => self.generate_id(model.id()),
        };
        let (origin_lat, origin_lon) = plane.origin();
        let (x_m, y_m) = plane.to_local(
            req.lat_deg.unwrap_or(origin_lat),
            req.lon_deg.unwrap_or(origin_lon),
        );
        let rps = req.rps.unwrap_or(0.0);
        let state = physics::ShipState {
            x_m,
            y_m,
            psi_rad: req.heading_deg.unwrap_or(0.0).to_radians(),
            u_mps: req.speed_mps.unwrap_or(0.0),
            rps,
            ..Default::default()
        };
        let orders = Orders {
            rudder_deg: 0.0,
            rps,
        };
        let env = field.at(field.wind_at(at.sim_time_s), state.x_m, state.y_m);
        let first = ship_state(
            Stamp {
                id: &id,
                model: model.id(),
                tick: at.tick,
                seq: 0,
                sim_time_s: at.sim_time_s,
                wall_time_unix_ms: unix_ms_now(),
                status: ShipStatus::Ok,
            },
            &state,
            &orders,
            &env,
            plane,
        );
        Ok((id, state, orders, first))
    }

    /// Whether a new ship (with `id`, if given) can join: a free id and room in the fleet.
    fn check_new(&self, id: Option<&str>) -> Result<(), ApiError> {
        if let Some(id) = id {
            if self.planned.contains_key(id) {
                return Err(ApiError::new(
                    409,
                    "duplicate_id",
                    format!("a ship with id {id:?} already exists"),
                    Some("id"),
                ));
            }
            if self.leaving.contains(id) {
                return Err(ApiError::new(
                    409,
                    "duplicate_id",
                    format!("ship {id:?} is being removed; its id is free after the next tick"),
                    Some("id"),
                ));
            }
        }
        if self.planned.len() >= self.max_ships {
            return Err(ApiError::new(
                409,
                "fleet_full",
                format!(
                    "the session already has its maximum of {} ships (session.max_ships)",
                    self.max_ships
                ),
                None,
            ));
        }
        Ok(())
    }

    /// A recorded ship's id (the re-simulation of an exact create): valid and free.
    pub fn check_exact(&self, id: &str) -> Result<(), ApiError> {
        check_ship_id(id)?;
        if self.taken(id) {
            return Err(ApiError::new(
                409,
                "duplicate_id",
                format!("ship {id:?} exists"),
                None,
            ));
        }
        Ok(())
    }

    /// `{model}-{n}`, the first n not taken (or `ship-{n}` if the model's id is too long
    /// to make a ship id of).
    fn generate_id(&mut self, model_id: &str) -> String {
        loop {
            self.generated_ids += 1;
            let mut id = format!("{model_id}-{}", self.generated_ids);
            if !client_proto::is_valid_ship_id(&id) {
                id = format!("ship-{}", self.generated_ids);
            }
            if !self.taken(&id) {
                return id;
            }
        }
    }

    /// A create has been accepted: the id is taken from now.
    pub fn plan_create(&mut self, id: String, model: Arc<ShipModel>) {
        self.planned.insert(id, model);
    }

    /// A removal has been accepted; false if there is no such ship to remove.
    pub fn plan_remove(&mut self, id: &str) -> bool {
        if self.planned.remove(id).is_none() {
            return false;
        }
        if self.index.contains_key(id) {
            self.leaving.insert(id.to_owned());
        }
        true
    }

    /// The pending actions have been applied: the ids of removed ships are free again.
    pub fn applied(&mut self) {
        self.leaving.clear();
    }

    /// Counts a tick for every ship: a fresh ship's first frame is its `seq` 0.
    pub fn tick_done(&mut self) {
        for (ship, fresh) in self.ships.iter_mut().zip(&mut self.fresh) {
            if *fresh {
                *fresh = false;
            } else {
                ship.seq += 1;
            }
        }
    }

    /// A new ship at the tick boundary, shown unstepped in its first frame.
    pub fn add(
        &mut self,
        id: String,
        model: Arc<ShipModel>,
        state: physics::ShipState,
        orders: Orders,
    ) {
        let controls = Controls {
            rudder_order_rad: orders.rudder_deg.to_radians(),
            rps_order: orders.rps,
        };
        self.generation += 1;
        let i = self.fleet.push(model.clone(), state, controls);
        self.index.insert(id.clone(), i);
        self.fresh.push(true);
        self.ships.push(ShipEntry {
            id,
            seq: 0,
            orders,
            model,
            corrected: None,
        });
    }

    /// Takes ship `id` out at the tick boundary: `Some(whether a frame has shown it)`, or
    /// `None` if it is not there.
    pub fn remove(&mut self, id: &str) -> Option<bool> {
        let i = self.index.remove(id)?;
        let was_published = !self.fresh[i];
        self.generation += 1;
        self.fleet.swap_remove(i);
        self.ships.swap_remove(i);
        self.fresh.swap_remove(i);
        if let Some(moved) = self.ships.get(i) {
            self.index.insert(moved.id.clone(), i);
        }
        Some(was_published)
    }

    pub fn index_of(&self, id: &str) -> Option<usize> {
        self.index.get(id).copied()
    }

    /// Whether ship `id` exists and its physics has failed.
    pub fn is_frozen(&self, id: &str) -> bool {
        self.index_of(id).is_some_and(|i| self.fleet.frozen[i])
    }

    pub fn len(&self) -> usize {
        self.ships.len()
    }

    /// Changes whenever a ship is added or removed (see the field).
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// The names of the states [`Roster::states_into`] makes now.
    pub fn names(&self) -> Names {
        Names {
            roster: self.uid,
            generation: self.generation,
        }
    }

    /// Whether ship `i` was created since the last tick (shown unstepped in its first
    /// frame, and not stepped in this tick).
    pub fn is_fresh(&self, i: usize) -> bool {
        self.fresh[i]
    }

    pub fn entry(&self, i: usize) -> &ShipEntry {
        &self.ships[i]
    }

    pub fn entry_mut(&mut self, i: usize) -> &mut ShipEntry {
        &mut self.ships[i]
    }

    pub fn fleet(&self) -> &Fleet {
        &self.fleet
    }

    pub fn fleet_mut(&mut self) -> &mut Fleet {
        &mut self.fleet
    }

    /// What a pilot steers of ship `i`.
    pub fn helm(&mut self, i: usize) -> Helm<'_> {
        Helm {
            model: &self.fleet.models[i],
            state: &mut self.fleet.states[i],
            controls: &mut self.fleet.controls[i],
            orders: &mut self.ships[i].orders,
            external: self.fleet.external[i],
        }
    }

    /// The fleet for the contacts' pass: the ids at the fleet's indexes, which ships take
    /// no part (new this tick, or frozen), and the fleet itself.
    pub fn contact_view(&mut self) -> (Vec<&str>, Vec<bool>, &mut Fleet) {
        let ids = self.ships.iter().map(|s| s.id.as_str()).collect();
        let skip = self.skips().collect();
        (ids, skip, &mut self.fleet)
    }

    /// By fleet index, whether each ship sits the contacts and forces out: new this
    /// tick, or frozen (an exact-size iterator, for a fleet's worth of flags a tick).
    pub fn skips(&self) -> impl ExactSizeIterator<Item = bool> + '_ {
        self.fresh
            .iter()
            .zip(&self.fleet.frozen)
            .map(|(&fresh, &frozen)| fresh || frozen)
    }

    /// The states of the ships at `(tick, sim time, wall time)`, ordered by id, in the
    /// surroundings `field`, positioned on `plane`; `autopilot` tells what a ship's
    /// autopilot holds, if one steers it, and `aground` the ships held aground.
    ///
    /// Written over `out`, the states of a frame no sink holds any more (or empty): its
    /// allocation and its ships' strings are used again, where a fresh vector cost a
    /// 5 MB allocation (page faults on every tick) and two strings a ship at 20 000 ships.
    /// With `names_in_place`, `out` was written in this roster generation (the same ships
    /// in the same order), and its ids and models are kept as they are.
    pub fn states_into(
        &mut self,
        (tick, sim_time_s, wall_time_unix_ms): (u64, f64, u64),
        field: &EnvironmentField,
        plane: &SessionPlane,
        autopilot: impl Fn(&str) -> Option<AutopilotStatus>,
        aground: impl Fn(&str) -> bool,
        (out, names_in_place): (&mut Vec<ShipState>, bool),
    ) {
        if self.order_generation != Some(self.generation) {
            self.order.clear();
            self.order.extend(self.index.values().copied());
            self.order_generation = Some(self.generation);
        }
        let wind = field.wind_at(sim_time_s);
        let fleet = &self.fleet;
        out.truncate(self.len());
        for (k, &i) in self.order.iter().enumerate() {
            let ship = &self.ships[i];
            let status = if fleet.frozen[i] {
                ShipStatus::Frozen
            } else if aground(&ship.id) {
                ShipStatus::Aground
            } else {
                ShipStatus::Ok
            };
            let state = &fleet.states[i];
            let env = field.at(wind, state.x_m, state.y_m);
            let stamp = Stamp {
                id: &ship.id,
                model: fleet.models[i].id(),
                tick,
                seq: ship.seq,
                sim_time_s,
                wall_time_unix_ms,
                status,
            };
            let wire = match out.get_mut(k) {
                Some(slot) => {
                    ship_state_into(
                        stamp,
                        state,
                        &ship.orders,
                        &env,
                        plane,
                        names_in_place,
                        slot,
                    );
                    slot
                }
                None => {
                    out.push(ship_state(stamp, state, &ship.orders, &env, plane));
                    out.last_mut().expect("just pushed")
                }
            };
            if let Some(status) = autopilot(&ship.id) {
                wire.autopilot = status;
            }
        }
    }
}
