"""Native vector environment of ``Pinch-v1``: N envs stepped by one Rust call on a thread pool.

``tendon_env.make_vec("tendon_env/Pinch-v1", num_envs=N)`` and
``gymnasium.make_vec("tendon_env/Pinch-v1", num_envs=N, vectorization_mode="vector_entry_point")``
return a :class:`PinchVectorEnv`. Seeding, the time limit, the task rules and autoreset all run
in Rust (``tendon_task::vector``), the resets in parallel too. It is bit-identical to N
single ``Pinch-v1`` envs seeded with ``seed + i`` (Gymnasium's convention), on any number of
threads: the worlds share nothing.

Autoreset: ``autoreset_mode="next_step"`` (Gymnasium's default: the step after an episode ends
resets that env, ignoring its action, and returns reward 0) or ``"same_step"`` (reset at once;
``infos["final_obs"]`` / ``infos["final_info"]`` hold the last observation and info). The
TimeLimit (``max_episode_steps``, default: the task's) is applied inside.

Per-env reset options: ``reset(options=...)`` takes one mapping for every env, a list of N
(mappings or None), or a mapping whose numpy-array values are per env (a leading axis of N: env
i gets row i, ``{"object_size_m": np.array([...])}``) and whose other values apply to every env.

Partial steps: ``step(actions, active)`` (N bools) steps only the active envs, as envpool's
``env_id`` does; the others do nothing (their observation stays, reward 0, no flags, no info),
e.g. the slots of a fixed episode list that have no episode left.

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
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _core
from ._convert import plain
from ._validation import check_choice
from .envs.pinch import action_space_of
from .errors import ConfigError
from .observation import ObservationView, wants_privileged

ENV_ID = "tendon_env/Pinch-v1"
_DTYPES = {"float": np.float64, "bool": np.bool_, "int": np.int64}
_PY = {"float": float, "bool": bool, "int": int}
_MODES = {
    AutoresetMode.NEXT_STEP: "next_step",
    AutoresetMode.SAME_STEP: "same_step",
    "NextStep": "next_step",
    "SameStep": "same_step",
}


def per_env_options(options: Any, n: int) -> Any:
    """``reset`` options for the Rust batch: None, one mapping, or a list of N. In a mapping,
    numpy arrays are per env (their leading axis has length N: env i gets row i) and every other
    value applies to all envs (give a common ``object_offset_m`` as a list)."""
    if not isinstance(options, dict) or not any(isinstance(v, np.ndarray) for v in options.values()):
        return options
    rows: list[dict[str, Any]] = [{} for _ in range(n)]
    for k, v in options.items():
        if isinstance(v, np.ndarray):
            if v.ndim == 0 or len(v) != n:
                raise ValueError(
                    f"options[{k!r}] is per env: its leading axis must have length num_envs={n}, got shape {v.shape}"
                )
            for i in range(n):
                rows[i][k] = v[i]
        else:
            for row in rows:
                row[k] = v
    return rows


class PinchVectorEnv(VectorEnv):
    """N ``Pinch-v1`` envs in one Rust batch (see the module docstring).

    Args:
        num_envs: number of envs N.
        num_threads: threads stepping the batch (0: all cores).
        autoreset_mode: ``"next_step"`` or ``"same_step"`` (or a ``gymnasium.vector.AutoresetMode``).
        max_episode_steps: truncation length (default: the task's ``max_episode_steps``).
        render_mode: ``"rgb_array"`` to render the first ``render_num_envs`` envs.
        observation_mode: ``"flat"`` (a Box) or ``"dict"`` (``{"observation", "privileged"}``,
            see ``tendon_env.observation``; ``final_obs`` entries are such dicts too).
        **kwargs: every keyword argument of :class:`tendon_env.PinchEnv`.

    Attributes:
        observation_layout: name → slice of each field of one env's observation.
        privileged_layout: name → slice of each field of the privileged block.
        config: the full task configuration (defaults filled in).
    """

    def __init__(
        self,
        num_envs: int = 1,
        *,
        num_threads: int = 0,
        autoreset_mode: str | AutoresetMode = "next_step",
        max_episode_steps: int | None = None,
        sim_params: dict[str, Any] | None = None,
        render_mode: str | None = None,
        render_width: int = 256,
        render_height: int = 256,
        render_num_envs: int = 1,
        observation_mode: str = "flat",
        **task_kwargs: Any,
    ) -> None:
        mode = _MODES.get(autoreset_mode, autoreset_mode)
        if render_mode is not None:
            check_choice("render_mode", render_mode, ("rgb_array",))
        self._venv = _core.PinchVector(
            num_envs,
            num_threads,
            mode,
            max_episode_steps,
            plain(task_kwargs),
            plain(sim_params),
            render_width,
            render_height,
            wants_privileged(observation_mode),
        )
        n = self._venv.num_envs
        if not 1 <= render_num_envs <= n:
            raise ValueError(f"render_num_envs={render_num_envs!r} must lie in [1, num_envs={n}]")
        self.render_num_envs = int(render_num_envs)
        self.num_envs = n
        self.autoreset_mode = AutoresetMode.NEXT_STEP if mode == "next_step" else AutoresetMode.SAME_STEP
        self.max_episode_steps = self._venv.max_episode_steps
        self.render_mode = render_mode
        spec = self._venv.spec()
        self.config: dict[str, Any] = spec.config()
        self._view = view = ObservationView(spec, observation_mode)
        self.observation_mode = observation_mode
        self.observation_layout: dict[str, slice] = view.observation_layout
        self.privileged_layout: dict[str, slice] = view.privileged_layout
        self.single_observation_space = view.space
        self.single_action_space = action_space_of(spec)
        self.observation_space = batch_space(self.single_observation_space, n)
        self.action_space = batch_space(self.single_action_space, n)
        self.metadata = {
            "autoreset_mode": self.autoreset_mode,
            "render_modes": ["rgb_array"],
            "render_fps": round(1.0 / spec.dt_s),
        }
        self._info_fields = list(spec.info_fields())
        # The info columns of each kind, and each field's kind and row among them: the step info
        # is cast one kind at a time.
        self._info_kinds: dict[str, list[int]] = {}
        self._info_slots: list[tuple[str, str, int]] = []
        for k, (name, kind) in enumerate(self._info_fields):
            cols = self._info_kinds.setdefault(kind, [])
            self._info_slots.append((name, kind, len(cols)))
            cols.append(k)
        d, k = view.width, len(self._info_fields)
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
    def task_spec(self) -> Any:
        """The task's spec (``tendon_env._core.PinchSpec``), shared by every env."""
        return self._venv.spec()

    @property
    def num_threads(self) -> int:
        """Threads stepping the batch."""
        return self._venv.num_threads

    @property
    def dt(self) -> float:
        """Policy period [s]."""
        return self.task_spec.dt_s

    @property
    def info_fields(self) -> list[tuple[str, str]]:
        """Names and kinds (``float``, ``bool``, ``int``) of the step info's entries."""
        return list(self._info_fields)

    # --- resets -------------------------------------------------------------------------------
    def reset(self, *, seed: int | list[int | None] | None = None, options: Any = None) -> tuple[Any, dict[str, Any]]:
        """Resets every env: env i with ``seed + i`` (or ``seed[i]``) and its options (one mapping
        for all, a list of N, or a mapping of arrays with a leading axis of N)."""
        n = self.num_envs
        seeds = [None] * n if seed is None else [seed + i for i in range(n)] if isinstance(seed, int) else list(seed)
        if len(seeds) != n:
            raise ValueError(f"seed list has length {len(seeds)}, expected num_envs={n}")
        if not self._seeded:  # a fresh env without a seed gets one from the OS
            seeds = [s if s is not None else secrets.randbits(63) for s in seeds]
        self._venv.reset(seeds, plain(per_env_options(options, n)), self._obs)
        self._seeded = True
        infos: dict[str, Any] = {}
        for i in range(n):
            infos = self._add_info(infos, self._venv.reset_info(i), i)
        return self._view.split(self._obs), infos

    def reset_env(
        self, i: int, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        """Resets env ``i`` alone to the episode of ``seed`` (None: the next of its stream), e.g.
        to schedule a fixed list of episodes over the envs; returns its observation and info."""
        if seed is None and not self._seeded:
            seed = secrets.randbits(63)
        row = np.zeros(self._obs.shape[1], np.float32)
        self._venv.reset_env(i, seed, plain(options), row)
        self._obs[i] = row
        return self._view.split(row), self._venv.reset_info(i)

    def reset_info(self, i: int) -> dict[str, Any]:
        """What env ``i``'s last reset reported (its rest state and drawn episode), as one dict."""
        return self._venv.reset_info(i)

    # --- steps --------------------------------------------------------------------------------
    def step(self, actions: Any, active: Any = None) -> tuple[Any, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Gymnasium's ``step``; ``active`` (N bools, default all) steps only the envs where it is
        true, as envpool's ``env_id`` does: the others do nothing (no step, no autoreset, their
        action rows are not read, their observation stays, reward 0, flags false, no info), so a
        caller scheduling a fixed list of episodes does not simulate slots it has no episode
        for. An env's trajectory does not depend on which others are active."""
        n = self.num_envs
        if active is not None:
            active = np.asarray(active)
            if active.shape != (n,) or active.dtype != np.bool_:
                raise ConfigError(
                    f"active must be {n} bools (one per env), got shape {active.shape} of {active.dtype}",
                    field="active",
                    value=repr(active),
                )
            active = np.ascontiguousarray(active)
        errors = self._venv.step(
            actions,
            self._obs,
            self._rewards,
            self._terminated,
            self._truncated,
            self._infos,
            self._stepped,
            self._reset,
            self._final,
            active,
        )
        obs = self._view.split(self._obs)
        infos: dict[str, Any] = {}
        stepped, reset = self._stepped, self._reset
        if self.autoreset_mode == AutoresetMode.NEXT_STEP:
            for i in np.flatnonzero(reset):
                infos = self._add_info(infos, self._venv.reset_info(int(i)), int(i))
        # Rows with a step info: every stepped env, but in same-step mode not the finished ones
        # (their step info only lives in final_info, as in Gymnasium).
        has_info = stepped & ~reset if self.autoreset_mode == AutoresetMode.SAME_STEP else stepped
        if has_info.any():
            infos = self._step_infos(infos, has_info)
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
                infos = self._add_info(
                    infos, {"final_obs": self._view.split(self._final[i]), "final_info": final_info}, i
                )
                infos = self._add_info(infos, self._venv.reset_info(i), i)
        return obs, self._rewards.copy(), self._terminated.copy(), self._truncated.copy(), infos

    def _step_infos(self, infos: dict[str, Any], rows: np.ndarray) -> dict[str, Any]:
        """Adds the step info of ``rows`` to ``infos`` (Gymnasium's vector layout: an array per field
        and its ``_`` mask, in the spec's field order), with one cast per kind of field rather than
        a few array operations per field: this runs every step."""
        n = self.num_envs
        values, masks = {}, {}
        for kind, cols in self._info_kinds.items():
            values[kind] = np.zeros((len(cols), n), dtype=_DTYPES[kind])
            values[kind][:, rows] = self._infos[rows][:, cols].T
            masks[kind] = np.zeros((len(cols), n), dtype=bool)
            masks[kind][:, rows] = True
        for name, kind, j in self._info_slots:
            if name in infos:  # a reset info already holds this key for other rows
                infos[name][rows], infos[f"_{name}"][rows] = values[kind][j, rows], True
            else:
                infos[name], infos[f"_{name}"] = values[kind][j], masks[kind][j]
        return infos

    def readouts(self, i: int) -> dict[str, np.ndarray]:
        """Env ``i``'s named simulation readouts after the last reset or step (palm frame, SI)."""
        flat = self._venv.readouts(i)
        return {k: flat[a:b] for k, (a, b) in _core.readout_layout(self.task_spec.tendons).items()}

    # --- rendering ----------------------------------------------------------------------------
    def render(self) -> tuple[np.ndarray, ...] | None:
        """Frames of the first ``render_num_envs`` envs (``render_mode="rgb_array"``)."""
        if self.render_mode is None:
            return None
        return tuple(self._venv.render(i) for i in range(self.render_num_envs))

    def render_env(self, i: int, width: int | None = None, height: int | None = None) -> np.ndarray:
        """An RGB frame of env ``i`` (any render mode; the render size unless given)."""
        return self._venv.render(i, width, height)


def make_vec(env_id: str = ENV_ID, num_envs: int = 1, **kwargs: Any) -> PinchVectorEnv:
    """The native vector env of ``env_id`` (only ``tendon_env/Pinch-v1`` has one)."""
    if env_id != ENV_ID:
        raise ConfigError(
            f"no native vector env for {env_id!r}; use gymnasium.make_vec(..., vectorization_mode='sync')",
            field="env_id",
            value=repr(env_id),
        )
    return PinchVectorEnv(num_envs, **kwargs)
