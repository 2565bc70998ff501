#!/usr/bin/python3
"""Where the measurement -> waypoint time goes, hop by hop.
  bench/latency_hops.py [--vendors fast,cyclone] [--rate 20] [--runs 1] [--config FILE] [--set KEY=VALUE] [--out FILE]
  bench/latency_hops.py --check FILE [--bound-ms 3]   exits 1 when a vendor's end-to-end p99 in FILE is beyond the bound
  bench/latency_hops.py --viewer ...   alternates each run without and with a live view (coplan-launch --foxglove,
      one Foxglove client on /map, /scene and /theta: tests/viewer/client/live.cjs); the second set is "VENDOR+viewer"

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
import argparse, csv, glob, json, os, re, statistics, subprocess, sys, tempfile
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


def check(path, bound_ms, viewer_bound=0.10):
    """0 when every vendor's end-to-end p99 in the result file is within bound_ms (and, with a live
    view, within viewer_bound of the same vendor's p99 without it), else 1."""
    with open(path) as f:
        doc = json.load(f)
    missed = 0
    for vendor, hops in doc["vendors"].items():
        if "p99_ratio_to_plain" in hops:
            r = hops["p99_ratio_to_plain"]
            ok = r <= 1 + viewer_bound
            missed += not ok
            print(f"{'ok    ' if ok else 'MISSED'} {vendor} end-to-end p99 {100 * (r - 1):+.1f} % against the run without "
                  f"the live view (bound +{100 * viewer_bound:g} %)")
        x = hops[END_TO_END]  # (an entry of hops; p99_ratio_to_plain, a number, is not a hop)
        ok = x["n"] > 0 and x["p99_ms"] <= bound_ms
        missed += not ok
        print(f"{'ok    ' if ok else 'MISSED'} {vendor} end-to-end p99 {x['p99_ms']:.3f} ms over {x['n']} samples (bound {bound_ms:g} ms)"
              + (f"; --set {' '.join(doc['set'])}" if doc.get("set") else ""))
    return 1 if missed else 0


def run_launch(cmd, viewer, out, client_nice):
    """One launch; with viewer, a Foxglove client attached as soon as the live view serves (at
    niceness client_nice: a viewer on the mission's own host yields to it, as coplan-foxglove does)."""
    if not viewer:
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        return
    p = subprocess.Popen(cmd + ["--foxglove", "0"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    client = None
    for line in p.stderr:
        m = re.search(r"serving (ws://[0-9.]+:[0-9]+)", line)
        if m and client is None:
            # The launch has its own network namespace (NETNS): the client joins it.
            client = subprocess.Popen(["nsenter", "-t", str(p.pid), "-n", "nice", "-n", str(client_nice), "node",
                                       os.path.join(ROOT, "tests", "viewer", "client", "live.cjs"), m.group(1),
                                       os.path.join(out + "_client.json")], cwd=os.path.join(ROOT, "tests", "viewer", "client"))
    if p.wait() != 0:
        raise SystemExit(f"coplan-launch failed: {' '.join(cmd)}")
    if client is None or client.wait(timeout=60) != 0:
        raise SystemExit("the Foxglove client did not run")
    with open(out + "_client.json") as f:
        got = json.load(f)["topics"]
    print(f"  the client decoded {got['/map']['count']} maps, {got['/scene']['count']} scenes, "
          f"{got['/theta']['count']} thetas", file=sys.stderr)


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
    ap.add_argument("--viewer", action="store_true", help="alternate runs without and with a live view and one client")
    ap.add_argument("--client-nice", type=int, default=10,
                    help="the client's niceness (default 10, the server's: a viewer on the mission's host yields to it)")
    a = ap.parse_args()
    if a.check:
        sys.exit(check(a.check, a.bound_ms))
    doc = {"scenario": os.path.basename(a.config), "rate": a.rate, "runs": a.runs, "set": a.set, "vendors": {}}
    if a.viewer:
        doc["client_nice"] = a.client_nice
    per_run = {}  # key -> the end-to-end p99 of each run
    with tempfile.TemporaryDirectory() as tmp:
        for vendor in a.vendors.split(","):
            merged = {}
            for r in range(a.runs):
                for viewer in ([False, True] if a.viewer else [False]):  # alternating: the same machine state
                    key = vendor + ("+viewer" if viewer else "")
                    out = os.path.join(tmp, f"{key}_{r}")
                    cmd = [NETNS, os.path.join(BIN, "coplan-launch"), "--config", a.config, "--dds", vendor, "--out", out,
                           "--no-figures", "--mode", "realtime", "--set", f"runtime.rate={a.rate}", "--latency"] + \
                          [x for kv in a.set for x in ("--set", kv)]
                    run_launch(cmd, viewer, out, a.client_nice)
                    for hop, xs in hops_of_run(out).items():
                        merged.setdefault(key, {}).setdefault(hop, []).extend(xs)
                        if hop == END_TO_END:
                            per_run.setdefault(key, []).append(pct(xs, 99))
            for key, hops in merged.items():
                doc["vendors"][key] = {hop: {"n": len(xs), "p50_ms": pct(xs, 50), "p99_ms": pct(xs, 99),
                                             "max_ms": max(xs) if xs else None} for hop, xs in hops.items()}
                doc.setdefault("run_p99_ms", {})[key] = per_run.get(key, [])  # each run's, beside the pooled
                for hop, v in doc["vendors"][key].items():
                    if v["n"]:
                        print(f"{key} {hop}: p50 {v['p50_ms']:.3f} ms, p99 {v['p99_ms']:.3f} ms, max {v['max_ms']:.2f} ms (n {v['n']})", file=sys.stderr)
            if a.viewer:
                plain, viewed = (doc["vendors"][k][END_TO_END]["p99_ms"] for k in (vendor, vendor + "+viewer"))
                doc["vendors"][vendor + "+viewer"]["p99_ratio_to_plain"] = viewed / plain
                print(f"{vendor}: end-to-end p99 {plain:.3f} ms without the live view, {viewed:.3f} ms with it "
                      f"({100 * (viewed / plain - 1):+.1f} %)", file=sys.stderr)
    write_json(doc, a.out)


if __name__ == "__main__":
    main()
