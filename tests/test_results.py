"""The committed benchmark (results/benchmark.md and results/episodes.csv) is what the committed
code and the shipped policies give — a fixed subset of it is regenerated and compared exactly —,
its summary is computed from its episodes, and it has the headroom the benchmark needs."""

from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "results"
LEARNED = "ppo+scripted:ppo_residual_pinch"  # the shipped learned policy
PLAIN = "ppo:ppo_pinch"  # PPO trained on `default` alone, for comparison
POLICIES = ["training/policies/ppo_residual_pinch", "training/policies/ppo_pinch"]


def summary(report: str) -> dict[str, dict[str, tuple[float, float, float]]]:
    """tier → policy → (success, CI low, CI high) from the report's summary table."""
    lines = report.split("## Success by tier")[1].split("\n## ")[0].splitlines()
    header = next(line for line in lines if line.startswith("| tier |"))
    names = [c.strip() for c in header.strip("|").split("|")[1:]]
    out: dict[str, dict[str, tuple[float, float, float]]] = {}
    for line in lines:
        if line.startswith("| `"):
            cells = [c.strip() for c in line.strip("|").split("|")]
            tier = cells[0].strip("`")
            out[tier] = {}
            for name, cell in zip(names, cells[1:]):
                rate, ci = cell.split(" (")
                lo, hi = ci.rstrip(")").split("–")
                out[tier][name] = (float(rate), float(lo), float(hi))
    return out


def episodes(path: Path) -> list[dict[str, str]]:
    with path.open() as f:
        return list(csv.DictReader(f))


@pytest.mark.slow
def test_a_fixed_subset_of_the_committed_benchmark_is_reproduced(tmp_path) -> None:
    """The first 6 seeds of three tiers, every policy of the main command, row for row."""
    tiers = ["default", "shapes", "hard"]
    cmd = [sys.executable, "training/benchmark.py", "--policy", "scripted", *[x for p in POLICIES for x in ("--policy", p)], "--episodes", "6",
           *[x for t in tiers for x in ("--tier", t)], "--no-media", "--out", str(tmp_path)]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=1200, cwd=ROOT)
    assert done.returncode == 0, done.stderr[-4000:]
    fresh = episodes(tmp_path / "episodes.csv")
    first = min(int(r["seed"]) for r in fresh)
    committed = [r for r in episodes(RESULTS / "episodes.csv") if r["tier"] in tiers and int(r["seed"]) < first + 6]
    assert len(fresh) == 3 * 4 * 6  # tiers × (scripted, 2 learned, random) × seeds
    assert fresh == committed


def test_the_committed_summary_is_computed_from_its_episodes() -> None:
    rows = episodes(RESULTS / "episodes.csv")
    table = summary((RESULTS / "benchmark.md").read_text())
    assert set(table) == {r["tier"] for r in rows}
    for tier, res in table.items():
        for name, (rate, _, _) in res.items():
            eps = [r for r in rows if r["tier"] == tier and r["policy"] == name]
            assert len(eps) >= 200, (tier, name)
            assert rate == round(sum(r["success"] == "1" for r in eps) / len(eps), 3), (tier, name)


def test_the_committed_benchmark_has_headroom_and_a_working_default() -> None:
    table = summary((RESULTS / "benchmark.md").read_text())
    assert list(table) == ["nominal", "default", "shapes", "force_tracking", "disturbances", "sensing", "model_error", "hard"]
    grasps = ["scripted", LEARNED, PLAIN]
    # Every shipped grasp still holds Pinch-v1's default episodes.
    assert all(table["default"][g][0] >= 0.95 for g in grasps)
    # Headroom: on `hard` every grasp breaks; at least one tier separates the scripted grasp from
    # a learned one (disjoint intervals); the random policy is the floor everywhere.
    assert all(table["hard"][g][0] < 0.95 for g in grasps)
    assert any(res["scripted"][1] > res[g][2] or res[g][1] > res["scripted"][2] for res in table.values() for g in (LEARNED, PLAIN))
    assert all(res["random"][0] <= min(res[g][0] for g in grasps) for res in table.values())


def test_the_shipped_learned_policy_is_at_least_the_scripted_grasp_on_every_tier() -> None:
    """Issue 11's bar (point estimates, 200 held-out episodes per tier): ≥ the scripted grasp on
    every tier, ≥ 0.9 on `default`, `shapes` and `force_tracking`."""
    table = summary((RESULTS / "benchmark.md").read_text())
    for tier, res in table.items():
        assert res[LEARNED][0] >= res["scripted"][0], tier
    for tier in ("default", "shapes", "force_tracking"):
        assert table[tier][LEARNED][0] >= 0.9, tier


def test_the_residual_policy_generalises_where_ppo_trained_on_default_does_not() -> None:
    """Trained on `hard`, the shipped policy beats PPO trained on `default` on every tier that
    `default` does not cover (point estimates)."""
    table = summary((RESULTS / "benchmark.md").read_text())
    for tier in ("shapes", "sensing", "model_error", "hard"):
        assert table[tier][LEARNED][0] > table[tier][PLAIN][0], tier


@pytest.mark.parametrize("name", ["ppo_residual_pinch", "ppo_pinch"])
def test_shipped_policies_were_trained_with_the_shipped_configs(name) -> None:
    import yaml

    shipped = yaml.safe_load((ROOT / "training" / "policies" / name / "config.yaml").read_text())
    assert shipped == yaml.safe_load((ROOT / "training" / "configs" / f"{name}.yaml").read_text())
