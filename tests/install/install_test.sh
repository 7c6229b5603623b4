#!/usr/bin/env bash
# install_consumer_test (tests/install/CMakeLists.txt): an installed apple works away from its
# source tree. Installs BUILD_DIR into BUILD_DIR/install_test/prefix, builds and runs the
# find_package(apple) consumer against that prefix, and runs the installed `apple run` from a
# temporary folder.
# Usage: install_test.sh CMAKE BUILD_DIR CONSUMER_SOURCE_DIR CXX [CXX_LAUNCHER]
set -euo pipefail

cmake=$1
build=$2
consumer=$3
cxx=$4
launcher=${5:-}
work="$build/install_test"
prefix="$work/prefix"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

echo "== 1. install into $prefix"
rm -rf "$work"
"$cmake" --install "$build" --prefix "$prefix"
data="$prefix/share/apple"
for f in bin/apple share/apple/models/apple/catalog.yaml share/apple/models/apple/apple_iiwa14.urdf \
         share/apple/scenarios/default.yaml include/apple/core/data_root.hpp; do
  [[ -e "$prefix/$f" ]] || { echo "not installed: $prefix/$f"; exit 1; }
done

echo "== 2. build the consumer against the prefix"
"$cmake" -S "$consumer" -B "$work/consumer" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_CXX_COMPILER="$cxx" ${launcher:+-DCMAKE_CXX_COMPILER_LAUNCHER="$launcher"}
grep -q "^apple_DIR:PATH=$prefix/" "$work/consumer/CMakeCache.txt" || { echo "apple was not found in $prefix"; exit 1; }
"$cmake" --build "$work/consumer"

echo "== 3. run the consumer"
"$work/consumer/apple_consumer" "$data/models/apple/apple_iiwa14.urdf" "$data"

echo "== 4. run the installed apple from $tmp"
# data_root() prefers <prefix>/share/apple (beside the running program) over the source tree it was
# built from: with APPLE_DATA_DIR unset, summary.json must name the prefix's data.
cd "$tmp"
status=0
env -u APPLE_DATA_DIR "$prefix/bin/apple" run --max-sim-seconds 3 --out "$tmp/run_out" || status=$?
# 0: done; 3: nothing placed within the 3 s limit, expected this early. 1 or 2: a failure.
if [[ $status -ne 0 && $status -ne 3 ]]; then
  echo "installed apple run exited $status"
  exit 1
fi
[[ -f "$tmp/run_out/summary.json" ]] || { echo "apple run wrote no $tmp/run_out/summary.json"; exit 1; }
grep -q "\"data_root\": \"$data\"" "$tmp/run_out/summary.json" ||
  { echo "the installed apple did not read its data from $data:"; grep data_root "$tmp/run_out/summary.json"; exit 1; }
echo "install_consumer_test: ok (apple run exited $status)"
