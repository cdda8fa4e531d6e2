#!/usr/bin/env bash
# Every test of the project. Installs what it needs; run from anywhere.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo clippy --workspace --all-targets --locked -- -D warnings
cargo test --workspace --release --locked
