"""The CPU check that runs before the Rust extension loads.

``scripts/build_wheel.sh`` compiles for the highest of x86-64-v4 (AVX-512) and x86-64-v3 (AVX2,
FMA, BMI2, ...) that the building machine has (``scripts/cpu_target.sh``); the extension carries
the level it was compiled for as a marker in its bytes (``CPU_MARKER`` in rust/tendon-py). Such a
build, copied to an older CPU, would kill the interpreter with SIGILL at import. On a CPU below the
extension's level (below v3 when the marker is missing) the extension is therefore loaded in a
child process first, and a child killed by a signal becomes an ImportError that names the cause and
the portable build. On a CPU that has the level (the common case) nothing runs.
"""

from __future__ import annotations

import importlib.util
import mmap
import os
import platform
import subprocess
import sys

#: Set in the child that probes the extension, so that its own import does not probe again.
PROBE_ENV = "TENDON_ENV_CPU_PROBE"

#: The extensions of each level above v3, as numpy's runtime dispatch names them.
_V4 = ("AVX512F", "AVX512BW", "AVX512CD", "AVX512DQ", "AVX512VL")
_V3 = ("AVX", "AVX2", "F16C", "FMA3")


def _features() -> dict[str, bool] | None:
    try:
        from numpy._core._multiarray_umath import __cpu_features__ as features
    except ImportError:  # numpy < 2 or a build without CPU dispatch
        return None
    return features


def _has(level_key: str, needed: tuple[str, ...]) -> bool | None:
    features = _features()
    if features is None:
        return None
    if level_key in features:
        return bool(features[level_key])
    if not all(name in features for name in needed):  # older numpy lists the extensions one by one
        return None
    return all(features[name] for name in needed)


def has_x86_64_v3() -> bool | None:
    """Whether this CPU runs x86-64-v3 code, by numpy's runtime dispatch; None when unknown."""
    return _has("X86_V3", _V3)


def has_x86_64_v4() -> bool | None:
    """Whether this CPU runs x86-64-v4 code (v3 and AVX-512 F/BW/CD/DQ/VL); None when unknown."""
    v3 = has_x86_64_v3()
    return v3 if not v3 else _has("X86_V4", _V4)


def build_level() -> str:
    """The x86-64 level the extension was compiled for (``x86-64-v4``, ``x86-64-v3``,
    ``x86-64``), read from its file without loading it; empty when unknown."""
    spec = importlib.util.find_spec("tendon_env._core")
    if spec is None or not spec.origin:
        return ""
    marker = b"tendon-env-cpu-level="
    try:
        with open(spec.origin, "rb") as f, mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ) as data:
            at = data.find(marker)
            tail = data[at + len(marker) : at + len(marker) + 16] if at >= 0 else b""
    except (OSError, ValueError):
        return ""
    level = tail.split(b";")[0].decode("ascii", "replace")
    return level if level in ("x86-64", "x86-64-v3", "x86-64-v4") and b";" in tail else ""


def check_extension_loads() -> None:
    """Raise ImportError, not SIGILL, when the extension needs instructions this CPU lacks."""
    if os.environ.get(PROBE_ENV) or platform.machine().lower() not in ("x86_64", "amd64"):
        return
    level = build_level()
    if level == "x86-64":
        return  # portable
    if level == "x86-64-v4":
        if has_x86_64_v4() is not False:
            return
    elif has_x86_64_v3() is not False:
        return
    child = subprocess.run(
        [sys.executable, "-c", "import tendon_env._core"],
        env={**os.environ, PROBE_ENV: "1"},
        capture_output=True,
        check=False,
    )
    if child.returncode < 0:  # killed by a signal (SIGILL = 4); other failures raise below as usual
        what = (
            "x86-64-v4 (AVX-512; Intel Skylake-SP / AMD Zen 4 and later)"
            if level == "x86-64-v4"
            else "x86-64-v3 (AVX2, FMA, BMI2; Intel Haswell / AMD Zen and later)"
        )
        raise ImportError(
            f"tendon_env's Rust extension cannot run on this CPU (a child that loaded it died of "
            f"signal {-child.returncode}): it was compiled for {what}, which this "
            f"{platform.machine()} CPU lacks. Build a portable wheel on or for it: "
            f"TENDON_ENV_PORTABLE=1 bash scripts/build_wheel.sh, then pip install dist/*.whl"
        )
