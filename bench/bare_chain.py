#!/usr/bin/python3
"""The measurement -> waypoint path with no middleware at all: what this machine
allows any design.
  bench/bare_chain.py [--steps 575] [--rate 20] [--fifo 20] [--cpus LIST] [--keep-awake] [--runs 1] [--out FILE]
                      (as root, in its own network namespace: tests/dds/netns_run.sh python3 bench/bare_chain.py)
Seven processes in the mission's shape exchange plain UDP datagrams on loopback: four agents, each
at the step's tick, send a reading to the fusion; the fusion, once it holds all four, sends an
estimate to the mapper and the planner; the mapper sends a probe to the planner; the planner, once
it holds both, sends each agent its waypoint. Every hop is one blocking recv woken by one datagram
(a DDS hop has two wake-ups: the middleware's receive thread, then the process's), and each
process does no work beyond its sends. Prints p50 / p99 / max of the agents' reading -> waypoint
time and of the readings' spread at the tick, in ms; with --fifo P every process runs at
SCHED_FIFO P (as runtime.rt_priority); --cpus 0 pins every process to CPU 0 (no wake-up crosses
CPUs); --keep-awake runs one SCHED_IDLE spinner per CPU (as runtime.keep_awake) beside the chain."""
import argparse, json, os, socket, struct, sys, time
from _lib import pct, write_json


AGENTS = 4
MSG = struct.Struct("<ii")  # step, sender


def spinner(cpu):
    os.sched_setaffinity(0, {cpu})
    os.sched_setscheduler(0, os.SCHED_IDLE, os.sched_param(0))
    while True:
        pass


def child(role, socks, addr, a, t0, out_w):
    if a.cpus:
        os.sched_setaffinity(0, a.cpus)
    if a.fifo:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(a.fifo))
    me = socks[role]
    me.settimeout(2.0)
    period = 1.0 / a.rate
    rows = []
    try:
        if role.startswith("agent"):
            i = int(role[5:])
            for k in range(a.steps):
                left = t0 + k * period - time.monotonic()
                if left > 0:
                    time.sleep(left)
                sent = time.monotonic_ns()
                me.sendto(MSG.pack(k, i), addr["fusion"])
                while True:
                    step, _ = MSG.unpack(me.recv(64))
                    if step >= k:
                        break
                rows.append((k, sent, time.monotonic_ns()))
        elif role == "fusion":
            for k in range(a.steps):
                got = set()
                while len(got) < AGENTS:
                    step, who = MSG.unpack(me.recv(64))
                    if step == k:
                        got.add(who)
                for peer in ("mapper", "planner"):
                    me.sendto(MSG.pack(k, 0), addr[peer])
        elif role == "mapper":
            for k in range(a.steps):
                while MSG.unpack(me.recv(64))[0] != k:
                    pass
                me.sendto(MSG.pack(k, 1), addr["planner"])
        elif role == "planner":
            for k in range(a.steps):
                got = set()
                while len(got) < 2:
                    step, who = MSG.unpack(me.recv(64))
                    if step == k:
                        got.add(who)
                for j in range(AGENTS):
                    me.sendto(MSG.pack(k, 9), addr[f"agent{j}"])
    except socket.timeout:
        pass  # a lost datagram ends this process's part; its steps are missing from the figures
    os.write(out_w, (json.dumps({"role": role, "rows": rows}) + "\n").encode())
    os._exit(0)


def run(a):
    roles = [f"agent{i}" for i in range(AGENTS)] + ["fusion", "mapper", "planner"]
    socks = {}
    for r in roles:
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        s.bind(("127.0.0.1", 0))
        socks[r] = s
    addr = {r: s.getsockname() for r, s in socks.items()}
    spinners = []
    if a.keep_awake:
        for cpu in sorted(os.sched_getaffinity(0)):
            pid = os.fork()
            if pid == 0:
                spinner(cpu)
            spinners.append(pid)
    out_r, out_w = os.pipe()
    t0 = time.monotonic() + 1.0
    pids = []
    for r in roles:
        pid = os.fork()
        if pid == 0:
            os.close(out_r)
            child(r, socks, addr, a, t0, out_w)
        pids.append(pid)
    os.close(out_w)
    text = b""
    while True:
        chunk = os.read(out_r, 1 << 16)
        if not chunk:
            break
        text += chunk
    for pid in pids:
        os.waitpid(pid, 0)
    for pid in spinners:
        os.kill(pid, 9)
        os.waitpid(pid, 0)
    sent_by_step, e2e = {}, []
    for line in text.decode().splitlines():
        d = json.loads(line)
        for k, sent, got in d["rows"]:
            e2e.append((got - sent) / 1e6)
            sent_by_step.setdefault(k, []).append(sent)
    spread = [(max(v) - min(v)) / 1e6 for v in sent_by_step.values() if len(v) == AGENTS]
    return e2e, spread


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=575)
    ap.add_argument("--rate", type=float, default=20)
    ap.add_argument("--fifo", type=int, default=0)
    ap.add_argument("--cpus", default="", help="comma-separated CPUs every process is pinned to")
    ap.add_argument("--keep-awake", action="store_true")
    ap.add_argument("--runs", type=int, default=1)
    ap.add_argument("--out", default="-")
    a = ap.parse_args()
    try:
        a.cpus = {int(c) for c in a.cpus.split(",")} if a.cpus else set()
    except ValueError:
        sys.exit(f"bench/bare_chain.py: --cpus {a.cpus}: expected CPU numbers separated by commas")
    if a.cpus - os.sched_getaffinity(0):
        sys.exit(f"bench/bare_chain.py: --cpus: CPUs {sorted(a.cpus - os.sched_getaffinity(0))} are not this process's to use")
    if a.steps < 1 or not a.rate > 0 or not 0 <= a.fifo <= 99 or a.runs < 1:
        sys.exit("bench/bare_chain.py: need --steps >= 1, --rate > 0, --fifo in [0, 99], --runs >= 1")
    e2e, spread = [], []
    for _ in range(a.runs):
        e, s = run(a)
        e2e += e
        spread += s
    doc = {"steps": a.steps, "rate": a.rate, "fifo": a.fifo, "runs": a.runs, "cpus": sorted(a.cpus or os.sched_getaffinity(0)),
           "keep_awake": a.keep_awake}
    for name, xs in (("end to end (agent's reading -> its waypoint)", e2e), ("readings spread (first to last sent)", spread)):
        doc[name] = {"n": len(xs), "p50_ms": pct(xs, 50), "p99_ms": pct(xs, 99), "max_ms": max(xs) if xs else None}
        print(f"bare chain {name}: p50 {doc[name]['p50_ms']:.3f} ms, p99 {doc[name]['p99_ms']:.3f} ms, "
              f"max {doc[name]['max_ms']:.2f} ms (n {len(xs)})", file=sys.stderr)
    write_json(doc, a.out)


if __name__ == "__main__":
    main()
