"""The research envs show the paper's couplings (App. C, (16), (18))."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from tendon_env import control

PIP = 2


def _q_step(controller: str, steps: int) -> np.ndarray:
    env = gym.make("tendon_env/FingerJoint-v0", controller=controller, plant="paper_free", action_scale="si")
    _, info = env.reset(seed=0)
    q0 = info["q"]
    q_d = q0.copy()
    q_d[PIP] += 0.05
    action = np.concatenate([q_d, np.zeros(4)]).astype(np.float32)
    ticks = [env.step(action)[4]["tick_q"] for _ in range(steps)]
    return np.vstack(ticks) - q0.astype(np.float32).astype(np.float64)


def test_torque_law_couples_like_column_3_of_rtr_inverse():
    dq = _q_step("torque", 1)
    R = control.routing_matrix()
    col = np.linalg.inv(R.T @ R)[:, PIP]
    # Early ticks (still in the initial-acceleration regime): ratios of the displacements.
    k = 6
    ratio = dq[k] / dq[k, PIP]
    expected = col / col[PIP]
    for j in (0, 3):
        assert ratio[j] == pytest.approx(expected[j], rel=0.10), (j, ratio, expected)
    assert expected[3] < -0.7, "for radii like the paper's, joint 4 moves almost as much as joint 3, opposite"


def test_generic_law_does_not_couple():
    dq = _q_step("generic", 30)
    peak = np.abs(dq).max(axis=0)
    assert peak[PIP] > 0.04
    for j in (0, 1, 3):
        assert peak[j] < 0.01 * peak[PIP], (j, peak)


def test_reset_info_and_tick_arrays():
    env = gym.make("tendon_env/FingerCartesian-v0", plant="paper_clamped", controller="generic", action_scale="si")
    _, info = env.reset(seed=0)
    assert set(info) >= {"q", "tip_position", "tip_force"}
    a = np.concatenate([info["tip_position"], [0.0, 0.0, -1.0]]).astype(np.float32)
    _, _, _, _, step_info = env.step(a)
    m = control.routing_matrix().shape[0]
    for key, cols in [
        ("tick_q", 4),
        ("tick_tau", 4),
        ("tick_tendon_forces", m),
        ("tick_tip_position", 3),
        ("tick_tip_force", 3),
    ]:
        assert step_info[key].shape == (20, cols)


def test_the_observation_layout_comes_from_rust_and_names_every_entry() -> None:
    for env_id, n_act in (("tendon_env/FingerJoint-v0", 8), ("tendon_env/FingerCartesian-v0", 6)):
        env = gym.make(env_id, plant="paper_free").unwrapped
        layout = env.observation_layout
        assert list(layout) == [
            "q",
            "qdot",
            "tendon_forces",
            "joint_torques",
            "tip_position",
            "tip_velocity",
            "tip_force",
        ]
        covered = sorted(i for s in layout.values() for i in range(s.start, s.stop))
        assert covered == list(range(env.observation_space.shape[0]))
        assert env.action_space.shape == (n_act,)
        obs, _ = env.reset(seed=0)
        assert np.array_equal(obs[layout["q"]], env.sim.readouts()[:4].astype(np.float32))
