#!/usr/bin/python3
"""Robots in the loop: what a team on robots maps against the same team simulated.
  bench/robots.py [--seeds 1-5] [--estimators paper,ensemble] [--kinds sim,k30-pty] [--vendors fast,cyclone]
                  [--steps 575] [--rate 20] [--out FILE]
  bench/robots.py --check FILE [--seed 1] [--check-kind sim]
  bench/robots.py --merge FILE [FILE ...] --out FILE

Per scenario seed (deploy/scenarios/default.json with seed = S: the sensor noise and the robots'
pose noise), estimator, robot kind and vendor: coplan-sim (lockstep, the simulated agents) and
coplan-launch --mode realtime --robots KIND --dds VENDOR in its own network namespace
(tests/dds/netns_run.sh; as root), with the robot defaults (pose noise 1 cm, reported as the
pose's covariance; a controller lag of one step) and no other setting. Per run: D-hat's error
relative to the simulated run's, the final relative map RMSE of both, and the invalid
measurements (the mapper's count, ensemble only). Per estimator, kind and vendor: the median,
90th percentile and worst |D err| and final_rel difference over the seeds, and the median signed
D err (the robots' bias).
--check: robots out of the box: on the given seed, every estimator's run on
--robots sim (or --check-kind: sim-ros2, ROS 2's robot topics), on every vendor, has D-hat within 10 % of the simulated agents' and a final
relative RMSE within 0.1 of theirs (every run of it, when --merge put repeated runs of the seed
together); exit 1 naming the run otherwise.
--merge: the runs of several results (the same steps and rate) in one, the statistics over all.
A real-time run of one seed is not repeatable (its path depends on timing): docs/NOTES.md, "Robots
and the paper's D-hat"."""
import argparse, json, os, subprocess, sys, tempfile
from _lib import BIN, NETNS, ROOT, pct, write_json


SCENARIO = os.path.join(ROOT, "deploy", "scenarios", "default.json")
VARIANTS = {"paper": [], "ensemble": ["--set", "estimator.kind=ensemble"]}
D_BOUND, MAP_BOUND = 0.10, 0.1  # robots out of the box: D-hat within 10 %, the final map within 0.1, of the simulated agents'


def check(path, seed, kind="sim"):
    with open(path) as f:
        doc = json.load(f)
    bad = 0
    for key, rows in doc["runs"].items():
        if not key.split("/")[1] == kind:
            continue
        for r in rows:
            if r["seed"] != seed:
                continue
            if "failed" in r:
                print(f"{key} seed {seed}: the run failed", file=sys.stderr)
                bad += 1
                continue
            dm = r["final_rel"] - r["final_rel_simulated"]
            ok = abs(r["d_err_rel"]) <= D_BOUND and dm <= MAP_BOUND
            bad += not ok
            print(f"{key} seed {seed}: D-hat {100 * r['d_err_rel']:+.1f} % (bound 10 %), final_rel {dm:+.3f} of the "
                  f"simulated agents' (bound +{MAP_BOUND}): {'ok' if ok else 'MISSED'}", file=sys.stderr)
    return 1 if bad else 0


def seeds(spec):
    lo, _, hi = spec.partition("-")
    return list(range(int(lo), int(hi or lo) + 1))


def summary(d):
    with open(os.path.join(d, "summary.json")) as f:
        return json.load(f)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", default="1-5")
    ap.add_argument("--estimators", default="paper,ensemble")
    ap.add_argument("--kinds", default="sim,k30-pty")
    ap.add_argument("--steps", type=int, default=575)
    ap.add_argument("--rate", type=float, default=20)
    ap.add_argument("--vendors", default="fast,cyclone")
    ap.add_argument("--out", default="-")
    ap.add_argument("--check", metavar="FILE", help="check a result of this script (robots out of the box); run nothing")
    ap.add_argument("--seed", type=int, default=1, help="with --check: the seed checked (default.json's own: 1)")
    ap.add_argument("--check-kind", default="sim", help="with --check: the robot kind checked (sim, sim-ros2)")
    ap.add_argument("--merge", nargs="+", metavar="FILE", help="write the runs of these results as one (to --out); run nothing")
    a = ap.parse_args()
    if a.merge:
        return merge(a.merge, a.out)
    if a.check:
        sys.exit(check(a.check, a.seed, a.check_kind))
    doc = {"scenario": "default", "steps": a.steps, "rate": a.rate, "runs": {}, "stats": {}}
    with tempfile.TemporaryDirectory() as tmp:
        for est in a.estimators.split(","):
            for s in seeds(a.seeds):
                sets = VARIANTS[est] + ["--set", f"seed={s}", "--set", f"time.steps={a.steps}"]
                ref_dir = os.path.join(tmp, f"{est}_{s}_sim")
                subprocess.run([os.path.join(BIN, "coplan-sim"), "--config", SCENARIO, "--out", ref_dir, "--quiet", "--no-figures"] + sets,
                               check=True, stdout=subprocess.DEVNULL)
                ref = summary(ref_dir)
                for kind, vendor in [(k, v) for k in a.kinds.split(",") for v in a.vendors.split(",")]:
                    out = os.path.join(tmp, f"{est}_{s}_{kind}_{vendor}")
                    p = subprocess.run([NETNS, os.path.join(BIN, "coplan-launch"), "--config", SCENARIO, "--out", out, "--no-figures", "--mode",
                                        "realtime", "--set", f"runtime.rate={a.rate}", "--robots", kind, "--dds", vendor] + sets,
                                       stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
                    key = f"{est}/{kind}/{vendor}"
                    if p.returncode != 0:
                        doc["runs"].setdefault(key, []).append({"seed": s, "failed": p.stderr[-300:]})
                        print(f"{key} seed {s}: FAILED", file=sys.stderr)
                        continue
                    r = summary(out)
                    d, d_ref = r["theta"]["lap"]["estimate"], ref["theta"]["lap"]["estimate"]
                    row = {"seed": s, "d_hat": d, "d_hat_simulated": d_ref, "d_err_rel": (d - d_ref) / d_ref,
                           "final_rel": r["rmse"]["final_rel"], "final_rel_simulated": ref["rmse"]["final_rel"],
                           "invalid_measurements": r.get("invalid_measurements"), "fusion_rejected_readings": r.get("fusion_rejected_readings")}
                    doc["runs"].setdefault(key, []).append(row)
                    print(f"{key} seed {s}: D-hat {d:.5f} (simulated {d_ref:.5f}, {100 * row['d_err_rel']:+.1f} %), final_rel "
                          f"{row['final_rel']:.3f} ({row['final_rel_simulated']:.3f})", file=sys.stderr)
    add_stats(doc)
    write_json(doc, a.out)


def add_stats(doc):
    doc["stats"] = {}
    for key, rows in doc["runs"].items():
        ok = [r for r in rows if "failed" not in r]
        if not ok:
            continue
        d = [abs(r["d_err_rel"]) for r in ok]
        m = [r["final_rel"] - r["final_rel_simulated"] for r in ok]
        doc["stats"][key] = {"runs": len(rows), "failed": len(rows) - len(ok),
                             "abs_d_err_rel": {"median": pct(d, 50), "p90": pct(d, 90), "worst": max(d)},
                             "d_err_rel_median": pct([r["d_err_rel"] for r in ok], 50),
                             "final_rel_minus_simulated": {"median": pct(m, 50), "p90": pct(m, 90), "worst": max(m)}}


def merge(paths, out):
    """One result of several runs of this script with the same steps and rate (runs of a seed repeated)."""
    doc = None
    for path in paths:
        with open(path) as f:
            d = json.load(f)
        if doc is None:
            doc = {"scenario": d["scenario"], "steps": d["steps"], "rate": d["rate"], "runs": {}, "stats": {}}
        elif (d["steps"], d["rate"]) != (doc["steps"], doc["rate"]):
            sys.exit(f"{path}: {d['steps']} steps at rate {d['rate']}, not {doc['steps']} at {doc['rate']} as the first file")
        for key, rows in d["runs"].items():
            doc["runs"].setdefault(key, []).extend(rows)
    add_stats(doc)
    write_json(doc, out)


if __name__ == "__main__":
    main()
