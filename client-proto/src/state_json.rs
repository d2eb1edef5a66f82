//! [`ShipState::write_json`]: a state's JSON, byte for byte what `serde_json` writes for
//! it, made faster.
//!
//! The server writes every state of every tick as JSON once (for the recording and the
//! per-ship keys): at 20 000 ships at 10 Hz that is 200 000 states a second, and about a
//! third of `serde_json`'s time went to escaping the 27 constant keys and to the
//! serializer's per-field calls. Here the keys are literals and only the values go
//! through `serde_json` (strings escaped, numbers formatted, non-finite numbers `null`,
//! exactly as the derived `Serialize` does). A test holds the two equal on varied states.

use crate::{ShipState, ShipStatus};

impl ShipState {
    /// Appends this state's JSON to `out`: the same bytes as `serde_json::to_writer`.
    pub fn write_json(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(b"{\"id\":");
        text(out, &self.id);
        out.extend_from_slice(b",\"model\":");
        text(out, &self.model);
        for (key, value) in [(&b",\"tick\":"[..], self.tick), (b",\"seq\":", self.seq)] {
            out.extend_from_slice(key);
            integer(out, value);
        }
        out.extend_from_slice(b",\"sim_time_s\":");
        number(out, self.sim_time_s);
        out.extend_from_slice(b",\"wall_time_unix_ms\":");
        integer(out, self.wall_time_unix_ms);
        for (key, value) in [
            (&b",\"lat_deg\":"[..], self.lat_deg),
            (b",\"lon_deg\":", self.lon_deg),
            (b",\"x_m\":", self.x_m),
            (b",\"y_m\":", self.y_m),
            (b",\"heading_deg\":", self.heading_deg),
            (b",\"u_mps\":", self.u_mps),
            (b",\"v_mps\":", self.v_mps),
            (b",\"r_degps\":", self.r_degps),
            (b",\"speed_mps\":", self.speed_mps),
            (b",\"sog_kn\":", self.sog_kn),
            (b",\"cog_deg\":", self.cog_deg),
            (b",\"drift_deg\":", self.drift_deg),
            (b",\"stw_kn\":", self.stw_kn),
            (
                b",\"apparent_wind_speed_mps\":",
                self.apparent_wind_speed_mps,
            ),
            (
                b",\"apparent_wind_angle_deg\":",
                self.apparent_wind_angle_deg,
            ),
            (b",\"rudder_deg\":", self.rudder_deg),
            (b",\"rudder_order_deg\":", self.rudder_order_deg),
            (b",\"rps\":", self.rps),
            (b",\"rps_order\":", self.rps_order),
        ] {
            out.extend_from_slice(key);
            number(out, value);
        }
        out.extend_from_slice(match self.status {
            ShipStatus::Ok => b",\"status\":\"ok\"",
            ShipStatus::Frozen => b",\"status\":\"frozen\"",
            ShipStatus::Aground => b",\"status\":\"aground\"",
        });
        out.extend_from_slice(if self.autopilot.engaged {
            b",\"autopilot\":{\"engaged\":true"
        } else {
            b",\"autopilot\":{\"engaged\":false"
        });
        if let Some(heading) = self.autopilot.heading_deg {
            out.extend_from_slice(b",\"heading_deg\":");
            number(out, heading);
        }
        out.extend_from_slice(b"}}");
    }
}

fn text(out: &mut Vec<u8>, s: &str) {
    // Ship ids and model names are plain: no byte that JSON escapes.
    if s.bytes()
        .all(|b| b >= 0x20 && b != b'"' && b != b'\\' && b < 0x7f)
    {
        out.push(b'"');
        out.extend_from_slice(s.as_bytes());
        out.push(b'"');
    } else {
        serde_json::to_writer(&mut *out, s).expect("strings serialise");
    }
}

fn integer(out: &mut Vec<u8>, n: u64) {
    serde_json::to_writer(&mut *out, &n).expect("integers serialise");
}

fn number(out: &mut Vec<u8>, x: f64) {
    serde_json::to_writer(&mut *out, &x).expect("numbers serialise");
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::AutopilotStatus;

    /// A small deterministic generator (xorshift), for varied bits.
    struct Bits(u64);

    impl Bits {
        fn next(&mut self) -> u64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            self.0
        }

        fn number(&mut self) -> f64 {
            match self.next() % 8 {
                0 => f64::from_bits(self.next()), // any bits: NaNs, infinities, subnormals
                1 => [0.0, -0.0, f64::INFINITY, f64::NEG_INFINITY, f64::NAN]
                    [self.next() as usize % 5],
                2 => (self.next() % 1000) as f64,
                3 => 1e-300 * (self.next() % 100) as f64,
                _ => (self.next() as f64 / u64::MAX as f64 - 0.5) * 1e4,
            }
        }
    }

    #[test]
    fn the_json_is_what_serde_writes() {
        let mut bits = Bits(0x9E37_79B9_7F4A_7C15);
        let models = [
            "kvlcc2",
            "esso-osaka-3m",
            "a \"quoted\" model",
            "tab\there",
            "ünï",
        ];
        let mut out = Vec::new();
        for i in 0..5000u64 {
            let mut s = ShipState {
                tick: bits.next() >> (i % 64),
                seq: i,
                wall_time_unix_ms: bits.next(),
                status: [ShipStatus::Ok, ShipStatus::Frozen, ShipStatus::Aground][i as usize % 3],
                autopilot: AutopilotStatus {
                    engaged: i % 2 == 0,
                    heading_deg: (i % 3 != 0).then(|| bits.number()),
                },
                ..ShipState::at_rest(&format!("ship_{i}-x"), models[i as usize % models.len()])
            };
            for field in [
                &mut s.sim_time_s,
                &mut s.lat_deg,
                &mut s.lon_deg,
                &mut s.x_m,
                &mut s.y_m,
                &mut s.heading_deg,
                &mut s.u_mps,
                &mut s.v_mps,
                &mut s.r_degps,
                &mut s.speed_mps,
                &mut s.sog_kn,
                &mut s.cog_deg,
                &mut s.drift_deg,
                &mut s.stw_kn,
                &mut s.apparent_wind_speed_mps,
                &mut s.apparent_wind_angle_deg,
                &mut s.rudder_deg,
                &mut s.rudder_order_deg,
                &mut s.rps,
                &mut s.rps_order,
            ] {
                *field = bits.number();
            }
            out.clear();
            s.write_json(&mut out);
            let serde = serde_json::to_vec(&s).unwrap();
            assert_eq!(
                String::from_utf8_lossy(&out),
                String::from_utf8_lossy(&serde),
                "state {i}"
            );
        }
    }
}
