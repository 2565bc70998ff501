#!/usr/bin/python3
"""The truth's cost in a study: coplan-sim on default.json with each solver of the pde truth
(field.solver exact | finite_difference), with the paper pipeline and with the ensemble, runs of
each alternating; wall seconds (median, min, max of --runs) and peak resident memory.
  bench/truth_cost.py [--runs 5] [--out bench/results/truth_cost.json]"""
import argparse, os, platform, resource, statistics, subprocess, tempfile, time
from _lib import BIN, ROOT, write_json

SC = os.path.join(ROOT, "deploy", "scenarios", "default.json")
SOLVERS = ("exact", "finite_difference")
ESTIMATORS = ("paper", "ensemble")


def run(solver, estimator, out):
    """Wall seconds and the child's peak RSS (MiB) of one coplan-sim run."""
    cmd = [os.path.join(BIN, "coplan-sim"), "--quiet", "--no-figures", "--config", SC, "--out", out,
           "--set", f"field.solver={solver}", "--set", f"estimator.kind={estimator}"]
    t0 = time.monotonic()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, status, usage = os.wait4(p.pid, 0)
    wall = time.monotonic() - t0
    if status != 0:
        raise SystemExit(f"coplan-sim failed ({status}): {' '.join(cmd)}")
    return wall, usage.ru_maxrss / 1024.0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "results", "truth_cost.json"))
    a = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="coplan_truth_cost_")
    walls = {(s, e): [] for s in SOLVERS for e in ESTIMATORS}
    rss = {(s, e): 0.0 for s in SOLVERS for e in ESTIMATORS}
    for _ in range(a.runs):  # alternating: a load change on the machine touches every case alike
        for key in walls:
            w, m = run(*key, os.path.join(tmp, "_".join(key)))
            walls[key].append(w)
            rss[key] = max(rss[key], m)
    res = {"machine": {"cores": os.cpu_count(), "kernel": platform.platform()}, "runs": a.runs,
           "scenario": "default.json", "cases": []}
    for (s, e), ws in walls.items():
        res["cases"].append({"solver": s, "estimator": e, "wall_s_median": statistics.median(ws),
                             "wall_s_min": min(ws), "wall_s_max": max(ws), "max_rss_mib": rss[(s, e)]})
        print(f"{s:18s} {e:9s} median {statistics.median(ws):.3f} s (min {min(ws):.3f}, max {max(ws):.3f}), "
              f"{rss[(s, e)]:.0f} MiB")
    write_json(res, a.out)


if __name__ == "__main__":
    main()
