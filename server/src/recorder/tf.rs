//! `/tf`: one `foxglove.FrameTransforms` per tick placing every ship in the world frame.
//!
//! Foxglove's 3D panel is right-handed and z-up, so the world frame is the session plane
//! (WGS-84 azimuthal-equidistant about the session origin) as East-North-Up: x east
//! (`y_m`), y north (`x_m`). Each ship's frame,
//! `ship/{id}`, has x forward and y to port, so its yaw is π/2 − heading. One message for
//! the whole fleet keeps the channel count independent of the fleet size; the hulls on
//! `/scene` are drawn in these frames.

use client_proto::ShipState;
use serde::{Serialize, Serializer};

use super::foxglove::Time;
use super::json_seq::Seq;

/// The parent of every ship frame.
pub const WORLD_FRAME: &str = "world";

/// `ship/{id}`, written without building the string.
pub struct ShipFrame<'a>(pub &'a str);

impl Serialize for ShipFrame<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(&format_args!("ship/{}", self.0))
    }
}

/// The frame id of ship `id`.
pub fn ship_frame(id: &str) -> String {
    format!("ship/{id}")
}

#[derive(Serialize)]
pub struct Vector3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

#[derive(Serialize)]
pub struct Quaternion {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}

impl Quaternion {
    pub const IDENTITY: Quaternion = Quaternion {
        x: 0.0,
        y: 0.0,
        z: 0.0,
        w: 1.0,
    };

    /// A rotation by `yaw_rad` about z.
    pub fn yaw(yaw_rad: f64) -> Self {
        let (sin, cos) = libm::sincos(yaw_rad / 2.0);
        Quaternion {
            x: 0.0,
            y: 0.0,
            z: sin,
            w: cos,
        }
    }
}

#[derive(Serialize)]
struct FrameTransform<'a> {
    timestamp: Time,
    parent_frame_id: &'static str,
    child_frame_id: ShipFrame<'a>,
    translation: Vector3,
    rotation: Quaternion,
}

fn transform(state: &ShipState, log_time_ns: u64) -> FrameTransform<'_> {
    FrameTransform {
        timestamp: Time::from_ns(log_time_ns),
        parent_frame_id: WORLD_FRAME,
        child_frame_id: ShipFrame(&state.id),
        translation: Vector3 {
            x: state.y_m,
            y: state.x_m,
            z: 0.0,
        },
        rotation: Quaternion::yaw(std::f64::consts::FRAC_PI_2 - state.heading_deg.to_radians()),
    }
}

/// `foxglove.FrameTransforms` for the ships of a tick: all of them, or those at `only`.
pub struct FrameTransforms<'a> {
    pub states: &'a [ShipState],
    /// Indices into `states` of the ships to place (`None`: every ship).
    pub only: Option<&'a [usize]>,
    pub log_time_ns: u64,
}

impl Serialize for FrameTransforms<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let t = self.log_time_ns;
        let mut message = serializer.serialize_struct("FrameTransforms", 1)?;
        match self.only {
            None => {
                let transforms = self.states.iter().map(|s| transform(s, t));
                message.serialize_field("transforms", &Seq::new(transforms))?;
            }
            Some(only) => {
                let transforms = only.iter().map(|&i| transform(&self.states[i], t));
                message.serialize_field("transforms", &Seq::new(transforms))?;
            }
        }
        message.end()
    }
}

#[cfg(test)]
mod tests {
    use serde_json::Value;

    use super::*;
    use crate::recorder::foxglove::tests::state;

    #[test]
    fn heading_east_is_yaw_zero() {
        let mut s = state("a", 35.0, 139.0);
        s.heading_deg = 90.0;
        s.x_m = 10.0;
        s.y_m = 20.0;
        let v: Value = serde_json::to_value(FrameTransforms {
            states: std::slice::from_ref(&s),
            only: None,
            log_time_ns: 2_000_000_001,
        })
        .unwrap();
        let t = &v["transforms"][0];
        assert_eq!(t["parent_frame_id"], "world");
        assert_eq!(t["child_frame_id"], "ship/a");
        assert_eq!(
            (
                t["translation"]["x"].as_f64(),
                t["translation"]["y"].as_f64()
            ),
            (Some(20.0), Some(10.0))
        );
        assert!(t["rotation"]["z"].as_f64().unwrap().abs() < 1e-12);
        assert!((t["rotation"]["w"].as_f64().unwrap() - 1.0).abs() < 1e-12);
        assert_eq!(t["timestamp"]["nsec"], 1);
    }

    #[test]
    fn heading_north_is_yaw_a_quarter_turn() {
        let s = state("b", 35.0, 139.0);
        let mut s = s;
        s.heading_deg = 0.0;
        let v: Value = serde_json::to_value(FrameTransforms {
            states: std::slice::from_ref(&s),
            only: None,
            log_time_ns: 0,
        })
        .unwrap();
        let q = &v["transforms"][0]["rotation"];
        let half = std::f64::consts::FRAC_PI_4;
        assert!((q["z"].as_f64().unwrap() - half.sin()).abs() < 1e-12);
        assert!((q["w"].as_f64().unwrap() - half.cos()).abs() < 1e-12);
    }
}
