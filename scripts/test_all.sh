#!/usr/bin/env bash
# Every test of the project (Rust and Python). Installs what it needs into .venv; run from anywhere.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo fmt --all --check   # rustfmt.toml
python3 scripts/fn_length.py 80   # no function over 80 lines (Rust src/examples, Python)
cargo clippy --workspace --all-targets --locked -- -D warnings
cargo test --workspace --release --locked
. scripts/env.sh test
"$PY" -m ruff format --check .   # [tool.ruff] in pyproject.toml
"$PY" -m ruff check .
"$PY" -m mypy.stubtest tendon_env._core   # the hand-written stubs match the built module
"$PY" bench/soak.py   # 10⁶ env steps; fails on memory growth after warm-up
"$PY" -m pytest
