#!/usr/bin/python3
"""Discovery against team size, on one host: start-up time and start-up traffic.
  bench/discovery.py [--teams 4,16,64] [--vendors fast,cyclone] [--modes simple,server] [--runs N] [--out FILE]
(needs a build in ./build; root for the network namespaces)

Per team (4: default.json, 16: team16.json, 64: team64.json), vendor and --discovery mode, a
lockstep mission of a few steps runs in a fresh network namespace with only loopback
(tests/dds/netns_run.sh), so the loopback counters count this mission's traffic alone. Measured
from the launch to the first row of the mission's trace (every process found its peers and step
0 ran):
  - startup_s: that time;
  - startup_bytes / startup_packets: what loopback carried until then (discovery, and step 0's
    few samples; every byte on lo is sent once and received once: tx counts it once).
A run that fails (exit status not 0, or no trace row within --limit seconds) is recorded as such,
with the launcher's last line. Medians over --runs runs (the nearest-rank rule of _lib.pct)."""
import argparse, json, os, subprocess, sys, tempfile, time
from _lib import BIN, NETNS, ROOT, SCENARIOS, pct, write_json

TEAMS = {4: "default", 16: "team16", 64: "team64"}
# A mission of a team of 64 on 2 cores starts slowly: generous waits, so that start-up is measured
# rather than cut short by the defaults (startup 120 s, a silent agent 5 s, a missing input 60 s).
SLOW_START = ["--set", "runtime.startup_timeout_s=600", "--set", "runtime.agent_timeout_s=120",
              "--set", "runtime.step_timeout_s=600"]

# Inside the namespace: the mission in the background, a watcher that notes the time and the
# loopback counters when the trace's first data row appears, then the mission's exit status.
SCRIPT = r'''
out="$1"; shift
# This namespace's loopback counters (sysfs would show the caller's): transmitted bytes, packets.
lo_tx() { awk '$1 == "lo:" {print $10, $11}' /proc/net/dev; }
"$@" > "$out/launch.log" 2>&1 &
pid=$!
while kill -0 $pid 2>/dev/null; do
  if [ -f "$out/trace.csv" ] && [ "$(wc -l < "$out/trace.csv")" -ge 2 ]; then
    echo "$(date +%s.%N) $(lo_tx)" > "$out/first_row"; break
  fi
  sleep 0.05
done
wait $pid
echo $? > "$out/status"
'''


def run_one(team, vendor, mode, tmp, limit):
    out = tempfile.mkdtemp(prefix=f"t{team}_{vendor}_{mode}_", dir=tmp)
    launch = [os.path.join(BIN, "coplan-launch"), "--config", os.path.join(SCENARIOS, TEAMS[team] + ".json"),
              "--dds", vendor, "--discovery", mode, "--out", out, "--no-figures", "--set", "time.steps=3"] + SLOW_START
    t0 = time.time()
    try:
        subprocess.run([NETNS, "sh", "-c", SCRIPT, "sh", out] + launch, timeout=limit,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        return {"ok": False, "why": f"no end within {limit} s"}
    status = open(os.path.join(out, "status")).read().strip() if os.path.exists(os.path.join(out, "status")) else "?"
    log = open(os.path.join(out, "launch.log")).read().splitlines()
    first = os.path.join(out, "first_row")
    if status != "0" or not os.path.exists(first):
        return {"ok": False, "why": f"exit {status}: " + (log[-1][:160] if log else "")}
    t, b, p = open(first).read().split()
    return {"ok": True, "startup_s": float(t) - t0, "startup_bytes": int(b), "startup_packets": int(p)}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--teams", default="4,16,64")
    ap.add_argument("--vendors", default="fast,cyclone")
    ap.add_argument("--modes", default="simple,server")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--limit", type=float, default=600, help="seconds a run may take")
    ap.add_argument("--out", default="-")
    a = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="coplan_discovery_")
    rows = []
    for team in [int(t) for t in a.teams.split(",")]:
        for vendor in a.vendors.split(","):
            for mode in a.modes.split(","):
                runs = [run_one(team, vendor, mode, tmp, a.limit) for _ in range(a.runs)]
                ok = [r for r in runs if r["ok"]]
                row = {"agents": team, "vendor": vendor, "discovery": mode, "runs": len(runs), "completed": len(ok),
                       "failures": [r["why"] for r in runs if not r["ok"]]}
                for k in ("startup_s", "startup_bytes", "startup_packets"):
                    row[k] = pct([r[k] for r in ok], 50)
                    row[k + "_max"] = max((r[k] for r in ok), default=None)
                print(json.dumps(row), file=sys.stderr)
                rows.append(row)
    write_json({"bench": "discovery", "cores": os.cpu_count(), "runs": a.runs, "rows": rows}, a.out)


if __name__ == "__main__":
    main()
