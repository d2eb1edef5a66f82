//! Orders for a ship's helm and autopilot as the session takes them: a telegraph
//! position resolved to revolutions on the ship's own engine, the checks only the session
//! can make (a ship that exists, is not frozen, and whose model allows the values), and
//! the record every order leaves.
//!
//! Why a part of its own: an order is answered at once but acts at the next tick, and
//! every order is recorded, accepted or not, because a run is reproduced from its
//! recorded orders. What a value is worth by itself (a heading in [0, 360), a rudder and
//! a heading together) is the request boundary's to say (`sim::request`), once, before
//! the order gets here; what needs the roster is here.

use client_proto::{HelmAck, HelmCommand, HelmOrder, HelmRecord, OrderSource, Telegraph};

use super::outbox::{Outbox, Ticks};
use super::roster::Roster;
use crate::error::ApiError;
use crate::sim::request::validate::check_helm;
use crate::sim::wire::telegraph_rps;
use crate::wall_time::unix_ms_now;

/// An order as it arrived, and what its record and acknowledgement say.
#[derive(Debug)]
pub(super) struct Received<'a> {
    pub id: &'a str,
    /// The rudder and revolutions ordered (the revolutions of `telegraph` once resolved).
    pub order: HelmOrder,
    /// A telegraph position ordered instead of `order.rps`.
    pub telegraph: Option<Telegraph>,
    pub source: OrderSource,
    /// Whether somebody waits for the answer: a rejection nobody hears of is also an
    /// `order_rejected` event.
    pub acknowledged: bool,
}

impl Received<'_> {
    /// Puts the revolutions of the telegraph position (if one was ordered) on the ship's
    /// engine into the order; the order is left as it came if that cannot be done.
    pub fn resolve_telegraph(&mut self, roster: &Roster) -> Result<(), ApiError> {
        let Some(t) = self.telegraph else {
            return Ok(());
        };
        let model = roster
            .planned(self.id)
            .ok_or_else(|| ApiError::unknown_ship(self.id))?;
        self.order.rps = Some(telegraph_rps(model, t)?);
        Ok(())
    }

    /// Records the order as received between the ticks `ticks`, at sim time
    /// `sim_time_s`: accepted for the next tick if `checked` is `Ok` (the tick is the
    /// answer), or rejected with its error.
    pub fn record(
        &self,
        checked: Result<(), ApiError>,
        ticks: Ticks,
        sim_time_s: f64,
        outbox: &mut Outbox,
    ) -> Result<u64, ApiError> {
        let applied_tick = ticks.next;
        let record = HelmRecord {
            id: self.id.to_owned(),
            source: self.source,
            order: self.order,
            telegraph: self.telegraph,
            accepted: checked.is_ok(),
            error: checked.as_ref().err().map(|e| e.body.error.clone()),
            received_tick: ticks.current,
            applied_tick: checked.is_ok().then_some(applied_tick),
            sim_time_s,
            wall_time_unix_ms: unix_ms_now(),
        };
        outbox.order(record, applied_tick, self.acknowledged);
        checked.map(|()| applied_tick)
    }

    /// The acknowledgement of the accepted order, for tick `applied_tick`: the command as
    /// accepted (with the autopilot's heading, if it engages one).
    pub fn ack(&self, heading_deg: Option<f64>, applied_tick: u64) -> HelmAck {
        HelmAck {
            id: self.id.to_owned(),
            order: HelmCommand {
                heading_deg,
                telegraph: self.telegraph,
                ..self.order.into()
            },
            applied_tick,
        }
    }
}

/// A helm order for ship `id` of `roster`: a ship that takes orders, values within its
/// model's limits.
pub(super) fn check_helm_order(
    roster: &Roster,
    id: &str,
    order: &HelmOrder,
) -> Result<(), ApiError> {
    let model = roster
        .planned(id)
        .ok_or_else(|| ApiError::unknown_ship(id))?;
    if roster.is_frozen(id) {
        return Err(ApiError::new(
            409,
            "ship_frozen",
            format!(
                "ship {id:?} is frozen (its physics produced a non-finite state) and \
                 takes no more orders"
            ),
            None,
        ));
    }
    check_helm(order, model)
}

/// An autopilot order for ship `id` of `roster`: a ship that takes orders, revolutions
/// (if given) within the engine's range. The heading was checked at the request
/// boundary ([`AutopilotHeading`](crate::sim::request::validate::AutopilotHeading)).
pub(super) fn check_autopilot(roster: &Roster, id: &str, rps: Option<f64>) -> Result<(), ApiError> {
    let model = roster
        .planned(id)
        .ok_or_else(|| ApiError::unknown_ship(id))?;
    if let Some(rps) = rps {
        check_helm(
            &HelmOrder {
                rudder_deg: None,
                rps: Some(rps),
            },
            model,
        )?;
    }
    if roster.is_frozen(id) {
        return Err(ApiError::new(
            409,
            "ship_frozen",
            format!("ship {id:?} is frozen and takes no more orders"),
            None,
        ));
    }
    Ok(())
}
