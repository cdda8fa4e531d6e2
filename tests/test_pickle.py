"""Envs pickle and copy through a versioned snapshot of the whole Rust state (simulation, task
rules, seed streams): a copy continues bit-identically to the original and never touches it;
a snapshot of another format version is refused with a clear error."""

from __future__ import annotations

import copy
import pickle

import gymnasium as gym
import numpy as np
import pytest

import tendon_env
from tendon_env import ConfigError


def same(a, b) -> bool:
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, (tuple, list)):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, np.ndarray):
        if a.dtype == object:
            return b.dtype == object and len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
        return a.dtype == b.dtype and np.array_equal(a, b)
    return a == b


def run(env, actions):
    out = []
    for a in actions:
        step = env.step(a)
        out.append(step)
        if step[2] or step[3]:
            out.append(env.reset())
    return out


COPIES = {"pickle": lambda e: pickle.loads(pickle.dumps(e)), "deepcopy": copy.deepcopy, "copy": copy.copy}


@pytest.mark.parametrize("how", list(COPIES))
@pytest.mark.parametrize(
    ("env_id", "kwargs"),
    [
        ("tendon_env/Pinch-v1", {}),
        ("tendon_env/FingerJoint-v0", {"plant": "rapier"}),
        ("tendon_env/FingerCartesian-v0", {"plant": "paper_free"}),
        ("tendon_env/FingerJoint-v0", {"plant": "paper_clamped", "controller": "position_contact"}),
    ],
)
def test_a_copy_continues_bit_identically_for_100_steps(env_id: str, kwargs: dict, how: str) -> None:
    env = gym.make(env_id, **kwargs).unwrapped
    env.reset(seed=5)
    rng = np.random.default_rng(1)
    run(env, rng.uniform(-1, 1, (30, env.action_space.shape[0])).astype(np.float32))  # mid-episode
    twin = COPIES[how](env)
    actions = rng.uniform(-1, 1, (100, env.action_space.shape[0])).astype(np.float32)
    a, b = run(env, actions), run(twin, actions)
    assert same(a, b), "same actions → same observations, rewards and infos (RNG state included)"


def test_a_copy_never_touches_the_original() -> None:
    env = gym.make("tendon_env/Pinch-v1").unwrapped
    env.reset(seed=2)
    before = env.task.readouts()
    twin = copy.copy(env)
    twin.reset(seed=9)
    for _ in range(5):
        twin.step(np.ones(6, np.float32))
    assert np.array_equal(before, env.task.readouts())


def test_the_vector_env_pickles_and_continues_bit_identically() -> None:
    env = tendon_env.make_vec(num_envs=3, num_threads=2, autoreset_mode="same_step", max_episode_steps=20)
    env.reset(seed=1)
    rng = np.random.default_rng(0)
    for _ in range(7):
        env.step(rng.uniform(-1, 1, (3, 6)).astype(np.float32))
    twin = pickle.loads(pickle.dumps(env))
    assert twin.num_threads == 2 and twin.observation_layout == env.observation_layout
    for _ in range(40):  # through autoresets
        a = rng.uniform(-1, 1, (3, 6)).astype(np.float32)
        assert same(env.step(a), twin.step(a))


def test_a_snapshot_of_another_format_version_is_refused_clearly() -> None:
    env = gym.make("tendon_env/Pinch-v1").unwrapped
    env.reset(seed=0)
    data = bytearray(env.task.snapshot_bytes())
    name = b"tendon_env.snapshot"
    assert data[0] == len(name) and data[1 : 1 + len(name)] == name
    data[1 + len(name)] = 7  # the format version (a one-byte varint)
    with pytest.raises(ConfigError, match="format version 7"):
        tendon_env._core.Pinch.from_snapshot_bytes(bytes(data))
    with pytest.raises(ConfigError, match="snapshot"):
        tendon_env._core.Pinch.from_snapshot_bytes(b"not a snapshot")
    with pytest.raises(ConfigError, match="cannot restore a Sim"):
        tendon_env._core.Sim.from_snapshot_bytes(env.task.snapshot_bytes())


def test_a_diverged_simulation_refuses_to_be_saved() -> None:
    env = gym.make(
        "tendon_env/FingerJoint-v0",
        controller="torque",
        sim_params={
            "core": {"actuation": {"spring": {"stiffness_n_per_m": 2e9}}},
            "scene": {"link_masses_kg": [0.0005, 0.001, 0.001, 0.001]},
        },
    ).unwrapped
    env.reset(seed=0)
    with pytest.raises(tendon_env.SimulationError):
        for _ in range(50):
            env.step(np.ones(8, dtype=np.float32) * 0.5)
    with pytest.raises(ConfigError, match="reset it first"):
        pickle.dumps(env)
