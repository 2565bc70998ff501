#!/usr/bin/python3
"""One simulated truth per mission against one per process, side by side.
  bench/shared_truth.py [--reps N] [--vendors fast,cyclone] [--config FILE] [--out FILE]

Each run is coplan-launch in lockstep on the scenario (default: deploy/scenarios/default.json, 4
agents and the mapper sample its truth) in its own network namespace (tests/dds/netns_run.sh; as
root), with --truth each (every agent and the mapper simulate the PDE, as before) and --truth
shared (the launcher simulates it once into a file they map). The two are run alternately, N times
per vendor, so that both see the same machine. Per run: the mission loop's steps/s (steps over the
mapper's wall_s: from its start, discovery included, to its summary), the whole run's wall time
(the launcher's shared simulation included), and the machine's CPU seconds over the run (all
processes: /proc/stat). The traces of the two must be byte for byte the same; the script fails if
they are not."""
import argparse, json, os, statistics, subprocess, sys, tempfile, time
from _lib import BIN, NETNS, ROOT, write_json




def machine_cpu_s():
    with open("/proc/stat") as f:
        fields = f.readline().split()[1:]
    busy = sum(int(x) for x in fields[:3]) + sum(int(x) for x in fields[5:8])  # user nice system irq softirq steal
    return busy / os.sysconf("SC_CLK_TCK")


def run(config, vendor, truth, out):
    cmd = [NETNS, os.path.join(BIN, "coplan-launch"), "--config", config, "--dds", vendor, "--out", out, "--no-figures", "--truth", truth]
    c0, t0 = machine_cpu_s(), time.monotonic()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall, cpu = time.monotonic() - t0, machine_cpu_s() - c0
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    with open(os.path.join(out, "trace.csv"), "rb") as f:
        trace = f.read()
    return {"steps_per_s": s["steps"] / s["wall_s"], "run_wall_s": wall, "machine_cpu_s": cpu}, trace


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--vendors", default="fast,cyclone")
    ap.add_argument("--config", default=os.path.join(ROOT, "deploy", "scenarios", "default.json"))
    ap.add_argument("--out", default="-")
    a = ap.parse_args()
    doc = {"scenario": os.path.basename(a.config), "reps": a.reps, "vendors": {}}
    with tempfile.TemporaryDirectory() as tmp:
        for vendor in a.vendors.split(","):
            rows = {"each": [], "shared": []}
            traces = {}
            for rep in range(a.reps):
                for truth in ("each", "shared"):
                    r, traces[truth] = run(a.config, vendor, truth, os.path.join(tmp, f"{vendor}_{truth}_{rep}"))
                    rows[truth].append(r)
                if traces["each"] != traces["shared"]:
                    sys.exit(f"shared_truth.py: {vendor} rep {rep}: the trace with --truth shared differs from --truth each")
            med = {t: {k: statistics.median(r[k] for r in rs) for k in rs[0]} for t, rs in rows.items()}
            doc["vendors"][vendor] = {"runs": rows, "median": med, "traces_equal": True,
                                      "steps_per_s_ratio": med["shared"]["steps_per_s"] / med["each"]["steps_per_s"],
                                      "run_wall_ratio": med["each"]["run_wall_s"] / med["shared"]["run_wall_s"]}
            m = doc["vendors"][vendor]
            print(f"{vendor}: steps/s each {med['each']['steps_per_s']:.0f}, shared {med['shared']['steps_per_s']:.0f} "
                  f"({m['steps_per_s_ratio']:.2f}x); run wall {med['each']['run_wall_s']:.2f} s -> {med['shared']['run_wall_s']:.2f} s; "
                  f"machine CPU {med['each']['machine_cpu_s']:.1f} s -> {med['shared']['machine_cpu_s']:.1f} s; traces equal", file=sys.stderr)
    write_json(doc, a.out)


if __name__ == "__main__":
    main()
