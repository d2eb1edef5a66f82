//! The session: every ship this process simulates, and the orders waiting for the next tick.
//!
//! Requests are answered the moment they arrive (validated against the session as it will
//! be once everything already accepted has been applied) but change nothing until the
//! next tick boundary, where they are applied in a fixed order (by kind, then as they
//! arrived). That split is what makes a run reproducible from its recorded orders: the
//! physics only ever sees a change at a tick, in a known order. A rejected request leaves
//! no trace but its record.
//!
//! [`Session`] reads as its cycle: take a request ([`Session::handle`]: check it, answer
//! it, queue an action) → at the tick ([`Session::advance`]) apply the actions → step the
//! fleet and the piloted ships → emit the frame. This file holds that cycle and the
//! methods that accept each kind of request; the data it cycles over live in parts that
//! own them, each passed explicitly to what changes it:
//!
//! - `requests`: which method answers which [`Request`] from a transport.
//! - `orders`: a helm or autopilot order's telegraph, checks and record.
//! - `inbox`: the actions accepted for the next tick boundary, and the ticks done.
//! - `action`: what an accepted request leaves for the tick boundary, and its applying.
//! - `roster`: the ships now (the fleet and its entries, by id) and as planned.
//! - `stepping`: one tick's step of every ship, each part it needs passed explicitly; new
//!   and piloted ships are masked out of the fleet's batch (`frozen` only means failed).
//! - `pilots`: the autopilot and the scripted manoeuvres, behind one `Pilot` trait.
//! - `surroundings`: the wind and current field, its spec, whether it changed.
//! - `charted`: the chart in force and the contacts (groundings, collisions, CPA/TCPA).
//! - `under_keel`: the depth under each ship, acting on its forces (shallow water).
//! - `confined`: the forces of banks and passing ships on each ship (on a chart).
//! - `outbox`: what the next frame reports besides the states.
//! - `training`: the instructor's clock and placing a ship.
//! - `cluster`: clock changes scheduled across the processes of one session.

use std::sync::Arc;
use std::time::Instant;

use client_proto::{
    CreateShip, HelmAck, HelmOrder, ManoeuvreSpec, ManoeuvreStatus, OrderSource, PlaceShip,
    ScheduledClockChange, ShipState, SimStatus, SimUpdate, Telegraph,
};

mod action;
// The chart and the contacts (issue 21).
mod charted;
mod cluster;
mod inbox;
mod orders;
mod outbox;
mod pilots;
mod requests;
mod roster;
mod stepping;
mod surroundings;
#[cfg(test)]
mod tests;
mod training;
// The chart's depth acting on each ship's forces, and banks and passing ships (issue 21).
mod confined;
mod under_keel;

use action::Action;
use charted::Waters;
use cluster::Cluster;
use inbox::Inbox;
use orders::Received;
use outbox::{At, Outbox};
use pilots::Pilots;
use roster::Roster;
use surroundings::Surroundings;
use training::InstructorClock;

pub use charted::chart_error;
pub use cluster::{ClusterLink, Retime};

use super::clock::SimClock;
use super::geo::SessionPlane;
use super::manoeuvres::check_spec;
use super::request::validate::AutopilotHeading;
use super::schedule::TickSchedule;
use super::settings::{SessionSettings, SettingError};
use super::snapshot::Orders;
use crate::error::ApiError;
use crate::physics::{self, EnvironmentSpec, ShipModel};
use crate::ships::ShipRegistry;
use crate::sim::frame::{Names, TickFrame};
use crate::sim::request::messages::Request;
use crate::stages::{self, Stage};

/// The author of what the session does by itself (configuration, scenario, replay), and
/// of everything when no tokens are configured: the open principal's name.
pub const LOCAL_AUTHOR: &str = "local";

/// The one authoritative state of every ship of the session.
pub struct Session {
    process_id: String,
    schedule: TickSchedule,
    plane: SessionPlane,
    threads: usize,
    registry: Arc<ShipRegistry>,
    /// The ships, now and as planned.
    roster: Roster,
    /// Ships steered by an autopilot or a manoeuvre, and every manoeuvre.
    pilots: Pilots,
    /// The wind and current every ship samples.
    env: Surroundings,
    /// The chart and the contacts.
    waters: Waters,
    /// Pause, time scale, tick rate, and the steps done.
    clock: InstructorClock,
    /// The other processes of the session, if any, and the clock changes scheduled.
    cluster: Cluster,
    /// What the next frame reports besides the states.
    outbox: Outbox,
    /// Accepted changes for the next tick boundary, and the ticks done.
    inbox: Inbox,
    /// The states of a frame no sink holds any more, written over by the next frame
    /// ([`Session::recycle`]).
    spare_states: Vec<ShipState>,
    /// The names of the frame `spare_states` were written for ([`TickFrame::names`]).
    /// While they are still the roster's, slot k already holds the id and model of the
    /// ship the next frame puts there (the same ships in the same order), so they are not
    /// compared again: that comparison read a string a ship from all over the heap, 5 %
    /// of the process's CPU at 20 000 ships (perf, docs/performance.md, session 21).
    spare_names: Option<Names>,
}

impl Session {
    /// An empty session on `settings` (checked here, so a bad `[session]` table stops the
    /// start), with the ship models of `registry`.
    pub fn new(
        settings: &SessionSettings,
        registry: Arc<ShipRegistry>,
    ) -> Result<Self, SettingError> {
        let schedule = settings.validate()?;
        Ok(Session {
            process_id: settings.process_id.clone(),
            schedule,
            plane: settings.plane(),
            threads: settings.threads(),
            registry,
            roster: Roster::new(settings.max_ships),
            pilots: Pilots::default(),
            env: Surroundings::new(settings.environment(), settings.environment.clone()),
            waters: Waters::new(settings)?,
            clock: InstructorClock::new(SimClock::new(&schedule, settings.tick_hz)),
            cluster: Cluster::default(),
            outbox: Outbox::default(),
            inbox: Inbox::default(),
            spare_states: Vec::new(),
            spare_names: None,
        })
    }

    /// The tick rate and integrator step the session was set up with.
    pub fn schedule(&self) -> &TickSchedule {
        &self.schedule
    }

    /// This process's name among the processes of the session.
    pub fn process_id(&self) -> &str {
        &self.process_id
    }

    /// The session's clock as it stands (changed only through the instructor's clock).
    pub fn clock(&self) -> &SimClock {
        self.clock.clock()
    }

    /// The tick whose frame will show what is accepted now.
    pub fn next_tick(&self) -> u64 {
        self.inbox.next_tick()
    }

    /// The next tick and its sim time at the end (the start's, before the first frame).
    fn next_at(&self) -> At {
        At {
            tick: self.inbox.next_tick(),
            sim_time_s: self.clock.next_sim_time_s(self.inbox.started()),
        }
    }

    /// Ships of the session once the accepted requests are applied.
    pub fn ship_count(&self) -> usize {
        self.roster.planned_count()
    }

    /// The clock as `GET /api/v1/sim` shows it, as of the last tick completed.
    pub fn sim_status(&self) -> SimStatus {
        self.clock().status(self.inbox.current_tick())
    }

    /// Takes a request from a transport: checks it, answers it, and queues what it
    /// changes for the next tick (`requests`: which method answers which request).
    pub fn handle(&mut self, req: Request) {
        requests::answer(self, req);
    }

    /// The chart in force.
    pub fn chart(&self) -> Option<&Arc<crate::chart::Chart>> {
        self.waters.chart()
    }

    /// Parses GeoJSON text in this session's plane (a transport does it off the loop
    /// with [`crate::chart::Chart::parse`] and the same plane; re-simulation does it here).
    pub fn parse_chart(&self, text: &str) -> Result<crate::chart::Chart, ApiError> {
        crate::chart::Chart::parse(text, &self.plane).map_err(|e| chart_error(&e))
    }

    /// Accepts a chart for the next tick; the reply is that tick.
    pub fn set_chart_by(&mut self, chart: Arc<crate::chart::Chart>, author: &str) -> u64 {
        self.inbox.push(Action::SetChart {
            chart,
            author: author.to_owned(),
        })
    }

    /// The latest CPA/TCPA table.
    pub fn cpa(&self) -> Arc<crate::sim::contacts::Cpa> {
        self.waters.cpa()
    }

    /// Whether ship `id` is held aground.
    pub fn is_aground(&self, id: &str) -> bool {
        self.waters.is_aground(id)
    }

    /// Accepts new surroundings for the next tick, given by the session itself.
    pub fn set_environment(&mut self, spec: EnvironmentSpec) -> Result<u64, ApiError> {
        self.set_environment_by(spec, LOCAL_AUTHOR)
    }

    /// Accepts new surroundings for the next tick; the same checks as a config file's.
    /// `author` (the principal's name) goes into the session event.
    pub fn set_environment_by(
        &mut self,
        spec: EnvironmentSpec,
        author: &str,
    ) -> Result<u64, ApiError> {
        if let Err((field, reason)) = spec.validate() {
            return Err(ApiError::new(422, "out_of_range", reason, Some(&field)));
        }
        Ok(self.inbox.push(Action::SetEnvironment {
            spec,
            author: author.to_owned(),
        }))
    }

    /// Accepts a new ship given by the session itself (configuration, scenario, tests).
    pub fn create(&mut self, req: CreateShip) -> Result<ShipState, ApiError> {
        self.create_by(req, LOCAL_AUTHOR)
    }

    /// Accepts a new ship for the next tick and returns the state it will show there;
    /// `author` (the principal's name) goes into the `create_ship` session event.
    pub fn create_by(&mut self, req: CreateShip, author: &str) -> Result<ShipState, ApiError> {
        let model = self.registry.get(&req.model).ok_or_else(|| {
            ApiError::new(
                404,
                "unknown_model",
                format!(
                    "no ship model {:?} (known: {})",
                    req.model,
                    self.registry.ids().collect::<Vec<_>>().join(", ")
                ),
                Some("model"),
            )
        })?;
        let at = self.next_at();
        let (id, state, orders, first) =
            self.roster
                .admit(&req, &model, &self.plane, self.env.field(), at)?;
        self.roster.plan_create(id.clone(), model.clone());
        self.inbox.push(Action::Create {
            id,
            model,
            state,
            orders,
            author: author.to_owned(),
        });
        Ok(first)
    }

    /// Queues a ship exactly as a recording's `create_ship` event describes it (the
    /// re-simulation of [`super::exact_record`]); checked only for a free id.
    pub(crate) fn queue_exact_create(
        &mut self,
        id: String,
        model: Arc<ShipModel>,
        state: physics::ShipState,
        orders: Orders,
    ) -> Result<(), ApiError> {
        self.roster.check_exact(&id)?;
        self.roster.plan_create(id.clone(), model.clone());
        self.inbox.push(Action::Create {
            id,
            model,
            state,
            orders,
            author: LOCAL_AUTHOR.to_owned(),
        });
        Ok(())
    }

    /// Accepts the removal of a ship by the session itself.
    pub fn remove(&mut self, id: &str) -> Result<(), ApiError> {
        self.remove_by(id, LOCAL_AUTHOR)
    }

    /// Accepts the removal of a ship at the next tick; `author` goes into the
    /// `remove_ship` session event.
    pub fn remove_by(&mut self, id: &str, author: &str) -> Result<(), ApiError> {
        if !self.roster.plan_remove(id) {
            return Err(ApiError::unknown_ship(id));
        }
        self.inbox.push(Action::Remove {
            id: id.to_owned(),
            author: author.to_owned(),
        });
        Ok(())
    }

    /// Accepts or rejects a helm order, and records it either way. A rejected order that
    /// nobody is waiting to hear about (`acknowledged` false) is also reported as an
    /// `order_rejected` event.
    pub fn helm(
        &mut self,
        id: &str,
        order: HelmOrder,
        source: OrderSource,
        acknowledged: bool,
    ) -> Result<HelmAck, ApiError> {
        self.helm_with(id, order, None, source, acknowledged)
    }

    /// [`Session::helm`], with the revolutions given as a telegraph position instead of
    /// `order.rps` (the transports have refused the two together).
    pub fn helm_with(
        &mut self,
        id: &str,
        order: HelmOrder,
        telegraph: Option<Telegraph>,
        source: OrderSource,
        acknowledged: bool,
    ) -> Result<HelmAck, ApiError> {
        // An id no ship can have is not an order for any ship: there is nothing to
        // record it against (ids become record topics and key segments).
        if !client_proto::is_valid_ship_id(id) {
            return Err(ApiError::unknown_ship(id));
        }
        let mut received = Received {
            id,
            order,
            telegraph,
            source,
            acknowledged,
        };
        let checked = received
            .resolve_telegraph(&self.roster)
            .and_then(|()| orders::check_helm_order(&self.roster, id, &received.order));
        let applied_tick = self.record(&received, checked)?;
        self.inbox.push(Action::Helm {
            id: id.to_owned(),
            order: received.order,
        });
        Ok(received.ack(None, applied_tick))
    }

    /// Records an order as received, accepted (`checked` is `Ok`: the answer is the tick
    /// it applies at) or not.
    fn record(
        &mut self,
        received: &Received,
        checked: Result<(), ApiError>,
    ) -> Result<u64, ApiError> {
        let (ticks, sim_time_s) = (self.inbox.ticks(), self.clock().sim_time_s());
        received.record(checked, ticks, sim_time_s, &mut self.outbox)
    }

    /// Pause, resume, time scale and tick rate, in force from the next tick (or, with
    /// other processes in the session, from the tick every process takes it at).
    pub fn update_clock(
        &mut self,
        update: &SimUpdate,
        author: &str,
    ) -> Result<SimStatus, ApiError> {
        let ticks = self.inbox.ticks();
        self.cluster.update(
            &mut self.clock,
            update,
            author,
            &self.process_id,
            ticks,
            &mut self.outbox,
        )
    }

    /// Whether the clock changed since the last call (the tick loop re-times its ticks).
    pub fn take_clock_changed(&mut self) -> bool {
        self.clock.take_changed()
    }

    /// Makes this session's first frame tick `tick` of a session already running, with
    /// `clock` (from `SimClock::joined`). Only before the first frame.
    pub fn start_at(&mut self, tick: u64, clock: SimClock) {
        self.inbox.start_at(tick);
        self.clock.start_from(clock);
    }

    /// Ties this session to the other processes of the session (`cluster`).
    pub fn link(&mut self, link: ClusterLink) {
        self.cluster.link(link);
    }

    /// Clock changes from other processes that arrived after their tick.
    pub fn late_clock_changes(&self) -> u64 {
        self.cluster.late_clock_changes()
    }

    /// A clock change announced by another process.
    pub fn schedule_clock_change(&mut self, change: ScheduledClockChange) {
        self.cluster
            .schedule(self.clock.clock(), change, self.inbox.next_tick());
    }

    /// Whether a scheduled clock change is due before the next tick runs.
    pub fn clock_change_due(&self) -> bool {
        self.cluster.due(self.inbox.next_tick())
    }

    /// Applies the first scheduled clock change if it is due (recording it like an
    /// immediate one, with the tick it took effect at).
    pub fn take_due_clock_change(&mut self) -> Option<Retime> {
        let ticks = self.inbox.ticks();
        self.cluster
            .apply_due(&mut self.clock, ticks, &mut self.outbox)
    }

    /// Accepts a new position, heading or speed for ship `id` at the next tick.
    pub fn place(&mut self, id: String, place: PlaceShip, author: String) -> Result<u64, ApiError> {
        let model = self
            .roster
            .planned(&id)
            .ok_or_else(|| ApiError::unknown_ship(&id))?
            .clone();
        let full_ahead = self.roster.full_ahead_speed(&model);
        training::check_place(&id, &model, &place, full_ahead)?;
        Ok(self.inbox.push(Action::Place { id, place, author }))
    }

    /// Accepts the autopilot on `heading_deg` for ship `id` at the next tick, and records
    /// it like any order, accepted or not. The heading is checked as a transport's is
    /// ([`AutopilotHeading`]): this is the way in for orders that come from a recording.
    pub fn engage(
        &mut self,
        id: &str,
        heading_deg: f64,
        rps: Option<f64>,
        source: OrderSource,
        acknowledged: bool,
    ) -> Result<HelmAck, ApiError> {
        let heading = AutopilotHeading::new(heading_deg)?;
        self.engage_with(id, heading, rps, None, source, acknowledged)
    }

    /// [`Session::engage`] on a checked heading, with the revolutions given as a telegraph
    /// position.
    fn engage_with(
        &mut self,
        id: &str,
        heading: AutopilotHeading,
        rps: Option<f64>,
        telegraph: Option<Telegraph>,
        source: OrderSource,
        acknowledged: bool,
    ) -> Result<HelmAck, ApiError> {
        let order = HelmOrder {
            rudder_deg: None,
            rps,
        };
        let mut received = Received {
            id,
            order,
            telegraph,
            source,
            acknowledged,
        };
        let checked = received
            .resolve_telegraph(&self.roster)
            .and_then(|()| orders::check_autopilot(&self.roster, id, received.order.rps));
        let applied_tick = self.record(&received, checked)?;
        self.inbox.push(Action::Engage {
            id: id.to_owned(),
            heading_deg: heading.deg(),
            rps: received.order.rps,
        });
        // The ack carries the command as accepted: the autopilot's heading with it.
        Ok(received.ack(Some(heading.deg()), applied_tick))
    }

    /// Accepts a scripted manoeuvre on ship `id`, starting at the next tick.
    pub fn start_manoeuvre(
        &mut self,
        id: &str,
        spec: ManoeuvreSpec,
        author: &str,
    ) -> Result<ManoeuvreStatus, ApiError> {
        let model = self
            .roster
            .planned(id)
            .ok_or_else(|| ApiError::unknown_ship(id))?
            .clone();
        check_spec(&spec, &model)?;
        let at = self.next_at();
        let status = self
            .pilots
            .add_manoeuvre(id, spec, model, at, author, &mut self.outbox);
        self.inbox.push(Action::StartManoeuvre {
            mid: status.id.clone(),
        });
        Ok(status)
    }

    /// A manoeuvre of ship `id`, cancelled first if `cancel` gives a reason.
    pub fn manoeuvre(
        &mut self,
        id: &str,
        mid: &str,
        cancel: Option<String>,
    ) -> Result<ManoeuvreStatus, ApiError> {
        let at = self.next_at();
        self.pilots
            .manoeuvre(id, mid, cancel.as_deref(), at, &mut self.outbox)
    }

    /// Gives back the states of a frame that no sink holds any more: the next frame is
    /// written over them, its allocations used again. `names` are the frame's
    /// ([`TickFrame::names`]): while they are the roster's, the ids and models are
    /// already in place; otherwise every field is written.
    pub fn recycle(&mut self, states: Vec<ShipState>, names: Option<Names>) {
        if states.capacity() > self.spare_states.capacity() {
            self.spare_states = states;
            self.spare_names = names;
        }
    }

    /// Applies everything accepted since the last tick, advances the fleet by one tick
    /// (except before the first frame, which shows the initial states) and returns the
    /// frame of the new tick.
    pub fn advance(&mut self, wall_time_unix_ms: u64, last: bool) -> TickFrame {
        let at = self.next_at();
        for action in self.inbox.take() {
            action.apply(
                at,
                action::Parts {
                    roster: &mut self.roster,
                    pilots: &mut self.pilots,
                    env: &mut self.env,
                    waters: &mut self.waters,
                    plane: &self.plane,
                    outbox: &mut self.outbox,
                },
            );
        }
        self.roster.applied();
        if self.inbox.started() {
            let contacts = Instant::now();
            self.waters.before_step(&mut self.roster);
            let physics = Instant::now();
            stepping::step(
                at.tick,
                &mut self.roster,
                &mut self.pilots,
                self.env.field(),
                &mut self.clock,
                self.threads,
                &mut self.outbox,
            );
            let after = Instant::now();
            stages::add(Stage::Physics, after - physics);
            self.waters.after_step(
                at.tick,
                self.clock().sim_time_s(),
                &mut self.roster,
                &self.plane,
                &mut self.outbox,
            );
            stages::add(Stage::Contacts, (physics - contacts) + after.elapsed());
        }
        self.roster.tick_done();
        self.inbox.produced(at.tick);
        stages::time(Stage::Snapshot, || {
            self.emit(at.tick, wall_time_unix_ms, last)
        })
    }

    /// The frame of tick `tick`: every ship's state and what the outbox holds.
    fn emit(&mut self, tick: u64, wall_time_unix_ms: u64, last: bool) -> TickFrame {
        let sim_time_s = self.clock().sim_time_s();
        let drained = self.outbox.drain();
        let (chart_changed, cpa_fresh) = self.waters.take_fresh();
        let (pilots, waters) = (&self.pilots, &self.waters);
        TickFrame {
            tick,
            sim_time_s,
            wall_time_unix_ms,
            states: {
                let mut states = std::mem::take(&mut self.spare_states);
                let names_in_place = self.spare_names.take() == Some(self.roster.names());
                self.roster.states_into(
                    (tick, sim_time_s, wall_time_unix_ms),
                    self.env.field(),
                    &self.plane,
                    |id| pilots.autopilot_status(id),
                    |id| waters.is_aground(id),
                    (&mut states, names_in_place),
                );
                states
            },
            helm: drained.helm,
            events: drained.events,
            removed: drained.removed,
            session_events: drained.session_events,
            environment: self.env.spec(),
            environment_changed: self.env.take_changed(),
            last,
            chart: self.waters.chart().cloned(),
            chart_changed,
            cpa: self.waters.cpa(),
            cpa_fresh,
            states_json: Default::default(),
            names: Some(self.roster.names()),
        }
    }
}
