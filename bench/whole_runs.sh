#!/usr/bin/env bash
# Whole-run benchmarks: times complete runs several times and reports medians as JSON.
#   bench/whole_runs.sh [RUNS]     (default 5; needs a build in ./build)
# - coplan-sim on default.json (wall seconds, steps/s)
# - coplan-launch lockstep on default.json for fast, cyclone and mixed (steps/s, ratio to sim)
# The DDS runs happen inside a private network namespace (tests/dds/netns_run.sh, root).
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${1:-5}
BIN=build/bin
SC=deploy/scenarios/default.json
STEPS=$(python3 -c "import json;print(json.load(open('$SC'))['time']['steps'])" 2>/dev/null || echo 575)
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT

median() { sort -g | awk '{a[NR]=$1} END {if (NR%2) print a[(NR+1)/2]; else print (a[NR/2]+a[NR/2+1])/2}'; }
now() { date +%s.%N; }
time_cmd() {  # prints wall seconds of "$@"
  local t0 t1
  t0=$(now); "$@" > /dev/null 2>&1; t1=$(now)
  awk -v a="$t0" -v b="$t1" 'BEGIN {printf "%.4f\n", b - a}'
}

sim=$(for i in $(seq "$RUNS"); do time_cmd "$BIN/coplan-sim" --quiet --config "$SC" --out "$TMP/sim"; done | median)
declare -A dds
for v in fast cyclone mixed; do
  dds[$v]=$(for i in $(seq "$RUNS"); do time_cmd tests/dds/netns_run.sh "$BIN/coplan-launch" --config "$SC" --out "$TMP/$v" --dds "$v"; done | median)
done
awk -v steps="$STEPS" -v runs="$RUNS" -v sim="$sim" -v f="${dds[fast]}" -v c="${dds[cyclone]}" -v m="${dds[mixed]}" \
    -v cpu="$(nproc)" -v host="$(uname -srm)" 'BEGIN {
  printf "{\n  \"machine\": {\"cores\": %d, \"kernel\": \"%s\"},\n  \"runs\": %d, \"steps\": %d,\n", cpu, host, runs, steps
  printf "  \"coplan_sim\": {\"wall_s_median\": %.4f, \"steps_per_s\": %.1f},\n", sim, steps / sim
  printf "  \"lockstep\": {\n"
  printf "    \"fast\": {\"wall_s_median\": %.4f, \"steps_per_s\": %.1f, \"ratio_to_sim\": %.4f},\n", f, steps / f, sim / f
  printf "    \"cyclone\": {\"wall_s_median\": %.4f, \"steps_per_s\": %.1f, \"ratio_to_sim\": %.4f},\n", c, steps / c, sim / c
  printf "    \"mixed\": {\"wall_s_median\": %.4f, \"steps_per_s\": %.1f, \"ratio_to_sim\": %.4f}\n", m, steps / m, sim / m
  printf "  },\n  \"note\": \"lockstep wall time includes process start-up and DDS discovery\"\n}\n"
}'
