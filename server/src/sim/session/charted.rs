//! The session's charted waters (issue 21): the chart in force and the contacts it and
//! the fleet give rise to (groundings, collisions, CPA/TCPA), as one part the session
//! owns, and the depth under each keel acting on its forces (`under_keel`). Without a
//! chart and without collisions it changes nothing of the open-sea path.

use std::sync::Arc;

use client_proto::{SessionEventKind, ShipEvent, ShipEventKind};

use super::confined::{Confined, Switches};
use super::outbox::{At, Outbox};
use super::roster::Roster;
use super::under_keel::UnderKeel;
use crate::chart::Chart;
use crate::error::ApiError;
use crate::sim::contacts::{Contacts, Cpa, Ships};
use crate::sim::geo::SessionPlane;
use crate::sim::settings::{SessionSettings, SettingError};

/// The chart in force and the contacts' state.
pub(super) struct Waters {
    chart: Option<Arc<Chart>>,
    /// The chart changed since the last frame (the frame carries it to the recorder).
    changed: bool,
    contacts: Contacts,
    /// A new CPA/TCPA table was computed this tick.
    cpa_fresh: bool,
    /// The shallow-water models of the depths under the ships.
    keels: UnderKeel,
    /// The forces of banks and passing ships.
    confined: Confined,
    /// Which ships take part in those forces this tick, by fleet index (kept for its
    /// memory: collected afresh each tick, a fleet's worth of bools grew by reallocation,
    /// which cost more than the forces of a fleet far from the banks).
    takes_part: Vec<bool>,
}

impl Waters {
    /// The waters `settings` describe: the chart `settings.chart` names, read and indexed
    /// in the session plane, and the contacts' settings.
    pub fn new(settings: &SessionSettings) -> Result<Self, SettingError> {
        let chart = match &settings.chart {
            None => None,
            Some(path) => Some(Arc::new(Chart::load(path, &settings.plane()).map_err(
                |e| SettingError {
                    key: "chart",
                    message: format!("{e:#}"),
                },
            )?)),
        };
        Ok(Waters {
            changed: chart.is_some(),
            chart,
            contacts: Contacts::new(settings.contacts),
            cpa_fresh: false,
            keels: UnderKeel::default(),
            confined: Confined::default(),
            takes_part: Vec::new(),
        })
    }

    pub fn chart(&self) -> Option<&Arc<Chart>> {
        self.chart.as_ref()
    }

    /// Puts `chart` in force at the tick boundary `at`, with a `chart` session event.
    pub fn apply_chart(&mut self, chart: Arc<Chart>, author: &str, at: At, outbox: &mut Outbox) {
        let summary = chart.summary();
        tracing::info!(tick = at.tick, %author, ?summary, "chart changed");
        let detail = serde_json::to_value(summary).expect("a chart summary serialises");
        outbox.event(at, author, SessionEventKind::Chart, detail);
        self.chart = Some(chart);
        self.changed = true;
        self.keels.chart_changed();
        self.confined.chart_changed();
        self.contacts.chart_changed();
    }

    /// Before the fleet step: every ship's model corrected for the depth under it, and
    /// the forces of banks and passing ships on it.
    pub fn before_step(&mut self, roster: &mut Roster) {
        let Some(chart) = &self.chart else {
            return;
        };
        let contacts = &self.contacts;
        let depths = self
            .keels
            .before_step(chart, roster, |i, at| contacts.depth_read_at(i, at));
        let settings = self.contacts.settings();
        let switches = Switches {
            bank_effect: settings.bank_effect,
            ship_interaction: settings.ship_interaction,
        };
        // Who takes part matters only where the forces act (a chart with banks).
        let acts = (switches.bank_effect || switches.ship_interaction)
            && !chart.index.bank_segments().is_empty();
        // (No ship's id is read unless some ship is aground.)
        let any_aground = self.contacts.any_aground();
        let mut takes_part = std::mem::take(&mut self.takes_part);
        takes_part.clear();
        if acts && !any_aground {
            takes_part.extend(roster.skips().map(|skip| !skip));
        } else if acts {
            takes_part.extend(
                roster
                    .skips()
                    .enumerate()
                    .map(|(i, skip)| !(skip || self.contacts.is_aground(&roster.entry(i).id))),
            );
        }
        self.confined
            .before_step(chart, switches, roster, &takes_part, depths);
        self.takes_part = takes_part;
    }

    /// The latest CPA/TCPA table.
    pub fn cpa(&self) -> Arc<Cpa> {
        self.contacts.cpa()
    }

    /// Whether ship `id` is held aground.
    pub fn is_aground(&self, id: &str) -> bool {
        self.contacts.is_aground(id)
    }

    /// A re-placed ship is refloated (`PUT /api/v1/ships/{id}`), with a `refloated` event.
    pub fn refloat(&mut self, id: &str, tick: u64, outbox: &mut Outbox) {
        if self.contacts.refloat(id) {
            outbox.ship_event(ShipEvent {
                id: id.to_owned(),
                kind: ShipEventKind::Refloated,
                message: format!("ship {id:?} was refloated by the instructor at tick {tick}"),
                tick,
                error: None,
                detail: None,
            });
        }
    }

    /// A removed ship leaves the contacts.
    pub fn forget(&mut self, id: &str) {
        self.contacts.forget(id);
    }

    /// Whether the chart changed and a new CPA table was computed since the last frame;
    /// both reset.
    pub fn take_fresh(&mut self) -> (bool, bool) {
        (
            std::mem::take(&mut self.changed),
            std::mem::take(&mut self.cpa_fresh),
        )
    }

    /// The contacts' pass after the fleet step of `tick` (sim time `sim_time_s` at its
    /// end): grounded ships held, new groundings and collisions as events in `outbox`.
    pub fn after_step(
        &mut self,
        tick: u64,
        sim_time_s: f64,
        roster: &mut Roster,
        plane: &SessionPlane,
        outbox: &mut Outbox,
    ) {
        let (ids, skip, fleet) = roster.contact_view();
        let (events, fresh) = self.contacts.after_step(
            Ships {
                ids: &ids,
                models: &fleet.models,
                states: &mut fleet.states,
                skip: &skip,
            },
            self.chart.as_deref(),
            tick,
            sim_time_s,
        );
        self.cpa_fresh = fresh;
        for mut event in events {
            if let Some(detail) = event.detail.as_mut().and_then(|d| d.as_object_mut()) {
                let x = detail.get("x_m").and_then(|v| v.as_f64());
                let y = detail.get("y_m").and_then(|v| v.as_f64());
                if let (Some(x), Some(y)) = (x, y) {
                    let (lat, lon) = plane.to_geodetic(x, y);
                    detail.insert("lat_deg".into(), lat.into());
                    detail.insert("lon_deg".into(), lon.into());
                }
            }
            tracing::warn!(ship = %event.id, kind = %event.kind, tick, "{}", event.message);
            outbox.ship_event(event);
        }
    }
}

/// A refused chart as the API's 422 naming the feature and field.
pub fn chart_error(e: &crate::chart::ChartError) -> ApiError {
    let field = match e.feature {
        Some(i) => format!("features[{i}].{}", e.field),
        None => e.field.clone(),
    };
    ApiError::new(422, "invalid_chart", e.to_string(), Some(&field))
}
