#!/usr/bin/env python3
"""bench/family.py --check --bounds kinds: exit 0 on a result file that meets every kind's bounds, 1
naming the bound on one that misses one (a D error beyond the median's 5 %, a draw off by a bound and
3 of its std that judged itself consistent, an err/std beyond 1.5)."""
import copy, json, os, subprocess, sys, tempfile

here = os.path.dirname(os.path.abspath(__file__))
family = os.path.join(here, "..", "..", "bench", "family.py")


def row(seed, sign):
    return {"kind": "leak", "seed": seed, "d_err": 0.01 * sign, "final_rel": 0.01, "mean_rel": 0.1, "consistent": True,
            "leak_place_err": 0.001, "leak_rate_err": 0.01 * sign, "leak_start_err": 0.1,
            "z": {"lap": sign, "leak_x": -sign, "leak_y": sign, "leak_rate": sign}}


good = {"draws": 24, "seeds": {"leak": list(range(1, 25))},
        "runs": {"leak/ensemble/auto": [row(s, 1 if s % 2 else -1) for s in range(1, 25)]}}


def check(doc):
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump(doc, f)
    p = subprocess.run([sys.executable, family, "--check", f.name, "--bounds", "kinds"], stdout=subprocess.PIPE, text=True)
    os.unlink(f.name)
    return p.returncode, p.stdout


failed = []
rc, out = check(good)
if rc != 0:
    failed.append(f"a file within every bound: exit {rc}\n{out}")
wrong = copy.deepcopy(good)
for r in wrong["runs"]["leak/ensemble/auto"][:13]:
    r["d_err"] = 0.08  # the median beyond 5 %
rc, out = check(wrong)
if rc != 1 or "MISSED leak |D err| median" not in out:
    failed.append(f"a median D error of 8 %: exit {rc}\n{out}")
silent = copy.deepcopy(good)
silent["runs"]["leak/ensemble/auto"][0].update({"d_err": 0.5, "z": {"lap": 40}})  # confident, wrong, and silent
rc, out = check(silent)
if rc != 1 or "MISSED leak draws off by a bound and 3 std, silent" not in out:
    failed.append(f"a silent confident miss: exit {rc}\n{out}")
said = copy.deepcopy(silent)
said["runs"]["leak/ensemble/auto"][0]["consistent"] = False  # the same miss, said: only err/std is missed
rc, out = check(said)
if "silent: 0 (" not in out:
    failed.append(f"a miss that said so counted silent\n{out}")
print("\n".join(failed) if failed else "family.py --check --bounds kinds: met, and missed when a bound is")
sys.exit(1 if failed else 0)
