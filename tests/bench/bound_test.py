#!/usr/bin/env python3
"""coplan-bound over a short leak run: every unknown of the leak bounded and finite, a bound that
scales as the noise (the Fisher information is 1/noise^2: the same path read at half the noise is
told twice as well, to rounding), and a clear error for a run without a map.
  bound_test.py BIN_DIR"""
import json, os, subprocess, sys, tempfile

bins = sys.argv[1]
root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
scenario = {"name": "bound_leak", "time": {"steps": 200}, "formations": [{"center_x_m": 1.45, "center_y_m": 1.75}],
            "field": {"kind": "pde", "diffusivity_m2_s": 0.004, "release": {"amplitude": 0.0},
                      "source": {"rate_per_s": 150, "x_m": 1.6, "y_m": 1.9, "sigma_m": 0.12, "t_start_s": 20}}}
failed = []
with tempfile.TemporaryDirectory(prefix="coplan_bound_") as tmp:
    cfg = os.path.join(tmp, "leak.json")
    with open(cfg, "w") as f:
        json.dump(scenario, f)
    run = os.path.join(tmp, "run")
    subprocess.run([os.path.join(bins, "coplan-sim"), "--config", cfg, "--out", run, "--quiet", "--no-figures"],
                   check=True)

    def bound(*sets):
        args = [os.path.join(bins, "coplan-bound"), "--config", cfg, "--run", run]
        for s in sets:
            args += ["--set", s]
        return json.loads(subprocess.run(args, check=True, stdout=subprocess.PIPE, text=True).stdout)

    a, b = bound("sensor.noise_std=20"), bound("sensor.noise_std=10")
    names = [p["name"] for p in a["parameters"]]
    want = ["field.diffusivity_m2_s", "field.source.rate_per_s", "field.source.x_m", "field.source.y_m",
            "field.source.sigma_m", "field.source.t_start_s"]
    if names != want:
        failed.append(f"unknowns {names}, expected {want}")
    if a["rank"] != len(want) or not all(p["std"] and p["std"] > 0 for p in a["parameters"]):
        failed.append(f"not every unknown told: rank {a['rank']}, {a['parameters']}")
    # Half the noise, the same path: every bound halves (to the rounding of the printed 6 digits).
    for p, q in zip(a["parameters"], b["parameters"]):
        if p["std"] and abs(q["std"] / p["std"] - 0.5) > 1e-5:
            failed.append(f"{p['name']}: bound {p['std']} at noise 20, {q['std']} at noise 10 (not half)")
    if not 0 < a["d_rel"] < 1:
        failed.append(f"d_rel {a['d_rel']} outside (0, 1)")
    p = subprocess.run([os.path.join(bins, "coplan-bound"), "--config", cfg, "--run", tmp],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 2 or "map.nc" not in p.stderr:
        failed.append(f"a run without map.nc: exit {p.returncode}, {p.stderr.strip()}")
print("\n".join(failed) if failed else f"coplan-bound: {len(want)} unknowns told, bound of D {a['d_rel']:.4f}; halves with the noise")
sys.exit(1 if failed else 0)
