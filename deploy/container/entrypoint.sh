#!/bin/sh
# Container entrypoint: `entrypoint.sh ROLE [ARGS...]` runs coplan-ROLE (agent, fusion, mapper,
# planner, robot-sim, sim, launch, topic, netsim) with ARGS, adding what the environment sets:
#   COPLAN_CONFIG      scenario file                      -> --config (if ARGS have none)
#   COPLAN_DDS         fast | cyclone                     -> --dds
#   COPLAN_DOMAIN      DDS domain id                      -> --domain
#   COPLAN_INTERFACE   IPv4 address, or an interface name (e.g. eth0) resolved here -> --interface
#   COPLAN_PEERS       space/comma separated IPv4 addresses or host names          -> --peer ...
#   COPLAN_SET         ';'-separated key=value overrides  -> --set ...
#   COPLAN_SECURITY    DDS Security material (make-pki.sh) -> --security (agent ... topic, launch)
#   COPLAN_HEALTH_FILE the process's phase, for healthcheck.sh -> --health-file (agent ... planner)
# Inside a container the interface is the container's own address on its network (loopback is
# the default of the programs and would reach nobody).
set -eu
role=${1:-}
case "$role" in
  agent|fusion|mapper|planner|robot-sim|sim|launch|topic|netsim) shift ;;
  ""|-h|--help)
    sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'
    exit 0 ;;
  *) echo "entrypoint: unknown role '$role' (agent, fusion, mapper, planner, robot-sim, sim, launch, topic, netsim)" >&2; exit 2 ;;
esac
prog=${COPLAN_BIN_DIR:-/opt/coplan/bin}/coplan-$role

resolve() {  # a host name or an address -> an IPv4 address
  case "$1" in
    # One try at most a second: a name not registered yet can stall the resolver for its whole
    # timeout (seconds on a network with no upstream DNS), several times over.
    *[!0-9.]*) timeout 1 getent ahostsv4 "$1" | awk 'NR==1{print $1}' ;;
    *) echo "$1" ;;
  esac
}


case "$role" in
  agent|fusion|mapper|planner|robot-sim|sim|launch)
    case " $* " in *" --config "*) ;; *) set -- "$@" --config "$COPLAN_CONFIG" ;; esac ;;
esac
case "$role" in
  agent|fusion|mapper|planner|robot-sim|topic|launch)
    [ -n "${COPLAN_SECURITY:-}" ] && set -- "$@" --security "$COPLAN_SECURITY" ;;
esac
case "$role" in
  agent|fusion|mapper|planner|robot-sim)
    [ -n "${COPLAN_HEALTH_FILE:-}" ] && set -- "$@" --health-file "$COPLAN_HEALTH_FILE" ;;
esac
case "$role" in
  agent|fusion|mapper|planner|robot-sim|topic)
    [ -n "${COPLAN_DDS:-}" ] && set -- "$@" --dds "$COPLAN_DDS"
    [ -n "${COPLAN_DOMAIN:-}" ] && set -- "$@" --domain "$COPLAN_DOMAIN"
    if [ -n "${COPLAN_INTERFACE:-}" ]; then
      addr=$COPLAN_INTERFACE
      case "$addr" in
        *[!0-9.]*) addr=$(ip -4 -o addr show dev "$COPLAN_INTERFACE" 2>/dev/null | awk '{split($4, a, "/"); print a[1]; exit}') ;;
      esac
      [ -n "$addr" ] || { echo "entrypoint: COPLAN_INTERFACE=$COPLAN_INTERFACE: no IPv4 address" >&2; exit 2; }
      set -- "$@" --interface "$addr"
    fi
    for p in $(echo "${COPLAN_PEERS:-}" | tr ',' ' '); do
      a=""
      i=0
      while [ $i -lt 30 ]; do  # a peer's container may not be up yet, nor its name in the network's DNS (30 s)
        i=$((i + 1))
        a=$(resolve "$p")
        [ -n "$a" ] && break
        sleep 1
      done
      [ -n "$a" ] || { echo "entrypoint: COPLAN_PEERS: cannot resolve '$p'" >&2; exit 2; }
      set -- "$@" --peer "$a"
    done
    ;;
esac
if [ -n "${COPLAN_SET:-}" ]; then
  old_ifs=$IFS; IFS=';'
  for kv in $COPLAN_SET; do [ -n "$kv" ] && set -- "$@" --set "$kv"; done
  IFS=$old_ifs
fi
exec "$prog" "$@"
