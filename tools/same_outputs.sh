#!/usr/bin/env bash
# Behaviour unchanged across a refactor: records coplan-sim's trace.csv and summary.json for
# every shipped scenario (and the estimator / fusion variants the equivalence tests run over
# DDS), then compares a later build's outputs with them byte for byte.
#
#   tools/same_outputs.sh record DIR     run the cases with build/bin/coplan-sim into DIR
#   tools/same_outputs.sh compare DIR    run them again, exit 1 naming every file that differs
#
# DDS=1 adds lockstep runs over DDS (coplan-launch, each in its own network namespace, loopback
# only) on every vendor mix: their trace.csv and summary.json are compared byte for byte too.
# summary.json's wall_s line (the run's wall time) is the one that may differ and is dropped;
# every other byte is compared.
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
  # The last line before the closing brace is wall_s: drop it, keep every other byte.
  python3 - "$root/$name/summary.json" <<'EOF'
import re, sys
p = sys.argv[1]
s = open(p).read()
t = re.sub(r',\n *"wall_s": [^\n]*\n}\n$', '\n}\n', s)
if t == s:
    sys.exit(p + ": no wall_s line where expected")
open(p, "w").write(t)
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
