#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan) in build-fuzz/ and runs each for a bounded time on
# a scratch copy of its seed corpus (tests/fuzz/corpus/<target>) plus the regression inputs
# (tests/fuzz/regressions/<target>). Exits non-zero on any crash, leak, timeout, out-of-memory or
# sanitizer report, naming the target and the reproducer; the repository's corpus is not modified.
# Usage: scripts/fuzz.sh [seconds-per-target] [target...]   (default 60 s, every target)
#   FUZZ_BUILD_DIR=DIR  build folder (default build-fuzz); FUZZ_NO_BUILD=1 runs what DIR already holds
# Needs the Debian packages clang and libclang-rt-14-dev (libFuzzer and the sanitizer runtimes).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(csv model_json gains_json spec_json signal_spec cli)
case "$seconds" in ''|*[!0-9]*) echo "fuzz.sh: seconds must be a whole number, got '$seconds'" >&2; exit 2 ;; esac
jobs=$(nproc 2>/dev/null || echo 2)
build=${FUZZ_BUILD_DIR:-build-fuzz}

start=$(date +%s)
if [ "${FUZZ_NO_BUILD:-0}" != 1 ]; then
  scripts/install_deps.sh --with-fuzz
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
    -DMOTORTUNE_BUILD_FUZZERS=ON -DMOTORTUNE_BUILD_TESTS=OFF -DMOTORTUNE_BUILD_BENCHMARKS=OFF \
    -DMOTORTUNE_BUILD_EXPERIMENTS=OFF > "$build.log" 2>&1 || { cat "$build.log"; exit 1; }
  cmake --build "$build" -j"$jobs" --target "${targets[@]/#/fuzz_}" >> "$build.log" 2>&1 ||
    { tail -50 "$build.log"; exit 1; }
  echo "fuzz: built ${#targets[@]} targets in $(( $(date +%s) - start )) s (log in $build.log)"
fi

scratch=$(mktemp -d "${TMPDIR:-/tmp}/motortune-fuzz.XXXXXX")
failed=()
for target in "${targets[@]}"; do
  corpus="$scratch/$target/corpus"
  artifacts="$scratch/$target/artifacts/"
  mkdir -p "$corpus" "$artifacts"
  cp -r tests/fuzz/corpus/"$target"/. "$corpus"/
  regressions=()
  [ -n "$(ls -A tests/fuzz/regressions/"$target" 2>/dev/null)" ] && regressions=(tests/fuzz/regressions/"$target")
  dict=()
  case "$target" in
    csv) dict=(-dict=tests/fuzz/csv.dict) ;;
    model_json|gains_json|spec_json) dict=(-dict=tests/fuzz/json.dict) ;;
    signal_spec) dict=(-dict=tests/fuzz/signal_spec.dict) ;;
    cli) dict=(-dict=tests/fuzz/cli.dict) ;;
  esac
  log="$scratch/$target/fuzz.log"
  status=0
  # -close_fd_mask=1: the commands' stdout is noise here; stderr keeps the sanitizer reports.
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$build/tests/fuzz/fuzz_$target" "${dict[@]}" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -max_len=8192 -close_fd_mask=1 -print_final_stats=1 -artifact_prefix="$artifacts" \
    "$corpus" "${regressions[@]}" > "$log" 2>&1 || status=$?
  fuzz_stat() { grep -E "^stat::$1:" "$log" | awk '{print $2}' || true; }
  stats="$(fuzz_stat number_of_executed_units) runs, $(fuzz_stat average_exec_per_sec) exec/s, peak RSS $(fuzz_stat peak_rss_mb) MB,"
  if [ "$status" -ne 0 ] || [ -n "$(ls -A "$artifacts")" ]; then
    echo "fuzz: FAIL $target (exit $status) — reproducer(s):"
    ls -1 "$artifacts" | sed "s|^|  $artifacts|" || true
    { grep -E 'ERROR: |SUMMARY: |FUZZ_CHECK|runtime error|deadly signal|uncaught|exit code' "$log" || tail -5 "$log"; } |
      head -20 | sed 's/^/  /' || true
    echo "  full log: $log"
    failed+=("$target")
  else
    echo "fuzz: ok   $target: ${seconds} s, $stats corpus $(ls "$corpus" | wc -l) files"
  fi
done

if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: ${#failed[@]} target(s) failed: ${failed[*]} (logs and reproducers in $scratch)"
  exit 1
fi
rm -rf "$scratch"
echo "fuzz: all ${#targets[@]} targets clean, $(( $(date +%s) - start )) s in total"
