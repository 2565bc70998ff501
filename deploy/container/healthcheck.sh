#!/bin/sh
# Container health check: healthy (exit 0) while the coplan process is in its mission loop, as
# its --health-file says (entrypoint.sh passes COPLAN_HEALTH_FILE): the phase is `mission` and
# the process that wrote it is alive. Starting, waiting for peers, ended, or a missing file: 1,
# with the phase on stdout (Docker and podman keep it in the health log).
#   healthcheck.sh [FILE]     (default: $COPLAN_HEALTH_FILE)
file=${1:-${COPLAN_HEALTH_FILE:-}}
[ -n "$file" ] || { echo "no health file (COPLAN_HEALTH_FILE unset)"; exit 1; }
[ -r "$file" ] || { echo "$file: not written yet (the process has not read its scenario)"; exit 1; }
read -r phase pid < "$file" || { echo "$file: empty"; exit 1; }
if [ "$phase" != mission ]; then echo "$phase"; exit 1; fi
kill -0 "$pid" 2>/dev/null || { echo "mission, but process $pid is gone"; exit 1; }
echo "mission (pid $pid)"
