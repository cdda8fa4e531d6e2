"""Residual policies on the scripted grasp (tendon_env.residual): a zero residual is the scripted
grasp bit for bit, the residual moves the action by at most its scale, the agent sees the
base's action and phase, the residual's low-pass filter, bad arguments are refused, and
train.py → benchmark.py runs one."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tendon_env.residual import Residual, ResidualVecEnv, residual_kwargs
from tendon_env.sb3 import TendonVecEnv
from tendon_env.scripted import ScriptedPinch

ROOT = Path(__file__).resolve().parents[1]


def test_a_zero_residual_is_the_scripted_grasp_bit_for_bit_across_resets() -> None:
    n, steps = 3, 300  # past the 250-step episodes: autoresets included
    base, res = TendonVecEnv(n, num_threads=1, tier="hard"), ResidualVecEnv(TendonVecEnv(n, num_threads=1, tier="hard"))
    base.seed(11)
    res.seed(11)
    scripted = ScriptedPinch(base)
    obs, aug = base.reset(), res.reset()
    state, starts, done_seen = None, np.ones(n, bool), 0
    width = obs.shape[1]
    for _ in range(steps):
        action, state = scripted.predict(obs, state, starts)
        assert np.array_equal(aug[:, :width], obs)
        assert np.array_equal(aug[:, res.observation_layout["base_action"]], action)
        assert np.array_equal(aug[:, res.observation_layout["base_hold"].start], state["phase"])
        obs, rewards, starts, infos = base.step(action)
        aug, rewards_r, dones_r, infos_r = res.step(np.zeros((n, 6), np.float32))
        assert np.array_equal(rewards, rewards_r) and np.array_equal(starts, dones_r)
        for i in np.flatnonzero(starts):
            done_seen += 1
            assert infos_r[i]["is_success"] == infos[i]["is_success"]
            last = infos_r[i]["terminal_observation"]
            assert last.shape == res.observation_space.shape
            assert np.array_equal(last[:width], infos[i]["terminal_observation"])
    assert done_seen >= n


def test_the_layout_and_space_append_the_base_action_and_phase() -> None:
    env = ResidualVecEnv(TendonVecEnv(2, num_threads=1, tier="sensing"))
    inner = env.venv.observation_space.shape[0]
    assert env.observation_space.shape == (inner + 7,)
    layout = env.observation_layout
    assert list(layout)[-2:] == ["base_action", "base_hold"]
    assert layout["base_action"] == slice(inner, inner + 6) and layout["base_hold"] == slice(inner + 6, inner + 7)
    obs = env.reset()
    for _ in range(30):
        assert all(env.observation_space.contains(o) for o in obs)
        obs, *_ = env.step(np.zeros((2, 6), np.float32))


@settings(max_examples=50, deadline=None)
@given(
    base=st.lists(st.floats(-1, 1), min_size=6, max_size=6),
    residual=st.lists(st.floats(-3, 3), min_size=6, max_size=6),
    scale=st.floats(0.01, 2.0),
)
def test_the_residual_moves_each_component_by_at_most_its_scale(base, residual, scale) -> None:
    r = Residual(scale=scale)
    state = {"base_action": np.array([base], np.float32)}
    action = r.act(np.array([residual], np.float32), state)[0]
    b = np.float32(base)
    assert np.all(action >= -1) and np.all(action <= 1)
    assert np.all(np.abs(action - b) <= np.float32(scale) * (1 + 1e-6) + 1e-6)
    expected = np.clip(b + np.float32(scale) * np.clip(np.float32(residual), -1, 1), -1, 1)
    np.testing.assert_array_equal(action, expected)


def test_a_hold_only_residual_leaves_the_approach_to_the_scripted_grasp() -> None:
    r = Residual(scale=0.5, during="hold")
    state = {"base_action": np.zeros((2, 6), np.float32), "phase": np.array([0, 1])}
    action = r.act(np.ones((2, 6), np.float32), state)
    np.testing.assert_array_equal(action[0], np.zeros(6))  # approaching: the base's action
    np.testing.assert_array_equal(action[1], np.full(6, 0.5, np.float32))  # holding: corrected
    with pytest.raises(ValueError, match="during"):
        Residual(during="approach")


@settings(max_examples=30, deadline=None)
@given(beta=st.floats(0.0, 0.99), r=st.floats(-1, 1), steps=st.integers(1, 30))
def test_smoothing_is_a_first_order_low_pass_reset_at_each_episode_start(beta, r, steps) -> None:
    """A constant residual r from an episode's start reaches (1 − βᵏ)·r after k steps."""
    res = Residual(scale=0.5, smoothing=beta)
    state = {
        "base_action": np.zeros((1, 6), np.float32),
        "phase": np.ones(1, np.int64),
        "residual": np.full((1, 6), 0.7, np.float32),
    }
    state["residual"][np.array([True])] = 0.0  # what observe() does at a start
    for _ in range(steps):
        action = res.act(np.full((1, 6), r, np.float32), state)
    expected = 0.5 * (1 - beta**steps) * r
    np.testing.assert_allclose(action[0], np.full(6, expected), atol=1e-5)


def test_observe_resets_the_filter_of_the_envs_that_start() -> None:
    env = TendonVecEnv(2, num_threads=1)
    obs = env.reset()
    res = Residual(env, scale=0.5, smoothing=0.5)
    _, state = res.observe(obs, None, np.ones(2, bool))
    res.act(np.ones((2, 6), np.float32), state)
    assert np.all(state["residual"] == 0.5)
    _, state = res.observe(obs, state, np.array([True, False]))
    assert np.all(state["residual"][0] == 0.0) and np.all(state["residual"][1] == 0.5)


@settings(max_examples=30, deadline=None)
@given(alpha=st.floats(0.01, 1.0), level=st.floats(-5, 5), steps=st.integers(1, 30))
def test_the_observation_filter_is_a_first_order_low_pass_reset_at_each_episode_start(alpha, level, steps) -> None:
    """From an episode's start at o₀, a constant observation o reaches o − (1 − α)ᵏ·(o − o₀) after k
    steps; the base action and phase the agent sees are not filtered."""
    res = Residual(scale=0.5, obs_filter=alpha)
    width = max(s.stop for s in res.base.layout.values())
    o0, o = np.zeros((1, width), np.float32), np.full((1, width), level, np.float32)
    aug, state = res.observe(o0, None, np.ones(1, bool))
    np.testing.assert_array_equal(aug[:, :width], o0)
    for _ in range(steps):
        aug, state = res.observe(o, state, np.zeros(1, bool))
        assert np.array_equal(aug[:, width : width + 6], state["base_action"])
    np.testing.assert_allclose(aug[0, :width], level * (1 - (1 - alpha) ** steps), rtol=1e-4, atol=1e-5)
    aug, state = res.observe(o0, state, np.ones(1, bool))  # a new episode starts at its own observation
    np.testing.assert_array_equal(aug[:, :width], o0)


def test_a_zero_residual_with_filtered_observations_is_still_the_scripted_grasp() -> None:
    """The base reads the raw observation whatever the agent sees."""
    n = 2
    base, res = (
        TendonVecEnv(n, num_threads=1, tier="sensing"),
        ResidualVecEnv(TendonVecEnv(n, num_threads=1, tier="sensing"), obs_filter=0.3),
    )
    base.seed(5)
    res.seed(5)
    scripted = ScriptedPinch(base)
    obs, aug = base.reset(), res.reset()
    state, starts, width, differs = None, np.ones(n, bool), obs.shape[1], False
    for _ in range(120):
        action, state = scripted.predict(obs, state, starts)
        assert np.array_equal(aug[:, res.observation_layout["base_action"]], action)
        differs |= not np.array_equal(aug[:, :width], obs)
        obs, rewards, starts, _ = base.step(action)
        aug, rewards_r, _, _ = res.step(np.zeros((n, 6), np.float32))
        assert np.array_equal(rewards, rewards_r)
    assert differs  # the agent did see filtered observations


@settings(max_examples=30, deadline=None)
@given(
    k=st.integers(2, 6),
    starts=st.lists(st.booleans(), min_size=1, max_size=12),
    seed=st.integers(0, 2**16),
)
def test_history_shows_the_last_k_frames_newest_first_restarting_with_each_episode(k, starts, seed) -> None:
    """Frame j at step t is the single-frame observation of step t − j, or the episode's first one
    where the episode is younger than j steps; with history 1 it is the single frame itself."""
    one, hist = Residual(scale=0.5), Residual(scale=0.5, history=k)
    width = max(s.stop for s in one.base.layout.values())
    rng = np.random.default_rng(seed)
    s1 = sk = None
    frames: list[np.ndarray] = []  # the single-frame observations of the current episode
    for t, start in enumerate([True, *starts]):
        o = rng.normal(0, 1, (1, width)).astype(np.float32)
        a1, s1 = one.observe(o, s1, np.array([start]))
        ak, sk = hist.observe(o, sk, np.array([start]))
        frames = [a1[0]] if start else [*frames, a1[0]]
        assert ak.shape == (1, k * a1.shape[1])
        want = [frames[max(len(frames) - 1 - j, 0)] for j in range(k)]
        np.testing.assert_array_equal(ak[0], np.concatenate(want), err_msg=f"step {t}")


def test_the_history_space_and_layout_repeat_the_frame() -> None:
    env = ResidualVecEnv(TendonVecEnv(2, num_threads=1, tier="sensing"), history=3)
    frame = ResidualVecEnv(TendonVecEnv(2, num_threads=1, tier="sensing")).observation_space
    assert env.observation_space.shape == (3 * frame.shape[0],)
    np.testing.assert_array_equal(env.observation_space.low, np.tile(frame.low, 3))
    assert env.observation_layout["history"] == slice(frame.shape[0], 3 * frame.shape[0])
    obs = env.reset()
    for _ in range(5):
        assert all(env.observation_space.contains(o) for o in obs)
        obs, *_ = env.step(np.zeros((2, 6), np.float32))


@pytest.mark.parametrize("history", [0, -1, 1.5, True, "3"])
def test_bad_histories_are_refused(history) -> None:
    with pytest.raises(ValueError, match="residual history"):
        Residual(history=history)


@pytest.mark.parametrize("obs_filter", [0.0, -0.5, 1.5, float("nan"), "x"])
def test_bad_observation_filters_are_refused(obs_filter) -> None:
    with pytest.raises(ValueError, match="obs_filter"):
        Residual(obs_filter=obs_filter)


@pytest.mark.parametrize("smoothing", [-0.1, 1.0, float("nan"), "high"])
def test_bad_smoothing_is_refused(smoothing) -> None:
    with pytest.raises(ValueError, match="smoothing"):
        Residual(smoothing=smoothing)


@pytest.mark.parametrize("scale", [0.0, -0.1, 2.5, float("nan"), [0.1, 0.2], "big"])
def test_bad_scales_are_refused_naming_the_scale(scale) -> None:
    with pytest.raises(ValueError, match="residual scale"):
        Residual(scale=scale)


def test_stepping_before_reset_is_an_error() -> None:
    env = ResidualVecEnv(TendonVecEnv(1, num_threads=1))
    with pytest.raises(RuntimeError, match="reset"):
        env.step_async(np.zeros((1, 6), np.float32))


def test_train_a_residual_policy_and_benchmark_it(tmp_path) -> None:
    out = tmp_path / "res"
    cmd = [
        sys.executable,
        str(ROOT / "training" / "train.py"),
        str(ROOT / "training" / "configs" / "tiny_residual.yaml"),
        "--out",
        str(out),
    ]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0 and "trained 1024 steps" in done.stdout, done.stdout + done.stderr[-3000:]
    bench = tmp_path / "bench"
    cmd = [
        sys.executable,
        str(ROOT / "training" / "benchmark.py"),
        "--policy",
        str(out / "best"),
        "--episodes",
        "2",
        "--n-envs",
        "2",
        "--tier",
        "hard",
        "--no-media",
        "--no-random",
        "--out",
        str(bench),
    ]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    assert [
        line.startswith("| ppo+scripted:res |") for line in (bench / "benchmark.md").read_text().splitlines()
    ].count(True) == 1
    sys.path.insert(0, str(ROOT / "training"))
    try:
        from benchmark import Policy

        deployed = Policy(str(out / "best"))
        assert deployed._residual.smoothing == 0.9  # the benchmark deploys behind deploy_smoothing
        assert deployed._residual.history == 3 and deployed._asymmetric  # the tiny config's memory and critic
    finally:
        sys.path.remove(str(ROOT / "training"))


def test_train_rejects_a_malformed_residual(tmp_path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        (ROOT / "training" / "configs" / "tiny_residual.yaml")
        .read_text()
        .replace("residual: {scale: 0.2,", "residual: {scal: 0.2,")
    )
    done = subprocess.run(
        [sys.executable, str(ROOT / "training" / "train.py"), str(bad), "--out", str(tmp_path / "o")],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode != 0 and "residual" in done.stderr


def test_deployment_smoothing_replaces_the_training_one_only_when_deployed() -> None:
    cfg = {"scale": 0.3, "during": "hold", "smoothing": 0.8, "deploy_smoothing": 0.95}
    assert residual_kwargs(cfg, deploy=False) == {"scale": 0.3, "during": "hold", "smoothing": 0.8}
    assert residual_kwargs(cfg, deploy=True) == {"scale": 0.3, "during": "hold", "smoothing": 0.95}
    assert residual_kwargs({"scale": 0.3, "smoothing": 0.8}, deploy=True) == {"scale": 0.3, "smoothing": 0.8}
    with pytest.raises(ValueError, match="smooth"):
        residual_kwargs({"smooth": 0.8}, deploy=True)


@pytest.mark.parametrize("bad", ["deploy_smoothing: 1.5", "obs_filter: 0", "during: always"])
def test_train_rejects_bad_residual_values_naming_them(tmp_path, bad) -> None:
    cfg = tmp_path / "bad.yaml"
    cfg.write_text(
        (ROOT / "training" / "configs" / "tiny_residual.yaml").read_text().replace("deploy_smoothing: 0.9", bad)
    )
    done = subprocess.run(
        [sys.executable, str(ROOT / "training" / "train.py"), str(cfg), "--out", str(tmp_path / "o")],
        capture_output=True,
        text=True,
        timeout=600,
    )
    name = bad.split(":")[0]
    assert done.returncode != 0 and name in done.stderr and "Traceback" not in done.stderr, done.stderr[-2000:]
