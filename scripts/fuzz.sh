#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan; the hardening build of scripts/hardening_build.sh,
# shared with the sanitizer tests) and runs each for a bounded time on a scratch copy of its seed corpus
# (tests/fuzz/corpus/<target>) plus the regression inputs (tests/fuzz/regressions/<target>), as many
# targets side by side as there are cores. Exits non-zero on any crash, leak, timeout, out-of-memory
# or sanitizer report, naming the target and the reproducer. After a clean run of at least 30 s per
# target, the inputs that add coverage are merged back into tests/fuzz/corpus/<target> (libFuzzer
# -merge=1) for the developer to commit.
# Usage: scripts/fuzz.sh [seconds-per-target | --auto] [target...]   (default 60 s, every target)
#   --auto  what CI runs: 60 s per target when a parser or the CLI changed since the last full run
#           (the hash of src/io, src/cli, include/motortune/io and tests/fuzz/*.cpp differs from
#           tests/fuzz/fuzzed-sources.sha256), else a 10 s smoke run. A clean full run records the new
#           hash in that file: commit it with the merged corpus.
#   FUZZ_BUILD_DIR=DIR  build folder (default build-hardening); FUZZ_NO_BUILD=1 runs what DIR already holds
# Targets: every tests/fuzz/fuzz_<target>.cpp. Dictionaries: tests/fuzz/<target>.dict, or json.dict for *_json.
# Needs the Debian packages clang and libclang-rt-14-dev (installed by scripts/install_deps.sh --with-fuzz).
set -euo pipefail
cd "$(dirname "$0")/.."
sources_hash() {
  git ls-files -z src/io src/cli include/motortune/io 'tests/fuzz/*.cpp' 'tests/fuzz/*.hpp' |
    sort -z | xargs -0 sha256sum | sha256sum | cut -d' ' -f1
}
hash_file=tests/fuzz/fuzzed-sources.sha256
seconds=${1:-60}
shift || true
record_hash=0
if [ "$seconds" = --auto ]; then
  current=$(sources_hash)
  if [ "$current" = "$(cat "$hash_file" 2>/dev/null || true)" ]; then
    seconds=10
    echo "fuzz: no parser or CLI source changed since the last full run: ${seconds} s smoke run per target"
  else
    seconds=60
    record_hash=1
    echo "fuzz: parser or CLI sources changed since the last full run ($hash_file): ${seconds} s per target"
  fi
fi
case "$seconds" in ''|*[!0-9]*) echo "fuzz.sh: seconds must be a whole number or --auto, got '$seconds'" >&2; exit 2 ;; esac
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for f in tests/fuzz/fuzz_*.cpp; do t=${f##*/fuzz_}; targets+=("${t%.cpp}"); done
fi
build=${FUZZ_BUILD_DIR:-build-hardening}

start=$(date +%s)
if [ "${FUZZ_NO_BUILD:-0}" != 1 ]; then
  HARDENING_BUILD_DIR="$build" scripts/hardening_build.sh "${targets[@]/#/fuzz_}"
  echo "fuzz: built ${#targets[@]} targets in $(( $(date +%s) - start )) s"
fi

scratch=$(mktemp -d "${TMPDIR:-/tmp}/motortune-fuzz.XXXXXX")
# One target: fuzz it on a scratch copy of its corpus, then merge what adds coverage back. Prints its
# result lines into $scratch/<target>/result and marks a failure with $scratch/<target>/failed.
fuzz_target() {
  local target=$1
  local corpus="$scratch/$target/corpus" artifacts="$scratch/$target/artifacts/" log="$scratch/$target/fuzz.log"
  local out="$scratch/$target/result"
  cp -r tests/fuzz/corpus/"$target"/. "$corpus"/
  local regressions=()
  [ -n "$(ls -A tests/fuzz/regressions/"$target" 2>/dev/null)" ] && regressions=(tests/fuzz/regressions/"$target")
  local dict=()
  if [ -f tests/fuzz/"$target".dict ]; then dict=(-dict=tests/fuzz/"$target".dict)
  elif [[ "$target" == *_json ]]; then dict=(-dict=tests/fuzz/json.dict); fi
  local status=0
  # -close_fd_mask=1: the commands' stdout is noise here; stderr keeps the sanitizer reports.
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$build/tests/fuzz/fuzz_$target" "${dict[@]}" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -max_len=8192 -close_fd_mask=1 -print_final_stats=1 -artifact_prefix="$artifacts" \
    "$corpus" "${regressions[@]}" > "$log" 2>&1 || status=$?
  fuzz_stat() { grep -E "^stat::$1:" "$log" | awk '{print $2}' || true; }
  local stats="$(fuzz_stat number_of_executed_units) runs, $(fuzz_stat average_exec_per_sec) exec/s, peak RSS $(fuzz_stat peak_rss_mb) MB,"
  if [ "$status" -ne 0 ] || [ -n "$(ls -A "$artifacts")" ]; then
    {
      echo "fuzz: FAIL $target (exit $status) — reproducer(s):"
      ls -1 "$artifacts" | sed "s|^|  $artifacts|" || true
      { grep -E 'ERROR: |SUMMARY: |FUZZ_CHECK|runtime error|deadly signal|uncaught|exit code' "$log" || tail -5 "$log"; } |
        head -20 | sed 's/^/  /' || true
      echo "  full log: $log"
    } > "$out"
    touch "$scratch/$target/failed"
    return
  fi
  local merged=""
  if [ "$seconds" -ge 30 ]; then
    local before; before=$(ls tests/fuzz/corpus/"$target" | wc -l)
    if ! "$build/tests/fuzz/fuzz_$target" -merge=1 -close_fd_mask=1 -timeout=10 -rss_limit_mb=2048 \
        -max_len=8192 tests/fuzz/corpus/"$target" "$corpus" > "$scratch/$target/merge.log" 2>&1; then
      echo "fuzz: FAIL $target: merging the corpus back failed (log $scratch/$target/merge.log)" > "$out"
      touch "$scratch/$target/failed"
      return
    fi
    merged=", $(( $(ls tests/fuzz/corpus/"$target" | wc -l) - before )) new corpus entries merged back"
  fi
  echo "fuzz: ok   $target: ${seconds} s, $stats corpus $(ls "$corpus" | wc -l) files$merged" > "$out"
}

# The targets run side by side, one per core (each libFuzzer process is single-threaded), so a full run
# takes 60 s × targets / cores instead of 60 s × targets.
jobs=$(nproc 2>/dev/null || echo 2)
running=0
for target in "${targets[@]}"; do
  mkdir -p "$scratch/$target/corpus" "$scratch/$target/artifacts"
  fuzz_target "$target" &
  running=$((running + 1))
  if [ "$running" -ge "$jobs" ]; then wait -n || true; running=$((running - 1)); fi
done
wait
failed=()
for target in "${targets[@]}"; do
  cat "$scratch/$target/result" 2>/dev/null || echo "fuzz: FAIL $target: no result (the run was interrupted)"
  if [ -e "$scratch/$target/failed" ] || [ ! -e "$scratch/$target/result" ]; then failed+=("$target"); fi
done

if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: ${#failed[@]} target(s) failed: ${failed[*]} (logs and reproducers in $scratch)"
  exit 1
fi
rm -rf "$scratch"
if [ "$record_hash" = 1 ]; then
  sources_hash > "$hash_file"
  echo "fuzz: recorded the fuzzed sources in $hash_file (commit it with tests/fuzz/corpus)"
fi
echo "fuzz: all ${#targets[@]} targets clean, $(( $(date +%s) - start )) s in total"
