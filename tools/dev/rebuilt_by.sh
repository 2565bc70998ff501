#!/usr/bin/env bash
# The programs an edit of FILE rebuilds: touches FILE in a built tree, builds, and lists every
# executable that was linked again. (A `make -n` does not show them: CMake's makefiles recurse per
# directory, so a dry run sees only the first library out of date, not what links it.)
#   tools/dev/rebuilt_by.sh FILE [BUILD_DIR]     (default build/, configured and built)
set -euo pipefail
[ $# -ge 1 ] || { echo "usage: $0 FILE [BUILD_DIR]" >&2; exit 2; }
file=$1 build=${2:-build}
[ -f "$file" ] || { echo "$0: $file: no such file" >&2; exit 2; }
[ -f "$build/Makefile" ] || { echo "$0: $build: not a configured build" >&2; exit 2; }
cmake --build "$build" -j"$(nproc)" > /dev/null  # up to date first: only FILE's edit counts
touch "$file"
cmake --build "$build" -j"$(nproc)" 2>&1 | grep -o 'Linking CXX executable [^ "]*' | sed 's|.*/||' | sort -u
