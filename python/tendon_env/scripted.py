"""A scripted pinch on the agent's own interface (normalised x_d / f_d), using only the
observation: approach the object from above, close until the fingertip touches it, then switch
to force control — x_d held at the contact point, f_d along the pad normal at the episode's
target grip force — and hold. This is the paper's intended use of endpoint control ("x_d is set
to x as soon as a stiff contact with friction is realized", Sect. IV).

``ScriptedPinch(env).predict(obs, state, episode_start)`` follows stable-baselines3's policy API,
so it runs on single envs, vector envs and SB3 VecEnvs alike. It reads the observation by name
(the env's ``observation_layout``) and turns SI targets into actions with the task's own map.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import _core


def task_config(env: Any) -> dict[str, Any]:
    """The Pinch configuration of a single env, vector env or SB3 VecEnv (or {} for None)."""
    if env is None:
        return {}
    for obj in (env, getattr(env, "unwrapped", None), getattr(env, "venv", None)):
        if obj is not None and isinstance(getattr(obj, "config", None), dict):
            return obj.config
    venv = getattr(env, "venv", None)
    return task_config(venv) if venv is not None and venv is not env else {}


class ScriptedPinch:
    """The scripted grasp.

    Args:
        env: the env it acts on (single, vector or SB3 VecEnv), for its configuration (action
            boxes); None: the default Pinch-v1 configuration.
        sim_params: the env's tendon-sim parameters, if not the defaults (scene geometry).
        approach_speed_m_s: how fast x_d descends towards the object [m/s].
        contact_force_n: tip force along −z that counts as contact [N].
        lead_m: how far x_d leads the fingertip during the approach [m].
    """

    def __init__(self, env: Any = None, *, sim_params: dict[str, Any] | None = None, approach_speed_m_s: float = 0.015, contact_force_n: float = 0.3, lead_m: float = 0.002) -> None:
        from ._convert import plain

        self._task = _core.Pinch(plain(task_config(env)), plain(sim_params))
        self.layout = {f["name"]: slice(f["start"], f["stop"]) for f in self._task.observation_fields()}
        self.pad_top = np.asarray(self._task.thumb_pad_top_m, dtype=np.float64)
        self.step_m = approach_speed_m_s * self._task.dt_s
        self.contact_force_n = contact_force_n
        self.lead_m = lead_m

    def initial_state(self, n: int) -> dict[str, np.ndarray]:
        """Per-env state: phase (0 approach, 1 hold) and the held x_d."""
        return {"phase": np.zeros(n, dtype=np.int64), "x_d": np.full((n, 3), np.nan)}

    def to_action(self, x_d: np.ndarray, f_d: np.ndarray) -> np.ndarray:
        """SI targets (N, 3) → normalised actions (N, 6) by the task's inverse action map."""
        x_d, f_d = np.atleast_2d(x_d), np.atleast_2d(f_d)
        return np.array([self._task.action_of(x, f) for x, f in zip(x_d.tolist(), f_d.tolist())], dtype=np.float32)

    def predict(self, obs: np.ndarray, state: dict[str, np.ndarray] | None = None, episode_start: np.ndarray | None = None, deterministic: bool = True) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """Actions for a batch (N, obs_len) or a single observation (obs_len,)."""
        single = np.ndim(obs) == 1
        o = np.atleast_2d(np.asarray(obs, dtype=np.float64))
        n, L = len(o), self.layout
        if state is None:
            state = self.initial_state(n)
        if episode_start is not None:
            start = np.atleast_1d(episode_start).astype(bool)
            state["phase"][start] = 0
            state["x_d"][start] = np.nan
        tip, force = o[:, L["tip_position"]], o[:, L["tip_force"]]
        obj = o[:, L["object_rel_pad"]] + self.pad_top
        x_d = state["x_d"]
        f_d = np.zeros((n, 3))
        approaching = state["phase"] == 0
        touched = approaching & (force[:, 2] < -self.contact_force_n)
        state["phase"][touched] = 1
        x_d[touched] = tip[touched]  # freeze x_d at the contact
        still = state["phase"] == 0
        fresh = still & np.isnan(x_d[:, 2])
        x_d[fresh] = tip[fresh]
        # Approach: above the object's centre, descending at a bounded lead ahead of the tip.
        x_d[still, 0] = obj[still, 0]
        x_d[still, 1] = obj[still, 1]
        x_d[still, 2] = np.maximum(x_d[still, 2] - self.step_m, tip[still, 2] - self.lead_m)
        hold = state["phase"] == 1
        f_d[hold, 2] = -o[hold, L["target_force"].start]
        action = self.to_action(x_d, f_d)
        return (action[0] if single else action), state

    def __call__(self, obs: np.ndarray, state: Any = None) -> tuple[np.ndarray, Any]:
        return self.predict(obs, state)
