"""Gymnasium and SB3 contracts of every registered environment."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env

import tendon_env
from tendon_env import ConfigError

ENV_CASES = [
    ("tendon_env/Pinch-v1", {}),
    ("tendon_env/FingerJoint-v0", {}),
    ("tendon_env/FingerJoint-v0", {"plant": "paper_free", "controller": "torque"}),
    ("tendon_env/FingerCartesian-v0", {}),
    (
        "tendon_env/FingerCartesian-v0",
        {"plant": "paper_clamped", "controller": "position_contact", "action_scale": "si"},
    ),
]
IDS = [f"{i}-{k}" for i, k in ENV_CASES]


@pytest.mark.parametrize(("env_id", "kwargs"), ENV_CASES, ids=IDS)
def test_gymnasium_check_env(env_id: str, kwargs: dict) -> None:
    env = gym.make(env_id, **kwargs)
    if kwargs.get("action_scale") == "si":
        # The one expected warning: raw SI targets are not a symmetric [-1, 1] action space.
        with pytest.warns(UserWarning, match="symmetric and normalized"):
            gym_check_env(env.unwrapped)
    else:
        gym_check_env(env.unwrapped)
    env.close()


@pytest.mark.parametrize(("env_id", "kwargs"), ENV_CASES, ids=IDS)
def test_sb3_check_env(env_id: str, kwargs: dict) -> None:
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = gym.make(env_id, **kwargs)
    if kwargs.get("action_scale") == "si":
        # SB3 wants a symmetric [-1, 1] action space; SI targets are for research only.
        with pytest.warns(UserWarning, match="symmetric and normalized"):
            sb3_check_env(env.unwrapped, warn=True)
    else:
        sb3_check_env(env.unwrapped, warn=True)
    env.close()


def _rollout(env: gym.Env, seed: int, steps: int, action_seed: int = 0) -> list:
    obs, info = env.reset(seed=seed)
    rng = np.random.default_rng(action_seed)
    out = [(obs, info)]
    for _ in range(steps):
        a = rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
        obs, r, term, trunc, info = env.step(a)
        out.append((obs, r, term, trunc, info))
        if term or trunc:
            obs, info = env.reset()
            out.append((obs, info))
    return out


def _equal(a, b) -> bool:
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_equal(a[k], b[k]) for k in a)
    if isinstance(a, (tuple, list)):
        return len(a) == len(b) and all(_equal(x, y) for x, y in zip(a, b))
    if isinstance(a, np.ndarray):
        return a.dtype == b.dtype and np.array_equal(a, b)
    return a == b


@pytest.mark.parametrize(("env_id", "kwargs"), ENV_CASES[:4], ids=IDS[:4])
def test_same_seed_same_trajectory_for_300_steps(env_id: str, kwargs: dict) -> None:
    a, b = gym.make(env_id, **kwargs), gym.make(env_id, **kwargs)
    ra, rb = _rollout(a, 7, 300), _rollout(b, 7, 300)
    assert _equal(ra, rb)


def test_different_seeds_give_different_initial_states() -> None:
    env = gym.make("tendon_env/Pinch-v1")
    o1, i1 = env.reset(seed=1)
    o2, i2 = env.reset(seed=2)
    assert i1["scene"] != i2["scene"]
    assert not np.array_equal(o1, o2)


def test_reward_is_the_sum_of_its_terms_and_arrays_are_fresh() -> None:
    env = gym.make("tendon_env/Pinch-v1")
    obs0, _ = env.reset(seed=3)
    prev = obs0
    for _ in range(120):
        obs, r, term, trunc, info = env.step(env.action_space.sample())
        terms = [v for k, v in info.items() if k.startswith("reward_")]
        assert len(terms) == 7  # approach, force, hold, saturation, excess_force, drop, in_band
        assert r == pytest.approx(sum(terms), abs=1e-12)
        assert isinstance(r, float) and isinstance(term, bool) and isinstance(trunc, bool)
        assert not np.shares_memory(obs, prev)
        prev = obs
        if term or trunc:
            break
    research = gym.make("tendon_env/FingerJoint-v0", plant="paper_free")
    research.reset(seed=0)
    _, _, _, _, i1 = research.step(research.action_space.sample())
    _, _, _, _, i2 = research.step(research.action_space.sample())
    assert not np.shares_memory(i1["tick_q"], i2["tick_q"])


def test_every_observation_component_varies_over_a_random_rollout() -> None:
    env = gym.make("tendon_env/Pinch-v1")
    obs = np.array([o[0] for o in _rollout(env, 11, 600)])
    spread = obs.max(axis=0) - obs.min(axis=0)
    assert (spread > 0).all(), f"constant entries: {np.flatnonzero(spread == 0).tolist()}"


BAD_ACTIONS = [
    (lambda n: np.full(n, np.nan), ValueError, "non-finite entries at \\[0, 1, 2, 3, 4, 5"),
    (lambda n: np.array([0, 0, np.inf] + [0] * (n - 3)), ValueError, "non-finite entries at \\[2\\]"),
    (lambda n: np.zeros(n - 1), ValueError, "shape \\(\\d,\\)"),
    (lambda n: np.zeros((1, n)), ValueError, "shape \\(\\d,\\)"),
    (lambda n: np.zeros(n, dtype=complex), TypeError, "real-valued"),
    (lambda n: np.array(["a"] * n), TypeError, "real-valued"),
    (lambda n: np.array([object()] * n), TypeError, "real-valued"),
]


@pytest.mark.parametrize(("action", "exc", "match"), BAD_ACTIONS)
@pytest.mark.parametrize(
    "env_id", ["tendon_env/Pinch-v1", "tendon_env/FingerJoint-v0", "tendon_env/FingerCartesian-v0"]
)
def test_bad_actions_raise_and_the_env_keeps_working(env_id, action, exc, match) -> None:
    env = gym.make(env_id).unwrapped
    env.reset(seed=0)
    n = env.action_space.shape[0]
    readouts = env.task.readouts if env_id.endswith("Pinch-v1") else env.sim.readouts
    before = readouts()
    with pytest.raises(exc, match=match):
        env.step(action(n))
    assert np.array_equal(before, readouts()), "a rejected action changed nothing"
    obs, *_ = env.step(np.zeros(n))
    assert np.isfinite(obs).all()


def test_lists_integers_and_float64_actions_are_accepted() -> None:
    env = gym.make("tendon_env/Pinch-v1").unwrapped
    env.reset(seed=0)
    for a in (
        [0, 0, 0, 0, 0, 0],
        np.zeros(6, dtype=np.int64),
        np.zeros(6, dtype=np.float64),
        np.zeros(6, dtype=np.float16),
    ):
        env.step(a)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"bogus": 1}, "bogus"),
        ({"controller": "pid"}, "controller"),
        ({"object_shape": "torus"}, "object_shape"),
        ({"target_force_range_n": (5.0, 2.0)}, "target_force_range_n"),
        ({"w_force": -1.0}, "w_force"),
        ({"w_force": float("nan")}, "w_force"),
        ({"render_mode": "depth_array"}, "render_mode"),
        ({"sim_params": {"timing": {"ticks_per_step": 0}}}, "timing.ticks_per_step"),
        ({"sim_params": {"scene": {"gravity": [0, 0, 0]}}}, None),
    ],
)
def test_invalid_kwargs_raise_config_error_naming_them(kwargs, field) -> None:
    with pytest.raises(ConfigError) as err:
        tendon_env.PinchEnv(**kwargs)
    if field is not None:
        assert field in str(err.value)
    assert isinstance(err.value, ValueError)


def test_gym_make_passes_unknown_kwargs_to_the_check() -> None:
    with pytest.raises(ConfigError, match="bogus"):
        gym.make("tendon_env/Pinch-v1", bogus=1)


def test_research_kwargs_are_checked() -> None:
    with pytest.raises(ConfigError, match="plant"):
        gym.make("tendon_env/FingerJoint-v0", plant="mujoco")
    with pytest.raises(ConfigError, match="controller"):
        gym.make("tendon_env/FingerJoint-v0", controller="transpose")  # a Cartesian law
    with pytest.raises(ConfigError, match="action_scale"):
        gym.make("tendon_env/FingerCartesian-v0", action_scale="raw")
    with pytest.raises(ConfigError, match="render_mode"):
        gym.make("tendon_env/FingerCartesian-v0", plant="paper_free", render_mode="rgb_array")


def test_reset_options_fix_the_episode_and_bad_ones_raise() -> None:
    env = gym.make("tendon_env/Pinch-v1")
    _, info = env.reset(
        seed=0, options={"object_size_m": 0.011, "target_force_n": 3.5, "object_offset_m": (0.001, -0.002)}
    )
    assert info["scene"]["object"]["size_m"] == 0.011
    assert list(info["scene"]["object"]["offset_m"]) == [0.001, -0.002]
    assert info["target_force_n"] == 3.5
    with pytest.raises(ConfigError, match="object_colour"):
        env.reset(options={"object_colour": "red"})
    with pytest.raises(ConfigError, match="object_size_m"):
        env.reset(options={"object_size_m": -1.0})
    with pytest.raises(ConfigError, match="object_offset_m"):
        env.reset(options={"object_offset_m": 0.001})
    env.reset(seed=1)
    env.step(env.action_space.sample())


def test_render_returns_the_rust_frame() -> None:
    env = gym.make("tendon_env/Pinch-v1", render_mode="rgb_array", render_width=96, render_height=64)
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (64, 96, 3) and frame.dtype == np.uint8
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 10


def test_record_video_writes_a_file(tmp_path) -> None:
    from gymnasium.wrappers import RecordVideo

    folder = tmp_path / "videos"
    env = RecordVideo(
        gym.make("tendon_env/Pinch-v1", render_mode="rgb_array", render_width=64, render_height=64),
        str(folder),
        episode_trigger=lambda e: e == 0,
        disable_logger=True,
    )
    env.reset(seed=0)
    for _ in range(30):
        env.step(env.action_space.sample())
    env.close()
    videos = list(folder.glob("*.mp4"))
    assert videos and videos[0].stat().st_size > 1000


def test_diverging_simulation_raises_simulation_error() -> None:
    env = gym.make(
        "tendon_env/FingerJoint-v0",
        controller="torque",
        sim_params={
            "core": {"actuation": {"spring": {"stiffness_n_per_m": 2e9}}},
            "scene": {"link_masses_kg": [0.0005, 0.001, 0.001, 0.001]},
        },
    )
    env.reset(seed=0)
    with pytest.raises(tendon_env.SimulationError) as err:
        for _ in range(50):
            env.step(np.ones(8, dtype=np.float32) * 0.5)
    assert err.value.tick >= 0 and err.value.quantity
    assert isinstance(err.value, Exception)  # not a BaseException-only PanicException
    obs, _ = env.reset(seed=0)  # a reset recovers a valid state
    assert np.isfinite(obs).all()
