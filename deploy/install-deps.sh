#!/usr/bin/env bash
# Installs every Debian 12 package that coplan's build, tests and main job need.
#   install-deps.sh            build, test and run (default): --build + the test and container tools
#   install-deps.sh --build    only what building the programs needs (no tests, no benchmarks:
#                              the image's build stage)
#   install-deps.sh --runtime  only what the built programs need to run (the image's runtime stage)
#   install-deps.sh --fuzz     clang and its libFuzzer runtime (tests/fuzz/run.sh campaigns)
# Idempotent: apt-get skips what is already installed. Run as root (or via sudo).
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
# python3-munkres: python3-fonttools (matplotlib) depends on python3-scipy | python3-munkres, and apt
# takes the first, whose python3-pythran pulls g++ and Boost's headers into the runtime image.
RUNTIME_PKGS=(
  libfastrtps2.9 libfastcdr1 libddsc0debian libprotobuf32 libnetcdf19 libnetcdf-c++4-1 libzstd1 liblz4-1
  python3 python3-numpy python3-matplotlib python3-netcdf4 python3-munkres iproute2 ca-certificates libssl3 openssl
)
BUILD_PKGS=(
  build-essential cmake pkg-config
  # DDS vendors (both are compiled into every program)
  libfastrtps-dev libfastcdr-dev fastddsgen
  cyclonedds-dev cyclonedds-tools
  # numerics, config schema
  libeigen3-dev libprotobuf-dev protobuf-compiler
  # CLI parsing and JSON (header-only, well-kept)
  libcli11-dev nlohmann-json3-dev
  # NetCDF-CF map output and input, figures (python3-matplotlib driven by tools/figures.py)
  libnetcdf-dev libnetcdf-c++4-dev netcdf-bin python3 python3-numpy python3-matplotlib python3-netcdf4
  # DDS Security: the mission PKI (make-pki.sh) and the material check before a vendor sees it
  openssl libssl-dev
  # the live view (coplan-foxglove: websocketpp over standalone Asio) and MCAP recordings (the
  # vendored MCAP C++ library's chunk compression)
  libwebsocketpp-dev libasio-dev libzstd-dev liblz4-dev
)
TEST_PKGS=(
  libgtest-dev libgmock-dev libbenchmark-dev
  # the C++ format check on the tree (tools/dev/check_tree.sh format; .clang-format)
  clang-format
  # network namespaces for DDS tests and the multi-host rehearsal
  iproute2 util-linux procps
  # the container check (deploy/container/check.sh, CTest label `container`): podman with both
  # OCI runtimes (crun where the host's cgroups allow it, runc where not), its network stack, a
  # Debian root filesystem for the base image, and Compose against podman's Docker API
  podman crun runc conmon netavark aardvark-dns containernetworking-plugins mmdebstrap docker-compose
  # the viewer tests' clients (tests/viewer/client: npm packages pinned in its package-lock.json)
  # and the page's browser
  nodejs chromium
)
case "${1:-}" in
  --runtime) PKGS=("${RUNTIME_PKGS[@]}") ;;
  --build) PKGS=("${BUILD_PKGS[@]}") ;;
  --fuzz) PKGS=(clang-14 libclang-rt-14-dev) ;;
  "") PKGS=("${BUILD_PKGS[@]}" "${TEST_PKGS[@]}") ;;
  *) echo "install-deps.sh: unknown option '$1' (--build, --runtime, --fuzz or nothing)" >&2; exit 2 ;;
esac
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${PKGS[@]}"
if [ -z "${1:-}" ]; then
  # npm: Debian's, unless the machine's Node.js brings its own (NodeSource's nodejs includes npm
  # and conflicts with Debian's npm package).
  command -v npm >/dev/null || $SUDO apt-get install -y -q --no-install-recommends npm
  # The viewer tests' npm packages, exactly as locked (no scripts run: none of them needs one).
  (cd "$(dirname "$0")/../tests/viewer/client" && npm ci --ignore-scripts --no-audit --no-fund --loglevel=error)
fi
