#!/bin/sh
# Runs a command in a fresh, private network namespace with only loopback up (multicast on), so
# DDS traffic cannot leave it and parallel tests cannot see each other.
# Used as the CROSSCOMPILING_EMULATOR of DDS test binaries.
set -e
if [ "$(id -u)" -ne 0 ] && command -v unshare >/dev/null && unshare -rn true 2>/dev/null; then
  exec unshare -rn sh -c 'ip link set lo up && ip link set lo multicast on && exec "$@"' sh "$@"
fi
exec unshare -n sh -c 'ip link set lo up && ip link set lo multicast on && exec "$@"' sh "$@"
