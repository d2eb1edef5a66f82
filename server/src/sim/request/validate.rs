//! The rules every order and every new ship must pass, whichever transport brought them.
//!
//! These checks are pure: they look at the request and the ship's model and nothing
//! else, so HTTP, Zenoh and the configured initial fleet all get the same answer and the
//! same error body. Checks against the session (unknown or duplicate ids, the fleet size)
//! are made by the session itself.

use client_proto::{CreateShip, HelmOrder};

use crate::error::ApiError;
use crate::physics::ShipModel;

/// How much faster than its full-ahead steady speed a new ship may be started: a margin
/// for a ship already running down from a higher speed, not a licence for absurd values.
pub const START_SPEED_MARGIN: f64 = 1.5;

fn out_of_range(field: &str, message: String) -> ApiError {
    ApiError::new(422, "out_of_range", message, Some(field))
}

/// A helm order for a ship of `model`.
pub fn check_helm(order: &HelmOrder, model: &ShipModel) -> Result<(), ApiError> {
    if order.rudder_deg.is_none() && order.rps.is_none() {
        return Err(ApiError::new(
            422,
            "empty_order",
            "a helm order needs `rudder_deg`, `rps` or both",
            None,
        ));
    }
    if let Some(rudder) = order.rudder_deg {
        check_rudder(rudder, model)?;
    }
    if let Some(rps) = order.rps {
        check_rps(rps, model)?;
    }
    Ok(())
}

fn check_rudder(rudder_deg: f64, model: &ShipModel) -> Result<(), ApiError> {
    let max = model.spec.limits.max_rudder_deg;
    if !(rudder_deg.is_finite() && rudder_deg.abs() <= max) {
        return Err(out_of_range(
            "rudder_deg",
            format!(
                "rudder_deg = {rudder_deg} is beyond the {} rudder limit of ±{max}°",
                model.id()
            ),
        ));
    }
    Ok(())
}

fn check_rps(rps: f64, model: &ShipModel) -> Result<(), ApiError> {
    let limits = &model.spec.limits;
    if !(rps.is_finite() && rps >= limits.rps_max_astern && rps <= limits.rps_max_ahead) {
        return Err(out_of_range(
            "rps",
            format!(
                "rps = {rps} is outside the {} engine's range [{}, {}]",
                model.id(),
                limits.rps_max_astern,
                limits.rps_max_ahead
            ),
        ));
    }
    Ok(())
}

/// The heading an autopilot order sets, degrees true: in [0, 360), or it cannot be
/// made. The one check of it, wherever the order comes from (a transport's helm body in
/// [`helm_request`](super::helm_command::helm_request), a recording through
/// `Session::engage`): the session takes the value as checked. Its refusal is the one a
/// helm body has always had (422 `invalid_field`, field `heading_deg`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AutopilotHeading(f64);

impl AutopilotHeading {
    /// `heading_deg` if it is in [0, 360) (not NaN); a 422 naming `heading_deg` if not.
    pub fn new(heading_deg: f64) -> Result<Self, ApiError> {
        if !(0.0..360.0).contains(&heading_deg) {
            return Err(ApiError::new(
                422,
                "invalid_field",
                format!("heading_deg = {heading_deg} must be in [0, 360)"),
                Some("heading_deg"),
            ));
        }
        Ok(AutopilotHeading(heading_deg))
    }

    /// The heading, degrees true.
    pub fn deg(self) -> f64 {
        self.0
    }
}

/// A ship id chosen by the client.
pub fn check_ship_id(id: &str) -> Result<(), ApiError> {
    if !client_proto::is_valid_ship_id(id) {
        return Err(ApiError::new(
            422,
            "invalid_id",
            format!("ship id {id:?} must match [A-Za-z0-9_-]{{1,64}}"),
            Some("id"),
        ));
    }
    Ok(())
}

/// The initial values of a new ship of `model`, whose full-ahead steady speed is
/// `full_ahead_speed_mps`.
pub fn check_create(
    req: &CreateShip,
    model: &ShipModel,
    full_ahead_speed_mps: f64,
) -> Result<(), ApiError> {
    if let Some(lat) = req.lat_deg {
        if !(lat.is_finite() && (-90.0..=90.0).contains(&lat)) {
            return Err(out_of_range(
                "lat_deg",
                format!("lat_deg = {lat} must be in [-90, 90]"),
            ));
        }
    }
    if let Some(lon) = req.lon_deg {
        if !(lon.is_finite() && (-180.0..=180.0).contains(&lon)) {
            return Err(out_of_range(
                "lon_deg",
                format!("lon_deg = {lon} must be in [-180, 180]"),
            ));
        }
    }
    if let Some(heading) = req.heading_deg {
        if !(heading.is_finite() && (0.0..360.0).contains(&heading)) {
            return Err(out_of_range(
                "heading_deg",
                format!("heading_deg = {heading} must be in [0, 360)"),
            ));
        }
    }
    if let Some(speed) = req.speed_mps {
        let max = full_ahead_speed_mps * START_SPEED_MARGIN;
        if !(speed.is_finite() && speed >= 0.0 && speed <= max) {
            return Err(out_of_range(
                "speed_mps",
                format!(
                    "speed_mps = {speed} must be in [0, {max:.2}] for {} \
                     ({START_SPEED_MARGIN} × its full-ahead speed)",
                    model.id()
                ),
            ));
        }
    }
    if let Some(rps) = req.rps {
        check_rps(rps, model)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ships::ShipRegistry;

    fn kvlcc2() -> std::sync::Arc<ShipModel> {
        ShipRegistry::builtin().get("kvlcc2").unwrap()
    }

    fn field(e: ApiError) -> (u16, String, Option<String>) {
        (e.status, e.body.error.code, e.body.error.field)
    }

    #[test]
    fn helm_limits() {
        let m = kvlcc2();
        let order = |rudder_deg, rps| HelmOrder { rudder_deg, rps };
        assert!(check_helm(&order(Some(35.0), None), &m).is_ok());
        assert!(check_helm(&order(Some(-35.0), Some(-2.22)), &m).is_ok());
        assert!(check_helm(&order(None, Some(2.96)), &m).is_ok());
        let rudder = Some("rudder_deg".to_owned());
        assert_eq!(
            field(check_helm(&order(Some(35.1), None), &m).unwrap_err()),
            (422, "out_of_range".into(), rudder.clone())
        );
        assert_eq!(
            field(check_helm(&order(Some(f64::NAN), None), &m).unwrap_err()),
            (422, "out_of_range".into(), rudder)
        );
        let rps = Some("rps".to_owned());
        assert_eq!(
            field(check_helm(&order(Some(0.0), Some(3.0)), &m).unwrap_err()).2,
            rps
        );
        assert_eq!(
            field(check_helm(&order(None, Some(-2.3)), &m).unwrap_err()).2,
            rps
        );
        assert_eq!(
            field(check_helm(&order(None, Some(f64::INFINITY)), &m).unwrap_err()).2,
            rps
        );
        assert_eq!(
            field(check_helm(&order(None, None), &m).unwrap_err()),
            (422, "empty_order".into(), None)
        );
    }

    #[test]
    fn ids() {
        assert!(check_ship_id("own-ship_1").is_ok());
        let e = check_ship_id("no spaces").unwrap_err();
        assert_eq!(field(e), (422, "invalid_id".into(), Some("id".into())));
        assert!(check_ship_id("").is_err());
        assert!(check_ship_id(&"x".repeat(65)).is_err());
    }

    #[test]
    fn create_values() {
        let m = kvlcc2();
        let ok = CreateShip {
            model: "kvlcc2".into(),
            lat_deg: Some(-90.0),
            lon_deg: Some(180.0),
            heading_deg: Some(359.9),
            speed_mps: Some(10.0),
            rps: Some(-2.0),
            ..Default::default()
        };
        assert!(check_create(&ok, &m, 9.0).is_ok());
        let bad = |f: fn(&mut CreateShip)| {
            let mut r = ok.clone();
            f(&mut r);
            field(check_create(&r, &m, 9.0).unwrap_err()).2.unwrap()
        };
        assert_eq!(bad(|r| r.lat_deg = Some(90.5)), "lat_deg");
        assert_eq!(bad(|r| r.lon_deg = Some(-180.1)), "lon_deg");
        assert_eq!(bad(|r| r.heading_deg = Some(360.0)), "heading_deg");
        assert_eq!(bad(|r| r.heading_deg = Some(-1.0)), "heading_deg");
        assert_eq!(bad(|r| r.speed_mps = Some(-0.1)), "speed_mps");
        assert_eq!(bad(|r| r.speed_mps = Some(13.6)), "speed_mps");
        assert_eq!(bad(|r| r.speed_mps = Some(f64::NAN)), "speed_mps");
        assert_eq!(bad(|r| r.rps = Some(3.0)), "rps");
    }
}
