"""The committed benchmark report (results/benchmark.md) is what the committed code and the shipped
policy give, and it meets the targets of the shipped grasps."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def success_rates(report: str, section: str) -> dict[str, float]:
    """policy → success rate in one section of a benchmark report."""
    part = report.split(f"## {section}")[1].split("\n## ")[0]
    rows = [line.split("|") for line in part.splitlines() if line.startswith("| ") and not line.startswith("| policy")]
    return {r[1].strip(): float(r[2].split()[0]) for r in rows}


@pytest.mark.slow
def test_committed_report_is_what_the_committed_code_gives(tmp_path) -> None:
    """results/benchmark.md is reproduced by the README's main command (200 episodes per set),
    and both the scripted grasp and the shipped policy succeed in ≥ 95 % of the held-out
    randomised episodes (the scripted grasp also under nominal conditions)."""
    cmd = [sys.executable, "training/benchmark.py", "--policy", "scripted", "--policy", "training/policies/ppo_pinch", "--episodes", "200", "--out", str(tmp_path)]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=1200, cwd=ROOT)
    assert done.returncode == 0, done.stderr[-4000:]
    report = (tmp_path / "benchmark.md").read_text()
    assert report == (ROOT / "results" / "benchmark.md").read_text()
    nominal, randomised = success_rates(report, "Nominal conditions"), success_rates(report, "Held-out randomised")
    assert nominal["scripted"] >= 0.95
    assert randomised["scripted"] >= 0.95 and randomised["ppo:ppo_pinch"] >= 0.95


def test_shipped_policy_was_trained_with_the_shipped_config() -> None:
    import yaml

    shipped = yaml.safe_load((ROOT / "training" / "policies" / "ppo_pinch" / "config.yaml").read_text())
    assert shipped == yaml.safe_load((ROOT / "training" / "configs" / "ppo_pinch.yaml").read_text())
