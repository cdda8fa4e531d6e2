#!/usr/bin/env bash
# The main job. For now: the paper's Figs. 5–9 through the research envs (PNG + CSV + coupling
# table) and a short random-policy Pinch-v0 rollout with a saved video, into out/.
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-out}"
. scripts/env.sh plots
"$PY" -m tendon_env.paper "$out/paper_figures"
"$PY" -m tendon_env.demo "$out/rollout"
