"""``observation_mode="dict"``: the privileged block on the single env, the native vector env and
SB3's ``TendonVecEnv`` (spaces, checkers, equivalence, final observations), the deployable
controllers in either mode, and the privileged oracle (deterministic per seed)."""

from __future__ import annotations

import copy
import pickle
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import SyncVectorEnv
from test_vector import MODES, assert_same

import tendon_env
from tendon_env import ConfigError
from tendon_env.observation import true_observation
from tendon_env.oracle import PrivilegedPinch
from tendon_env.residual import Residual, ResidualVecEnv
from tendon_env.sb3 import TendonVecEnv
from tendon_env.scripted import ScriptedPinch

HARD = "tendon_env/PinchHard-v1"
IDEAL = {"noise_scale_range": [0.0, 0.0], "obs_latency_steps": [0, 0]}


def test_dict_mode_passes_gymnasium_and_sb3_env_checkers() -> None:
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = gym.make(HARD, observation_mode="dict")
    check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(env)
    space = env.observation_space
    assert isinstance(space, gym.spaces.Dict) and list(space) == ["observation", "privileged"]
    u = env.unwrapped
    fields = u.task_spec.privileged_fields()
    assert u.privileged_layout == {f["name"]: slice(f["start"], f["stop"]) for f in fields}
    assert space["privileged"].shape == (fields[-1]["stop"],)
    assert gym.make(HARD).observation_space == space["observation"], "the flat mode is the observation alone"
    with pytest.raises(ConfigError, match="observation_mode"):
        gym.make(HARD, observation_mode="privileged")


def run_single(env: gym.Env, steps: int, seed: int) -> list[dict[str, np.ndarray]]:
    rng = np.random.default_rng(seed)
    out = [env.reset(seed=seed)[0]]
    for _ in range(steps):
        obs, _, term, trunc, _ = env.step(rng.uniform(-1, 1, 6).astype(np.float32))
        out.append(obs)
        if term or trunc:
            out.append(env.reset()[0])
    return out


def test_the_true_observation_is_the_observation_exactly_where_sensing_is_ideal() -> None:
    ideal = run_single(gym.make(HARD, observation_mode="dict", **IDEAL), 120, 5)
    assert all(np.array_equal(true_observation(o).view(np.uint32), o["observation"].view(np.uint32)) for o in ideal)
    noisy = run_single(gym.make(HARD, observation_mode="dict"), 120, 5)
    layout = gym.make(HARD).unwrapped.observation_layout
    diff = np.array([true_observation(o) != o["observation"] for o in noisy])
    assert diff.any(), "hard senses with noise or latency in at least one of these episodes"
    for own in ("target_force", "previous_action"):  # the task's own values: never sensed
        assert not diff[:, layout[own]].any(), own


@pytest.mark.parametrize("mode", ["next_step", "same_step"])
def test_vector_dict_rows_equal_single_envs_and_lie_in_the_space(mode: str) -> None:
    n, horizon = 3, 30
    vec = tendon_env.make_vec(
        num_envs=n, autoreset_mode=mode, max_episode_steps=horizon, observation_mode="dict", tier="hard"
    )
    singles = SyncVectorEnv(
        [lambda: gym.make(HARD, max_episode_steps=horizon, observation_mode="dict") for _ in range(n)],
        autoreset_mode=MODES[mode],
    )
    assert vec.single_observation_space == singles.single_observation_space
    assert_same(vec.reset(seed=4), singles.reset(seed=4))
    rng = np.random.default_rng(1)
    finals = 0
    for _ in range(70):
        a = rng.uniform(-1, 1, (n, 6)).astype(np.float32)
        out = vec.step(a)
        assert_same(out, singles.step(a))
        assert vec.observation_space.contains(out[0])
        if "final_obs" in out[4]:
            for i in np.flatnonzero(out[4]["_final_obs"]):
                assert vec.single_observation_space.contains(out[4]["final_obs"][i])
                finals += 1
    assert mode == "next_step" or finals >= n, "same-step autoresets kept dict final observations"


def test_tendon_vec_env_in_dict_mode() -> None:
    kw = {"tier": "hard", "max_episode_steps": 12}
    flat, dct = TendonVecEnv(2, **kw), TendonVecEnv(2, observation_mode="dict", **kw)
    assert set(dct.privileged_layout) >= {"object_rel_tip", "pull", "target_force_ahead"}
    flat.seed(3)
    dct.seed(3)
    o_flat, o_dict = flat.reset(), dct.reset()
    assert np.array_equal(o_flat, o_dict["observation"])
    a = np.zeros((2, 6), np.float32)
    for _ in range(12):
        (o_flat, _, done, _), (o_dict, _, done_d, infos) = flat.step(a), dct.step(a)
        assert np.array_equal(o_flat, o_dict["observation"]) and np.array_equal(done, done_d)
    assert done.all()
    assert set(infos[0]["terminal_observation"]) == {"observation", "privileged"}
    # The residual wrapper passes the privileged block through (for an asymmetric critic).
    wrapped = ResidualVecEnv(TendonVecEnv(2, observation_mode="dict", **kw))
    obs = wrapped.reset()
    assert wrapped.observation_space.contains({k: v[0] for k, v in obs.items()})
    for _ in range(12):
        obs, _, done, infos = wrapped.step(np.zeros((2, 6), np.float32))
    assert wrapped.observation_space["observation"].contains(infos[0]["terminal_observation"]["observation"])


def test_the_deployable_controllers_read_the_observation_part_alone() -> None:
    env = gym.make(HARD, observation_mode="dict")
    obs, _ = env.reset(seed=2)
    garbage = {"observation": obs["observation"], "privileged": np.full_like(obs["privileged"], 7.0)}
    a_dict, _ = ScriptedPinch(env).predict(garbage)
    a_flat, _ = ScriptedPinch(env).predict(obs["observation"])
    assert np.array_equal(a_dict, a_flat)
    starts = np.ones(1, bool)
    batch = {k: v[None] for k, v in garbage.items()}
    aug, _ = Residual(env).observe(batch, None, starts)
    assert np.array_equal(aug["observation"], Residual(env).observe(obs["observation"][None], None, starts)[0])
    assert np.array_equal(aug["privileged"], batch["privileged"])
    with pytest.raises(TypeError, match="dict"):
        PrivilegedPinch(env).predict(obs["observation"])


def test_the_oracle_is_deterministic_per_seed_on_any_batch_and_survives_copies() -> None:
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "training"))
    from benchmark import Policy, run_policy
    from pinch_benchmark.runner import NoProgress

    seeds = [300000, 300001, 300002]
    one = run_policy(Policy("oracle"), seeds, 1, NoProgress(), "hard", num_threads=1)
    three = run_policy(Policy("oracle"), seeds, 3, NoProgress(), "hard", num_threads=2)
    assert [(e.seed, e.success, e.force, e.slip_m) for e in one] == [
        (e.seed, e.success, e.force, e.slip_m) for e in three
    ]
    env = gym.make(HARD, observation_mode="dict").unwrapped
    env.reset(seed=9)
    for clone in (copy.copy(env), pickle.loads(pickle.dumps(env))):
        assert clone.observation_mode == "dict" and clone.task.privileged
        a = np.zeros(6, np.float32)
        assert_same(clone.step(a)[0], copy.deepcopy(env).step(a)[0])
