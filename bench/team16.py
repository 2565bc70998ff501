#!/usr/bin/python3
"""Teams of 16 (and 64) over DDS on this machine.
  bench/team16.py [--vendors fast,cyclone] [--scenarios team16,team16_consensus] [--rate 5]
                  [--discovery simple|server] [--out FILE]

Per vendor and scenario (deploy/scenarios/team16.json: 4 formations of 4 agents, one map, 25
processes; team16_consensus.json: the same with one consensus share per agent and no fusion;
team64.json: 16 formations of 4, 97 processes), every launch with --discovery MODE, in
its own network namespace (tests/dds/netns_run.sh; as root):
  - lockstep over DDS against coplan-sim: every trace value within 1e-9 (relative, at least 1) of
    coplan-sim's (the rule of the equivalence tests); the script fails if not;
  - realtime at --rate steps/s with --latency: what the mission missed (summary.json), the
    measurement -> waypoint latency over the agents (latency_agent_*.json), and per process its CPU
    seconds and peak resident memory (processes.json, from wait4; a process's resident memory
    includes the pages of the shared truth file it touched, which all processes share)."""
import argparse, csv, glob, json, os, statistics, subprocess, sys, tempfile, time
from _lib import BIN, NETNS, ROOT, write_json


TRACE_REL_TOL = 1e-9  # the equivalence tests' rule (tests/run_test_util.hpp kTraceRelTol)
COUNTERS = ["missing_readings", "missing_estimates", "missing_parameters", "agent_missed_waypoints", "lost_agents"]


DISCOVERY = []  # --discovery MODE for every launch (main)


def launch(config, vendor, out, *extra):
    cmd = [NETNS, os.path.join(BIN, "coplan-launch"), "--config", config, "--dds", vendor, "--out", out, "--no-figures"] + DISCOVERY + list(extra)
    t0 = time.monotonic()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.monotonic() - t0


def worst_trace_difference(a, b):
    """The largest |u - v| / max(1, |u|, |v|) over two traces (inf when their shapes differ)."""
    with open(a) as f:
        x = list(csv.reader(f))
    with open(b) as f:
        y = list(csv.reader(f))
    if len(x) != len(y) or x[0] != y[0]:
        return float("inf")
    worst = 0.0
    for r, s in zip(x[1:], y[1:]):
        if len(r) != len(s):
            return float("inf")
        for u, v in zip(map(float, r), map(float, s)):
            worst = max(worst, abs(u - v) / max(1.0, abs(u), abs(v)))
    return worst


def per_role(processes):
    """CPU seconds (user + system) and peak resident MiB per role: median and max over its processes."""
    roles = {}
    for p in processes:
        if p.get("done"):
            roles.setdefault(p["role"], []).append((p["cpu_user_s"] + p["cpu_sys_s"], p["max_rss_mib"]))
    return {r: {"processes": len(v), "cpu_s_median": statistics.median(c for c, _ in v), "cpu_s_max": max(c for c, _ in v),
                "max_rss_mib_median": statistics.median(m for _, m in v), "max_rss_mib_max": max(m for _, m in v)}
            for r, v in roles.items()}


def realtime(config, vendor, rate, out):
    wall = launch(config, vendor, out, "--mode", "realtime", "--set", f"runtime.rate={rate}", "--latency")
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    with open(os.path.join(out, "processes.json")) as f:
        procs = json.load(f)["processes"]
    lat = []
    for path in sorted(glob.glob(os.path.join(out, "latency_agent_*.json"))):
        with open(path) as f:
            lat.append(json.load(f))
    row = {k: s.get(k, 0) for k in COUNTERS}
    shares = [json.load(open(p)) for p in sorted(glob.glob(os.path.join(out, "share_agent_*.json")))]
    if shares:  # consensus mode: the messages the shares expected and missed
        row["consensus_messages_expected"] = sum(x["consensus_messages_expected"] for x in shares)
        row["consensus_messages_missed"] = sum(x["consensus_messages_missed"] for x in shares)
    row.update({"steps": s["steps"], "run_wall_s": wall, "agents_reporting_latency": len(lat),
                "latency_p50_ms_median": statistics.median(l["p50_ms"] for l in lat) if lat else None,
                "latency_p99_ms_max": max(l["p99_ms"] for l in lat) if lat else None,
                "latency_max_ms": max(l["max_ms"] for l in lat) if lat else None,
                "cpu_s_total": sum(p["cpu_user_s"] + p["cpu_sys_s"] for p in procs if p.get("done")),
                "roles": per_role(procs), "theta": {k: v["estimate"] for k, v in s["theta"].items()},
                "final_rel": s["rmse"]["final_rel"]})
    return row


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--vendors", default="fast,cyclone")
    ap.add_argument("--scenarios", default="team16,team16_consensus")
    ap.add_argument("--rate", type=float, default=5)
    ap.add_argument("--discovery", default="simple", choices=["simple", "server"], help="every launch's --discovery")
    ap.add_argument("--out", default="-")
    a = ap.parse_args()
    DISCOVERY[:] = ["--discovery", a.discovery]
    doc = {"rate": a.rate, "discovery": a.discovery, "runs": {}}
    if a.out != "-" and os.path.exists(a.out):  # rows of other scenarios or vendors are kept
        with open(a.out) as f:
            doc["runs"] = json.load(f).get("runs", {})
    with tempfile.TemporaryDirectory() as tmp:
        for name in a.scenarios.split(","):
            config = os.path.join(ROOT, "deploy", "scenarios", name + ".json")
            sim = os.path.join(tmp, name + "_sim")
            subprocess.run([os.path.join(BIN, "coplan-sim"), "--config", config, "--out", sim, "--quiet", "--no-figures"],
                           check=True, stdout=subprocess.DEVNULL)
            for vendor in a.vendors.split(","):
                lock = os.path.join(tmp, f"{name}_{vendor}_lockstep")
                lock_wall = launch(config, vendor, lock, "--mode", "lockstep")
                diff = worst_trace_difference(os.path.join(sim, "trace.csv"), os.path.join(lock, "trace.csv"))
                if not diff <= TRACE_REL_TOL:
                    sys.exit(f"team16.py: {name} on {vendor}: lockstep trace differs from coplan-sim's (worst relative {diff:g})")
                row = {"lockstep": {"run_wall_s": lock_wall, "worst_trace_rel_difference": diff}}
                print(f"{name} {vendor}: lockstep = coplan-sim (worst {diff:g}, {lock_wall:.1f} s)", file=sys.stderr)
                r = row["realtime"] = realtime(config, vendor, a.rate, os.path.join(tmp, f"{name}_{vendor}_realtime"))
                print(f"{name} {vendor}: realtime rate {a.rate:g}: missed readings {r['missing_readings']}, waypoints "
                      f"{r['agent_missed_waypoints']}, lost {r['lost_agents']}, consensus messages {r.get('consensus_messages_missed', '-')} "
                      f"of {r.get('consensus_messages_expected', '-')}; latency p50 {r['latency_p50_ms_median']} ms, "
                      f"p99 {r['latency_p99_ms_max']} ms; CPU {r['cpu_s_total']:.1f} s", file=sys.stderr)
                doc["runs"][f"{name}/{vendor}"] = row
    write_json(doc, a.out)


if __name__ == "__main__":
    main()
