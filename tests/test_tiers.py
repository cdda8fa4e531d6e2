"""The benchmark tiers from Python: registered ids, ``tier=`` with overrides, bad condition
values named in ConfigError, the documented table generated from the Rust tiers, single env ==
vector row and copies on the hardest tier."""

from __future__ import annotations

import pickle
import re
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import tendon_env
from tendon_env import ConfigError
from tendon_env.envs.pinch import TIER_IDS, TIERS, default_config, tier_overrides, tier_table

ROOT = Path(__file__).resolve().parents[1]


def test_the_tiers_are_the_issue_s_list_and_each_is_registered() -> None:
    assert list(TIERS) == [
        "nominal",
        "default",
        "shapes",
        "force_tracking",
        "disturbances",
        "sensing",
        "model_error",
        "hard",
    ]
    for tier, env_id in TIER_IDS.items():
        assert env_id in gym.registry
        env = gym.make(env_id)
        want = {**default_config(), **tier_overrides(tier)}
        assert env.unwrapped.config == want, tier
        # The same task through tier=, with an override on top.
        other = gym.make("tendon_env/Pinch-v1", tier=tier, w_drop=3.0).unwrapped.config
        assert other == {**want, "w_drop": 3.0}
    assert tier_overrides("default") == {}
    assert tendon_env.nominal_conditions() == tier_overrides("nominal")


def test_hard_turns_every_condition_on() -> None:
    hard = tier_overrides("hard")
    for tier in ("shapes", "force_tracking", "disturbances", "sensing", "model_error"):
        for key in tier_overrides(tier):
            assert key in hard, (tier, key)
    assert set(hard["object_shapes"]) == {"box", "cylinder", "sphere", "capsule"}


@pytest.mark.parametrize("tier", ["hard", "sensing"])
def test_gymnasium_check_env_on_tiers(tier: str) -> None:
    check_env(gym.make(TIER_IDS[tier]).unwrapped, skip_render_check=True)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"tier": "impossible"}, "tier"),
        ({"tier": 3}, "tier"),
        ({"object_shapes": ["box", "torus"]}, "object_shapes"),
        ({"object_shapes": ["box", "box"]}, "object_shapes"),
        ({"object_yaw_range_rad": (0.0, 4.0)}, "object_yaw_range_rad"),
        ({"pad_offset_range_m": (-0.02, 0.0)}, "pad_offset_range_m"),
        ({"pad_tilt_range_rad": (0.2, 0.1)}, "pad_tilt_range_rad"),
        ({"pad_friction_range": (0.0, 1.0)}, "pad_friction_range"),
        ({"force_profile_changes": (3, 1)}, "force_profile_changes"),
        ({"force_profile_changes": (0, 50)}, "force_profile_changes"),
        ({"force_profile_ramp_range_s": (0.0, float("nan"))}, "force_profile_ramp_range_s"),
        ({"impulse_rate_hz": -1.0}, "impulse_rate_hz"),
        ({"impulse_range_ns": (0.0, 5.0)}, "impulse_range_ns"),
        ({"pull_range_n": (0.0, float("inf"))}, "pull_range_n"),
        ({"pull_duration_range_s": (-1.0, 0.1)}, "pull_duration_range_s"),
        ({"noise_scale_range": (0.0, 100.0)}, "noise_scale_range"),
        ({"noise_std_q_rad": -0.1}, "noise_std_q_rad"),
        ({"obs_latency_steps": (0, 11)}, "obs_latency_steps"),
        ({"action_latency_steps": (-1, 2)}, "action_latency_steps"),
        ({"plant_routing_radii_scale_range": (0.1, 1.0)}, "plant_routing_radii_scale_range"),
        ({"plant_pretension_scale_range": (1.0, 2.0)}, "plant_pretension_scale_range"),
        ({"tier": "hard", "impulse_rate_hz": "often"}, "impulse_rate_hz"),
    ],
)
def test_invalid_condition_values_raise_config_error_naming_the_field(kwargs: dict, field: str) -> None:
    for make in (lambda: tendon_env.PinchEnv(**kwargs), lambda: tendon_env.make_vec(num_envs=2, **kwargs)):
        with pytest.raises(ConfigError) as err:
            make()
        assert field in str(err.value)


def test_the_readme_tier_table_is_the_generated_one() -> None:
    readme = (ROOT / "README.md").read_text()
    m = re.search(r"<!-- tiers:begin -->\n(.*?)\n<!-- tiers:end -->", readme, re.S)
    assert m, "README lacks the tier table markers"
    assert m.group(1) == tier_table(), "regenerate it: python scripts/update_readme.py"
    assert tier_table() in tendon_env.PinchEnv.__doc__


def test_reset_info_reports_the_drawn_conditions() -> None:
    env = gym.make(TIER_IDS["hard"])
    _, info = env.reset(seed=3)
    c = info["conditions"]
    assert set(c) >= {"force_profile", "impulses", "pulls", "noise_scale", "obs_latency_steps", "action_latency_steps"}
    assert info["scene"]["object"]["shape"] in ("box", "cylinder", "sphere", "capsule")
    layout = env.unwrapped.observation_layout
    obs, *_, step_info = env.step(env.action_space.sample())
    assert {"impulse_ns", "pull_force_n"} <= set(step_info)
    assert obs[layout["target_force"]][0] == np.float32(step_info["target_force_n"])


def test_hard_tier_single_env_equals_vector_row_and_copies_continue() -> None:
    n = 3
    vec = tendon_env.make_vec(num_envs=n, tier="hard", num_threads=2, max_episode_steps=60)
    singles = [gym.make(TIER_IDS["hard"], max_episode_steps=60) for _ in range(n)]
    obs_v, _ = vec.reset(seed=40)
    rng = np.random.default_rng(0)
    # Seeds of a vector reset: env i gets seed + i (Gymnasium's convention).
    obs_s = [e.reset(seed=40 + i)[0] for i, e in enumerate(singles)]
    assert np.array_equal(obs_v, np.stack(obs_s))
    for t in range(50):
        a = rng.uniform(-1, 1, (n, 6)).astype(np.float32)
        ov, rv, *_ = vec.step(a)
        for i, e in enumerate(singles):
            o, r, *_ = e.step(a[i])
            assert np.array_equal(ov[i], o) and rv[i] == r, (t, i)
    # A copy made mid-episode continues like the original (noise, latency and disturbance state).
    env = singles[0].unwrapped
    twin = pickle.loads(pickle.dumps(env))
    for k in range(30):
        a = rng.uniform(-1, 1, 6).astype(np.float32)
        x, y = env.step(a), twin.step(a)
        assert np.array_equal(x[0], y[0]) and x[1] == y[1], k
