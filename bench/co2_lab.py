#!/usr/bin/python3
"""The real CO2 recording over seeds, never one: co2_lab.json with --set seed=S.
  bench/co2_lab.py [--seeds 1-16] [--estimators ensemble,paper] [--set KEY=VALUE] [--jobs J] [--out FILE]
                   [--sim BIN] [--check FILE]
The seed draws the sensor noise and the ensemble's members; the closed loop makes the path depend
on both. Per estimator: median, 90th percentile and worst over the seeds of the time-averaged and
final relative map RMSE inside the sensors' hull, of the held-out sensors' map RMSE over the empty
map's, and of how far D-hat strays from its final value over the last third of the run; and the
share of seeds that meet each of the recording's acceptance bounds. --check FILE exits 1 when the scenario's
estimator misses a bound in median (0.6, 0.5, 0.7, 0.15). Needs ../shared/data."""
import argparse, csv, json, math, os, subprocess, sys, tempfile
from concurrent.futures import ThreadPoolExecutor
from _lib import BIN, ROOT, pct, write_json

from family import report_checks

SCENARIO = os.path.join(ROOT, "deploy", "scenarios", "co2_lab.json")
# The recording's acceptance bounds: (figure, bound); every figure is "lower is better".
BOUNDS = (("mean_rel", 0.6), ("final_rel", 0.5), ("holdout_over_empty", 0.7), ("d_settle", 0.15))


def parse_seeds(text):
    lo, _, hi = text.partition("-")
    first, last = int(lo), int(hi or lo)
    if first < 1 or last < first:
        sys.exit(f"bench/co2_lab.py: --seeds {text}: expected FIRST-LAST with 1 <= FIRST <= LAST")
    return list(range(first, last + 1))


def run(sim, tmp, estimator, seed, extra):
    out = os.path.join(tmp, f"{estimator}_{seed}")
    cmd = [sim, "--config", SCENARIO, "--out", out, "--quiet", "--no-figures", "--set", f"seed={seed}",
           "--set", f"estimator.kind={estimator}"]
    for kv in extra:
        cmd += ["--set", kv]
    p = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        return {"seed": seed, "failed": p.stderr.strip()[-300:]}
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    with open(os.path.join(out, "trace.csv")) as f:
        d = [float(r["theta_lap"]) for r in csv.DictReader(f)]
    final = d[-1]
    settle = max(abs(x - final) / abs(final) for x in d[2 * len(d) // 3:]) if final != 0 else math.inf
    return {"seed": seed, "mean_rel": s["rmse"]["mean_rel"], "final_rel": s["rmse"]["final_rel"],
            "holdout_over_empty": s["holdout_rmse_map"] / s["holdout_rmse_empty"],
            "holdout_map": s["holdout_rmse_map"], "holdout_spline": s["holdout_rmse_spline"],
            "d_hat": s["theta"]["lap"]["estimate"], "d_std": s["theta"]["lap"]["std"], "d_settle": settle}


def stats(rows):
    ok = [r for r in rows if "failed" not in r]
    st = {"runs": len(rows), "failed": len(rows) - len(ok)}
    for key in ("mean_rel", "final_rel", "holdout_over_empty", "d_settle", "d_hat"):
        v = [r[key] for r in ok]
        if v:
            st[key] = {"median": pct(v, 50), "p90": pct(v, 90), "worst": max(v), "best": min(v)}
    for key, bound in BOUNDS:
        if ok:
            st[key]["share_met"] = sum(r[key] <= bound for r in ok) / len(ok)
    return st


def check(path, estimator):
    with open(path) as f:
        st = json.load(f)["summary"][estimator]
    checks = [(f"{key} median ({100 * st[key]['share_met']:.0f} % of seeds within the bound)", st[key]["median"], 0, bound)
              for key, bound in BOUNDS]
    return report_checks(checks, f"{path} {estimator}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", default="1-16")
    ap.add_argument("--estimators", default="ensemble,paper")
    ap.add_argument("--set", action="append", default=[], help="key=value for every run (coplan-sim --set)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default="-")
    ap.add_argument("--sim", default=os.path.join(ROOT, "build", "bin", "coplan-sim"))
    ap.add_argument("--check", help="the acceptance bounds, in median, on this --out file (exit 1 if missed); run nothing")
    ap.add_argument("--row", default="ensemble", help="--check: the estimator checked")
    a = ap.parse_args()
    if a.check:
        sys.exit(check(a.check, a.row))
    seeds = parse_seeds(a.seeds)
    jobs = [(e, s) for e in a.estimators.split(",") for s in seeds]
    with tempfile.TemporaryDirectory(prefix="coplan_co2_lab_") as tmp, ThreadPoolExecutor(a.jobs) as pool:
        rows = list(pool.map(lambda j: run(a.sim, tmp, j[0], j[1], a.set), jobs))
    table = {}
    for (e, _), r in zip(jobs, rows):
        table.setdefault(e, []).append(r)
    summary = {e: stats(rs) for e, rs in table.items()}
    write_json({"seeds": seeds, "set": a.set, "summary": summary, "runs": table}, a.out)
    for e, st in summary.items():
        f = lambda k: f"{st[k]['median']:.3f}/{st[k]['p90']:.3f}/{st[k]['worst']:.3f}" if k in st else "-"
        print(f"{e}: mean_rel {f('mean_rel')}  final_rel {f('final_rel')}  held-out/empty {f('holdout_over_empty')}  "
              f"D settle {f('d_settle')}  D {st.get('d_hat', {}).get('median', float('nan')):.5f}  failed {st['failed']}",
              file=sys.stderr)


if __name__ == "__main__":
    main()
