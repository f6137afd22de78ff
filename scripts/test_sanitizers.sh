#!/usr/bin/env bash
# Builds the whole test suite with AddressSanitizer + UndefinedBehaviorSanitizer in build-asan/ and
# runs it. Any sanitizer report fails the run: a report makes the process exit with 86 (ASan/LSan) or
# 87 (UBSan), codes no test expects — the CLI tests check exit codes, so a child's report cannot pass
# as an ordinary "exit 1". Usage: scripts/test_sanitizers.sh [ctest -R pattern]
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh --with-browser
jobs=$(nproc 2>/dev/null || echo 2)
log=build-asan.log
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMOTORTUNE_SANITIZE=ON \
      -DMOTORTUNE_BUILD_BENCHMARKS=OFF > "$log" 2>&1 || { cat "$log"; exit 1; }
cmake --build build-asan -j"$jobs" >> "$log" 2>&1 || { tail -50 "$log"; exit 1; }
echo "sanitizer build: ok (log in $log)"
export ASAN_OPTIONS="detect_leaks=1:exitcode=86:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:exitcode=87"
filter=()
[ $# -ge 1 ] && filter=(-R "$1")
# Under ASan the dataset fits run ~10× slower than in Release: a longer per-test timeout.
ctest --test-dir build-asan --output-on-failure -j"$jobs" --timeout 2400 "${filter[@]}"
