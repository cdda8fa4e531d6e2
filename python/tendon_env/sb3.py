"""stable-baselines3 ``VecEnv`` over the native batch: ``TendonVecEnv(num_envs, **PinchEnv kwargs)``;
``ConcatVecEnv`` joins batches of different configurations (a training mixture of tiers).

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


class ConcatVecEnv(VecEnv):
    """Several ``VecEnv`` of one observation and action space, as one: env indices follow the
    parts' order (a training mixture, e.g. ``hard`` and ``shapes`` batches side by side).

    ``seed(s)`` seeds part k's envs ``s + offset_k + i``, as one batch of the total size would
    be; observations (arrays or dicts of arrays), rewards, dones and infos are concatenated.
    Layouts and the task spec are the first part's."""

    def __init__(self, parts: Sequence[VecEnv]) -> None:
        if not parts:
            raise ValueError("ConcatVecEnv needs at least one VecEnv")
        first = parts[0]
        for p in parts[1:]:
            if p.observation_space != first.observation_space or p.action_space != first.action_space:
                raise ValueError("ConcatVecEnv's parts must share the observation and action space")
        self.parts = list(parts)
        self._offsets = np.cumsum([0] + [p.num_envs for p in self.parts])
        super().__init__(int(self._offsets[-1]), first.observation_space, first.action_space)

    @property
    def observation_layout(self) -> dict[str, slice]:
        return self.parts[0].observation_layout

    @property
    def privileged_layout(self) -> dict[str, slice]:
        return self.parts[0].privileged_layout

    @property
    def task_spec(self) -> Any:
        from .scripted import task_spec

        return task_spec(self.parts[0])

    def _join(self, values: Sequence[Any]) -> Any:
        if isinstance(values[0], dict):
            return {k: np.concatenate([v[k] for v in values]) for k in values[0]}
        return np.concatenate(values)

    def seed(self, seed: int | None = None) -> Sequence[int | None]:
        if seed is None:  # one draw for the whole batch, as SB3's VecEnv.seed
            seed = int(np.random.randint(0, np.iinfo(np.uint32).max, dtype=np.uint32))
        return [s for k, p in enumerate(self.parts) for s in p.seed(seed + int(self._offsets[k]))]

    def set_options(self, options: list[dict] | dict | None = None) -> None:
        for k, p in enumerate(self.parts):
            p.set_options(options[self._offsets[k] : self._offsets[k + 1]] if isinstance(options, list) else options)

    def reset(self) -> Any:
        obs = self._join([p.reset() for p in self.parts])
        self.reset_infos = [i for p in self.parts for i in p.reset_infos]
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        for k, p in enumerate(self.parts):
            p.step_async(actions[self._offsets[k] : self._offsets[k + 1]])

    def step_wait(self) -> VecEnvStepReturn:
        results = [p.step_wait() for p in self.parts]
        self.reset_infos = [i for p in self.parts for i in p.reset_infos]
        obs = self._join([r[0] for r in results])
        rewards, dones = (np.concatenate([r[j] for r in results]) for j in (1, 2))
        return obs, rewards, dones, [i for r in results for i in r[3]]

    def close(self) -> None:
        for p in self.parts:
            p.close()

    def _where(self, indices: VecEnvIndices) -> list[tuple[VecEnv, list[int]]]:
        """Each part with its own indices among ``indices``."""
        idx = list(self._get_indices(indices))
        out = []
        for k, p in enumerate(self.parts):
            lo, hi = int(self._offsets[k]), int(self._offsets[k + 1])
            mine = [i - lo for i in idx if lo <= i < hi]
            if mine:
                out.append((p, mine))
        return out

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        return [v for p, i in self._where(indices) for v in p.get_attr(attr_name, i)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        for p, i in self._where(indices):
            p.set_attr(attr_name, value, None if len(i) == p.num_envs else i)

    def env_method(
        self, method_name: str, *method_args: Any, indices: VecEnvIndices = None, **method_kwargs: Any
    ) -> list[Any]:
        parts = self._where(indices)
        return [v for p, i in parts for v in p.env_method(method_name, *method_args, indices=i, **method_kwargs)]

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None) -> list[bool]:
        return [v for p, i in self._where(indices) for v in p.env_is_wrapped(wrapper_class, i)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [img for p in self.parts for img in p.get_images()]
