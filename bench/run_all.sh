#!/usr/bin/env bash
# Every benchmark in one run, then docs/BENCHMARKS.md from their JSON output.
#   bench/run_all.sh [RUNS]     (as root; default 5; builds first; root for the DDS runs' namespaces)
# Writes bench/results/{micro,whole_runs,security,baselines_<scenario>,lyapunov,seeds}.json and docs/BENCHMARKS.md.
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${1:-5}
deploy/build.sh > /dev/null
R=bench/results
mkdir -p "$R"
PY=/usr/bin/python3
echo "bench: micro-benchmarks" >&2
build/bin/coplan-micro-bench --benchmark_format=json --benchmark_out="$R/micro.json" --benchmark_out_format=json > /dev/null
echo "bench: whole runs ($RUNS each)" >&2
$PY bench/whole_runs.py --runs "$RUNS" --out "$R/whole_runs.json"
$PY bench/truth_cost.py --runs "$RUNS" --out "$R/truth_cost.json"
$PY bench/security_cost.py --runs 3 --out "$R/security.json"
echo "bench: real time at rate 20 per estimator" >&2
$PY bench/realtime_misses.py --runs 5 --out "$R/realtime_misses.json"
echo "bench: the measurement -> waypoint path hop by hop, without and with runtime.rt_priority and runtime.keep_awake" >&2
$PY bench/latency_hops.py --runs 3 --out "$R/latency_hops.json" 2> /dev/null
$PY bench/latency_hops.py --runs 3 --set runtime.rt_priority=20 --out "$R/latency_hops_rt.json" 2> /dev/null
$PY bench/latency_hops.py --runs 3 --set runtime.rt_priority=20 --set runtime.keep_awake=true --out "$R/latency_hops_rt_awake.json" 2> /dev/null
echo "bench: the same path with no middleware (plain UDP), over both CPUs, on one, and with both kept awake" >&2
tests/dds/netns_run.sh $PY bench/bare_chain.py --fifo 20 --runs 2 --out "$R/bare_chain.json" 2> /dev/null
tests/dds/netns_run.sh $PY bench/bare_chain.py --fifo 20 --runs 2 --cpus 0 --out "$R/bare_chain_one_cpu.json" 2> /dev/null
tests/dds/netns_run.sh $PY bench/bare_chain.py --fifo 20 --runs 2 --keep-awake --out "$R/bare_chain_awake.json" 2> /dev/null
if command -v cyclictest > /dev/null; then  # rt-tests: the machine's wake-up floor
  $PY bench/wakeup_floor.py --out "$R/wakeup_floor.json" 2> /dev/null
fi
for sc in default advection; do
  echo "bench: baselines on $sc" >&2
  out="$R/baselines_$sc"
  build/bin/coplan-baselines --config "deploy/scenarios/$sc.json" --out "$out.json" \
    --layout deploy/scenarios/sensor_grid.json --grid-kf-nodes 41 2> /dev/null
  for law in lawnmower random_walk; do
    build/bin/coplan-baselines --config "deploy/scenarios/$sc.json" --out "${out}_$law.json" --method coplan \
      --set "planner.law=$law" 2> /dev/null
  done
done
echo "bench: Lyapunov function along noise-free runs" >&2
build/bin/coplan-lyapunov-check > "$R/lyapunov.json" 2> /dev/null
echo "bench: identification over seeds" >&2
$PY bench/seeds.py --seeds 8 --out "$R/seeds.json" 2> /dev/null
echo "bench: estimators and laws over the scenario family" >&2
$PY bench/family.py --draws 24 --estimators paper,ensemble,source --laws auto --out "$R/family_auto.json" 2> /dev/null
$PY bench/family.py --draws 24 --estimators ensemble --laws auto,ascend,lawnmower --out "$R/family_ensemble.json" 2> /dev/null
$PY bench/family.py --merge "$R/family_auto.json" "$R/family_ensemble.json" --out "$R/family.json"
echo "bench: the same over draws nothing was tuned on" >&2
$PY bench/family.py --draws 24 --first-seed 5001 --estimators paper,ensemble,source --laws auto --out "$R/family_unseen.json" 2> /dev/null
echo "bench: leaks (the ensemble outside its family)" >&2
$PY bench/family.py --draws 24 --kinds leak,leak_advection --estimators paper,ensemble --out "$R/family_leak.json" 2> /dev/null
$PY bench/family.py --draws 24 --kinds leak,leak_advection --estimators ensemble \
    --set estimator.ensemble.release_rate_std=300 --set estimator.ensemble.blobs_max=0 \
    --out "$R/family_leak_release.json" 2> /dev/null
$PY bench/family.py --draws 24 --kinds leak_switching,leak_switching_advection,two_sources,two_sources_advection,wind_change \
    --estimators paper,ensemble --out "$R/family_kinds.json" 2> /dev/null
if [ -d ../shared/data/co2_lab ]; then
  echo "bench: the real CO2 recording over seeds" >&2
  $PY bench/co2_lab.py --seeds 1-16 --out "$R/co2_lab.json" 2> /dev/null
  $PY bench/co2_lab.py --seeds 49-96 --out "$R/co2_lab_unseen.json" 2> /dev/null
  $PY bench/co2_lab.py --seeds 17-48 --estimators ensemble --out "$R/co2_lab_tuned.json" 2> /dev/null
  $PY bench/co2_lab.py --seeds 1-16 --estimators ensemble --set estimator.ensemble.field_error_rel=0 \
      --out "$R/co2_lab_no_field_error.json" 2> /dev/null
  $PY bench/co2_lab.py --seeds 49-96 --estimators ensemble --set estimator.ensemble.field_error_rel=0 \
      --out "$R/co2_lab_no_field_error_unseen.json" 2> /dev/null
fi
echo "bench: the replicated ensemble (no central node) in real time, loopback and impaired links" >&2
$PY bench/replicated.py --scenarios default,advection --seeds 1-5 --out "$R/replicated.json" 2> /dev/null || true
$PY bench/replicated.py --team16 5 --out "$R/replicated_team16.json" 2> /dev/null || true
echo "bench: robots in the loop (coplan-robot-sim), and out of the box at rate 5" >&2
$PY bench/robots.py --seeds 1-5 --out "$R/robots.json" 2> /dev/null
$PY bench/robots.py --seeds 1 --kinds sim --rate 5 --out "$R/robots_rate5.json" 2> /dev/null
$PY bench/robots.py --check "$R/robots_rate5.json" || true
echo "bench: discovery against team size (4, 16, 64 agents; both modes, both vendors)" >&2
$PY bench/discovery.py --teams 4,16 --runs 3 --out "$R/discovery_small.json" 2> /dev/null
$PY bench/discovery.py --teams 64 --runs 1 --limit 300 --out "$R/discovery_64.json" 2> /dev/null
$PY bench/report.py "$R" > docs/BENCHMARKS.md
echo "bench: wrote docs/BENCHMARKS.md" >&2
