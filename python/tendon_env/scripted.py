"""A scripted pinch on the agent's own interface (normalised x_d / f_d), using only the
observation: approach the object from above, close until the fingertip touches it, then switch
to force control — x_d held at the contact point, f_d along the pad normal at the episode's
target grip force — and hold. This is the paper's intended use of endpoint control ("x_d is set
to x as soon as a stiff contact with friction is realized", Sect. IV).

``ScriptedPinch().predict(obs, state, episode_start)`` follows stable-baselines3's policy API, so
it runs on single envs, vector envs and SB3 VecEnvs alike.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .envs.pinch_task import FORCE_HIGH_N, FORCE_LOW_N, WORKSPACE_CENTER_M, WORKSPACE_HALF_M

# Observation layout of Pinch-v0 with 8 tendons (see PinchEnv's docstring).
TIP = slice(16, 19)
TIP_FORCE = slice(22, 25)
OBJECT_REL_PAD = slice(25, 28)
TARGET_FORCE = 35


class ScriptedPinch:
    """The scripted grasp.

    Args:
        thumb_pad_top_m: the thumb pad's top centre in the palm frame [m] (scene geometry, the
            default of ``SceneParams``): turns the observed object position into the palm frame.
        approach_speed_m_s: how fast x_d descends towards the object [m/s].
        contact_force_n: tip force along −z that counts as contact [N].
        lead_m: how far x_d leads the fingertip during the approach [m].
    """

    def __init__(self, thumb_pad_top_m: tuple[float, float, float] = (0.047, 0.0, -0.112), approach_speed_m_s: float = 0.015, contact_force_n: float = 0.3, lead_m: float = 0.002, dt_s: float = 0.02) -> None:
        self.pad_top = np.asarray(thumb_pad_top_m, dtype=np.float64)
        self.step_m = approach_speed_m_s * dt_s
        self.contact_force_n = contact_force_n
        self.lead_m = lead_m

    def initial_state(self, n: int) -> dict[str, np.ndarray]:
        """Per-env state: phase (0 approach, 1 hold) and the held x_d."""
        return {"phase": np.zeros(n, dtype=np.int64), "x_d": np.full((n, 3), np.nan)}

    @staticmethod
    def to_action(x_d: np.ndarray, f_d: np.ndarray) -> np.ndarray:
        """SI targets → normalised actions of Pinch-v0 (the inverse of its affine maps)."""
        a_x = (x_d - WORKSPACE_CENTER_M) / WORKSPACE_HALF_M
        a_f = 2.0 * (f_d - FORCE_LOW_N) / (FORCE_HIGH_N - FORCE_LOW_N) - 1.0
        return np.clip(np.concatenate([a_x, a_f], axis=-1), -1.0, 1.0).astype(np.float32)

    def predict(self, obs: np.ndarray, state: dict[str, np.ndarray] | None = None, episode_start: np.ndarray | None = None, deterministic: bool = True) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """Actions for a batch (N, 43) or a single observation (43,)."""
        single = obs.ndim == 1
        o = np.atleast_2d(np.asarray(obs, dtype=np.float64))
        n = len(o)
        if state is None:
            state = self.initial_state(n)
        if episode_start is not None:
            start = np.atleast_1d(episode_start).astype(bool)
            state["phase"][start] = 0
            state["x_d"][start] = np.nan
        tip, force = o[:, TIP], o[:, TIP_FORCE]
        obj = o[:, OBJECT_REL_PAD] + self.pad_top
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
        f_d[hold, 2] = -o[hold, TARGET_FORCE]
        action = self.to_action(x_d, f_d)
        return (action[0] if single else action), state

    def __call__(self, obs: np.ndarray, state: Any = None) -> tuple[np.ndarray, Any]:
        return self.predict(obs, state)
