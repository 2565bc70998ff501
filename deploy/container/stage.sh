#!/bin/sh
# stage.sh BUILD_DIR PREFIX: installs what the image carries into PREFIX: the programs the
# entrypoint runs (and coplan-figures, which the mapper and coplan-sim call), the entrypoint and
# health check, the scenarios. Used by the Dockerfile's build stage and by check.sh --prebuilt
# (the host's own build copied into the image), so that both images hold the same files.
set -eu
[ $# -eq 2 ] || { echo "usage: stage.sh BUILD_DIR PREFIX" >&2; exit 2; }
build=$1 prefix=$2
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
install -d "$prefix/bin" "$prefix/scenarios"
for p in agent fusion mapper planner sim launch topic netsim robot-sim figures; do
  [ -x "$build/bin/coplan-$p" ] || { echo "stage.sh: $build/bin/coplan-$p: missing (build the programs first)" >&2; exit 2; }
  install -m 0755 "$build/bin/coplan-$p" "$prefix/bin/"
done
install -m 0755 "$here/entrypoint.sh" "$here/healthcheck.sh" "$prefix/bin/"
install -m 0644 "$src"/deploy/scenarios/*.json "$prefix/scenarios/"
