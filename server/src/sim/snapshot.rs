//! From the physics state of a ship to the [`client_proto::ShipState`] clients receive.
//!
//! The physics keeps what it integrates (unwrapped heading in radians, body-axis
//! velocities through the water, positions in the local plane). The wire message is what
//! a bridge displays: wrapped heading, speeds through the water and over the ground,
//! course and drift in degrees, and the geodetic position.
//!
//! Every value here is recorded and compared bit for bit by `replay --verify`, so the
//! trigonometry is `libm`'s, never the platform's (glibc picks FMA variants by CPU).

use client_proto::{AutopilotStatus, ShipState, ShipStatus};

use super::geo::{wrap_360, SessionPlane};
use crate::physics::{self, kinematics, Environment};

const MPS_PER_KNOT: f64 = 1852.0 / 3600.0;

/// Below this ground speed the course is undefined; the heading is reported instead of
/// whatever direction rounding noise points in.
const COURSE_MIN_SPEED_MPS: f64 = 1e-6;

/// Which ship and when: everything the message holds besides the physics.
pub struct Stamp<'a> {
    pub id: &'a str,
    pub model: &'a str,
    pub tick: u64,
    pub seq: u64,
    pub sim_time_s: f64,
    pub wall_time_unix_ms: u64,
    pub status: ShipStatus,
}

/// The orders in force, as the bridge gave them (degrees, so that an order of 10° reads
/// back as exactly 10, not as its round trip through radians).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Orders {
    pub rudder_deg: f64,
    pub rps: f64,
}

/// The wire state of a ship.
pub fn ship_state(
    stamp: Stamp<'_>,
    s: &physics::ShipState,
    orders: &Orders,
    env: &Environment,
    plane: &SessionPlane,
) -> ShipState {
    let (id, model) = (stamp.id.to_owned(), stamp.model.to_owned());
    with_names(stamp, s, orders, env, plane, id, model)
}

/// [`ship_state`] written over `slot`, a state of an earlier frame: the id and the model
/// are copied into its strings (not at all when they are the same, as they are for a
/// fleet remade every tick in the same order), so that a frame of 20 000 ships costs no
/// allocation and no free a ship (`docs/performance.md`, session 17). `names_in_place`:
/// the slot is known to hold this ship's id and model already (a frame of the same
/// ships in the same order), and they are kept without being compared.
pub fn ship_state_into(
    stamp: Stamp<'_>,
    s: &physics::ShipState,
    orders: &Orders,
    env: &Environment,
    plane: &SessionPlane,
    names_in_place: bool,
    slot: &mut ShipState,
) {
    let (mut id, mut model) = (
        std::mem::take(&mut slot.id),
        std::mem::take(&mut slot.model),
    );
    if !names_in_place {
        id = refill(id, stamp.id);
        model = refill(model, stamp.model);
    }
    debug_assert!(id == stamp.id && model == stamp.model, "names in place");
    *slot = with_names(stamp, s, orders, env, plane, id, model);
}

/// `text` in `buffer`'s allocation.
fn refill(mut buffer: String, text: &str) -> String {
    if buffer != text {
        buffer.clear();
        buffer.push_str(text);
    }
    buffer
}

fn with_names(
    stamp: Stamp<'_>,
    s: &physics::ShipState,
    orders: &Orders,
    env: &Environment,
    plane: &SessionPlane,
    id: String,
    model: String,
) -> ShipState {
    let (sin_psi, cos_psi) = libm::sincos(s.psi_rad);
    let ground_north = s.u_mps * cos_psi - s.v_mps * sin_psi + env.current_north_mps;
    let ground_east = s.u_mps * sin_psi + s.v_mps * cos_psi + env.current_east_mps;
    let sog_mps = libm::hypot(ground_north, ground_east);
    let heading_deg = wrap_360(s.psi_rad.to_degrees());
    let cog_deg = if sog_mps < COURSE_MIN_SPEED_MPS {
        heading_deg
    } else {
        wrap_360(libm::atan2(ground_east, ground_north).to_degrees())
    };
    let (lat_deg, lon_deg) = plane.to_geodetic(s.x_m, s.y_m);
    // The apparent wind: the true wind less the ship's ground velocity, in body axes.
    let air_n = env.wind_north_mps - ground_north;
    let air_e = env.wind_east_mps - ground_east;
    let air_x = air_n * cos_psi + air_e * sin_psi;
    let air_y = -air_n * sin_psi + air_e * cos_psi;
    let apparent_speed = libm::hypot(air_x, air_y);
    let apparent = if apparent_speed < COURSE_MIN_SPEED_MPS {
        (0.0, 0.0)
    } else {
        // The air moving aft comes from ahead; moving to port, from starboard.
        (
            apparent_speed,
            libm::atan2(-air_y, -air_x).to_degrees() + 0.0,
        )
    };
    ShipState {
        id,
        model,
        tick: stamp.tick,
        seq: stamp.seq,
        sim_time_s: stamp.sim_time_s,
        wall_time_unix_ms: stamp.wall_time_unix_ms,
        lat_deg,
        lon_deg,
        x_m: s.x_m,
        y_m: s.y_m,
        heading_deg,
        u_mps: s.u_mps,
        v_mps: s.v_mps,
        r_degps: s.r_radps.to_degrees(),
        speed_mps: s.speed_mps(),
        sog_kn: sog_mps / MPS_PER_KNOT,
        cog_deg,
        // + 0.0 turns the −0 of a ship with no sway into a plain 0 on the wire.
        drift_deg: kinematics::drift_angle(s.u_mps, s.v_mps).to_degrees() + 0.0,
        stw_kn: s.speed_mps() / MPS_PER_KNOT,
        apparent_wind_speed_mps: apparent.0,
        apparent_wind_angle_deg: apparent.1,
        rudder_deg: s.rudder_rad.to_degrees(),
        rudder_order_deg: orders.rudder_deg,
        rps: s.rps,
        rps_order: orders.rps,
        status: stamp.status,
        // The session fills it in: the autopilot is not part of the physics.
        autopilot: AutopilotStatus::default(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stamp() -> Stamp<'static> {
        Stamp {
            id: "a",
            model: "kvlcc2",
            tick: 3,
            seq: 1,
            sim_time_s: 0.3,
            wall_time_unix_ms: 42,
            status: ShipStatus::Ok,
        }
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-9
    }

    #[test]
    fn heading_east_with_sway_and_current() {
        let s = physics::ShipState {
            x_m: 100.0,
            y_m: -50.0,
            psi_rad: (450.0f64).to_radians(), // unwrapped: 1¼ turns
            u_mps: 4.0,
            v_mps: -3.0, // moving to port of the heading, i.e. northward
            r_radps: 0.01,
            rudder_rad: (-10.0f64).to_radians(),
            rps: 1.5,
            engine: None,
        };
        let orders = Orders {
            rudder_deg: -20.0,
            rps: 2.0,
        };
        let env = Environment {
            current_north_mps: 0.0,
            current_east_mps: 1.0,
            ..Environment::CALM
        };
        let plane = SessionPlane::new(35.4, 139.8);
        let m = ship_state(stamp(), &s, &orders, &env, &plane);
        assert!(close(m.heading_deg, 90.0));
        assert!(close(m.speed_mps, 5.0));
        // atan2(3, 4): the ship moves 36.87° to port of its heading.
        assert!(close(m.drift_deg, 36.869_897_645_844_02));
        // Ground velocity: 3 m/s north (sway), 4 + 1 m/s east (surge + current).
        assert!(close(m.sog_kn, 34f64.sqrt() / MPS_PER_KNOT));
        assert!(close(m.cog_deg, 5f64.atan2(3.0).to_degrees()));
        assert!(close(m.r_degps, 0.01f64.to_degrees()));
        assert!(close(m.rudder_deg, -10.0) && m.rudder_order_deg == -20.0);
        assert_eq!((m.rps, m.rps_order), (1.5, 2.0));
        assert_eq!((m.x_m, m.y_m), (100.0, -50.0));
        assert!(m.lat_deg > 35.4 && m.lon_deg < 139.8);
        assert_eq!((m.tick, m.seq, m.wall_time_unix_ms), (3, 1, 42));
    }

    #[test]
    fn at_rest_the_course_is_the_heading() {
        let s = physics::ShipState {
            psi_rad: (200.0f64).to_radians(),
            ..Default::default()
        };
        let plane = SessionPlane::new(0.0, 0.0);
        let m = ship_state(stamp(), &s, &Orders::default(), &Environment::CALM, &plane);
        assert!(close(m.cog_deg, 200.0));
        assert_eq!(m.sog_kn, 0.0);
        assert_eq!(m.apparent_wind_speed_mps, 0.0);
        assert_eq!(m.drift_deg.to_bits(), 0.0f64.to_bits());
    }
}
