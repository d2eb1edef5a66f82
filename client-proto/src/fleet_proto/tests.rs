use super::*;

/// States with every kind of value a field can hold: NaN with a payload, −0, the
/// infinities, subnormals, every status, the autopilot's three shapes, and strings that
/// need an escape in JSON or a two-byte length here.
fn varied(n: usize) -> Vec<ShipState> {
    let specials = [
        f64::from_bits(0x7ff8_0000_dead_beef),
        -0.0,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::MIN_POSITIVE / 3.0,
        1e300,
    ];
    (0..n)
        .map(|i| {
            let long = "x".repeat(130 + i % 7);
            let id = match i % 4 {
                0 => format!("ship-{i}"),
                1 => format!("q\"é{i}"),
                2 => long,
                _ => String::new(),
            };
            let mut s = ShipState::at_rest(&id, ["kvlcc2", "esso-osaka", ""][i % 3]);
            s.tick = u64::MAX - i as u64;
            s.seq = i as u64;
            s.wall_time_unix_ms = 1_797_525_948_346 + i as u64;
            let value = |k: usize| {
                if (i + k).is_multiple_of(5) {
                    specials[(i + k) % specials.len()]
                } else {
                    (i * 31 + k) as f64 * 0.1 + 1e-9
                }
            };
            s.sim_time_s = value(0);
            s.lat_deg = value(1);
            s.lon_deg = value(2);
            s.x_m = value(3);
            s.y_m = value(4);
            s.heading_deg = value(5);
            s.u_mps = value(6);
            s.v_mps = value(7);
            s.r_degps = value(8);
            s.speed_mps = value(9);
            s.sog_kn = value(10);
            s.cog_deg = value(11);
            s.drift_deg = value(12);
            s.stw_kn = value(13);
            s.apparent_wind_speed_mps = value(14);
            s.apparent_wind_angle_deg = value(15);
            s.rudder_deg = value(16);
            s.rudder_order_deg = value(17);
            s.rps = value(18);
            s.rps_order = value(19);
            s.status = [ShipStatus::Ok, ShipStatus::Frozen, ShipStatus::Aground][i % 3];
            s.autopilot = match i % 3 {
                0 => AutopilotStatus::default(),
                1 => AutopilotStatus {
                    engaged: true,
                    heading_deg: Some(value(20)),
                },
                _ => AutopilotStatus {
                    engaged: false,
                    heading_deg: Some(-0.0),
                },
            };
            s
        })
        .collect()
}

/// Every field of every state, the reals as their bits (the fleet frame's columns, whose
/// last is the held heading or 0, so its presence is kept beside them).
fn bits(s: &ShipState) -> (String, String, Vec<u64>, ShipStatus, bool, bool) {
    (
        s.id.clone(),
        s.model.clone(),
        crate::fleet_frame::words(s).to_vec(),
        s.status,
        s.autopilot.engaged,
        s.autopilot.heading_deg.is_some(),
    )
}

const HEADER: FleetHeader = FleetHeader {
    tick: 12_345,
    sim_time_s: 1234.5,
    wall_time_unix_ms: 1_797_525_948_346,
};

#[test]
fn every_field_comes_back_bit_for_bit() {
    let states = varied(200);
    let mut out = Vec::new();
    encode(HEADER, &states, &mut out);
    let back = decode(&out).unwrap();
    assert_eq!(back.header.tick, HEADER.tick);
    assert_eq!(
        back.header.sim_time_s.to_bits(),
        HEADER.sim_time_s.to_bits()
    );
    assert_eq!(back.header.wall_time_unix_ms, HEADER.wall_time_unix_ms);
    assert_eq!(back.states.len(), states.len());
    for (a, b) in states.iter().zip(&back.states) {
        assert_eq!(bits(a), bits(b));
    }
    // An empty fleet is a header alone.
    encode(HEADER, &[], &mut out);
    assert_eq!(out.len(), 3 * 9);
    assert!(decode(&out).unwrap().states.is_empty());
}

#[test]
fn a_ship_takes_its_reckoned_length_and_about_270_bytes() {
    let s = varied(1).remove(0);
    let mut out = Vec::new();
    encode(HEADER, [&s], &mut out);
    // The header (three fields of 9 bytes), the state's key and its length, the state.
    let len = ship_len(&s);
    assert_eq!(out.len(), 27 + 1 + varint_len(len as u64) + len);
    let typical = ShipState::at_rest("ship-00042", "kvlcc2");
    assert!(
        (240..300).contains(&ship_len(&typical)),
        "{}",
        ship_len(&typical)
    );
}

/// The schema names `ShipState`'s JSON keys, no more and no fewer: a field added to the
/// struct and not here fails.
#[test]
fn the_schema_has_every_json_key() {
    let json = serde_json::to_value(ShipState::at_rest("a", "b")).unwrap();
    let mut keys: Vec<&str> = json
        .as_object()
        .unwrap()
        .keys()
        .map(String::as_str)
        .collect();
    keys.sort_unstable();
    let mut fields = ship_state_fields();
    fields.sort_unstable();
    assert_eq!(keys, fields);
}

#[test]
fn unknown_fields_are_skipped() {
    let states = varied(3);
    let mut out = Vec::new();
    encode(HEADER, &states, &mut out);
    let mut extended = out.clone();
    // Field 99 as a varint, field 100 as bytes, field 101 as a fixed32.
    extended.extend_from_slice(&[0x98, 0x06, 0x2a]);
    extended.extend_from_slice(&[0xa2, 0x06, 0x02, b'h', b'i']);
    extended.extend_from_slice(&[0xad, 0x06, 1, 2, 3, 4]);
    let back = decode(&extended).unwrap();
    assert_eq!(back.states.len(), 3);
    assert_eq!(bits(&back.states[2]), bits(&states[2]));
}

#[test]
fn damaged_bytes_are_refused_with_the_reason() {
    let states = varied(2);
    let mut out = Vec::new();
    encode(HEADER, &states, &mut out);
    // Cut in the middle of the second ship.
    let cut = &out[..out.len() - 5];
    let err = decode(cut).unwrap_err().to_string();
    assert!(err.contains("cut short"), "{err}");
    // The tick as a varint instead of a fixed64.
    let err = decode(&[0x08, 0x01]).unwrap_err().to_string();
    assert!(err.contains("field 1 has the wrong wire type"), "{err}");
    // A status beyond the enum.
    let mut ship = Vec::new();
    put_tag(&mut ship, 26, VARINT);
    ship.push(7);
    let mut message = Vec::new();
    put_message(&mut message, 4, &ship);
    let err = decode(&message).unwrap_err().to_string();
    assert!(err.contains("state 0: status 7"), "{err}");
    // A group (wire type 3).
    let err = decode(&[0x0b]).unwrap_err().to_string();
    assert!(err.contains("wire type 3"), "{err}");
}

#[test]
fn the_proto_source_lists_every_field() {
    let source = proto_source();
    assert!(source.contains("syntax = \"proto2\";"));
    assert!(source.contains("package wheelhouse;"));
    assert!(source.contains("  repeated ShipState states = 4;\n"));
    assert!(source.contains("  optional double heading_deg = 11;\n"));
    assert!(source.contains("  optional ShipStatus status = 26;\n"));
    assert!(source.contains("  optional Autopilot autopilot = 27;\n"));
    assert!(source.contains("  aground = 2;\n"));
    for name in ship_state_fields() {
        assert!(source.contains(&format!(" {name} = ")), "{name}");
    }
}

#[test]
fn varints_have_their_length() {
    for v in [0u64, 1, 127, 128, 16_383, 16_384, u64::MAX] {
        let mut out = Vec::new();
        put_varint(&mut out, v);
        assert_eq!(out.len(), varint_len(v), "{v}");
        assert_eq!(Fields::new(&out).varint().unwrap(), v);
    }
}

#[test]
fn compile_time_keys_are_the_varint_keys() {
    for number in 1..=300 {
        for wire in [VARINT, I64, LEN, I32] {
            let mut want = Vec::new();
            put_tag(&mut want, number, wire);
            let mut got = Vec::new();
            put_key(&mut got, key(number, wire));
            assert_eq!(got, want, "field {number} wire {wire}");
        }
    }
}
