#!/usr/bin/env python3
"""Steer a live Wheelhouse ship from the keyboard over Zenoh.

    python3 examples/zenoh_keyboard.py SHIP [--connect tcp/127.0.0.1:7447] [--prefix wheelhouse]
                                       [--token T] [--user U --password P]
                                       [--rudder-step 5] [--rps-step 0.1] [--keys KEYS]

Keys: a / d or Left / Right: rudder 5 degrees to port / starboard; 0: midships;
w / s or Up / Down: engine revolutions up / down; x: stop the engine;
h: hold the present heading (the heading-hold autopilot; a rudder key disengages it);
q: quit. The ship's state is shown as it arrives on `{prefix}/ships/SHIP/state`, and
rejected orders as they are reported on `{prefix}/ships/SHIP/events`.

Every order is a put on `{prefix}/ships/SHIP/helm` with the JSON of the HTTP helm body
(`{"rudder_deg": R}`, `{"rps": N}`, `{"heading_deg": H}`); with `--token` it carries the
attachment `bearer <token>`. `--user/--password` log in with Zenoh's user/password
authentication, for a server with a `[zenoh] dictionary_file`.

Without a terminal (stdin not a TTY, or `--keys` given) the keys are read from `--keys` or
from stdin, sent one by one, and the script exits after the last one once the ship shows
its effect: exit 0 if it did, 1 if the ship did not take the last order in time (rejected,
or nothing arrived), so that a test or a shell script can drive it.

Needs the Zenoh Python API: `pip install eclipse-zenoh==1.10.2`.
"""
import argparse
import json
import os
import select
import sys
import threading
import time

try:
    import zenoh
except ImportError:
    sys.exit("the zenoh module is missing: pip install eclipse-zenoh==1.10.2")

# Arrow keys as terminals send them (ESC [ A..D), mapped to the letter keys.
ARROWS = {"A": "w", "B": "s", "C": "d", "D": "a"}


def keys_of(text):
    """The key presses in `text`: letters as they are, arrow escape sequences as letters."""
    out, i = [], 0
    while i < len(text):
        if text.startswith("\x1b[", i) and i + 2 < len(text) and text[i + 2] in ARROWS:
            out.append(ARROWS[text[i + 2]])
            i += 3
        elif text[i].isspace():
            i += 1
        else:
            out.append(text[i].lower())
            i += 1
    return out


class Ship:
    """What this client knows of the ship: its latest state and the orders it sent."""

    def __init__(self):
        self.lock = threading.Lock()
        self.state = None
        self.first_state = threading.Event()
        self.rejections = []
        self.rudder = None  # the last rudder order sent (None: take the ship's own)
        self.rps = None
        self.holding = None  # the heading the autopilot was asked to hold

    def on_state(self, sample):
        try:
            state = json.loads(sample.payload.to_string())
        except ValueError:
            return
        with self.lock:
            self.state = state
        self.first_state.set()

    def on_event(self, sample):
        try:
            event = json.loads(sample.payload.to_string())
        except ValueError:
            return
        if event.get("kind") == "order_rejected":
            with self.lock:
                self.rejections.append(event)
        print(f"\r\nevent: {event.get('kind')}: {event.get('message')}", flush=True)

    def latest(self):
        with self.lock:
            return self.state

    def order_for(self, key, rudder_step, rps_step, max_rudder):
        """The helm order a key stands for, or None."""
        state = self.latest() or {}
        if key in "ad0":
            base = self.rudder if self.rudder is not None else state.get("rudder_order_deg", 0.0)
            target = 0.0 if key == "0" else base + (rudder_step if key == "d" else -rudder_step)
            self.rudder = max(-max_rudder, min(max_rudder, round(target, 3)))
            self.holding = None
            return {"rudder_deg": self.rudder}
        if key in "wsx":
            base = self.rps if self.rps is not None else state.get("rps_order", 0.0)
            target = 0.0 if key == "x" else base + (rps_step if key == "w" else -rps_step)
            self.rps = round(target, 4)
            return {"rps": self.rps}
        if key == "h" and "heading_deg" in state:
            self.holding = round(state["heading_deg"], 2)
            self.rudder = None  # the autopilot moves the rudder from now on
            return {"heading_deg": self.holding}
        return None

    def shows_orders(self):
        """Whether the latest state shows every order sent (the autopilot where it tells)."""
        state = self.latest()
        if state is None:
            return False
        if self.rudder is not None and abs(state.get("rudder_order_deg", 1e9) - self.rudder) > 1e-6:
            return False
        if self.rps is not None and abs(state.get("rps_order", 1e9) - self.rps) > 1e-6:
            return False
        autopilot = state.get("autopilot")
        if self.holding is not None and isinstance(autopilot, dict):
            return bool(autopilot.get("engaged"))
        return True


def state_line(s):
    return (f"{s['id']} tick {s['tick']}  hdg {s['heading_deg']:6.1f}  "
            f"stw {s.get('stw_kn', 0.0):5.2f} kn  rudder {s['rudder_deg']:+5.1f} "
            f"(order {s['rudder_order_deg']:+5.1f})  rps {s['rps']:6.3f} "
            f"(order {s['rps_order']:6.3f})  {s.get('status', '')}")


def open_session(a):
    conf = zenoh.Config()
    conf.insert_json5("mode", '"client"')
    conf.insert_json5("connect/endpoints", json.dumps([a.connect]))
    # The network rule: no discovery, only the endpoint given.
    conf.insert_json5("scouting/multicast/enabled", "false")
    conf.insert_json5("scouting/gossip/enabled", "false")
    if a.user is not None:
        conf.insert_json5("transport/auth/usrpwd/user", json.dumps(a.user))
        conf.insert_json5("transport/auth/usrpwd/password", json.dumps(a.password))
    return zenoh.open(conf)


def read_keys_from_terminal(send):
    """Raw key presses until q (or Ctrl-C), the terminal restored whatever happens."""
    import termios
    import tty

    fd = sys.stdin.fileno()
    saved = termios.tcgetattr(fd)
    try:
        tty.setcbreak(fd)
        while True:
            if not select.select([fd], [], [], 0.1)[0]:
                continue
            text = os.read(fd, 16).decode(errors="ignore")
            for key in keys_of(text):
                if key == "q" or key == "\x03":
                    return
                send(key)
    finally:
        termios.tcsetattr(fd, termios.TCSADRAIN, saved)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("ship", help="the ship's id")
    p.add_argument("--connect", default="tcp/127.0.0.1:7447", help="the server's Zenoh endpoint")
    p.add_argument("--prefix", default="wheelhouse")
    p.add_argument("--token", default=None, help="sent as the attachment `bearer <token>`")
    p.add_argument("--user", default=None, help="Zenoh user/password authentication")
    p.add_argument("--password", default=None)
    p.add_argument("--rudder-step", type=float, default=5.0, help="degrees per key")
    p.add_argument("--max-rudder", type=float, default=35.0, help="degrees")
    p.add_argument("--rps-step", type=float, default=0.1, help="revolutions per second per key")
    p.add_argument("--keys", default=None, help="keys to send instead of reading the keyboard")
    p.add_argument("--key-interval", type=float, default=0.2, help="seconds between scripted keys")
    p.add_argument("--timeout", type=float, default=15.0,
                   help="seconds to wait for the first state, and for the last order's effect")
    a = p.parse_args()
    if (a.user is None) != (a.password is None):
        p.error("--user and --password go together")

    scripted = a.keys is not None or not sys.stdin.isatty()
    if not scripted:
        print(__doc__.split("\n\n")[2], flush=True)  # the keys, before the state line
    ship = Ship()
    base = f"{a.prefix}/ships/{a.ship}"
    try:
        session = open_session(a)
    except Exception as e:  # zenoh.ZError: the server refused us or is not there
        sys.exit(f"cannot open a zenoh session to {a.connect}: {e}")
    with session:
        last_print = [0.0]

        def on_state(sample):
            ship.on_state(sample)
            s, now = ship.latest(), time.monotonic()
            if s is None:
                return
            if not scripted:
                print("\r" + state_line(s) + "\x1b[K", end="", flush=True)
            elif now - last_print[0] >= 0.5:  # a log, not a flood of ten lines a second
                last_print[0] = now
                print(state_line(s), flush=True)

        subs = [session.declare_subscriber(f"{base}/state", on_state),
                session.declare_subscriber(f"{base}/events", ship.on_event)]
        attachment = None if a.token is None else f"bearer {a.token}"

        def send(key):
            order = ship.order_for(key, a.rudder_step, a.rps_step, a.max_rudder)
            if order is None:
                return
            session.put(f"{base}/helm", json.dumps(order), attachment=attachment)
            if scripted:
                print(f"sent {json.dumps(order)}", flush=True)

        # Orders are relative to the ship's own (rudder 5 more than now), so wait for it.
        if not ship.first_state.wait(a.timeout):
            sys.exit(f"no state of ship {a.ship!r} on {base}/state within {a.timeout} s")
        if not scripted:
            try:
                read_keys_from_terminal(send)
            except KeyboardInterrupt:
                pass
            print()
            return 0
        text = a.keys if a.keys is not None else sys.stdin.read()
        for key in keys_of(text):
            if key == "q":
                break
            send(key)
            time.sleep(a.key_interval)
        deadline = time.monotonic() + a.timeout
        while not ship.shows_orders() and not ship.rejections and time.monotonic() < deadline:
            time.sleep(0.05)
        # A rejection is reported after the tick that judged the order: give it one more
        # moment to arrive before calling the orders taken.
        time.sleep(0.3)
        final = ship.latest()
        print("final: " + state_line(final), flush=True)
        for sub in subs:
            sub.undeclare()
        if ship.rejections:
            print(f"rejected: {ship.rejections[-1].get('message')}", file=sys.stderr)
            return 1
        if not ship.shows_orders():
            print(f"the ship did not show the orders within {a.timeout} s", file=sys.stderr)
            return 1
        return 0


if __name__ == "__main__":
    sys.exit(main())
