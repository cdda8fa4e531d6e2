"""The wrappers people stack on tendon_env, each row of the README's "Works with" table.

Every vector row runs whole episodes of N ≥ 2 envs on ``PinchHard-v1`` with random actions: the
object falls at a different step in each env, so an env's reset coincides with another env's
episode end (each test checks that this happened) — the case where a reset-info key that a
wrapper reserves would collide. What each wrapper should do is checked against an independent
account of the raw rewards, lengths, observations and actions.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode
from gymnasium.wrappers import vector as vw

import tendon_env

ENV_ID = "tendon_env/PinchHard-v1"
ROLLOUTS = 4  # the CleanRL example's training rollouts
N, HORIZON, STEPS = 8, 60, 260
MODES = {"next_step": AutoresetMode.NEXT_STEP, "same_step": AutoresetMode.SAME_STEP}
#: Info keys that Gymnasium's or SB3's wrappers write themselves.
RESERVED = {"episode", "_episode", "terminal_observation", "TimeLimit.truncated"}


def make(kind: str, mode: str) -> gym.vector.VectorEnv:
    """``PinchHard-v1`` as the native vector env or as Gymnasium's SyncVectorEnv of single envs."""
    if kind == "native":
        return gym.make_vec(
            ENV_ID, num_envs=N, vectorization_mode="vector_entry_point", autoreset_mode=mode, max_episode_steps=HORIZON
        )
    return gym.make_vec(
        ENV_ID,
        num_envs=N,
        vectorization_mode="sync",
        max_episode_steps=HORIZON,
        vector_kwargs={"autoreset_mode": MODES[mode]},
    )


class Probe(gym.vector.VectorWrapper):
    """Records what passes between a wrapper and the env below it (raw actions, observations,
    rewards, flags) and keeps an account of each finished episode's return and length."""

    def __init__(self, env: gym.vector.VectorEnv) -> None:
        super().__init__(env)
        self.mode = env.metadata["autoreset_mode"]
        self.actions: list[np.ndarray] = []
        self.obs: list[np.ndarray] = []
        self.rewards: list[np.ndarray] = []
        self.episodes: list[tuple[int, int, float, int]] = []  # (step, env, return, length)
        self.coincided = False  # a reset and another env's episode end in one step
        self._ret, self._len = np.zeros(self.num_envs), np.zeros(self.num_envs, np.int64)
        self._resetting = np.zeros(self.num_envs, bool)

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self._ret[:], self._len[:], self._resetting[:] = 0.0, 0, False
        self.obs.append(np.array(obs))
        return obs, info

    def step(self, actions: Any) -> tuple[Any, Any, Any, Any, dict[str, Any]]:
        self.actions.append(np.array(actions))
        obs, rew, term, trunc, info = self.env.step(actions)
        self.obs.append(np.array(obs))
        self.rewards.append(np.array(rew))
        done = term | trunc
        counted = ~self._resetting  # next-step mode: an autoreset step is not part of an episode
        self._ret[counted] += rew[counted]
        self._len[counted] += 1
        if done.any() and (self._resetting.any() or (self.mode == AutoresetMode.SAME_STEP and not done.all())):
            self.coincided = True
        for i in np.flatnonzero(done & counted):
            self.episodes.append((len(self.rewards) - 1, int(i), float(self._ret[i]), int(self._len[i])))
            self._ret[i], self._len[i] = 0.0, 0
        self._resetting = done & counted if self.mode == AutoresetMode.NEXT_STEP else np.zeros_like(done)
        return obs, rew, term, trunc, info


def rollout(env: gym.vector.VectorEnv, probe: Probe, low: float = -1.0, high: float = 1.0) -> list[tuple]:
    """``STEPS`` random steps from seed 0; returns every step's outputs."""
    rng = np.random.default_rng(5)
    env.reset(seed=0)
    out = [env.step(rng.uniform(low, high, (N, 6)).astype(np.float32)) for _ in range(STEPS)]
    assert probe.coincided and len(probe.episodes) >= 2 * N, (
        "episodes ended at different steps, one env's reset beside another's end"
    )
    return out


def probed(kind: str, mode: str) -> tuple[gym.vector.VectorEnv, Probe]:
    probe = Probe(make(kind, mode))
    return probe, probe


KINDS = ["native", "sync"]


#: Gymnasium < 1.4's vector RecordEpisodeStatistics assumes next-step autoreset: in same-step mode
#: it drops the first step of every episode after the first (fixed upstream, Gymnasium PR #1624).
SAME_STEP_STATS = pytest.mark.xfail(
    tuple(map(int, gym.__version__.split(".")[:2])) < (1, 4),
    reason="Gymnasium < 1.4 counts same-step episodes one step short (PR #1624)",
    strict=True,
)


@pytest.mark.parametrize("mode", ["next_step", pytest.param("same_step", marks=SAME_STEP_STATS)])
@pytest.mark.parametrize("kind", KINDS)
def test_record_episode_statistics_counts_the_episodes(kind: str, mode: str) -> None:
    base, probe = probed(kind, mode)
    env = vw.RecordEpisodeStatistics(base)
    out = rollout(env, probe)
    recorded = [
        (t, i, float(info["episode"]["r"][i]), int(info["episode"]["l"][i]))
        for t, (*_, info) in enumerate(out)
        if "episode" in info
        for i in np.flatnonzero(info["_episode"])
    ]
    assert recorded == probe.episodes


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("kind", KINDS)
def test_clip_and_rescale_action_keep_actions_in_the_box(kind: str, mode: str) -> None:
    base, probe = probed(kind, mode)
    rollout(vw.ClipAction(base), probe, -3.0, 3.0)
    sent = np.stack(probe.actions)
    assert sent.min() == -1.0 and sent.max() == 1.0, "actions outside the box were clipped onto it"
    base, probe = probed(kind, mode)
    four = np.full(6, 4.0, np.float32)
    rollout(vw.RescaleAction(base, min_action=-four, max_action=four), probe, -4.0, 4.0)
    rng = np.random.default_rng(5)
    wanted = np.stack([rng.uniform(-4.0, 4.0, (N, 6)).astype(np.float32) for _ in range(STEPS)])
    np.testing.assert_allclose(np.stack(probe.actions), wanted / 4.0, rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("kind", KINDS)
def test_observation_wrappers_in_next_step_mode_and_gymnasiums_refusal_of_same_step(kind: str, mode: str) -> None:
    if mode == "same_step":  # Gymnasium's vector observation wrappers accept next-step autoreset only
        for wrap in (vw.NormalizeObservation, lambda e: vw.TransformObservation(e, np.tanh, e.observation_space)):
            with pytest.raises(AssertionError):
                wrap(make(kind, mode))
        return
    base, probe = probed(kind, mode)
    out = rollout(vw.NormalizeObservation(base), probe)
    obs = np.stack([o[0] for o in out])
    assert np.isfinite(obs).all() and not np.allclose(obs, np.stack(probe.obs[1:]))
    assert abs(obs[-50:].mean()) < 1.0, "normalised observations are centred"
    base, probe = probed(kind, mode)
    out = rollout(vw.TransformObservation(base, lambda o: np.clip(o, -0.05, 0.05), base.observation_space), probe)
    np.testing.assert_array_equal(np.stack([o[0] for o in out]), np.clip(np.stack(probe.obs[1:]), -0.05, 0.05))


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("kind", KINDS)
def test_reward_wrappers(kind: str, mode: str) -> None:
    base, probe = probed(kind, mode)
    out = rollout(vw.NormalizeReward(base, gamma=0.99), probe)
    r = np.stack([o[1] for o in out])
    assert np.isfinite(r).all() and not np.allclose(r, np.stack(probe.rewards))
    base, probe = probed(kind, mode)
    out = rollout(vw.TransformReward(base, lambda r: np.clip(r, -1.0, 1.0)), probe)
    np.testing.assert_array_equal(np.stack([o[1] for o in out]), np.clip(np.stack(probe.rewards), -1.0, 1.0))


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("kind", KINDS)
def test_dict_info_to_list(kind: str, mode: str) -> None:
    base, probe = probed(kind, mode)
    out = rollout(vw.DictInfoToList(base), probe)
    finals = 0
    for *_, term, trunc, infos in out:
        assert isinstance(infos, list) and len(infos) == N
        for i, info in enumerate(infos):
            if "final_info" in info:  # same-step mode: the finished episode's last step info
                finals += 1
                assert {"is_success", "grip_force_n"} <= set(info["final_info"])
            elif not (term[i] or trunc[i]) and "scene" not in info:
                assert {"is_success", "grip_force_n"} <= set(info), info.keys()
    assert (finals > 0) == (mode == "same_step")


def test_the_cleanrl_stack_records_the_envs_own_returns_and_lengths() -> None:
    """CleanRL's wrapper stack on the native vector env (next-step autoreset, as CleanRL uses)."""
    base, probe = probed("native", "next_step")
    env = vw.RecordEpisodeStatistics(base)
    env = vw.ClipAction(env)
    env = vw.NormalizeObservation(env)
    env = vw.TransformObservation(env, lambda o: np.clip(o, -10, 10), env.observation_space)
    env = vw.NormalizeReward(env, gamma=0.99)
    env = vw.TransformReward(env, lambda r: np.clip(r, -10, 10))
    out = rollout(env, probe, -2.0, 2.0)
    recorded = [
        (t, i, float(info["episode"]["r"][i]), int(info["episode"]["l"][i]))
        for t, (*_, info) in enumerate(out)
        if "episode" in info
        for i in np.flatnonzero(info["_episode"])
    ]
    assert recorded == probe.episodes
    assert all(np.isfinite(o[0]).all() and np.abs(o[0]).max() <= 10 for o in out)


# --- info keys ---------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "env_id", ["tendon_env/Pinch-v1", ENV_ID, "tendon_env/FingerJoint-v0", "tendon_env/FingerCartesian-v0"]
)
def test_no_info_key_is_one_a_wrapper_reserves(env_id: str) -> None:
    env = gym.make(env_id)
    _, info = env.reset(seed=1)
    keys = set(info)
    for _ in range(3):
        keys |= set(env.step(env.action_space.sample())[4])
    assert not keys & RESERVED
    if env_id.startswith("tendon_env/Pinch"):
        vec = tendon_env.make_vec(num_envs=2, autoreset_mode="same_step", max_episode_steps=2)
        _, info = vec.reset(seed=1)
        keys = set(info) | set(vec.step(np.zeros((2, 6)))[4]) | set(vec.step(np.zeros((2, 6)))[4])
        assert "final_info" in keys and not keys & RESERVED


# --- single-env wrappers ------------------------------------------------------------------------
def single_episodes(env: gym.Env, episodes: int = 3) -> list[tuple[list, dict]]:
    """Random episodes; each as (its step outputs, its reset info)."""
    rng = np.random.default_rng(2)
    out = []
    for e in range(episodes):
        _, info = env.reset(seed=10 + e)
        steps = []
        while True:
            steps.append(env.step(rng.uniform(-1, 1, 6).astype(np.float32)))
            if steps[-1][2] or steps[-1][3]:
                break
        out.append((steps, info))
    return out


def test_single_record_episode_statistics() -> None:
    env = gym.wrappers.RecordEpisodeStatistics(gym.make(ENV_ID, max_episode_steps=HORIZON))
    for steps, _ in single_episodes(env):
        ep = steps[-1][4]["episode"]
        assert float(ep["r"]) == pytest.approx(sum(s[1] for s in steps), rel=1e-12) and int(ep["l"]) == len(steps)


def test_single_frame_stack_and_time_aware_observation() -> None:
    inner = gym.make(ENV_ID, max_episode_steps=HORIZON)
    env = gym.wrappers.TimeAwareObservation(gym.wrappers.FrameStackObservation(inner, stack_size=4))
    d = inner.observation_space.shape[0]
    assert env.observation_space.shape == (4 * d + 1,)
    obs, _ = env.reset(seed=3)
    first = obs[:-1].reshape(4, d)
    assert (first == first[0]).all() and obs[-1] == 0, "padded with the reset observation, time 0"
    frames = [first[0]]
    for t in range(1, 30):
        obs, *_ = env.step(env.action_space.sample())
        frames.append(obs[:-1].reshape(4, d)[-1])
        np.testing.assert_array_equal(
            obs[:-1].reshape(4, d), np.stack([frames[max(0, k)] for k in range(t - 3, t + 1)])
        )
        assert obs[-1] == t


def test_single_record_video(tmp_path: Path) -> None:
    env = gym.wrappers.RecordVideo(
        gym.make(ENV_ID, render_mode="rgb_array", render_width=64, render_height=64, max_episode_steps=30),
        str(tmp_path / "v"),
        episode_trigger=lambda e: True,
        disable_logger=True,
    )
    single_episodes(env, 1)
    env.close()
    videos = list((tmp_path / "v").glob("*.mp4"))
    assert len(videos) == 1 and videos[0].stat().st_size > 1000


# --- stable-baselines3 -------------------------------------------------------------------------
class SB3Probe:
    """Raw outputs of a TendonVecEnv, recorded below an SB3 wrapper."""

    def __init__(self, venv: Any) -> None:
        self.venv, self.obs, self.rewards, self.dones = venv, [], [], []
        step_wait, reset = venv.step_wait, venv.reset

        def probed_step() -> Any:
            out = step_wait()
            self.obs.append(out[0].copy())
            self.rewards.append(out[1].copy())
            self.dones.append(out[2].copy())
            return out

        def probed_reset() -> Any:
            obs = reset()
            self.obs.append(obs.copy())
            return obs

        venv.step_wait, venv.reset = probed_step, probed_reset

    def episodes(self) -> list[tuple[int, int, float, int]]:
        """(step, env, return summed in float32 as VecMonitor sums, length) of each finished episode."""
        ret, length, out = np.zeros(N, np.float32), np.zeros(N, np.int64), []
        for t, (r, d) in enumerate(zip(self.rewards, self.dones)):
            ret += r
            length += 1
            for i in np.flatnonzero(d):
                out.append((t, int(i), float(ret[i]), int(length[i])))
                ret[i], length[i] = 0.0, 0
        return out


def sb3_rollout(venv: Any, steps: int = STEPS) -> list[tuple]:
    rng = np.random.default_rng(5)
    venv.seed(0)
    venv.reset()
    out = []
    for _ in range(steps):
        venv.step_async(rng.uniform(-1, 1, (N, 6)).astype(np.float32))
        out.append(venv.step_wait())
    return out


def tendon_vec(**kwargs: Any) -> Any:
    from tendon_env.sb3 import TendonVecEnv

    return TendonVecEnv(N, tier="hard", max_episode_steps=HORIZON, **kwargs)


def test_sb3_monitor_on_the_single_env() -> None:
    from stable_baselines3.common.monitor import Monitor

    env = Monitor(gym.make(ENV_ID, max_episode_steps=HORIZON))
    for steps, _ in single_episodes(env):
        ep = steps[-1][4]["episode"]
        assert ep["r"] == round(sum(s[1] for s in steps), 6) and ep["l"] == len(steps)


def test_sb3_vec_monitor() -> None:
    from stable_baselines3.common.vec_env import VecMonitor

    base = tendon_vec()
    probe = SB3Probe(base)
    out = sb3_rollout(VecMonitor(base))
    recorded = [
        (t, i, float(info["episode"]["r"]), int(info["episode"]["l"]))
        for t, (*_, infos) in enumerate(out)
        for i, info in enumerate(infos)
        if "episode" in info
    ]
    assert len(recorded) >= 2 * N and recorded == probe.episodes()
    assert len({t for t, *_ in recorded}) > 1, "episodes ended at different steps"


def test_sb3_vec_normalize_and_frame_stack() -> None:
    from stable_baselines3.common.vec_env import VecFrameStack, VecNormalize

    base = tendon_vec()
    probe = SB3Probe(base)
    norm = VecNormalize(base, clip_obs=10.0)
    out = sb3_rollout(norm)
    obs = np.stack([o[0] for o in out])
    assert np.isfinite(obs).all() and np.abs(obs).max() <= 10.0 and np.isfinite([o[1] for o in out]).all()
    np.testing.assert_array_equal(norm.get_original_obs(), probe.obs[-1])
    base = tendon_vec()
    probe = SB3Probe(base)
    out = sb3_rollout(VecFrameStack(base, n_stack=3))
    d = base.observation_space.shape[0]
    for t, (obs, _, dones, infos) in enumerate(out):
        np.testing.assert_array_equal(obs[:, -d:], probe.obs[t + 1])
        for i in np.flatnonzero(dones):
            assert (obs[i, : 2 * d] == 0).all(), "a new episode's stack starts empty"
            assert infos[i]["terminal_observation"].shape == (3 * d,)


def test_sb3_vec_video_recorder(tmp_path: Path) -> None:
    from stable_baselines3.common.vec_env import VecVideoRecorder

    venv = VecVideoRecorder(
        tendon_vec(render_mode="rgb_array", render_width=48, render_height=48),
        str(tmp_path / "v"),
        record_video_trigger=lambda s: s == 0,
        video_length=40,
    )
    sb3_rollout(venv, 45)
    venv.close()
    videos = list((tmp_path / "v").glob("*.mp4"))
    assert len(videos) == 1 and videos[0].stat().st_size > 1000


# --- CleanRL -----------------------------------------------------------------------------------
def test_the_cleanrl_example_trains_and_records_the_envs_own_episodes(tmp_path: Path) -> None:
    """``examples/cleanrl_ppo.py`` for four rollouts on ``PinchHard-v1``: the episode statistics it
    records equal the raw env's summed rewards and lengths, and it writes its evaluation."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "cleanrl_ppo", Path(__file__).parents[1] / "examples" / "cleanrl_ppo.py"
    )
    assert spec is not None and spec.loader is not None
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    args = example.parse_args(
        [
            "--env-id",
            ENV_ID,
            "--num-envs",
            str(N),
            "--num-steps",
            "160",
            "--total-timesteps",
            # Four rollouts: enough episode ends that one falls beside another env's reset (the case
            # the probe checks), whatever the CPU's float kernels make of the policy's actions.
            str(ROLLOUTS * N * 160),
            "--eval-episodes",
            "8",
            "--out",
            str(tmp_path),
        ]
    )
    probes: list[Probe] = []
    episodes = example.train(args, base=lambda e: probes.append(Probe(e)) or probes[-1])
    (probe,) = probes
    assert probe.coincided and len(episodes) >= N
    assert episodes == [(i, ret, length) for _, i, ret, length in probe.episodes]
    rows = (tmp_path / "eval.csv").read_text().splitlines()
    assert rows[0] == "timesteps,wall_s,mean_return,success_rate" and rows[1].startswith(f"{ROLLOUTS * N * 160},")
    assert (tmp_path / "agent.pt").stat().st_size > 0
