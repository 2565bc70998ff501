#!/usr/bin/env bash
# Installs every Debian 12 package that coplan's build, tests and main job need.
#   install-deps.sh            build, test and run (default)
#   install-deps.sh --runtime  only what the built programs need to run (container runtime stage)
#   install-deps.sh --fuzz     clang and its libFuzzer runtime (tests/fuzz/run.sh campaigns)
# Idempotent: apt-get skips what is already installed. Run as root (or via sudo).
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
RUNTIME_PKGS=(
  libfastrtps2.9 libfastcdr1 libddsc0debian libprotobuf32 libnetcdf19 libnetcdf-c++4-1
  python3 python3-numpy python3-matplotlib iproute2 ca-certificates libssl3 openssl
)
case "${1:-}" in
  --runtime) PKGS=("${RUNTIME_PKGS[@]}") ;;
  --fuzz) PKGS=(clang-14 libclang-rt-14-dev) ;;
  "") PKGS=() ;;
  *) echo "install-deps.sh: unknown option '$1' (--runtime, --fuzz or nothing)" >&2; exit 2 ;;
esac
[ "${#PKGS[@]}" -gt 0 ] || PKGS=(
  build-essential cmake pkg-config
  # DDS vendors (both are compiled into every program)
  libfastrtps-dev libfastcdr-dev fastddsgen
  cyclonedds-dev cyclonedds-tools
  # numerics, config schema, tests, benchmarks
  libeigen3-dev libprotobuf-dev protobuf-compiler
  libgtest-dev libgmock-dev libbenchmark-dev
  # CLI parsing and JSON (header-only, well-kept)
  libcli11-dev nlohmann-json3-dev
  # NetCDF-CF map output and input, figures (python3-matplotlib driven by tools/figures.py)
  libnetcdf-dev libnetcdf-c++4-dev netcdf-bin python3 python3-numpy python3-matplotlib python3-netcdf4
  # DDS Security: the mission PKI (make-pki.sh) and the material check before a vendor sees it
  openssl libssl-dev
  # network namespaces for DDS tests and the multi-host rehearsal; compose file check
  iproute2 util-linux procps docker-compose
)
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${PKGS[@]}"
