"""Native vector environment of ``Pinch-v0``: N envs stepped by one Rust call on a thread pool.

``tendon_env.make_vec("tendon_env/Pinch-v0", num_envs=N)`` and
``gymnasium.make_vec("tendon_env/Pinch-v0", num_envs=N, vectorization_mode="vector_entry_point")``
return a :class:`PinchVectorEnv`. It is bit-identical to N single ``Pinch-v0`` envs seeded with
``seed + i`` (Gymnasium's convention), on any number of threads: the worlds share nothing and
the task rules are the same row-wise numpy code (``envs/pinch_task.py``).

Autoreset: ``autoreset_mode="next_step"`` (Gymnasium's default: the step after an episode ends
resets that env, ignoring its action, and returns reward 0) or ``"same_step"`` (reset at once;
``infos["final_obs"]`` / ``infos["final_info"]`` hold the last observation and info). The
TimeLimit (``max_episode_steps``, default 250) is applied inside.

Faults: an env whose simulation diverges ends its episode with ``truncated=True`` and
``infos["error"]`` holding the message (mask ``infos["_error"]``); its observation is its last
valid state, and it is reset like any finished env. The other envs are not disturbed.
"""

from __future__ import annotations

import json
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _core
from ._validation import check_choice, check_number, reject_unknown
from .envs.pinch import PinchEnv, observation_box, pinch_kwargs
from .envs.pinch_task import OPTIONS, REWARD_TERMS, PinchTask
from .errors import ConfigError

_STEP_KEYS = (*(f"reward_{t}" for t in REWARD_TERMS), "is_success", "grip_force_n", "target_force_n", "slip_m", "in_contact", "object_fell",
              "tension_saturated_ticks", "tendon_range_ticks", "torque_scaled_ticks", "peak_tendon_force_n")


class PinchVectorEnv(VectorEnv):
    """N ``Pinch-v0`` envs in one Rust batch (see the module docstring).

    Args:
        num_envs: number of envs N.
        num_threads: threads stepping the batch (0: all cores).
        autoreset_mode: ``"next_step"`` or ``"same_step"``.
        max_episode_steps: truncation length (the registered TimeLimit of Pinch-v0).
        render_mode: ``"rgb_array"`` to render the first ``render_num_envs`` envs.
        **kwargs: every keyword argument of :class:`tendon_env.PinchEnv`.
    """

    def __init__(self, num_envs: int = 1, *, num_threads: int = 0, autoreset_mode: str | AutoresetMode = "next_step", max_episode_steps: int = 250,
                 sim_params: dict[str, Any] | None = None, render_mode: str | None = None, render_width: int = 256, render_height: int = 256,
                 render_num_envs: int = 1, **task_kwargs: Any) -> None:
        self.num_envs = int(check_number("num_envs", num_envs, lo=1, hi=1_000_000, integer=True))
        check_number("num_threads", num_threads, lo=0, hi=1024, integer=True)
        mode = autoreset_mode.value if isinstance(autoreset_mode, AutoresetMode) else autoreset_mode
        mode = {"next_step": "NextStep", "same_step": "SameStep"}.get(mode, mode)
        check_choice("autoreset_mode", mode, ("NextStep", "SameStep"))
        self.autoreset_mode = AutoresetMode(mode)
        self.max_episode_steps = int(check_number("max_episode_steps", max_episode_steps, lo=1, integer=True))
        self.render_num_envs = int(check_number("render_num_envs", render_num_envs, lo=1, hi=self.num_envs, integer=True))
        # One single env validates every kwarg and provides the spaces and the nominal parameters.
        self._proto = PinchEnv(sim_params=sim_params, render_mode=render_mode, render_width=render_width, render_height=render_height, **task_kwargs)
        cfg = self._proto.config
        self.render_mode = render_mode
        self.metadata = {"autoreset_mode": self.autoreset_mode, "render_modes": ["rgb_array"], "render_fps": 50}
        self._batch = _core.Batch(self.num_envs, int(num_threads), json.dumps(sim_params or {}), "{}", "cartesian", cfg["controller"], "rapier")
        p = self._proto
        self._task = PinchTask(self.num_envs, layout=p._layout, step_fields=p._step_fields, nominal=p._nominal, object_shape=cfg["object_shape"], ranges=cfg["ranges"],
                               weights=cfg["weights"], withdraw_step=p._task.withdraw_step, hold_window=p._task.hold_window)
        self.single_observation_space = p.observation_space
        self.single_action_space = p.action_space
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._lo, self._hi = p._obs_lo, p._obs_hi
        n, length = self.num_envs, self._batch.readout_len
        self._ro = np.zeros((n, length))
        self._summary = np.zeros((n, 5))
        self._rngs: list[np.random.Generator | None] = [None] * n
        self._autoreset = np.zeros(n, dtype=bool)
        self._all = np.arange(n)
        self.spec = gym.spec("tendon_env/Pinch-v0") if "tendon_env/Pinch-v0" in gym.registry else None

    @property
    def num_threads(self) -> int:
        """Threads stepping the batch."""
        return self._batch.num_threads

    # --- resets -------------------------------------------------------------------------------
    def _reset_env(self, i: int, seed: int | None, options: dict[str, Any]) -> dict[str, Any]:
        if seed is not None or self._rngs[i] is None:
            self._rngs[i], _ = seeding.np_random(seed)
        episode, target_force = self._task.draw(self._rngs[i], options)
        self._batch.reset_with(i, json.dumps(episode))
        self._batch.readouts_into(self._ro)  # cheap; keeps the one-buffer invariant simple
        self._task.begin(i, episode, target_force, self._ro[i])
        L = self._proto._layout
        return {"q": self._ro[i, L["q"]].copy(), "tip_position": self._ro[i, L["tip_position"]].copy(), "tip_force": self._ro[i, L["tip_force"]].copy(),
                "target_force_n": target_force, "episode": episode}

    def reset(self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        n = self.num_envs
        seeds = [None] * n if seed is None else [seed + i for i in range(n)] if isinstance(seed, int) else list(seed)
        if len(seeds) != n:
            raise ValueError(f"seed list has length {len(seeds)}, expected num_envs={n}")
        options = dict(options or {})
        reject_unknown("reset option", options, OPTIONS)
        infos: dict[str, Any] = {}
        for i in range(n):
            infos = self._add_info(infos, self._reset_env(i, seeds[i], options), i)
        self._autoreset[:] = False
        return self._observe(), infos

    # --- steps --------------------------------------------------------------------------------
    def _observe(self) -> np.ndarray:
        return np.clip(self._task.observe(self._ro), self._lo, self._hi).astype(np.float32)

    def _step_info(self, arrays: dict[str, np.ndarray], k: int) -> dict[str, Any]:
        return {key: arrays[key][k].item() for key in _STEP_KEYS}

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        n = self.num_envs
        a = np.asarray(actions)
        if a.dtype.kind not in "fiu":
            raise TypeError(f"actions must be real-valued, got dtype {a.dtype}")
        if a.shape != (n, 6):
            raise ValueError(f"actions must have shape {(n, 6)}, got {a.shape}")
        a = a.astype(np.float64)
        bad = ~np.isfinite(a)
        if bad.any():
            rows, cols = np.nonzero(bad)
            raise ValueError(f"actions have non-finite entries at (env, index) {list(zip(rows.tolist(), cols.tolist()))}")
        infos: dict[str, Any] = {}
        rewards = np.zeros(n)
        terminated = np.zeros(n, dtype=bool)
        truncated = np.zeros(n, dtype=bool)
        resetting = self._autoreset.copy() if self.autoreset_mode == AutoresetMode.NEXT_STEP else np.zeros(n, dtype=bool)
        for i in np.flatnonzero(resetting):
            infos = self._add_info(infos, self._reset_env(int(i), None, {}), int(i))
        active = ~resetting
        for i in np.flatnonzero(active & self._task.withdraw_now()):
            self._batch.set_support(int(i), False)
        errors = self._batch.step(self._task.targets(a), active, self._ro, self._summary)
        rows = np.flatnonzero(active)
        failed = np.zeros(n, dtype=bool)
        for i, _ in errors:
            failed[i] = True
            self._summary[i, 0] = 1.0  # a nominal tick count keeps the saturation term finite
        if rows.size:
            r, fell, arrays = self._task.after_step(a, self._ro, self._summary, rows)
            rewards[rows] = r
            terminated[rows] = fell
            truncated[rows] = self._task.steps[rows] >= self.max_episode_steps
            truncated |= failed
            for key in _STEP_KEYS:
                val = arrays[key]
                if key not in infos:  # a reset info may already hold this key for other rows
                    infos[key], infos[f"_{key}"] = np.zeros(n, dtype=val.dtype), np.zeros(n, dtype=bool)
                infos[key][rows] = val
                infos[f"_{key}"][rows] = True
        if errors:
            err = np.full(n, None, dtype=object)
            for i, e in errors:
                err[i] = str(e)
            infos["error"], infos["_error"] = err, failed
        obs = self._observe()
        done = terminated | truncated
        if self.autoreset_mode == AutoresetMode.NEXT_STEP:
            self._autoreset = done
        else:
            k_of = {int(i): k for k, i in enumerate(rows)}
            for i in np.flatnonzero(done):
                i = int(i)
                final_info = self._step_info(arrays, k_of[i])
                for key in _STEP_KEYS:  # as in Gymnasium: the step info only lives in final_info
                    infos[key][i] = 0
                    infos[f"_{key}"][i] = False
                infos = self._add_info(infos, {"final_obs": obs[i].copy(), "final_info": final_info}, i)
                infos = self._add_info(infos, self._reset_env(i, None, {}), i)
            if done.any():
                obs[done] = self._observe()[done]
        return obs, rewards, terminated, truncated, infos

    # --- rendering ----------------------------------------------------------------------------
    def render(self) -> tuple[np.ndarray, ...] | None:
        """Frames of the first ``render_num_envs`` envs (``render_mode="rgb_array"``)."""
        if self.render_mode is None:
            return None
        return tuple(self._batch.render(i, self._proto.render_width, self._proto.render_height) for i in range(self.render_num_envs))

    def close_extras(self, **kwargs: Any) -> None:
        self._proto.close()


def make_vec(env_id: str = "tendon_env/Pinch-v0", num_envs: int = 1, **kwargs: Any) -> PinchVectorEnv:
    """The native vector env of ``env_id`` (only ``tendon_env/Pinch-v0`` has one)."""
    if env_id != "tendon_env/Pinch-v0":
        raise ConfigError(f"no native vector env for {env_id!r}; use gymnasium.make_vec(..., vectorization_mode='sync')", field="env_id", value=repr(env_id))
    return PinchVectorEnv(num_envs, **kwargs)
