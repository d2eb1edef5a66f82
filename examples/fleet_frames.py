#!/usr/bin/env python3
"""Reads Wheelhouse's binary fleet frames (`{prefix}/fleet/frame`) with nothing but the
standard library's `struct`, from the layout in docs/zenoh.md.

    python3 examples/fleet_frames.py [--connect tcp/127.0.0.1:7447] [--prefix wheelhouse]
                                     [--frames 20] [--check-json]

Prints one line a frame (tick, ships, the first ship's position) and, with --check-json,
compares every ship's state in the frames with its JSON on `{prefix}/ships/{id}/state` for
the same tick, field by field (the JSON's numbers are the shortest form of the same
doubles, so they must be equal exactly). Exits 1 on a mismatch or a bad frame, 2 when no
frame came within --timeout seconds.

Needs the Zenoh Python binding: pip install eclipse-zenoh==1.10.2
"""

import argparse
import json
import struct
import sys
import threading
import time

import zenoh

U64_COLUMNS = ["tick", "seq", "wall_time_unix_ms"]
F64_COLUMNS = [
    "sim_time_s", "lat_deg", "lon_deg", "x_m", "y_m", "heading_deg", "u_mps", "v_mps",
    "r_degps", "speed_mps", "sog_kn", "cog_deg", "drift_deg", "stw_kn",
    "apparent_wind_speed_mps", "apparent_wind_angle_deg", "rudder_deg", "rudder_order_deg",
    "rps", "rps_order", "autopilot_heading_deg",
]
STATUS = {0: "ok", 1: "frozen", 2: "aground"}


def decode(payload):
    """The frame's header and its ships as dicts with the ShipState JSON's keys."""
    if payload[:4] != b"WHFF":
        raise ValueError("no WHFF header")
    version, tick, sim_time_s, n, first, total, strings = struct.unpack_from(
        "<H2xQdIIII", payload, 4)
    if version != 1:
        raise ValueError(f"layout version {version}")
    at, end = 40, 40 + strings
    ships = []
    for _ in range(n):
        texts = []
        for _ in range(2):
            length = payload[at]
            texts.append(payload[at + 1:at + 1 + length].decode())
            at += 1 + length
        ships.append({"id": texts[0], "model": texts[1]})
    if at != end:
        raise ValueError("the strings do not fill their block")
    at = (end + 7) // 8 * 8
    if len(payload) != at + n * (8 * 24 + 2):
        raise ValueError(f"{len(payload)} bytes for {n} ships")
    for name in U64_COLUMNS:
        for ship, value in zip(ships, struct.unpack_from(f"<{n}Q", payload, at)):
            ship[name] = value
        at += 8 * n
    for name in F64_COLUMNS:
        for ship, value in zip(ships, struct.unpack_from(f"<{n}d", payload, at)):
            ship[name] = value
        at += 8 * n
    for i, ship in enumerate(ships):
        ship["status"] = STATUS[payload[at + i]]
        flags = payload[at + n + i]
        held = ship.pop("autopilot_heading_deg")
        ship["autopilot"] = {"engaged": bool(flags & 1)}
        if flags & 2:
            ship["autopilot"]["heading_deg"] = held
    header = {"tick": tick, "sim_time_s": sim_time_s, "first": first, "total": total}
    return header, ships


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--connect", default="tcp/127.0.0.1:7447")
    parser.add_argument("--prefix", default="wheelhouse")
    parser.add_argument("--frames", type=int, default=20)
    parser.add_argument("--timeout", type=float, default=15.0)
    parser.add_argument("--check-json", action="store_true")
    args = parser.parse_args()

    config = zenoh.Config()
    config.insert_json5("mode", json.dumps("client"))
    config.insert_json5("connect/endpoints", json.dumps([args.connect]))
    config.insert_json5("scouting/multicast/enabled", "false")
    config.insert_json5("scouting/gossip/enabled", "false")
    lock = threading.Lock()
    frames = []
    json_states = {}  # (id, tick) -> state
    done = threading.Event()

    def on_frame(sample):
        with lock:
            if len(frames) < args.frames:
                frames.append(bytes(sample.payload.to_bytes()))
            if len(frames) >= args.frames:
                done.set()

    def on_state(sample):
        state = json.loads(bytes(sample.payload.to_bytes()))
        with lock:
            json_states[(state["id"], state["tick"])] = state

    with zenoh.open(config) as session:
        subscribers = [session.declare_subscriber(f"{args.prefix}/fleet/frame", on_frame)]
        if args.check_json:
            subscribers.append(
                session.declare_subscriber(f"{args.prefix}/ships/*/state", on_state))
        if not done.wait(args.timeout):
            print(f"only {len(frames)} of {args.frames} frames in {args.timeout} s",
                  file=sys.stderr)
            return 2
        time.sleep(0.5)  # the JSON states of the last frames' ticks
        with lock:
            frames_now, states_now = list(frames), dict(json_states)
    checked = 0
    for payload in frames_now:
        try:
            header, ships = decode(payload)
        except (ValueError, KeyError, IndexError, struct.error) as e:
            print(f"bad frame: {e}", file=sys.stderr)
            return 1
        first = ships[0] if ships else {}
        print(f"tick {header['tick']}: ships {header['first']}..{header['first'] + len(ships)}"
              f" of {header['total']}; {first.get('id')} at {first.get('lat_deg')},"
              f" {first.get('lon_deg')}")
        for ship in ships:
            if ship["tick"] != header["tick"]:
                print(f"{ship['id']}: tick {ship['tick']} in the frame of {header['tick']}",
                      file=sys.stderr)
                return 1
            other = states_now.get((ship["id"], ship["tick"]))
            if args.check_json and other is not None:
                if other != ship:
                    print(f"{ship['id']} tick {ship['tick']}: frame {ship} json {other}",
                          file=sys.stderr)
                    return 1
                checked += 1
    if args.check_json:
        print(f"checked {checked} states against their JSON")
    return 0


if __name__ == "__main__":
    sys.exit(main())
