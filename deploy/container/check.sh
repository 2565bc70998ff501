#!/usr/bin/env bash
# The container deployment, end to end, under podman (as root): builds coplan's image from
# deploy/container/Dockerfile, runs the compose mission of deploy/compose.yaml through podman's
# Docker API, and checks it: every container healthy while in its mission, every one exiting 0,
# the outputs in the volume (summary.json's D-hat within 10 % of default.json's 0.004). It
# removes what it created (containers, network, volume, the API service it started); the images
# stay, so the next run builds nothing that did not change.
#
#   check.sh [--prebuilt BUILD_DIR] [--missions N] [--stop-after S] [--hosts] [--out DIR]
#   check.sh --prepare
#     (no option)           the full image: the programs built from source in the image (about
#                           11 minutes on 2 cores from nothing, 8 of them the image; a code change
#                           rebuilds only the build stage)
#     --prebuilt BUILD_DIR  the image's `prebuilt` target: the runtime stage with the programs of
#                           a host build copied in (deploy/container/stage.sh): CI's fast path
#     --prepare             only the base images (the Debian root, the runtime stage), no mission:
#                           CI starts it early, beside the host build
#     --missions N          N compose missions in a row, the images built once (default 1)
#     --stop-after S        then one more mission, stopped by `docker-compose stop` (SIGTERM) S s
#                           after every container is healthy: each exits by itself within the
#                           grace, the mapper's outputs written
#     --hosts               then the mission of deploy/compose.hosts.yaml, one process per host: a
#                           base station and four agent "hosts" (compose projects) started in a
#                           shuffled order, on the loopback of a network namespace of their own
#     --out DIR             copy each mission's outputs to DIR/mission-N
# Exit: 0 every check holds; 1 a check failed (what failed is printed); 2 bad usage; 77 this
# machine cannot run containers (not root, no podman, or no OCI runtime works: the reason is
# printed; CTest reports it as skipped).
#
# The workarounds it applies are detected, not assumed (each is said when applied):
#   - crun refuses hosts whose cgroups are hybrid (v1 + v2) ("cgroups in hybrid mode not
#     supported"): crun is tried first, runc used where crun cannot start a container;
#   - podman's default container limits (nofile 1048576, nproc 4194304) exceed what a host without
#     CAP_SYS_RESOURCE may grant ("setrlimit ... Operation not permitted"): the host's own hard
#     limits are used, and lower ones tried where even those are refused;
#   - cgroupfs and a file events log where PID 1 is not systemd (podman's systemd defaults need it);
#   - no registry is reachable here: without a `debian:12` image, one is made from the host's own
#     apt sources (mmdebstrap, minbase) and imported;
#   - podman does not run health checks by itself without systemd timers: this script runs them
#     (podman healthcheck run) while the mission is under way.
set -euo pipefail
{ # the whole script is read before it runs: editing it during a 20-minute build changes nothing
SRC=$(cd "$(dirname "$0")/../.." && pwd)
WORK=${COPLAN_CONTAINER_WORK:-/var/tmp/coplan-container-check}
PROJECT=coplancheck               # compose project: its containers, network and volume carry it
IMAGE=coplan:latest BASE=debian:12 RUNTIME_BASE=coplan-runtime-base:latest
MISSION_TIMEOUT_S=600             # one compose mission (about 30 s here), stuck ones are stopped
HEALTH_POLL_S=2                   # health checks while a mission runs
STOPPED_MISSION_STEPS=20000       # the --stop-after mission: minutes of steps, stopped long before
EXPECTED_D=0.004 D_TOLERANCE=0.10 # default.json's diffusivity; the 10 % the robot and container checks allow
SERVICES=(mapper fusion planner agent0 agent1 agent2 agent3)

prebuilt="" missions=1 stop_after="" out="" prepare=0 hosts=0
usage() { sed -n '9,27p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }
while [ $# -gt 0 ]; do
  case "$1" in
    --prebuilt) prebuilt=${2:?--prebuilt needs a build directory}; shift 2 ;;
    --missions) missions=${2:?--missions needs a count}; shift 2 ;;
    --stop-after) stop_after=${2:?--stop-after needs seconds}; shift 2 ;;
    --out) out=${2:?--out needs a directory}; shift 2 ;;
    --prepare) prepare=1; shift ;;
    --hosts) hosts=1; shift ;;
    -h|--help) usage ;;
    *) echo "check.sh: unknown option '$1'" >&2; usage ;;
  esac
done
case "$missions" in ''|*[!0-9]*|0) echo "check.sh: --missions $missions: a whole number of at least 1" >&2; exit 2 ;; esac
case "$stop_after" in ''|[0-9]|[0-9][0-9]|[0-9][0-9][0-9]) ;; *) echo "check.sh: --stop-after $stop_after: whole seconds, 0-999" >&2; exit 2 ;; esac
if [ -n "$prebuilt" ]; then
  [ -x "$prebuilt/bin/coplan-agent" ] || { echo "check.sh: --prebuilt $prebuilt: no bin/coplan-agent there (build first)" >&2; exit 2; }
  prebuilt=$(cd "$prebuilt" && pwd)
fi

skip() { echo "check.sh: SKIPPED: $*"; exit 77; }
say() { echo "check.sh: $*"; }
[ "$(id -u)" -eq 0 ] || skip "not root (podman's root mode is what this checks)"
for c in podman docker-compose python3; do
  command -v "$c" > /dev/null || skip "no $c (deploy/install-deps.sh installs it)"
done

mkdir -p "$WORK"
exec 9> "$WORK/lock"
flock 9  # one check at a time: a --prepare started earlier is waited for, then reused
rm -f "$WORK/debian12.tar"  # of a check killed while it made the base image
t0=$(date +%s)
elapsed() { echo $(($(date +%s) - t0)); }

# --- podman's settings for this host, in a file of our own (nothing in /etc is changed) ---------
# podman's settings are this script's own: exported once written (podman refuses a
# CONTAINERS_CONF that is missing); until then podman's defaults, whatever the caller set.
unset CONTAINERS_CONF
conf=$WORK/containers.conf
probe_conf() {  # runtime nofile nproc -> writes containers.conf
  local manager=cgroupfs events=file
  if [ "$(cat /proc/1/comm 2>/dev/null)" = systemd ]; then manager=systemd events=journald; fi
  cat > "$conf" <<EOF
[containers]
default_ulimits = ["nofile=$2:$2", "nproc=$3:$3"]
[engine]
runtime = "$1"
cgroup_manager = "$manager"
events_logger = "$events"
EOF
  export CONTAINERS_CONF=$conf
}

# --- the base image --------------------------------------------------------------------------
if ! podman image exists "$BASE"; then
  command -v mmdebstrap > /dev/null || skip "no $BASE image and no mmdebstrap to make one"
  say "no $BASE image (no registry here): making one from the host's apt sources with mmdebstrap"
  rm -f "$WORK/debian12.tar"
  mmdebstrap --variant=minbase --mode=root --format=tar bookworm "$WORK/debian12.tar" > "$WORK/mmdebstrap.log" 2>&1 ||
    { tail -20 "$WORK/mmdebstrap.log"; echo "check.sh: FAIL mmdebstrap (log: $WORK/mmdebstrap.log)"; exit 1; }
  podman import -q --change 'CMD ["/bin/bash"]' "$WORK/debian12.tar" "$BASE" > /dev/null
  rm -f "$WORK/debian12.tar"
  say "imported $BASE ($(elapsed) s)"
fi

# --- an OCI runtime and limits that work here --------------------------------------------------
nofile=$(ulimit -Hn) nproc_host=$(ulimit -Hu)
[ "$nofile" = unlimited ] && nofile=1048576
[ "$nproc_host" = unlimited ] && nproc_host=4194304
chosen="" last_err=""
for rt in crun runc; do
  command -v "$rt" > /dev/null || continue
  for np in "$nproc_host" 32768 4096; do
    probe_conf "$rt" "$nofile" "$np"
    if err=$(podman run --rm --network none "$BASE" true 2>&1); then chosen="$rt nofile=$nofile nproc=$np"; break 2; fi
    last_err=$err
  done
done
[ -n "$chosen" ] || skip "no OCI runtime starts a container here (last: $last_err)"
say "OCI runtime and limits: $chosen ($conf)"

# --- the images --------------------------------------------------------------------------------
build() {  # target tag context -> podman build, its log kept
  local log="$WORK/build-$1.log"
  say "building $2 (target $1)"
  local s; s=$(date +%s)
  if ! podman build --network host --target "$1" -t "$2" -f "$SRC/deploy/container/Dockerfile" "$3" > "$log" 2>&1; then
    tail -30 "$log"; echo "check.sh: FAIL podman build --target $1 (log: $log)"; exit 1
  fi
  # The image this tag named before is dangling now: removed, so that repeated checks do not fill the disk.
  podman image prune -f --filter label=org.coplan.image > /dev/null 2>&1 || true
  say "built $2 in $(($(date +%s) - s)) s; size $(podman image inspect "$2" --format '{{.Size}}' | awk '{printf "%.0f MB", $1 / 1e6}')"
}
build runtime-base "$RUNTIME_BASE" "$SRC"
if [ "$prepare" -eq 1 ]; then say "prepared ($(elapsed) s)"; exit 0; fi
if [ -n "$prebuilt" ]; then
  ctx="$WORK/context"
  rm -rf "$ctx"
  mkdir -p "$ctx/deploy/container"
  cp "$SRC/deploy/install-deps.sh" "$ctx/deploy/"  # the runtime-base stage's input: its layers are reused
  "$SRC/deploy/container/stage.sh" "$prebuilt" "$ctx/prebuilt"
  build prebuilt "$IMAGE" "$ctx"
  rm -rf "$ctx"
else
  build runtime "$IMAGE" "$SRC"
fi

# --- the compose missions ----------------------------------------------------------------------
# The bridge mission (deploy/compose.yaml) is project $PROJECT; the one-process-per-host mission
# (deploy/compose.hosts.yaml, --hosts) is $HOSTS_PROJECT (the base station) and one project per
# agent, as on separate hosts, all in a private network namespace of their own API service.
HOSTS_PROJECT=coplanhosts
PROJECTS=("$PROJECT" "$HOSTS_PROJECT")
for i in 0 1 2 3; do PROJECTS+=("${HOSTS_PROJECT}a$i"); done
svc_pids=()
sock="$WORK/podman.sock" hosts_sock="$WORK/podman-hosts.sock"
export DOCKER_HOST="unix://$sock"  # docker-compose speaks to podman's Docker API
BRIDGE=(docker-compose --no-ansi -p "$PROJECT" -f "$SRC/deploy/compose.yaml")
compose() { "${BRIDGE[@]}" "$@"; }
leftovers() {  # what of ours is still there, one line each
  local p
  for p in "${PROJECTS[@]}"; do
    podman ps -a --filter "label=com.docker.compose.project=$p" --format 'container {{.Names}}' 2>/dev/null || true
    podman network ls --filter "label=com.docker.compose.project=$p" --format 'network {{.Name}}' 2>/dev/null || true
    podman volume ls --filter "label=com.docker.compose.project=$p" --format 'volume {{.Name}}' 2>/dev/null || true
  done
  for p in "${svc_pids[@]}"; do kill -0 "$p" 2>/dev/null && echo "process $p (podman system service)"; done
  return 0
}
cleanup() {
  local p c
  for p in "${PROJECTS[@]}"; do
    for c in $(podman ps -a --filter "label=com.docker.compose.project=$p" -q 2>/dev/null); do podman rm -f -t 5 "$c" > /dev/null 2>&1 || true; done
    for c in $(podman network ls --filter "label=com.docker.compose.project=$p" -q 2>/dev/null); do podman network rm -f "$c" > /dev/null 2>&1 || true; done
    for c in $(podman volume ls --filter "label=com.docker.compose.project=$p" -q 2>/dev/null); do podman volume rm -f "$c" > /dev/null 2>&1 || true; done
  done
  for p in "${svc_pids[@]}"; do kill "$p" 2>/dev/null || true; wait "$p" 2>/dev/null || true; done
  svc_pids=()
  rm -f "$sock" "$hosts_sock"
}
trap cleanup EXIT
cleanup  # a check killed before its cleanup left these

start_service() {  # socket [netns]: podman's Docker API; in a private network namespace with "netns"
  if [ "${2:-}" = netns ]; then
    # Containers with network_mode: host join the namespace of the service that starts them.
    unshare -n sh -c 'ip link set lo up && ip link set lo multicast on && exec podman system service --time=0 "unix://$0"' "$1" \
      > "$1.log" 2>&1 &
  else
    podman system service --time=0 "unix://$1" > "$1.log" 2>&1 &
  fi
  svc_pids+=($!)
  for _ in $(seq 100); do [ -S "$1" ] && return 0; sleep 0.1; done
  cat "$1.log"; echo "check.sh: FAIL podman system service did not open $1"; exit 1
}
start_service "$sock"

fails=0
fail() { echo "check.sh: FAIL $*"; fails=$((fails + 1)); }

watch_health() {  # file service=container...: health checks until every one was healthy once
  local healthy="$1" pair; shift
  : > "$healthy"
  : > "$healthy.log"
  while :; do
    for pair in "$@"; do  # in parallel: one check is a podman exec, about a second
      grep -qx "${pair%%=*}" "$healthy" && continue
      { podman healthcheck run "${pair#*=}" >> "$healthy.log" 2>&1 && echo "${pair%%=*}" >> "$healthy"; } &
    done
    wait
    [ "$(wc -l < "$healthy")" -ge $# ] && return 0
    sleep "$HEALTH_POLL_S"
  done
}

check_outputs() {  # mission stopped(0|1) volume service=container...: exit codes, health, outputs
  local m=$1 stopped=$2 volume=$3 pair code; shift 3
  for pair in "$@"; do
    code=$(podman inspect "${pair#*=}" --format '{{.State.ExitCode}}' 2>/dev/null || echo missing)
    if [ "$stopped" -eq 0 ]; then
      [ "$code" = 0 ] || fail "$m: ${pair%%=*} exited $code"
    else  # stopped: each left by itself (not SIGKILLed after the grace: 137)
      case "$code" in 0|1) ;; *) fail "$m: ${pair%%=*} exited $code after SIGTERM (137: it ignored SIGTERM until the grace ran out)" ;; esac
      # Health is checked in the stopped mission (minutes long): default.json's loop lasts about
      # 10 s here, too short for a few rounds of podman exec beside seven busy processes.
      grep -qx "${pair%%=*}" "$WORK/healthy" || fail "$m: ${pair%%=*} was never healthy (in its mission loop)"
    fi
  done
  local vol; vol=$(podman volume inspect "$volume" --format '{{.Mountpoint}}' 2>/dev/null || true)
  [ -n "$vol" ] && [ -f "$vol/summary.json" ] || { fail "$m: no summary.json in the volume"; return; }
  for f in trace.csv map.nc; do [ -s "$vol/$f" ] || fail "$m: no $f in the volume"; done
  if [ "$stopped" -eq 0 ]; then
    ls "$vol"/*.png > /dev/null 2>&1 || fail "$m: no figures in the volume"
  fi
  python3 - "$vol/summary.json" "$EXPECTED_D" "$D_TOLERANCE" "$stopped" "$m" <<'EOF' || fails=$((fails + 1))
import json, sys
s = json.load(open(sys.argv[1])); d0, tol, stopped, m = float(sys.argv[2]), float(sys.argv[3]), sys.argv[4] == "1", sys.argv[5]
d = s["theta"]["lap"]["estimate"]
r = s["rmse"]
print(f"check.sh: {m}: D-hat {d:.6g} ({100 * (d - d0) / d0:+.1f} %), {s['steps']} steps, final relative RMSE {r['final_rel']:.3f}")
if stopped:
    if "interrupted_at_step" not in s:
        print(f"check.sh: FAIL {m}: summary.json does not say where the mission was stopped"); sys.exit(1)
    print(f"check.sh: {m}: stopped at step {s['interrupted_at_step']:.0f}")
elif not abs(d - d0) <= tol * d0:
    print(f"check.sh: FAIL {m}: D-hat {d} not within {100 * tol:.0f} % of {d0}"); sys.exit(1)
EOF
  if [ -n "$out" ]; then mkdir -p "$out/$m"; cp -r "$vol"/. "$out/$m/"; fi
}

bridge_pairs() { local s; for s in "${SERVICES[@]}"; do echo "$s=${PROJECT}_${s}_1"; done; }

mission() {  # name [stop_after]: deploy/compose.yaml, to its end or stopped
  local m=$1 stop=${2:-}
  say "$m: compose up"
  local ms; ms=$(date +%s)
  mapfile -t pairs < <(bridge_pairs)
  if [ -z "$stop" ]; then
    if ! timeout "$MISSION_TIMEOUT_S" "${BRIDGE[@]}" up --no-build > "$WORK/$m.log" 2>&1; then
      fail "$m: compose up failed or ran over ${MISSION_TIMEOUT_S} s (log: $WORK/$m.log)"
      tail -20 "$WORK/$m.log"
    fi
  else
    watch_health "$WORK/healthy" "${pairs[@]}" & local hw=$!
    # A mission long enough to be stopped in its loop (default.json's 575 steps take about 15 s here).
    COPLAN_EXTRA_SET=";time.steps=$STOPPED_MISSION_STEPS" compose up --no-build -d > "$WORK/$m.log" 2>&1 ||
      fail "$m: compose up -d failed (log: $WORK/$m.log)"
    local waited=0
    while kill -0 "$hw" 2>/dev/null && [ "$waited" -lt "$MISSION_TIMEOUT_S" ]; do sleep 1; waited=$((waited + 1)); done
    kill "$hw" 2>/dev/null || true; wait "$hw" 2>/dev/null || true
    say "$m: $(wc -l < "$WORK/healthy") of ${#pairs[@]} containers healthy after $waited s (unhealthy before: $(grep -c unhealthy "$WORK/healthy.log") checks)"
    sleep "$stop"
    say "$m: docker-compose stop (SIGTERM), $stop s later"
    compose stop -t 20 >> "$WORK/$m.log" 2>&1 || fail "$m: compose stop failed"
  fi
  compose logs --no-color > "$WORK/$m.services.log" 2>&1 || true
  say "$m: ended in $(($(date +%s) - ms)) s"
  check_outputs "$m" "$([ -n "$stop" ] && echo 1 || echo 0)" "${PROJECT}_coplan-out" "${pairs[@]}"
  compose down -v -t 5 > /dev/null 2>&1 || fail "$m: compose down failed"
}

hosts_mission() {  # deploy/compose.hosts.yaml: a base station and four agents, as five hosts
  local m=mission-hosts ms p i c pairs=()
  ms=$(date +%s)
  start_service "$hosts_sock" netns
  # Every "host" is on the namespace's loopback: its address, and its peers' (all the same here).
  local -a env=(env "DOCKER_HOST=unix://$hosts_sock" COPLAN_INTERFACE=127.0.0.1 COPLAN_PEERS=127.0.0.1)
  local -a hc=(docker-compose --no-ansi -f "$SRC/deploy/compose.hosts.yaml")
  # Hosts boot in any order: the agents in a shuffled order, seconds apart, the base station last.
  local order=""
  for i in $(shuf -e 0 1 2 3); do
    order+="$i "
    "${env[@]}" COPLAN_AGENT_ID="$i" "${hc[@]}" -p "${HOSTS_PROJECT}a$i" --profile agent up --no-build -d >> "$WORK/$m.log" 2>&1 ||
      fail "$m: agent $i: compose up failed (log: $WORK/$m.log)"
    pairs+=("agent$i=${HOSTS_PROJECT}a${i}_agent_1")
    sleep 1
  done
  "${env[@]}" "${hc[@]}" -p "$HOSTS_PROJECT" --profile base up --no-build -d >> "$WORK/$m.log" 2>&1 ||
    fail "$m: base station: compose up failed (log: $WORK/$m.log)"
  for c in mapper fusion planner; do pairs+=("$c=${HOSTS_PROJECT}_${c}_1"); done
  say "$m: five hosts up (the agents in the order ${order% }, then the base station)"
  for p in "${pairs[@]}"; do
    timeout "$MISSION_TIMEOUT_S" podman wait "${p#*=}" > /dev/null 2>&1 || fail "$m: ${p%%=*} did not end within ${MISSION_TIMEOUT_S} s"
  done
  for p in "${pairs[@]}"; do podman logs "${p#*=}" >> "$WORK/$m.services.log" 2>&1 || true; done
  say "$m: ended in $(($(date +%s) - ms)) s"
  check_outputs "$m" 0 "${HOSTS_PROJECT}_coplan-out" "${pairs[@]}"
}

for i in $(seq "$missions"); do mission "mission-$i"; done
[ -n "$stop_after" ] && mission mission-stopped "$stop_after"
[ "$hosts" -eq 1 ] && hosts_mission

cleanup
trap - EXIT
left=$(leftovers)
[ -z "$left" ] || fail "left behind: $left"
say "$missions mission(s)$([ -n "$stop_after" ] && echo ", a stopped one")$([ "$hosts" -eq 1 ] && echo ", one of five hosts"): $fails failure(s), $(elapsed) s in all"
exit $((fails > 0))
}
