#!/usr/bin/env bash
# Regenerates every experiment of the lab report and writes out/lab_report/index.html (one
# self-contained page). Builds the `lab_report` target first if needed.
#
#   experiments/lab_report/run.sh                 # build dir: build (or $BUILD_DIR)
#   BUILD_DIR=build-lab experiments/lab_report/run.sh [--model M.json] [--output PAGE.html]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${BUILD_DIR:-build}"
case "$build" in /*) ;; *) build="$root/$build" ;; esac
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release
fi
cmake --build "$build" -j2 --target lab_report
cd "$root"
exec "$build/experiments/lab_report/lab_report" --output "$root/out/lab_report/index.html" "$@"
