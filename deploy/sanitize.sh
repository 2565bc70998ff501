#!/usr/bin/env bash
# The sanitizer job (run by test.sh after the suite): a second build in ./build-asan with
# AddressSanitizer + UndefinedBehaviorSanitizer (every UB report fatal), of the programs and tests
# that need no DDS: the cores, config, io and sim tests, the inbound checks, the fuzz corpus
# replays, and a short coplan-sim run. Any report fails the job.
#   sanitize.sh [ctest args...]
set -euo pipefail
cd "$(dirname "$0")/.."
SAN="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
# -O1 -g1: instrumented code compiles several times faster than at -O2 and still runs the sim
# tests in minutes; line numbers in reports.
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=None -DCOPLAN_BUILD_BENCHMARKS=OFF \
  -DCMAKE_CXX_FLAGS="-O1 -g1 $SAN" -DCMAKE_C_FLAGS="-O1 -g1 $SAN" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" > /dev/null
TARGETS=(common_core_test fusion_core_test mapper_core_test planner_core_test agent_core_test robot_core_test
         mission_layout_test mission_test netsim_core_test baselines_core_test config_test inbound_test sim_test netcdf_truth_test map_nc_test coplan-sim
         wire_types_test fuzz_scenario_replay fuzz_sensor_grid_replay fuzz_netcdf_replay fuzz_topic_json_replay
         fuzz_inbound_replay fuzz_ws_protocol_replay fuzz_cdr_replay coplan-bound)
cmake --build build-asan -j"$(nproc)" --target "${TARGETS[@]}"
# halt_on_error: the first report ends the process with a failure; leaks are reports too.
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:abort_on_error=0:exitcode=86"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:exitcode=87"
export LSAN_OPTIONS="suppressions=$PWD/tests/fuzz/lsan.supp"
# The libraries built here (labels); alloc_test replaces operator new, which ASan owns; of the
# ensemble acceptance seeds (about a minute each under ASan) the first of each scenario runs
# here, all 16 in the normal suite. The whole missions where the ensemble's identifier fits its
# leaks (a leak, the real recording: a double sine sum per reading, 3-4 minutes a run under ASan)
# run in the normal suite; their code is the Identifier.* and Source.* tests', which run here.
ctest --test-dir build-asan --output-on-failure -j"$(nproc)" --timeout 900 -L '^(core|config|sim|io|fuzz)$' \
  -E '^(SteadyStateAllocations|Figures)\.|_NOT_BUILT|EnsembleAcceptance.*_seed[2-9]|^Summary\.(AnEnsembleThetaThatHasNotSettledIsSaid|TheFinalMapsPeakLocatesALeak|ALeakIsLocatedAndIdentifiedWithTheDefaults)$|^Co2Lab\.Ensemble' "$@"
# A short run end to end: default scenario, 60 steps, its outputs written.
out="$(mktemp -d)"
build-asan/bin/coplan-sim --config deploy/scenarios/default.json --out "$out" --set time.steps=60 --no-figures
rm -rf "$out"
echo "sanitize.sh: no ASan or UBSan report"
