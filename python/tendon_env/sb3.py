"""stable-baselines3 ``VecEnv`` over the native batch: ``TendonVecEnv(num_envs, **PinchEnv kwargs)``.

SB3 semantics: same-step autoreset; ``infos[i]["terminal_observation"]`` holds the last
observation of a finished episode and ``infos[i]["TimeLimit.truncated"]`` tells a time-limit
cut from a termination; ``reset()`` returns only observations (infos in ``reset_infos``);
seeds and options set by ``seed()`` / ``set_options()`` apply at the next ``reset()``. Works
under ``VecNormalize`` and ``VecMonitor``. A diverged env ends its episode as truncated with
``infos[i]["error"]``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvStepReturn

from .vector import ENV_ID, PinchVectorEnv, make_vec

_RESET_KEYS = ("q", "tip_position", "tip_force", "target_force_n")


class TendonVecEnv(VecEnv):
    """N ``Pinch-v1`` envs for SB3, stepped by one Rust call (see the module docstring).

    Args:
        num_envs: number of envs.
        env_id: only ``"tendon_env/Pinch-v1"`` has a native batch.
        **kwargs: ``num_threads``, ``max_episode_steps`` and every ``PinchEnv`` keyword argument.
    """

    def __init__(self, num_envs: int = 1, env_id: str = ENV_ID, **kwargs: Any) -> None:
        kwargs.pop("autoreset_mode", None)
        self.venv: PinchVectorEnv = make_vec(env_id, num_envs, autoreset_mode="same_step", **kwargs)
        super().__init__(num_envs, self.venv.single_observation_space, self.venv.single_action_space)
        self._actions: np.ndarray | None = None
        self._step_keys = [name for name, _ in self.venv.info_fields]

    @property
    def observation_layout(self) -> dict[str, slice]:
        """Name → slice of each observation field."""
        return self.venv.observation_layout

    @property
    def privileged_layout(self) -> dict[str, slice]:
        """Name → slice of each field of the privileged block (``observation_mode="dict"``)."""
        return self.venv.privileged_layout

    # --- the VecEnv protocol ------------------------------------------------------------------
    def reset(self) -> Any:
        obs, _ = self.venv.reset(seed=list(self._seeds), options=[dict(o) for o in self._options])
        self.reset_infos = [self.venv.reset_info(i) for i in range(self.num_envs)]
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions)

    def step_wait(self) -> VecEnvStepReturn:
        if self._actions is None:
            raise RuntimeError("step_wait() called without step_async()")
        obs, rewards, terminated, truncated, vinfos = self.venv.step(self._actions)
        self._actions = None
        dones = terminated | truncated
        infos: list[dict[str, Any]] = []
        for i in range(self.num_envs):
            if dones[i]:
                final = vinfos["final_info"]  # batched like every info: key → array over envs
                info = {k: final[k][i].item() for k in self._step_keys}
                info["terminal_observation"] = vinfos["final_obs"][i]
                info["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
                self.reset_infos[i] = {k: vinfos[k][i] for k in _RESET_KEYS}
            else:
                info = {k: vinfos[k][i].item() for k in self._step_keys}
            if "_error" in vinfos and vinfos["_error"][i]:
                info["error"] = vinfos["error"][i]
            infos.append(info)
        return obs, rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        self.venv.close()

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        """Attributes of the batch (its envs share one configuration); ``config`` keys too."""
        if hasattr(self.venv, attr_name):
            value = getattr(self.venv, attr_name)
        elif attr_name in self.venv.config:
            value = self.venv.config[attr_name]
        else:
            raise AttributeError(f"the Pinch vector env has no attribute {attr_name!r}")
        return [value for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        """Sets a batch-wide attribute (all envs share one configuration): only ``indices=None``."""
        if indices is not None and list(self._get_indices(indices)) != list(range(self.num_envs)):
            raise ValueError("the envs of a batch share one configuration: set_attr applies to all envs (indices=None)")
        setattr(self.venv, attr_name, value)

    def env_method(
        self, method_name: str, *method_args: Any, indices: VecEnvIndices = None, **method_kwargs: Any
    ) -> list[Any]:
        """Calls a batch-level method once and returns its result for every requested env."""
        result = getattr(self.venv, method_name)(*method_args, **method_kwargs)
        return [result for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [self.venv.render_env(i) for i in range(self.num_envs)]
