#!/usr/bin/env python3
"""Cost of a session spread over two processes (issue 9), on loopback.

Starts one `wheelhouse` process with SHIPS ships (alone), measures its CPU per ship and
tick; then two processes sharing 2 x SHIPS ships (--shard 1/2 and 2/2, peer mode), measures
each one's CPU per owned ship and tick, and the helm latency of an order sent to the process
that owns the ship (direct) and to the other one (forwarded over Zenoh), as seen by an HTTP
client (request to 202). Every state is recorded. Prints one JSON object.

    python3 docs/bench_cluster.py [--binary target/release/wheelhouse] [--ships 1000]
        [--hz 10] [--seconds 10] [--orders 50]

Bounded: every process is stopped at the end, and each wait gives up after a minute.
"""

import argparse
import json
import os
import shutil
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def config_text(ships, hz):
    lines = [
        "[session]",
        f"tick_hz = {hz}",
        f"max_ships = {ships + 10}",
        "",
    ]
    for i in range(ships):
        lines += [
            "[[ships]]",
            f'id = "s{i}"',
            'model = "kvlcc2"',
            f"lat_deg = {35.3 + (i % 100) * 0.002:.4f}",
            f"lon_deg = {139.7 + (i // 100) * 0.002:.4f}",
            "speed_mps = 7.0",
            "rps = 1.6",
            "",
        ]
    return "\n".join(lines)


class Server:
    def __init__(self, binary, config, workdir, extra):
        self.zenoh = f"tcp/127.0.0.1:{free_port()}"
        args = [binary, "serve", "--config", config, "--http", "127.0.0.1:0",
                "--zenoh-listen", self.zenoh, "--record-dir", workdir] + extra
        self.proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                     text=True)
        deadline = time.time() + 60
        self.api = None
        while self.api is None:
            if time.time() > deadline:
                raise SystemExit("the server did not print its address")
            line = self.proc.stdout.readline()
            if line.strip().startswith("http:"):
                self.api = line.split(":", 1)[1].strip()

    def cpu_s(self):
        with open(f"/proc/{self.proc.pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")

    def get(self, path):
        with urllib.request.urlopen(self.api + path, timeout=20) as r:
            return json.load(r)

    def post(self, path, body):
        req = urllib.request.Request(self.api + path, data=json.dumps(body).encode(),
                                     method="POST")
        with urllib.request.urlopen(req, timeout=20) as r:
            return r.status

    def stop(self):
        self.proc.send_signal(signal.SIGTERM)
        try:
            self.proc.wait(timeout=60)
        except subprocess.TimeoutExpired:
            self.proc.kill()


def wait_for(what, check):
    deadline = time.time() + 60
    while not check():
        if time.time() > deadline:
            raise SystemExit(f"timed out waiting until {what}")
        time.sleep(0.2)


def measure(servers, seconds):
    """CPU seconds per owned ship per tick of each server over `seconds`."""
    before = [(s.cpu_s(), s.get("/sim")["tick"]) for s in servers]
    time.sleep(seconds)
    after = [(s.cpu_s(), s.get("/sim")["tick"]) for s in servers]
    out = []
    for s, (c0, t0), (c1, t1) in zip(servers, before, after):
        owned = s.owned
        ticks = t1 - t0
        out.append({
            "ships_owned": owned,
            "ticks": ticks,
            "cpu_percent": round(100 * (c1 - c0) / seconds, 1),
            "cpu_us_per_ship_tick": round(1e6 * (c1 - c0) / max(1, ticks * owned), 2),
        })
    return out


def latencies(server, ship, orders):
    times = []
    for i in range(orders):
        t = time.perf_counter()
        status = server.post(f"/ships/{ship}/helm", {"rudder_deg": (i % 20) - 10})
        times.append((time.perf_counter() - t) * 1e3)
        assert status == 202, status
        # Under the default [limits] orders_per_s (20) of the ship's Zenoh sender bucket.
        time.sleep(0.06)
    times.sort()
    return {"p50_ms": round(statistics.median(times), 3),
            "p99_ms": round(times[min(len(times) - 1, int(len(times) * 0.99))], 3)}


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--binary", default="target/release/wheelhouse")
    p.add_argument("--ships", type=int, default=1000, help="ships per process")
    p.add_argument("--hz", type=float, default=10.0)
    p.add_argument("--seconds", type=float, default=10.0)
    p.add_argument("--orders", type=int, default=50)
    args = p.parse_args()
    work = tempfile.mkdtemp(prefix="wheelhouse-bench-cluster-")
    servers = []
    try:
        alone_cfg = os.path.join(work, "alone.toml")
        with open(alone_cfg, "w") as f:
            f.write(config_text(args.ships, args.hz))
        alone = Server(args.binary, alone_cfg, work, ["--process-id", "alone"])
        servers.append(alone)
        alone.owned = args.ships
        wait_for("the lone process runs", lambda: alone.get("/sim")["tick"] > 20)
        lone = measure([alone], args.seconds)[0]
        alone.stop()
        servers.remove(alone)

        both_cfg = os.path.join(work, "both.toml")
        with open(both_cfg, "w") as f:
            f.write(config_text(2 * args.ships, args.hz))
        a = Server(args.binary, both_cfg, work, ["--process-id", "pa", "--shard", "1/2"])
        servers.append(a)
        b = Server(args.binary, both_cfg, work,
                   ["--process-id", "pb", "--shard", "2/2", "--zenoh-connect", a.zenoh])
        servers.append(b)
        a.owned = b.owned = args.ships
        wait_for("both processes list every ship",
                 lambda: len(a.get("/ships")) == 2 * args.ships == len(b.get("/ships")))
        pair = measure([a, b], args.seconds)
        # s0 is shard 1's (process pa).
        direct = latencies(a, "s0", args.orders)
        forwarded = latencies(b, "s0", args.orders)
        print(json.dumps({
            "ships_per_process": args.ships,
            "hz": args.hz,
            "seconds": args.seconds,
            "alone": lone,
            "two_processes": pair,
            "helm_ack_direct": direct,
            "helm_ack_forwarded": forwarded,
            "forwarding_extra_p50_ms": round(forwarded["p50_ms"] - direct["p50_ms"], 3),
        }, indent=2))
    finally:
        for s in servers:
            s.stop()
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
