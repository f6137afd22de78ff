#!/usr/bin/env bash
# Regenerates every file in datasets/ with the motortune executable (default build/motortune).
# The commands here are the ones datasets/README.md documents; tests/test_datasets.cpp re-runs one
# and compares byte for byte.
set -euo pipefail
cd "$(dirname "$0")"
mt=${MOTORTUNE:-../build/motortune}
plant=lab_plant.model.json
design() { "$mt" design "$@" --Ts 0.001 --u-max 12 --Tf 0; }

design pd --K 4.9 --tau 0.085 --zeta 0.8 --wn 10 -o gains/pd_z08_wn10.json
design pd --K 4.9 --tau 0.085 --zeta 0.6 --wn 15 -o gains/pd_z06_wn15.json
design pid --K 4.9 --tau 0.085 --zeta 0.6 --wn 15 --p0 1 -o gains/pid_p0_1.json
design pid --K 4.9 --tau 0.085 --zeta 0.6 --wn 15 --p0 2 -o gains/pid_p0_2.json
design standard --kp 2.9 --Ti 0.31 --Td 0.08 -o gains/root_locus.json

for name in pd_z08_wn10 pd_z06_wn15 pid_p0_1 pid_p0_2 root_locus; do
  "$mt" simulate --model "$plant" --gains "gains/$name.json" --step 1 --duration 3 -o "$name.csv"
done
"$mt" simulate --model "$plant" --gains gains/pd_z06_wn15.json --step 1 --duration 6 --disturbance 3,-1.5 \
  -o disturbance_pd.csv
"$mt" simulate --model "$plant" --gains gains/pid_p0_2.json --step 1 --duration 6 --disturbance 3,-1.5 \
  -o disturbance_pid.csv
"$mt" simulate --model "$plant" --sample-time 0.001 --duration 8 \
  --input "staircase:levels=1/-1/2/-2/3/-3/4/-4/6/-6/8/-8/0,hold=0.6" --noise 0.002 --seed 7 \
  -o open_loop_staircase.csv
