#!/usr/bin/python3
"""Whole-run benchmarks: times complete runs several times and reports medians as JSON.
  bench/whole_runs.py [--runs N] [--out FILE]      (needs a build in ./build; root for the DDS runs)
- coplan-sim on default.json: wall seconds, steps/s;
- coplan-launch lockstep on default.json, fast / cyclone / mixed: steps/s and ratio to coplan-sim
  (start-up and discovery included: a whole run as a user sees it);
- real time (rate 20) end-to-end latency, an agent's Measurement(k) -> its Waypoint(k+1), p50/p99;
- scaling of coplan-sim with 1, 4, 16 formations of 4 agents and with the map grid size.
The DDS runs happen inside a private network namespace (tests/dds/netns_run.sh)."""
import argparse, json, os, platform, statistics, subprocess, sys, tempfile, time
from _lib import BIN, NETNS, ROOT, write_json

SC = os.path.join(ROOT, "deploy", "scenarios", "default.json")


def timed(cmd):
    t0 = time.monotonic()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.monotonic() - t0


def median_time(cmd, runs):
    return statistics.median(timed(cmd) for _ in range(runs))


def steps_of(path):
    with open(path) as f:
        text = "\n".join(l for l in f.read().splitlines() if not l.lstrip().startswith("//"))
    return json.loads(text)["time"]["steps"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--out", default="-")
    a = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="coplan_bench_")
    steps = steps_of(SC)
    res = {"machine": {"cores": os.cpu_count(), "kernel": platform.platform(), "cpu": cpu_model()},
           "runs": a.runs, "steps": steps}
    sim_cmd = lambda sc, out: [os.path.join(BIN, "coplan-sim"), "--quiet", "--no-figures", "--config", sc, "--out", out]
    sim = median_time(sim_cmd(SC, tmp + "/sim"), a.runs)
    res["coplan_sim"] = {"wall_s_median": sim, "steps_per_s": steps / sim}
    res["lockstep"] = {}
    for v in ("fast", "cyclone", "mixed"):
        t = median_time([NETNS, os.path.join(BIN, "coplan-launch"), "--no-figures", "--config", SC,
                         "--out", f"{tmp}/{v}", "--dds", v], a.runs)
        res["lockstep"][v] = {"wall_s_median": t, "steps_per_s": steps / t, "ratio_to_sim": sim / t}
    # The same with the analytic puff as truth (cheap to sample: every agent process and the mapper
    # simulate the truth for themselves, and the 141 x 141 PDE costs ~0.85 ms per step each), and
    # the start-up (a 5-step run) subtracted: the transport's own steady-state rate.
    res["lockstep_puff_steady"] = {}
    for v in ("fast", "cyclone", "mixed"):
        base = [NETNS, os.path.join(BIN, "coplan-launch"), "--no-figures", "--config", SC, "--out", f"{tmp}/p_{v}",
                "--dds", v, "--set", "field.kind=puff"]
        t_full = median_time(base, a.runs)
        t_short = median_time(base + ["--set", "time.steps=5"], a.runs)
        res["lockstep_puff_steady"][v] = {"wall_s_median": t_full, "startup_s_median": t_short,
                                          "steady_steps_per_s": (steps - 5) / max(t_full - t_short, 1e-9)}
    # Real-time latency: one full run per vendor (wall-clock bound: 575 steps at rate 20 = 29 s).
    res["latency_realtime_rate20"] = {}
    for v in ("fast", "cyclone"):
        out = f"{tmp}/rt_{v}"
        subprocess.run([NETNS, os.path.join(BIN, "coplan-launch"), "--no-figures", "--config", SC, "--out", out,
                        "--dds", v, "--mode", "realtime", "--set", "runtime.rate=20", "--latency"],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        agents = [json.load(open(os.path.join(out, f))) for f in sorted(os.listdir(out)) if f.startswith("latency_agent_")]
        res["latency_realtime_rate20"][v] = {
            "agents": len(agents), "samples": sum(x["samples"] for x in agents),
            "p50_ms_median_of_agents": statistics.median(x["p50_ms"] for x in agents),
            "p99_ms_worst_agent": max(x["p99_ms"] for x in agents),
            "max_ms": max(x["max_ms"] for x in agents)}
    # Scaling.
    res["scaling_formations"] = {}
    for nf in (1, 4, 16):
        sc = f"{tmp}/f{nf}.json"
        subprocess.run([sys.executable, os.path.join(ROOT, "bench", "scaled_scenario.py"), SC, sc, "--formations", str(nf)], check=True)
        t = median_time(sim_cmd(sc, f"{tmp}/f{nf}"), max(1, a.runs // 2))
        res["scaling_formations"][str(nf)] = {"agents": 4 * nf, "wall_s_median": t, "ms_per_step": 1e3 * t / steps}
    res["scaling_grid"] = {}
    for n in (36, 71, 141, 281):
        sc = f"{tmp}/g{n}.json"
        subprocess.run([sys.executable, os.path.join(ROOT, "bench", "scaled_scenario.py"), SC, sc, "--grid", str(n)], check=True)
        t = median_time(sim_cmd(sc, f"{tmp}/g{n}"), max(1, a.runs // 2))
        res["scaling_grid"][str(n)] = {"cells": n * n, "wall_s_median": t, "ms_per_step": 1e3 * t / steps}
    write_json(res, a.out)


def cpu_model():
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


if __name__ == "__main__":
    main()
