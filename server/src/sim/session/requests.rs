//! Taking a request: which of the session's methods answers each kind of [`Request`] a
//! transport sends, and how the answer goes back.
//!
//! This is only the switchboard, kept apart so that `session.rs` reads as the cycle
//! itself. It calls the session's own methods and never reaches into its parts, so a
//! request from a transport is checked by the same method a scenario, a replay or a test
//! calls.

use super::Session;
use crate::sim::request::messages::Request;

/// Answers a request from a transport.
pub(super) fn answer(session: &mut Session, req: Request) {
    match req {
        Request::CreateShip { req, author, reply } => {
            let _ = reply.send(session.create_by(req, &author));
        }
        Request::RemoveShip { id, author, reply } => {
            let _ = reply.send(session.remove_by(&id, &author));
        }
        Request::Helm {
            id,
            order,
            telegraph,
            source,
            reply,
        } => {
            let acknowledged = reply.is_some();
            let result = session.helm_with(&id, order, telegraph, source, acknowledged);
            if let Some(reply) = reply {
                let _ = reply.send(result);
            }
        }
        Request::SetEnvironment {
            environment,
            source,
            author,
            reply,
        } => {
            let result = crate::sim::wire::environment_spec(&environment)
                .and_then(|spec| session.set_environment_by(spec, &author));
            if let Err(e) = &result {
                tracing::warn!(?source, error = %e.body.error.message, "environment rejected");
            }
            if let Some(reply) = reply {
                let _ = reply.send(result);
            }
        }
        Request::Sim {
            update,
            author,
            reply,
        } => {
            let result = match update {
                None => Ok(session.sim_status()),
                Some(update) => session.update_clock(&update, &author),
            };
            let _ = reply.send(result);
        }
        Request::ScheduledClockChange { change } => session.schedule_clock_change(change),
        Request::PlaceShip {
            id,
            place,
            author,
            reply,
        } => {
            let _ = reply.send(session.place(id, place, author));
        }
        Request::Autopilot {
            id,
            heading,
            rps,
            telegraph,
            source,
            reply,
        } => {
            let acknowledged = reply.is_some();
            let result = session.engage_with(&id, heading, rps, telegraph, source, acknowledged);
            if let Some(reply) = reply {
                let _ = reply.send(result);
            }
        }
        Request::StartManoeuvre {
            id,
            spec,
            author,
            reply,
        } => {
            let _ = reply.send(session.start_manoeuvre(&id, spec, &author));
        }
        Request::Manoeuvre {
            id,
            mid,
            cancel,
            reply,
        } => {
            let _ = reply.send(session.manoeuvre(&id, &mid, cancel));
        }
        Request::SetChart {
            chart,
            author,
            reply,
        } => {
            let _ = reply.send(Ok(session.set_chart_by(chart, &author)));
        }
    }
}
