#!/usr/bin/python3
"""Where the measurement -> waypoint time goes, hop by hop.
  bench/latency_hops.py [--vendors fast,cyclone] [--rate 20] [--runs 1] [--config FILE] [--set KEY=VALUE] [--out FILE]
  bench/latency_hops.py --check FILE [--bound-ms 3]   exits 1 when a vendor's end-to-end p99 in FILE is beyond the bound

Each run is coplan-launch --mode realtime --latency (one network namespace, tests/dds/netns_run.sh;
as root): every process writes the wall-clock stamps of its step events (--hops-out, one host's
clock), and this script joins them per step of formation 0:
  agent   meas_out  just before it writes Measurement(k) (where its own latency clock starts)
  fusion  meas_in   when it holds every reading of k (or its deadline passed)
  fusion  est_out   just before it writes CenterEstimate(k)
  mapper  est_in    when it holds every formation's estimate and parameters of k
  mapper  probe_out just before it writes formation 0's MapProbe(k)
  planner est_in / probe_in / wp_out   estimate taken, probe taken, just before it writes Waypoint(k+1)
Every "out" stamp is taken before the write, so a hop from one process to the next is the write,
the middleware's delivery and the reader's wake-up.
  agent   wp_in     when it took its Waypoint(k+1)
Per hop: p50 / p99 / max in ms over the steps (and agents, for the agents' hops)."""
import argparse, csv, glob, json, os, statistics, subprocess, sys, tempfile
from _lib import BIN, NETNS, ROOT, pct, write_json




def read_hops(path):
    out = {}
    with open(path) as f:
        for row in csv.DictReader(f):
            out.setdefault(row["event"], {})[int(row["step"])] = int(row["t_ns"])
    return out




END_TO_END = "end to end (agent's reading -> its waypoint)"


def hops_of_run(out):
    agents = {int(os.path.basename(p)[len("hops_agent_"):-4]): read_hops(p) for p in glob.glob(os.path.join(out, "hops_agent_*.csv"))
              if "rejoined" not in p}
    fusion, planner, mapper = (read_hops(os.path.join(out, f"hops_{r}_0.csv")) for r in ("fusion", "planner", "mapper"))
    with open(os.path.join(out, "processes.json")) as f:
        members = [p["index"] for p in json.load(f)["processes"] if p["role"] == "agent"]
    hops = {k: [] for k in ["readings spread (first to last written)", "last reading -> fusion holds all", "fusion filter",
                             "estimate -> planner", "estimate -> mapper", "mapper probe", "probe -> planner",
                             "planner waits for the probe (after its estimate)", "planner plan", "waypoint -> agent",
                             END_TO_END]}
    ms = lambda a, b: (b - a) / 1e6
    for k, f_in in fusion.get("meas_in", {}).items():
        written = [agents[a]["meas_out"][k] for a in members if k in agents.get(a, {}).get("meas_out", {})]
        need = [("est_out", fusion), ("est_in", planner), ("probe_in", planner), ("wp_out", planner), ("est_in", mapper), ("probe_out", mapper)]
        if len(written) < len(members) or any(k not in src.get(ev, {}) for ev, src in need):
            continue  # a step that missed something: counted by the run's summary, not a latency
        f_out, p_est, p_probe, p_out = fusion["est_out"][k], planner["est_in"][k], planner["probe_in"][k], planner["wp_out"][k]
        m_in, m_out = mapper["est_in"][k], mapper["probe_out"][k]
        hops["readings spread (first to last written)"].append(ms(min(written), max(written)))
        hops["last reading -> fusion holds all"].append(ms(max(written), f_in))
        hops["fusion filter"].append(ms(f_in, f_out))
        hops["estimate -> planner"].append(ms(f_out, p_est))
        hops["estimate -> mapper"].append(ms(f_out, m_in))
        hops["mapper probe"].append(ms(m_in, m_out))
        hops["probe -> planner"].append(ms(m_out, p_probe))
        hops["planner waits for the probe (after its estimate)"].append(ms(p_est, p_probe))
        hops["planner plan"].append(ms(p_probe, p_out))
        for a in members:
            w = agents[a].get("wp_in", {}).get(k)
            if w is not None:
                hops["waypoint -> agent"].append(ms(p_out, w))
                hops[END_TO_END].append(ms(agents[a]["meas_out"][k], w))
    return hops


def check(path, bound_ms):
    """0 when every vendor's end-to-end p99 in the result file is within bound_ms, else 1."""
    with open(path) as f:
        doc = json.load(f)
    missed = 0
    for vendor, hops in doc["vendors"].items():
        x = hops[END_TO_END]
        ok = x["n"] > 0 and x["p99_ms"] <= bound_ms
        missed += not ok
        print(f"{'ok    ' if ok else 'MISSED'} {vendor} end-to-end p99 {x['p99_ms']:.3f} ms over {x['n']} samples (bound {bound_ms:g} ms)"
              + (f"; --set {' '.join(doc['set'])}" if doc.get("set") else ""))
    return 1 if missed else 0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--vendors", default="fast,cyclone")
    ap.add_argument("--rate", type=float, default=20)
    ap.add_argument("--runs", type=int, default=1)
    ap.add_argument("--config", default=os.path.join(ROOT, "deploy", "scenarios", "default.json"))
    ap.add_argument("--out", default="-")
    ap.add_argument("--set", action="append", default=[], help="key=value for every run (coplan-launch --set)")
    ap.add_argument("--check", metavar="FILE", help="check a result of this script against --bound-ms; run nothing")
    ap.add_argument("--bound-ms", type=float, default=3.0, help="the real-time bound on the end-to-end p99 (3 ms at rate 20)")
    a = ap.parse_args()
    if a.check:
        sys.exit(check(a.check, a.bound_ms))
    doc = {"scenario": os.path.basename(a.config), "rate": a.rate, "runs": a.runs, "set": a.set, "vendors": {}}
    with tempfile.TemporaryDirectory() as tmp:
        for vendor in a.vendors.split(","):
            merged = {}
            for r in range(a.runs):
                out = os.path.join(tmp, f"{vendor}_{r}")
                subprocess.run([NETNS, os.path.join(BIN, "coplan-launch"), "--config", a.config, "--dds", vendor, "--out", out,
                                "--no-figures", "--mode", "realtime", "--set", f"runtime.rate={a.rate}", "--latency"]
                               + [x for kv in a.set for x in ("--set", kv)],
                               check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                for hop, xs in hops_of_run(out).items():
                    merged.setdefault(hop, []).extend(xs)
            doc["vendors"][vendor] = {hop: {"n": len(xs), "p50_ms": pct(xs, 50), "p99_ms": pct(xs, 99), "max_ms": max(xs) if xs else None}
                                      for hop, xs in merged.items()}
            for hop, v in doc["vendors"][vendor].items():
                if v["n"]:
                    print(f"{vendor} {hop}: p50 {v['p50_ms']:.3f} ms, p99 {v['p99_ms']:.3f} ms, max {v['max_ms']:.2f} ms (n {v['n']})", file=sys.stderr)
    write_json(doc, a.out)


if __name__ == "__main__":
    main()
