#!/usr/bin/env bash
# The main job: the shipped learned policy (residual PPO on the scripted grasp, trained on `hard`;
# an ensemble of three seeds), the scripted grasp and a random policy on 400 held-out episodes of
# every benchmark tier, the ceiling (privileged controllers, 80 episodes per tier) and `hard` with
# each condition group off (16 each) → results/benchmark.md, results/episodes.csv, a plot of
# success against each varied condition and a GIF per tier. Builds and installs the package into
# .venv first. (PPO trained on `default` alone is compared in results/ppo_on_default/: the
# README's "Learned vs scripted pinch" says how.)
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-results}"
. scripts/env.sh "train"  # SB3, matplotlib, moviepy, tqdm and PyYAML (a policy directory holds its config.yaml)
"$PY" training/benchmark.py --policy scripted --policy training/policies/ppo_residual_pinch --episodes 400 --ablation-episodes 16 --out "$out"
