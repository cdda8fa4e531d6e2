"""The CPU check that runs before the Rust extension loads.

``scripts/build_wheel.sh`` compiles for x86-64-v3 (AVX2, FMA, BMI2, ...) when the building machine
has it (``scripts/cpu_target.sh``). Such a build, copied to an older CPU, would kill the
interpreter with SIGILL at import. On a CPU below v3 the extension is therefore loaded in a child
process first, and a child killed by a signal becomes an ImportError that names the cause and the
portable build. On a v3 CPU (the common case) nothing runs.
"""

from __future__ import annotations

import os
import platform
import subprocess
import sys

#: Set in the child that probes the extension, so that its own import does not probe again.
PROBE_ENV = "TENDON_ENV_CPU_PROBE"


def has_x86_64_v3() -> bool | None:
    """Whether this CPU runs x86-64-v3 code, by numpy's runtime dispatch; None when unknown."""
    try:
        from numpy._core._multiarray_umath import __cpu_features__ as features
    except ImportError:  # numpy < 2 or a build without CPU dispatch
        return None
    if "X86_V3" in features:
        return bool(features["X86_V3"])
    needed = ("AVX", "AVX2", "F16C", "FMA3")  # older numpy lists the extensions one by one
    if not all(name in features for name in needed):
        return None
    return all(features[name] for name in needed)


def check_extension_loads() -> None:
    """Raise ImportError, not SIGILL, when the extension needs instructions this CPU lacks."""
    if os.environ.get(PROBE_ENV) or platform.machine().lower() not in ("x86_64", "amd64"):
        return
    if has_x86_64_v3() is not False:
        return
    child = subprocess.run(
        [sys.executable, "-c", "import tendon_env._core"],
        env={**os.environ, PROBE_ENV: "1"},
        capture_output=True,
        check=False,
    )
    if child.returncode < 0:  # killed by a signal (SIGILL = 4); other failures raise below as usual
        raise ImportError(
            f"tendon_env's Rust extension cannot run on this CPU (a child that loaded it died of "
            f"signal {-child.returncode}): it was compiled for x86-64-v3 (AVX2, FMA, BMI2; Intel "
            f"Haswell / AMD Zen and later), which this {platform.machine()} CPU lacks. Build a "
            f"portable wheel on or for it: TENDON_ENV_PORTABLE=1 bash scripts/build_wheel.sh, then "
            f"pip install dist/*.whl"
        )
