#!/usr/bin/env bash
# The main job: the shipped PPO policy against the scripted grasp on 200 held-out randomised
# Pinch-v1 episodes (and the same seeds under nominal conditions) → results/benchmark.md, plots
# and an animated GIF. Builds and installs the package into .venv first.
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-results}"
. scripts/env.sh "sb3,plots"
"$PY" training/benchmark.py --policy scripted --policy training/policies/ppo_pinch --episodes 200 --out "$out"
