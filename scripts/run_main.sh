#!/usr/bin/env bash
# The main job. For now: the paper's Figs. 5–9 as CSV on the paper plant, and the coupling table.
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-out/paper_figures}"
cargo run --release --locked -p tendon-core --example paper_figures -- "$out"
