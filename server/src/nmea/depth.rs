//! Depth: `DPT`, the echo sounder, where the chart in force gives a depth.
//!
//! The sounder's transducer is taken at the keel, so `DPT` gives the water under the keel
//! with the draught as the offset (positive: transducer to waterline, IEC 61162-1), and
//! an ECDIS adds them for the depth below the surface. The clearance is the one the
//! groundings use (docs/charts.md): charted depth (tide included) − draught − squat, the
//! squat by Barrass's open-water formula at the ship's speed through the water. Off the
//! chart's depth areas, on land, or with no chart there is no sounding, and no sentence.

use client_proto::ShipState;

use super::fields::num;
use super::framing::parametric;

use crate::sim::contacts::barrass_squat_m;

/// `$--DPT`: water depth below the transducer (m, 0.1), offset (the draught), no range
/// scale, for a hull of `draught_m` and block coefficient `c_b`; `None` without a charted
/// depth here.
pub fn dpt(
    talker: &str,
    s: &ShipState,
    draught_m: f64,
    c_b: f64,
    charted_m: Option<f64>,
) -> Option<String> {
    let depth = charted_m?;
    let under_keel = depth - draught_m - barrass_squat_m(c_b, s.speed_mps);
    parametric(
        talker,
        "DPT",
        &[num(under_keel, 1), num(draught_m, 1), String::new()],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn under_the_keel_with_the_draught_as_offset() {
        let s = ShipState {
            speed_mps: 10.0 * 1852.0 / 3600.0,
            ..ShipState::at_rest("own", "kvlcc2")
        };
        // 50 m charted, 20.8 m draught, squat 0.81 × 10² / 100 = 0.81 m: 28.39 m.
        let line = dpt("SD", &s, 20.8, 0.81, Some(50.0)).unwrap();
        assert!(line.starts_with("$SDDPT,28.4,20.8,*"), "{line}");
        assert_eq!(dpt("SD", &s, 20.8, 0.81, None), None);
    }

    /// Through an output's encoder: DPT once a second where the chart gives a depth, never
    /// where it does not.
    #[test]
    fn an_output_sounds_only_over_charted_water() {
        use crate::nmea::encoder::{Encoder, Hull, Lookup};
        use crate::nmea::identity::ShipIdentity;
        use crate::nmea::plan::Plan;
        struct Chart(Option<f64>);
        impl Lookup for Chart {
            fn identity(&self, id: &str) -> ShipIdentity {
                ShipIdentity {
                    mmsi: 431_000_001,
                    name: id.to_owned(),
                    call_sign: String::new(),
                }
            }
            fn hull(&self, _: &str) -> Option<Hull> {
                Some(Hull {
                    length_overall_m: 320.0,
                    beam_m: 58.0,
                    draught_m: 20.8,
                    block_coefficient: 0.81,
                })
            }
            fn charted_depth_m(&self, _: f64, _: f64) -> Option<f64> {
                self.0
            }
        }
        let spec = client_proto::NmeaOutputSpec {
            ship: "own".into(),
            udp: Some("127.0.0.1:10110".into()),
            ..Default::default()
        };
        let states = [ShipState::at_rest("own", "kvlcc2")];
        let dpt = |lookup: &Chart| {
            let mut e = Encoder::new(Plan::resolve(&spec).unwrap());
            (0..20)
                .flat_map(|tick| e.encode(tick as f64 * 0.1, 0, &states, lookup))
                .flatten()
                .filter(|s| s.starts_with("$SDDPT,"))
                .collect::<Vec<_>>()
        };
        let over_charted = dpt(&Chart(Some(30.0)));
        assert_eq!(over_charted.len(), 2, "{over_charted:?}");
        assert!(
            over_charted[0].starts_with("$SDDPT,9.2,20.8,*"),
            "{over_charted:?}"
        );
        assert!(dpt(&Chart(None)).is_empty());
    }
}
