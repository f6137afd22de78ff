#!/usr/bin/env bash
# Installs what is missing, builds, and runs the main job on a bundled dataset:
# identify the lab plant from its open-loop staircase log, tune a PID controller on the identified
# nonlinear model, and check the tuned controller in simulation. Results go to out/quickstart/.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
scripts/build.sh
mt=build/motortune
out=out/quickstart
mkdir -p "$out"
echo
echo "== simulate the lab report's PD design (zeta 0.6, wn 15) on the friction plant =="
"$mt" simulate --model datasets/lab_plant.model.json --gains datasets/gains/pd_z06_wn15.json \
  --step 1 --duration 3 -o "$out/pd_z06_wn15.csv"
"$mt" metrics "$out/pd_z06_wn15.csv"
