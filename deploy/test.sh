#!/usr/bin/env bash
# Installs the Debian packages, builds, and runs the whole test suite (CTest + GoogleTest).
# DDS tests create their own network namespaces (unshare -n): run as root.
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/install-deps.sh
deploy/build.sh
ctest --test-dir build --output-on-failure -j2 --timeout 600
