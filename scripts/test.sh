#!/usr/bin/env bash
# Installs what is missing, builds, and runs the whole test suite (ctest). `.ci/run` calls this.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh --with-browser  # chromium: the report screenshot test
scripts/build.sh
jobs=$(nproc 2>/dev/null || echo 2)
ctest --test-dir build --output-on-failure -j"$jobs" --timeout 900
