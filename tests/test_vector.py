"""The native vector env (Gymnasium VectorEnv and SB3 VecEnv): equivalence with single envs,
Gymnasium vector behaviour, SB3 contracts, bad input and faults."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode, SyncVectorEnv

import tendon_env
from tendon_env import ConfigError, PinchVectorEnv

MODES = {"next_step": "NextStep", "same_step": "SameStep"}


def assert_same(a, b, path="") -> None:
    if isinstance(a, dict):
        assert a.keys() == b.keys(), (path, set(a) ^ set(b))
        for k in a:
            assert_same(a[k], b[k], f"{path}/{k}")
    elif isinstance(a, np.ndarray):
        assert a.dtype == b.dtype, (path, a.dtype, b.dtype)
        if a.dtype == object:
            for x, y in zip(a, b):
                assert_same(x, y, path + "[]")
        else:
            assert np.array_equal(a, b), path
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b)
        for x, y in zip(a, b):
            assert_same(x, y, path)
    else:
        assert a == b, (path, a, b)


@pytest.mark.parametrize("threads", [1, 2, 4])
@pytest.mark.parametrize("mode", ["next_step", "same_step"])
def test_vector_env_equals_eight_single_envs(mode: str, threads: int) -> None:
    n, horizon = 8, 40  # a short TimeLimit gives several autoresets in 130 steps
    vec = tendon_env.make_vec(num_envs=n, num_threads=threads, autoreset_mode=mode, max_episode_steps=horizon)
    singles = SyncVectorEnv(
        [lambda: gym.make("tendon_env/Pinch-v1", max_episode_steps=horizon) for _ in range(n)],
        autoreset_mode=MODES[mode],
    )
    assert vec.num_threads == threads
    assert_same(vec.reset(seed=21), singles.reset(seed=21))
    rng = np.random.default_rng(3)
    resets = 0
    for _ in range(130):
        a = rng.uniform(-1, 1, (n, 6)).astype(np.float32)
        out_v, out_s = vec.step(a), singles.step(a)
        assert_same(out_v, out_s)
        resets += int((out_v[2] | out_v[3]).sum())
    assert resets >= 2 * n, "several autoresets happened"


def info_row(info: dict, i: int) -> dict:
    """Env ``i``'s entries of a Gymnasium vector info (those its ``_`` masks set; nested dicts too)."""
    return {
        k: info_row(v, i) if isinstance(v, dict) else v[i]
        for k, v in info.items()
        if not k.startswith("_") and info[f"_{k}"][i]
    }


@pytest.mark.parametrize("mode", ["next_step", "same_step"])
def test_inactive_envs_do_nothing_and_active_ones_step_as_if_alone(mode: str) -> None:
    """``step(actions, active)``: an env steps (and autoresets) only where active, exactly as it
    would stepped alone on those calls; an inactive one keeps its observation, returns reward 0
    and no flags or info, and its action row (here NaN) is not read."""
    n, horizon = 4, 12  # several autoresets, some while the env is inactive
    vec = tendon_env.make_vec(num_envs=n, num_threads=2, autoreset_mode=mode, max_episode_steps=horizon)
    alone = [tendon_env.make_vec(num_envs=1, autoreset_mode=mode, max_episode_steps=horizon) for _ in range(n)]
    obs, _ = vec.reset(seed=5)
    for i, e in enumerate(alone):
        assert np.array_equal(e.reset(seed=5 + i)[0][0], obs[i])
    rng = np.random.default_rng(4)
    stepped = np.zeros(n, int)
    for _ in range(60):
        a = rng.uniform(-1, 1, (n, 6)).astype(np.float32)
        active = rng.random(n) < 0.6
        a[~active] = np.nan
        before = obs.copy()
        obs, rew, term, trunc, info = vec.step(a, active)
        for i in range(n):
            if not active[i]:
                assert np.array_equal(obs[i], before[i]) and rew[i] == 0.0 and not (term[i] or trunc[i])
                assert not any(k.startswith("_") and v[i] for k, v in info.items()), "no info for an idle env"
                continue
            o1, r1, t1, tr1, info1 = alone[i].step(a[i : i + 1])
            assert np.array_equal(obs[i], o1[0]) and rew[i] == r1[0] and (term[i], trunc[i]) == (t1[0], tr1[0])
            assert_same(info_row(info, i), info_row(info1, 0))
            stepped[i] += 1
    assert (stepped > 20).all() and (stepped < 60).all()
    with pytest.raises(ConfigError, match="active"):
        vec.step(np.zeros((n, 6), np.float32), np.ones(n - 1, bool))
    with pytest.raises(ConfigError, match="active"):
        vec.step(np.zeros((n, 6), np.float32), np.ones(n, int))
    bad = np.zeros((n, 6), np.float32)
    bad[1, 0] = np.nan
    with pytest.raises(ValueError, match=r"actions\[1\]"):
        vec.step(bad, np.ones(n, bool))


def test_gymnasium_vector_behaviour() -> None:
    n = 3
    env = gym.make_vec("tendon_env/Pinch-v1", num_envs=n, vectorization_mode="vector_entry_point", max_episode_steps=5)
    assert isinstance(env.unwrapped, PinchVectorEnv) and env.unwrapped.max_episode_steps == 5
    assert env.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    d = max(s.stop for s in env.unwrapped.observation_layout.values())
    assert env.single_observation_space.shape == (d,) and env.observation_space.shape == (n, d)
    assert env.single_action_space.shape == (6,) and env.action_space.shape == (n, 6)
    obs, info = env.reset(seed=0)
    assert obs.dtype == np.float32 and env.observation_space.contains(obs)
    assert info["_target_force_n"].all()
    for _ in range(5):
        obs, rew, term, trunc, info = env.step(np.zeros((n, 6), np.float32))
        assert env.observation_space.contains(obs) and rew.dtype == np.float64 and term.dtype == np.bool_
        assert info["_reward_force"].all()
    assert trunc.all(), "TimeLimit handled inside"
    # NEXT_STEP: the following step resets (reward 0, flags false, reset info, no step info).
    obs2, rew, term, trunc, info = env.step(np.ones((n, 6), np.float32))
    assert (rew == 0).all() and not term.any() and not trunc.any()
    assert info["_tip_position"].all() and not info.get("_reward_force", np.zeros(n, bool)).any()
    fresh = gym.make_vec("tendon_env/Pinch-v1", num_envs=n, vectorization_mode="vector_entry_point").unwrapped
    # SAME_STEP: final observation and info of the finished envs.
    env3 = tendon_env.make_vec(num_envs=n, autoreset_mode=AutoresetMode.SAME_STEP, max_episode_steps=3)
    env3.reset(seed=1)
    for _ in range(3):
        obs, rew, term, trunc, info = env3.step(np.zeros((n, 6), np.float32))
    assert info["_final_obs"].all() and all(o.shape == env3.single_observation_space.shape for o in info["final_obs"])
    assert info["final_info"]["_reward_force"].all(), "final_info: the finished step's info, batched"

    assert not np.array_equal(info["final_obs"][0], obs[0]), "obs is the reset observation"
    fresh.close()
    env.close()


def test_render_returns_the_first_k_frames() -> None:
    env = tendon_env.make_vec(num_envs=4, render_mode="rgb_array", render_width=32, render_height=24, render_num_envs=2)
    env.reset(seed=0)
    frames = env.render()
    assert len(frames) == 2 and frames[0].shape == (24, 32, 3)


def test_bad_input_raises_and_corrupts_nothing() -> None:
    n = 4
    env = tendon_env.make_vec(num_envs=n)
    env.reset(seed=0)
    before = [env.readouts(i) for i in range(n)]
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros((n - 1, 6), np.float32))
    bad = np.zeros((n, 6), np.float32)
    bad[2, 4] = np.nan
    with pytest.raises(ValueError, match=r"actions\[2\].*non-finite entries at \[4\]"):
        env.step(bad)
    with pytest.raises(TypeError):
        env.step(np.zeros((n, 6), dtype=complex))
    assert_same(before, [env.readouts(i) for i in range(n)])
    ref = tendon_env.make_vec(num_envs=n)
    ref.reset(seed=0)
    assert_same(env.step(np.zeros((n, 6), np.float32)), ref.step(np.zeros((n, 6), np.float32)))
    with pytest.raises(ConfigError, match="num_envs"):
        tendon_env.make_vec(num_envs=0)
    with pytest.raises(ConfigError, match="autoreset_mode"):
        tendon_env.make_vec(num_envs=2, autoreset_mode="whenever")
    with pytest.raises(ConfigError, match="bogus"):
        tendon_env.make_vec(num_envs=2, bogus=1)


def test_a_diverging_simulation_is_reported_truncated_and_reset() -> None:
    # Springs 10⁵ times too stiff for the 1 ms step diverge at once; that one env among healthy
    # ones is left undisturbed is tested in Rust (tendon-task tests/task.rs), where one env of a
    # batch can be given other physics.
    n = 2
    env = tendon_env.make_vec(num_envs=n, sim_params={"core": {"actuation": {"spring": {"stiffness_n_per_m": 1.5e9}}}})
    env.reset(seed=4)
    obs, _, term, trunc, info = env.step(np.full((n, 6), 0.3, np.float32))
    assert info["_error"].all() and all("diverged" in e for e in info["error"]), info.get("error")
    assert trunc.all() and not term.any(), "a diverged env ends truncated"
    assert np.isfinite(obs).all(), "the observation is the last valid state, never NaN"
    obs, rew, term, trunc, info = env.step(np.zeros((n, 6), np.float32))  # next-step autoreset
    assert (rew == 0).all() and info["_scene"].all() and np.isfinite(obs).all()


def test_sb3_vec_env_contract_and_learning(tmp_path) -> None:
    from stable_baselines3 import PPO
    from stable_baselines3.common.evaluation import evaluate_policy
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    from tendon_env.sb3 import TendonVecEnv

    venv = TendonVecEnv(4, max_episode_steps=20)
    venv.seed(0)
    obs = venv.reset()
    d = venv.observation_space.shape[0]
    assert obs.shape == (4, d) and len(venv.reset_infos) == 4 and "target_force_n" in venv.reset_infos[0]
    for _ in range(20):
        venv.step_async(np.zeros((4, 6), np.float32))
        obs, rew, done, infos = venv.step_wait()
    assert done.all()
    for i in range(4):
        assert infos[i]["TimeLimit.truncated"] is True
        term = infos[i]["terminal_observation"]
        assert term.shape == (d,) and not np.array_equal(term, obs[i])
    assert venv.get_attr("render_mode") == [None] * 4 and venv.env_is_wrapped(gym.Wrapper) == [False] * 4
    venv.set_options({"target_force_n": 3.0})
    venv.reset()
    assert all(info["target_force_n"] == 3.0 for info in venv.reset_infos)

    train = VecNormalize(VecMonitor(TendonVecEnv(4)))
    model = PPO("MlpPolicy", train, n_steps=256, batch_size=256, n_epochs=2, seed=0, device="cpu")
    model.learn(total_timesteps=2048)
    train.save(tmp_path / "vecnormalize.pkl")
    train.training = False
    mean, std = evaluate_policy(model, train, n_eval_episodes=4, warn=False)
    assert np.isfinite(mean) and np.isfinite(std)


def test_reset_env_and_the_observation_layout_are_public() -> None:
    env = tendon_env.make_vec(num_envs=3, autoreset_mode="same_step")
    single = gym.make("tendon_env/Pinch-v1").unwrapped
    assert env.observation_layout == single.observation_layout
    assert list(env.observation_layout)[:3] == ["q", "qdot", "tendon_forces"]
    env.reset(seed=0)
    obs, info = env.reset_env(1, seed=123, options={"target_force_n": 4.0})
    ref, ref_info = single.reset(seed=123, options={"target_force_n": 4.0})
    assert np.array_equal(obs, ref) and info["scene"] == ref_info["scene"] and info["target_force_n"] == 4.0
    assert obs[env.observation_layout["target_force"]][0] == np.float32(4.0)
    # Env 1 continues like the single env; the others are untouched by its reset.
    a = np.random.default_rng(0).uniform(-1, 1, (3, 6)).astype(np.float32)
    out = env.step(a)
    o1, r1, *_ = single.step(a[1])
    assert np.array_equal(out[0][1], o1) and out[1][1] == r1
    with pytest.raises(ConfigError, match="env index"):
        env.reset_env(3)
    with pytest.raises(ConfigError, match="object_colour"):
        env.reset_env(0, options={"object_colour": "red"})


def test_sb3_get_attr_reads_the_task_configuration() -> None:
    from tendon_env.sb3 import TendonVecEnv

    venv = TendonVecEnv(2, w_force=3.0)
    assert venv.get_attr("w_force") == [3.0, 3.0]
    assert venv.get_attr("observation_layout")[0] == venv.observation_layout
    with pytest.raises(AttributeError):
        venv.get_attr("no_such_thing")


@pytest.mark.parametrize("form", ["arrays", "list"])
def test_per_env_reset_options_equal_resetting_env_by_env(form: str) -> None:
    n = 3
    sizes = np.array([0.010, 0.012, 0.0135])
    per_env = [{"object_size_m": float(s), "target_force_n": 3.0} for s in sizes]
    options = {"object_size_m": sizes, "target_force_n": 3.0} if form == "arrays" else per_env
    batch = tendon_env.make_vec(num_envs=n)
    obs, info = batch.reset(seed=5, options=options)
    one_by_one = tendon_env.make_vec(num_envs=n)
    ref = [one_by_one.reset_env(i, 5 + i, per_env[i]) for i in range(n)]
    assert np.array_equal(obs, np.stack([o for o, _ in ref]))
    assert [info["scene"]["object"]["size_m"][i] for i in range(n)] == sizes.tolist()
    assert (info["target_force_n"] == 3.0).all()
    # Both continue alike.
    a = np.zeros((n, 6))
    assert_same(batch.step(a)[:4], one_by_one.step(a)[:4])
    with pytest.raises(ValueError, match="leading axis"):
        batch.reset(options={"object_size_m": sizes[:2]})
    with pytest.raises(ConfigError, match=r"options\[1\]"):
        batch.reset(options=[{}, {"object_size_m": -1.0}, {}])


def test_sb3_vec_env_resets_all_envs_in_one_call_like_env_by_env() -> None:
    from tendon_env.sb3 import TendonVecEnv

    venv = TendonVecEnv(3)
    venv.seed(11)
    venv.set_options([{"object_size_m": 0.011}, {}, {"target_force_n": 4.5}])
    obs = venv.reset()
    ref = tendon_env.make_vec(num_envs=3)
    rows = [
        ref.reset_env(i, 11 + i, o)[0] for i, o in enumerate([{"object_size_m": 0.011}, {}, {"target_force_n": 4.5}])
    ]
    assert np.array_equal(obs, np.stack(rows))
    assert venv.reset_infos[2]["target_force_n"] == 4.5 and venv.reset_infos[0]["scene"]["object"]["size_m"] == 0.011


def test_importing_tendon_env_builds_no_world() -> None:
    import subprocess
    import sys

    code = (
        "import tendon_env, gymnasium as gym; from tendon_env import _core; "
        "n = _core.scene_builds(); assert 'Reward' in tendon_env.PinchEnv.__doc__; "
        "tendon_env.envs.pinch.default_config(); "
        "m = _core.scene_builds(); gym.make('tendon_env/Pinch-v1'); print(n, m, _core.scene_builds())"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    before, docs, env = map(int, out[-3:])
    assert (before, docs) == (0, 0), "neither the import, the docstrings nor the default config build a world"
    assert env >= 1, "the counter counts: an env builds its world"
