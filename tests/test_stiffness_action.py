"""The variable-impedance action (``stiffness_range_n_per_m``): a seventh action component sets the
Cartesian stiffness kcp of eq. (27) log-uniformly over the range; the spec's map and its inverse
agree, the scripted grasp and the residual policy set and correct it, the env passes Gymnasium's
checker, bad values are refused naming them, and without a range nothing changes."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml
from gymnasium.utils.env_checker import check_env
from hypothesis import given, settings
from hypothesis import strategies as st

import tendon_env
from tendon_env.residual import Residual, ResidualVecEnv
from tendon_env.sb3 import TendonVecEnv
from tendon_env.scripted import ScriptedPinch, spec_of_env_kwargs

RANGE = [150.0, 3000.0]


@settings(max_examples=40, deadline=None)
@given(kcp=st.floats(1.0, 1e5), f_z=st.floats(-8, 2))
def test_the_stiffness_map_and_its_inverse_agree_within_the_range_and_clip_outside(kcp: float, f_z: float) -> None:
    spec = tendon_env.PinchSpec({"stiffness_range_n_per_m": RANGE})
    a = spec.action_of([0.047, 0.0, -0.08], [0.0, 0.0, f_z], kcp)
    assert a.shape == (7,) and -1.0 <= a[6] <= 1.0
    want = min(max(kcp, RANGE[0]), RANGE[1])
    assert spec.stiffness_of(a) == pytest.approx(want, rel=1e-9)
    assert spec.targets_of(a)[8] == pytest.approx(min(max(f_z, -8.0), 2.0), abs=1e-9), "f_d is unchanged"


def test_the_mapping_is_log_uniform_and_none_means_the_nominal_stiffness() -> None:
    spec = tendon_env.PinchSpec({"stiffness_range_n_per_m": RANGE})
    k = spec.stiffness_of(np.array([[0, 0, 0, 0, 0, 0, -1.0], [0, 0, 0, 0, 0, 0, 0.0], [0, 0, 0, 0, 0, 0, 1.0]]))
    np.testing.assert_allclose(k, [150.0, np.sqrt(150.0 * 3000.0), 3000.0], rtol=1e-12)
    nominal = spec.action_of([0.047, 0.0, -0.08], [0.0, 0.0, -3.0])
    assert spec.stiffness_of(nominal) == pytest.approx(spec.nominal_stiffness_n_per_m) == pytest.approx(1333.0)
    plain = tendon_env.PinchSpec()
    assert (plain.action_len, plain.stiffness_range_n_per_m) == (6, None)
    assert plain.action_of([0.047, 0.0, -0.08], [0.0, 0.0, -3.0], 600.0).shape == (6,), "ignored without a range"


def test_the_env_passes_gymnasiums_checker_and_observes_its_seven_components() -> None:
    env = gym.make("tendon_env/Pinch-v1", stiffness_range_n_per_m=RANGE)
    check_env(env.unwrapped, skip_render_check=True)
    assert env.action_space.shape == (7,)
    obs, _ = env.reset(seed=4)
    layout = env.unwrapped.observation_layout
    assert layout["previous_action"].stop - layout["previous_action"].start == 7
    a = np.array([0.1, 0.0, -0.5, 0.0, 0.0, 0.2, -0.8], np.float32)
    obs, *_ = env.step(a)
    np.testing.assert_array_equal(obs[layout["previous_action"]], a)


def test_the_scripted_grasp_sets_its_stiffness_and_a_zero_residual_is_it_bit_for_bit() -> None:
    kwargs = {"num_threads": 1, "tier": "hard", "stiffness_range_n_per_m": RANGE}
    base, res = TendonVecEnv(2, **kwargs), ResidualVecEnv(TendonVecEnv(2, **kwargs), stiffness_n_per_m=600.0)
    base.seed(5)
    res.seed(5)
    scripted = ScriptedPinch(base, stiffness_n_per_m=600.0)
    obs, aug = base.reset(), res.reset()
    assert res.observation_layout["base_action"].stop - res.observation_layout["base_action"].start == 7
    state, starts = None, np.ones(2, bool)
    for _ in range(60):
        action, state = scripted.predict(obs, state, starts)
        assert action.shape == (2, 7)
        np.testing.assert_allclose(scripted.spec.stiffness_of(action), 600.0, rtol=1e-6)
        assert np.array_equal(aug[:, res.observation_layout["base_action"]], action)
        obs, rewards, starts, _ = base.step(action)
        aug, rewards_r, _, _ = res.step(np.zeros((2, 7), np.float32))
        assert np.array_equal(rewards, rewards_r)
    # A residual on the stiffness component alone moves kcp by up to (hi/lo)^(scale/2) either way.
    held = {"phase": np.ones(2), "base_action": action, "residual": np.zeros((2, 7), np.float32)}
    soft = res.residual.act(np.array([[0, 0, 0, 0, 0, 0, -1.0]] * 2, np.float32), held)
    np.testing.assert_allclose(scripted.spec.stiffness_of(soft), 600.0 / 20.0 ** (res.residual.scale[6] / 2), rtol=1e-5)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"stiffness_range_n_per_m": [3000.0, 150.0]}, "stiffness_range_n_per_m"),
        ({"stiffness_range_n_per_m": [0.0, 150.0]}, "stiffness_range_n_per_m"),
        ({"stiffness_range_n_per_m": [150.0, float("nan")]}, "stiffness_range_n_per_m"),
    ],
)
def test_bad_ranges_are_refused_naming_the_field(kwargs: dict, field: str) -> None:
    with pytest.raises(ValueError, match=field):
        gym.make("tendon_env/Pinch-v1", **kwargs)


@pytest.mark.parametrize("bad", [0.0, -5.0, float("nan"), float("inf"), "soft"])
def test_bad_scripted_stiffnesses_are_refused(bad: object) -> None:
    with pytest.raises(ValueError, match="stiffness_n_per_m"):
        ScriptedPinch(stiffness_n_per_m=bad)  # type: ignore[arg-type]
    if isinstance(bad, float):
        with pytest.raises(ValueError, match="stiffness_n_per_m"):
            tendon_env.PinchSpec({"stiffness_range_n_per_m": RANGE}).action_of([0.047, 0, -0.08], [0, 0, -3.0], bad)


def test_a_training_configs_env_kwargs_give_the_action_map_a_residual_is_checked_against() -> None:
    kwargs = {"tier": "hard", "w_force": 3.0, "stiffness_range_n_per_m": RANGE}
    assert spec_of_env_kwargs(kwargs).action_len == 7 and spec_of_env_kwargs(None).action_len == 6
    scale = [0.5] * 6 + [2.0]
    assert Residual(spec_of_env_kwargs(kwargs), scale=scale).scale[6] == 2.0
    with pytest.raises(ValueError, match="scale must be a number or 6 numbers"):
        Residual(spec_of_env_kwargs({"tier": "hard"}), scale=scale)


def test_a_residual_on_the_stiffness_action_trains_and_runs_in_the_benchmarks_runner(tmp_path) -> None:
    root = Path(__file__).resolve().parents[1]
    cfg = yaml.safe_load((root / "training" / "configs" / "tiny_residual.yaml").read_text())
    cfg["env_kwargs"]["stiffness_range_n_per_m"] = RANGE
    cfg["residual"].update(scale=[0.2] * 6 + [1.0], stiffness_n_per_m=600.0)
    (tmp_path / "cfg.yaml").write_text(yaml.safe_dump(cfg))
    cmd = [
        sys.executable,
        str(root / "training" / "train.py"),
        str(tmp_path / "cfg.yaml"),
        "--out",
        str(tmp_path / "run"),
    ]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-3000:]
    sys.path.insert(0, str(root / "training"))
    try:
        from pinch_benchmark.policies import Policy
        from pinch_benchmark.runner import NoProgress, run_policy

        policy = Policy(str(tmp_path / "run" / "best"))
        assert policy._residual.action_len == 7 and policy._residual.base.stiffness_n_per_m == 600.0
        # It carries its action options: the runner makes its env with them, unasked.
        assert policy.env_kwargs == {"stiffness_range_n_per_m": RANGE}
        episodes = run_policy(policy, [500000, 500001], 2, NoProgress(), "hard", 1)
        assert sorted(e.seed for e in episodes) == [500000, 500001]
        # A benchmark on another action refuses it, naming the flag.
        for other in ({}, {"stiffness_range_n_per_m": [150.0, 2000.0]}):
            with pytest.raises(SystemExit, match="--stiffness-range"):
                Policy(str(tmp_path / "run" / "best"), env_kwargs=other)
    finally:
        sys.path.remove(str(root / "training"))


def test_the_benchmarks_hand_written_grasps_hold_a_fixed_stiffness_and_random_draws_seven() -> None:
    root = Path(__file__).resolve().parents[1]
    sys.path.insert(0, str(root / "training"))
    try:
        from pinch_benchmark.cli import parse_args
        from pinch_benchmark.policies import Policy
        from pinch_benchmark.runner import NoProgress, run_policy

        env = {"stiffness_range_n_per_m": RANGE}
        spec = tendon_env.PinchSpec(env)
        vec = tendon_env.make_vec(num_envs=2, **env)
        obs, _ = vec.reset(seed=7)
        for name, kcp in (("scripted", 1333.0), ("scripted@600", 600.0), ("scripted@150", 150.0)):
            policy = Policy(name, env_kwargs=env)
            action, _ = policy.act(obs, None, np.ones(2, bool), np.array([7, 8]))
            assert action.shape == (2, 7)
            np.testing.assert_allclose(spec.stiffness_of(action), kcp, rtol=1e-5)
        assert Policy("scripted@600", env_kwargs=env).name == "scripted (600 N/m)"
        assert Policy("oracle@600", env_kwargs=env).name == "oracle:PrivilegedPinch (600 N/m)"
        rows = run_policy(Policy("random", env_kwargs=env), [3], 1, NoProgress(), "default", 1)
        assert len(rows) == 1 and Policy("random", env_kwargs=env)._action_len == 7
        for bad, match in (
            ("scripted@600", "needs the env's stiffness action"),
            ("scripted@soft", "must be a number"),
            ("oracle@5000", "outside the stiffness range"),
        ):
            with pytest.raises(SystemExit, match=match):
                Policy(bad, env_kwargs={} if bad == "scripted@600" else env)
        for bad_range in (["0", "100"], ["3000", "150"], ["nan", "100"]):
            with pytest.raises(SystemExit):
                parse_args(["--policy", "scripted", "--stiffness-range", *bad_range])
    finally:
        sys.path.remove(str(root / "training"))


def test_the_viewer_records_a_grasp_at_a_fixed_stiffness_and_refuses_it_without_the_action(tmp_path, capsys) -> None:
    """``training/view.py --stiffness-range`` records what the benchmark runs as ``scripted@K`` (the
    same outcome as the benchmark runner's episode of that seed); a K without the action, or a bad
    range, is refused."""
    root = Path(__file__).resolve().parents[1]
    sys.path.insert(0, str(root / "training"))
    try:
        import view

        from pinch_benchmark.policies import Policy
        from pinch_benchmark.runner import NoProgress, run_policy

        out = tmp_path / "ep.rrd"
        view.main(["--policy", "scripted@600", "--stiffness-range", *map(str, RANGE), "--seed", "4", "--out", str(out)])
        printed = capsys.readouterr().out
        assert out.stat().st_size > 0 and "scripted (600 N/m) on default, seed 4: success" in printed
        ran = run_policy(
            Policy("scripted@600", env_kwargs={"stiffness_range_n_per_m": RANGE}), [4], 1, NoProgress(), "default", 1
        )
        assert ran[0].success
        with pytest.raises(SystemExit, match="--stiffness-range"):
            view.main(["--policy", "scripted@600", "--out", str(tmp_path / "no.rrd")])
        with pytest.raises(SystemExit):
            view.main(["--policy", "scripted", "--stiffness-range", "3000", "150"])
    finally:
        sys.path.remove(str(root / "training"))
        sys.modules.pop("view", None)
