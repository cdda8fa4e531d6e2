"""Research environments of the paper: command joint (``FingerJoint-v0``) or Cartesian
(``FingerCartesian-v0``) targets under any law of tendon-core, on the rapier finger or on the
paper's own plants, with every control tick of a step in ``info``."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from gymnasium import spaces

from .. import _core
from .._validation import as_action, check_choice, check_number, reject_unknown
from .base import FingerBaseEnv
from .pinch import default_config

_TICK_KEYS = ("tick_q", "tick_tau", "tick_tendon_forces", "tick_tip_position", "tick_tip_force")


class _ResearchEnv(FingerBaseEnv):
    """Shared: observation, tick info, episode handling. Subclasses define the action."""

    _law_kind = ""
    _act_dim = 0

    def __init__(
        self,
        *,
        controller: str,
        plant: str,
        action_scale: str,
        si_bounds: Callable[[dict[str, Any]], tuple[np.ndarray, np.ndarray]],
        sim_params: dict[str, Any] | None,
        render_mode: str | None,
        render_width: int,
        render_height: int,
    ) -> None:
        laws = _core.JOINT_LAWS if self._law_kind == "joint" else _core.CARTESIAN_LAWS
        check_choice("controller", controller, laws)
        self.action_scale = check_choice("action_scale", action_scale, ("normalized", "si"))
        self.controller = controller
        super().__init__(
            law_kind=self._law_kind,
            law=controller,
            plant=plant,
            sim_params=sim_params,
            render_mode=render_mode,
            render_width=render_width,
            render_height=render_height,
        )
        self._bounds = si_bounds(self._nominal)
        if action_scale == "normalized":
            self.action_space = spaces.Box(-1.0, 1.0, (self._act_dim,), np.float32)
        else:
            lo, hi = self._si_bounds()
            self.action_space = spaces.Box(lo.astype(np.float32), hi.astype(np.float32), dtype=np.float32)
        self.observation_space = self._obs_box(
            [
                ("q", 4, -np.pi, np.pi),
                ("qdot", 4, -100.0, 100.0),
                ("tendon_forces", self._tendons, 0.0, 1000.0),
                ("joint_torques", 4, -50.0, 50.0),
                ("tip_position", 3, -0.25, 0.25),
                ("tip_velocity", 3, -10.0, 10.0),
                ("tip_force", 3, -200.0, 200.0),
            ]
        )

    def _si_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(low, high) of the SI targets (from the subclass's ``si_bounds``)."""
        return self._bounds

    def _si(self, a: np.ndarray) -> np.ndarray:
        """Action → SI targets (x_d/f_d or q_d/τ_d)."""
        if self.action_scale == "si":
            return a
        lo, hi = self._si_bounds()
        return lo + (np.clip(a, -1.0, 1.0) + 1.0) * 0.5 * (hi - lo)

    def _obs(self) -> np.ndarray:
        r = self._r
        return self._clip_obs(
            np.concatenate(
                [
                    r("q"),
                    r("qdot"),
                    r("tendon_forces"),
                    r("joint_torques"),
                    r("tip_position"),
                    r("tip_velocity"),
                    r("tip_force"),
                ]
            )
        )

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        reject_unknown("reset option", dict(options or {}))
        self._sim.reset()
        self._ro = self._sim.readouts()
        return self._obs(), self._state_info()

    def _finish(self, targets: np.ndarray, error: float) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        summary, trace = self._step_sim(targets, record=True)
        info: dict[str, Any] = {k: trace[k] for k in _TICK_KEYS}
        info.update(self._state_info())
        info["tension_saturated_ticks"] = int(summary[self._step_fields["tension_saturated_ticks"]])
        info["torque_scaled_ticks"] = int(summary[self._step_fields["torque_scaled_ticks"]])
        return self._obs(), -float(error), False, False, info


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
    ``tick_tendon_forces`` (T×m), ``tick_tip_position`` (T×3), ``tick_tip_force`` (T×3), and the
    state after the step (``q``, ``tip_position``, ``tip_force``); ``reset`` returns the latter
    so a step can be commanded from the rest state.

    ## Arguments
    ``controller``: ``torque``, ``position``, ``generic``, ``position_contact``;
    ``plant``: ``rapier``, ``paper_free``, ``paper_clamped``; ``action_scale``; ``tau_range_nm``;
    ``sim_params``; ``render_mode`` (rapier only), ``render_width``, ``render_height``.

    ## Version history
    - v0: initial release.
    """

    _law_kind = "joint"
    _act_dim = 8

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
        self.tau_range_nm = float(check_number("tau_range_nm", tau_range_nm, lo=1e-6, hi=10.0))

        def bounds(nominal: dict[str, Any]) -> tuple[np.ndarray, np.ndarray]:
            limits = np.array(nominal["core"]["geometry"]["joint_limits_rad"], dtype=np.float64)
            t = np.full(4, self.tau_range_nm)
            return np.concatenate([limits[:, 0], -t]), np.concatenate([limits[:, 1], t])

        super().__init__(
            controller=controller,
            plant=plant,
            action_scale=action_scale,
            si_bounds=bounds,
            sim_params=sim_params,
            render_mode=render_mode,
            render_width=render_width,
            render_height=render_height,
        )

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        s = self._si(as_action(action, (8,)))
        targets = np.concatenate([s[:4], np.zeros(4), s[4:]])
        obs, _, term, trunc, info = self._finish(targets, 0.0)
        return obs, -float(np.linalg.norm(self._r("q") - s[:4])), term, trunc, info


class FingerCartesianEnv(_ResearchEnv):
    """Endpoint (Cartesian) control of the finger (Sect. IV of the paper).

    ## Action — 6 values: x_d (3, m) then f_d (3, N), palm frame
    ``action_scale="normalized"``: ``Box(-1, 1, (6,))`` mapped affinely onto the same workspace
    and force boxes as ``Pinch-v1``; ``"si"``: the raw SI targets (same bounds).

    ## Observation, reward, episode, info
    As ``FingerJoint-v0``; reward −‖x − x_d‖ (m).

    ## Arguments
    ``controller``: ``transpose``, ``generic``, ``generic_tendon``, ``generic_30``,
    ``generic_nullspace``, ``position_contact``; ``plant``; ``action_scale``; ``sim_params``;
    ``render_mode`` (rapier only), ``render_width``, ``render_height``.

    ## Version history
    - v0: initial release.
    """

    _law_kind = "cartesian"
    _act_dim = 6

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

        def bounds(_nominal: dict[str, Any]) -> tuple[np.ndarray, np.ndarray]:
            cfg = default_config()  # the action boxes of Pinch (tendon_task::PinchConfig)
            c, h = np.array(cfg["workspace_center_m"]), np.array(cfg["workspace_half_m"])
            return np.concatenate([c - h, cfg["force_low_n"]]), np.concatenate([c + h, cfg["force_high_n"]])

        super().__init__(
            controller=controller,
            plant=plant,
            action_scale=action_scale,
            si_bounds=bounds,
            sim_params=sim_params,
            render_mode=render_mode,
            render_width=render_width,
            render_height=render_height,
        )

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        s = self._si(as_action(action, (6,)))
        targets = np.concatenate([s[:3], np.zeros(3), s[3:]])
        obs, _, term, trunc, info = self._finish(targets, 0.0)
        return obs, -float(np.linalg.norm(self._r("tip_position") - s[:3])), term, trunc, info
