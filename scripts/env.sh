# Sourced by the scripts: a project virtualenv with the package and the given extras installed.
# Usage: . scripts/env.sh EXTRAS   (e.g. "test" or "plots")
set -euo pipefail
VENV="${TENDON_VENV:-.venv}"
if [ ! -x "$VENV/bin/python" ]; then
    echo "==> creating the virtualenv $VENV"
    python3 -m venv "$VENV"
    "$VENV/bin/python" -m pip install --quiet --upgrade pip
fi
# The wheel of this checkout (dist/, built by maturin in release), then the package from it with
# its extras: the same wheel that `pip install dist/*.whl` gives a user.
bash scripts/build_wheel.sh "$VENV/bin/python"
echo "==> installing tendon_env[$1] and its dependencies into $VENV"
wheel=$(ls dist/tendon_env-*.whl)
"$VENV/bin/python" -m pip install --force-reinstall --no-deps "$wheel"
"$VENV/bin/python" -m pip install "${wheel}[$1]" | grep -v "^Requirement already satisfied" || true
PY="$VENV/bin/python"
# MKL's AVX2 code path on every machine: on AVX-512 machines MKL picks other float kernels, which
# moved the learned policies' actions in the 7th digit and so the committed benchmark rows that
# tests/test_results.py reproduces exactly (measured: 1 of 12 rows differed without it).
export MKL_CBWR="${MKL_CBWR:-AVX2}"
