#!/usr/bin/python3
"""The machine's wake-up latency floor, under the measurement -> waypoint path.
  bench/wakeup_floor.py [--loops 20000] [--out FILE]      (as root; needs cyclictest: apt-get install rt-tests)
cyclictest (rt-tests) wakes one thread every 1 ms for --loops times and measures how late each
wake-up is, at SCHED_OTHER and at SCHED_FIFO 20, with nothing else running. A step's path is a
chain of about ten such wake-ups (an agent's timer; in the fusion, the mapper, the planner and
each agent a middleware receive thread, then the process's own thread), so a path's 99th
percentile cannot be below what one wake-up in a hundred costs here. Prints p50 / p90 / p99 /
p99.9 / max in microseconds per policy."""
import argparse, json, shutil, subprocess, sys
from _lib import write_json



def run(loops, fifo):
    cmd = ["cyclictest", "-m", "-q", "-t", "1", "-i", "1000", "-l", str(loops), "-h", "20000"]
    if fifo:
        cmd += ["-p", "20"]
    text = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    hist = {}
    for line in text.splitlines():
        parts = line.split()
        if line.startswith("#") or len(parts) < 2 or not parts[0].isdigit():
            continue
        if int(parts[1]):
            hist[int(parts[0])] = int(parts[1])
    n = sum(hist.values())
    out, seen = {}, 0
    for us in sorted(hist):
        seen += hist[us]
        for name, q in (("p50", 0.5), ("p90", 0.9), ("p99", 0.99), ("p99.9", 0.999)):
            if name not in out and seen >= q * n:
                out[name] = us
    overflow = [l for l in text.splitlines() if l.startswith("# Max Latencies")]
    out["max"] = max(int(x) for x in overflow[0].split(":")[1].split()) if overflow else max(hist)
    out["n"] = n
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--loops", type=int, default=20000)
    ap.add_argument("--out", default="-")
    a = ap.parse_args()
    if not shutil.which("cyclictest"):
        sys.exit("bench/wakeup_floor.py: cyclictest not found (apt-get install rt-tests)")
    doc = {"interval_us": 1000, "loops": a.loops, "policies": {"SCHED_OTHER": run(a.loops, False), "SCHED_FIFO 20": run(a.loops, True)}}
    write_json(doc, a.out)
    for policy, st in doc["policies"].items():
        print(f"{policy}: " + ", ".join(f"{k} {v} us" for k, v in st.items() if k != "n"), file=sys.stderr)


if __name__ == "__main__":
    main()
