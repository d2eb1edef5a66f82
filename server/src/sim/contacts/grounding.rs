//! Groundings: the bottom under the hull, or land under its outline.
//!
//! The depth is read at the ship's position. The under-keel clearance is
//! depth − draught − squat, squat by Barrass's screening formula for open water,
//! S_max = C_B · V_k² / 100 m (V_k the speed through the water in knots, C_B the block
//! coefficient ∇ / (L B T)); Barrass, *Ship Squat* (1979) and *Ship Design and
//! Performance for Masters and Mates* (2004), as transcribed in the `pyCoastal` channel
//! module. A clearance below zero is a grounding; so is any point of the hull outline
//! (the model's length × beam rectangle, the one `/scene` draws) on land.

use serde_json::json;

use super::{collision::outline, event};
use crate::chart::{Chart, Depth};
use crate::physics::{spec::Family, ShipModel, ShipState};
use client_proto::ShipEventKind;

const MPS_PER_KNOT: f64 = 1852.0 / 3600.0;

/// The block coefficient C_B = ∇ / (L B T): the MMG standard models give ∇; the paper's
/// non-dimensional mass is m' = m / (½ ρ L² T), so ∇ = m' · ½ L² T.
pub fn block_coefficient(model: &ShipModel) -> f64 {
    let p = &model.spec.particulars;
    displacement_m3(model) / (p.length_m * p.beam_m * p.draught_m)
}

/// The displaced volume ∇, m³ (see [`block_coefficient`]).
fn displacement_m3(model: &ShipModel) -> f64 {
    let p = &model.spec.particulars;
    match &model.spec.hydro {
        Family::MmgStandard(c) => c.displacement_m3,
        Family::Paper(c) => c.m * 0.5 * p.length_m * p.length_m * p.draught_m,
    }
}

/// The constants of a model that [`check`] asks for at every tick, worked out once per
/// model (the contacts keep the last model's at hand: a fleet's ships of one model sit
/// together): the draught, the two sides of the squat's quick test
/// ([`Hull::squat_certainly_within`]) with its margins, and the hull's half-diagonal
/// squared with a billionth to spare.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hull {
    draught_m: f64,
    length_m: f64,
    beam_m: f64,
    /// ∇ (1 + 10⁻⁹).
    squat_volume: f64,
    /// 100 (1852 / 3600)² L B T (1 − 10⁻⁹).
    squat_room: f64,
    /// (L² + B²) / 4 (1 + 10⁻⁹).
    half_diagonal2: f64,
}

impl Hull {
    pub fn of(model: &ShipModel) -> Hull {
        let p = &model.spec.particulars;
        let knot2_100 = 100.0 * MPS_PER_KNOT * MPS_PER_KNOT;
        Hull {
            draught_m: p.draught_m,
            length_m: p.length_m,
            beam_m: p.beam_m,
            squat_volume: displacement_m3(model) * (1.0 + 1e-9),
            squat_room: knot2_100 * p.length_m * p.beam_m * p.draught_m * (1.0 - 1e-9),
            half_diagonal2: 0.25 * (p.length_m * p.length_m + p.beam_m * p.beam_m) * (1.0 + 1e-9),
        }
    }

    /// Whether the squat C_B V_k² / 100 at speed² `speed2` is certainly less than
    /// `room_m` (the depth less the draught), by products alone: C_B V_k² / 100 < room ⟺
    /// ∇ v² < room · 100 (1852 / 3600)² L B T, all of it positive. A billionth either
    /// side covers the roundings of both forms (and of the constants, each a product of
    /// a few factors), so `true` means the exact clearance is not below zero either;
    /// `false` means "work it out".
    fn squat_certainly_within(&self, speed2: f64, room_m: f64) -> bool {
        room_m > 0.0 && self.squat_volume * speed2 < room_m * self.squat_room
    }
}

/// Barrass's open-water maximum squat, metres, at speed `speed_mps` through the water.
pub fn squat_m(model: &ShipModel, speed_mps: f64) -> f64 {
    barrass_squat_m(block_coefficient(model), speed_mps)
}

/// Barrass's open-water maximum squat C_B · V_k² / 100, metres.
pub fn barrass_squat_m(block_coefficient: f64, speed_mps: f64) -> f64 {
    let vk = speed_mps / MPS_PER_KNOT;
    block_coefficient * vk * vk / 100.0
}

/// Why and where a ship grounded.
pub struct Grounding {
    north_m: f64,
    east_m: f64,
    speed_mps: f64,
    depth_m: Option<f64>,
    ukc_m: Option<f64>,
    on_land: bool,
}

/// Whether ship `s` of `model` (whose constants are `hull`, [`Hull::of`]) grounds, with
/// `depth` the charted depth under it and `land_clear_m` a distance about it within
/// which the chart is certainly off land ([`crate::chart::ChartIndex::sound`]).
#[inline]
pub fn check(
    chart: &Chart,
    model: &ShipModel,
    hull: &Hull,
    s: &ShipState,
    (depth, land_clear_m): (Depth, f64),
) -> Option<Grounding> {
    // Every ship, every tick: no square root or division that the common case (afloat,
    // far from land) can do without.
    let speed2 = s.u_mps * s.u_mps + s.v_mps * s.v_mps;
    let base = || Grounding {
        north_m: s.x_m,
        east_m: s.y_m,
        speed_mps: libm::sqrt(speed2),
        depth_m: None,
        ukc_m: None,
        on_land: false,
    };
    match depth {
        Depth::Land => {
            return Some(Grounding {
                on_land: true,
                ..base()
            })
        }
        // Most ships have water to spare: no quotient for them.
        Depth::Charted(d) if hull.squat_certainly_within(speed2, d - hull.draught_m) => {}
        Depth::Charted(d) => {
            // Barrass's squat from the speed squared (C_B V_k² / 100).
            let squat = block_coefficient(model) * (speed2 / (MPS_PER_KNOT * MPS_PER_KNOT)) / 100.0;
            let ukc = d - model.spec.particulars.draught_m - squat;
            if ukc < 0.0 {
                return Some(Grounding {
                    depth_m: Some(d),
                    ukc_m: Some(ukc),
                    ..base()
                });
            }
        }
        Depth::Unknown => {}
    }
    // Far from land (most of the fleet) the depth's lookup said so: the hull fits in the
    // circle of its half-diagonal about its centre, with no sine or cosine of the heading
    // (compared squared, a billionth to spare for the roundings of the corners: no square
    // root either). Every point the walk below would test lies in that circle, off land,
    // so it would find none. The circle was (L + B) / 2 wide before, which bounds the
    // half-diagonal but by a beam's worth for a long ship (189 m for kvlcc2's 163 m), and
    // sent to the walk every hull whose clearance fell between the two.
    if land_clear_m >= 0.0 && hull.half_diagonal2 <= land_clear_m * land_clear_m {
        return None;
    }
    let corners = outline(s.x_m, s.y_m, s.psi_rad, hull.length_m, hull.beam_m);
    let step = (0.5 * hull.beam_m).max(1.0);
    chart
        .index
        .outline_on_land(&corners, step)
        .map(|at| Grounding {
            north_m: at[0],
            east_m: at[1],
            on_land: true,
            ..base()
        })
}

impl Grounding {
    pub fn event(&self, id: &str, tick: u64, sim_time_s: f64) -> client_proto::ShipEvent {
        let what = if self.on_land {
            "ran onto land".to_owned()
        } else {
            format!(
                "touched bottom (charted depth {:.1} m, under-keel clearance {:.2} m)",
                self.depth_m.unwrap_or(0.0),
                self.ukc_m.unwrap_or(0.0)
            )
        };
        event(
            id,
            ShipEventKind::Grounded,
            format!(
                "ship {id:?} {what} at {:.1} s, {:.2} m/s; held aground until re-placed",
                sim_time_s, self.speed_mps
            ),
            tick,
            json!({
                "x_m": self.north_m,
                "y_m": self.east_m,
                "sim_time_s": sim_time_s,
                "speed_mps": self.speed_mps,
                "on_land": self.on_land,
                "depth_m": self.depth_m,
                "ukc_m": self.ukc_m,
            }),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ships::ShipRegistry;

    /// The quick test never passes a ship whose exact clearance is below zero, and passes
    /// most of those with water to spare; near the boundary (within a few units in the
    /// last place) it leaves the answer to the exact form.
    #[test]
    fn the_squat_s_quick_test_is_never_wrong() {
        let registry = ShipRegistry::builtin();
        let (mut passed, mut afloat) = (0, 0);
        for id in ["kvlcc2", "esso-osaka", "kvlcc2-l7", "esso-osaka-3m"] {
            let model = registry.get(id).unwrap();
            let t = model.spec.particulars.draught_m;
            for k in 0..4_000 {
                let speed = k as f64 * 0.0031;
                let speed2 = speed * speed;
                let squat =
                    block_coefficient(&model) * (speed2 / (MPS_PER_KNOT * MPS_PER_KNOT)) / 100.0;
                // Depths about the grounding one: the draught plus the squat, a little
                // either side, and some with room.
                for depth in [
                    t + squat,
                    t + squat * (1.0 + 1e-15),
                    t + squat * (1.0 - 1e-15),
                    t + squat + 1e-9,
                    t + squat * 0.5,
                    t + squat * 2.0 + 0.01,
                    t + 10.0,
                ] {
                    let ukc = depth - t - squat;
                    let quick = Hull::of(&model).squat_certainly_within(speed2, depth - t);
                    assert!(!(quick && ukc < 0.0), "{id} {speed} {depth}");
                    // A centimetre to spare is always enough.
                    assert!(quick || ukc < 0.01, "{id} {speed} {depth}");
                    afloat += (ukc >= 0.0) as usize;
                    passed += quick as usize;
                }
            }
        }
        // (Of seven depths a speed, five are afloat and two have room.)
        assert!(passed * 5 > afloat * 2 - 50, "{passed} of {afloat}");
    }
}
