#!/usr/bin/env bash
# Set up, build and run every test. With --sanitize, also build and run the unit tests once more
# under AddressSanitizer + UndefinedBehaviorSanitizer (build/asan).
set -euo pipefail
cd "$(dirname "$0")/.."
presets=(release)
for arg in "$@"; do
  case "$arg" in
    --sanitize) presets+=(asan) ;;
    *) echo "test.sh: unknown option '$arg' (known: --sanitize)" >&2; exit 2 ;;
  esac
done
for preset in "${presets[@]}"; do
  echo "== $preset: build (at ${SECONDS} s)"
  scripts/build.sh "$preset"
  echo "== $preset: test (at ${SECONDS} s)"
  ctest --preset "$preset" -j"$(nproc)"
done
