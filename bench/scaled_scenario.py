#!/usr/bin/python3
"""Writes a copy of a scenario with F formations of 4 agents (placed on a grid of start points
inside the domain) and/or an N x N map grid: input for the scaling benchmarks.
  scaled_scenario.py SRC DST --formations F [--grid N]"""
import argparse, json, math, os

ap = argparse.ArgumentParser()
ap.add_argument("src")
ap.add_argument("dst")
ap.add_argument("--formations", type=int, default=1)
ap.add_argument("--grid", type=int, default=0)
a = ap.parse_args()
with open(a.src) as f:
    text = "\n".join(l for l in f.read().splitlines() if not l.lstrip().startswith("//"))
sc = json.loads(text)
base = sc["formations"][0]
lx, ly = sc["domain"]["lx_m"], sc["domain"]["ly_m"]
side = math.ceil(math.sqrt(a.formations))
forms = []
for i in range(a.formations):
    fx = dict(base)
    if a.formations > 1:
        fx["center_x_m"] = round(0.6 + (lx - 1.2) * ((i % side) + 0.5) / side, 3)
        fx["center_y_m"] = round(0.6 + (ly - 1.2) * ((i // side) + 0.5) / side, 3)
    forms.append(fx)
sc["formations"] = forms
if a.grid:
    sc.setdefault("observer", {})["nx"] = a.grid
    sc["observer"]["ny"] = a.grid
# Relative data paths stay valid: write next to the source when asked to, else resolve them.
with open(a.dst, "w") as f:
    json.dump(sc, f, indent=1)
