#!/usr/bin/python3
"""Identification over seeds: how far one run's theta-hat is from the truth, and how that compares
with the std the run reports (summary.json theta.<term>.std).
  bench/seeds.py [--seeds N] [--out FILE]     (needs a build in ./build)
Runs coplan-sim on default.json and advection.json for seeds 1..N (the seed draws the sensor noise;
the closed loop makes the path depend on it too). Per scenario and term: the error of each seed,
its mean, RMS and worst, the mean reported std, and the ratio RMS error / mean std (1 = the std is
calibrated; above 1 it is optimistic: it treats the identifier's rows as independent)."""
import argparse, json, math, os, subprocess, sys, tempfile
from _lib import ROOT, write_json


SIM = os.path.join(ROOT, "build", "bin", "coplan-sim")
SCENARIOS = ("default", "advection")


def run(scenario, seed, tmp):
    out = os.path.join(tmp, f"{scenario}_{seed}")
    cmd = [SIM, "--config", os.path.join(ROOT, "deploy", "scenarios", scenario + ".json"), "--out", out,
           "--set", f"seed={seed}", "--quiet", "--no-figures"]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def study(scenario, seeds, tmp):
    runs = [run(scenario, s, tmp) for s in range(1, seeds + 1)]
    terms = runs[0]["terms"]
    truth = {t: runs[0]["theta"][t]["truth"] for t in terms}
    # Scale of each term's error: |D| for lap, |v| for the velocity terms (the acceptance's yardsticks).
    speed = math.hypot(truth.get("z_x") or 0.0, truth.get("z_y") or 0.0)
    res = {"terms": {}, "final_rel": [r["rmse"]["final_rel"] for r in runs]}
    for t in terms:
        scale = speed if t in ("z_x", "z_y") and speed > 0 else abs(truth[t])
        err = [(r["theta"][t]["estimate"] - truth[t]) / scale for r in runs]
        sd = [r["theta"][t]["std"] / scale for r in runs]
        rms = math.sqrt(sum(e * e for e in err) / len(err))
        mean_sd = sum(sd) / len(sd)
        res["terms"][t] = {"scale": "|v|" if t in ("z_x", "z_y") and speed > 0 else f"|theta_{t}|",
                           "errors": err, "mean": sum(err) / len(err), "rms": rms,
                           "worst": max(err, key=abs), "mean_std": mean_sd,
                           "rms_over_std": rms / mean_sd if mean_sd > 0 else None}
    return res


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=8)
    ap.add_argument("--out", default="-")
    a = ap.parse_args()
    if a.seeds < 2:
        sys.exit("bench/seeds.py: --seeds must be >= 2")
    with tempfile.TemporaryDirectory(prefix="coplan_seeds_") as tmp:
        results = {sc: study(sc, a.seeds, tmp) for sc in SCENARIOS}
    write_json({"seeds": a.seeds, "scenarios": results}, a.out)
    for sc, r in results.items():
        for t, x in r["terms"].items():
            print(f"{sc} {t}: RMS error {x['rms']:.3f} {x['scale']}, worst {x['worst']:+.2f}, RMS / std "
                  f"{x['rms_over_std']:.1f}", file=sys.stderr)


if __name__ == "__main__":
    main()
