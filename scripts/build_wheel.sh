#!/usr/bin/env bash
# Builds the abi3 wheel of tendon_env (one wheel for CPython ≥ 3.10) with maturin into dist/.
# Needs a Rust toolchain; the wheel itself installs without one (pip install dist/*.whl).
# Usage: bash scripts/build_wheel.sh [PYTHON]   (PYTHON: the interpreter to run maturin with)
# The wheel is compiled for this machine's CPU level (x86-64-v4 or v3 where it has it: cpu_target.sh);
# a wheel for other machines: TENDON_ENV_PORTABLE=1 bash scripts/build_wheel.sh. It is
# profile-guided (pgo/README.md: the same trajectories, faster) when the committed profile was made
# with this rustc and these RUSTFLAGS.
set -euo pipefail
cd "$(dirname "$0")/.."
PY="${1:-python3}"
if ! "$PY" -m maturin --version >/dev/null 2>&1; then
    echo "==> installing maturin"
    "$PY" -m pip install "maturin>=1.16,<2"
fi
. scripts/cpu_target.sh   # this machine's CPU level (x86-64-v4/v3); TENDON_ENV_PORTABLE=1: baseline x86-64
. scripts/pgo.sh          # profile-guided, from pgo/<level>.profdata (TENDON_ENV_PGO=0: without)
rm -rf dist
echo "==> building the Rust extension and the wheel (maturin, release profile: about 3 min on 2 cores)"
"$PY" -m maturin build --release --locked --out dist
ls -l dist
