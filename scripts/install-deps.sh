#!/usr/bin/env bash
# Installs the Debian 12 packages silhouette needs (idempotent: apt-get skips what is
# already there). Usage: scripts/install-deps.sh [--test]  (--test adds test tools).
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler
  libeigen3-dev libopencv-dev libsqlite3-dev liblzf-dev libfftw3-dev libgif-dev
  libcli11-dev libspdlog-dev libembree-dev libtinyobjloader-dev prometheus-cpp-dev libpq-dev
  libjemalloc-dev nlohmann-json3-dev
)
if [[ "${1:-}" == "--test" ]]; then
  # postgresql: the server postgres_store_test starts (initdb, postgres) for each test.
  # python3: tests/e2e/heldout_range_smoke_test.py (bench/heldout_range.py); the rest of
  # the python3 packages: the Python client's tests (client/python: a venv, pip, pytest).
  packages+=(libgtest-dev libgmock-dev libbenchmark-dev sqlite3 openssl clang libclang-rt-14-dev postgresql
    python3 python3-venv python3-pip python3-grpcio python3-protobuf python3-numpy python3-pytest
    python3-tqdm
    # silhouette_node and bag reading (client/ros), and their test against a real roscore:
    # roscpp, message_filters, rosbag_storage, the messages' headers and, for gencpp, the
    # definitions of the ones ours embed; roscore (ros-core) and rosbag record.
    libroscpp-dev libmessage-filters-dev librosbag-storage-dev libstd-msgs-dev
    libgeometry-msgs-dev libsensor-msgs-dev libvisualization-msgs-dev python3-gencpp
    ros-std-msgs ros-geometry-msgs ros-core python3-rosbag)
fi
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if (( ${#missing[@]} )); then
  echo "installing: ${missing[*]}"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "all ${#packages[@]} packages present"
fi
