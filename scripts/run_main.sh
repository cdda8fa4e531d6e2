#!/usr/bin/env bash
# The main job: the shipped learned policy (residual PPO on the scripted grasp, trained on `hard`),
# the scripted grasp, PPO trained on `default` alone and a random policy on 200
# held-out episodes of every benchmark tier → results/benchmark.md, results/episodes.csv, a plot
# of success against each varied condition and a GIF per tier. Builds and installs the package
# into .venv first.
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-results}"
. scripts/env.sh "sb3,plots"
"$PY" training/benchmark.py --policy scripted --policy training/policies/ppo_residual_pinch --policy training/policies/ppo_pinch --episodes 200 --out "$out"
