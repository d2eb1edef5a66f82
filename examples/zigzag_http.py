#!/usr/bin/env python3
"""Run a 10/10 zigzag on a live Wheelhouse ship over the HTTP API and print its overshoots.

    python3 examples/zigzag_http.py [--base http://127.0.0.1:8080] [--model kvlcc2-l7]
                                    [--rudder 10] [--heading 10] [--time-scale 20]

Standard library only. It creates a ship, runs the session faster than real time while the
manoeuvre runs, prints the IMO figures the server measured, and removes the ship.
"""
import argparse
import json
import sys
import time
import urllib.error
import urllib.request


def call(base, method, path, body=None, token=None):
    data = None if body is None else json.dumps(body).encode()
    req = urllib.request.Request(base + path, data=data, method=method)
    if token:
        req.add_header("Authorization", "Bearer " + token)
    try:
        with urllib.request.urlopen(req, timeout=30) as resp:
            text = resp.read()
            return resp.status, (json.loads(text) if text else None)
    except urllib.error.HTTPError as e:
        return e.code, json.loads(e.read() or b"null")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--base", default="http://127.0.0.1:8080")
    p.add_argument("--model", default="kvlcc2-l7")
    p.add_argument("--rudder", type=float, default=10.0)
    p.add_argument("--heading", type=float, default=10.0)
    p.add_argument("--first", choices=["starboard", "port"], default="starboard")
    p.add_argument("--time-scale", type=float, default=20.0)
    p.add_argument("--token", default=None)
    p.add_argument("--timeout", type=float, default=120.0, help="wall seconds to wait")
    a = p.parse_args()

    status, ship = call(a.base, "POST", "/api/v1/ships", {"model": a.model}, a.token)
    if status != 201:
        sys.exit(f"cannot create a ship: {status} {ship}")
    sid = ship["id"]
    try:
        call(a.base, "PUT", "/api/v1/sim", {"time_scale": a.time_scale}, a.token)
        status, m = call(a.base, "POST", f"/api/v1/ships/{sid}/manoeuvres",
                         {"kind": "zigzag", "rudder_deg": a.rudder, "heading_deg": a.heading,
                          "first": a.first}, a.token)
        if status != 201:
            sys.exit(f"cannot start the zigzag: {status} {m}")
        deadline = time.monotonic() + a.timeout
        while m["state"] not in ("done", "cancelled", "failed"):
            if time.monotonic() > deadline:
                sys.exit(f"the zigzag did not finish in {a.timeout} s: {m}")
            time.sleep(0.2)
            _, m = call(a.base, "GET", f"/api/v1/ships/{sid}/manoeuvres/{m['id']}", token=a.token)
        if m["state"] != "done":
            sys.exit(f"the zigzag ended {m['state']}: {m.get('reason')}")
        r = m["result"]
        print(f"{a.model} zigzag {a.rudder:g}/{a.heading:g} ({a.first} first)")
        print(f"first overshoot  {r['first_overshoot_deg']:.2f} deg")
        print(f"second overshoot {r['second_overshoot_deg']:.2f} deg")
        print(f"initial turning  {r['initial_turning_time_s']:.2f} s")
        print(json.dumps(r))
    finally:
        call(a.base, "PUT", "/api/v1/sim", {"time_scale": 1.0}, a.token)
        call(a.base, "DELETE", f"/api/v1/ships/{sid}", token=a.token)


if __name__ == "__main__":
    main()
