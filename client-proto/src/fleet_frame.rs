//! The binary fleet frame on `{prefix}/fleet/frame`: many ships' [`ShipState`]s of one
//! tick in a fixed, columnar, little-endian layout.
//!
//! JSON is the wire format for people and for every per-ship key, but a subscriber of a
//! whole large fleet pays for it twice: a `ShipState` is about 600 bytes of JSON and
//! parsing it costs more than the physics that made it. A frame carries the same fields
//! in about 210 bytes a ship, exactly (every `f64` bit for bit), and each numeric field is
//! one contiguous column, so a Python client reads a column with one
//! `numpy.frombuffer`. `docs/zenoh.md` gives the layout for other languages.
//!
//! Layout, version 1 (offsets in bytes, `n` ships):
//!
//! | offset | size | field |
//! | --- | --- | --- |
//! | 0 | 4 | magic `WHFF` |
//! | 4 | 2 | layout version, u16 (1) |
//! | 6 | 2 | zero |
//! | 8 | 8 | tick, u64 |
//! | 16 | 8 | sim time, s, f64 |
//! | 24 | 4 | `n`, the ships in this frame, u32 |
//! | 28 | 4 | the index of its first ship among the tick's ships, u32 |
//! | 32 | 4 | the ships of the tick in all frames, u32 |
//! | 36 | 4 | `s`, the bytes of the strings block, u32 |
//! | 40 | `s` | per ship: id length u8, id, model length u8, model |
//! | then | to a multiple of 8 | zero padding |
//! | then | 8 `n` each | the u64 columns [`U64_COLUMNS`], then the f64 columns [`F64_COLUMNS`] |
//! | then | `n` each | the u8 columns: status (0 ok, 1 frozen, 2 aground), autopilot (bit 0 engaged, bit 1 a held heading present) |
//!
//! The autopilot's held heading is the last f64 column; it is 0 where bit 1 is clear.

use crate::{AutopilotStatus, ShipState, ShipStatus};

/// The first four bytes of a frame.
pub const MAGIC: &[u8; 4] = b"WHFF";
/// The layout this code writes and reads.
pub const VERSION: u16 = 1;
const HEADER: usize = 40;

/// The u64 columns, in order.
pub const U64_COLUMNS: [&str; 3] = ["tick", "seq", "wall_time_unix_ms"];
/// The f64 columns, in order (the `ShipState` field names; the last is the autopilot's
/// held heading).
pub const F64_COLUMNS: [&str; 21] = [
    "sim_time_s",
    "lat_deg",
    "lon_deg",
    "x_m",
    "y_m",
    "heading_deg",
    "u_mps",
    "v_mps",
    "r_degps",
    "speed_mps",
    "sog_kn",
    "cog_deg",
    "drift_deg",
    "stw_kn",
    "apparent_wind_speed_mps",
    "apparent_wind_angle_deg",
    "rudder_deg",
    "rudder_order_deg",
    "rps",
    "rps_order",
    "autopilot_heading_deg",
];

/// A ship's u64 and f64 columns, in order, the f64s as their bits.
pub(crate) fn words(s: &ShipState) -> [u64; WORDS] {
    [
        s.tick,
        s.seq,
        s.wall_time_unix_ms,
        s.sim_time_s.to_bits(),
        s.lat_deg.to_bits(),
        s.lon_deg.to_bits(),
        s.x_m.to_bits(),
        s.y_m.to_bits(),
        s.heading_deg.to_bits(),
        s.u_mps.to_bits(),
        s.v_mps.to_bits(),
        s.r_degps.to_bits(),
        s.speed_mps.to_bits(),
        s.sog_kn.to_bits(),
        s.cog_deg.to_bits(),
        s.drift_deg.to_bits(),
        s.stw_kn.to_bits(),
        s.apparent_wind_speed_mps.to_bits(),
        s.apparent_wind_angle_deg.to_bits(),
        s.rudder_deg.to_bits(),
        s.rudder_order_deg.to_bits(),
        s.rps.to_bits(),
        s.rps_order.to_bits(),
        s.autopilot.heading_deg.unwrap_or(0.0).to_bits(),
    ]
}

/// The 8-byte columns of a frame.
const WORDS: usize = U64_COLUMNS.len() + F64_COLUMNS.len();

/// Where a frame's ships sit among the tick's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FramePart {
    pub tick: u64,
    pub sim_time_s: f64,
    /// The index of the frame's first ship among the tick's ships.
    pub first: u32,
    /// The ships of the tick, in all its frames.
    pub total: u32,
}

/// Writes a frame of `states` into `out` (cleared first). Ids and models longer than 255
/// bytes cannot be written (ids are at most 64; models are the server's own names).
pub fn encode(part: FramePart, states: &[ShipState], out: &mut Vec<u8>) {
    out.clear();
    let n = states.len();
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&[0, 0]);
    out.extend_from_slice(&part.tick.to_le_bytes());
    out.extend_from_slice(&part.sim_time_s.to_le_bytes());
    out.extend_from_slice(&(n as u32).to_le_bytes());
    out.extend_from_slice(&part.first.to_le_bytes());
    out.extend_from_slice(&part.total.to_le_bytes());
    out.extend_from_slice(&[0; 4]); // the strings' size, below
    for s in states {
        for text in [&s.id, &s.model] {
            let bytes = &text.as_bytes()[..text.len().min(255)];
            out.push(bytes.len() as u8);
            out.extend_from_slice(bytes);
        }
    }
    let strings = (out.len() - HEADER) as u32;
    out[36..40].copy_from_slice(&strings.to_le_bytes());
    out.resize(out.len().next_multiple_of(8), 0);
    // One pass over the ships, each writing its row of every column in place.
    let columns = out.len();
    out.resize(columns + n * (8 * WORDS + 2), 0);
    let (words_out, bytes_out) = out[columns..].split_at_mut(8 * WORDS * n);
    for (i, s) in states.iter().enumerate() {
        for (column, word) in words(s).into_iter().enumerate() {
            let at = 8 * (column * n + i);
            words_out[at..at + 8].copy_from_slice(&word.to_le_bytes());
        }
        bytes_out[i] = match s.status {
            ShipStatus::Ok => 0,
            ShipStatus::Frozen => 1,
            ShipStatus::Aground => 2,
        };
        bytes_out[n + i] =
            u8::from(s.autopilot.engaged) | (u8::from(s.autopilot.heading_deg.is_some()) << 1);
    }
}

/// A frame read back.
#[derive(Debug, Clone, PartialEq)]
pub struct FleetFrame {
    pub part: FramePart,
    pub states: Vec<ShipState>,
}

/// Why bytes are not a frame.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FrameError(pub String);

impl std::fmt::Display for FrameError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "not a fleet frame: {}", self.0)
    }
}

impl std::error::Error for FrameError {}

fn bad(why: impl Into<String>) -> FrameError {
    FrameError(why.into())
}

/// Reads a frame; every field comes back as it was written.
pub fn decode(bytes: &[u8]) -> Result<FleetFrame, FrameError> {
    if bytes.len() < HEADER || &bytes[..4] != MAGIC {
        return Err(bad("no WHFF header"));
    }
    let u16_at = |at: usize| u16::from_le_bytes([bytes[at], bytes[at + 1]]);
    let u32_at = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().expect("4 bytes"));
    let u64_at = |at: usize| u64::from_le_bytes(bytes[at..at + 8].try_into().expect("8 bytes"));
    let version = u16_at(4);
    if version != VERSION {
        return Err(bad(format!(
            "layout version {version}, this reader knows {VERSION}"
        )));
    }
    let part = FramePart {
        tick: u64_at(8),
        sim_time_s: f64::from_bits(u64_at(16)),
        first: u32_at(28),
        total: u32_at(32),
    };
    let n = u32_at(24) as usize;
    let strings_end = HEADER
        .checked_add(u32_at(36) as usize)
        .filter(|end| *end <= bytes.len())
        .ok_or_else(|| bad("the strings run past the end"))?;
    let columns = strings_end.next_multiple_of(8);
    let expected = n
        .checked_mul(8 * WORDS + 2)
        .and_then(|c| c.checked_add(columns))
        .ok_or_else(|| bad("too many ships"))?;
    if bytes.len() != expected {
        return Err(bad(format!(
            "{} bytes, {expected} expected for {n} ships",
            bytes.len()
        )));
    }
    let mut at = HEADER;
    let mut text = || -> Result<String, FrameError> {
        let len = *bytes
            .get(at)
            .filter(|_| at < strings_end)
            .ok_or_else(|| bad("the strings end early"))? as usize;
        let end = at + 1 + len;
        if end > strings_end {
            return Err(bad("a string runs past the strings"));
        }
        let s = std::str::from_utf8(&bytes[at + 1..end]).map_err(|_| bad("a string not UTF-8"))?;
        at = end;
        Ok(s.to_owned())
    };
    let mut states = Vec::with_capacity(n);
    for _ in 0..n {
        let id = text()?;
        let model = text()?;
        states.push(ShipState::at_rest(&id, &model));
    }
    let word = |column: usize, i: usize| u64_at(columns + 8 * (column * n + i));
    let bytes_at = columns + 8 * WORDS * n;
    for (i, s) in states.iter_mut().enumerate() {
        let f = |column: usize| f64::from_bits(word(U64_COLUMNS.len() + column, i));
        s.tick = word(0, i);
        s.seq = word(1, i);
        s.wall_time_unix_ms = word(2, i);
        s.sim_time_s = f(0);
        s.lat_deg = f(1);
        s.lon_deg = f(2);
        s.x_m = f(3);
        s.y_m = f(4);
        s.heading_deg = f(5);
        s.u_mps = f(6);
        s.v_mps = f(7);
        s.r_degps = f(8);
        s.speed_mps = f(9);
        s.sog_kn = f(10);
        s.cog_deg = f(11);
        s.drift_deg = f(12);
        s.stw_kn = f(13);
        s.apparent_wind_speed_mps = f(14);
        s.apparent_wind_angle_deg = f(15);
        s.rudder_deg = f(16);
        s.rudder_order_deg = f(17);
        s.rps = f(18);
        s.rps_order = f(19);
        s.status = match bytes[bytes_at + i] {
            0 => ShipStatus::Ok,
            1 => ShipStatus::Frozen,
            2 => ShipStatus::Aground,
            other => return Err(bad(format!("status {other}"))),
        };
        let autopilot = bytes[bytes_at + n + i];
        if autopilot > 3 {
            return Err(bad(format!("autopilot flags {autopilot}")));
        }
        s.autopilot = AutopilotStatus {
            engaged: autopilot & 1 != 0,
            heading_deg: (autopilot & 2 != 0).then(|| f(20)),
        };
    }
    Ok(FleetFrame { part, states })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn varied(i: u64) -> ShipState {
        let x = i as f64;
        ShipState {
            tick: 40 + i,
            seq: 7 * i,
            wall_time_unix_ms: 1_700_000_000_000 + i,
            sim_time_s: 4.0 + x,
            lat_deg: 35.1 + x * 1e-7,
            lon_deg: -139.7 - x / 3.0,
            x_m: f64::MIN_POSITIVE * x,
            y_m: -0.0,
            heading_deg: 359.999_999_9,
            u_mps: 1.0 / 3.0,
            v_mps: -1e-300,
            r_degps: f64::EPSILON,
            speed_mps: 8.2,
            sog_kn: 15.9,
            cog_deg: 12.5,
            drift_deg: -0.1,
            stw_kn: 16.0,
            apparent_wind_speed_mps: 3.0,
            apparent_wind_angle_deg: -90.0,
            rudder_deg: 35.0,
            rudder_order_deg: -35.0,
            rps: 1.807,
            rps_order: -1.2,
            status: [ShipStatus::Ok, ShipStatus::Frozen, ShipStatus::Aground][i as usize % 3],
            autopilot: AutopilotStatus {
                engaged: i.is_multiple_of(2),
                heading_deg: (i % 4 != 1).then_some(271.5 + x),
            },
            ..ShipState::at_rest(
                &format!("ship-{i}"),
                ["kvlcc2", "esso-osaka"][i as usize % 2],
            )
        }
    }

    #[test]
    fn a_frame_gives_back_every_field_bit_for_bit() {
        let states: Vec<ShipState> = (0..7).map(varied).collect();
        let part = FramePart {
            tick: 41,
            sim_time_s: 4.1,
            first: 3,
            total: 10,
        };
        let mut out = vec![1, 2, 3];
        encode(part, &states, &mut out);
        let back = decode(&out).unwrap();
        assert_eq!(back.part, part);
        assert_eq!(back.states.len(), states.len());
        for (a, b) in states.iter().zip(&back.states) {
            // Bits, not values: -0.0 and the subnormals must survive.
            assert_eq!(
                serde_json::to_string(a).unwrap(),
                serde_json::to_string(b).unwrap()
            );
            assert_eq!(a.y_m.to_bits(), b.y_m.to_bits());
            assert_eq!(a.v_mps.to_bits(), b.v_mps.to_bits());
            assert_eq!(a, b);
        }
        // The layout's figures: a u64 and an f64 column of 8 bytes a ship, the strings.
        let strings: usize = states.iter().map(|s| 2 + s.id.len() + s.model.len()).sum();
        assert_eq!(
            out.len(),
            (HEADER + strings).next_multiple_of(8) + 7 * (8 * 24 + 2)
        );
        encode(part, &[], &mut out);
        assert_eq!(decode(&out).unwrap().states, Vec::<ShipState>::new());
    }

    #[test]
    fn what_is_not_a_frame_is_refused_with_the_reason() {
        let states: Vec<ShipState> = (0..3).map(varied).collect();
        let part = FramePart {
            tick: 1,
            sim_time_s: 0.1,
            first: 0,
            total: 3,
        };
        let mut good = Vec::new();
        encode(part, &states, &mut good);
        let reason = |bytes: &[u8]| decode(bytes).unwrap_err().0;
        assert_eq!(reason(b"{\"tick\":1}"), "no WHFF header");
        assert!(reason(&good[..good.len() - 1]).contains("expected for 3 ships"));
        let mut later = good.clone();
        later[4] = 2;
        assert!(reason(&later).contains("layout version 2"));
        let mut status = good.clone();
        let at = good.len() - 6;
        status[at] = 9;
        assert_eq!(reason(&status), "status 9");
        let mut strings = good.clone();
        strings[36..40].copy_from_slice(&u32::MAX.to_le_bytes());
        assert_eq!(reason(&strings), "the strings run past the end");
        let mut id = good.clone();
        id[HEADER] = 200;
        assert!(decode(&id).is_err());
    }
}
