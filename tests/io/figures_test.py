#!/usr/bin/python3
"""The four figures of a run exist, decode, have the stated size and are not blank."""
import os
import subprocess
import sys
import tempfile

import matplotlib.image as mpimg
import numpy as np

bindir, scenarios = sys.argv[1], sys.argv[2]
out = tempfile.mkdtemp(prefix="coplan_fig_")
subprocess.run([os.path.join(bindir, "coplan-sim"), "--quiet", "--config", os.path.join(scenarios, "default.json"),
                "--out", out, "--set", "time.steps=120"], check=True)
sizes = {"fig_truth.png": (450, 1600), "fig_map.png": (450, 1600), "fig_theta.png": (450, 800), "fig_rmse.png": (450, 800)}
MIN_STD = 0.05  # grey-level standard deviation (0..1): a blank or single-colour image is ~0
failures = 0
for name, (h, w) in sizes.items():
    img = mpimg.imread(os.path.join(out, name))
    grey = img[..., :3].mean(axis=2)
    ok = img.shape[0] == h and img.shape[1] == w and float(grey.std()) > MIN_STD
    print(f"{name}: {img.shape[1]}x{img.shape[0]} std={grey.std():.3f} {'ok' if ok else 'FAIL'}")
    failures += not ok
print(f"{len(sizes) - failures} passed, {failures} failed")
sys.exit(1 if failures else 0)
