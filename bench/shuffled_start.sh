#!/usr/bin/env bash
# Start-up in any order, N missions in a row: default.json (40 steps, agent timeout 1 s) with its
# processes started shuffled, each after a random delay up to 10 s (coplan-launch --start-shuffle
# SEED:10, seeds 1..N), each in its own network namespace; a mission passes when it exits 0, no
# agent was declared lost and its trace is byte for byte the one of a start all at once.
#   bench/shuffled_start.sh [N] [fast|cyclone|mixed]    (as root: network namespaces)
set -euo pipefail
N="${1:-20}" DDS="${2:-fast}"
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BIN="$ROOT/build/bin" RUN="$ROOT/tests/dds/netns_run.sh"
OUT="$(mktemp -d)"
trap 'rm -rf "$OUT"' EXIT
LAUNCH=("$BIN/coplan-launch" --no-figures --config "$ROOT/deploy/scenarios/default.json" --dds "$DDS"
        --set time.steps=40 --set runtime.agent_timeout_s=1)
"$RUN" "${LAUNCH[@]}" --out "$OUT/together" > /dev/null 2>&1
pass=0
for seed in $(seq 1 "$N"); do
  start=$(date +%s%N)
  if "$RUN" "${LAUNCH[@]}" --out "$OUT/s$seed" --start-shuffle "$seed:10" > "$OUT/s$seed.log" 2>&1 &&
     cmp -s "$OUT/together/trace.csv" "$OUT/s$seed/trace.csv" &&
     python3 -c "import json,sys; sys.exit(json.load(open('$OUT/s$seed/summary.json'))['lost_agents'] != 0)"; then
    pass=$((pass + 1)); verdict=ok
  else
    verdict=FAILED
  fi
  echo "seed $seed $verdict $(( ($(date +%s%N) - start) / 1000000 )) ms"
done
echo "shuffled_start: $pass of $N passed ($DDS)"
[ "$pass" = "$N" ]
