#!/usr/bin/env bash
# The tree's own rules, each a check that exits 1 naming what breaks it (CTest label `build`):
#   tools/dev/check_tree.sh layers     no file of common/ includes a role's core header
#   tools/dev/check_tree.sh sizes      no file of common/, mission/ or launch/ over 500 lines, no
#                                      function there over 60 (tools/dev/function_lengths.py)
#   tools/dev/check_tree.sh readme     README.md at most 200 lines
#   tools/dev/check_tree.sh keys       docs/KEYS.md is what scenario.proto gives
#   tools/dev/check_tree.sh comments   no comment or string of the code cites an issue by number
#   tools/dev/check_tree.sh format     the C++ files changed since BASE (default: every tracked
#                                      one) are as clang-format leaves them
set -euo pipefail
cd "$(dirname "$0")/../.."
fail() { echo "check_tree $1: $2" >&2; exit 1; }
# The checks that list the tree's files through git skip (77) outside a git checkout (a tarball).
needs_git() { git rev-parse --is-inside-work-tree > /dev/null 2>&1 || { echo "check_tree $1: not a git checkout: skipped"; exit 77; }; }
case "${1:-}" in
  layers)
    hits=$(grep -rnE '#include "coplan/(cooperative_kf|consensus_fusion|rls|ensemble|mapper_stage|observer|planner|sensor|source_model)\.hpp"' common || true)
    [ -z "$hits" ] || fail layers "common/ includes a role's core (the composition layer is mission/):
$hits" ;;
  sizes)
    long=$(find common mission launch -name '*.cpp' -o -name '*.hpp' -o -name '*.h' | sort | while read -r f; do
      n=$(wc -l < "$f"); [ "$n" -le 500 ] || echo "$f: $n lines"; done)
    [ -z "$long" ] || fail sizes "files over 500 lines:
$long"
    python3 tools/dev/function_lengths.py --over 60 common mission launch > /tmp/check_tree_fn.$$ || {
      cat /tmp/check_tree_fn.$$ >&2; rm -f /tmp/check_tree_fn.$$; fail sizes "functions over 60 lines (above)"; }
    rm -f /tmp/check_tree_fn.$$ ;;
  readme)
    n=$(wc -l < README.md); [ "$n" -le 200 ] || fail readme "README.md has $n lines (at most 200: the manual is docs/)" ;;
  keys)
    python3 tools/dev/keys_reference.py --check || fail keys "docs/KEYS.md is stale: run tools/dev/keys_reference.py" ;;
  comments)
    needs_git comments
    hits=$(git grep -nIiE '\bissues? #?[0-9]+\b' -- '*.cpp' '*.hpp' '*.h' '*.c' '*.py' '*.sh' '*.cmake' 'CMakeLists.txt' \
           '*.proto' '*.idl' || true)
    [ -z "$hits" ] || fail comments "a comment cites an issue number (say the reason instead):
$hits" ;;
  format)
    needs_git format
    command -v clang-format > /dev/null || fail format "clang-format is not installed (deploy/install-deps.sh)"
    # third_party/ is vendored unmodified: upstream's format, not ours.
    if [ -n "${2:-}" ]; then files=$(git diff --name-only --diff-filter=d "$2" -- '*.cpp' '*.hpp' '*.h' '*.c' ':!third_party')
    else files=$(git ls-files '*.cpp' '*.hpp' '*.h' '*.c' ':!third_party'); fi
    bad=""
    for f in $files; do clang-format --dry-run --Werror "$f" > /dev/null 2>&1 || bad+="$f"$'\n'; done
    [ -z "$bad" ] || fail format "not formatted (clang-format -i FILE):
$bad" ;;
  *) echo "usage: $0 layers|sizes|readme|keys|comments|format [BASE]" >&2; exit 2 ;;
esac
echo "check_tree $1: ok"
