//! The recording's `/fleet/state` message in Protocol Buffers: one tick's [`ShipState`]s of
//! the ships beyond the per-ship channels, exactly (every `f64` bit for bit).
//!
//! JSON is the recording's encoding for people and for every per-ship channel, but the
//! fleet channel carries nearly every state of a large session: at 20 000 ships it was
//! 11 MB of JSON a tick, and writing and compressing it was most of the recorder's CPU
//! (docs/performance.md, session 16). The same states in protobuf are about 270 bytes a
//! ship with no number formatting, and Foxglove decodes protobuf from the schema in the
//! file (a `FileDescriptorSet`, [`file_descriptor_set`]), so the Foxglove layout's message
//! paths (`/fleet/state.states[:]{id=="ID"}.heading_deg`) read the same as with JSON.
//!
//! The schema is [`proto_source`] (proto2, package `wheelhouse`), made from the same field
//! tables as the encoder and decoder below, so the three cannot disagree; a test holds the
//! fields equal to `ShipState`'s JSON keys. Fields are written in full every time (proto2
//! has presence; an absent field reads as zero), 64-bit integers as `fixed64` and reals as
//! `double`, so a ship's message has a fixed size apart from its two strings.

use crate::{AutopilotStatus, ShipState, ShipStatus};

/// The schema's name: the fully qualified message name, as Foxglove looks it up.
pub const FLEET_STATE: &str = "wheelhouse.FleetState";
/// The `.proto` file's name inside the descriptor set.
pub const FILE_NAME: &str = "wheelhouse/fleet_state.proto";

/// Protobuf wire types.
const VARINT: u8 = 0;
const I64: u8 = 1;
const LEN: u8 = 2;
const I32: u8 = 5;

/// `ShipState`'s fields, by field number, generating the tables the schema is made from
/// and the code that writes and reads them.
macro_rules! ship_fields {
    (
        strings: [$($sn:literal $sf:ident),*],
        fixed64: [$($un:literal $uf:ident),*],
        doubles: [$($dn:literal $df:ident),*],
    ) => {
        const STRINGS: &[(u32, &str)] = &[$(($sn, stringify!($sf))),*];
        const FIXED64: &[(u32, &str)] = &[$(($un, stringify!($uf))),*];
        const DOUBLES: &[(u32, &str)] = &[$(($dn, stringify!($df))),*];

        /// The ship's strings, integers and reals, in the tables' order.
        fn put_fields(s: &ShipState, out: &mut Vec<u8>) {
            $(put_key(out, const { key($sn, LEN) }); put_text(out, &s.$sf);)*
            $(put_key(out, const { key($un, I64) }); out.extend_from_slice(&s.$uf.to_le_bytes());)*
            $(put_key(out, const { key($dn, I64) }); out.extend_from_slice(&s.$df.to_le_bytes());)*
        }

        /// Sets field `number` from `value`; `Ok(false)` when it is not one of these.
        fn set_field(s: &mut ShipState, number: u32, value: Value<'_>) -> Result<bool, ProtoError> {
            match (number, value) {
                $(($sn, Value::Len(bytes)) => s.$sf = text(bytes, stringify!($sf))?,)*
                $(($un, Value::I64(word)) => s.$uf = word,)*
                $(($dn, Value::I64(word)) => s.$df = f64::from_bits(word),)*
                $(($sn, _))|* $(| ($un, _))* $(| ($dn, _))* => {
                    return Err(bad(format!("ShipState field {number} has the wrong wire type")))
                }
                _ => return Ok(false),
            }
            Ok(true)
        }
    };
}

ship_fields! {
    strings: [1 id, 2 model],
    fixed64: [3 tick, 4 seq, 6 wall_time_unix_ms],
    doubles: [
        5 sim_time_s, 7 lat_deg, 8 lon_deg, 9 x_m, 10 y_m, 11 heading_deg, 12 u_mps,
        13 v_mps, 14 r_degps, 15 speed_mps, 16 sog_kn, 17 cog_deg, 18 drift_deg, 19 stw_kn,
        20 apparent_wind_speed_mps, 21 apparent_wind_angle_deg, 22 rudder_deg,
        23 rudder_order_deg, 24 rps, 25 rps_order
    ],
}

/// `ShipState.status`, the `wheelhouse.ShipStatus` enum (the JSON's names).
const STATUS: (u32, &str) = (26, "status");
const STATUS_VALUES: [(&str, ShipStatus); 3] = [
    ("ok", ShipStatus::Ok),
    ("frozen", ShipStatus::Frozen),
    ("aground", ShipStatus::Aground),
];
/// `ShipState.autopilot`, a `wheelhouse.Autopilot`: `engaged` (1) and, when it holds
/// one, `heading_deg` (2; absent when disengaged, as in the JSON).
const AUTOPILOT: (u32, &str) = (27, "autopilot");

/// A key (field number and wire type) as its varint's bytes, made at compile time for
/// the per-ship fields (the encoder's hot path): numbers below 2048 take two bytes at most.
#[derive(Clone, Copy)]
struct Key {
    bytes: [u8; 2],
    len: usize,
}

const fn key(number: u32, wire: u8) -> Key {
    let v = (number << 3) | wire as u32;
    assert!(v < 1 << 14, "a field number beyond two bytes of key");
    if v < 0x80 {
        Key {
            bytes: [v as u8, 0],
            len: 1,
        }
    } else {
        Key {
            bytes: [(v as u8) | 0x80, (v >> 7) as u8],
            len: 2,
        }
    }
}

fn put_key(out: &mut Vec<u8>, key: Key) {
    out.extend_from_slice(&key.bytes[..key.len]);
}

/// A string's length and bytes (its key written before).
fn put_text(out: &mut Vec<u8>, text: &str) {
    put_varint(out, text.len() as u64);
    out.extend_from_slice(text.as_bytes());
}

/// The bytes of a key (field number and wire type) as a varint.
fn put_tag(out: &mut Vec<u8>, number: u32, wire: u8) {
    put_varint(out, (u64::from(number) << 3) | u64::from(wire));
}

fn put_varint(out: &mut Vec<u8>, mut value: u64) {
    while value >= 0x80 {
        out.push((value as u8) | 0x80);
        value >>= 7;
    }
    out.push(value as u8);
}

fn varint_len(value: u64) -> usize {
    (64 - (value | 1).leading_zeros() as usize).div_ceil(7)
}

fn put_string(out: &mut Vec<u8>, number: u32, text: &str) {
    put_tag(out, number, LEN);
    put_varint(out, text.len() as u64);
    out.extend_from_slice(text.as_bytes());
}

/// The bytes of a ship's message apart from its strings' contents and length prefixes.
const fn fixed_len() -> usize {
    let mut len = 0;
    let mut i = 0;
    while i < FIXED64.len() {
        len += tag_len_const(FIXED64[i].0) + 8;
        i += 1;
    }
    let mut i = 0;
    while i < DOUBLES.len() {
        len += tag_len_const(DOUBLES[i].0) + 8;
        i += 1;
    }
    let mut i = 0;
    while i < STRINGS.len() {
        len += tag_len_const(STRINGS[i].0);
        i += 1;
    }
    // status (a one-byte varint) and the autopilot's key and length (under 128 bytes).
    len + tag_len_const(STATUS.0) + 1 + tag_len_const(AUTOPILOT.0) + 1
}

const fn tag_len_const(number: u32) -> usize {
    let key = (number as u64) << 3;
    let bits = 64 - (key | 1).leading_zeros() as usize;
    bits.div_ceil(7)
}

const FIXED_LEN: usize = fixed_len();

fn ship_len(s: &ShipState) -> usize {
    let strings = s.id.len()
        + varint_len(s.id.len() as u64)
        + s.model.len()
        + varint_len(s.model.len() as u64);
    FIXED_LEN + strings + autopilot_len(&s.autopilot)
}

/// The autopilot message's length: `engaged` (2 bytes) and the held heading (9).
fn autopilot_len(a: &AutopilotStatus) -> usize {
    2 + if a.heading_deg.is_some() { 9 } else { 0 }
}

fn put_ship(s: &ShipState, out: &mut Vec<u8>) {
    put_fields(s, out);
    put_key(out, const { key(STATUS.0, VARINT) });
    out.push(match s.status {
        ShipStatus::Ok => 0,
        ShipStatus::Frozen => 1,
        ShipStatus::Aground => 2,
    });
    put_key(out, const { key(AUTOPILOT.0, LEN) });
    out.push(autopilot_len(&s.autopilot) as u8);
    put_key(out, const { key(1, VARINT) });
    out.push(u8::from(s.autopilot.engaged));
    if let Some(heading) = s.autopilot.heading_deg {
        put_key(out, const { key(2, I64) });
        out.extend_from_slice(&heading.to_le_bytes());
    }
}

/// A `wheelhouse.FleetState` header: what the tick's states are listed under.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FleetHeader {
    pub tick: u64,
    pub sim_time_s: f64,
    pub wall_time_unix_ms: u64,
}

/// Writes a `wheelhouse.FleetState` of `states` into `out` (cleared first).
pub fn encode<'a>(
    header: FleetHeader,
    states: impl IntoIterator<Item = &'a ShipState>,
    out: &mut Vec<u8>,
) {
    out.clear();
    put_tag(out, 1, I64);
    out.extend_from_slice(&header.tick.to_le_bytes());
    put_tag(out, 2, I64);
    out.extend_from_slice(&header.sim_time_s.to_le_bytes());
    put_tag(out, 3, I64);
    out.extend_from_slice(&header.wall_time_unix_ms.to_le_bytes());
    for s in states {
        let len = ship_len(s);
        out.reserve(len + 4);
        put_key(out, const { key(4, LEN) });
        put_varint(out, len as u64);
        let start = out.len();
        put_ship(s, out);
        debug_assert_eq!(out.len() - start, len, "a ship's length was reckoned wrong");
    }
}

/// A `wheelhouse.FleetState` read back.
#[derive(Debug, Clone, PartialEq)]
pub struct FleetStates {
    pub header: FleetHeader,
    pub states: Vec<ShipState>,
}

/// Why bytes are not a `wheelhouse.FleetState`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ProtoError(pub String);

impl std::fmt::Display for ProtoError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "not a wheelhouse.FleetState: {}", self.0)
    }
}

impl std::error::Error for ProtoError {}

fn bad(why: impl Into<String>) -> ProtoError {
    ProtoError(why.into())
}

fn text(bytes: &[u8], field: &str) -> Result<String, ProtoError> {
    String::from_utf8(bytes.to_vec()).map_err(|_| bad(format!("{field} is not UTF-8")))
}

/// A field's value as the wire holds it.
#[derive(Debug, Clone, Copy)]
enum Value<'a> {
    Varint(u64),
    I64(u64),
    Len(&'a [u8]),
    I32,
}

/// The fields of one message, in wire order.
struct Fields<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Fields<'a> {
    fn new(bytes: &'a [u8]) -> Self {
        Fields { bytes, at: 0 }
    }

    fn varint(&mut self) -> Result<u64, ProtoError> {
        let mut value = 0u64;
        for shift in (0..64).step_by(7) {
            let Some(&byte) = self.bytes.get(self.at) else {
                return Err(bad(format!("cut short in a varint at byte {}", self.at)));
            };
            self.at += 1;
            value |= u64::from(byte & 0x7f) << shift;
            if byte & 0x80 == 0 {
                return Ok(value);
            }
        }
        Err(bad(format!("a varint longer than 10 bytes at {}", self.at)))
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8], ProtoError> {
        let end = self
            .at
            .checked_add(n)
            .filter(|end| *end <= self.bytes.len())
            .ok_or_else(|| bad(format!("cut short: {n} bytes wanted at byte {}", self.at)))?;
        let taken = &self.bytes[self.at..end];
        self.at = end;
        Ok(taken)
    }

    /// The next field, `None` at the end.
    fn next_field(&mut self) -> Result<Option<(u32, Value<'a>)>, ProtoError> {
        if self.at == self.bytes.len() {
            return Ok(None);
        }
        let key = self.varint()?;
        let number = u32::try_from(key >> 3).map_err(|_| bad("a field number beyond u32"))?;
        if number == 0 {
            return Err(bad("field number 0"));
        }
        let value = match (key & 7) as u8 {
            VARINT => Value::Varint(self.varint()?),
            I64 => Value::I64(u64::from_le_bytes(
                self.take(8)?.try_into().expect("8 bytes"),
            )),
            LEN => {
                let len =
                    usize::try_from(self.varint()?).map_err(|_| bad("a length beyond usize"))?;
                Value::Len(self.take(len)?)
            }
            I32 => {
                self.take(4)?;
                Value::I32
            }
            wire => {
                return Err(bad(format!(
                    "field {number}: wire type {wire} (groups are not used)"
                )))
            }
        };
        Ok(Some((number, value)))
    }
}

/// Reads a `wheelhouse.FleetState`; every field comes back as it was written. Fields this
/// reader does not know are skipped (a later writer may add some).
pub fn decode(bytes: &[u8]) -> Result<FleetStates, ProtoError> {
    let mut header = FleetHeader {
        tick: 0,
        sim_time_s: 0.0,
        wall_time_unix_ms: 0,
    };
    let mut states = Vec::new();
    let mut fields = Fields::new(bytes);
    while let Some((number, value)) = fields.next_field()? {
        match (number, value) {
            (1, Value::I64(w)) => header.tick = w,
            (2, Value::I64(w)) => header.sim_time_s = f64::from_bits(w),
            (3, Value::I64(w)) => header.wall_time_unix_ms = w,
            (4, Value::Len(ship)) => states.push(
                decode_ship(ship).map_err(|e| bad(format!("state {}: {}", states.len(), e.0)))?,
            ),
            (1..=4, _) => {
                return Err(bad(format!(
                    "FleetState field {number} has the wrong wire type"
                )))
            }
            _ => {}
        }
    }
    Ok(FleetStates { header, states })
}

fn decode_ship(bytes: &[u8]) -> Result<ShipState, ProtoError> {
    let mut s = ShipState::at_rest("", "");
    let mut fields = Fields::new(bytes);
    while let Some((number, value)) = fields.next_field()? {
        if set_field(&mut s, number, value)? {
            continue;
        }
        match (number, value) {
            (26, Value::Varint(code)) => {
                s.status = STATUS_VALUES
                    .get(code as usize)
                    .filter(|_| code < 3)
                    .map(|(_, status)| *status)
                    .ok_or_else(|| bad(format!("status {code}")))?;
            }
            (27, Value::Len(autopilot)) => s.autopilot = decode_autopilot(autopilot)?,
            (26 | 27, _) => {
                return Err(bad(format!(
                    "ShipState field {number} has the wrong wire type"
                )))
            }
            _ => {}
        }
    }
    Ok(s)
}

fn decode_autopilot(bytes: &[u8]) -> Result<AutopilotStatus, ProtoError> {
    let mut autopilot = AutopilotStatus::default();
    let mut fields = Fields::new(bytes);
    while let Some((number, value)) = fields.next_field()? {
        match (number, value) {
            (1, Value::Varint(v)) => autopilot.engaged = v != 0,
            (2, Value::I64(w)) => autopilot.heading_deg = Some(f64::from_bits(w)),
            (1 | 2, _) => {
                return Err(bad(format!(
                    "Autopilot field {number} has the wrong wire type"
                )))
            }
            _ => {}
        }
    }
    Ok(autopilot)
}

/// A field of the schema: number, name, label, type and the named type it refers to.
struct FieldSpec {
    number: u32,
    name: &'static str,
    repeated: bool,
    kind: Kind,
}

#[derive(Clone, Copy)]
enum Kind {
    Double,
    Fixed64,
    Bool,
    String,
    Enum(&'static str),
    Message(&'static str),
}

impl Kind {
    /// `FieldDescriptorProto.Type`'s number, and the `.proto` type's name.
    fn descriptor(self) -> (u64, &'static str) {
        match self {
            Kind::Double => (1, "double"),
            Kind::Fixed64 => (6, "fixed64"),
            Kind::Bool => (8, "bool"),
            Kind::String => (9, "string"),
            Kind::Enum(name) => (14, name),
            Kind::Message(name) => (11, name),
        }
    }
}

/// The schema's messages, each with its fields in number order.
fn messages() -> Vec<(&'static str, Vec<FieldSpec>)> {
    let field = |number, name, kind| FieldSpec {
        number,
        name,
        repeated: false,
        kind,
    };
    let mut ship: Vec<FieldSpec> = STRINGS
        .iter()
        .map(|&(n, name)| field(n, name, Kind::String))
        .chain(
            FIXED64
                .iter()
                .map(|&(n, name)| field(n, name, Kind::Fixed64)),
        )
        .chain(
            DOUBLES
                .iter()
                .map(|&(n, name)| field(n, name, Kind::Double)),
        )
        .collect();
    ship.push(field(STATUS.0, STATUS.1, Kind::Enum("ShipStatus")));
    ship.push(field(AUTOPILOT.0, AUTOPILOT.1, Kind::Message("Autopilot")));
    ship.sort_by_key(|f| f.number);
    vec![
        (
            "FleetState",
            vec![
                field(1, "tick", Kind::Fixed64),
                field(2, "sim_time_s", Kind::Double),
                field(3, "wall_time_unix_ms", Kind::Fixed64),
                FieldSpec {
                    number: 4,
                    name: "states",
                    repeated: true,
                    kind: Kind::Message("ShipState"),
                },
            ],
        ),
        ("ShipState", ship),
        (
            "Autopilot",
            vec![
                field(1, "engaged", Kind::Bool),
                field(2, "heading_deg", Kind::Double),
            ],
        ),
    ]
}

/// The schema as a `.proto` file (what docs/recording.md shows).
pub fn proto_source() -> String {
    let mut out = String::from(
        "// The recording's /fleet/state message (Wheelhouse, client-proto/src/fleet_proto.rs).\n\
         syntax = \"proto2\";\n\npackage wheelhouse;\n",
    );
    out.push_str("\nenum ShipStatus {\n");
    for (number, (name, _)) in STATUS_VALUES.iter().enumerate() {
        out.push_str(&format!("  {name} = {number};\n"));
    }
    out.push_str("}\n");
    for (message, fields) in messages() {
        out.push_str(&format!("\nmessage {message} {{\n"));
        for f in fields {
            let label = if f.repeated { "repeated" } else { "optional" };
            let (_, ty) = f.kind.descriptor();
            out.push_str(&format!("  {label} {ty} {} = {};\n", f.name, f.number));
        }
        out.push_str("}\n");
    }
    out
}

/// A length-delimited field holding `body`.
fn put_message(out: &mut Vec<u8>, number: u32, body: &[u8]) {
    put_tag(out, number, LEN);
    put_varint(out, body.len() as u64);
    out.extend_from_slice(body);
}

fn put_uint(out: &mut Vec<u8>, number: u32, value: u64) {
    put_tag(out, number, VARINT);
    put_varint(out, value);
}

/// The schema as a serialised `google.protobuf.FileDescriptorSet`: what an MCAP
/// `protobuf` schema record holds, and what Foxglove builds its decoder from.
pub fn file_descriptor_set() -> Vec<u8> {
    // descriptor.proto's field numbers: FileDescriptorProto name 1, package 2,
    // message_type 4, enum_type 5, syntax 12; DescriptorProto name 1, field 2;
    // FieldDescriptorProto name 1, number 3, label 4, type 5, type_name 6, json_name 10;
    // EnumDescriptorProto name 1, value 2; EnumValueDescriptorProto name 1, number 2.
    let mut file = Vec::new();
    put_string(&mut file, 1, FILE_NAME);
    put_string(&mut file, 2, "wheelhouse");
    for (message, fields) in messages() {
        let mut m = Vec::new();
        put_string(&mut m, 1, message);
        for f in fields {
            let mut d = Vec::new();
            put_string(&mut d, 1, f.name);
            put_uint(&mut d, 3, u64::from(f.number));
            put_uint(&mut d, 4, if f.repeated { 3 } else { 1 });
            let (ty, name) = f.kind.descriptor();
            put_uint(&mut d, 5, ty);
            if matches!(f.kind, Kind::Enum(_) | Kind::Message(_)) {
                put_string(&mut d, 6, &format!(".wheelhouse.{name}"));
            }
            put_string(&mut d, 10, f.name);
            put_message(&mut m, 2, &d);
        }
        put_message(&mut file, 4, &m);
    }
    let mut e = Vec::new();
    put_string(&mut e, 1, "ShipStatus");
    for (number, (name, _)) in STATUS_VALUES.iter().enumerate() {
        let mut v = Vec::new();
        put_string(&mut v, 1, name);
        put_uint(&mut v, 2, number as u64);
        put_message(&mut e, 2, &v);
    }
    put_message(&mut file, 5, &e);
    put_string(&mut file, 12, "proto2");
    let mut set = Vec::new();
    put_message(&mut set, 1, &file);
    set
}

/// The names of `ShipState`'s fields in the schema (for the test against the JSON keys).
pub fn ship_state_fields() -> Vec<&'static str> {
    messages()
        .into_iter()
        .find(|(name, _)| *name == "ShipState")
        .map(|(_, fields)| fields.iter().map(|f| f.name).collect())
        .unwrap_or_default()
}

#[cfg(test)]
mod tests;
