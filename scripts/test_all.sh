#!/usr/bin/env bash
# Every test of the project (Rust and Python). Installs what it needs into .venv; run from anywhere.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/cpu_target.sh   # clippy, cargo test and the wheel compile for the same CPU level
cargo fmt --all --check   # rustfmt.toml
bash scripts/vendor_rapier.sh --check   # vendor/rapier3d-f64 = published rapier + patches/rapier/
python3 scripts/fn_length.py 80   # no function over 80 lines (Rust src/examples, Python)
cargo clippy --workspace --all-targets --locked -- -D warnings
cargo test --workspace --release --locked
# The viewer's tests (tests/test_viewer.py) need a virtual display, X's window tools and a headless
# browser for rerun's web viewer: Debian's packages, installed here when missing.
if ! command -v Xvfb >/dev/null || ! command -v xwininfo >/dev/null || ! command -v chromium >/dev/null; then
    sudo=""; [ "$(id -u)" -eq 0 ] || sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq xvfb x11-utils chromium >/dev/null
fi
. scripts/env.sh test
"$PY" -m ruff format --check .   # [tool.ruff] in pyproject.toml
"$PY" -m ruff check .
"$PY" -m mypy.stubtest tendon_env._core   # the hand-written stubs match the built module
"$PY" bench/soak.py   # 10⁶ env steps; fails on memory growth after warm-up
"$PY" -m pytest
