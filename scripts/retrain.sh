#!/usr/bin/env bash
# Retrains the shipped learned policy — an ensemble of three residual PPO policies on the scripted
# grasp, one per seed, trained on the `hard` tier (training/configs/ppo_residual_pinch.yaml; the
# members two at a time, one core each: about 45 min on 2 cores) — into runs/ppo_residual_pinch
# and benchmarks the ensemble of the members' best evaluation checkpoints against the scripted
# grasp into runs/ppo_residual_pinch/benchmark. To ship it: copy runs/ppo_residual_pinch/best/*
# (self-contained: ensemble.yaml, config.yaml, the members' files and curves) into
# training/policies/ppo_residual_pinch/. The SAC counterpart: training/configs/sac_residual_pinch.yaml
# (see the policy's README).
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-runs/ppo_residual_pinch}"
. scripts/env.sh train
"$PY" training/train.py training/configs/ppo_residual_pinch.yaml --out "$out"
"$PY" training/benchmark.py --policy scripted --policy "$out/best" --episodes 200 --out "$out/benchmark"
