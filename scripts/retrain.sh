#!/usr/bin/env bash
# Retrains the shipped PPO policy from its config (about 17 min on 2 cores) into runs/ppo_pinch
# and benchmarks its best evaluation checkpoint against the scripted grasp into
# runs/ppo_pinch/benchmark. To ship it: copy runs/ppo_pinch/best/* and eval.csv,
# learning_curve.png, config.yaml into training/policies/ppo_pinch/.
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-runs/ppo_pinch}"
. scripts/env.sh train
"$PY" training/train.py training/configs/ppo_pinch.yaml --out "$out"
"$PY" training/benchmark.py --policy scripted --policy "$out/best" --episodes 200 --out "$out/benchmark"
