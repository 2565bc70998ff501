#!/usr/bin/env bash
# Installs the Debian packages, builds, runs the sanitizer job (deploy/sanitize.sh) and the whole
# test suite (CTest + GoogleTest).
# DDS tests create their own network namespaces (unshare -n): run as root.
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/install-deps.sh
# The container check's base images (a Debian root made with mmdebstrap, the runtime stage's
# packages: about 2 minutes, mostly downloads) are made beside the build; the CTest `container`
# test waits for them (check.sh takes a lock) and then only adds this build's programs.
mkdir -p build
deploy/container/check.sh --prepare > build/container-prepare.log 2>&1 &
deploy/build.sh
# The sanitizer job first (ASan + UBSan build of the non-DDS libraries, their tests, the fuzz
# corpora), so that the whole suite's CTest summary is the last line printed.
deploy/sanitize.sh
ctest --test-dir build --output-on-failure -j2 --timeout 600
