"""``tendon_env/Pinch-v0``: pinch an object between the fingertip and the thumb pad and hold it
with a target grip force after its support is withdrawn."""

from __future__ import annotations

from collections import deque
from typing import Any

import numpy as np
from gymnasium import spaces

from .._validation import as_action, check_choice, check_number, check_range, reject_unknown
from ..errors import ConfigError
from .base import FingerBaseEnv

#: Workspace box of x_d in the palm frame [m] (centre, half-widths): around the pinch point.
WORKSPACE_CENTER_M = np.array([0.047, 0.0, -0.080])
WORKSPACE_HALF_M = np.array([0.015, 0.015, 0.015])
#: Force box of f_d [N] (low, high per axis); −z presses into the thumb pad.
FORCE_LOW_N = np.array([-2.0, -2.0, -8.0])
FORCE_HIGH_N = np.array([2.0, 2.0, 2.0])

_OPTIONS = ("object_size_m", "object_mass_kg", "object_friction", "object_offset_m", "target_force_n", "tendon_stiffness_scale")


class PinchEnv(FingerBaseEnv):
    """Pinch-grasp with the tendon-driven DLR David index finger on rapier.

    The agent sets a Cartesian endpoint target x_d and force f_d at 50 Hz; in Rust, the
    decoupled ``generic`` law (9)+(31) with tension management turns them into desired tendon
    forces at 1 kHz, an impedance loop into motor torques, and motors pull the tendons through
    series-elastic springs on the rapier finger. An object rests between fingertip and thumb pad
    on a support, which withdraws at ``support_withdraw_time_s``; then only the grip holds it
    (gravity pulls along palm −y, the pinch axis is palm z).

    ## Action space — ``Box(-1, 1, (6,), float32)``, clipped to [-1, 1]

    | index | meaning | mapping (palm frame) | unit |
    |---|---|---|---|
    | 0–2 | endpoint target x_d | ``WORKSPACE_CENTER_M + a·WORKSPACE_HALF_M`` = [0.032, 0.062] × [−0.015, 0.015] × [−0.095, −0.065] | m |
    | 3–5 | endpoint force f_d (exerted by the fingertip) | affine from [-1, 1] to [``FORCE_LOW_N``, ``FORCE_HIGH_N``] = [−2, 2] × [−2, 2] × [−8, 2] | N |

    ## Observation space — ``Box(low, high, (43,), float32)``, SI units

    | index | quantity | bounds | unit |
    |---|---|---|---|
    | 0–3 | joint angles q (MCP ab/ad, MCP, PIP, DIP) | ±π | rad |
    | 4–7 | joint velocities q̇ | ±100 | rad/s |
    | 8–15 | tendon forces f_t | 0…1000 | N |
    | 16–18 | fingertip position x (palm frame) | ±0.25 | m |
    | 19–21 | fingertip velocity ẋ | ±10 | m/s |
    | 22–24 | measured fingertip contact force (normal + friction, exerted) | ±200 | N |
    | 25–27 | object position relative to the thumb pad's top centre | ±0.5 | m |
    | 28–30 | object linear velocity | ±10 | m/s |
    | 31–34 | object orientation (unit quaternion w, x, y, z) | ±1 | 1 |
    | 35 | the episode's target grip force | 0…10 | N |
    | 36 | support in place (1) or withdrawn (0) | 0…1 | 1 |
    | 37–42 | previous action | ±1 | 1 |

    The bounds are generous physical limits (the sim reports divergence well inside them);
    observations are clipped into them. Scales differ by orders of magnitude: normalise
    (e.g. SB3 ``VecNormalize``) for learning.

    ## Rewards — each term is in ``info["reward_<term>"]``; they sum to the reward

    | term | value per step |
    |---|---|
    | ``approach`` | −w·min(‖x − grasp point‖ / 2 cm, 1), grasp point = centre of the object's top face lifted by the pad radius |
    | ``force`` | w·(1 − min(\\|f_n − f*\\| / f*, 1)) while in contact; f_n = −f_z is the grip normal force |
    | ``hold`` | w while the support is withdrawn and the object is held (slip < 5 mm) |
    | ``saturation`` | −w·(fraction of ticks with the tendon-range flag + fraction with motor-torque scaling) / 2 |
    | ``excess_force`` | −w·max(0, f_n − 2f*) / f* |
    | ``drop`` | −w once, when the episode terminates because the object fell |

    ## Episode

    - Reset randomises (documented ranges, kwargs ``*_range``): object size 9–14 mm (half-extent),
      mass 10–50 g, friction 0.6–1.0, start offset ±3 mm in x and y, target grip force 2–5 N,
      tendon stiffness ×0.8–1.2. ``reset(options={...})`` fixes any of ``object_size_m``,
      ``object_mass_kg``, ``object_friction``, ``object_offset_m`` (x, y), ``target_force_n``,
      ``tendon_stiffness_scale``.
    - Success (``info["is_success"]``): the support is withdrawn and over the last 1 s the object
      was held (slip < 5 mm from where it was when the support withdrew) with the grip normal
      force within ±20 % of the target.
    - Terminates when the object falls (more than 1 cm below the pad top or 3 cm from its start);
      truncated at 250 steps (5 s) by the registered TimeLimit.
    - A diverging simulation raises ``tendon_env.SimulationError``; reset to continue.

    ## Arguments
    All keyword-only, typed, with defaults; an unknown or invalid one raises ``ConfigError``.
    ``controller`` (a Cartesian law name, default ``"generic"``), ``object_shape``
    (``"box"``/``"cylinder"``/``"sphere"``), the randomisation ranges, ``support_withdraw_time_s``,
    the reward weights ``w_*``, ``sim_params`` (a dict of tendon-sim parameters), ``render_mode``
    (``"rgb_array"``), ``render_width``/``render_height``.

    ## Version history
    - v0: initial release.
    """

    def __init__(
        self,
        *,
        controller: str = "generic",
        object_shape: str = "box",
        object_size_range_m: tuple[float, float] = (0.009, 0.014),
        object_mass_range_kg: tuple[float, float] = (0.01, 0.05),
        object_friction_range: tuple[float, float] = (0.6, 1.0),
        object_offset_range_m: tuple[float, float] = (-0.003, 0.003),
        target_force_range_n: tuple[float, float] = (2.0, 5.0),
        tendon_stiffness_scale_range: tuple[float, float] = (0.8, 1.2),
        support_withdraw_time_s: float = 1.0,
        w_approach: float = 0.5,
        w_force: float = 1.0,
        w_hold: float = 1.0,
        w_saturation: float = 0.5,
        w_excess_force: float = 0.5,
        w_drop: float = 10.0,
        sim_params: dict[str, Any] | None = None,
        render_mode: str | None = None,
        render_width: int = 256,
        render_height: int = 256,
        **unknown: Any,
    ) -> None:
        reject_unknown("keyword argument", unknown)
        from .. import _core

        check_choice("controller", controller, _core.CARTESIAN_LAWS)
        self.object_shape = check_choice("object_shape", object_shape, ("box", "cylinder", "sphere"))
        self.ranges = {
            "object_size_m": check_range("object_size_range_m", object_size_range_m, lo=0.003, hi=0.02),
            "object_mass_kg": check_range("object_mass_range_kg", object_mass_range_kg, lo=1e-4, hi=1.0),
            "object_friction": check_range("object_friction_range", object_friction_range, lo=0.01, hi=3.0),
            "object_offset_m": check_range("object_offset_range_m", object_offset_range_m, lo=-0.01, hi=0.01),
            "target_force_n": check_range("target_force_range_n", target_force_range_n, lo=0.1, hi=8.0),
            "tendon_stiffness_scale": check_range("tendon_stiffness_scale_range", tendon_stiffness_scale_range, lo=0.1, hi=10.0),
        }
        self.support_withdraw_time_s = float(check_number("support_withdraw_time_s", support_withdraw_time_s, lo=0.0, hi=1e4))
        self.weights = {
            name: float(check_number(f"w_{name}", w, lo=0.0))
            for name, w in [("approach", w_approach), ("force", w_force), ("hold", w_hold), ("saturation", w_saturation), ("excess_force", w_excess_force), ("drop", w_drop)]
        }
        super().__init__(law_kind="cartesian", law=controller, plant="rapier", sim_params=sim_params, render_mode=render_mode, render_width=render_width, render_height=render_height)
        scene = self._nominal["scene"]
        self._pad_top = np.array(scene["thumb_pad_top_m"], dtype=np.float64)
        self._tip_radius = float(scene["tip_pad_radius_m"])
        self._ticks = self._sim.ticks_per_step
        self._withdraw_step = int(round(self.support_withdraw_time_s / self.dt))
        self._hold_window = int(round(1.0 / self.dt))
        self.action_space = spaces.Box(-1.0, 1.0, (6,), np.float32)
        m = self._tendons
        self.observation_space = self._obs_box(
            [
                ("q", 4, -np.pi, np.pi), ("qdot", 4, -100.0, 100.0), ("tendon_forces", m, 0.0, 1000.0),
                ("tip_position", 3, -0.25, 0.25), ("tip_velocity", 3, -10.0, 10.0), ("tip_force", 3, -200.0, 200.0),
                ("object_rel_pad", 3, -0.5, 0.5), ("object_velocity", 3, -10.0, 10.0), ("object_orientation", 4, -1.0, 1.0),
                ("target_force", 1, 0.0, 10.0), ("support", 1, 0.0, 1.0), ("previous_action", 6, -1.0, 1.0),
            ]
        )
        self._prev_action = np.zeros(6)
        self._target_force = 3.0
        self._episode: dict[str, Any] = {}
        self._steps = 0
        self._pinched_at: np.ndarray | None = None
        self._history: deque[bool] = deque(maxlen=self._hold_window)

    # --- episode ------------------------------------------------------------------------------
    def _draw(self, options: dict[str, Any]) -> tuple[dict[str, Any], float]:
        rng = self.np_random
        u = lambda key: float(rng.uniform(*self.ranges[key]))  # noqa: E731
        size, mass, fric = u("object_size_m"), u("object_mass_kg"), u("object_friction")
        off = [u("object_offset_m"), u("object_offset_m")]
        force, stiff = u("target_force_n"), u("tendon_stiffness_scale")
        if "object_size_m" in options:
            size = float(check_number("options['object_size_m']", options["object_size_m"], lo=0.003, hi=0.02))
        if "object_mass_kg" in options:
            mass = float(check_number("options['object_mass_kg']", options["object_mass_kg"], lo=1e-4, hi=1.0))
        if "object_friction" in options:
            fric = float(check_number("options['object_friction']", options["object_friction"], lo=0.01, hi=3.0))
        if "object_offset_m" in options:
            o = options["object_offset_m"]
            if np.shape(o) != (2,):
                raise ConfigError(f"options['object_offset_m'] must be (x, y), got {o!r}", field="object_offset_m", value=repr(o))
            off = [float(check_number("options['object_offset_m']", v, lo=-0.01, hi=0.01)) for v in o]
        if "target_force_n" in options:
            force = float(check_number("options['target_force_n']", options["target_force_n"], lo=0.1, hi=8.0))
        if "tendon_stiffness_scale" in options:
            stiff = float(check_number("options['tendon_stiffness_scale']", options["tendon_stiffness_scale"], lo=0.1, hi=10.0))
        episode = {
            "object": {"shape": self.object_shape, "size_m": size, "mass_kg": mass, "friction": fric, "offset_m": off},
            "tendon_stiffness_scale": stiff,
            "pretension_n": float(self._nominal["core"]["tension"]["pretension_n"]),
            "routing_radii_scale": 1.0,
        }
        return episode, force

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        options = dict(options or {})
        reject_unknown("reset option", options, _OPTIONS)
        self._episode, self._target_force = self._draw(options)
        self._reset_sim(self._episode)
        self._steps = 0
        self._prev_action = np.zeros(6)
        self._pinched_at = None
        self._history.clear()
        self._start_object = self._r("object_position").copy()
        info = self._state_info()
        info.update(target_force_n=self._target_force, episode={k: v for k, v in self._episode.items()})
        return self._obs(), info

    # --- dynamics -----------------------------------------------------------------------------
    def _targets(self, a: np.ndarray) -> np.ndarray:
        x_d = WORKSPACE_CENTER_M + a[:3] * WORKSPACE_HALF_M
        f_d = FORCE_LOW_N + (a[3:] + 1.0) * 0.5 * (FORCE_HIGH_N - FORCE_LOW_N)
        return np.concatenate([x_d, np.zeros(3), f_d])

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        a = np.clip(as_action(action, (6,)), -1.0, 1.0)
        if self._steps == self._withdraw_step:
            self._sim.set_support(False)
        summary, _ = self._step_sim(self._targets(a))
        self._steps += 1
        self._prev_action = a
        if self._pinched_at is None and not self._flag("support_enabled"):
            self._pinched_at = self._r("object_position").copy()

        obj = self._r("object_position")
        f_n = -float(self._r("tip_force")[2])
        f_star = self._target_force
        in_contact = self._flag("in_contact")
        fell = bool(obj[2] < self._pad_top[2] - 0.01 or np.linalg.norm(obj - self._start_object) > 0.03)
        slip = float(np.linalg.norm(obj - self._pinched_at)) if self._pinched_at is not None else 0.0
        held = self._pinched_at is not None and not fell and slip < 0.005
        force_ok = in_contact and abs(f_n - f_star) <= 0.2 * f_star
        self._history.append(bool(held and force_ok))

        top = self._top_point(obj)
        ticks = summary[self._step_fields["ticks"]]
        w = self.weights
        terms = {
            "approach": -w["approach"] * min(float(np.linalg.norm(self._r("tip_position") - top)) / 0.02, 1.0),
            "force": w["force"] * (1.0 - min(abs(f_n - f_star) / f_star, 1.0)) if in_contact else 0.0,
            "hold": w["hold"] if held else 0.0,
            "saturation": -w["saturation"] * 0.5 * (summary[self._step_fields["tendon_range_ticks"]] + summary[self._step_fields["torque_scaled_ticks"]]) / ticks,
            "excess_force": -w["excess_force"] * max(0.0, f_n - 2.0 * f_star) / f_star,
            "drop": -w["drop"] if fell else 0.0,
        }
        reward = float(sum(terms.values()))
        success = self._pinched_at is not None and len(self._history) == self._hold_window and all(self._history)
        info: dict[str, Any] = {f"reward_{k}": float(v) for k, v in terms.items()}
        info.update(
            is_success=bool(success),
            grip_force_n=f_n,
            target_force_n=f_star,
            slip_m=slip,
            in_contact=in_contact,
            object_fell=fell,
            tension_saturated_ticks=int(summary[self._step_fields["tension_saturated_ticks"]]),
            tendon_range_ticks=int(summary[self._step_fields["tendon_range_ticks"]]),
            torque_scaled_ticks=int(summary[self._step_fields["torque_scaled_ticks"]]),
            peak_tendon_force_n=float(summary[self._step_fields["peak_tendon_force_n"]]),
        )
        return self._obs(), reward, fell, False, info

    def _top_point(self, obj: np.ndarray) -> np.ndarray:
        size = self._episode["object"]["size_m"]
        return obj + np.array([0.0, 0.0, size + self._tip_radius])

    def _obs(self) -> np.ndarray:
        r = self._r
        support = 1.0 if self._flag("support_enabled") else 0.0
        obs = np.concatenate(
            [
                r("q"), r("qdot"), r("tendon_forces"), r("tip_position"), r("tip_velocity"), r("tip_force"),
                r("object_position") - self._pad_top, r("object_linear_velocity"), r("object_orientation"),
                [self._target_force, support], self._prev_action,
            ]
        )
        return self._clip_obs(obs)
