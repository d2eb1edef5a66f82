//! The comparison half of `replay --verify`: one tick's recorded states against the
//! re-simulated ones, field by field, f64s by their bit patterns.
//!
//! Apart from the re-simulation so that what counts as "the same" (every field but the
//! wall clock, bits not values, presence both ways) is in one short file.

use std::collections::BTreeMap;

use client_proto::ShipState;

use super::Difference;

pub(super) fn compare_tick(
    tick: u64,
    expected: &BTreeMap<&str, &ShipState>,
    produced: &BTreeMap<&str, &ShipState>,
) -> Option<Difference> {
    let missing = |ship: &str, recorded: &str, resimulated: &str| Difference {
        tick,
        ship: ship.to_owned(),
        field: "presence".into(),
        recorded: recorded.into(),
        resimulated: resimulated.into(),
    };
    for (id, want) in expected {
        let Some(got) = produced.get(id) else {
            return Some(missing(id, "present", "absent"));
        };
        if let Some((field, a, b)) = first_field_difference(want, got) {
            return Some(Difference {
                tick,
                ship: (*id).to_owned(),
                field: field.into(),
                recorded: a,
                resimulated: b,
            });
        }
    }
    produced
        .keys()
        .find(|id| !expected.contains_key(*id))
        .map(|id| missing(id, "absent", "present"))
}

/// The first field in which two states differ, f64s compared by their bits; the wall
/// clock is not part of the simulation and is skipped.
pub fn first_field_difference(
    a: &ShipState,
    b: &ShipState,
) -> Option<(&'static str, String, String)> {
    let floats = [
        ("sim_time_s", a.sim_time_s, b.sim_time_s),
        ("lat_deg", a.lat_deg, b.lat_deg),
        ("lon_deg", a.lon_deg, b.lon_deg),
        ("x_m", a.x_m, b.x_m),
        ("y_m", a.y_m, b.y_m),
        ("heading_deg", a.heading_deg, b.heading_deg),
        ("u_mps", a.u_mps, b.u_mps),
        ("v_mps", a.v_mps, b.v_mps),
        ("r_degps", a.r_degps, b.r_degps),
        ("speed_mps", a.speed_mps, b.speed_mps),
        ("sog_kn", a.sog_kn, b.sog_kn),
        ("cog_deg", a.cog_deg, b.cog_deg),
        ("drift_deg", a.drift_deg, b.drift_deg),
        ("stw_kn", a.stw_kn, b.stw_kn),
        (
            "apparent_wind_speed_mps",
            a.apparent_wind_speed_mps,
            b.apparent_wind_speed_mps,
        ),
        (
            "apparent_wind_angle_deg",
            a.apparent_wind_angle_deg,
            b.apparent_wind_angle_deg,
        ),
        ("rudder_deg", a.rudder_deg, b.rudder_deg),
        ("rudder_order_deg", a.rudder_order_deg, b.rudder_order_deg),
        ("rps", a.rps, b.rps),
        ("rps_order", a.rps_order, b.rps_order),
    ];
    let show = |x: f64| format!("{x:?} (0x{:016x})", x.to_bits());
    if a.model != b.model {
        return Some(("model", a.model.clone(), b.model.clone()));
    }
    if a.seq != b.seq {
        return Some(("seq", a.seq.to_string(), b.seq.to_string()));
    }
    if a.status != b.status {
        return Some((
            "status",
            format!("{:?}", a.status),
            format!("{:?}", b.status),
        ));
    }
    floats
        .into_iter()
        .find(|(_, x, y)| x.to_bits() != y.to_bits())
        .map(|(field, x, y)| (field, show(x), show(y)))
}
