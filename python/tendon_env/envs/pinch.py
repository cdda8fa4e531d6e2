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
]


def default_config() -> dict[str, Any]:
    """Every Pinch keyword argument with its default (from the Rust ``PinchConfig``)."""
    return _core.Pinch().config()


def nominal_conditions(sim_params: dict[str, Any] | None = None) -> dict[str, Any]:
    """The keyword arguments of the ``nominal`` tier: randomisation off (object size, mass and
    friction at the scene's nominal values, ``scene.object`` of ``sim_params``; no start
    offset; nominal tendon stiffness). The target grip force is still drawn from its range: it is
    the task's command, not a disturbance."""
    return tier_overrides("nominal", sim_params)


def tier_overrides(tier: str, sim_params: dict[str, Any] | None = None) -> dict[str, Any]:
    """The keyword arguments that turn the default Pinch-v1 into benchmark tier ``tier`` (from the
    Rust tiers, ``tendon_sim::task::tiers``); ``PinchEnv(tier=...)`` is the same task."""
    return _core.pinch_tier_overrides(tier, None if sim_params is None else plain(sim_params))


#: The benchmark tiers, easiest first, with what each adds (from Rust).
TIERS: dict[str, str] = dict(_core.pinch_tiers())


def _camel(tier: str) -> str:
    return "".join(part.capitalize() for part in tier.split("_"))


#: The Gymnasium id of each tier: ``default`` is ``tendon_env/Pinch-v1`` itself.
TIER_IDS: dict[str, str] = {
    t: "tendon_env/Pinch-v1" if t == "default" else f"tendon_env/Pinch{_camel(t)}-v1" for t in TIERS
}


def _value(v: Any) -> str:
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, str):
        return f'"{v}"'
    return f"{v:g}" if isinstance(v, float) else str(v)


def tier_table() -> str:
    """The markdown table of the tiers: id, what each adds, and the keyword arguments in which
    it differs from the default (alphabetical) (generated from the Rust tiers; the README holds a copy)."""
    rows = [
        "| tier | Gymnasium id | what it adds | keyword arguments (differences from ``default``) |",
        "|---|---|---|---|",
    ]
    for t, what in TIERS.items():
        if t in ("hard", "default"):
            kwargs = "those of the five tiers above, together" if t == "hard" else "—"
        else:
            kwargs = "<br>".join(f"``{k}={_value(v)}``" for k, v in tier_overrides(t).items())
        rows.append(f"| ``{t}`` | ``{TIER_IDS[t]}`` | {what} | {kwargs} |")
    return "\n".join(rows)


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
    | ``in_band`` | w while in the success band: held, in contact and \\|f_n − f*\\| ≤ ``force_tolerance``·f* (w = 0 by default) |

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
      ``tip_force``), ``target_force_n``, the drawn ``scene`` (object, thumb pad, tendon stiffness, plant
      error) and ``conditions``.
    - Success (``info["is_success"]``): the support is withdrawn and over the last
      ``success_window_s`` the object was held (slip below ``slip_limit_m`` from where it was
      when the support withdrew) with the grip normal force within ±``force_tolerance`` of the
      target.
    - Terminates when the object falls (``fall_below_pad_m`` below the pad top or
      ``fall_distance_m`` from its start); truncated at 250 steps (5 s) by the registered TimeLimit.
    - A diverging simulation raises ``tendon_env.SimulationError``; reset to continue.

    ## Benchmark tiers

    ``tier="<name>"`` (or the tier's Gymnasium id) starts from a tier; every other keyword argument
    overrides single fields of it. Every condition is off in ``default``. Generated from the Rust
    tiers:

{tier_table()}

    The conditions: ``object_shapes`` (drawn uniformly; ``"box"``, ``"cylinder"``, ``"sphere"``,
    ``"capsule"``), ``object_yaw_range_rad`` (about the pinch axis); ``pad_offset_range_m``,
    ``pad_tilt_range_rad``, ``pad_friction_range`` (the thumb pad's pose and friction);
    ``force_profile_*`` (target changes during the hold: steps, or ramps of a drawn duration, to
    targets drawn from ``target_force_range_n``; the ``target_force`` observation follows);
    ``impulse_*``, ``pull_*`` and ``disturbance_window_s`` (Poisson impulses and sustained pulls
    on the object, magnitude drawn per episode, directions uniform); ``noise_scale_range`` and
    ``noise_std_*`` (Gaussian noise on joint angles and velocities, tendon forces, fingertip
    force, object position and orientation), ``obs_latency_steps`` and ``action_latency_steps``
    (delays in policy steps); ``plant_*_scale_range`` (the plant's routing radii, each drawn
    independently, tendon stiffness and pretension differ from the controller's nominal model).
    The reset info's ``conditions`` holds what was drawn (force profile, impulses, pulls, noise
    scale, latencies); the step info's ``impulse_ns`` and ``pull_force_n`` what acted.

    ## Arguments
    All keyword-only, typed, with defaults (``tendon_env.envs.pinch.default_config()`` lists
    them); an unknown or invalid one raises ``ConfigError`` naming it: ``controller`` (a
    Cartesian law name), ``tier``, ``object_shape`` (``"box"``/``"cylinder"``/``"sphere"``/``"capsule"``), the ranges, the
    rules (``support_withdraw_time_s``, ``success_window_s``, ``slip_limit_m``,
    ``force_tolerance``, ...), the action boxes, the reward weights ``w_*``, ``sim_params`` (a
    dict of tendon-sim parameters), ``render_mode`` (``"rgb_array"``),
    ``render_width``/``render_height``.

    ## Version history
    - v1, wrapper-safe info keys: the reset info's drawn scene is ``scene`` (was ``episode``, the
      key that Gymnasium's ``RecordEpisodeStatistics`` and SB3's ``Monitor`` reserve for episode
      returns and lengths); no reset or step info key collides with a Gymnasium or SB3 wrapper.
      Observations, rewards and dynamics are unchanged (the id stays v1).
    - v1, benchmark conditions: the conditions and tiers above, each off by default; the default
      task's episodes, observations, rewards and dynamics are bit-identical (the step info gains
      ``impulse_ns`` and ``pull_force_n``, the reset info ``conditions``).
    - v1: the task runs in Rust (one call per step); episodes are drawn by the Rust seed stream
      (other episodes per seed than v0, same distributions); faster contact settings of the
      physics (see ``tendon_sim::params::TimingParams``).
    - v0: initial release (task rules in numpy).
    """


class PinchEnv(gym.Env):
    __doc__ = _doc()

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50}

    def __init__(
        self,
        *,
        sim_params: dict[str, Any] | None = None,
        render_mode: str | None = None,
        render_width: int = 256,
        render_height: int = 256,
        **task_kwargs: Any,
    ) -> None:
        super().__init__()
        if render_mode is not None:
            check_choice("render_mode", render_mode, self.metadata["render_modes"])
        self.render_width = int(check_number("render_width", render_width, lo=1, hi=4096, integer=True))
        self.render_height = int(check_number("render_height", render_height, lo=1, hi=4096, integer=True))
        if sim_params is not None and not isinstance(sim_params, dict):
            raise ConfigError(
                "sim_params must be a dict of tendon-sim parameters", field="sim_params", value=repr(sim_params)
            )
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

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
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
