#!/usr/bin/env bash
# Installs what is missing, builds, and runs the main job on a bundled dataset: autotune the lab
# plant from its open-loop staircase log (identify -> tune -> report), then check the tuned gains by
# an independent path (simulate on the true plant the log was made from, judged by `metrics`).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
scripts/build.sh
mt=build/motortune
out=out/quickstart
mkdir -p "$out"
echo
echo "== autotune datasets/open_loop_staircase.csv (spec: overshoot <= 3 %, 2 % settling <= 0.3 s) =="
status=0
"$mt" autotune datasets/open_loop_staircase.csv --u-max 12 --max-overshoot 3 --max-settling-time 0.3 \
  --out "$out" || status=$?
if [ "$status" -ne 0 ] && [ "$status" -ne 3 ]; then exit "$status"; fi
echo
echo "== the tuned gains on the plant that made the log (datasets/lab_plant.model.json) =="
# With the log's own sensor: 2 mrad of noise (datasets/README.md) before the model's 1024-line encoder.
"$mt" simulate --model datasets/lab_plant.model.json --gains "$out/gains.json" --step 1 --duration 3 \
  --noise 0.002 --seed 11 -o "$out/tuned_on_true_plant.csv"
"$mt" metrics "$out/tuned_on_true_plant.csv" --u-max 12
# The tuned controller's own figures: metrics.standstill and spec are at fixed depths of the 2-space
# indented document (the baselines, the uncertainty set and the front nest deeper or name theirs apart).
predicted=$(grep -E '^ {6}"input_noise_predicted": ' "$out/gains.json" | head -n 1 | sed 's/.*: //; s/,$//')
limit=$(grep -E '^ {4}"max_input_noise": ' "$out/gains.json" | head -n 1 | sed 's/.*: //; s/,$//')
echo
[ -n "$predicted" ] && predicted=$(printf '%.3g' "$predicted")
echo "voltage noise at standstill: predicted by tune ${predicted:-?} V (limit ${limit:-?} V); re-simulated" \
  "on the true plant with the log's noise: the 'input noise (second half)' sigma above"
echo
echo "Report: $(pwd)/$out/report.html   (model.json and gains.json beside it)"
exit "$status"
