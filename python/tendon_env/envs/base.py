"""Mechanics shared by every environment: the Rust simulation, clocks, readouts, rendering.

A concrete environment owns its spaces, observation, reward and termination; this base owns the
``_core.Sim``, the policy period ``dt``, the named slices of the flat readouts and rendering.
"""

from __future__ import annotations

import copy
import json
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .. import _core
from .._validation import check_choice, check_number
from ..errors import ConfigError


class FingerBaseEnv(gym.Env):
    """Base of the finger environments (not registered itself)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50}

    def __init__(
        self,
        *,
        law_kind: str,
        law: str,
        plant: str,
        sim_params: dict[str, Any] | None,
        render_mode: str | None,
        render_width: int,
        render_height: int,
    ) -> None:
        super().__init__()
        check_choice("plant", plant, _core.PLANTS)
        if plant != "rapier":
            # The paper plants have no scene to draw.
            self.metadata = {**type(self).metadata, "render_modes": []}
        if render_mode is not None:
            check_choice("render_mode", render_mode, self.metadata["render_modes"])
            if plant != "rapier":
                raise ConfigError(
                    f"render_mode={render_mode!r} needs plant='rapier' (the paper plants have no scene)",
                    field="render_mode",
                    value=repr(render_mode),
                )
        check_number("render_width", render_width, lo=1, hi=4096, integer=True)
        check_number("render_height", render_height, lo=1, hi=4096, integer=True)
        if sim_params is not None and not isinstance(sim_params, dict):
            raise ConfigError(
                "sim_params must be a dict of tendon-sim parameters", field="sim_params", value=repr(sim_params)
            )
        self.render_mode = render_mode
        self.render_width, self.render_height = int(render_width), int(render_height)
        self._sim = _core.Sim(json.dumps(sim_params or {}), law_kind, law, plant)
        self._plant = plant
        self._tendons = self._sim.tendons
        self._layout = {k: slice(a, b) for k, (a, b) in _core.readout_layout(self._tendons).items()}
        self._step_fields = {k: i for i, k in enumerate(_core.step_fields())}
        self._nominal = json.loads(self._sim.params_json())
        self._ro = self._sim.readouts()

    def __copy__(self) -> FingerBaseEnv:
        # A shallow copy would share the Rust simulation: copies are always independent.
        return copy.deepcopy(self)

    # --- clocks -------------------------------------------------------------------------------
    @property
    def dt(self) -> float:
        """Policy period [s] (ticks per step × control tick)."""
        return self._sim.ticks_per_step * self._sim.control_dt_s

    @property
    def sim(self) -> Any:
        """The underlying ``tendon_env._core.Sim`` (for inspection)."""
        return self._sim

    # --- readouts -----------------------------------------------------------------------------
    def _r(self, name: str) -> np.ndarray:
        return self._ro[self._layout[name]]

    def _flag(self, name: str) -> bool:
        return bool(self._ro[self._layout[name]][0] > 0.5)

    def _step_sim(self, targets: np.ndarray, record: bool = False) -> tuple[np.ndarray, dict | None]:
        self._ro, summary, trace = self._sim.step(targets, record)
        return summary, trace

    def _reset_sim(self, episode: dict[str, Any]) -> None:
        self._sim.reset_with(json.dumps(episode))
        self._ro = self._sim.readouts()

    def _state_info(self) -> dict[str, np.ndarray]:
        return {
            "q": self._r("q").copy(),
            "tip_position": self._r("tip_position").copy(),
            "tip_force": self._r("tip_force").copy(),
        }

    # --- observations ------------------------------------------------------------------------
    def _obs_box(self, parts: list[tuple[str, int, float, float]]) -> spaces.Box:
        """A float32 Box from (name, size, low, high) parts; observations are clipped into it.

        The bounds are generous physical limits (documented in each env's table), so clipping
        only ever acts on states that are already implausible.
        """
        lo = np.concatenate([np.full(n, a) for _, n, a, _ in parts]).astype(np.float32)
        hi = np.concatenate([np.full(n, b) for _, n, _, b in parts]).astype(np.float32)
        self._obs_lo, self._obs_hi = lo, hi
        return spaces.Box(lo, hi, dtype=np.float32)

    def _clip_obs(self, obs: np.ndarray) -> np.ndarray:
        return np.clip(obs, self._obs_lo, self._obs_hi).astype(np.float32)

    # --- rendering ----------------------------------------------------------------------------
    def render(self) -> np.ndarray | None:  # type: ignore[override]
        """The Rust-rendered RGB frame (height, width, 3) uint8 when ``render_mode="rgb_array"``."""
        if self.render_mode is None:
            gym.logger.warn("render() called without render_mode; pass render_mode='rgb_array'")
            return None
        return self._sim.render(self.render_width, self.render_height)
