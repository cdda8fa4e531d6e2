"""The committed benchmarks (results/ from the main command, results/ppo_on_default/ for PPO
trained on `default`) are what the committed code and the shipped policies give — a fixed subset
of each is regenerated and compared exactly —, their summaries are computed from their episodes,
and they have the headroom the benchmark needs."""

from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

import pytest

import tendon_env
from tendon_env.envs.pinch import tier_overrides

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "training"))
from pinch_benchmark.report import TRAJECTORY_COLUMNS  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "results"  # the main command's report
PLAIN_RESULTS = RESULTS / "ppo_on_default"  # PPO trained on `default` alone, for comparison
LEARNED = "ppo+scripted:ppo_residual_pinch"  # the shipped learned policy
CEILING = "oracle (privileged, not deployable)"  # the ceiling column: privileged candidates' best
PLAIN = "ppo:ppo_pinch"
# Each report: its directory and the policies its command runs (besides random, always there).
REPORTS = {
    "main": (RESULTS, ["scripted", "training/policies/ppo_residual_pinch"]),
    "ppo_on_default": (PLAIN_RESULTS, ["scripted", "training/policies/ppo_pinch"]),
}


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


#: The CSV's columns of an episode's trajectory (the report's own list).
TRAJECTORY = set(TRAJECTORY_COLUMNS)


def same_episode(fresh: dict[str, str], committed: dict[str, str]) -> bool:
    """One CSV row reproduced: every field equal, except a network policy's trajectory columns.
    PyTorch's CPU kernels differ across CPU vendors (this AMD EPYC against the Intel the rows were
    made on, even with MKL's AVX2 path pinned): a network's actions move in their 7th digit, and on
    the noisy tiers that grows into another trajectory of the same episode. Its drawn conditions,
    success and drop must still be equal; the scripted grasp, random and the oracle stay exact."""
    if fresh == committed:
        return True
    if fresh.keys() != committed.keys() or not fresh["policy"].startswith(("ppo", "sac", "rllib")):
        return False
    return all(v == committed[k] for k, v in fresh.items() if k not in TRAJECTORY)


def episodes(path: Path) -> list[dict[str, str]]:
    with path.open() as f:
        return list(csv.DictReader(f))


@pytest.mark.slow
@pytest.mark.parametrize("report", list(REPORTS))
def test_a_fixed_subset_of_the_committed_benchmark_is_reproduced(report, tmp_path) -> None:
    """The first 6 seeds of three tiers, every policy of the report's command, row for row."""
    out, policies = REPORTS[report]
    tiers = ["default", "shapes", "hard"]
    cmd = [
        sys.executable,
        "training/benchmark.py",
        *[x for p in policies for x in ("--policy", p)],
        "--episodes",
        "6",
        *[x for t in tiers for x in ("--tier", t)],
        "--no-media",
        "--out",
        str(tmp_path),
    ]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=1200, cwd=ROOT)
    assert done.returncode == 0, done.stderr[-4000:]
    fresh = episodes(tmp_path / "episodes.csv")
    first = min(int(r["seed"]) for r in fresh)
    every = episodes(out / "episodes.csv")
    committed = [r for r in every if r["tier"] in tiers and int(r["seed"]) < first + 6]
    compared = [r for r in fresh if not r["policy"].startswith("oracle:")]
    assert len(compared) == 3 * (len(policies) + 1) * 6  # tiers × (policies, random) × seeds
    # The privileged candidates' rows too, where the committed report has them (the oracle is
    # deterministic per seed): a report made before the ceiling existed has none.
    names = {r["policy"] for r in every}
    reproduced = [r for r in fresh if r["policy"] in names]
    assert [same_episode(a, b) for a, b in zip(reproduced, committed)] == [True] * len(committed)
    assert len(reproduced) == len(committed)


@pytest.mark.parametrize("report", list(REPORTS))
def test_the_committed_summary_is_computed_from_its_episodes(report) -> None:
    out, _ = REPORTS[report]
    rows = episodes(out / "episodes.csv")
    table = summary((out / "benchmark.md").read_text())
    assert set(table) == {r["tier"] for r in rows}
    rate_of = lambda eps: round(sum(r["success"] == "1" for r in eps) / len(eps), 3)  # noqa: E731
    for tier, res in table.items():
        for name, (rate, _, _) in res.items():
            if name == CEILING:
                # The better candidate: the oracle, or a learned policy fed the true observation
                # (its own episodes where the tier senses ideally).
                cands = {r["policy"] for r in rows if r["policy"].startswith("oracle:")}
                ideal = tendon_env.PinchSpec(tier_overrides(tier)).ideal_sensing
                rates = [
                    rate_of([r for r in rows if r["tier"] == tier and r["policy"] == c])
                    for c in cands
                    if any(r["tier"] == tier and r["policy"] == c for r in rows)
                ]
                if ideal:
                    rates += [
                        rate_of([r for r in rows if r["tier"] == tier and r["policy"] == n])
                        for n in res
                        if n not in (CEILING, "random", "scripted")
                    ]
                assert rate == max(rates), tier
                continue
            eps = [r for r in rows if r["tier"] == tier and r["policy"] == name]
            assert len(eps) >= 200, (tier, name)
            assert rate == rate_of(eps), (tier, name)


def separated(res: dict[str, tuple[float, float, float]], a: str, b: str) -> bool:
    return res[a][1] > res[b][2] or res[b][1] > res[a][2]


def test_the_committed_benchmark_has_headroom_and_a_working_default() -> None:
    table = summary((RESULTS / "benchmark.md").read_text())
    assert list(table) == [
        "nominal",
        "default",
        "shapes",
        "force_tracking",
        "disturbances",
        "sensing",
        "model_error",
        "hard",
    ]
    grasps = ["scripted", LEARNED]
    # Every shipped grasp still holds Pinch-v1's default episodes.
    assert all(table["default"][g][0] >= 0.95 for g in grasps)
    # Headroom: on `hard` every grasp breaks; at least one tier separates the shipped learned
    # policy from the scripted grasp (disjoint intervals); the random policy is the floor.
    assert all(table["hard"][g][0] < 0.95 for g in grasps)
    assert any(separated(res, "scripted", LEARNED) for res in table.values())
    assert all(res["random"][0] <= min(res[g][0] for g in grasps) for res in table.values())


def test_the_ceiling_bounds_both_grasps_on_every_tier_and_hard_is_ablated() -> None:
    """Issue 23's bar: the ceiling column is ≥ the scripted grasp and ≥ the shipped policy on every
    tier (point estimates); the ablation table has `hard` without each condition group."""
    report = (RESULTS / "benchmark.md").read_text()
    table = summary(report)
    for tier, res in table.items():
        assert res[CEILING][0] >= max(res["scripted"][0], res[LEARNED][0]), tier
    ablation = report.split("## What each condition costs on `hard`")[1].split("\n## ")[0]
    for group in tendon_env._core.PINCH_GROUPS:
        assert f"| `hard − {group}` |" in ablation, group
    rows = episodes(RESULTS / "ablation.csv")
    assert {r["tier"] for r in rows} == {f"hard − {g}" for g in tendon_env._core.PINCH_GROUPS}


def test_the_report_lists_the_tiers_that_separate_two_grasps() -> None:
    """The report's list of separating tiers is what its own summary table says."""
    report = (RESULTS / "benchmark.md").read_text()
    table = summary(report)
    listed = report.split("Tiers that separate two grasps")[1].split("\n## ")[0]
    for tier, res in table.items():
        assert (f"- `{tier}`:" in listed) == separated(res, "scripted", LEARNED), tier


def test_the_shipped_learned_policy_is_at_least_the_scripted_grasp_on_every_tier() -> None:
    """Issue 11's bar (point estimates, ≥ 200 held-out episodes per tier): ≥ the scripted grasp on
    every tier, ≥ 0.9 on `default`, `shapes` and `force_tracking`."""
    table = summary((RESULTS / "benchmark.md").read_text())
    for tier, res in table.items():
        assert res[LEARNED][0] >= res["scripted"][0], tier
    for tier in ("default", "shapes", "force_tracking"):
        assert table[tier][LEARNED][0] >= 0.9, tier


def test_ppo_on_default_holds_default_and_breaks_where_default_does_not_reach() -> None:
    """PPO trained on `default` alone holds its own set and is separated from the scripted grasp
    on a tier it never saw: the benchmark resolves policies that did not learn the conditions."""
    table = summary((PLAIN_RESULTS / "benchmark.md").read_text())
    assert table["default"][PLAIN][0] >= 0.95
    assert any(separated(table[t], "scripted", PLAIN) for t in ("shapes", "sensing", "model_error", "hard"))


def test_the_residual_policy_generalises_where_ppo_trained_on_default_does_not() -> None:
    """Trained on `hard`, the shipped policy beats PPO trained on `default` on every tier that
    `default` does not cover, on the same episodes (the seeds both reports ran)."""
    main, plain = episodes(RESULTS / "episodes.csv"), episodes(PLAIN_RESULTS / "episodes.csv")
    seeds = {r["seed"] for r in plain}
    for tier in ("shapes", "sensing", "model_error", "hard"):
        learned = [
            r["success"] == "1" for r in main if r["tier"] == tier and r["policy"] == LEARNED and r["seed"] in seeds
        ]
        other = [r["success"] == "1" for r in plain if r["tier"] == tier and r["policy"] == PLAIN]
        assert len(learned) == len(other) >= 200, tier
        assert sum(learned) > sum(other), tier


@pytest.mark.parametrize("name", ["ppo_residual_pinch", "ppo_pinch"])
def test_shipped_policies_were_trained_with_the_shipped_configs(name) -> None:
    import yaml

    shipped = yaml.safe_load((ROOT / "training" / "policies" / name / "config.yaml").read_text())
    assert shipped == yaml.safe_load((ROOT / "training" / "configs" / f"{name}.yaml").read_text())
