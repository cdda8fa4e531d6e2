"""The wheel in dist/ (scripts/build_wheel.sh; the test command builds it) installs into a fresh
virtualenv without a Rust toolchain on the path and runs the README's quickstart there. That
virtualenv gets the newest gymnasium the package allows (1.4), while the test environment has the
1.2.2 that RLlib pins: Gymnasium's env checker and the vector entry point run on both."""

from __future__ import annotations

import os
import platform
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import tendon_env

ROOT = Path(__file__).resolve().parents[1]


def quickstart() -> str:
    readme = (ROOT / "README.md").read_text()
    section = readme.split("## Quickstart", 1)[1]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


@pytest.mark.slow
def test_the_wheel_installs_without_rust_and_runs_the_quickstart(tmp_path) -> None:
    wheels = sorted((ROOT / "dist").glob("tendon_env-*.whl"))
    if not wheels:
        subprocess.run(["bash", str(ROOT / "scripts" / "build_wheel.sh"), sys.executable], check=True, cwd=ROOT)
        wheels = sorted((ROOT / "dist").glob("tendon_env-*.whl"))
    (wheel,) = wheels
    assert f"-{tendon_env.__version__}-" in wheel.name and "abi3" in wheel.name, wheel.name
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    # A PATH without cargo/rustc: the wheel must not need them.
    path = os.pathsep.join(
        p
        for p in os.environ["PATH"].split(os.pathsep)
        if not (Path(p) / "cargo").exists() and not (Path(p) / "rustc").exists()
    )
    env = {**os.environ, "PATH": f"{venv / 'bin'}{os.pathsep}{path}"}
    env.pop("CARGO_HOME", None)
    assert shutil.which("cargo", path=env["PATH"]) is None and shutil.which("rustc", path=env["PATH"]) is None
    subprocess.run(
        [str(venv / "bin" / "python"), "-m", "pip", "install", "--quiet", str(wheel)], check=True, env=env, timeout=900
    )
    script = tmp_path / "quickstart.py"
    script.write_text(quickstart())
    done = subprocess.run(
        [str(venv / "bin" / "python"), str(script)], capture_output=True, text=True, env=env, cwd=tmp_path, timeout=300
    )
    assert done.returncode == 0, done.stderr[-3000:]
    assert "reward_force" in done.stdout, done.stdout
    check = (
        "import gymnasium as gym, tendon_env\n"
        "from gymnasium.utils.env_checker import check_env\n"
        "check_env(gym.make('tendon_env/Pinch-v1').unwrapped)\n"
        "v = gym.make_vec('tendon_env/Pinch-v1', num_envs=3, vectorization_mode='vector_entry_point')\n"
        "v.reset(seed=0)\n"
        "assert v.step(v.action_space.sample())[0].shape == (3, *v.single_observation_space.shape)\n"
        "print(gym.__version__)\n"
    )
    done = subprocess.run(
        [str(venv / "bin" / "python"), "-c", check], capture_output=True, text=True, env=env, cwd=tmp_path, timeout=300
    )
    assert done.returncode == 0, done.stderr[-3000:]
    assert done.stdout.strip().startswith("1.4."), done.stdout


def _pretend(monkeypatch, has_v3: bool, level: str) -> None:
    """Pretend to be an x86-64 CPU with or without x86-64-v3, outside the probing child, running a
    build compiled for ``level``."""
    from tendon_env import _cpu

    monkeypatch.delenv(_cpu.PROBE_ENV, raising=False)
    monkeypatch.setattr(_cpu.platform, "machine", lambda: "x86_64")
    monkeypatch.setattr(_cpu, "has_x86_64_v3", lambda: has_v3)
    monkeypatch.setattr(_cpu, "build_level", lambda: level)


def _below_v3(monkeypatch) -> None:
    """A CPU without x86-64-v3 running a v3 build."""
    _pretend(monkeypatch, False, "x86-64-v3")


def _sigill_interpreter(monkeypatch, tmp_path) -> Path:
    """The probing child's interpreter: killed by SIGILL, as a build for a newer CPU is."""
    from tendon_env import _cpu

    interpreter = tmp_path / "python"
    interpreter.write_text("#!/bin/sh\nkill -s ILL $$\n")
    interpreter.chmod(0o755)
    monkeypatch.setattr(_cpu.sys, "executable", str(interpreter))
    return interpreter


def test_below_x86_64_v3_an_extension_that_dies_of_sigill_is_an_import_error(monkeypatch, tmp_path) -> None:
    from tendon_env import _cpu

    _below_v3(monkeypatch)
    interpreter = _sigill_interpreter(monkeypatch, tmp_path)
    with pytest.raises(ImportError, match=r"signal 4\b.*x86-64-v3.*TENDON_ENV_PORTABLE=1"):
        _cpu.check_extension_loads()
    interpreter.write_text("#!/bin/sh\nexit 1\n")  # another failure: left to the real import to report
    _cpu.check_extension_loads()


def test_below_x86_64_v3_an_extension_that_loads_passes_the_probe(monkeypatch) -> None:
    from tendon_env import _cpu

    _below_v3(monkeypatch)
    _cpu.check_extension_loads()  # a real child imports this build's extension (it runs here)
    monkeypatch.setattr(_cpu, "has_x86_64_v3", lambda: True)
    monkeypatch.setattr(_cpu.subprocess, "run", lambda *a, **k: pytest.fail("no child on a v3 CPU"))
    _cpu.check_extension_loads()


@pytest.mark.skipif(
    platform.machine() != "x86_64" or not Path("/proc/cpuinfo").exists(), reason="x86-64 Linux's /proc/cpuinfo"
)
def test_numpys_view_of_x86_64_v3_agrees_with_the_kernels() -> None:
    from tendon_env import _cpu

    flags = next(line for line in Path("/proc/cpuinfo").read_text().splitlines() if line.startswith("flags"))
    script = (ROOT / "scripts" / "cpu_target.sh").read_text()  # the build's own rule: its flag list
    v3_flags, v4_flags = (set(m.split()) for m in re.findall(r"if cpu_has ([a-z0-9_ ]+); then", script))
    assert {"avx2", "fma", "bmi2", "movbe"} <= v3_flags and {"avx512f", "avx512vl"} <= v4_flags
    cpu = set(flags.split(":", 1)[1].split())
    assert _cpu.has_x86_64_v3() == v3_flags.issubset(cpu)
    assert _cpu.has_x86_64_v4() == (v3_flags | v4_flags).issubset(cpu)


def test_a_v4_build_on_a_v3_cpu_is_probed_and_a_portable_one_never(monkeypatch, tmp_path) -> None:
    from tendon_env import _cpu

    _pretend(monkeypatch, True, "x86-64-v4")
    monkeypatch.setattr(_cpu, "_has", lambda key, needed: key != "X86_V4")  # v3, no AVX-512
    assert _cpu.has_x86_64_v4() is False
    _sigill_interpreter(monkeypatch, tmp_path)
    with pytest.raises(ImportError, match=r"signal 4\b.*x86-64-v4 \(AVX-512.*TENDON_ENV_PORTABLE=1"):
        _cpu.check_extension_loads()
    monkeypatch.setattr(_cpu, "build_level", lambda: "x86-64-v3")  # a v3 build runs on a v3 CPU: no child
    _cpu.check_extension_loads()
    monkeypatch.setattr(_cpu, "has_x86_64_v3", lambda: False)
    monkeypatch.setattr(_cpu, "build_level", lambda: "x86-64")  # portable: never probed
    _cpu.check_extension_loads()


def test_the_level_read_from_the_extensions_file_is_the_one_it_was_compiled_for() -> None:
    from tendon_env import _core, _cpu

    assert _core.CPU_LEVEL in ("x86-64", "x86-64-v3", "x86-64-v4")
    assert _cpu.build_level() == _core.CPU_LEVEL  # read from the file, without loading it
    if _core.CPU_LEVEL == "x86-64-v4":  # this CPU runs the build, so it has the level
        assert _cpu.has_x86_64_v4() is not False
    if _core.CPU_LEVEL != "x86-64":
        assert _cpu.has_x86_64_v3() is not False
