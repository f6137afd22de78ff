#!/usr/bin/env bash
# Configures and builds the hardening build in build-hardening/ (or $HARDENING_BUILD_DIR): clang with
# AddressSanitizer + UndefinedBehaviorSanitizer and libFuzzer's coverage instrumentation on every
# project library. One build serves both hardening tiers of CI — the fast tests under the sanitizers
# (scripts/test_sanitizers.sh) and the libFuzzer targets (scripts/fuzz.sh) — so the library is
# compiled once for both instead of twice. Usage: scripts/hardening_build.sh [cmake target...]
# (default: every target of the build). Prints where the log is; on failure, the log's tail.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh --with-fuzz > /dev/null
jobs=$(nproc 2>/dev/null || echo 2)
build=${HARDENING_BUILD_DIR:-build-hardening}
log="$build.log"
# RelWithDebInfo with -g1: line tables for the sanitizers' stack traces at a fraction of -g's compile
# time; -O1 keeps the sanitized code fast enough while compiling far faster than -O2.
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DMOTORTUNE_BUILD_FUZZERS=ON -DMOTORTUNE_BUILD_TESTS=ON -DMOTORTUNE_BUILD_BENCHMARKS=OFF \
  -DMOTORTUNE_BUILD_EXPERIMENTS=OFF ${HARDENING_CMAKE_ARGS:-} > "$log" 2>&1 || { cat "$log"; exit 1; }
targets=()
for t in "$@"; do targets+=(--target "$t"); done
cmake --build "$build" -j"$jobs" "${targets[@]}" >> "$log" 2>&1 || { tail -50 "$log"; exit 1; }
echo "hardening build: ok ($build, log in $log)"
