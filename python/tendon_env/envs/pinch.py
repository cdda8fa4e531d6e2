"""``tendon_env/Pinch-v1``: pinch an object between the fingertip and the thumb pad and hold it
with a target grip force after its support is withdrawn.

The task — its configuration, episode draws, observation, reward, success and termination —
lives in Rust (``tendon_sim::task::pinch``); this module adapts it to Gymnasium: spaces from its
observation layout, the docstring tables from its layout and configuration.
"""

from __future__ import annotations

import copy
import json
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .. import _core
from .._convert import plain
from .._validation import check_choice, check_number
from ..errors import ConfigError

__all__ = ["PinchEnv", "nominal_conditions", "default_config", "observation_table", "spaces_of"]


def default_config() -> dict[str, Any]:
    """Every Pinch keyword argument with its default (from the Rust ``PinchConfig``)."""
    return _core.Pinch().config()


def nominal_conditions(sim_params: dict[str, Any] | None = None) -> dict[str, tuple[float, float]]:
    """Pinch keyword arguments that switch the randomisation off: object size, mass and
    friction at the scene's nominal values (``scene.object`` of ``sim_params``, by default
    tendon-sim's ``ObjectParams::default``), no start offset, nominal tendon stiffness. The target
    grip force is still drawn from its range: it is the task's command, not a disturbance."""
    obj = json.loads(_core.Sim(json.dumps(plain(sim_params or {}))).params_json())["scene"]["object"]
    return {
        "object_size_range_m": (obj["size_m"], obj["size_m"]),
        "object_mass_range_kg": (obj["mass_kg"], obj["mass_kg"]),
        "object_friction_range": (obj["friction"], obj["friction"]),
        "object_offset_range_m": (0.0, 0.0),
        "tendon_stiffness_scale_range": (1.0, 1.0),
    }


def spaces_of(fields: list[dict[str, Any]]) -> tuple[dict[str, slice], spaces.Box]:
    """The observation layout (name → slice) and the float32 observation Box of the Rust
    layout's fields (``observation_fields()``)."""
    layout = {f["name"]: slice(f["start"], f["stop"]) for f in fields}
    lo = np.concatenate([np.full(f["stop"] - f["start"], f["low"]) for f in fields]).astype(np.float32)
    hi = np.concatenate([np.full(f["stop"] - f["start"], f["high"]) for f in fields]).astype(np.float32)
    return layout, spaces.Box(lo, hi, dtype=np.float32)


def _bound(v: float) -> str:
    return "±π" if v == np.pi else f"{v:g}"


def observation_table(fields: list[dict[str, Any]]) -> str:
    """The observation table of the docstring, from the Rust layout."""
    rows = ["| index | name | quantity | bounds | unit |", "|---|---|---|---|---|"]
    for f in fields:
        idx = f"{f['start']}" if f["stop"] - f["start"] == 1 else f"{f['start']}–{f['stop'] - 1}"
        lo, hi = f["low"], f["high"]
        bounds = f"±{_bound(hi)}" if lo == -hi else f"{_bound(lo)}…{_bound(hi)}"
        rows.append(f"| {idx} | ``{f['name']}`` | {f['doc']} | {bounds} | {f['unit']} |")
    return "\n".join(rows)


def _box(lo: list[float], hi: list[float]) -> str:
    return " × ".join(f"[{a:g}, {b:g}]" for a, b in zip(lo, hi))


def _doc() -> str:
    spec = _core.Pinch()
    cfg, fields = spec.config(), spec.observation_fields()
    c, h = np.array(cfg["workspace_center_m"]), np.array(cfg["workspace_half_m"])
    n = fields[-1]["stop"]
    terms = ", ".join(f"``{k}``" for k, _ in spec.info_fields())
    return f"""Pinch-grasp with the tendon-driven DLR David index finger on rapier.

    The agent sets a Cartesian endpoint target x_d and force f_d at 50 Hz; in Rust, the
    decoupled ``generic`` law (9)+(31) with tension management turns them into desired tendon
    forces at 1 kHz, an impedance loop into motor torques, and motors pull the tendons through
    series-elastic springs on the rapier finger. An object rests between fingertip and thumb pad
    on a support, which withdraws at ``support_withdraw_time_s``; then only the grip holds it
    (gravity pulls along palm −y, the pinch axis is palm z).

    ## Action space — ``Box(-1, 1, (6,), float32)``, clipped to [-1, 1]

    | index | meaning | mapping (palm frame) | unit |
    |---|---|---|---|
    | 0–2 | endpoint target x_d | ``workspace_center_m + a·workspace_half_m`` = {_box(list(c - h), list(c + h))} | m |
    | 3–5 | endpoint force f_d (exerted by the fingertip) | affine from [-1, 1] to [``force_low_n``, ``force_high_n``] = {_box(cfg["force_low_n"], cfg["force_high_n"])} | N |

    ## Observation space — ``Box(low, high, ({n},), float32)``, SI units

    ``env.observation_layout`` maps each name to its slice (the layout is 35 + m entries for m
    tendons). Generated from the Rust layout:

{observation_table(fields)}

    The bounds are generous physical limits (the sim reports divergence well inside them);
    observations are clipped into them. Scales differ by orders of magnitude: normalise
    (e.g. SB3 ``VecNormalize``) for learning.

    ## Rewards — each term is in ``info["reward_<term>"]``; they sum to the reward

    | term | value per step |
    |---|---|
    | ``approach`` | −w·min(‖x − grasp point‖ / ``approach_scale_m``, 1), grasp point = centre of the object's top face lifted by the pad radius |
    | ``force`` | w·(1 − min(\\|f_n − f*\\| / f*, 1)) while in contact; f_n = −f_z is the grip normal force |
    | ``hold`` | w·(1 − slip / ``slip_limit_m``) while the support is withdrawn and the object is held (slip below the limit) |
    | ``saturation`` | −w·(fraction of ticks with the tendon-range flag + fraction with motor-torque scaling) / 2 |
    | ``excess_force`` | −w·max(0, f_n − 2f*) / f* |
    | ``drop`` | −w once, when the episode terminates because the object fell |

    The step info holds {terms}.

    ## Episode

    - Reset draws the episode from the env's seed stream (ChaCha8, in Rust): object size, mass,
      friction, start offset (x and y), target grip force and tendon stiffness from their
      ``*_range`` keyword arguments (defaults: size {_box([cfg["object_size_range_m"][0]], [cfg["object_size_range_m"][1]])} m,
      mass {_box([cfg["object_mass_range_kg"][0]], [cfg["object_mass_range_kg"][1]])} kg, friction {_box([cfg["object_friction_range"][0]], [cfg["object_friction_range"][1]])},
      offset {_box([cfg["object_offset_range_m"][0]], [cfg["object_offset_range_m"][1]])} m, target {_box([cfg["target_force_range_n"][0]], [cfg["target_force_range_n"][1]])} N, stiffness
      ×{_box([cfg["tendon_stiffness_scale_range"][0]], [cfg["tendon_stiffness_scale_range"][1]])}). ``reset(options={{...}})`` fixes any of ``object_size_m``,
      ``object_mass_kg``, ``object_friction``, ``object_offset_m`` (x, y), ``target_force_n``,
      ``tendon_stiffness_scale``. The reset info holds the rest state (``q``, ``tip_position``,
      ``tip_force``), ``target_force_n`` and the drawn ``episode``.
    - Success (``info["is_success"]``): the support is withdrawn and over the last
      ``success_window_s`` the object was held (slip below ``slip_limit_m`` from where it was
      when the support withdrew) with the grip normal force within ±``force_tolerance`` of the
      target.
    - Terminates when the object falls (``fall_below_pad_m`` below the pad top or
      ``fall_distance_m`` from its start); truncated at 250 steps (5 s) by the registered TimeLimit.
    - A diverging simulation raises ``tendon_env.SimulationError``; reset to continue.

    ## Arguments
    All keyword-only, typed, with defaults (``tendon_env.envs.pinch.default_config()`` lists
    them); an unknown or invalid one raises ``ConfigError`` naming it: ``controller`` (a
    Cartesian law name), ``object_shape`` (``"box"``/``"cylinder"``/``"sphere"``), the ranges, the
    rules (``support_withdraw_time_s``, ``success_window_s``, ``slip_limit_m``,
    ``force_tolerance``, ...), the action boxes, the reward weights ``w_*``, ``sim_params`` (a
    dict of tendon-sim parameters), ``render_mode`` (``"rgb_array"``),
    ``render_width``/``render_height``.

    ## Version history
    - v1: the task runs in Rust (one call per step); episodes are drawn by the Rust seed stream
      (other episodes per seed than v0, same distributions); faster contact settings of the
      physics (see ``tendon_sim::params::TimingParams``).
    - v0: initial release (task rules in numpy).
    """


class PinchEnv(gym.Env):
    __doc__ = _doc()

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50}

    def __init__(self, *, sim_params: dict[str, Any] | None = None, render_mode: str | None = None, render_width: int = 256, render_height: int = 256, **task_kwargs: Any) -> None:
        super().__init__()
        if render_mode is not None:
            check_choice("render_mode", render_mode, self.metadata["render_modes"])
        self.render_width = int(check_number("render_width", render_width, lo=1, hi=4096, integer=True))
        self.render_height = int(check_number("render_height", render_height, lo=1, hi=4096, integer=True))
        if sim_params is not None and not isinstance(sim_params, dict):
            raise ConfigError("sim_params must be a dict of tendon-sim parameters", field="sim_params", value=repr(sim_params))
        self.render_mode = render_mode
        self._env = _core.Pinch(plain(task_kwargs), plain(sim_params))
        #: The full task configuration (every keyword argument, defaults filled in).
        self.config: dict[str, Any] = self._env.config()
        #: Name → slice of each observation field (from the Rust layout).
        self.observation_layout: dict[str, slice]
        self.observation_layout, self.observation_space = spaces_of(self._env.observation_fields())
        self.action_space = spaces.Box(-1.0, 1.0, (6,), np.float32)
        self.metadata = {**type(self).metadata, "render_fps": round(1.0 / self._env.dt_s)}

    @property
    def dt(self) -> float:
        """Policy period [s]."""
        return self._env.dt_s

    def __copy__(self) -> PinchEnv:
        # A shallow copy would share the Rust world: copies are always independent.
        return copy.deepcopy(self)

    @property
    def task(self) -> Any:
        """The Rust task (``tendon_env._core.Pinch``): readouts, action maps, episode."""
        return self._env

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        if seed is None and not self._env.is_seeded:
            seed = int(self.np_random.integers(2**63))
        return self._env.reset(seed, plain(options))

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        return self._env.step(action)

    def readouts(self) -> dict[str, np.ndarray]:
        """The simulation's named readouts after the last reset or step (palm frame, SI)."""
        flat = self._env.readouts()
        return {k: flat[a:b] for k, (a, b) in _core.readout_layout(self._env.tendons).items()}

    def render(self) -> np.ndarray | None:  # type: ignore[override]
        """The Rust-rendered RGB frame (height, width, 3) uint8 when ``render_mode="rgb_array"``."""
        if self.render_mode is None:
            gym.logger.warn("render() called without render_mode; pass render_mode='rgb_array'")
            return None
        return self._env.render(self.render_width, self.render_height)
