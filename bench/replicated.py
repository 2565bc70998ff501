#!/usr/bin/python3
"""The replicated ensemble (no central node) in real time, against its own lockstep run.
  bench/replicated.py [--scenarios default,advection] [--seeds 1-5] [--rate 20] [--impair 10/0.05]
                      [--kill-agent ID@STEP] [--out FILE] [--check FILE]
  bench/replicated.py --team16 RATE [--out FILE]

For each scenario and seed: one lockstep run (coplan-launch, estimator.kind = ensemble with
fusion.mode = consensus: the agents alone, each carrying the whole estimator), then the same
mission in real time at --rate steps/s on loopback (tests/dds/netns_run.sh), and, as root, in the
multi-host rehearsal with --impair DELAY_MS/LOSS on every agent link (deploy/multihost/multihost.sh:
one network namespace per agent, coplan-netsim between them). Per agent of each real-time run:
  agreement   share of the judged steps whose digest equals every other replica's (ReplicaDigest)
  d_err       |D-hat - lockstep D-hat| / lockstep D-hat
  v_err       |v-hat - lockstep v-hat| / |lockstep v-hat| (scenarios that identify v)
  rmse_diff   |final relative RMSE - the lockstep run's|
and the agent's CPU per step (processes.json: user + system over the mission's steps, start-up
included). The figures are the median, 90th percentile and worst over every agent of every run,
and the share of agents within the issue's bounds (loopback: 99 %, 1 %, 5 %, 0.02; impaired: 95 %,
2 %, 10 %, 0.05). --check FILE re-reads a result and exits 1 when a bound fails.

--team16 RATE: one real-time run of team16.json replicated (16 replicas, 4 formations) at RATE
steps/s on loopback: the readings missed at their deadline and counted late, the steps agreed,
and per agent its CPU per step and peak resident memory (waypoints are each agent's own: none
can be missed). Exits 1 when a reading was missed."""
import argparse, json, math, os, subprocess, sys, tempfile
from _lib import BIN, NETNS, ROOT, SCENARIOS, pct, write_json

REPLICATED = ["--set", "estimator.kind=ensemble", "--set", "fusion.mode=consensus"]
MULTIHOST = os.path.join(ROOT, "deploy", "multihost", "multihost.sh")
# The bounds: (agreement at least, d_err, v_err, rmse_diff at most).
BOUNDS = {"loopback": (0.99, 0.01, 0.05, 0.02), "impaired": (0.95, 0.02, 0.10, 0.05)}


def seeds(spec):
    lo, _, hi = spec.partition("-")
    return list(range(int(lo), int(hi or lo) + 1))


def run(cmd, log):
    with open(log, "w") as f:
        r = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT)
    if r.returncode != 0:
        sys.exit(f"replicated.py: {' '.join(cmd)} failed (exit {r.returncode}); log {log}")


def load(path):
    with open(path) as f:
        return json.load(f)


def theta(share):
    t = share["theta"]
    v = (-t["z_x"], -t["z_y"]) if "z_x" in t and "z_y" in t else None
    return t["lap"], v


def agents_of(out, ref, steps):
    """Per surviving agent of the run in out: its figures against the lockstep run ref."""
    d_ref, v_ref = theta(ref["share"])
    rows = []
    procs = {p["index"]: p for p in load(os.path.join(out, "processes.json"))["processes"]}
    for a, p in sorted(procs.items()):
        share_path = os.path.join(out, f"share_agent_{a}.json")
        if not os.path.exists(share_path):
            continue  # killed
        share = load(share_path)
        summ = load(os.path.join(out, f"agent_{a}", "summary.json"))
        judged = share["agreed_steps"] + share["disagreed_steps"]
        d, v = theta(share)
        row = {"agent": a, "agreement": share["agreed_steps"] / judged if judged else None,
               "d_err": abs(d - d_ref) / d_ref,
               "rmse_diff": abs(summ["rmse"]["final_rel"] - ref["rmse_final_rel"]),
               "cpu_ms_per_step": 1e3 * (p["cpu_user_s"] + p["cpu_sys_s"]) / steps,
               "missing_readings": share["missing_readings"], "late_readings_counted": share["late_readings_counted"],
               "readings_relayed": share["readings_relayed"], "replays": share["replays"]}
        if v and v_ref:
            row["v_err"] = math.hypot(v[0] - v_ref[0], v[1] - v_ref[1]) / math.hypot(*v_ref)
        rows.append(row)
    return rows


def figures(rows, bounds):
    out = {}
    for key, bound, at_least in [("agreement", bounds[0], True), ("d_err", bounds[1], False),
                                 ("v_err", bounds[2], False), ("rmse_diff", bounds[3], False),
                                 ("cpu_ms_per_step", None, False)]:
        xs = [r[key] for r in rows if r.get(key) is not None]
        if not xs:
            continue
        f = {"median": pct(xs, 50), "p90": pct(xs, 10 if at_least else 90), "worst": min(xs) if at_least else max(xs),
             "n": len(xs)}
        if bound is not None:
            f["bound"] = bound
            f["within"] = sum(1 for x in xs if (x >= bound if at_least else x <= bound)) / len(xs)
        out[key] = f
    return out


def check(doc):
    failed = []
    for sc, conds in doc["results"].items():
        for cond, res in conds.items():
            for key, f in res["figures"].items():
                if "bound" in f and f["within"] < 1.0:
                    failed.append(f"{sc}/{cond} {key}: {f['within']:.0%} of {f['n']} within {f['bound']} (worst {f['worst']:.4g})")
    for line in failed:
        print("replicated.py: bound missed: " + line, file=sys.stderr)
    return 1 if failed else 0


def team16(rate, dds):
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "team16")
        cfg = os.path.join(SCENARIOS, "team16.json")
        run([NETNS, os.path.join(BIN, "coplan-launch"), "--config", cfg, "--out", out, "--mode", "realtime", "--dds", dds,
             "--no-figures", "--set", f"runtime.rate={rate}"] + REPLICATED, out + ".log")
        steps = load(cfg)["time"]["steps"]
        shares = [load(os.path.join(out, f"share_agent_{p['index']}.json"))
                  for p in load(os.path.join(out, "processes.json"))["processes"]]
        procs = load(os.path.join(out, "processes.json"))["processes"]
        cpu = [1e3 * (p["cpu_user_s"] + p["cpu_sys_s"]) / steps for p in procs]
        doc = {"rate": rate, "dds": dds, "agents": len(shares), "steps": steps,
               "readings_expected": len(shares) * (len(shares) - 1) * steps,
               "missing_readings": sum(s["missing_readings"] for s in shares),
               "late_readings_counted": sum(s["late_readings_counted"] for s in shares),
               "agreed_steps": sum(s["agreed_steps"] for s in shares),
               "disagreed_steps": sum(s["disagreed_steps"] for s in shares),
               "cpu_ms_per_step": {"median": pct(cpu, 50), "worst": max(cpu)},
               "max_rss_mib": max(p["max_rss_mib"] for p in procs)}
    return doc


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenarios", default="default,advection")
    ap.add_argument("--seeds", default="1-5")
    ap.add_argument("--rate", type=float, default=20)
    ap.add_argument("--impair", default="10/0.05", help="DELAY_MS/LOSS on every agent link; '' for none")
    ap.add_argument("--kill-agent", default="", help="ID@STEP: kill that agent in every real-time run")
    ap.add_argument("--dds", default="mixed")
    ap.add_argument("--out", default="-")
    ap.add_argument("--check", default="")
    ap.add_argument("--team16", type=float, default=0)
    a = ap.parse_args()
    if a.team16:
        doc = team16(a.team16, a.dds)
        write_json(doc, a.out)
        sys.exit(1 if doc["missing_readings"] else 0)
    if a.check:
        sys.exit(check(load(a.check)))
    impaired = bool(a.impair) and os.geteuid() == 0
    doc = {"dds": a.dds, "rate": a.rate, "impair": a.impair if impaired else None, "kill_agent": a.kill_agent or None,
           "seeds": a.seeds, "results": {}}
    kill = ["--kill-agent", a.kill_agent] if a.kill_agent else []
    with tempfile.TemporaryDirectory() as tmp:
        for sc in a.scenarios.split(","):
            cfg = os.path.join(SCENARIOS, sc + ".json")
            steps = load(cfg)["time"]["steps"]
            rows = {"loopback": [], "impaired": []}
            for seed in seeds(a.seeds):
                base = REPLICATED + ["--set", f"seed={seed}", "--no-figures", "--dds", a.dds]
                lock = os.path.join(tmp, f"{sc}_{seed}_lockstep")
                run([NETNS, os.path.join(BIN, "coplan-launch"), "--config", cfg, "--out", lock, "--mode", "lockstep"] + base,
                    lock + ".log")
                ref = {"share": load(os.path.join(lock, "share_agent_0.json")),
                       "rmse_final_rel": load(os.path.join(lock, "summary.json"))["rmse"]["final_rel"]}
                rt = base + ["--mode", "realtime", "--set", f"runtime.rate={a.rate}"]
                out = os.path.join(tmp, f"{sc}_{seed}_loopback")
                run([NETNS, os.path.join(BIN, "coplan-launch"), "--config", cfg, "--out", out] + rt + kill, out + ".log")
                rows["loopback"] += agents_of(out, ref, steps)
                if impaired:
                    out = os.path.join(tmp, f"{sc}_{seed}_impaired")
                    mh = [x for x in rt if x != "--dds" and x != a.dds]
                    run([MULTIHOST, "--config", cfg, "--out", out, "--dds", a.dds, "--impair-agents", a.impair] + mh,
                        out + ".log")
                    rows["impaired"] += agents_of(out, ref, steps)
                print(f"replicated.py: {sc} seed {seed} done", file=sys.stderr)
            doc["results"][sc] = {c: {"agents": r, "figures": figures(r, BOUNDS[c])} for c, r in rows.items() if r}
    write_json(doc, a.out)
    sys.exit(check(doc))


if __name__ == "__main__":
    main()
