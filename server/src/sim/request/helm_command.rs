//! A helm command as every transport hands it to the tick loop.
//!
//! The same body — `{"rudder_deg", "rps"}` for the helm, or `{"heading_deg", "rps"?}` for
//! the heading-hold autopilot — arrives over HTTP and Zenoh, so the rule that turns it
//! into a [`Request`] lives here once: a rudder order and a heading exclude each other (a
//! rudder order disengages the autopilot), and so do a telegraph position and `rps`.
//! The autopilot's heading is checked here too, and only here: an [`AutopilotHeading`]
//! can only be made in [0, 360), so the session takes it as given. Anything that needs
//! the ship (its limits, whether it exists) is the session's to check.

use client_proto::{HelmAck, HelmCommand, HelmOrder, OrderSource};

use crate::error::ApiError;
use crate::sim::request::messages::{Reply, Request};
use crate::sim::request::validate::AutopilotHeading;

/// The request for `command` on ship `id`.
pub fn helm_request(
    id: String,
    command: HelmCommand,
    source: OrderSource,
    reply: Option<Reply<HelmAck>>,
) -> Result<Request, ApiError> {
    // A value that is wrong by itself is named before a combination that is: a heading
    // outside [0, 360) whatever else the order holds.
    let heading = command.heading_deg.map(AutopilotHeading::new).transpose()?;
    if command.telegraph.is_some() && command.rps.is_some() {
        return Err(ApiError::new(
            422,
            "invalid_field",
            "`telegraph` and `rps` exclude each other: a telegraph position stands for its \
             revolutions",
            Some("telegraph"),
        ));
    }
    let telegraph = command.telegraph;
    match heading {
        Some(heading) => {
            if command.rudder_deg.is_some() {
                return Err(ApiError::new(
                    422,
                    "invalid_field",
                    "`rudder_deg` and `heading_deg` exclude each other: a rudder order \
                     disengages the autopilot",
                    Some("rudder_deg"),
                ));
            }
            Ok(Request::Autopilot {
                id,
                heading,
                rps: command.rps,
                telegraph,
                source,
                reply,
            })
        }
        None => Ok(Request::Helm {
            id,
            order: HelmOrder {
                rudder_deg: command.rudder_deg,
                rps: command.rps,
            },
            telegraph,
            source,
            reply,
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_heading_engages_the_autopilot_and_excludes_a_rudder_order() {
        let heading = HelmCommand {
            heading_deg: Some(90.0),
            rps: Some(1.5),
            ..HelmCommand::default()
        };
        let req = helm_request("a".into(), heading, OrderSource::Zenoh, None).unwrap();
        assert!(matches!(
            req,
            Request::Autopilot { heading, rps: Some(r), .. } if heading.deg() == 90.0 && r == 1.5
        ));
        let both = HelmCommand {
            rudder_deg: Some(5.0),
            ..heading
        };
        let e = helm_request("a".into(), both, OrderSource::Zenoh, None).unwrap_err();
        assert_eq!(
            (e.status, e.body.error.field.as_deref()),
            (422, Some("rudder_deg"))
        );
        let rudder = HelmCommand {
            rudder_deg: Some(-10.0),
            ..HelmCommand::default()
        };
        let req = helm_request("a".into(), rudder, OrderSource::Zenoh, None).unwrap();
        assert!(matches!(req, Request::Helm { order, .. } if order.rudder_deg == Some(-10.0)));
    }
}
