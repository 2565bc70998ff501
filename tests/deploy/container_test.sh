#!/bin/bash
# Checks of the container deployment that hold without a Docker engine (none runs here):
#  1. deploy/compose.yaml is a valid Compose file (docker-compose config), one service per process;
#  2. every COPY source of the Dockerfile exists and the runtime stage's packages exist in apt;
#  3. every shared library the programs load comes from a runtime package or its dependencies;
#  4. the entrypoint maps roles and COPLAN_* variables onto the programs' options, and refuses
#     a bad role or interface with exit 2.
# Usage: container_test.sh SOURCE_DIR BIN_DIR
set -uo pipefail
SRC=$1 BIN=$2
fails=0
check() { if "$@"; then echo "ok   $*"; else echo "FAIL $*"; fails=$((fails + 1)); fi; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT

# 1. Compose file.
docker-compose -f "$SRC/deploy/compose.yaml" config > "$tmp/compose.out" 2> "$tmp/compose.err"
check test $? -eq 0 || cat "$tmp/compose.err"
services=$(docker-compose -f "$SRC/deploy/compose.yaml" config --services 2>/dev/null | sort | tr '\n' ' ')
check test "$services" = "agent0 agent1 agent2 agent3 fusion mapper planner "
check grep -q "/out" "$tmp/compose.out"

# 2. Dockerfile: COPY sources exist (prebuilt/ is the context check.sh --prebuilt makes, by
#    stage.sh, as the build stage does); the staged image holds a program for every role of the
#    entrypoint; runtime packages are real Debian packages.
while read -r src; do
  [ "$src" = prebuilt/ ] && continue
  check test -e "$SRC/$src"
done < <(awk '$1 == "COPY" && $2 !~ /^--from/ {print $2}' "$SRC/deploy/container/Dockerfile")
check grep -q '^USER coplan' "$SRC/deploy/container/Dockerfile"
check test "$(grep -c '^FROM debian:12' "$SRC/deploy/container/Dockerfile")" -eq 2
check grep -q '^FROM runtime-base AS prebuilt' "$SRC/deploy/container/Dockerfile"
check grep -q 'stage.sh build /opt/coplan' "$SRC/deploy/container/Dockerfile"
"$SRC/deploy/container/stage.sh" "$(dirname "$BIN")" "$tmp/stage" > /dev/null
check test $? -eq 0
roles=$(sed -n 's/^  \([a-z|-]*\)) shift ;;$/\1/p' "$SRC/deploy/container/entrypoint.sh" | tr '|' ' ')
check test -n "$roles"
for r in $roles; do check test -x "$tmp/stage/bin/coplan-$r"; done
check test -x "$tmp/stage/bin/entrypoint.sh"
check test -x "$tmp/stage/bin/healthcheck.sh"
check test -f "$tmp/stage/scenarios/default.json"
"$SRC/deploy/container/stage.sh" "$tmp/nowhere" "$tmp/stage2" > /dev/null 2>&1; check test $? -eq 2
mapfile -t runtime < <(sed -n '/^RUNTIME_PKGS=(/,/^)/p' "$SRC/deploy/install-deps.sh" | sed '1d;$d' | tr ' ' '\n' | grep -v '^$')
check test "${#runtime[@]}" -gt 5
for p in "${runtime[@]}"; do check apt-cache show "$p" > /dev/null 2>&1; done

# 3. Shared libraries of the programs, each owned by a runtime package or one it pulls in.
apt-cache depends --recurse --no-recommends --no-suggests --no-conflicts --no-breaks --no-replaces --no-enhances \
  "${runtime[@]}" 2>/dev/null | grep -v '^ ' | sed 's/:.*//' | sort -u > "$tmp/closure"
progs=(coplan-agent coplan-fusion coplan-mapper coplan-planner coplan-sim coplan-launch coplan-topic coplan-netsim)
for prog in "${progs[@]}"; do ldd "$BIN/$prog" | awk '/=>/ {print $3}'; done | sort -u > "$tmp/libs"
check test "$(wc -l < "$tmp/libs")" -gt 10
while read -r lib; do  # one package query for all libraries (dpkg -S is slow per call)
  for cand in "$lib" "$(readlink -f "$lib")" "${lib#/usr}" "/usr$lib"; do echo "$cand"; done
done < "$tmp/libs" | sort -u > "$tmp/paths"
dpkg -S $(cat "$tmp/paths") 2> /dev/null | sed -E 's/^([^:,]+)(:[a-z0-9]+)?(, [^:]+)?: /\1\t/' > "$tmp/owners"
while read -r lib; do
  pkg=""
  for cand in "$lib" "$(readlink -f "$lib")" "${lib#/usr}" "/usr$lib"; do
    pkg=$(awk -F'\t' -v f="$cand" '$2 == f {print $1; exit}' "$tmp/owners")
    [ -n "$pkg" ] && break
  done
  if [ -z "$pkg" ]; then echo "FAIL $lib belongs to no package"; fails=$((fails + 1)); continue; fi
  grep -qx "$pkg" "$tmp/closure" || { echo "FAIL $lib ($pkg) is not in the runtime stage"; fails=$((fails + 1)); }
done < "$tmp/libs"
echo "ok   shared libraries checked against $(wc -l < "$tmp/closure") runtime packages"

# 4. Entrypoint.
EP="$SRC/deploy/container/entrypoint.sh"
export COPLAN_BIN_DIR=$BIN COPLAN_CONFIG=$SRC/deploy/scenarios/default.json
COPLAN_SET='time.steps=12;planner.law=lawnmower' "$EP" sim --quiet --no-figures --out "$tmp/sim" > /dev/null 2>&1
check test $? -eq 0
check grep -q '"steps": *12' "$tmp/sim/summary.json"
check test "$(tail -n 1 "$tmp/sim/trace.csv" | cut -d, -f1)" = 11
"$EP" lava > /dev/null 2>&1; check test $? -eq 2
COPLAN_INTERFACE=nosuchif0 "$EP" agent --id 0 > "$tmp/if.err" 2>&1; check test $? -eq 2
check grep -q "nosuchif0" "$tmp/if.err"
COPLAN_DDS=lava "$EP" agent --id 0 > /dev/null 2>&1; check test $? -eq 2
COPLAN_SECURITY=/nonexistent "$EP" agent --id 0 > "$tmp/sec.err" 2>&1; check test $? -eq 2
check grep -q -- "--security" "$tmp/sec.err"
"$EP" --help | grep -q COPLAN_PEERS; check test $? -eq 0

# 5. Health and shutdown, on a process alone in a private network namespace (no peers come):
#    the health file says `waiting`, healthcheck.sh is unhealthy then; SIGTERM makes it leave by
#    itself (exit 1, "stopped on request", not killed by the signal) and the file says `ended`.
HC="$SRC/deploy/container/healthcheck.sh"
NETNS="$SRC/tests/dds/netns_run.sh"
echo "mission $$" > "$tmp/h.ok"; "$HC" "$tmp/h.ok" > /dev/null; check test $? -eq 0
echo "waiting $$" > "$tmp/h.wait"; "$HC" "$tmp/h.wait" > /dev/null; check test $? -eq 1
echo "mission 2147483646" > "$tmp/h.dead"; "$HC" "$tmp/h.dead" > /dev/null; check test $? -eq 1
"$HC" "$tmp/h.none" > /dev/null; check test $? -eq 1
COPLAN_HEALTH_FILE=$tmp/fusion.health "$NETNS" "$EP" fusion --formation 0 > "$tmp/fusion.err" 2>&1 &
fusion=$!
for _ in $(seq 200); do grep -q '^waiting' "$tmp/fusion.health" 2>/dev/null && break; sleep 0.05; done  # 10 s at most
check grep -q '^waiting' "$tmp/fusion.health"
"$HC" "$tmp/fusion.health" > /dev/null; check test $? -eq 1
kill -TERM "$fusion"
wait "$fusion"; rc=$?
check test "$rc" -eq 1
check grep -q "stopped on request" "$tmp/fusion.err"
check grep -q '^ended' "$tmp/fusion.health"

echo "$fails failure(s)"
exit $((fails > 0))
