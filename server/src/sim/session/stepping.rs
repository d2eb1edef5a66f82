//! One tick's step, rapier's way: a function given every piece of state it touches.
//!
//! The fleet is stepped in one batch (lanes, threads) except the ships that sit the tick
//! out there: new ships, which show their initial state in their first frame, and ships
//! under a pilot, which their pilot steps one integrator step at a time on the same grid.
//! Both are masked out of the batch, so `frozen` means only that a ship's physics failed.

use client_proto::{ShipEvent, ShipEventKind};

use super::outbox::Outbox;
use super::pilots::{Pilots, TickGrid};
use super::roster::Roster;
use super::training::InstructorClock;
use crate::physics::{step_fleet_in, EnvironmentField};

/// Steps every ship of `roster` through tick `tick` of `clock` in the surroundings
/// `field`: the fleet in one batch on `threads` threads, the ships `pilots` steer one
/// integrator step at a time. What the tick reports (pilots' orders, frozen ships) goes
/// into `outbox`.
pub(super) fn step(
    tick: u64,
    roster: &mut Roster,
    pilots: &mut Pilots,
    field: &EnvironmentField,
    clock: &mut InstructorClock,
    threads: usize,
    outbox: &mut Outbox,
) {
    let piloted = pilots.piloted(roster);
    let mut skip: Vec<bool> = (0..roster.len()).map(|i| roster.is_fresh(i)).collect();
    for &i in &piloted {
        skip[i] = true;
    }
    // The tick advances sim time from the previous tick's by its steps.
    let grid = TickGrid {
        tick,
        t0: clock.clock().sim_time_s(),
        dt: clock.clock().dt_s(),
        steps: clock.clock().steps_per_tick(),
    };
    let stats = step_fleet_in(
        roster.fleet_mut(),
        field,
        grid.t0,
        grid.dt,
        grid.steps,
        threads,
        &skip,
    );
    let mut newly_frozen = stats.newly_frozen;
    newly_frozen.extend(pilots.step(&piloted, roster, field, grid, outbox));
    clock.tick_done();
    for i in newly_frozen {
        let id = &roster.entry(i).id;
        tracing::warn!(ship = %id, tick, "non-finite physics state: ship frozen");
        outbox.ship_event(ShipEvent {
            id: id.clone(),
            kind: ShipEventKind::Frozen,
            message: format!(
                "the physics of ship {id:?} produced a non-finite state at tick {tick}; \
                 it holds its last good state and is no longer stepped"
            ),
            tick,
            error: None,
            detail: None,
        });
    }
}
