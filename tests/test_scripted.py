"""The scripted pinch (tendon_env.scripted) succeeds on nominal and randomised episodes, on single
and vector envs alike."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import tendon_env
from tendon_env.scripted import ScriptedPinch

NOMINAL = {**tendon_env.nominal_conditions(), "target_force_range_n": (3.0, 3.0)}


def test_nominal_conditions_are_the_scene_defaults() -> None:
    env = gym.make("tendon_env/Pinch-v1", **tendon_env.nominal_conditions())
    _, info = env.reset(seed=3)
    obj = info["scene"]["object"]
    assert (obj["size_m"], obj["mass_kg"], obj["friction"], list(obj["offset_m"])) == (0.012, 0.03, 0.8, [0.0, 0.0])
    assert info["scene"]["tendon_stiffness_scale"] == 1.0
    assert 2.0 <= info["target_force_n"] <= 5.0  # the command is still drawn
    # A scene with another object gives other nominal values.
    other = tendon_env.nominal_conditions({"scene": {"object": {"size_m": 0.01}}})
    assert other["object_size_range_m"] == (0.01, 0.01)


def run_episode(env: gym.Env, policy: ScriptedPinch, seed: int) -> dict:
    obs, _ = env.reset(seed=seed)
    state, start = None, True
    while True:
        action, state = policy.predict(obs, state, np.array([start]))
        start = False
        obs, _, term, trunc, info = env.step(action)
        if term or trunc:
            return info


@pytest.mark.parametrize("kwargs", [NOMINAL, {}], ids=["nominal", "randomised"])
def test_scripted_pinch_succeeds(kwargs) -> None:
    env = gym.make("tendon_env/Pinch-v1", **kwargs)
    infos = [run_episode(env, ScriptedPinch(), seed) for seed in range(4)]
    assert all(i["is_success"] for i in infos), [(i["grip_force_n"], i["target_force_n"], i["slip_m"]) for i in infos]
    for i in infos:
        assert abs(i["grip_force_n"] - i["target_force_n"]) <= 0.2 * i["target_force_n"]
        assert i["slip_m"] < 0.005 and not i["object_fell"]


def test_scripted_pinch_runs_batched_on_the_vector_env() -> None:
    n = 4
    env = tendon_env.make_vec(num_envs=n, autoreset_mode="same_step", **NOMINAL)
    obs, _ = env.reset(seed=0)
    policy = ScriptedPinch()
    state, start = None, np.ones(n, bool)
    successes = []
    for _ in range(250):
        action, state = policy.predict(obs, state, start)
        obs, _, term, trunc, info = env.step(action)
        start = term | trunc
        if start.any():
            successes.extend(info["final_info"]["is_success"][start].tolist())
    assert successes and all(successes)


def test_to_action_inverts_the_env_mapping() -> None:
    env = gym.make("tendon_env/Pinch-v1").unwrapped
    rng = np.random.default_rng(0)
    a = rng.uniform(-1, 1, (5, 6))
    t = env.task_spec.targets_of(a)
    back = ScriptedPinch(env).to_action(t[:, :3], t[:, 6:])
    assert np.allclose(back, a, atol=1e-6)


def test_the_scripted_grasp_reads_the_observation_by_name() -> None:
    layout = gym.make("tendon_env/Pinch-v1").unwrapped.observation_layout
    assert ScriptedPinch().layout == layout
    assert set(layout) >= {
        "q",
        "qdot",
        "tendon_forces",
        "tip_position",
        "tip_velocity",
        "tip_force",
        "object_rel_pad",
        "target_force",
        "previous_action",
    }
