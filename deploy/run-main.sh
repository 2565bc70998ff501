#!/usr/bin/env bash
# Installs the Debian packages, builds, and runs the main job: the default scenario.
# Outputs go to out/default/ (trace.csv, summary.json, map.nc, fig_*.png).
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/install-deps.sh
deploy/build.sh
OUT=${OUT:-out/default}
if [ -x build/bin/coplan-launch ]; then
  build/bin/coplan-launch --config deploy/scenarios/default.json --out "$OUT" "$@"
else
  build/bin/coplan-sim --config deploy/scenarios/default.json --out "$OUT" "$@"
fi
echo "outputs: $OUT/ (trace.csv, summary.json, map.nc, fig_truth.png, fig_map.png, fig_theta.png, fig_rmse.png)"
