#!/usr/bin/env bash
# Installs every Debian/Ubuntu package apple needs to build, test and benchmark.
# Idempotent and non-interactive; uses sudo when not run as root.
#   scripts/setup.sh            core dependencies
#   scripts/setup.sh --with-pcl also PCL, the optional baseline of `apple bench detect` and `localize`
#   scripts/setup.sh --with-ompl also OMPL, the optional baseline of `apple bench plan`
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config git python3
  libeigen3-dev libyaml-cpp-dev libspdlog-dev libfmt-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  liburdfdom-dev liborocos-kdl-dev
  libmujoco-dev libosmesa6-dev libegl-dev libpng-dev zlib1g-dev
  libcairo2-dev fonts-dejavu-core
  coinor-libipopt-dev
  libqhull-dev  # libmujoco-dev's CMake config names its headers; without PCL nothing else brings it
)
for arg in "$@"; do
  case "$arg" in
    --with-pcl) packages+=(libpcl-dev) ;;
    --with-ompl) packages+=(libompl-dev libboost-serialization-dev libboost-filesystem-dev libboost-system-dev) ;;  # omplConfig.cmake links these three
    *) echo "setup.sh: unknown option '$arg' (known: --with-pcl, --with-ompl)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup.sh: all ${#packages[@]} packages present"
  exit 0
fi

sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
echo "setup.sh: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
