#!/usr/bin/env bash
# Installs what is missing, then configures and builds one CMake preset (default: release).
#   scripts/build.sh [release|asan]
set -euo pipefail
cd "$(dirname "$0")/.."
preset="${1:-release}"
scripts/setup.sh --with-pcl
cmake --preset "$preset" -DAPPLE_WITH_PCL=ON >/dev/null
cmake --build --preset "$preset" -- -j"$(nproc)"
