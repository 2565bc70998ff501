#!/usr/bin/python3
"""Real time at the scenario's rate (default 20 steps/s), per estimator: what the mission misses.
  bench/realtime_misses.py [--runs N] [--estimators paper,ensemble,source] [--dds fast] [--consensus] [--out FILE]

Each run is coplan-launch --mode realtime on deploy/scenarios/default.json in its own network
namespace (tests/dds/netns_run.sh; as root). Per run it takes from summary.json the readings the
mapper did not get in time (missing_readings, and missing_measurements where the estimator takes
raw readings), the estimates and parameters it missed, the waypoints the agents missed
(agent_missed_waypoints), the agents declared lost, and whether the run's theta-hat equals the
lockstep coplan-sim one (a realtime run that missed nothing computes the same numbers).
With --consensus the fusion is the agents' consensus (ring, L = 3, one share per agent): each run
also gives the consensus messages the shares expected and missed (share_agent_<id>.json), and the
figures are the missed share's median, 90th percentile and worst over the runs, and the largest
relative difference of a share's final D-hat from the shares' mean, worst over the runs."""
import argparse, glob, json, os, subprocess, sys, tempfile
from _lib import BIN, ROOT, pct, write_json


SCENARIO = os.path.join(ROOT, "deploy", "scenarios", "default.json")
COUNTERS = ["missing_readings", "missing_measurements", "missing_estimates", "missing_parameters",
            "agent_missed_waypoints", "lost_agents"]


def summary(path):
    with open(os.path.join(path, "summary.json")) as f:
        return json.load(f)


CONSENSUS = ["--set", "fusion.mode=consensus", "--set", "fusion.graph=ring", "--set", "fusion.consensus_iterations=3"]


def consensus_counts(out, row):
    """The consensus messages the shares expected and missed (consensus mode only)."""
    shares = [json.load(open(p)) for p in sorted(glob.glob(os.path.join(out, "share_agent_*.json")))]
    if not shares:
        return
    row["consensus_messages_expected"] = sum(x["consensus_messages_expected"] for x in shares)
    row["consensus_messages_missed"] = sum(x["consensus_messages_missed"] for x in shares)
    row["consensus_missed_share"] = row["consensus_messages_missed"] / max(1, row["consensus_messages_expected"])
    # How far the shares' final D-hat are apart: largest |D_i - mean| / mean.
    d = [x["theta"]["lap"] for x in shares]
    mean = sum(d) / len(d)
    row["share_disagreement_d"] = max(abs(v - mean) for v in d) / mean


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--estimators", default="paper,ensemble,source")
    ap.add_argument("--dds", default="fast")
    ap.add_argument("--consensus", action="store_true")
    ap.add_argument("--out", default="-")
    a = ap.parse_args()
    doc = {"scenario": "default", "dds": a.dds, "runs": a.runs, "fusion": "consensus" if a.consensus else "central", "estimators": {}}
    with tempfile.TemporaryDirectory() as tmp:
        for est in a.estimators.split(","):
            sets = ["--set", f"estimator.kind={est}"] + (CONSENSUS if a.consensus else [])
            ref = os.path.join(tmp, f"{est}_sim")
            subprocess.run([os.path.join(BIN, "coplan-sim"), "--config", SCENARIO, "--out", ref, "--quiet", "--no-figures"] + sets,
                           check=True, stdout=subprocess.DEVNULL)
            want = summary(ref)["theta"]
            rows = []
            for i in range(a.runs):
                out = os.path.join(tmp, f"{est}_{i}")
                p = subprocess.run([os.path.join(ROOT, "tests", "dds", "netns_run.sh"), os.path.join(BIN, "coplan-launch"), "--config",
                                    SCENARIO, "--out", out, "--mode", "realtime", "--no-figures", "--dds", a.dds] + sets,
                                   stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
                if p.returncode != 0:
                    rows.append({"failed": p.stderr.strip()[-300:]})
                    print(f"{est} run {i}: FAILED (exit {p.returncode})", file=sys.stderr)
                    continue
                s = summary(out)
                row = {c: s.get(c, 0) for c in COUNTERS}
                row["theta_equals_lockstep"] = all(s["theta"][t]["estimate"] == want[t]["estimate"] for t in want)
                row["wall_s"] = s.get("wall_s")
                consensus_counts(out, row)
                rows.append(row)
                print(f"{est} run {i}: " + " ".join(f"{c} {row[c]:g}" for c in COUNTERS) +
                      f" theta_equals_lockstep {row['theta_equals_lockstep']}" +
                      (f" consensus missed {row['consensus_messages_missed']:g} of {row['consensus_messages_expected']:g}"
                       if "consensus_messages_expected" in row else ""), file=sys.stderr)
            doc["estimators"][est] = rows
            shares = sorted(r["consensus_missed_share"] for r in rows if "consensus_missed_share" in r)
            if shares:
                doc.setdefault("consensus_missed_share", {})[est] = {
                    "median": pct(shares, 50), "p90": pct(shares, 90), "worst": shares[-1]}
    write_json(doc, a.out)


if __name__ == "__main__":
    main()
