"""The Pinch-v0 task on N envs at once: action scaling, episode draws, observation, reward,
termination and success as numpy operations over rows. The single env uses it with N = 1, the
vector envs with N > 1 — the same code, so both give bit-identical results."""

from __future__ import annotations

from typing import Any

import math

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

    def observe(self, ro: np.ndarray) -> np.ndarray:
        """Observations (N, 35 + m), unclipped."""
        L = self.layout
        return np.concatenate(
            # q, q̇, f_t and x, ẋ, f are contiguous in the readout layout (tendon_sim::flat).
            [ro[:, L["q"].start : L["joint_torques"].start], ro[:, L["tip_position"].start : L["tip_contact_point"].start],
             ro[:, L["object_position"]] - self.pad_top, ro[:, L["object_linear_velocity"]], ro[:, L["object_orientation"]],
             self.target_force[:, None], ro[:, L["support_enabled"]], self.prev_action],
            axis=1,
        )

    def after_step(self, actions: np.ndarray, ro: np.ndarray, summary: np.ndarray, rows: np.ndarray | slice) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
        """Updates the rows ``rows`` (an index array, or ``slice(None)`` for all) after a step;
        returns (reward, terminated, info arrays) for them."""
        L, F, w = self.layout, self.fields, self.weights
        if not isinstance(rows, slice):
            ro, su = ro[rows], summary[rows]
        else:
            su = summary
        self.steps[rows] += 1
        self.prev_action[rows] = np.clip(actions[rows], -1.0, 1.0)
        obj = ro[:, L["object_position"]]
        pinched = self.pinched[rows]
        newly = ~pinched & (ro[:, L["support_enabled"].start] < 0.5)
        if newly.any():
            idx = np.arange(self.n)[rows][newly]
            self.pinched_at[idx] = obj[newly]
            self.pinched[idx] = True
            pinched = self.pinched[rows]
        f_n = -ro[:, L["tip_force"].start + 2]
        f_star = self.target_force[rows]
        in_contact = ro[:, L["in_contact"].start] > 0.5
        # Distances from the start, from the pinch point and to the grasp point (top face
        # centre lifted by the pad radius), in one pass.
        grasp = obj.copy()
        grasp[:, 2] += self.size[rows] + self.tip_radius
        d = np.stack([obj - self.start_object[rows], obj - self.pinched_at[rows], ro[:, L["tip_position"]] - grasp])
        dist = np.sqrt((d * d).sum(axis=2))
        fell = (obj[:, 2] < self.pad_top[2] - 0.01) | (dist[0] > 0.03)
        slip = np.where(pinched, dist[1], 0.0)
        held = pinched & ~fell & (slip < SLIP_LIMIT_M)
        err = np.abs(f_n - f_star) / f_star
        streak = np.where(held & in_contact & (err <= FORCE_TOLERANCE), self.streak[rows] + 1, 0)
        self.streak[rows] = streak
        terms = {
            "approach": -w["approach"] * np.minimum(dist[2] / 0.02, 1.0),
            "force": np.where(in_contact, w["force"] * (1.0 - np.minimum(err, 1.0)), 0.0),
            # Proportional to the margin left to the slip limit: holding still pays most.
            "hold": np.where(held, w["hold"] * (1.0 - slip / SLIP_LIMIT_M), 0.0),
            "saturation": -w["saturation"] * 0.5 * (su[:, F["tendon_range_ticks"]] + su[:, F["torque_scaled_ticks"]]) / su[:, F["ticks"]],
            "excess_force": -w["excess_force"] * np.maximum(0.0, f_n - 2.0 * f_star) / f_star,
            "drop": np.where(fell, -w["drop"], 0.0),
        }
        reward = terms["approach"] + terms["force"] + terms["hold"] + terms["saturation"] + terms["excess_force"] + terms["drop"]
        counts = su[:, 1:4].astype(np.int64)  # tension_saturated, tendon_range, torque_scaled ticks
        info = {f"reward_{k}": terms[k] for k in REWARD_TERMS}
        info.update(
            is_success=pinched & (streak >= self.hold_window),
            grip_force_n=f_n,
            target_force_n=f_star,
            slip_m=slip,
            in_contact=in_contact,
            object_fell=fell,
            tension_saturated_ticks=counts[:, 0],
            tendon_range_ticks=counts[:, 1],
            torque_scaled_ticks=counts[:, 2],
            peak_tendon_force_n=su[:, F["peak_tendon_force_n"]],
        )
        return reward, fell, info

    def after_step_one(self, action: np.ndarray, ro: np.ndarray, su: np.ndarray) -> tuple[float, bool, dict[str, Any]]:
        """``after_step`` for a single env (row 0) in plain floats: the same operations in the
        same order, hence bit-identical to the row-wise version (the vector-vs-single tests
        check it), at a fraction of the cost of numpy on 1-element arrays."""
        L, F, w = self.layout, self.fields, self.weights
        self.steps[0] += 1
        self.prev_action[0] = np.clip(action, -1.0, 1.0)
        o = L["object_position"].start
        ox, oy, oz = float(ro[o]), float(ro[o + 1]), float(ro[o + 2])
        if not self.pinched[0] and ro[L["support_enabled"].start] < 0.5:
            self.pinched_at[0] = (ox, oy, oz)
            self.pinched[0] = True
        pinched = bool(self.pinched[0])
        f_n = -float(ro[L["tip_force"].start + 2])
        f_star = float(self.target_force[0])
        in_contact = bool(ro[L["in_contact"].start] > 0.5)

        def norm(a: float, b: float, c: float) -> float:
            return math.sqrt(a * a + b * b + c * c)

        sx, sy, sz = (float(v) for v in self.start_object[0])
        px, py, pz = (float(v) for v in self.pinched_at[0])
        t = L["tip_position"].start
        gz = oz + (float(self.size[0]) + self.tip_radius)
        d_start = norm(ox - sx, oy - sy, oz - sz)
        d_pinch = norm(ox - px, oy - py, oz - pz)
        d_tip = norm(float(ro[t]) - ox, float(ro[t + 1]) - oy, float(ro[t + 2]) - gz)
        fell = bool(oz < self.pad_top[2] - 0.01 or d_start > 0.03)
        slip = d_pinch if pinched else 0.0
        held = pinched and not fell and slip < SLIP_LIMIT_M
        err = abs(f_n - f_star) / f_star
        streak = int(self.streak[0]) + 1 if (held and in_contact and err <= FORCE_TOLERANCE) else 0
        self.streak[0] = streak
        terms = {
            "approach": -w["approach"] * min(d_tip / 0.02, 1.0),
            "force": w["force"] * (1.0 - min(err, 1.0)) if in_contact else 0.0,
            "hold": w["hold"] * (1.0 - slip / SLIP_LIMIT_M) if held else 0.0,
            "saturation": -w["saturation"] * 0.5 * (float(su[F["tendon_range_ticks"]]) + float(su[F["torque_scaled_ticks"]])) / float(su[F["ticks"]]),
            "excess_force": -w["excess_force"] * max(0.0, f_n - 2.0 * f_star) / f_star,
            "drop": -w["drop"] if fell else 0.0,
        }
        reward = terms["approach"] + terms["force"] + terms["hold"] + terms["saturation"] + terms["excess_force"] + terms["drop"]
        info: dict[str, Any] = {f"reward_{k}": terms[k] for k in REWARD_TERMS}
        info.update(
            is_success=pinched and streak >= self.hold_window,
            grip_force_n=f_n,
            target_force_n=f_star,
            slip_m=slip,
            in_contact=in_contact,
            object_fell=fell,
            tension_saturated_ticks=int(su[1]),
            tendon_range_ticks=int(su[2]),
            torque_scaled_ticks=int(su[3]),
            peak_tendon_force_n=float(su[F["peak_tendon_force_n"]]),
        )
        return reward, fell, info
