"""RLlib (Ray ≥ 2.61, new API stack) over the native vector env, and the exported-policy format.

``pip install "tendon_env[ray]"``. :func:`register` makes ``"tendon_env/Pinch-v1"`` an RLlib env
whose EnvRunners each hold one :class:`~tendon_env.PinchVectorEnv` (RLlib calls its vector entry
point with ``gym_env_vectorize_mode="vector_entry_point"``: one Rust call steps all the runner's
envs). RLlib expects Gymnasium's next-step autoreset, the vector env's default.

:func:`export` writes a trained policy as a directory that :class:`RLlibPolicy` loads without the
algorithm: the RLModule, the MeanStdFilter statistics of the observations (RLlib's
env-to-module connector, merged over the EnvRunners), the reward normalisation's statistics when
training normalised rewards (``reward_statistics.json``), the action space and the config it was
trained with. ``training/benchmark.py --policy DIR`` and ``training/train.py``'s evaluation use
it through :meth:`RLlibPolicy.predict` (the SB3 signature).
"""

from __future__ import annotations

import json
import pickle
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from .vector import ENV_ID, PinchVectorEnv

RLLIB_ENV = "tendon_env_rllib_pinch"
FORMAT = {"format": "tendon_env-rllib-policy", "version": 1}
MARKER = "rllib_policy.json"


#: The env-config key of :func:`_create` that turns reward normalisation on (its discount γ).
NORMALIZE_REWARD = "normalize_reward_gamma"


def _create(ctx: Any) -> gym.Env | gym.vector.VectorEnv:
    """RLlib's env creator: the vector env when RLlib asks for ``num_envs`` envs. With
    ``normalize_reward_gamma`` in the env config, rewards are scaled by the running std of the
    discounted return (Gymnasium's ``NormalizeReward``, as SB3's ``VecNormalize`` does; RLlib's new
    stack has no reward connector). Each EnvRunner keeps its own statistics."""
    kwargs = dict(ctx)
    num_envs = kwargs.pop("num_envs", None)
    gamma = kwargs.pop(NORMALIZE_REWARD, None)
    if num_envs is None:
        env = gym.make(ENV_ID, **kwargs)
        return env if gamma is None else gym.wrappers.NormalizeReward(env, gamma=float(gamma))
    venv = PinchVectorEnv(int(num_envs), **kwargs)
    return venv if gamma is None else gym.wrappers.vector.NormalizeReward(venv, gamma=float(gamma))


def _return_rms(runner: Any) -> tuple[float, float, float] | None:
    """(mean, var, count) of the discounted-return statistics of an EnvRunner's env, or None."""
    env = getattr(runner, "env", None)
    while env is not None:
        rms = getattr(env, "return_rms", None)
        if rms is not None:
            return float(np.squeeze(rms.mean)), float(np.squeeze(rms.var)), float(rms.count)
        env = getattr(env, "env", None)
    return None


def reward_statistics(algo: Any) -> dict[str, Any] | None:
    """The reward normalisation's statistics of every EnvRunner, and their merge (the running
    std that scaled the rewards the learner saw), or None without reward normalisation."""
    from gymnasium.wrappers.utils import RunningMeanStd

    per_runner = [s for s in algo.env_runner_group.foreach_env_runner(_return_rms) if s is not None]
    if not per_runner:
        return None
    merged = RunningMeanStd(shape=())
    merged.count = 0.0
    for mean, var, count in per_runner:
        merged.update_from_moments(np.float64(mean), np.float64(var), count)
    return {
        "return_mean": float(merged.mean),
        "return_var": float(merged.var),
        "count": float(merged.count),
        "reward_scale": float(1.0 / np.sqrt(merged.var + 1e-8)),
        "per_env_runner": [{"return_mean": m, "return_var": v, "count": c} for m, v, c in per_runner],
    }


def register() -> str:
    """Registers the RLlib env (in the calling process; RLlib re-registers it on its workers)
    and returns its name for ``AlgorithmConfig.environment(env=...)``."""
    from ray.tune.registry import register_env

    register_env(RLLIB_ENV, _create)
    return RLLIB_ENV


def is_exported(path: str | Path) -> bool:
    return (Path(path) / MARKER).is_file()


def _mean_std_filter(algo: Any) -> Any:
    """The MeanStdFilter piece of the local EnvRunner's env-to-module pipeline (its state is the
    merge over all EnvRunners after every training iteration), or None."""
    from ray.rllib.connectors.env_to_module.mean_std_filter import MeanStdFilter

    pipeline = algo.env_runner._env_to_module
    return next((c for c in pipeline.connectors if isinstance(c, MeanStdFilter)), None)


def export(algo: Any, out: str | Path, config: dict[str, Any]) -> Path:
    """Writes the algorithm's current policy to ``out`` (see the module docstring)."""
    out = Path(out).resolve()  # RLlib's pyarrow filesystem wants absolute paths
    out.mkdir(parents=True, exist_ok=True)
    module = algo.get_module()
    module.save_to_path(str(out / "rl_module"))
    filt = _mean_std_filter(algo)
    with open(out / "obs_filter.pkl", "wb") as f:
        # RLlib's own filter object (running mean/std and clip), as the EnvRunners apply it.
        pickle.dump(None if filt is None else next(iter(filt._filters.values())), f)
    with open(out / "spaces.pkl", "wb") as f:
        pickle.dump((module.observation_space, module.action_space), f)
    rewards = reward_statistics(algo)
    if rewards is not None:  # what training scaled its rewards by; acting does not need it
        (out / "reward_statistics.json").write_text(json.dumps(rewards, indent=1))
    import yaml

    (out / "config.yaml").write_text(yaml.safe_dump(config, sort_keys=False))
    (out / MARKER).write_text(json.dumps(FORMAT))
    return out


class RLlibPolicy:
    """A policy exported by :func:`export`, acting on raw ``Pinch-v1`` observations of N envs.

    ``predict(obs, deterministic=True)`` returns ``(actions, None)`` as SB3's models do; the
    deterministic action is the mean of the Gaussian, mapped to the action space as RLlib's
    module-to-env connector maps it (``normalize_actions``: clip to [-1, 1], then unsquash).
    """

    def __init__(self, path: str | Path) -> None:
        import torch
        from ray.rllib.core.rl_module.rl_module import RLModule

        path = Path(path).resolve()
        meta = json.loads((path / MARKER).read_text())
        if meta != FORMAT:
            raise ValueError(f"{path}: exported policy format {meta}, expected {FORMAT}")
        self._torch = torch
        self.module = RLModule.from_checkpoint(str(path / "rl_module"))
        self.module.eval()
        with open(path / "spaces.pkl", "rb") as f:
            self.observation_space, self.action_space = pickle.load(f)
        with open(path / "obs_filter.pkl", "rb") as f:
            self._filter = pickle.load(f)  # ray.rllib.utils.filter.MeanStdFilter, or None
        self._dist = self.module.get_inference_action_dist_cls()

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        obs = np.asarray(obs, np.float32)
        return obs if self._filter is None else self._filter(obs, update=False)

    def predict(
        self, obs: np.ndarray, state: Any = None, episode_start: Any = None, deterministic: bool = True
    ) -> tuple[np.ndarray, None]:
        from ray.rllib.core.columns import Columns
        from ray.rllib.utils.spaces.space_utils import unsquash_action

        torch = self._torch
        with torch.no_grad():
            out = self.module.forward_inference({Columns.OBS: torch.from_numpy(self.normalize(obs))})
            dist = self._dist.from_logits(out[Columns.ACTION_DIST_INPUTS])
            action = (dist.to_deterministic() if deterministic else dist).sample().numpy()
        return unsquash_action(action, self.action_space).astype(np.float32), None
