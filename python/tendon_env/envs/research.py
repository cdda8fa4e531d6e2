"""Research environments of the paper: command joint (``FingerJoint-v0``) or Cartesian
(``FingerCartesian-v0``) targets under any law of tendon-core, on the rapier finger or on the
paper's own plants, with every control tick of a step in ``info``."""

from __future__ import annotations

import copy
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .. import _core
from .._validation import reject_unknown
from ..errors import ConfigError
from ..observation import spaces_of
from ..viewer import HumanRendering, check_human, usable_render_modes


class _ResearchEnv(HumanRendering, gym.Env):
    """Shared by the research envs: the Rust task (``_core.Research``: spec, action map and
    checks, observation, reward and tick info) adapted to Gymnasium. Subclasses name the law
    family."""

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 50}
    _kind = ""

    def __init__(
        self,
        *,
        controller: str,
        plant: str,
        action_scale: str,
        tau_range_nm: float,
        sim_params: dict[str, Any] | None,
        render_mode: str | None,
        render_width: int,
        render_height: int,
    ) -> None:
        super().__init__()
        self._task = _core.Research(
            self._kind, controller, plant, action_scale, tau_range_nm, sim_params, render_width, render_height
        )
        self._steps = 0  # steps since reset (the human overlay's)
        # The class lists every mode; an instance what works here (see usable_render_modes).
        self.metadata = {
            **type(self).metadata,
            "render_modes": usable_render_modes(type(self).metadata["render_modes"]),
        }
        if plant != "rapier":
            # The paper plants have no scene to draw.
            self.metadata = {**type(self).metadata, "render_modes": []}
        if render_mode == "human" and plant == "rapier":
            check_human()  # names what is missing here (the extra, a display)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ConfigError(
                f"render_mode={render_mode!r} is not one of {self.metadata['render_modes']}"
                + (" (the paper plants have no scene; use plant='rapier')" if plant != "rapier" else ""),
                field="render_mode",
                value=repr(render_mode),
            )
        self.render_mode = render_mode
        self.controller, self.action_scale = controller, action_scale
        self.render_width, self.render_height = int(render_width), int(render_height)
        self.action_space = spaces.Box(
            self._task.action_low.astype(np.float32), self._task.action_high.astype(np.float32), dtype=np.float32
        )
        self.observation_layout: dict[str, slice]
        self.observation_layout, self.observation_space = spaces_of(self._task.observation_fields())

    def __copy__(self) -> _ResearchEnv:
        # A shallow copy would share the Rust simulation: copies are always independent.
        return copy.deepcopy(self)

    @property
    def dt(self) -> float:
        """Policy period [s] (ticks per step × control tick)."""
        return self.sim.ticks_per_step * self.sim.control_dt_s

    @property
    def sim(self) -> Any:
        """The underlying ``tendon_env._core.Sim`` (for inspection)."""
        return self._task.sim

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        reject_unknown("reset option", dict(options or {}))
        obs, info = self._task.reset()
        self._steps = 0
        self._human_show((self.render_width, self.render_height), ["step 0"])
        return obs, info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        obs, reward, info = self._task.step(action)
        self._steps += 1
        if self.render_mode == "human":
            lines = [
                f"step {self._steps}   reward {reward:+.4f}",
                f"tip force {np.linalg.norm(info['tip_force']):.2f} N",
            ]
            self._human_show((self.render_width, self.render_height), lines)
        return obs, reward, False, False, info

    def bodies(self) -> list[dict[str, Any]]:
        """The scene's bodies (``tendon_env._core.BODIES`` order; none on the paper plants): name,
        shape and its sizes [m] in the body's frame, the renderer's colour."""
        return self.sim.bodies()

    def body_poses(self) -> tuple[np.ndarray, np.ndarray]:
        """(n, 7) poses — position [m], unit quaternion (w, x, y, z), palm frame — and (n,)
        enabled flags of the bodies; per control tick in a step's ``info["tick_body_poses"]``."""
        return self.sim.body_poses()

    def _frame(self) -> np.ndarray:
        return self._task.render()


class FingerJointEnv(_ResearchEnv):
    """Joint-space control of the finger (Sect. III of the paper).

    ## Action — 8 values: q_d (4, rad) then τ_d (4, N·m)
    ``action_scale="normalized"``: ``Box(-1, 1, (8,))`` mapped affinely onto the joint limits
    and onto [−``tau_range_nm``, ``tau_range_nm``]; ``"si"``: the raw SI targets (same bounds).

    ## Observation — ``Box(low, high, (29,), float32)``, SI units, clipped into the bounds
    q (4, rad, ±π), q̇ (4, rad/s, ±100), tendon forces (m = 8, N, 0…1000), joint torques Rᵀf_t
    (4, N·m, ±50), fingertip position (3, m, ±0.25), velocity (3, m/s, ±10) and measured contact
    force (3, N, ±200).

    ## Reward, episode, info
    Reward −‖q − q_d‖ (rad), for convenience only. No termination; truncated at 500 steps (10 s).
    ``info`` holds every control tick of the step: ``tick_q`` (T×4), ``tick_tau`` (T×4),
    ``tick_tendon_forces`` (T×m), ``tick_tip_position`` (T×3), ``tick_tip_force`` (T×3),
    ``tick_body_poses`` (T×bodies×7, see ``body_poses()``; no bodies on the paper plants), and the
    state after the step (``q``, ``tip_position``, ``tip_force``); ``reset`` returns the latter
    so a step can be commanded from the rest state.

    ## Arguments
    ``controller``: ``torque``, ``position``, ``generic``, ``position_contact``;
    ``plant``: ``rapier``, ``paper_free``, ``paper_clamped``; ``action_scale``; ``tau_range_nm``;
    ``sim_params``; ``render_mode`` (``"human"`` or ``"rgb_array"``, rapier only), ``render_width``,
    ``render_height``.

    ## Version history
    - v0: initial release. Later, without an id change (trajectories bit-identical): the action map
      and checks, observation and reward moved into Rust (`tendon_task::research`), and
      `observation_layout` names the observation fields as on Pinch-v1; `render_mode="human"`, body
      poses (`bodies()`, `body_poses()`, `tick_body_poses`).
    """

    _kind = "joint"

    def __init__(
        self,
        *,
        controller: str = "generic",
        plant: str = "rapier",
        action_scale: str = "normalized",
        tau_range_nm: float = 0.2,
        sim_params: dict[str, Any] | None = None,
        render_mode: str | None = None,
        render_width: int = 256,
        render_height: int = 256,
        **unknown: Any,
    ) -> None:
        reject_unknown("keyword argument", unknown)
        super().__init__(
            controller=controller,
            plant=plant,
            action_scale=action_scale,
            tau_range_nm=tau_range_nm,
            sim_params=sim_params,
            render_mode=render_mode,
            render_width=render_width,
            render_height=render_height,
        )


class FingerCartesianEnv(_ResearchEnv):
    """Endpoint (Cartesian) control of the finger (Sect. IV of the paper).

    ## Action — x_d (3, m) then f_d (3, N), palm frame
    ``action_scale="normalized"``: ``Box(-1, 1)`` mapped affinely onto the same workspace
    and force boxes as ``Pinch-v1``; ``"si"``: the raw SI targets (same bounds).

    ## Observation, reward, episode, info
    As ``FingerJoint-v0``; reward −‖x − x_d‖ (m).

    ## Arguments
    ``controller``: ``transpose``, ``generic``, ``generic_tendon``, ``generic_30``,
    ``generic_nullspace``, ``position_contact``; ``plant``; ``action_scale``; ``sim_params``;
    ``render_mode`` (``"human"`` or ``"rgb_array"``, rapier only), ``render_width``, ``render_height``.

    ## Version history
    - v0: initial release. Later, without an id change (trajectories bit-identical): the action map
      and checks, observation and reward moved into Rust (`tendon_task::research`), and
      `observation_layout` names the observation fields as on Pinch-v1; `render_mode="human"`, body
      poses (`bodies()`, `body_poses()`, `tick_body_poses`).
    """

    _kind = "cartesian"

    def __init__(
        self,
        *,
        controller: str = "generic",
        plant: str = "rapier",
        action_scale: str = "normalized",
        sim_params: dict[str, Any] | None = None,
        render_mode: str | None = None,
        render_width: int = 256,
        render_height: int = 256,
        **unknown: Any,
    ) -> None:
        reject_unknown("keyword argument", unknown)
        super().__init__(
            controller=controller,
            plant=plant,
            action_scale=action_scale,
            tau_range_nm=0.2,  # unused: a Cartesian action has no joint torques
            sim_params=sim_params,
            render_mode=render_mode,
            render_width=render_width,
            render_height=render_height,
        )
