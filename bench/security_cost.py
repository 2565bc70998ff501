#!/usr/bin/python3
"""The cost of DDS Security: lockstep default.json over DDS, plain and secure, side by side
(alternating, so both see the same machine load), on each vendor. Medians of N runs each.
  bench/security_cost.py [--runs N] [--out FILE]      (needs a build in ./build; root for the namespace)
Writes JSON: per vendor, plain and secure wall seconds (start-up and discovery included, as a
user sees a run) and steps/s, and the secure/plain ratio."""
import argparse, os, statistics, subprocess, sys, tempfile
from _lib import BIN, NETNS, ROOT, write_json

from whole_runs import SC, steps_of, timed  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--out", default="-")
    a = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="coplan_secbench_")
    pki = os.path.join(tmp, "pki")
    subprocess.run([os.path.join(ROOT, "deploy", "security", "make-pki.sh"), "--config", SC, "--out", pki, "--bin", BIN],
                   check=True, stdout=subprocess.DEVNULL)
    steps = steps_of(SC)
    res = {"runs": a.runs, "steps": steps, "scenario": "default.json, lockstep, 7 processes"}
    for v in ("fast", "cyclone"):
        base = [NETNS, os.path.join(BIN, "coplan-launch"), "--no-figures", "--config", SC, "--dds", v]
        plain, secure = [], []
        for i in range(a.runs):
            plain.append(timed(base + ["--out", f"{tmp}/{v}_plain_{i}"]))
            secure.append(timed(base + ["--out", f"{tmp}/{v}_secure_{i}", "--security", pki]))
        p, s = statistics.median(plain), statistics.median(secure)
        res[v] = {"plain_wall_s": p, "secure_wall_s": s, "plain_steps_per_s": steps / p, "secure_steps_per_s": steps / s,
                  "secure_over_plain_wall": s / p}
    write_json(res, a.out)


if __name__ == "__main__":
    main()
