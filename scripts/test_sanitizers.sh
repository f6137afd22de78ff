#!/usr/bin/env bash
# Runs the fast tests (every test not labelled `slow`) under AddressSanitizer +
# UndefinedBehaviorSanitizer, from the hardening build (scripts/hardening_build.sh, build-hardening/).
# Any sanitizer report fails the run: a report makes the process exit with 86 (ASan/LSan) or 87 (UBSan),
# codes no test expects — the CLI tests check exit codes, so a child's report cannot pass as an
# ordinary "exit 1". The `slow` tests (dataset fits, autotune end to end, the hardware check) exercise
# the same code as the fast ones on more data; under the sanitizers they would take most of CI's time.
# Usage: scripts/test_sanitizers.sh [--all] [ctest -R pattern]
#   --all   also the slow tests (about 15 min more on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/.."
all=0
if [ "${1:-}" = --all ]; then all=1; shift; fi
# Without --all the slow programs are not even built (MOTORTUNE_BUILD_SLOW_TESTS=OFF): they would not run.
slow=OFF
[ "$all" = 1 ] && slow=ON
HARDENING_CMAKE_ARGS="${HARDENING_CMAKE_ARGS:-} -DMOTORTUNE_BUILD_SLOW_TESTS=$slow" scripts/hardening_build.sh
build=${HARDENING_BUILD_DIR:-build-hardening}
jobs=$(nproc 2>/dev/null || echo 2)
export ASAN_OPTIONS="detect_leaks=1:exitcode=86:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:exitcode=87"
args=()
# Left out besides the `slow` programs (all of them run in the Release tier):
# - IdentifyDatasets, SysIdJsonDatasets: the shared-dataset fits inside test_identify and test_sysid_json,
#   slow like the labelled programs (the FRC JSON fit alone took 206 s under the sanitizers);
# - the statistical tests that repeat one fit over many seeds or candidates (Monte-Carlo coverage, nested
#   models on several logs): under the sanitizers they took 463 of the tier's 780 test-seconds, and each
#   runs code a single-fit test of the same program also runs (a sanitizer finds a bad access on the
#   first repetition, not the thirtieth).
statistical=(
  'IdentifyModelChoice[.]StictionNeverFitsWorseThanCoulomb'            # 120 s: 6 logs x 3 models
  'IdentifyUncertainty[.]EmpiricalStddevOfGainCoversSpreadWithTheDelaySearched'  # 114 s: 30 seeds
  'ModelChoice[.]NestedCandidatesNeverFitWorse'                        #  60 s
  'IdentifySampling[.]ArduinoCommandLineRecoversTauAndSteadySpeed'     #  50 s: the CLI on 2 resamplings
  'IdentifyUncertainty[.]EmpiricalStddevCoversSpreadUnderColouredNoise'  # 39 s: 30 seeds
  'ModelChoice[.]StictionLogChoosesStiction'                           #  24 s
  'Identify[.]StictionModelSeesBreakAwayAboveCoulomb'                  #  22 s
  'IdentifyUncertainty[.]WhiteNoiseStaysTight'                         #  20 s: 30 seeds
  'IdentifyConsistency[.]FlagsALogWhoseHalvesDiffer'                   #  14 s
)
excluded='^(IdentifyDatasets|SysIdJsonDatasets)[.]'
for name in "${statistical[@]}"; do excluded+="|^$name\$"; done
[ "$all" = 1 ] || args+=(-LE slow -E "$excluded")
[ $# -ge 1 ] && args+=(-R "$1")
# Under ASan the fits run several times slower than in Release: a longer per-test timeout.
ctest --test-dir "$build" --output-on-failure -j"$jobs" --timeout 2400 "${args[@]}"
