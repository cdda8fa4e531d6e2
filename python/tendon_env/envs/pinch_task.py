"""The Pinch-v0 task on N envs at once: action scaling, episode draws, observation, reward,
termination and success as numpy operations over rows. The single env uses it with N = 1, the
vector envs with N > 1 — the same code, so both give bit-identical results."""

from __future__ import annotations

from typing import Any

import numpy as np

from .._validation import check_number
from ..errors import ConfigError

#: Workspace box of x_d in the palm frame [m] (centre, half-widths): around the pinch point.
WORKSPACE_CENTER_M = np.array([0.047, 0.0, -0.080])
WORKSPACE_HALF_M = np.array([0.015, 0.015, 0.015])
#: Force box of f_d [N] (low, high per axis); −z presses into the thumb pad.
FORCE_LOW_N = np.array([-2.0, -2.0, -8.0])
FORCE_HIGH_N = np.array([2.0, 2.0, 2.0])
#: Options ``reset(options=...)`` accepts, with their valid ranges.
OPTION_LIMITS = {
    "object_size_m": (0.003, 0.02),
    "object_mass_kg": (1e-4, 1.0),
    "object_friction": (0.01, 3.0),
    "target_force_n": (0.1, 8.0),
    "tendon_stiffness_scale": (0.1, 10.0),
}
OPTIONS = (*OPTION_LIMITS, "object_offset_m")
REWARD_TERMS = ("approach", "force", "hold", "saturation", "excess_force", "drop")
SLIP_LIMIT_M = 0.005
FORCE_TOLERANCE = 0.2


class PinchTask:
    """Per-env task state of N pinch envs (arrays of N rows) and the task's rules."""

    def __init__(self, n: int, *, layout: dict[str, slice], step_fields: dict[str, int], nominal: dict[str, Any], object_shape: str,
                 ranges: dict[str, tuple[float, float]], weights: dict[str, float], withdraw_step: int, hold_window: int) -> None:
        self.n, self.layout, self.fields = n, layout, step_fields
        self.object_shape, self.ranges, self.weights = object_shape, ranges, weights
        self.withdraw_step, self.hold_window = withdraw_step, hold_window
        scene = nominal["scene"]
        self.pad_top = np.array(scene["thumb_pad_top_m"], dtype=np.float64)
        self.tip_radius = float(scene["tip_pad_radius_m"])
        self.pretension = float(nominal["core"]["tension"]["pretension_n"])
        self.steps = np.zeros(n, dtype=np.int64)
        self.prev_action = np.zeros((n, 6))
        self.target_force = np.full(n, 3.0)
        self.size = np.zeros(n)
        self.start_object = np.zeros((n, 3))
        self.pinched_at = np.zeros((n, 3))
        self.pinched = np.zeros(n, dtype=bool)
        self.streak = np.zeros(n, dtype=np.int64)

    # --- episodes -----------------------------------------------------------------------------
    def draw(self, rng: np.random.Generator, options: dict[str, Any]) -> tuple[dict[str, Any], float]:
        """Draws one episode from ``rng``; ``options`` fix values (validated)."""
        u = {k: float(rng.uniform(*self.ranges[k])) for k in ("object_size_m", "object_mass_kg", "object_friction")}
        off = [float(rng.uniform(*self.ranges["object_offset_m"])), float(rng.uniform(*self.ranges["object_offset_m"]))]
        u["target_force_n"] = float(rng.uniform(*self.ranges["target_force_n"]))
        u["tendon_stiffness_scale"] = float(rng.uniform(*self.ranges["tendon_stiffness_scale"]))
        for key, (lo, hi) in OPTION_LIMITS.items():
            if key in options:
                u[key] = float(check_number(f"options[{key!r}]", options[key], lo=lo, hi=hi))
        if "object_offset_m" in options:
            o = options["object_offset_m"]
            if np.shape(o) != (2,):
                raise ConfigError(f"options['object_offset_m'] must be (x, y), got {o!r}", field="object_offset_m", value=repr(o))
            off = [float(check_number("options['object_offset_m']", v, lo=-0.01, hi=0.01)) for v in o]
        episode = {
            "object": {"shape": self.object_shape, "size_m": u["object_size_m"], "mass_kg": u["object_mass_kg"], "friction": u["object_friction"], "offset_m": off},
            "tendon_stiffness_scale": u["tendon_stiffness_scale"],
            "pretension_n": self.pretension,
            "routing_radii_scale": 1.0,
        }
        return episode, u["target_force_n"]

    def begin(self, i: int, episode: dict[str, Any], target_force: float, readouts: np.ndarray) -> None:
        """Starts env i's episode from its reset readouts."""
        self.steps[i] = 0
        self.prev_action[i] = 0.0
        self.target_force[i] = target_force
        self.size[i] = episode["object"]["size_m"]
        self.start_object[i] = readouts[self.layout["object_position"]]
        self.pinched[i] = False
        self.pinched_at[i] = 0.0
        self.streak[i] = 0

    # --- steps --------------------------------------------------------------------------------
    @staticmethod
    def targets(actions: np.ndarray) -> np.ndarray:
        """Clipped actions (N, 6) → Cartesian targets (N, 9): x_d, ẋ_d = 0, f_d."""
        a = np.clip(actions, -1.0, 1.0)
        x_d = WORKSPACE_CENTER_M + a[:, :3] * WORKSPACE_HALF_M
        f_d = FORCE_LOW_N + (a[:, 3:] + 1.0) * 0.5 * (FORCE_HIGH_N - FORCE_LOW_N)
        return np.concatenate([x_d, np.zeros_like(x_d), f_d], axis=1)

    def withdraw_now(self) -> np.ndarray:
        """Envs whose support withdraws before this step."""
        return self.steps == self.withdraw_step

    def _col(self, ro: np.ndarray, name: str) -> np.ndarray:
        return ro[:, self.layout[name]]

    def observe(self, ro: np.ndarray) -> np.ndarray:
        """Observations (N, 35 + m), unclipped."""
        c = lambda k: self._col(ro, k)  # noqa: E731
        return np.concatenate(
            [c("q"), c("qdot"), c("tendon_forces"), c("tip_position"), c("tip_velocity"), c("tip_force"),
             c("object_position") - self.pad_top, c("object_linear_velocity"), c("object_orientation"),
             self.target_force[:, None], c("support_enabled"), self.prev_action],
            axis=1,
        )

    def after_step(self, actions: np.ndarray, ro: np.ndarray, summary: np.ndarray, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
        """Updates the rows ``rows`` after a step; returns (reward, terminated, info arrays) for them."""
        ro, su = ro[rows], summary[rows]
        self.steps[rows] += 1
        self.prev_action[rows] = np.clip(actions[rows], -1.0, 1.0)
        obj = self._col(ro, "object_position")
        newly = ~self.pinched[rows] & (self._col(ro, "support_enabled")[:, 0] < 0.5)
        idx = rows[newly]
        self.pinched_at[idx] = obj[newly]
        self.pinched[idx] = True
        f_n = -self._col(ro, "tip_force")[:, 2]
        f_star = self.target_force[rows]
        in_contact = self._col(ro, "in_contact")[:, 0] > 0.5
        fell = (obj[:, 2] < self.pad_top[2] - 0.01) | (np.linalg.norm(obj - self.start_object[rows], axis=1) > 0.03)
        pinched = self.pinched[rows]
        slip = np.where(pinched, np.linalg.norm(obj - self.pinched_at[rows], axis=1), 0.0)
        held = pinched & ~fell & (slip < SLIP_LIMIT_M)
        err = np.abs(f_n - f_star) / f_star
        ok = held & in_contact & (err <= FORCE_TOLERANCE)
        self.streak[rows] = np.where(ok, self.streak[rows] + 1, 0)
        top = obj + np.stack([np.zeros_like(f_n), np.zeros_like(f_n), self.size[rows] + self.tip_radius], axis=1)
        dist = np.linalg.norm(self._col(ro, "tip_position") - top, axis=1)
        ticks = su[:, self.fields["ticks"]]
        w = self.weights
        terms = {
            "approach": -w["approach"] * np.minimum(dist / 0.02, 1.0),
            "force": np.where(in_contact, w["force"] * (1.0 - np.minimum(err, 1.0)), 0.0),
            "hold": np.where(held, w["hold"], 0.0),
            "saturation": -w["saturation"] * 0.5 * (su[:, self.fields["tendon_range_ticks"]] + su[:, self.fields["torque_scaled_ticks"]]) / ticks,
            "excess_force": -w["excess_force"] * np.maximum(0.0, f_n - 2.0 * f_star) / f_star,
            "drop": np.where(fell, -w["drop"], 0.0),
        }
        reward = np.zeros(len(rows))
        for t in REWARD_TERMS:
            reward = reward + terms[t]
        info = {f"reward_{k}": terms[k] for k in REWARD_TERMS}
        info.update(
            is_success=pinched & (self.streak[rows] >= self.hold_window),
            grip_force_n=f_n,
            target_force_n=f_star.copy(),
            slip_m=slip,
            in_contact=in_contact,
            object_fell=fell,
            tension_saturated_ticks=su[:, self.fields["tension_saturated_ticks"]].astype(np.int64),
            tendon_range_ticks=su[:, self.fields["tendon_range_ticks"]].astype(np.int64),
            torque_scaled_ticks=su[:, self.fields["torque_scaled_ticks"]].astype(np.int64),
            peak_tendon_force_n=su[:, self.fields["peak_tendon_force_n"]].copy(),
        )
        return reward, fell, info
