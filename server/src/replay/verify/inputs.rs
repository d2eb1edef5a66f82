//! What went into a recorded session, by the tick it took effect at: the first half of
//! `replay --verify`.
//!
//! The recording's actions, orders, environments and charts are gathered per tick into
//! [`TickInputs`], in the order the session applies them, so the re-simulation
//! (`super::Run::tick`) only has to hand each to the session call the API makes. Kept
//! apart from the comparison because this is where a new kind of recorded action is
//! taught to verify: one arm here, one call there.

use std::collections::BTreeMap;

use anyhow::{anyhow, Context as _};
use client_proto::{HelmRecord, SessionEventKind, ShipEventKind};

use crate::replay::read::Recorded;
use crate::sim::exact_record::CreatedShip;

/// The inputs of one tick, applied before it is produced.
#[derive(Default)]
pub(super) struct TickInputs<'a> {
    pub(super) creates: Vec<CreatedShip>,
    pub(super) environment: Option<&'a crate::physics::EnvironmentSpec>,
    /// Helm orders and autopilot engagements, in the order they arrived (the order
    /// of their records): the session applies them in that order.
    pub(super) helm: Vec<HelmInput<'a>>,
    pub(super) clock: Vec<client_proto::SimUpdate>,
    pub(super) removals: Vec<&'a str>,
    /// A chart that came into force (its recorded attachment's text).
    pub(super) chart: Option<&'a [u8]>,
    pub(super) places: Vec<Place>,
    pub(super) starts: Vec<Start>,
    /// Manoeuvres cancelled before the tick: (ship, manoeuvre id, author).
    pub(super) cancels: Vec<(String, String, String)>,
}

/// A helm order or an engagement of the autopilot.
pub(super) enum HelmInput<'a> {
    Order(&'a HelmRecord),
    Engage(Engage),
}

/// A `place_ship` action.
#[derive(serde::Deserialize)]
pub(super) struct Place {
    pub(super) id: String,
    pub(super) place: client_proto::PlaceShip,
    #[serde(skip)]
    pub(super) author: String,
}

/// An `autopilot` action (engaged).
#[derive(serde::Deserialize)]
pub(super) struct Engage {
    pub(super) id: String,
    pub(super) heading_deg: f64,
    pub(super) rps: Option<f64>,
}

/// A `manoeuvre_started` action.
#[derive(serde::Deserialize)]
pub(super) struct Start {
    pub(super) ship: String,
    pub(super) manoeuvre: String,
    pub(super) spec: client_proto::ManoeuvreSpec,
    #[serde(skip)]
    pub(super) author: String,
}

/// A `manoeuvre_cancelled` action.
#[derive(serde::Deserialize)]
struct Cancel {
    ship: String,
    manoeuvre: String,
}

fn detail<T: serde::de::DeserializeOwned>(event: &client_proto::SessionEvent) -> anyhow::Result<T> {
    serde_json::from_value(event.detail.clone()).with_context(|| {
        format!(
            "the {} action at tick {} (sim time {} s)",
            event.kind, event.tick, event.sim_time_s
        )
    })
}

/// The recorded inputs by the tick they take effect at.
pub(super) fn tick_inputs(rec: &Recorded) -> anyhow::Result<BTreeMap<u64, TickInputs<'_>>> {
    let mut inputs: BTreeMap<u64, TickInputs> = BTreeMap::new();
    // The autopilot engagements by tick and ship, until their orders are found.
    let mut engages: BTreeMap<(u64, String), std::collections::VecDeque<Engage>> = BTreeMap::new();
    for event in &rec.session_events {
        match event.kind {
            SessionEventKind::CreateShip => {
                let created: CreatedShip = serde_json::from_value(event.detail.clone())
                    .with_context(|| format!("create_ship event at tick {}", event.tick))?;
                inputs.entry(event.tick).or_default().creates.push(created);
            }
            // Recorded on /session/environment, with the exact spec.
            SessionEventKind::Environment => {}
            // Recorded as an attachment with the exact text (below).
            SessionEventKind::Chart => {}
            // The removal itself is replayed from the ship's `removed` event below.
            SessionEventKind::RemoveShip => {}
            // No tick runs while the session is paused: the ticks either side are
            // contiguous and nothing in the physics changes.
            SessionEventKind::Pause | SessionEventKind::Resume => {}
            // A new time scale changes the steps per tick: applied through the session's
            // own clock, from the tick it took effect.
            SessionEventKind::TimeScale => {
                let number = |k: &str| event.detail.get(k).and_then(serde_json::Value::as_f64);
                inputs
                    .entry(event.tick)
                    .or_default()
                    .clock
                    .push(client_proto::SimUpdate {
                        paused: None,
                        time_scale: number("time_scale"),
                        tick_hz: number("tick_hz"),
                    });
            }
            SessionEventKind::PlaceShip => {
                let place = Place {
                    author: event.author.clone(),
                    ..detail(event)?
                };
                inputs.entry(event.tick).or_default().places.push(place);
            }
            SessionEventKind::Autopilot => {
                let engage: Engage = detail(event)?;
                engages
                    .entry((event.tick, engage.id.clone()))
                    .or_default()
                    .push_back(engage);
            }
            SessionEventKind::ManoeuvreStarted => {
                let start = Start {
                    author: event.author.clone(),
                    ..detail(event)?
                };
                inputs.entry(event.tick).or_default().starts.push(start);
            }
            SessionEventKind::ManoeuvreCancelled => {
                let cancel: Cancel = detail(event)?;
                inputs.entry(event.tick).or_default().cancels.push((
                    cancel.ship,
                    cancel.manoeuvre,
                    event.author.clone(),
                ));
            }
        }
    }
    for change in rec.environments.iter().filter(|e| e.tick > 0) {
        inputs.entry(change.tick).or_default().environment = Some(&change.environment);
    }
    for attachment in &rec.attachments {
        if let Some(tick) = crate::recorder::chart_attachment_tick(&attachment.name) {
            inputs.entry(tick).or_default().chart = Some(&attachment.data);
        }
    }
    // Each engaged autopilot was recorded as an order when it arrived (its revolutions,
    // no rudder): at that place among the orders the engagement is applied, instead of
    // the order.
    for order in rec.helm.iter().filter(|h| h.accepted) {
        let tick = order
            .applied_tick
            .ok_or_else(|| anyhow!("an accepted order for {} has no applied_tick", order.id))?;
        let engage = engages
            .get_mut(&(tick, order.id.clone()))
            .filter(|_| order.order.rudder_deg.is_none())
            .and_then(|waiting| {
                let k = waiting
                    .iter()
                    .position(|e| e.rps.map(f64::to_bits) == order.order.rps.map(f64::to_bits))?;
                waiting.remove(k)
            });
        let input = match engage {
            Some(engage) => HelmInput::Engage(engage),
            // A pilot's own order, given inside a tick: the re-simulated pilot gives it.
            None if order.source == client_proto::OrderSource::Scenario => continue,
            None => HelmInput::Order(order),
        };
        inputs.entry(tick).or_default().helm.push(input);
    }
    // An engagement whose order is not in the file: after that tick's orders.
    for ((tick, _), waiting) in engages {
        let helm = &mut inputs.entry(tick).or_default().helm;
        helm.extend(waiting.into_iter().map(HelmInput::Engage));
    }
    for event in rec
        .ship_events
        .iter()
        .filter(|e| e.kind == ShipEventKind::Removed)
    {
        inputs
            .entry(event.tick)
            .or_default()
            .removals
            .push(event.id.as_str());
    }

    Ok(inputs)
}
