#!/usr/bin/env bash
# libFuzzer campaigns (docs/HARDENING.md): builds the fuzz programs with clang, ASan and UBSan
# (every report fatal) in ./build-fuzz and runs each target for --seconds (default 600), two at
# a time, starting from the committed corpus tests/fuzz/corpus/<target>. Prints per target the
# runs, coverage, corpus size and findings; exits 1 on any finding (build-fuzz/artifacts/).
#   tests/fuzz/run.sh [--seconds N] [--merge] [target ...]
#   --merge: add the inputs that found new coverage to the committed corpus.
set -euo pipefail
cd "$(dirname "$0")/../.."
SECONDS_PER=600
MERGE=0
TARGETS=()
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) SECONDS_PER="$2"; shift 2 ;;
    --merge) MERGE=1; shift ;;
    -*) echo "run.sh: unknown option $1" >&2; exit 2 ;;
    *) TARGETS+=("$1"); shift ;;
  esac
done
[ "${#TARGETS[@]}" -gt 0 ] || TARGETS=(scenario sensor_grid netcdf topic_json inbound ws_protocol cdr)
command -v clang++ > /dev/null || deploy/install-deps.sh --fuzz
SAN="-fsanitize=address,undefined -fno-sanitize-recover=all -fsanitize=fuzzer-no-link"
cmake -S . -B build-fuzz -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCOPLAN_FUZZ=ON -DCOPLAN_BUILD_BENCHMARKS=OFF -DCMAKE_CXX_FLAGS="$SAN" -DCMAKE_C_FLAGS="$SAN" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" > /dev/null
cmake --build build-fuzz -j"$(nproc)" --target "${TARGETS[@]/#/fuzz_}"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export LSAN_OPTIONS="suppressions=$PWD/tests/fuzz/lsan.supp"
mkdir -p build-fuzz/artifacts build-fuzz/logs
campaign() {
  local t="$1" work="build-fuzz/corpus/$1"
  mkdir -p "$work"
  # -timeout: an input running 10 s is a hang; -rss_limit_mb: one over 2 GB is a finding too.
  build-fuzz/bin/fuzz_"$t" -max_total_time="$SECONDS_PER" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="build-fuzz/artifacts/$t-" "$work" "tests/fuzz/corpus/$t" > "build-fuzz/logs/$t.log" 2>&1 || true
}
running=0
for t in "${TARGETS[@]}"; do
  campaign "$t" &
  running=$((running + 1))
  if [ "$running" -ge 2 ]; then wait -n; running=$((running - 1)); fi
done
wait
status=0
printf '%-12s %10s %8s %8s %8s %s\n' target runs cov ft corpus findings
for t in "${TARGETS[@]}"; do
  log="build-fuzz/logs/$t.log"
  runs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$log" | awk '{print $2}' | tail -1)
  last=$(grep -E '^#[0-9]+' "$log" | tail -1)
  cov=$(echo "$last" | grep -o 'cov: [0-9]*' | awk '{print $2}')
  ft=$(echo "$last" | grep -o 'ft: [0-9]*' | awk '{print $2}')
  corp=$(echo "$last" | grep -o 'corp: [0-9]*' | awk '{print $2}')
  found=$(ls build-fuzz/artifacts/ 2>/dev/null | grep -c "^$t-" || true)
  printf '%-12s %10s %8s %8s %8s %s\n' "$t" "${runs:-?}" "${cov:-?}" "${ft:-?}" "${corp:-?}" "$found"
  if [ "$found" -ne 0 ] || [ -z "$runs" ]; then status=1; fi
  if [ "$MERGE" = 1 ]; then
    build-fuzz/bin/fuzz_"$t" -merge=1 "tests/fuzz/corpus/$t" "build-fuzz/corpus/$t" > "build-fuzz/logs/$t.merge.log" 2>&1
  fi
done
[ "$status" -eq 0 ] || echo "run.sh: findings (or a campaign that did not run): see build-fuzz/artifacts and build-fuzz/logs" >&2
exit "$status"
