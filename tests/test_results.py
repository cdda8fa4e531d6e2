"""The committed benchmark (results/benchmark.md and results/episodes.csv) is what the committed
code and the shipped policy give — a fixed subset of it is regenerated and compared exactly —,
its summary is computed from its episodes, and it has the headroom the benchmark needs."""

from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "results"
LEARNED = "ppo:ppo_pinch"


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
    cmd = [sys.executable, "training/benchmark.py", "--policy", "scripted", "--policy", "training/policies/ppo_pinch", "--episodes", "6",
           *[x for t in tiers for x in ("--tier", t)], "--no-media", "--out", str(tmp_path)]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=1200, cwd=ROOT)
    assert done.returncode == 0, done.stderr[-4000:]
    fresh = episodes(tmp_path / "episodes.csv")
    first = min(int(r["seed"]) for r in fresh)
    committed = [r for r in episodes(RESULTS / "episodes.csv") if r["tier"] in tiers and int(r["seed"]) < first + 6]
    assert len(fresh) == 3 * 3 * 6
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
    # Both shipped grasps still hold Pinch-v1's default episodes.
    assert table["default"]["scripted"][0] >= 0.95 and table["default"][LEARNED][0] >= 0.95
    # Headroom: on `hard` both break; at least one tier separates them (disjoint intervals);
    # the random policy is the floor everywhere.
    assert table["hard"]["scripted"][0] < 0.95 and table["hard"][LEARNED][0] < 0.95
    assert any(res["scripted"][1] > res[LEARNED][2] or res[LEARNED][1] > res["scripted"][2] for res in table.values())
    assert all(res["random"][0] <= min(res["scripted"][0], res[LEARNED][0]) for res in table.values())


def test_shipped_policy_was_trained_with_the_shipped_config() -> None:
    import yaml

    shipped = yaml.safe_load((ROOT / "training" / "policies" / "ppo_pinch" / "config.yaml").read_text())
    assert shipped == yaml.safe_load((ROOT / "training" / "configs" / "ppo_pinch.yaml").read_text())
