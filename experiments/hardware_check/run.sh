#!/usr/bin/env bash
# Would the gains of the default autotune survive a hardware-like motor?
#
#   experiments/hardware_check/run.sh MOTORTUNE_BINARY WORK_DIR [HARDWARE_CHECK_BINARY]
#
# 1. hardware_check make-log WORK_DIR/lab_hw.csv --seed ${LOG_SEED:-1}
#        (open-loop staircase of the lab motor with friction, lag, noise and a 4096-count ADC)
# 2. MOTORTUNE autotune WORK_DIR/lab_hw.csv --u-max 12 --max-overshoot 3 --max-settling-time 0.3
#        --out WORK_DIR/autotune $AUTOTUNE_EXTRA_ARGS  (e.g. AUTOTUNE_EXTRA_ARGS="--friction stiction")
# 3. hardware_check check WORK_DIR/autotune/gains.json --json WORK_DIR/hardware_check.json
#        $HARDWARE_CHECK_ARGS
# Environment: AUTOTUNE_EXTRA_ARGS (appended to autotune), HARDWARE_CHECK_ARGS (appended to check, e.g.
# "--seed 2 --spec-settling 0.2"), LOG_SEED (noise seed of the log, default 1), HARDWARE_CHECK (binary).
# Exit code: check's (0 every check passes, 1 a check fails, 2 bad input); 2 as well when autotune
# fails to write gains.json. autotune's exit code 3 (spec not met on the identified model) is reported
# and the written best compromise is checked all the same.
# The hardware_check binary: $3 (what ctest passes), else $HARDWARE_CHECK, else ./hardware_check in the
# current folder, else `hardware_check` on PATH.
set -uo pipefail
if [ $# -lt 2 ]; then
  echo "usage: $0 MOTORTUNE_BINARY WORK_DIR [HARDWARE_CHECK_BINARY]" >&2
  exit 2
fi
motortune="$1"
work="$2"
check_bin="${3:-${HARDWARE_CHECK:-}}"
if [ -z "$check_bin" ]; then
  if [ -x "./hardware_check" ]; then check_bin="./hardware_check"
  else check_bin="$(command -v hardware_check || true)"; fi
fi
if [ ! -x "$motortune" ]; then echo "run.sh: not an executable: $motortune" >&2; exit 2; fi
if [ -z "$check_bin" ] || [ ! -x "$check_bin" ]; then
  echo "run.sh: hardware_check binary not found (pass it as \$3 or HARDWARE_CHECK)" >&2; exit 2
fi
mkdir -p "$work" || exit 2
log="$work/lab_hw.csv"
out="$work/autotune"
rm -f "$out/gains.json"

echo "== make-log"
"$check_bin" make-log "$log" --seed "${LOG_SEED:-1}" || exit 2

echo "== autotune"
# shellcheck disable=SC2086  # the extra arguments are meant to be split
"$motortune" autotune "$log" --time time --input voltage --output angle --u-max 12 \
  --max-overshoot 3 --max-settling-time 0.3 --out "$out" ${AUTOTUNE_EXTRA_ARGS:-}
rc=$?
if [ $rc -eq 3 ]; then
  echo "run.sh: autotune: the spec cannot be met on the identified model (exit 3); checking the best compromise"
elif [ $rc -ne 0 ]; then
  echo "run.sh: autotune failed (exit $rc)" >&2
fi
if [ ! -f "$out/gains.json" ]; then echo "run.sh: no $out/gains.json" >&2; exit 2; fi

echo "== check"
# shellcheck disable=SC2086
"$check_bin" check "$out/gains.json" --json "$work/hardware_check.json" ${HARDWARE_CHECK_ARGS:-}
exit $?
