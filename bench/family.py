#!/usr/bin/python3
"""Estimators and planner laws over random draws of the scenario family, never one seed.
  bench/family.py [--draws N] [--first-seed S] [--estimators paper,ensemble] [--laws auto,ascend,info,lawnmower]
                  [--jobs J] [--out FILE] [--kinds diffusion,advection,leak,...: KIND_OFFSET] [--set KEY=VALUE] [--sim BIN]
  bench/family.py --merge A.json B.json --out FILE       (one table of runs on the same draws)
  bench/family.py --check FILE [--row ensemble/auto] [--bounds family|kinds]
                  (the acceptance bounds on a result file, the puff family's or every kind's: exit 1 if missed)

Family: domain 3.5 m x 3.5 m, Dirichlet ambient 0; D log-uniform [0.002, 0.008] m^2/s; release
centre uniform [0.7, 2.8]^2 m, sigma uniform [0.2, 0.4] m, amplitude uniform [4000, 10000] ppm;
sensor noise sigma uniform [10, 30] ppm; formation start uniform [0.5, 3.0]^2 m, at least 0.8 m
from the release; 575 steps. Diffusion draws: terms {lap}. Advection draws: |v| uniform
[0.001, 0.004] m/s, direction uniform, terms {lap, z_x, z_y}.

Draw i of a kind uses seed S + i (diffusion) or S + 1000 + i (advection): the same seed draws the
scenario and the run's sensor noise, so every estimator and law sees the same draws. Per kind,
estimator and law it prints the median and 90th percentile of |D err|/D, |v err|/|v| (vector),
final and time-averaged relative map RMSE, the worst final one, the lowest map value (an excess
field must not go negative) and the RMS of error/std per theta term (1 = honest std); with the
ensemble's identifier, the leak's place, rate and start errors and their error/std; and each run's
Cramer-Rao bound (coplan-bound over the run's own readings; --no-bound skips it) beside its error."""
import argparse, json, math, os, random, subprocess, sys, tempfile, time
from concurrent.futures import ThreadPoolExecutor
from _lib import BIN, ROOT, pct, write_json


SIM_PATH = [os.path.join(ROOT, "build", "bin", "coplan-sim")]
BOUND_PATH = [os.path.join(ROOT, "build", "bin", "coplan-bound")]  # "" = no bounds (--no-bound); --bound BIN


# Kinds: a puff at t = 0 (diffusion, advection: the family the ensemble was tuned on); a leak
# (leak, leak_advection: a continuous Gaussian source, nothing at t = 0); a leak that stops and
# starts again once (leak_switching); a puff and a leak, or two leaks (two_sources); a puff whose
# wind turns by 45-135 degrees at a random time (wind_change, always advected). Draw i of a kind
# uses seed S + KIND_OFFSET[kind] + i.
KIND_OFFSET = {"diffusion": 0, "advection": 1000, "leak": 2000, "leak_advection": 3000,
               "leak_switching": 5000, "leak_switching_advection": 6000, "two_sources": 7000,
               "two_sources_advection": 8000, "wind_change": 9000}
ADVECTION = {"advection", "leak_advection", "leak_switching_advection", "two_sources_advection", "wind_change"}
LEAKS = {"leak", "leak_advection", "leak_switching", "leak_switching_advection"}


def leak(r, x, y):
    """A continuous Gaussian source at (x, y): width 0.08-0.2 m, rate 50-300 ppm/s, start 0-100 s."""
    return {"rate_per_s": r.uniform(50, 300), "x_m": x, "y_m": y, "sigma_m": r.uniform(0.08, 0.2),
            "t_start_s": r.uniform(0, 100)}


def apart(r, x, y, d):
    """A place in [0.7, 2.8]^2 at least d from (x, y)."""
    while True:
        px, py = r.uniform(0.7, 2.8), r.uniform(0.7, 2.8)
        if math.hypot(px - x, py - y) >= d:
            return px, py


def draw(kind, seed):
    """One scenario of the family (a dict in the scenario schema)."""
    r = random.Random(seed)
    d = math.exp(r.uniform(math.log(0.002), math.log(0.008)))
    sx, sy = r.uniform(0.7, 2.8), r.uniform(0.7, 2.8)
    field = {"kind": "pde", "diffusivity_m2_s": d, "ambient": 0.0}
    if kind in ("leak", "leak_advection"):
        # A continuous Gaussian source, width 0.08-0.2 m, rate 50-300 ppm/s, starting at 0-100 s
        # and on to the end; nothing at t = 0 (the draws of the first leak family, kept).
        width, rate, start = r.uniform(0.08, 0.2), r.uniform(50, 300), r.uniform(0, 100)
        field["release"] = {"amplitude": 0.0}
        field["source"] = {"rate_per_s": rate, "x_m": sx, "y_m": sy, "sigma_m": width, "t_start_s": start}
    elif kind.startswith("leak_switching"):
        # The same leak, off after 100-200 s on, and on again 50-150 s later to the end.
        field["release"] = {"amplitude": 0.0}
        first = leak(r, sx, sy)
        first["t_end_s"] = first["t_start_s"] + r.uniform(100, 200)
        again = dict(first, t_start_s=first["t_end_s"] + r.uniform(50, 150))
        del again["t_end_s"]
        field["source"], field["sources"] = first, [again]
    elif kind.startswith("two_sources"):
        # Half the draws a puff and a leak, half two leaks; the second at least 0.8 m from the first.
        px, py = apart(r, sx, sy, 0.8)
        if r.random() < 0.5:
            field["release"] = {"amplitude": r.uniform(4000, 10000), "x_m": sx, "y_m": sy, "sigma_m": r.uniform(0.2, 0.4)}
            field["source"] = leak(r, px, py)
        else:
            field["release"] = {"amplitude": 0.0}
            field["source"], field["sources"] = leak(r, sx, sy), [leak(r, px, py)]
    else:
        sigma, amp = r.uniform(0.2, 0.4), r.uniform(4000, 10000)
        field["release"] = {"amplitude": amp, "x_m": sx, "y_m": sy, "sigma_m": sigma}
    noise = r.uniform(10, 30)
    while True:  # the formation starts at least 0.8 m from the release or the leak
        fx, fy = r.uniform(0.5, 3.0), r.uniform(0.5, 3.0)
        if math.hypot(fx - sx, fy - sy) >= 0.8:
            break
    terms = ["lap"]
    if kind in ADVECTION:
        speed, ang = r.uniform(0.001, 0.004), r.uniform(0, 2 * math.pi)
        field["vx_m_s"], field["vy_m_s"] = speed * math.cos(ang), speed * math.sin(ang)
        terms = ["lap", "z_x", "z_y"]
        if kind == "wind_change":  # v turns by 45-135 degrees, either way, at 100-400 s
            turn = r.uniform(math.pi / 4, 3 * math.pi / 4) * r.choice((-1, 1))
            field["wind"] = [{"t_s": r.uniform(100, 400), "vx_m_s": speed * math.cos(ang + turn),
                              "vy_m_s": speed * math.sin(ang + turn)}]
    return {"name": f"family_{kind}_{seed}", "seed": seed, "domain": {"lx_m": 3.5, "ly_m": 3.5},
            "time": {"ts_s": 1.0, "steps": 575}, "field": field, "sensor": {"noise_std": noise},
            "formations": [{"center_x_m": fx, "center_y_m": fy, "radius_m": 0.3}], "model": {"terms": terms}}


EXTRA = []  # --set overrides for every run


def run(tmp, kind, seed, estimator, law):
    sc = draw(kind, seed)
    base = os.path.join(tmp, f"{kind}_{seed}_{estimator}_{law}")
    cfg = base + ".json"
    with open(cfg, "w") as f:
        json.dump(sc, f)
    cmd = [SIM_PATH[0], "--config", cfg, "--out", base, "--quiet", "--no-figures",
           "--set", f"estimator.kind={estimator}", "--set", f"planner.law={law}"]
    for o in EXTRA:
        cmd += ["--set", o]
    if law == "lawnmower":
        cmd += ["--set", "rls.stationary_rows_only=false", "--set", "planner.dwell=false"]
    p = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        return {"kind": kind, "seed": seed, "failed": p.stderr.strip()[-300:]}
    bound = cramer_rao(cfg, base, cmd) if BOUND_PATH[0] else None
    with open(os.path.join(base, "summary.json")) as f:
        s = json.load(f)
    th = s["theta"]
    out = {"kind": kind, "seed": seed, "final_rel": s["rmse"]["final_rel"], "mean_rel": s["rmse"]["mean_rel"],
           "map_min": s.get("map_min_excess"), "wall_s": s["wall_s"]}
    if "estimator_consistent" in s:  # the estimator's verdict on itself (the ensemble's)
        out["consistent"] = s["estimator_consistent"]
    D = th["lap"]["truth"]
    out["d_err"] = (th["lap"]["estimate"] - D) / D
    out["z"] = {"lap": (th["lap"]["estimate"] - D) / th["lap"]["std"] if th["lap"]["std"] else None}
    # The leak located, where the estimator says: against the nearest source of the truth.
    srcs = [q for q in [sc["field"].get("source")] + sc["field"].get("sources", []) if q and q.get("rate_per_s")]
    nearest = lambda x, y: min(math.hypot(x - q["x_m"], y - q["y_m"]) for q in srcs)
    if s.get("identified"):
        out["identified"] = s["identified"]
    if srcs and s.get("leak_x_m") is not None:  # the identifier's leak fit: place, rate, start, each with its std
        ex, ey = s["leak_x_m"], s["leak_y_m"]
        src = min(srcs, key=lambda q: math.hypot(ex - q["x_m"], ey - q["y_m"]))
        out["leak_place_err"] = math.hypot(ex - src["x_m"], ey - src["y_m"])
        out["leak_rate_err"] = (s["leak_rate_per_s"] - src["rate_per_s"]) / src["rate_per_s"]
        out["leak_start_err"] = s["leak_start_s"] - src.get("t_start_s", 0.0)
        z = lambda e, sd: e / sd if sd else None
        out["z"].update({"leak_x": z(ex - src["x_m"], s["leak_x_std"]), "leak_y": z(ey - src["y_m"], s["leak_y_std"]),
                         "leak_rate": z(s["leak_rate_per_s"] - src["rate_per_s"], s["leak_rate_std"]),
                         "leak_start": z(out["leak_start_err"], s["leak_start_std"])})
    elif srcs and s.get("ensemble_release_x_m") is not None:
        ex, ey = s["ensemble_release_x_m"], s["ensemble_release_y_m"]
        src = min(srcs, key=lambda q: math.hypot(ex - q["x_m"], ey - q["y_m"]))
        out["leak_place_err"] = math.hypot(ex - src["x_m"], ey - src["y_m"])
        out["leak_rate_err"] = (s["ensemble_release_rate"] - src["rate_per_s"]) / src["rate_per_s"]
    if srcs and s.get("map_peak_x_m") is not None:  # the simple peer: the final map's maximum, any estimator
        out["map_max_place_err"] = nearest(s["map_peak_x_m"], s["map_peak_y_m"])
    if srcs and s.get("ensemble_peak_x_m") is not None:  # the members' maxima: their mean, with its std
        px, py = s["ensemble_peak_x_m"], s["ensemble_peak_y_m"]
        src = min(srcs, key=lambda q: math.hypot(px - q["x_m"], py - q["y_m"]))
        out["peak_place_err"] = math.hypot(px - src["x_m"], py - src["y_m"])
    if bound:
        out["bound"] = {k: bound[k] for k in ("d_rel", "v_rel", "source_place_m", "source_rate_rel", "source_start_s")
                        if bound.get(k) is not None}
    if kind in ADVECTION:
        speed = math.hypot(th["z_x"]["truth"], th["z_y"]["truth"])
        ex, ey = th["z_x"]["estimate"] - th["z_x"]["truth"], th["z_y"]["estimate"] - th["z_y"]["truth"]
        out["v_err"] = math.hypot(ex, ey) / speed
        for t, e in (("z_x", ex), ("z_y", ey)):
            out["z"][t] = e / th[t]["std"] if th[t]["std"] else None
    return out


def cramer_rao(cfg, base, cmd):
    """What the run's own readings can tell at best (coplan-bound over its map.nc's agent positions)."""
    sets = [cmd[i + 1] for i, a in enumerate(cmd) if a == "--set"]
    args = [BOUND_PATH[0], "--config", cfg, "--run", base]
    for o in sets:
        args += ["--set", o]
    p = subprocess.run(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        raise SystemExit(f"bench/family.py: {' '.join(args)}: {p.stderr.strip()[-300:]}")
    return json.loads(p.stdout)


# A run's error against its bound: the bound's keys beside the run's error keys.
BOUND_OF = {"d_err": "d_rel", "v_err": "v_rel", "leak_place_err": "source_place_m", "leak_rate_err": "source_rate_rel"}


def stats(rows):
    ok = [r for r in rows if "failed" not in r]
    res = {"runs": len(rows), "failed": len(rows) - len(ok)}
    for key in ("d_err", "v_err", "final_rel", "mean_rel", "leak_place_err", "leak_rate_err", "leak_start_err",
                "map_max_place_err", "peak_place_err"):
        xs = [abs(r[key]) for r in ok if r.get(key) is not None]
        if xs:
            res[key] = {"median": pct(xs, 50), "p90": pct(xs, 90), "worst": max(xs)}
    for key, b in BOUND_OF.items():  # the Cramer-Rao bound per run: its median, and the error's ratio to it
        pairs = [(abs(r[key]), r["bound"][b]) for r in ok if r.get(key) is not None and b in r.get("bound", {})]
        if pairs:
            res.setdefault("bound", {})[key] = {"median": pct([q for _, q in pairs], 50),
                                                "err_over_bound_median": pct([e / q for e, q in pairs if q > 0], 50)}
    ids = [r["identified"] for r in ok if r.get("identified")]
    if ids:
        res["identified"] = {m: ids.count(m) for m in sorted(set(ids))}
    verdicts = [r["consistent"] for r in ok if "consistent" in r]
    if verdicts:
        res["inconsistent_runs"] = sum(1 for v in verdicts if not v)
    mins = [r["map_min"] for r in ok if r.get("map_min") is not None]
    if mins:
        res["map_min"] = min(mins)
    zs = {}
    for r in ok:
        for t, z in r["z"].items():
            if z is not None and math.isfinite(z):
                zs.setdefault(t, []).append(z)
    res["rms_err_over_std"] = {t: math.sqrt(sum(z * z for z in v) / len(v)) for t, v in zs.items()}
    return res


# The family's acceptance bounds for one estimator/law: (what, value, lo, hi).
def acceptance(doc, row):
    dif, adv = doc["runs"].get(f"diffusion/{row}", []), doc["runs"].get(f"advection/{row}", [])
    sd, sa = stats(dif), stats(adv)
    pooled = stats(dif + adv)["rms_err_over_std"]
    inf = float("inf")
    checks = [("diffusion |D err| median", sd["d_err"]["median"], 0, 0.05), ("diffusion |D err| p90", sd["d_err"]["p90"], 0, 0.15),
              ("advection |D err| p90", sa["d_err"]["p90"], 0, 0.20), ("advection |v err| median", sa["v_err"]["median"], 0, 0.20),
              ("advection |v err| p90", sa["v_err"]["p90"], 0, 0.50)]
    for kind, st in (("diffusion", sd), ("advection", sa)):
        checks += [(f"{kind} time-averaged rel RMSE median", st["mean_rel"]["median"], 0, 0.25),
                   (f"{kind} final rel RMSE worst", st["final_rel"]["worst"], 0, 0.5),
                   (f"{kind} lowest map value", st.get("map_min", 0.0), 0, inf),
                   (f"{kind} failed runs", st["failed"], 0, 0)]
    checks += [(f"RMS error/std {t} over the family", v, 0.7, 1.5) for t, v in pooled.items()]
    return checks


# The bounds every kind is held to (puff, leak, two sources, a turning wind): (what, value, lo, hi).
LEAK_SOURCE_TERMS = ("leak_x", "leak_y", "leak_rate")


def silent_misses(rows):
    """Draws off by more than a bound and 3 of their own std (D beyond 20 %, v beyond 50 %, the final map
    beyond 0.5) that did not say they are inconsistent."""
    n = 0
    for r in rows:
        if "failed" in r or r.get("consistent") is False:
            continue
        z = r.get("z", {})
        far = lambda err, bound, zs: abs(err) > bound and any(v is not None and abs(v) > 3 for v in zs)
        if (far(r["d_err"], 0.2, [z.get("lap")]) or far(r.get("v_err", 0), 0.5, [z.get("z_x"), z.get("z_y")])
                or r["final_rel"] > 0.5):
            n += 1
    return n


def kinds_acceptance(doc, row):
    checks = []
    inf = float("inf")
    for name, rows in doc["runs"].items():
        kind, est_law = name.split("/", 1)
        if est_law != row:
            continue
        st = stats(rows)
        checks += [(f"{kind} |D err| median", st["d_err"]["median"], 0, 0.05), (f"{kind} |D err| p90", st["d_err"]["p90"], 0, 0.20),
                   (f"{kind} time-averaged rel RMSE median", st["mean_rel"]["median"], 0, 0.25),
                   (f"{kind} final rel RMSE worst", st["final_rel"]["worst"], 0, 0.5),
                   (f"{kind} failed runs", st["failed"], 0, 0),
                   (f"{kind} draws off by a bound and 3 std, silent", silent_misses(rows), 0, 0)]
        if kind in ADVECTION:
            checks += [(f"{kind} |v err| median", st["v_err"]["median"], 0, 0.20), (f"{kind} |v err| p90", st["v_err"]["p90"], 0, 0.50)]
        if kind in LEAKS:
            place, rate = st.get("leak_place_err"), st.get("leak_rate_err")
            checks += [(f"{kind} leak place median (m)", place["median"] if place else inf, 0, 0.15),
                       (f"{kind} leak place p90 (m)", place["p90"] if place else inf, 0, 0.4),
                       (f"{kind} leak rate median", rate["median"] if rate else inf, 0, 0.25)]
        for t, v in st["rms_err_over_std"].items():
            if t in ("lap", "z_x", "z_y") or (kind in LEAKS and t in LEAK_SOURCE_TERMS):
                checks.append((f"{kind} RMS error/std {t}", v, 0.7, 1.5))
    return checks


def report_checks(checks, label):
    """Prints each (what, value, lo, hi) as met or missed; 1 if any is missed, else 0."""
    missed = 0
    for what, v, lo, hi in checks:
        ok = lo <= v <= hi
        missed += not ok
        print(f"{'ok    ' if ok else 'MISSED'} {what}: {v:.4g} (bound [{lo:g}, {hi:g}])")
    print(f"{label}: {'all met' if not missed else f'{missed} missed'}")
    return 1 if missed else 0


def check(path, row, bounds="family"):
    with open(path) as f:
        doc = json.load(f)
    return report_checks((acceptance if bounds == "family" else kinds_acceptance)(doc, row), f"{path} {row} ({bounds})")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--draws", type=int, default=24)
    ap.add_argument("--first-seed", type=int, default=1001)
    ap.add_argument("--estimators", default="paper,ensemble")
    ap.add_argument("--laws", default="auto")
    ap.add_argument("--kinds", default="diffusion,advection")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 2, help="runs at once (default: one per CPU)")
    ap.add_argument("--out", default="-")
    ap.add_argument("--sim", default=SIM_PATH[0], help="the coplan-sim binary (a copy keeps a sweep safe from rebuilds)")
    ap.add_argument("--no-bound", action="store_true", help="do not compute each run's Cramer-Rao bound (coplan-bound)")
    ap.add_argument("--bound", default=BOUND_PATH[0], help="the coplan-bound binary")
    ap.add_argument("--set", action="append", default=[], help="key=value for every run (coplan-sim --set)")
    ap.add_argument("--merge", nargs="+", help="merge earlier --out files of the same draws into --out, run nothing")
    ap.add_argument("--check", help="check the family's acceptance bounds on this --out file (exit 1 if a bound is missed), run nothing")
    ap.add_argument("--row", default="ensemble/auto", help="--check: the estimator/law checked")
    ap.add_argument("--bounds", default="family", choices=("family", "kinds"),
                    help="--check: the puff family's bounds (diffusion, advection) or every kind's (each kind in the file)")
    a = ap.parse_args()
    if a.check:
        sys.exit(check(a.check, a.row, a.bounds))
    if a.merge:
        parts = []
        for path in a.merge:
            with open(path) as f:
                parts.append(json.load(f))
        merged = dict(parts[0])
        merged["wall_s"] = sum(p.get("wall_s", 0) for p in parts)
        merged["runs_total"] = sum(p.get("runs_total", 0) for p in parts)
        for p in parts[1:]:
            if p["seeds"] != merged["seeds"]:
                sys.exit(f"bench/family.py: {path}: other draws than {a.merge[0]}")
            merged["summary"] = {**merged["summary"], **p["summary"]}
            merged["runs"] = {**merged["runs"], **p["runs"]}
        write_json(merged, a.out)
        return
    EXTRA.extend(a.set)
    SIM_PATH[0] = a.sim
    BOUND_PATH[0] = "" if a.no_bound else a.bound
    if a.draws < 1:
        sys.exit("bench/family.py: --draws must be >= 1")
    kinds = a.kinds.split(",")
    unknown = [k for k in kinds if k not in KIND_OFFSET]
    if unknown:
        sys.exit(f"bench/family.py: --kinds: unknown {', '.join(unknown)} (known: {', '.join(KIND_OFFSET)})")
    seeds = {k: [a.first_seed + KIND_OFFSET[k] + i for i in range(a.draws)] for k in kinds}
    for k in kinds:
        print(f"{k} seeds: {seeds[k][0]}..{seeds[k][-1]}", file=sys.stderr)
    jobs = [(k, s, e, l) for k in kinds for e in a.estimators.split(",") for l in a.laws.split(",") for s in seeds[k]]
    t0 = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="coplan_family_") as tmp, ThreadPoolExecutor(a.jobs) as pool:
        rows = list(pool.map(lambda j: run(tmp, *j), jobs))
    wall = time.monotonic() - t0
    table = {}
    for (k, s, e, l), r in zip(jobs, rows):
        table.setdefault(f"{k}/{e}/{l}", []).append(r)
    summary = {name: stats(rs) for name, rs in table.items()}
    write_json({"draws": a.draws, "seeds": seeds, "jobs": a.jobs, "runs_total": len(jobs), "wall_s": wall,
                "summary": summary, "runs": table}, a.out)
    for name, st in summary.items():
        f = lambda key: (f"{st[key]['median']:.3f}/{st[key]['p90']:.3f}" if key in st else "-")
        print(f"{name}: D {f('d_err')}  v {f('v_err')}  final {f('final_rel')} (worst "
              f"{st.get('final_rel', {}).get('worst', float('nan')):.2f})  mean {f('mean_rel')}  min {st.get('map_min')}  "
              f"err/std {', '.join(f'{t} {v:.2f}' for t, v in st['rms_err_over_std'].items())}  failed {st['failed']}"
              + (f"  leak place {f('leak_place_err')} m rate {f('leak_rate_err')}" if "leak_place_err" in st else "")
              + (f"  inconsistent {st['inconsistent_runs']}" if "inconsistent_runs" in st else "")
              + "".join(f"  bound {k} {b['median']:.3g} (err/bound {b['err_over_bound_median']:.3g})"
                        for k, b in st.get("bound", {}).items()),
              file=sys.stderr)


if __name__ == "__main__":
    main()
