#!/usr/bin/env bash
# Behaviour unchanged across a refactor: records coplan-sim's trace.csv and summary.json for
# every shipped scenario (and the estimator / fusion variants the equivalence tests run over
# DDS), then compares a later build's outputs with them (below: what "identical" means).
#
#   tools/dev/same_outputs.sh record DIR     run the cases with build/bin/coplan-sim into DIR
#   tools/dev/same_outputs.sh compare DIR    run them again, exit 1 naming every file that differs
#
# DDS=1 adds lockstep runs over DDS (coplan-launch, each in its own network namespace, loopback
# only) on every vendor mix: their trace.csv and summary.json are compared too.
# trace.csv is compared byte for byte. summary.json is compared by value, every number to the
# bit: both sides are parsed and printed in one canonical form (keys in order, every number as
# the shortest text that reads back to the same double), so that a change of the writer's
# layout alone is not a difference; its wall_s (the run's wall time) is dropped.
# BIN (default build/bin) selects the build; JOBS (default 2) the runs at once.
set -euo pipefail
cd "$(dirname "$0")/../.."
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
  if [ "${DDS:-0}" = 1 ]; then
    for v in fast cyclone mixed; do echo "dds-$v-default|default|--dds $v"; done
    echo "dds-mixed-advection-ensemble|advection|--dds mixed --set estimator.kind=ensemble"
    echo "dds-mixed-default-source|default|--dds mixed --set estimator.kind=source"
    echo "dds-mixed-advection-consensus|advection|--dds mixed --set fusion.mode=consensus --set fusion.graph=ring --set fusion.consensus_iterations=3"
    echo "dds-fast-two_formations|two_formations|--dds fast"
  fi
}

run_one() {  # name scenario extra out_root
  local name=$1 scenario=$2 extra=$3 root=$4
  local cmd=("$BIN/coplan-sim" --quiet)
  case "$name" in dds-*) cmd=(tests/dds/netns_run.sh "$BIN/coplan-launch") ;; esac
  # shellcheck disable=SC2086
  if ! "${cmd[@]}" --no-figures --config "deploy/scenarios/$scenario.json" --out "$root/$name" $extra \
      >"$root/$name.log" 2>&1; then
    echo "$name: ${cmd[*]} failed (log: $root/$name.log)" >&2
    return 1
  fi
  rm -f "$root/$name/map.nc"
}
# canon FILE: summary.json in its canonical form (see above) on stdout.
canon() {
  python3 - "$1" <<'EOF'
import json, sys
def num(x):
    if isinstance(x, bool) or x is None or isinstance(x, str):
        return x
    if isinstance(x, (int, float)):
        return repr(float(x))
    if isinstance(x, list):
        return [num(v) for v in x]
    return {k: num(v) for k, v in x.items()}
d = json.load(open(sys.argv[1]))
d.pop("wall_s", None)
print(json.dumps(num(d), indent=1))
EOF
}
export -f run_one canon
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
  canon "$dir/$name/summary.json" >"$out/$name/summary.recorded.canon"
  canon "$out/$name/summary.json" >"$out/$name/summary.canon"
  for pair in "$dir/$name/trace.csv $out/$name/trace.csv" \
              "$out/$name/summary.recorded.canon $out/$name/summary.canon"; do
    read -r a b <<<"$pair"
    if ! cmp -s "$a" "$b"; then
      echo "DIFFERS: $name/$(basename "$b")" >&2
      diff <(head -c 100000 "$a") <(head -c 100000 "$b") | head -6 >&2 || true
      bad=1
    fi
  done
done < <(cases)
if [ $bad -ne 0 ]; then echo "outputs changed" >&2; exit 1; fi
echo "all $(cases | wc -l) cases identical to $dir (trace.csv byte for byte, summary.json value for value)"
