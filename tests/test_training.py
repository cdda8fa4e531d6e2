"""Training and benchmark scripts: train.py runs a tiny config end to end, writes a model that
benchmark.py loads, and resumes; benchmark.py writes its report, plots and animation
reproducibly; the rl-zoo3 entry starts."""

from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def train(out: Path, *extra: str) -> subprocess.CompletedProcess:
    cmd = [
        sys.executable,
        str(ROOT / "training" / "train.py"),
        str(ROOT / "training" / "configs" / "tiny.yaml"),
        "--out",
        str(out),
        *extra,
    ]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=600, check=True)


def test_train_tiny_config_end_to_end_and_resume(tmp_path) -> None:
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    from tendon_env.sb3 import TendonVecEnv

    out = tmp_path / "run"
    done = train(out)
    assert "trained 1024 steps" in done.stdout, done.stdout + done.stderr
    for name in (
        "model.zip",
        "vecnormalize.pkl",
        "config.yaml",
        "eval.csv",
        "learning_curve.png",
        "best/model.zip",
        "best/vecnormalize.pkl",
    ):
        assert (out / name).exists(), name
    with (out / "eval.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert rows and 0.0 <= float(rows[-1]["success_rate"]) <= 1.0
    assert list((out / "checkpoints").glob("model_*_steps.zip"))
    assert list((out / "tb").iterdir()), "TensorBoard logs"
    # The saved model and statistics load and act.
    env = VecNormalize.load(str(out / "vecnormalize.pkl"), TendonVecEnv(2))
    env.training = False
    model = PPO.load(out / "model.zip", device="cpu")
    action, _ = model.predict(env.reset(), deterministic=True)
    assert action.shape == (2, 6) and np.isfinite(action).all()
    # benchmark.py loads the trained model next to the scripted grasp.
    bench = tmp_path / "bench"
    cmd = [
        sys.executable,
        str(ROOT / "training" / "benchmark.py"),
        "--policy",
        "scripted",
        "--policy",
        str(out),
        "--episodes",
        "2",
        "--n-envs",
        "2",
        "--tier",
        "default",
        "--tier",
        "hard",
        "--no-media",
        "--out",
        str(bench),
    ]
    subprocess.run(cmd, capture_output=True, text=True, timeout=600, check=True)
    rows = [line.split(" |")[0] for line in (bench / "benchmark.md").read_text().splitlines() if line.startswith("| ")]
    assert rows.count("| ppo:run") == 2 and rows.count("| scripted") == 2 and rows.count("| random") == 2, (
        done.stdout + done.stderr
    )
    # Resume: continues from the newest checkpoint up to the new total.
    resumed = train(out, "--resume", "--total-timesteps", "2048")
    assert "resuming from" in resumed.stdout and "trained 2048 steps" in resumed.stdout, resumed.stdout + resumed.stderr
    # One evaluation per period across the two runs, the wall time continuing.
    with (out / "eval.csv").open() as f:
        rows = list(csv.DictReader(f))
    steps, wall = [int(r["timesteps"]) for r in rows], [float(r["wall_s"]) for r in rows]
    assert steps == sorted(set(steps)) and steps[-1] >= 2048 and len(steps) == 4, steps
    assert wall == sorted(wall)


def _training_module(name: str):
    """A module of training/ (the scripts import their neighbours by name, as when run)."""
    import importlib

    if str(ROOT / "training") not in sys.path:
        sys.path.insert(0, str(ROOT / "training"))
    return importlib.import_module(name)


def benchmark(out: Path, *extra: str) -> str:
    cmd = [
        sys.executable,
        str(ROOT / "training" / "benchmark.py"),
        "--policy",
        "scripted",
        "--episodes",
        "4",
        "--tier",
        "force_tracking",
        "--tier",
        "shapes",
        "--out",
        str(out),
        *extra,
    ]
    subprocess.run(cmd, capture_output=True, text=True, timeout=600, check=True)
    return (out / "benchmark.md").read_text()


def test_benchmark_writes_the_report_plots_and_animation(tmp_path) -> None:
    report = benchmark(tmp_path / "a", "--n-envs", "2")
    assert "## `shapes` — " in report and "## `force_tracking` — " in report and "## `default`" not in report
    rows = [line for line in report.splitlines() if line.startswith("| scripted |")]
    assert len(rows) == 2
    success = [float(r.split("|")[2].split()[0]) for r in rows]
    assert all(0.0 <= s <= 1.0 for s in success)
    summary = [line for line in report.splitlines() if line.startswith("| `")]
    assert [line.split("|")[1].strip() for line in summary] == ["`shapes`", "`force_tracking`"]
    for name in (
        "success_vs_conditions.png",
        "traces.png",
        "pinch_shapes.gif",
        "pinch_force_tracking.gif",
        "episodes.csv",
    ):
        assert (tmp_path / "a" / name).stat().st_size > 1000, name
    from PIL import Image

    with Image.open(tmp_path / "a" / "pinch_shapes.gif") as gif:
        assert gif.n_frames > 20
    with (tmp_path / "a" / "episodes.csv").open() as f:
        eps = list(csv.DictReader(f))
    compared = [e for e in eps if not e["policy"].startswith("oracle:")]
    assert len(compared) == 2 * 2 * 4  # tiers × (random, scripted) × episodes
    # The ceiling's oracle on every tier and seed (the scripted grasp senses ideally on neither: no
    # privileged re-run of a learned policy here).
    assert sorted({e["policy"] for e in eps} - {e["policy"] for e in compared}) == ["oracle:PrivilegedPinch"]
    assert len(eps) - len(compared) == 2 * 4
    assert {e["shape"] for e in eps if e["tier"] == "shapes"} <= {"box", "cylinder", "sphere", "capsule"}
    assert all(int(e["force_changes"]) >= 1 for e in eps if e["tier"] == "force_tracking")
    # The same seeds give the same report, whatever the number of envs.
    assert benchmark(tmp_path / "b", "--n-envs", "3") == report


def test_benchmark_rejects_a_missing_policy(tmp_path) -> None:
    cmd = [
        sys.executable,
        str(ROOT / "training" / "benchmark.py"),
        "--policy",
        str(tmp_path / "nope"),
        "--episodes",
        "1",
        "--out",
        str(tmp_path),
    ]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert done.returncode != 0 and "nope" in done.stderr


def zoo(tmp_path: Path, *extra: str) -> Path:
    cmd = [
        sys.executable,
        "-m",
        "rl_zoo3.train",
        "--algo",
        "ppo",
        "--env",
        "tendon_env/Pinch-v1",
        "--gym-packages",
        "tendon_env",
        "-n",
        "256",
        "--seed",
        "0",
        "-f",
        str(tmp_path),
        *extra,
    ]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-4000:]
    (model,) = (tmp_path / "ppo").glob("tendon_env-Pinch-v1_*/tendon_env-Pinch-v1.zip")
    return model


def test_rl_zoo3_entry_starts(tmp_path) -> None:
    """The issue's command, with the zoo's default hyperparameters, trains and saves a model."""
    from stable_baselines3 import PPO

    model = PPO.load(zoo(tmp_path), device="cpu")
    assert model.observation_space.shape == gym.make(
        "tendon_env/Pinch-v1"
    ).observation_space.shape and model.action_space.shape == (6,)


def test_rl_zoo3_with_the_shipped_hyperparameters(tmp_path) -> None:
    model = zoo(
        tmp_path,
        "--conf-file",
        str(ROOT / "training" / "rl_zoo3" / "ppo.yml"),
        "--env-kwargs",
        "w_force:3.0",
        "w_saturation:1.0",
    )
    assert (model.parent / "tendon_env-Pinch-v1" / "vecnormalize.pkl").exists()
    config = (model.parent / "tendon_env-Pinch-v1" / "config.yml").read_text()
    assert "log_std_init=-1.5" in config


def test_train_sac_tiny_config_and_benchmark_loads_it(tmp_path) -> None:
    from stable_baselines3 import SAC

    out = tmp_path / "sac"
    cmd = [
        sys.executable,
        str(ROOT / "training" / "train.py"),
        str(ROOT / "training" / "configs" / "tiny_sac.yaml"),
        "--out",
        str(out),
    ]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0 and "trained 600 steps" in done.stdout, done.stdout + done.stderr[-3000:]
    assert isinstance(SAC.load(out / "best" / "model.zip", device="cpu"), SAC)
    assert (out / "best" / "config.yaml").exists()
    bench = tmp_path / "bench"
    cmd = [
        sys.executable,
        str(ROOT / "training" / "benchmark.py"),
        "--policy",
        str(out / "best"),
        "--episodes",
        "1",
        "--n-envs",
        "1",
        "--tier",
        "nominal",
        "--tier",
        "default",
        "--no-media",
        "--out",
        str(bench),
    ]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    assert [line.startswith("| sac:sac |") for line in (bench / "benchmark.md").read_text().splitlines()].count(
        True
    ) == 2


def test_train_rejects_an_unknown_config_key(tmp_path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text((ROOT / "training" / "configs" / "tiny.yaml").read_text() + "learning_rat: 0.1\n")
    done = subprocess.run(
        [sys.executable, str(ROOT / "training" / "train.py"), str(bad), "--out", str(tmp_path / "o")],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode != 0 and "learning_rat" in done.stderr


def test_evaluate_counts_a_fixed_number_of_episodes_per_env() -> None:
    """Env 0 ends an episode every step, env 1 every 10 steps: the first-finished rule would give
    mostly env 0's episodes; the fixed split gives half of each (as SB3's evaluate_policy)."""
    train_mod = _training_module("train")

    class FakeEnv:
        num_envs = 2

        def __init__(self) -> None:
            self.t = 0

        def seed(self, seed: int) -> None:
            self.seed_ = seed

        def reset(self) -> np.ndarray:
            return np.zeros((2, 1))

        def step(self, action):
            self.t += 1
            done = np.array([True, self.t % 10 == 0])
            infos = [{"is_success": False}, {"is_success": True}]
            return np.zeros((2, 1)), np.zeros(2), done, infos

        def get_original_reward(self) -> np.ndarray:
            return np.array([0.0, 1.0])

    class Model:
        def predict(self, obs, deterministic=True):
            return np.zeros((2, 1)), None

    mean, success = train_mod.evaluate(Model(), FakeEnv(), episodes=8, seed=5)
    assert success == 0.5, "4 episodes of each env"
    assert mean == 5.0  # (4·0 + 4·10) / 8


def test_the_paired_test_counts_the_discordant_episodes_and_is_mcnemars_exact_test() -> None:
    """``paired``: over the seeds two grasps share, the episodes each holds that the other drops,
    and the exact McNemar p-value, against its definition (twice the smaller binomial tail of the
    discordant episodes at ½, at most 1); random is never a side; the report prints every pair."""
    import math

    from hypothesis import given, settings
    from hypothesis import strategies as st

    bench = _training_module("benchmark")

    def exact(w: int, lost: int) -> float:
        n = w + lost
        return min(1.0, 2 * sum(math.comb(n, k) for k in range(min(w, lost) + 1)) / 2**n) if n else 1.0

    @settings(max_examples=100, deadline=None)
    @given(st.lists(st.tuples(st.booleans(), st.booleans(), st.booleans()), min_size=1, max_size=60), st.integers(0, 5))
    def check(outcomes: list[tuple[bool, bool, bool]], skip: int) -> None:
        ep = lambda seed, ok: bench.Episode(tier="t", seed=seed, success=ok)  # noqa: E731
        res = {
            "random": [ep(i, r) for i, (r, _, _) in enumerate(outcomes)],
            "a": [ep(i, a) for i, (_, a, _) in enumerate(outcomes)],
            "b": [ep(i, b) for i, (_, _, b) in enumerate(outcomes)][skip:],  # b ran fewer seeds
        }
        pairs = bench.paired({"t": res})["t"]
        assert list(pairs) == [("a", "b")]
        shared = outcomes[skip:]
        w, lost, p = pairs[("a", "b")]
        assert (w, lost) == (sum(a and not b for _, a, b in shared), sum(b and not a for _, a, b in shared))
        assert math.isclose(p, exact(w, lost), rel_tol=1e-9) and math.isclose(p, bench.mcnemar(lost, w))
        table = "\n".join(bench.paired_table({"t": pairs}))
        assert f"| `t` | +{w} −{lost} (p = {p:.2g}) |" in table and "random" not in table

    check()
    # A hand-computed case: 12 against 2 discordant episodes, p = 2·(1 + 14 + 91)/2¹⁴ = 0.0129.
    assert math.isclose(bench.mcnemar(12, 2), 212 / 2**14)


def test_the_report_names_exactly_the_tiers_whose_intervals_separate_two_grasps() -> None:
    from hypothesis import given, settings
    from hypothesis import strategies as st

    bench = _training_module("benchmark")

    def row(k: int, n: int) -> dict[str, float]:
        lo, hi = bench.wilson(k, n)
        return {"success": k / n, "ci_lo": lo, "ci_hi": hi}

    @settings(max_examples=200, deadline=None)
    @given(
        st.integers(1, 500),
        st.lists(st.tuples(st.integers(0, 500), st.integers(0, 500), st.integers(0, 500)), min_size=1, max_size=4),
    )
    def check(n: int, counts: list[tuple[int, int, int]]) -> None:
        rows = {
            f"t{i}": {"random": row(min(r, n), n), "a": row(min(a, n), n), "b": row(min(b, n), n)}
            for i, (r, a, b) in enumerate(counts)
        }
        listed = "\n".join(bench.separations(rows))
        for tier, res in rows.items():
            disjoint = res["a"]["ci_lo"] > res["b"]["ci_hi"] or res["b"]["ci_lo"] > res["a"]["ci_hi"]
            better, worse = ("a", "b") if res["a"]["success"] > res["b"]["success"] else ("b", "a")
            assert (f"- `{tier}`: {better} > {worse}" in listed) == disjoint
            assert "random" not in listed  # the floor is never a side of a separation
        assert ("none" in listed) == (listed.count("- `") == 0)

    check()
    # A hand-computed case: 0.95 of 400 against 0.88 of 400 is disjoint; against 0.93, not.
    assert bench.separations({"sensing": {"a": row(380, 400), "b": row(352, 400)}}) == ["- `sensing`: a > b"]
    assert bench.separations({"sensing": {"a": row(380, 400), "b": row(372, 400)}}) == [
        "- none: on every tier the grasps' intervals overlap"
    ]


def test_the_main_command_installs_every_package_the_benchmark_imports() -> None:
    """scripts/run_main.sh installs one extra into a fresh virtualenv; every third-party module
    benchmark.py or a module of its package (training/pinch_benchmark/) imports (but Ray, only for
    --ray) must come with it, directly or through its dependencies: a missing one breaks the main
    command on a fresh machine only."""
    import ast
    import re
    from importlib import metadata

    from packaging.requirements import Requirement

    extra = re.search(r'env\.sh "([^"]+)"', (ROOT / "scripts" / "run_main.sh").read_text()).group(1)

    def closure(dist: str, extras: frozenset[str], seen: set[tuple[str, frozenset[str]]]) -> set[str]:
        """Distribution names that `pip install dist[extras]` brings (the extras may name the
        package itself, as `train` names `tendon_env[sb3,plots]`)."""
        key = (dist.lower().replace("_", "-"), extras)
        if key not in seen:
            seen.add(key)
            for req in map(Requirement, metadata.requires(dist) or []):
                if req.marker is None or any(req.marker.evaluate({"extra": e}) for e in extras):
                    closure(req.name, frozenset(req.extras), seen)
        return {name for name, _ in seen}

    installed = closure("tendon_env", frozenset(extra.split(",")), set())
    package = ROOT / "training" / "pinch_benchmark"
    sources = [ROOT / "training" / "benchmark.py", *sorted(package.rglob("*.py"))]
    assert len(sources) > 2, "the benchmark's package"
    modules: set[str] = set()
    for source in sources:
        tree = ast.parse(source.read_text())
        modules |= {a.name.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
        modules |= {
            n.module.split(".")[0]
            for n in ast.walk(tree)
            if isinstance(n, ast.ImportFrom) and n.module and n.level == 0  # level > 0: within the package
        }
    local = {"tendon_env", package.name, "ray_cluster"}  # this repository's own code
    third_party = modules - set(sys.stdlib_module_names) - local - {"ray", "__future__"}
    dists = metadata.packages_distributions()
    for mod in sorted(third_party):
        assert any(d.lower().replace("_", "-") in installed for d in dists[mod]), (
            f"{mod} ({dists[mod]}) is not installed by the extra {extra!r}"
        )


def test_the_separation_probability_is_the_exact_binomial_sum() -> None:
    import math

    from hypothesis import given, settings
    from hypothesis import strategies as st

    power, bench = _training_module("power"), _training_module("benchmark")

    @settings(max_examples=30, deadline=None)
    @given(st.integers(1, 40), st.floats(0.0, 1.0), st.floats(0.0, 1.0))
    def check(n: int, pa: float, pb: float) -> None:
        pmf = lambda k, p: math.comb(n, k) * p**k * (1 - p) ** (n - k)  # noqa: E731
        brute = sum(
            pmf(i, pa) * pmf(j, pb)
            for i in range(n + 1)
            for j in range(n + 1)
            if bench.wilson(i, n)[0] > bench.wilson(j, n)[1] or bench.wilson(j, n)[0] > bench.wilson(i, n)[1]
        )
        assert math.isclose(power.separation_probability(pa, pb, n), brute, abs_tol=1e-9)

    check()
    # Equal policies are rarely separated; a real gap is found more often with more episodes.
    assert power.separation_probability(0.9, 0.9, 400) < 0.01
    gains = [power.separation_probability(0.97, 0.8925, n) for n in (100, 200, 400, 800)]
    assert gains == sorted(gains) and gains[-1] > 0.99


def test_power_script_prints_and_rejects_bad_rates() -> None:
    script = str(ROOT / "training" / "power.py")
    done = subprocess.run(
        [sys.executable, script, "--success", "0.97", "0.8925", "--episodes", "200", "400"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines() == [
        "200 episodes: P(disjoint 95 % intervals) = 0.637",
        "400 episodes: P(disjoint 95 % intervals) = 0.957",
    ]
    bad = subprocess.run(
        [sys.executable, script, "--success", "1.2", "0.5"], capture_output=True, text=True, timeout=120
    )
    assert bad.returncode == 2 and "--success" in bad.stderr


def test_the_report_states_the_success_rule_the_tasks_count(monkeypatch) -> None:
    """The report's success sentence comes from the tiers' specs: the committed reports state the
    rule the task counts, and a tier that counts differently is named with its own rule."""
    report = _training_module("pinch_benchmark.report")
    tiers = list(report.TIERS)
    rule = report.success_rule(tiers)
    assert "±20 %" in rule and "slip < 5 mm" in rule and "of the 5 s episode" in rule
    for md in (ROOT / "results" / "benchmark.md", ROOT / "results" / "ppo_on_default" / "benchmark.md"):
        assert rule in md.read_text(), md
    base = report.tier_overrides
    monkeypatch.setattr(
        report, "tier_overrides", lambda t: {**base(t), "force_tolerance": 0.25} if t == "hard" else base(t)
    )
    split = report.success_rule(["default", "hard"])
    assert "`default`: " in split and "`hard`: " in split and "±25 %" in split.split("`hard`: ")[1]


def test_the_shipped_config_trains_as_retrain_sh_runs_it(tmp_path) -> None:
    """The config that scripts/retrain.sh trains (read from the script) runs through train.py with
    every key as shipped but its size (one rollout, a 4-episode evaluation) and gives a policy the
    benchmark loads as the shipped one is loaded: of an ensemble, one member per seed, each the
    deployable actor of its ``policy``, with the shipped members' configs."""
    import re

    import yaml

    script = (ROOT / "scripts" / "retrain.sh").read_text()
    config = ROOT / re.search(r"training/train\.py (\S+\.yaml)", script).group(1)
    cfg = yaml.safe_load(config.read_text())
    shipped_dir = ROOT / "training" / "policies" / "ppo_residual_pinch"
    assert cfg == yaml.safe_load((shipped_dir / "config.yaml").read_text()), (
        "the shipped policy's config.yaml is the config retrain.sh trains"
    )
    hp = cfg["hyperparams"]
    cfg.update(
        total_timesteps=hp["n_steps"] * cfg["n_envs"],
        eval={**cfg["eval"], "every_steps": hp["n_steps"] * cfg["n_envs"], "episodes": 4},
        checkpoint_every_steps=10**9,  # none
    )
    (tmp_path / "c.yaml").write_text(yaml.safe_dump(cfg))
    out = tmp_path / "run"
    cmd = [sys.executable, str(ROOT / "training" / "train.py"), str(tmp_path / "c.yaml"), "--out", str(out)]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr[-3000:]
    seeds = cfg.get("ensemble_seeds", [cfg.get("seed")])
    sys.path.insert(0, str(ROOT / "training"))
    try:
        from pinch_benchmark.policies import Policy

        policy = Policy(str(out / "best"))
        if "ensemble_seeds" in cfg:
            from ensemble import member_config

            shipped = yaml.safe_load((shipped_dir / "config.yaml").read_text())
            for k in seeds:  # the shipped members were trained with the configs retrain.sh gives them
                member = yaml.safe_load((shipped_dir / f"seed{k}" / "config.yaml").read_text())
                assert member == member_config(shipped, k), k
    finally:
        sys.path.remove(str(ROOT / "training"))
    assert policy.learned and policy.name.startswith("ppo+scripted:")
    members = policy._members or [policy]
    assert len(members) == len(seeds)
    for m in members:
        assert type(m._model.policy).__name__ == {"asymmetric": "AsymmetricActorCriticPolicy"}.get(
            cfg.get("policy"), "ActorCriticPolicy"
        )


def test_the_stiffness_sweep_counts_the_per_episode_choice_and_refuses_benchmark_seeds() -> None:
    stiffness = _training_module("stiffness")
    results = {
        300.0: {1: True, 2: False, 3: False},
        600.0: {1: False, 2: True, 3: False},
        1333.0: {1: True, 2: False, 3: False},
    }
    assert stiffness.chosen(results, (300.0,)) == 1 / 3
    assert stiffness.chosen(results, (300.0, 600.0)) == 2 / 3
    assert stiffness.chosen(results, (300.0, 1333.0)) == 1 / 3
    assert stiffness.best_pair(results) == ((300.0, 600.0), 2 / 3)
    script = str(ROOT / "training" / "stiffness.py")
    done = subprocess.run(
        [sys.executable, script, "--tier", "default", "--episodes", "2", "--seed", "300000", "--kcp", "300", "1333"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0] == "scripted on default, seeds 300000–300001" and len(lines) == 5, lines
    assert lines[1].startswith("  kcp 300 N/m: success ") and lines[2].startswith("  kcp 1333 N/m: success ")
    for bad in (["--seed", "899999"], ["--kcp", "300"], ["--episodes", "0"]):
        refused = subprocess.run([sys.executable, script, *bad], capture_output=True, text=True, timeout=120)
        assert refused.returncode == 2 and bad[0] in refused.stderr, refused.stderr


def test_a_training_mixture_is_each_batch_as_seeded_alone_and_its_config_is_checked(tmp_path) -> None:
    """``mix``: the concatenated batches step as each does alone (seeds continuing across them),
    dict observations included; bad mixtures are refused naming the key; the evaluation env
    does not mix."""
    import pytest
    import yaml

    from tendon_env.sb3 import ConcatVecEnv, TendonVecEnv

    train = _training_module("train")
    kw = {"num_threads": 1, "observation_mode": "dict", "max_episode_steps": 30}
    joined = ConcatVecEnv([TendonVecEnv(3, tier="hard", **kw), TendonVecEnv(2, tier="shapes", **kw)])
    alone = [TendonVecEnv(3, tier="hard", **kw), TendonVecEnv(2, tier="shapes", **kw)]
    joined.seed(10), alone[0].seed(10), alone[1].seed(13)
    obs, parts = joined.reset(), [a.reset() for a in alone]
    rng = np.random.default_rng(0)
    for _ in range(70):  # past two time limits: autoresets on both sides
        for k in obs:
            np.testing.assert_array_equal(obs[k], np.concatenate([p[k] for p in parts]))
        act = rng.uniform(-1, 1, (5, 6)).astype(np.float32)
        obs, rew, done, infos = joined.step(act)
        steps = [alone[0].step(act[:3]), alone[1].step(act[3:])]
        parts = [s[0] for s in steps]
        np.testing.assert_array_equal(rew, np.concatenate([s[1] for s in steps]))
        np.testing.assert_array_equal(done, np.concatenate([s[2] for s in steps]))
        assert [i.get("is_success") for i in infos] == [i.get("is_success") for s in steps for i in s[3]]
    assert joined.num_envs == 5 and joined.task_spec.action_len == 6
    cfg = yaml.safe_load((ROOT / "training" / "configs" / "tiny_residual.yaml").read_text())
    for bad in ({"nope": 1}, {"shapes": 0}, {"shapes": cfg["n_envs"]}, ["shapes"]):
        (tmp_path / "c.yaml").write_text(yaml.safe_dump({**cfg, "mix": bad}))
        with pytest.raises(SystemExit, match="mix"):
            train.load_config(tmp_path / "c.yaml")
    cfg["mix"] = {"shapes": 1}
    assert train.make_env(cfg, cfg["n_envs"]).venv.venv.parts[1].num_envs == 1
    assert not hasattr(train.make_env(cfg, 2, deploy=True).venv.venv, "parts")


def test_a_per_component_exploration_needs_the_asymmetric_policy(tmp_path) -> None:
    """``log_std_init`` as one value per action component is the asymmetric policy's; SB3's own
    policies take one number, and a list is refused naming the field (not a torch TypeError)."""
    import pytest
    import yaml

    train = _training_module("train")
    cfg = yaml.safe_load((ROOT / "training" / "configs" / "tiny_residual.yaml").read_text())
    cfg["hyperparams"].setdefault("policy_kwargs", {})["log_std_init"] = [-2.0] * 6
    for policy in ("mlp", "privileged", "asymmetric"):
        (tmp_path / "c.yaml").write_text(yaml.safe_dump({**cfg, "policy": policy}))
        if policy == "asymmetric":
            assert train.load_config(tmp_path / "c.yaml")["policy"] == "asymmetric"
        else:
            with pytest.raises(SystemExit, match="log_std_init.*policy asymmetric"):
                train.load_config(tmp_path / "c.yaml")


def test_the_share_of_the_gap_is_0_at_the_baseline_1_at_the_ceiling_and_its_definition_between() -> None:
    """``gap_share``: (P − B) / (C − B) on the same seeds, 0 for the baseline itself and 1 for the
    ceiling itself (their intervals collapse there), nan where the ceiling is not above the
    baseline; its bootstrap interval is ordered and the same on every call."""
    import math

    from hypothesis import given, settings
    from hypothesis import strategies as st

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "training"))
    from pinch_benchmark.stats import gap_share

    @settings(max_examples=40, deadline=None)
    @given(st.lists(st.tuples(st.booleans(), st.booleans(), st.booleans()), min_size=2, max_size=60))
    def check(outcomes: list[tuple[bool, bool, bool]]) -> None:
        b, p, c = (list(x) for x in zip(*outcomes))
        gap = sum(c) - sum(b)
        share = gap_share(b, p, c, resamples=200)
        assert share[3] == len(outcomes)
        if gap <= 0:
            assert all(math.isnan(x) for x in share[:3])
            return
        assert math.isclose(share[0], (sum(p) - sum(b)) / gap)
        assert share[1] <= share[2] and share == gap_share(b, p, c, resamples=200)
        assert gap_share(b, b, c, resamples=200)[:3] == (0.0, 0.0, 0.0)
        assert gap_share(b, c, c, resamples=200)[:3] == (1.0, 1.0, 1.0)

    check()
