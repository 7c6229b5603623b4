#!/usr/bin/env bash
# The main job: set up, build, then `apple run` on the embedded default scenario (or the given
# arguments, e.g. scripts/run.sh run scenarios/other.yaml).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh release
if [ $# -eq 0 ]; then set -- run; fi
exec build/release/apps/apple/apple "$@"
