"""The docstring of ``Pinch-v1``, generated from the Rust task's spec (``_core.PinchSpec``: no
simulation is built): its tables of actions, observations, rewards and tiers cannot drift from
what the task does."""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import _core

#: The tiers, easiest first, with what each adds (from Rust).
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
            kwargs = "<br>".join(f"``{k}={_value(v)}``" for k, v in _core.pinch_tier_overrides(t).items())
        rows.append(f"| ``{t}`` | ``{TIER_IDS[t]}`` | {what} | {kwargs} |")
    return "\n".join(rows)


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


def reward_table(terms: list[dict[str, str]]) -> str:
    """The reward table of the docstring, from the Rust table of terms."""
    rows = ["| term | weight | value per step |", "|---|---|---|"]
    for t in terms:
        doc = t["doc"].replace("`", "``").replace("|", "\\|")
        rows.append(f"| ``{t['name']}`` | ``{t['weight']}`` | {doc} |")
    return "\n".join(rows)


def _box(lo: list[float], hi: list[float]) -> str:
    return " × ".join(f"[{a:g}, {b:g}]" for a, b in zip(lo, hi))


def _range(cfg: dict[str, Any], key: str) -> str:
    return _box([cfg[key][0]], [cfg[key][1]])


def _spaces(spec: Any) -> str:
    cfg, fields, privileged = spec.config(), spec.observation_fields(), spec.privileged_fields()
    c, h = np.array(cfg["workspace_center_m"]), np.array(cfg["workspace_half_m"])
    x_box, f_box = _box(list(c - h), list(c + h)), _box(cfg["force_low_n"], cfg["force_high_n"])
    return f"""## Action space — ``Box(-1, 1, ({spec.action_len},), float32)``, clipped to [-1, 1]

    | index | meaning | mapping (palm frame) | unit |
    |---|---|---|---|
    | 0–2 | endpoint target x_d | ``workspace_center_m + a·workspace_half_m`` = {x_box} | m |
    | 3–5 | endpoint force f_d (on the object) | [-1, 1] affine onto [``force_low_n``, ``force_high_n``] = {f_box} | N |
    | 6 | stiffness kcp of eq. (27), with ``stiffness_range_n_per_m=[lo, hi]`` | ``lo·(hi/lo)^((a + 1)/2)`` | N/m |

    Index 6 is a variable-impedance action: log-uniform over the range (a = 0 is the geometric
    mean), acting after the action latency as the rest of the action. Without a range the
    action has six components and kcp is ``sim_params``' ``core.cartesian.kcp_n_per_m`` (the
    paper's 1333 N/m).

    ## Observation space — ``Box(low, high, ({fields[-1]["stop"]},), float32)``, SI units

    ``env.observation_layout`` maps each name to its slice (the layout is 35 + m entries for m
    tendons). Generated from the Rust layout:

{observation_table(fields)}

    The bounds are generous physical limits (the sim reports divergence well inside them);
    observations are clipped into them. Scales differ by orders of magnitude: normalise
    (e.g. SB3 ``VecNormalize``) for learning.

    ## Privileged block — ``observation_mode="dict"``

    ``Dict({{"observation": <the Box above>, "privileged": Box(({privileged[-1]["stop"]},))}})``, for
    critics, teachers and oracles (never a deployed policy). ``env.privileged_layout`` maps each
    name to its slice. It starts with the true observation — the fields above, without noise or
    latency (bit-equal to the observation where sensing is ideal) — and goes on with:

{observation_table(privileged[len(fields) :])}"""


def _episode(spec: Any) -> str:
    cfg = spec.config()
    steps = spec.max_episode_steps
    return f"""## Episode

    - Reset draws the episode from the env's seed stream (ChaCha8, in Rust): object size, mass,
      friction, start offset (x and y), target grip force and tendon stiffness from their
      ``*_range`` keyword arguments (defaults: size {_range(cfg, "object_size_range_m")} m,
      mass {_range(cfg, "object_mass_range_kg")} kg, friction {_range(cfg, "object_friction_range")},
      offset {_range(cfg, "object_offset_range_m")} m, target {_range(cfg, "target_force_range_n")} N, stiffness
      ×{_range(cfg, "tendon_stiffness_scale_range")}). ``reset(options={{...}})`` fixes any of ``object_size_m``,
      ``object_mass_kg``, ``object_friction``, ``object_offset_m`` (x, y), ``target_force_n``,
      ``tendon_stiffness_scale``, ``object_shape``, ``object_yaw_rad``. The reset info holds the rest
      state (``q``, ``tip_position``, ``tip_force``), ``target_force_n``, the drawn ``scene`` (object,
      thumb pad ``pad``, tendon stiffness, plant error ``plant``) and ``conditions``.
    - Success (``info["is_success"]``): the support is withdrawn and over the last
      ``success_window_s`` the object was held (slip below ``slip_limit_m`` from where it was
      when the support withdrew) with the grip normal force within ±``force_tolerance`` of the
      target: the step info's ``in_band`` in every step of the window (``held`` without the force
      condition; ``time_since_withdraw_s`` and ``ticks`` for the clocks).
    - Terminates when the object falls (``fall_below_pad_m`` below the pad top or
      ``fall_distance_m`` from its start); truncated at ``max_episode_steps`` = {steps} steps
      ({steps * spec.dt_s:g} s) by the registered TimeLimit.
    - A diverging simulation raises ``tendon_env.SimulationError``; reset to continue."""


_CONDITIONS = """The conditions: ``object_shapes`` (drawn uniformly; ``"box"``, ``"cylinder"``, ``"sphere"``,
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
    scale, latencies); the step info's ``impulse_ns`` and ``pull_force_n`` what acted."""

_ARGUMENTS = """## Arguments
    All keyword-only, typed, with defaults (``tendon_env.envs.pinch.default_config()`` lists
    them); an unknown or invalid one raises ``ConfigError`` naming it: ``controller`` (a
    Cartesian law name), ``tier``, ``object_shape`` (``"box"``/``"cylinder"``/``"sphere"``/``"capsule"``),
    the ranges, the rules (``support_withdraw_time_s``, ``success_window_s``, ``slip_limit_m``,
    ``force_tolerance``, ...), ``max_episode_steps``, the action boxes, the reward weights ``w_*``,
    ``sim_params`` (a dict of tendon-sim parameters), ``render_mode`` (``"rgb_array"``),
    ``render_width``/``render_height``, ``observation_mode`` (``"flat"``, the default, or ``"dict"``)."""

_HISTORY = """## Version history
    - v1, physics rate: ``sim_params["timing"]`` gains ``ticks_per_physics_step`` (2: rapier at
      500 Hz, the drive and inner loop still at 1 kHz) and ``implicit_tendon_springs`` (the
      tendons' joint stiffness made implicit, rapier patch 0003); both off by default, so the
      default task is bit-identical; ``bench/physics_rate.py`` measures them. Snapshots are
      format version 5.
    - v1, privileged block: ``observation_mode="dict"`` adds it (``"flat"``, the default, is
      unchanged); snapshots are format version 4 (they keep the mode).
    - v1, one model of an episode: the reset info's ``scene`` names the thumb pad ``pad`` and the
      plant's model error ``plant`` (were ``thumb_pad`` and ``plant_error``, the names of an old
      randomiser); the step info gains ``held``, ``in_band``, ``time_since_withdraw_s`` and
      ``ticks`` (the rules' own flags and clocks); the config gains ``max_episode_steps``.
      Episodes, observations, rewards and dynamics are bit-identical.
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
    - v0: initial release (task rules in numpy)."""


def pinch_doc() -> str:
    """The docstring of :class:`tendon_env.PinchEnv` (from the default spec)."""
    spec = _core.PinchSpec()
    keys = ", ".join(f"``{k}``" for k, _ in spec.info_fields())
    return f"""Pinch-grasp with the tendon-driven DLR David index finger on rapier.

    The agent sets a Cartesian endpoint target x_d and force f_d at {1 / spec.dt_s:g} Hz; in Rust, the
    decoupled ``generic`` law (9)+(31) with tension management turns them into desired tendon
    forces at 1 kHz, an impedance loop into motor torques, and motors pull the tendons through
    series-elastic springs on the rapier finger. An object rests between fingertip and thumb pad
    on a support, which withdraws at ``support_withdraw_time_s``; then only the grip holds it
    (gravity pulls along palm −y, the pinch axis is palm z).

    {_spaces(spec)}

    ## Rewards — each term is in the step info (its key ``reward_<term>``); they sum to the reward

{reward_table(spec.reward_terms())}

    The step info holds {keys}.

    {_episode(spec)}

    ## Benchmark tiers

    ``tier="<name>"`` (or the tier's Gymnasium id) starts from a tier; every other keyword argument
    overrides single fields of it. Every condition is off in ``default``. Generated from the Rust
    tiers:

{tier_table()}

    {_CONDITIONS}

    {_ARGUMENTS}

    {_HISTORY}
    """
