#!/usr/bin/env bash
# Behaviour unchanged across a refactor: records coplan-sim's trace.csv and summary.json for
# every shipped scenario (and the estimator / fusion variants the equivalence tests run over
# DDS), then compares a later build's outputs with them byte for byte.
#
#   tools/same_outputs.sh record DIR     run the cases with build/bin/coplan-sim into DIR
#   tools/same_outputs.sh compare DIR    run them again, exit 1 naming every file that differs
#
# summary.json's wall_s (the run's wall time) is the one field that may differ and is dropped.
# The DDS side is covered by the Equivalence tests (a lockstep run over every vendor mix equals
# coplan-sim), so an unchanged coplan-sim output is unchanged over DDS too.
# BIN (default build/bin) selects the build; JOBS (default 2) the runs at once.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${BIN:-build/bin}
JOBS=${JOBS:-2}

usage() { echo "usage: $0 record|compare DIR" >&2; exit 2; }
[ $# -eq 2 ] || usage
mode=$1 dir=$2
case "$mode" in record|compare) ;; *) usage ;; esac
[ -x "$BIN/coplan-sim" ] || { echo "$0: $BIN/coplan-sim not built" >&2; exit 2; }

# name|scenario|extra options
cases() {
  for s in default advection two_formations sensor_grid co2_lab; do echo "$s|$s|"; done
  for s in default advection; do
    echo "$s-ensemble|$s|--set estimator.kind=ensemble"
    echo "$s-source|$s|--set estimator.kind=source"
    echo "$s-consensus|$s|--set fusion.mode=consensus --set fusion.graph=ring --set fusion.consensus_iterations=3"
  done
  echo "two_formations-consensus|two_formations|--set fusion.mode=consensus"
}

run_one() {  # name scenario extra out_root
  local name=$1 scenario=$2 extra=$3 root=$4
  # shellcheck disable=SC2086
  if ! "$BIN/coplan-sim" --quiet --no-figures --config "deploy/scenarios/$scenario.json" --out "$root/$name" $extra \
      >"$root/$name.log" 2>&1; then
    echo "$name: coplan-sim failed (log: $root/$name.log)" >&2
    return 1
  fi
  rm -f "$root/$name/map.nc"
  python3 - "$root/$name/summary.json" <<'EOF'
import json, sys
p = sys.argv[1]
s = json.load(open(p))
s.pop("wall_s", None)
open(p, "w").write(json.dumps(s, indent=1, sort_keys=True) + "\n")
EOF
}
export -f run_one
export BIN

if [ "$mode" = record ]; then
  out=$dir
  mkdir -p "$out"
else
  [ -d "$dir" ] || { echo "$0: no recorded outputs in $dir" >&2; exit 2; }
  out=$(mktemp -d)
  trap 'rm -rf "$out"' EXIT
fi
cases | xargs -P "$JOBS" -I{} bash -c 'IFS="|" read -r n s e <<<"{}"; run_one "$n" "$s" "$e" "'"$out"'"'

if [ "$mode" = record ]; then
  (cd "$out" && find . -name trace.csv -o -name summary.json | sort | xargs sha256sum >SHA256SUMS)
  echo "recorded $(cases | wc -l) cases in $out (git $(git rev-parse --short HEAD 2>/dev/null || echo '?'))"
  exit 0
fi
bad=0
while IFS="|" read -r name _ _; do
  for f in trace.csv summary.json; do
    if ! cmp -s "$dir/$name/$f" "$out/$name/$f"; then
      echo "DIFFERS: $name/$f" >&2
      diff <(head -c 100000 "$dir/$name/$f") <(head -c 100000 "$out/$name/$f") | head -6 >&2 || true
      bad=1
    fi
  done
done < <(cases)
if [ $bad -ne 0 ]; then echo "outputs changed" >&2; exit 1; fi
echo "all $(cases | wc -l) cases identical to $dir (trace.csv, summary.json)"
