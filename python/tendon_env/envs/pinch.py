"""``tendon_env/Pinch-v1``: pinch an object between the fingertip and the thumb pad and hold it
with a target grip force after its support is withdrawn.

The task — its configuration, episode draws, observation, reward, success and termination —
lives in Rust (``tendon_task``); this module adapts it to Gymnasium: spaces from the task's spec
(``_core.PinchSpec``, built without a world), the docstring from the same spec
(``envs/pinch_doc.py``).
"""

from __future__ import annotations

import copy
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .. import _core
from .._convert import plain
from .._validation import check_choice
from ..observation import ObservationView, spaces_of, wants_privileged
from ..viewer import HumanRendering, check_human, usable_render_modes
from .pinch_doc import TIER_IDS, TIERS, observation_table, pinch_doc, tier_table

__all__ = [
    "PinchEnv",
    "nominal_conditions",
    "tier_overrides",
    "tier_table",
    "TIERS",
    "TIER_IDS",
    "default_config",
    "observation_table",
    "spaces_of",
    "action_space_of",
]


def default_config() -> dict[str, Any]:
    """Every Pinch keyword argument with its default (from the Rust ``PinchConfig``)."""
    return _core.PinchSpec().config()


def nominal_conditions(sim_params: dict[str, Any] | None = None) -> dict[str, Any]:
    """The keyword arguments of the ``nominal`` tier: randomisation off (object size, mass and
    friction at the scene's nominal values, ``scene.object`` of ``sim_params``; no start
    offset; nominal tendon stiffness). The target grip force is still drawn from its range: it is
    the task's command, not a disturbance."""
    return tier_overrides("nominal", sim_params)


def tier_overrides(tier: str, sim_params: dict[str, Any] | None = None) -> dict[str, Any]:
    """The keyword arguments that turn the default Pinch-v1 into benchmark tier ``tier`` (from the
    Rust tiers, ``tendon_task::tiers``); ``PinchEnv(tier=...)`` is the same task."""
    return _core.pinch_tier_overrides(tier, None if sim_params is None else plain(sim_params))


def action_space_of(spec: Any) -> spaces.Box:
    """The float32 action Box of a task spec."""
    return spaces.Box(spec.action_low.astype(np.float32), spec.action_high.astype(np.float32), dtype=np.float32)


class PinchEnv(HumanRendering, gym.Env):
    __doc__ = pinch_doc()

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 50}

    def __init__(
        self,
        *,
        sim_params: dict[str, Any] | None = None,
        render_mode: str | None = None,
        render_width: int = 256,
        render_height: int = 256,
        observation_mode: str = "flat",
        **task_kwargs: Any,
    ) -> None:
        super().__init__()
        if render_mode is not None:
            check_choice("render_mode", render_mode, type(self).metadata["render_modes"])
            if render_mode == "human":
                check_human()
        self.render_mode = render_mode
        #: (width, height) of rendered frames [pixels].
        self.render_size = (int(render_width), int(render_height))
        self._succeeded = False  # the human overlay's "success so far"
        privileged = wants_privileged(observation_mode)
        self._env = _core.Pinch(plain(task_kwargs), plain(sim_params), render_width, render_height, privileged)
        spec = self._env.spec()
        self._view = view = ObservationView(spec, observation_mode)
        #: The full task configuration (every keyword argument, defaults filled in).
        self.config: dict[str, Any] = spec.config()
        #: ``"flat"`` (a Box) or ``"dict"`` (``{"observation", "privileged"}``; see ``tendon_env.observation``).
        self.observation_mode = observation_mode
        #: Name → slice of each observation field (from the Rust layout).
        self.observation_layout: dict[str, slice] = view.observation_layout
        #: Name → slice of each field of the privileged block (``observation_mode="dict"``).
        self.privileged_layout: dict[str, slice] = view.privileged_layout
        self.observation_space = view.space
        self.action_space = action_space_of(spec)
        # The class lists every mode; an instance what works here (see usable_render_modes).
        modes = usable_render_modes(type(self).metadata["render_modes"])
        self.metadata = {**type(self).metadata, "render_modes": modes, "render_fps": round(1.0 / spec.dt_s)}

    @property
    def dt(self) -> float:
        """Policy period [s]."""
        return self.task_spec.dt_s

    @property
    def task_spec(self) -> Any:
        """The task's spec (``tendon_env._core.PinchSpec``): layouts, action map, clocks, rules."""
        return self._env.spec()

    def __copy__(self) -> PinchEnv:
        # A shallow copy would share the Rust world: copies are always independent.
        return copy.deepcopy(self)

    @property
    def task(self) -> Any:
        """The Rust task (``tendon_env._core.Pinch``): readouts, episode."""
        return self._env

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        super().reset(seed=seed)
        if seed is None and not self._env.is_seeded:
            seed = int(self.np_random.integers(2**63))
        row, info = self._env.reset(seed, plain(options))
        self._succeeded = False
        self._human_show(self.render_size, [f"step 0   target {info['target_force_n']:.2f} N"])
        return self._observation(row), info

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        row, reward, terminated, truncated, info = self._env.step(action)
        if self.render_mode == "human":
            self._succeeded = self._succeeded or bool(info["is_success"])
            lines = [
                f"step {self._env.steps}   reward {reward:+.3f}",
                f"grip {info['grip_force_n']:.2f} N / target {info['target_force_n']:.2f} N",
                f"success so far: {'yes' if self._succeeded else 'no'}",
            ]
            self._human_show(self.render_size, lines)
        return self._observation(row), reward, terminated, truncated, info

    def _observation(self, row: np.ndarray) -> Any:
        # Rust returns a fresh row: in flat mode it is the observation itself.
        return row if self._view.mode == "flat" else self._view.split(row)

    def readouts(self) -> dict[str, np.ndarray]:
        """The simulation's named readouts after the last reset or step (palm frame, SI)."""
        flat = self._env.readouts()
        return {k: flat[a:b] for k, (a, b) in _core.readout_layout(self.task_spec.tendons).items()}

    def bodies(self) -> list[dict[str, Any]]:
        """The scene's bodies (``tendon_env._core.BODIES`` order): name, shape and its sizes [m]
        in the body's frame, the renderer's colour. Fixed for an episode (the object is drawn)."""
        return self._env.bodies()

    def body_poses(self) -> tuple[np.ndarray, np.ndarray]:
        """The bodies' poses after the last reset or step: (n, 7) — position [m], then the unit
        quaternion (w, x, y, z), palm frame — and (n,) whether each takes part (a withdrawn
        support does not)."""
        return self._env.body_poses()

    def _frame(self) -> np.ndarray:
        return self._env.render()
