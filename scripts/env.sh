# Sourced by the scripts: a project virtualenv with the package and the given extras installed.
# Usage: . scripts/env.sh EXTRAS   (e.g. "test" or "plots")
set -euo pipefail
VENV="${TENDON_VENV:-.venv}"
if [ ! -x "$VENV/bin/python" ]; then
    python3 -m venv "$VENV"
    "$VENV/bin/python" -m pip install --quiet --upgrade pip
fi
# Builds the Rust extension in release (maturin) and installs the package with its extras.
"$VENV/bin/python" -m pip install --quiet ".[$1]"
PY="$VENV/bin/python"
