//! The pilots: what steers a ship step by step inside the tick instead of the bridge's
//! fixed orders — the heading-hold autopilot and the scripted manoeuvres.
//!
//! Both are a [`Pilot`]: given the ship (its model, state, controls and displayed orders)
//! for one integrator step, it sets the controls, takes the step and says what it ordered.
//! The session steps a piloted ship through its tick one integrator step at a time on the
//! fleet's time grid and with the fleet's environment sampling, so a ship's trajectory is
//! the same whoever steers it; a ship whose pilot lets go mid-tick finishes the tick on
//! its fixed orders ([`Fixed`]). Adding a pilot is implementing the trait, as a rapier
//! hook is.

use std::collections::BTreeMap;
use std::sync::Arc;

use client_proto::{AutopilotStatus, HelmOrder, HelmRecord, ManoeuvreSpec, ManoeuvreStatus};
use client_proto::{OrderSource, SessionEventKind};

use super::outbox::{At, Outbox};
use super::roster::{Helm, Roster, ShipEntry};
use crate::error::ApiError;
use crate::physics::{rk4_step_with, EnvironmentField, ShipModel};
use crate::sim::autopilot::Autopilot;
use crate::sim::manoeuvres::{LiveManoeuvre, Order};
use crate::wall_time::unix_ms_now;

/// How a pilot's step went.
#[derive(Debug)]
pub(super) enum Steered {
    /// Still steering; the orders it gave (at the step's end), to be recorded.
    On(Vec<Order>),
    /// Done: the orders of its last step; the ship goes on on its fixed orders.
    Done(Vec<Order>),
    /// The physics produced a non-finite state: the ship keeps its last good state.
    NonFinite,
}

/// Something that steers a ship one integrator step at a time.
pub(super) trait Pilot {
    /// Sets `ship`'s controls for the step of `dt` seconds from sim time `t`, steps it
    /// in the surroundings `field`, and says what it ordered.
    fn steer(&mut self, ship: Helm<'_>, field: &EnvironmentField, t: f64, dt: f64) -> Steered;
}

/// No pilot: the ship's fixed orders, for the rest of a tick its pilot let go in.
pub(super) struct Fixed;

impl Pilot for Fixed {
    fn steer(&mut self, ship: Helm<'_>, field: &EnvironmentField, t: f64, dt: f64) -> Steered {
        step_one(ship, field, t, dt)
    }
}

impl Pilot for Autopilot {
    fn steer(&mut self, ship: Helm<'_>, field: &EnvironmentField, t: f64, dt: f64) -> Steered {
        let rudder = self.rudder_order_rad(ship.state, dt);
        ship.controls.rudder_order_rad = rudder;
        ship.orders.rudder_deg = rudder.to_degrees();
        step_one(ship, field, t, dt)
    }
}

impl Pilot for LiveManoeuvre {
    fn steer(&mut self, ship: Helm<'_>, field: &EnvironmentField, t: f64, dt: f64) -> Steered {
        // The manoeuvre steps copies, so that a failed step leaves the ship untouched.
        let mut s = *ship.state;
        let mut c = *ship.controls;
        match self.step(&mut s, &mut c, field, t, dt) {
            Ok(orders) => {
                *ship.state = s;
                *ship.controls = c;
                if self.finished() {
                    Steered::Done(orders)
                } else {
                    Steered::On(orders)
                }
            }
            Err(_) => {
                self.fail(format!(
                    "the physics produced a non-finite state at t = {t:.2} s"
                ));
                Steered::NonFinite
            }
        }
    }
}

/// One RK4 step in place, in the surroundings at the ship's position at time `t`.
fn step_one(ship: Helm<'_>, field: &EnvironmentField, t: f64, dt: f64) -> Steered {
    let env = field.at(field.wind_at(t), ship.state.x_m, ship.state.y_m);
    match rk4_step_with(
        ship.model,
        ship.state,
        ship.controls,
        &env,
        &ship.external,
        dt,
    ) {
        Ok(next) => {
            *ship.state = next;
            Steered::On(Vec::new())
        }
        Err(_) => Steered::NonFinite,
    }
}

/// One tick's integrator steps: `steps` of `dt` seconds from sim time `t0`.
#[derive(Debug, Clone, Copy)]
pub(super) struct TickGrid {
    pub tick: u64,
    pub t0: f64,
    pub dt: f64,
    pub steps: u32,
}

/// Who steers a ship.
#[derive(Debug)]
enum Steering {
    Autopilot(Autopilot),
    /// The id of the running manoeuvre in `Pilots::manoeuvres`.
    Manoeuvre(String),
}

/// The session's pilots and its manoeuvres.
#[derive(Debug, Default)]
pub(super) struct Pilots {
    /// Ships steered by an autopilot or a manoeuvre, by id.
    steering: BTreeMap<String, Steering>,
    /// Every manoeuvre of the session, running or finished, by its id.
    manoeuvres: BTreeMap<String, LiveManoeuvre>,
    generated_mids: u64,
}

impl Pilots {
    /// What the autopilot of ship `id` holds, if one steers it.
    pub fn autopilot_status(&self, id: &str) -> Option<AutopilotStatus> {
        match self.steering.get(id)? {
            Steering::Autopilot(ap) => Some(ap.status()),
            Steering::Manoeuvre(_) => None,
        }
    }

    /// The ships a pilot steers through this tick: those already shown and not frozen,
    /// in id order.
    pub fn piloted(&self, roster: &Roster) -> Vec<usize> {
        self.steering
            .keys()
            .filter_map(|id| roster.index_of(id))
            .filter(|&i| !roster.is_fresh(i) && !roster.fleet().frozen[i])
            .collect()
    }

    fn pilot_mut(&mut self, id: &str) -> Option<&mut dyn Pilot> {
        match self.steering.get_mut(id)? {
            Steering::Autopilot(ap) => Some(ap),
            Steering::Manoeuvre(mid) => self
                .manoeuvres
                .get_mut(mid)
                .map(|run| run as &mut dyn Pilot),
        }
    }

    /// A bridge's helm order at `tick`: a rudder order disengages the autopilot, and any
    /// order ends a running manoeuvre.
    pub fn helm_takes_over(&mut self, id: &str, order: &HelmOrder, tick: u64) {
        match self.steering.get(id) {
            Some(Steering::Autopilot(_)) if order.rudder_deg.is_some() => {
                self.steering.remove(id);
            }
            Some(Steering::Manoeuvre(mid)) => {
                if let Some(run) = self.manoeuvres.get_mut(mid) {
                    run.cancel(format!("cancelled by a helm order at tick {tick}"));
                }
                self.steering.remove(id);
            }
            _ => {}
        }
    }

    /// The autopilot takes ship `id` over at `tick`, ending a running manoeuvre.
    pub fn engage(&mut self, id: String, autopilot: Autopilot, tick: u64) {
        if let Some(Steering::Manoeuvre(mid)) = self.steering.get(&id) {
            if let Some(run) = self.manoeuvres.get_mut(mid) {
                run.cancel(format!("cancelled by the autopilot at tick {tick}"));
            }
        }
        self.steering.insert(id, Steering::Autopilot(autopilot));
    }

    /// A new manoeuvre (already checked) of ship `ship`, accepted by `author` for the
    /// tick `at` (recorded in `outbox`): it takes the ship over when [`Pilots::start`]
    /// is applied.
    pub fn add_manoeuvre(
        &mut self,
        ship: &str,
        spec: ManoeuvreSpec,
        model: Arc<ShipModel>,
        at: At,
        author: &str,
        outbox: &mut Outbox,
    ) -> ManoeuvreStatus {
        self.generated_mids += 1;
        let mid = format!("m{}", self.generated_mids);
        let run = LiveManoeuvre::new(
            mid.clone(),
            ship.to_owned(),
            spec,
            model,
            at.tick,
            at.sim_time_s,
        );
        let status = run.status();
        self.manoeuvres.insert(mid.clone(), run);
        outbox.event(
            at,
            author,
            SessionEventKind::ManoeuvreStarted,
            serde_json::json!({ "ship": ship, "manoeuvre": mid, "spec": spec }),
        );
        status
    }

    /// Manoeuvre `mid` of ship `id`, cancelled first if `cancel_by` names who cancels it
    /// (recorded in `outbox` for the tick `at`).
    pub fn manoeuvre(
        &mut self,
        id: &str,
        mid: &str,
        cancel_by: Option<&str>,
        at: At,
        outbox: &mut Outbox,
    ) -> Result<ManoeuvreStatus, ApiError> {
        let not_found = || {
            ApiError::new(
                404,
                "unknown_manoeuvre",
                format!("ship {id:?} has no manoeuvre {mid:?}"),
                None,
            )
        };
        let run = self.manoeuvres.get_mut(mid).ok_or_else(not_found)?;
        if run.ship != id {
            return Err(not_found());
        }
        if let Some(author) = cancel_by {
            if !run.finished() {
                run.cancel(format!("cancelled by {author}"));
                if matches!(self.steering.get(id), Some(Steering::Manoeuvre(m)) if m == mid) {
                    self.steering.remove(id);
                }
                outbox.event(
                    at,
                    author,
                    SessionEventKind::ManoeuvreCancelled,
                    serde_json::json!({ "ship": id, "manoeuvre": mid }),
                );
            }
        }
        Ok(self.manoeuvres[mid].status())
    }

    /// Manoeuvre `mid` takes its ship over at `at` (replacing any other pilot), giving
    /// its first orders, recorded in `outbox`.
    pub fn start(
        &mut self,
        mid: &str,
        roster: &mut Roster,
        field: &EnvironmentField,
        at: At,
        outbox: &mut Outbox,
    ) {
        let Some(run) = self.manoeuvres.get_mut(mid) else {
            return;
        };
        let id = run.ship.clone();
        let Some(i) = roster.index_of(&id) else {
            run.fail("the ship was removed before the manoeuvre began".into());
            return;
        };
        if run.finished() {
            return;
        }
        if let Some(Steering::Manoeuvre(old)) = self.steering.get(&id) {
            if let Some(old) = self.manoeuvres.get_mut(old) {
                old.cancel(format!("replaced by manoeuvre {mid}"));
            }
        }
        let run = self.manoeuvres.get_mut(mid).expect("looked up above");
        let helm = roster.helm(i);
        let orders = run.engage(at.sim_time_s, helm.state, helm.controls, field);
        self.steering
            .insert(id, Steering::Manoeuvre(mid.to_owned()));
        record_orders(roster.entry_mut(i), &orders, at.tick, at.sim_time_s, outbox);
    }

    /// Steps the ships `piloted` (from [`Pilots::piloted`]) through the tick `grid`;
    /// the orders the pilots give go into `outbox`. Returns the ships that froze.
    pub fn step(
        &mut self,
        piloted: &[usize],
        roster: &mut Roster,
        field: &EnvironmentField,
        grid: TickGrid,
        outbox: &mut Outbox,
    ) -> Vec<usize> {
        let TickGrid {
            tick,
            t0,
            dt,
            steps,
        } = grid;
        let mut fixed = Fixed;
        let mut frozen = Vec::new();
        for &i in piloted {
            let id = roster.entry(i).id.clone();
            for k in 0..steps as usize {
                // The fleet step's own time expression, for the same wind samples.
                let t = t0 + k as f64 * dt;
                let pilot = match self.pilot_mut(&id) {
                    Some(pilot) => pilot,
                    None => &mut fixed,
                };
                match pilot.steer(roster.helm(i), field, t, dt) {
                    Steered::On(orders) => {
                        record_orders(roster.entry_mut(i), &orders, tick, t + dt, outbox)
                    }
                    Steered::Done(orders) => {
                        record_orders(roster.entry_mut(i), &orders, tick, t + dt, outbox);
                        self.steering.remove(&id);
                    }
                    Steered::NonFinite => {
                        roster.fleet_mut().frozen[i] = true;
                        self.steering.remove(&id);
                        frozen.push(i);
                        break;
                    }
                }
            }
        }
        frozen
    }
}

/// Records orders a pilot gave `ship` at sim time `t`, like any other order.
fn record_orders(ship: &mut ShipEntry, orders: &[Order], tick: u64, t: f64, outbox: &mut Outbox) {
    for o in orders {
        if let Some(r) = o.rudder_deg {
            ship.orders.rudder_deg = r;
        }
        if let Some(n) = o.rps {
            ship.orders.rps = n;
        }
        outbox.helm(HelmRecord {
            id: ship.id.clone(),
            source: OrderSource::Scenario,
            order: HelmOrder {
                rudder_deg: o.rudder_deg,
                rps: o.rps,
            },
            telegraph: None,
            accepted: true,
            error: None,
            received_tick: tick,
            applied_tick: Some(tick),
            sim_time_s: t,
            wall_time_unix_ms: unix_ms_now(),
        });
    }
}
