"""Native vector environment of ``Pinch-v1``: N envs stepped by one Rust call on a thread pool.

``tendon_env.make_vec("tendon_env/Pinch-v1", num_envs=N)`` and
``gymnasium.make_vec("tendon_env/Pinch-v1", num_envs=N, vectorization_mode="vector_entry_point")``
return a :class:`PinchVectorEnv`. Seeding, the time limit, the task rules and autoreset all run
in Rust (``tendon_sim::task::vector``), the resets in parallel too. It is bit-identical to N
single ``Pinch-v1`` envs seeded with ``seed + i`` (Gymnasium's convention), on any number of
threads: the worlds share nothing.

Autoreset: ``autoreset_mode="next_step"`` (Gymnasium's default: the step after an episode ends
resets that env, ignoring its action, and returns reward 0) or ``"same_step"`` (reset at once;
``infos["final_obs"]`` / ``infos["final_info"]`` hold the last observation and info). The
TimeLimit (``max_episode_steps``, default 250) is applied inside.

Faults: an env whose simulation diverges ends its episode with ``truncated=True`` and
``infos["error"]`` holding the message (mask ``infos["_error"]``); its observation is its last
valid state, and it is reset like any finished env. The other envs are not disturbed.
"""

from __future__ import annotations

import copy
import secrets
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _core
from ._convert import plain
from ._validation import check_choice, check_number
from .envs.pinch import spaces_of
from .errors import ConfigError

ENV_ID = "tendon_env/Pinch-v1"
_DTYPES = {"float": np.float64, "bool": np.bool_, "int": np.int64}
_PY = {"float": float, "bool": bool, "int": int}


class PinchVectorEnv(VectorEnv):
    """N ``Pinch-v1`` envs in one Rust batch (see the module docstring).

    Args:
        num_envs: number of envs N.
        num_threads: threads stepping the batch (0: all cores).
        autoreset_mode: ``"next_step"`` or ``"same_step"`` (or a ``gymnasium.vector.AutoresetMode``).
        max_episode_steps: truncation length (the registered TimeLimit of Pinch-v1).
        render_mode: ``"rgb_array"`` to render the first ``render_num_envs`` envs.
        **kwargs: every keyword argument of :class:`tendon_env.PinchEnv`.

    Attributes:
        observation_layout: name → slice of each field of one env's observation.
        config: the full task configuration (defaults filled in).
    """

    def __init__(
        self,
        num_envs: int = 1,
        *,
        num_threads: int = 0,
        autoreset_mode: str | AutoresetMode = "next_step",
        max_episode_steps: int = 250,
        sim_params: dict[str, Any] | None = None,
        render_mode: str | None = None,
        render_width: int = 256,
        render_height: int = 256,
        render_num_envs: int = 1,
        **task_kwargs: Any,
    ) -> None:
        n = int(check_number("num_envs", num_envs, lo=1, hi=1_000_000, integer=True))
        check_number("num_threads", num_threads, lo=0, hi=1024, integer=True)
        check_number("max_episode_steps", max_episode_steps, lo=1, integer=True)
        mode = autoreset_mode.value if isinstance(autoreset_mode, AutoresetMode) else autoreset_mode
        mode = {"NextStep": "next_step", "SameStep": "same_step"}.get(mode, mode)
        check_choice("autoreset_mode", mode, ("next_step", "same_step"))
        if render_mode is not None:
            check_choice("render_mode", render_mode, ("rgb_array",))
        if sim_params is not None and not isinstance(sim_params, dict):
            raise ConfigError(
                "sim_params must be a dict of tendon-sim parameters", field="sim_params", value=repr(sim_params)
            )
        self.render_num_envs = int(check_number("render_num_envs", render_num_envs, lo=1, hi=n, integer=True))
        self.render_width = int(check_number("render_width", render_width, lo=1, hi=4096, integer=True))
        self.render_height = int(check_number("render_height", render_height, lo=1, hi=4096, integer=True))
        self._venv = _core.PinchVector(
            n, int(num_threads), mode, int(max_episode_steps), plain(task_kwargs), plain(sim_params)
        )
        self.num_envs = n
        self.autoreset_mode = AutoresetMode.NEXT_STEP if mode == "next_step" else AutoresetMode.SAME_STEP
        self.max_episode_steps = int(max_episode_steps)
        self.render_mode = render_mode
        self.config: dict[str, Any] = self._venv.config()
        self.observation_layout: dict[str, slice]
        self.observation_layout, self.single_observation_space = spaces_of(self._venv.observation_fields())
        self.single_action_space = spaces.Box(-1.0, 1.0, (6,), np.float32)
        self.observation_space = batch_space(self.single_observation_space, n)
        self.action_space = batch_space(self.single_action_space, n)
        self.metadata = {
            "autoreset_mode": self.autoreset_mode,
            "render_modes": ["rgb_array"],
            "render_fps": round(1.0 / self._venv.dt_s),
        }
        self._info_fields = [(name, kind) for name, kind in self._venv.info_fields()]
        d, k = self._venv.obs_len, self._venv.info_len
        self._obs = np.zeros((n, d), np.float32)
        self._final = np.zeros((n, d), np.float32)
        self._rewards = np.zeros(n)
        self._terminated = np.zeros(n, bool)
        self._truncated = np.zeros(n, bool)
        self._infos = np.zeros((n, k))
        self._stepped = np.zeros(n, bool)
        self._reset = np.zeros(n, bool)
        self._seeded = False
        self.spec = gym.spec(ENV_ID) if ENV_ID in gym.registry else None

    def __copy__(self) -> PinchVectorEnv:
        # A shallow copy would share the Rust worlds: copies are always independent.
        return copy.deepcopy(self)

    @property
    def num_threads(self) -> int:
        """Threads stepping the batch."""
        return self._venv.num_threads

    @property
    def dt(self) -> float:
        """Policy period [s]."""
        return self._venv.dt_s

    # --- resets -------------------------------------------------------------------------------
    def reset(
        self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Resets every env: env i with ``seed + i`` (or ``seed[i]``), the same ``options`` for all."""
        n = self.num_envs
        seeds = [None] * n if seed is None else [seed + i for i in range(n)] if isinstance(seed, int) else list(seed)
        if len(seeds) != n:
            raise ValueError(f"seed list has length {len(seeds)}, expected num_envs={n}")
        if not self._seeded:  # a fresh env without a seed gets one from the OS
            seeds = [s if s is not None else secrets.randbits(63) for s in seeds]
        self._venv.reset(seeds, plain(options or {}), self._obs)
        self._seeded = True
        infos: dict[str, Any] = {}
        for i in range(n):
            infos = self._add_info(infos, self._venv.reset_info(i), i)
        return self._obs.copy(), infos

    def reset_env(
        self, i: int, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Resets env ``i`` alone to the episode of ``seed`` (None: the next of its stream), e.g.
        to schedule a fixed list of episodes over the envs; returns its observation and info."""
        check_number("i", i, lo=0, hi=self.num_envs - 1, integer=True)
        if seed is None and not self._seeded:
            seed = secrets.randbits(63)
        self._venv.reset_env(int(i), seed, plain(options), self._obs[i])
        return self._obs[i].copy(), self._venv.reset_info(int(i))

    # --- steps --------------------------------------------------------------------------------
    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        n = self.num_envs
        a = np.asarray(actions)
        if a.dtype.kind not in "fiu":
            raise TypeError(f"actions must be real-valued, got dtype {a.dtype}")
        if a.shape != (n, 6):
            raise ValueError(f"actions must have shape {(n, 6)}, got {a.shape}")
        a = np.ascontiguousarray(a, dtype=np.float64)
        bad = ~np.isfinite(a)
        if bad.any():
            rows, cols = np.nonzero(bad)
            raise ValueError(
                f"actions have non-finite entries at (env, index) {list(zip(rows.tolist(), cols.tolist()))}"
            )
        errors = self._venv.step(
            a,
            self._obs,
            self._rewards,
            self._terminated,
            self._truncated,
            self._infos,
            self._stepped,
            self._reset,
            self._final,
        )
        obs = self._obs.copy()
        infos: dict[str, Any] = {}
        stepped, reset = self._stepped, self._reset
        if self.autoreset_mode == AutoresetMode.NEXT_STEP:
            for i in np.flatnonzero(reset):
                infos = self._add_info(infos, self._venv.reset_info(int(i)), int(i))
        # Rows with a step info: every stepped env, but in same-step mode not the finished ones
        # (their step info only lives in final_info, as in Gymnasium).
        has_info = stepped & ~reset if self.autoreset_mode == AutoresetMode.SAME_STEP else stepped
        if has_info.any():
            for k, (name, kind) in enumerate(self._info_fields):
                if name not in infos:  # a reset info may already hold this key for other rows
                    infos[name], infos[f"_{name}"] = np.zeros(n, dtype=_DTYPES[kind]), np.zeros(n, dtype=bool)
                infos[name][has_info] = self._infos[has_info, k]
                infos[f"_{name}"][has_info] = True
        if errors:
            err = np.full(n, None, dtype=object)
            mask = np.zeros(n, dtype=bool)
            for i, e in errors:
                err[i], mask[i] = str(e), True
            infos["error"], infos["_error"] = err, mask
        if self.autoreset_mode == AutoresetMode.SAME_STEP:
            for i in np.flatnonzero(reset):
                i = int(i)
                final_info = {name: _PY[kind](self._infos[i, k]) for k, (name, kind) in enumerate(self._info_fields)}
                infos = self._add_info(infos, {"final_obs": self._final[i].copy(), "final_info": final_info}, i)
                infos = self._add_info(infos, self._venv.reset_info(i), i)
        return obs, self._rewards.copy(), self._terminated.copy(), self._truncated.copy(), infos

    def readouts(self, i: int) -> dict[str, np.ndarray]:
        """Env ``i``'s named simulation readouts after the last reset or step (palm frame, SI)."""
        flat = self._venv.readouts(int(i))
        return {k: flat[a:b] for k, (a, b) in _core.readout_layout(self._venv.tendons).items()}

    # --- rendering ----------------------------------------------------------------------------
    def render(self) -> tuple[np.ndarray, ...] | None:
        """Frames of the first ``render_num_envs`` envs (``render_mode="rgb_array"``)."""
        if self.render_mode is None:
            return None
        return tuple(self._venv.render(i, self.render_width, self.render_height) for i in range(self.render_num_envs))

    def render_env(self, i: int, width: int | None = None, height: int | None = None) -> np.ndarray:
        """An RGB frame of env ``i`` (any render mode)."""
        return self._venv.render(int(i), int(width or self.render_width), int(height or self.render_height))


def make_vec(env_id: str = ENV_ID, num_envs: int = 1, **kwargs: Any) -> PinchVectorEnv:
    """The native vector env of ``env_id`` (only ``tendon_env/Pinch-v1`` has one)."""
    if env_id != ENV_ID:
        raise ConfigError(
            f"no native vector env for {env_id!r}; use gymnasium.make_vec(..., vectorization_mode='sync')",
            field="env_id",
            value=repr(env_id),
        )
    return PinchVectorEnv(num_envs, **kwargs)
