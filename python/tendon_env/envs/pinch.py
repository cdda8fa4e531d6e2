"""``tendon_env/Pinch-v0``: pinch an object between the fingertip and the thumb pad and hold it
with a target grip force after its support is withdrawn."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from .._validation import as_action, check_choice, check_number, check_range, reject_unknown
from .base import FingerBaseEnv
from .pinch_task import FORCE_HIGH_N, FORCE_LOW_N, OPTIONS, WORKSPACE_CENTER_M, WORKSPACE_HALF_M, PinchTask

__all__ = ["PinchEnv", "WORKSPACE_CENTER_M", "WORKSPACE_HALF_M", "FORCE_LOW_N", "FORCE_HIGH_N", "pinch_kwargs", "nominal_conditions"]


def pinch_kwargs(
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
    **unknown: Any,
) -> dict[str, Any]:
    """Validates the task keyword arguments of Pinch-v0 (shared by the single and vector envs)."""
    reject_unknown("keyword argument", unknown)
    from .. import _core

    return {
        "controller": check_choice("controller", controller, _core.CARTESIAN_LAWS),
        "object_shape": check_choice("object_shape", object_shape, ("box", "cylinder", "sphere")),
        "ranges": {
            "object_size_m": check_range("object_size_range_m", object_size_range_m, lo=0.003, hi=0.02),
            "object_mass_kg": check_range("object_mass_range_kg", object_mass_range_kg, lo=1e-4, hi=1.0),
            "object_friction": check_range("object_friction_range", object_friction_range, lo=0.01, hi=3.0),
            "object_offset_m": check_range("object_offset_range_m", object_offset_range_m, lo=-0.01, hi=0.01),
            "target_force_n": check_range("target_force_range_n", target_force_range_n, lo=0.1, hi=8.0),
            "tendon_stiffness_scale": check_range("tendon_stiffness_scale_range", tendon_stiffness_scale_range, lo=0.1, hi=10.0),
        },
        "support_withdraw_time_s": float(check_number("support_withdraw_time_s", support_withdraw_time_s, lo=0.0, hi=1e4)),
        "weights": {
            name: float(check_number(f"w_{name}", w, lo=0.0))
            for name, w in [("approach", w_approach), ("force", w_force), ("hold", w_hold), ("saturation", w_saturation), ("excess_force", w_excess_force), ("drop", w_drop)]
        },
    }


def nominal_conditions(sim_params: dict[str, Any] | None = None) -> dict[str, tuple[float, float]]:
    """Pinch-v0 keyword arguments that switch the randomisation off: object size, mass and
    friction at the scene's nominal values (``scene.object`` of ``sim_params``, by default
    tendon-sim's ``ObjectParams::default``), no start offset, nominal tendon stiffness. The target
    grip force is still drawn from its range: it is the task's command, not a disturbance."""
    import json

    from .. import _core

    obj = json.loads(_core.Sim(json.dumps(sim_params or {})).params_json())["scene"]["object"]
    return {
        "object_size_range_m": (obj["size_m"], obj["size_m"]),
        "object_mass_range_kg": (obj["mass_kg"], obj["mass_kg"]),
        "object_friction_range": (obj["friction"], obj["friction"]),
        "object_offset_range_m": (0.0, 0.0),
        "tendon_stiffness_scale_range": (1.0, 1.0),
    }


def observation_box(env: FingerBaseEnv) -> spaces.Box:
    """The documented observation bounds of Pinch-v0."""
    m = env._tendons
    return env._obs_box(
        [
            ("q", 4, -np.pi, np.pi), ("qdot", 4, -100.0, 100.0), ("tendon_forces", m, 0.0, 1000.0),
            ("tip_position", 3, -0.25, 0.25), ("tip_velocity", 3, -10.0, 10.0), ("tip_force", 3, -200.0, 200.0),
            ("object_rel_pad", 3, -0.5, 0.5), ("object_velocity", 3, -10.0, 10.0), ("object_orientation", 4, -1.0, 1.0),
            ("target_force", 1, 0.0, 10.0), ("support", 1, 0.0, 1.0), ("previous_action", 6, -1.0, 1.0),
        ]
    )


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
    | ``hold`` | w·(1 − slip / 5 mm) while the support is withdrawn and the object is held (slip < 5 mm from where it was at the withdrawal) |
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
        sim_params: dict[str, Any] | None = None,
        render_mode: str | None = None,
        render_width: int = 256,
        render_height: int = 256,
        **task_kwargs: Any,
    ) -> None:
        cfg = pinch_kwargs(**task_kwargs)
        self.config = cfg
        super().__init__(law_kind="cartesian", law=cfg["controller"], plant="rapier", sim_params=sim_params, render_mode=render_mode, render_width=render_width, render_height=render_height)
        self._task = PinchTask(
            1, layout=self._layout, step_fields=self._step_fields, nominal=self._nominal, object_shape=cfg["object_shape"], ranges=cfg["ranges"],
            weights=cfg["weights"], withdraw_step=int(round(cfg["support_withdraw_time_s"] / self.dt)), hold_window=int(round(1.0 / self.dt)),
        )
        self.action_space = spaces.Box(-1.0, 1.0, (6,), np.float32)
        self.observation_space = observation_box(self)
        self._episode: dict[str, Any] = {}
        self._rows = slice(None)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        options = dict(options or {})
        reject_unknown("reset option", options, OPTIONS)
        self._episode, target_force = self._task.draw(self.np_random, options)
        self._reset_sim(self._episode)
        self._task.begin(0, self._episode, target_force, self._ro)
        info = self._state_info()
        info.update(target_force_n=target_force, episode=self._episode)
        return self._obs(), info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        a = as_action(action, (6,))[None, :]
        if self._task.withdraw_now()[0]:
            self._sim.set_support(False)
        summary, _ = self._step_sim(self._task.targets(a)[0])
        reward, fell, info = self._task.after_step_one(a[0], self._ro, summary)
        return self._obs(), reward, fell, False, info

    def _obs(self) -> np.ndarray:
        return self._clip_obs(self._task.observe(self._ro[None, :])[0])
