#!/bin/bash
# Multi-host rehearsal on one machine: every coplan process of a scenario in a network namespace
# of its own, each joined by a veth pair to a switch in a further namespace, on a private subnet
# (10.213.0.0/24) that exists only inside those namespaces. Nothing is attached to the calling
# namespace, so no packet can leave the namespaces made here. Everything is torn down on exit,
# also on failure or a signal.
#
#   multihost.sh --config FILE --out DIR [--dds fast|cyclone|mixed] [--mode lockstep|realtime]
#                [--impair-agents DELAY_MS/LOSS] [--seed N] [--no-figures] [--set key=value]...
#
# Without --impair-agents the switch is a kernel bridge. With it, the switch is coplan-netsim
# (a user-space learning switch) applying DELAY_MS and LOSS to both directions of every agent's
# link: this kernel has no sch_netem, so `tc netem` is not available (see docs/NOTES.md).
# Writes DIR/hosts.txt, DIR/multihost.json (namespaces, isolation check, switch counts) beside the
# run's own outputs. Needs root (ip netns, veth, raw sockets). Exit code: coplan-launch's, or 2
# on bad arguments, 1 when the namespaces cannot be set up or the isolation check fails.
set -euo pipefail

BIN=${COPLAN_BIN:-$(cd "$(dirname "$0")/../../build/bin" && pwd)}
CONFIG="" OUT="" DDS=fast MODE="" IMPAIR="" SEED=1
LAUNCH_EXTRA=()
usage() { sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
while [ $# -gt 0 ]; do
  case "$1" in
    --config) CONFIG=$2; shift 2 ;;
    --out) OUT=$2; shift 2 ;;
    --dds) DDS=$2; shift 2 ;;
    --mode) MODE=$2; shift 2 ;;
    --impair-agents) IMPAIR=$2; shift 2 ;;
    --seed) SEED=$2; shift 2 ;;
    --no-figures) LAUNCH_EXTRA+=(--no-figures); shift ;;
    --set) LAUNCH_EXTRA+=(--set "$2"); shift 2 ;;
    -h|--help) usage ;;
    *) echo "multihost.sh: unknown argument '$1'" >&2; usage ;;
  esac
done
[ -n "$CONFIG" ] && [ -n "$OUT" ] || { echo "multihost.sh: --config and --out are required" >&2; exit 2; }
[ -f "$CONFIG" ] || { echo "multihost.sh: --config $CONFIG: no such file" >&2; exit 2; }
case "$DDS" in fast|cyclone|mixed) ;; *) echo "multihost.sh: --dds $DDS: expected fast, cyclone or mixed" >&2; exit 2 ;; esac
if [ -n "$IMPAIR" ] && ! [[ "$IMPAIR" =~ ^[0-9.]+/[0-9.]+$ ]]; then
  echo "multihost.sh: --impair-agents $IMPAIR: expected DELAY_MS/LOSS, e.g. 10/0.05" >&2; exit 2
fi
[ "$(id -u)" -eq 0 ] || { echo "multihost.sh: needs root (network namespaces, veth pairs)" >&2; exit 1; }
[ -n "$MODE" ] && LAUNCH_EXTRA+=(--mode "$MODE")

mapfile -t PROCS < <("$BIN/coplan-launch" --config "$CONFIG" --print-processes "${LAUNCH_EXTRA[@]}")
[ "${#PROCS[@]}" -gt 0 ] || exit 2
[ "${#PROCS[@]}" -le 200 ] || { echo "multihost.sh: ${#PROCS[@]} processes do not fit the /24 test subnet" >&2; exit 2; }
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)

TAG="cplmh$$"
SW="$TAG-sw"
NSS=()
NETSIM_PID="" LAUNCH_PID=""
cleanup() {
  local rc=$?
  set +e
  if [ -n "$LAUNCH_PID" ]; then kill -TERM "$LAUNCH_PID" 2>/dev/null; wait "$LAUNCH_PID" 2>/dev/null; fi
  if [ -n "$NETSIM_PID" ]; then kill -TERM "$NETSIM_PID" 2>/dev/null; wait "$NETSIM_PID" 2>/dev/null; fi
  for ns in "${NSS[@]}"; do ip netns pids "$ns" 2>/dev/null | xargs -r kill -KILL 2>/dev/null; ip netns del "$ns" 2>/dev/null; done
  if ip netns list | grep -q "^$TAG-"; then echo "multihost.sh: namespaces left behind: $(ip netns list | grep "^$TAG-")" >&2; rc=1; fi
  exit $rc
}
trap cleanup EXIT
trap 'exit 130' INT TERM

ip netns add "$SW"; NSS+=("$SW")
ip -n "$SW" link set lo up
HOSTS="$OUT/hosts.txt"
echo "# ROLE INDEX NETNS ADDRESS (written by multihost.sh)" > "$HOSTS"
PORTS=() AGENT_PORTS=()
i=0
for p in "${PROCS[@]}"; do
  read -r role index _ <<< "$p"
  ns="$TAG-$role$index"
  addr="10.213.0.$((10 + i))"
  ip netns add "$ns"; NSS+=("$ns")
  ip netns exec "$ns" sysctl -qw net.ipv6.conf.all.disable_ipv6=1
  ip -n "$SW" link add "p$i" type veth peer name eth0 netns "$ns"
  ip -n "$ns" addr add "$addr/24" dev eth0
  ip -n "$ns" link set lo up
  ip -n "$ns" link set eth0 up
  ip -n "$ns" route add 224.0.0.0/4 dev eth0  # multicast discovery stays on the test link
  ip -n "$SW" link set "p$i" up
  PORTS+=("p$i")
  [ "$role" = agent ] && AGENT_PORTS+=("p$i")
  echo "$role $index $ns $addr" >> "$HOSTS"
  i=$((i + 1))
done
ip netns exec "$SW" sysctl -qw net.ipv6.conf.all.disable_ipv6=1

if [ -z "$IMPAIR" ]; then
  ip -n "$SW" link add br0 type bridge mcast_snooping 0
  for p in "${PORTS[@]}"; do ip -n "$SW" link set "$p" master br0; done
  ip -n "$SW" link set br0 up
  SWITCH="bridge"
else
  args=()
  for p in "${PORTS[@]}"; do args+=(--port "$p"); done
  for p in "${AGENT_PORTS[@]}"; do args+=(--impair "$p=$IMPAIR"); done
  rm -f "$OUT/netsim.ready"
  ip netns exec "$SW" "$BIN/coplan-netsim" "${args[@]}" --seed "$SEED" --stats "$OUT/netsim_stats.json" \
    --ready-file "$OUT/netsim.ready" &
  NETSIM_PID=$!
  for _ in $(seq 100); do [ -f "$OUT/netsim.ready" ] && break; kill -0 "$NETSIM_PID" 2>/dev/null || break; sleep 0.05; done
  [ -f "$OUT/netsim.ready" ] || { echo "multihost.sh: coplan-netsim did not start" >&2; exit 1; }
  SWITCH="coplan-netsim $IMPAIR on ${#AGENT_PORTS[@]} agent links"
fi

# Isolation check: hosts have only lo and eth0, the switch only lo, its ports and br0; the calling
# namespace has no link to any of them (every veth was created inside the switch namespace).
ISOLATED=true
for ns in "${NSS[@]}"; do
  for l in $(ip -n "$ns" -o link show | awk -F': ' '{print $2}' | cut -d@ -f1); do
    case "$ns:$l" in
      *:lo|"$SW":br0|"$SW":p[0-9]*) ;;
      "$SW":*) ISOLATED=false ;;
      *:eth0) ;;
      *) ISOLATED=false ;;
    esac
  done
done
if ip -o link show | grep -q "$TAG"; then ISOLATED=false; fi
$ISOLATED || { echo "multihost.sh: isolation check failed (an unexpected link in a test namespace)" >&2; exit 1; }

echo "multihost.sh: ${#PROCS[@]} hosts on 10.213.0.0/24 via $SWITCH; dds $DDS" >&2
# In the background, so that a signal to this script is handled at once (bash runs traps only
# between foreground commands).
"$BIN/coplan-launch" --config "$CONFIG" --out "$OUT" --dds "$DDS" --netns "$HOSTS" "${LAUNCH_EXTRA[@]}" &
LAUNCH_PID=$!
set +e
wait "$LAUNCH_PID"
RC=$?
set -e
LAUNCH_PID=""
if [ -n "$NETSIM_PID" ]; then kill -TERM "$NETSIM_PID"; wait "$NETSIM_PID" || true; NETSIM_PID=""; fi
{
  echo "{\"hosts\": ${#PROCS[@]}, \"subnet\": \"10.213.0.0/24\", \"switch\": \"$SWITCH\", \"dds\": \"$DDS\","
  echo " \"isolated\": $ISOLATED, \"launch_exit\": $RC,"
  if [ -f "$OUT/netsim_stats.json" ]; then echo " \"netsim\": $(cat "$OUT/netsim_stats.json"),"; fi
  echo " \"agent_ports\": \"${AGENT_PORTS[*]}\"}"
} > "$OUT/multihost.json"
exit $RC
