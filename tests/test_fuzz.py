"""Fuzzing of every input a user gives: task keyword arguments, ``sim_params``, reset options,
action sequences and the control functions. Every case must end in a working env whose
observations are finite and inside the observation space, or in a typed error
(``ConfigError`` naming the field, ``ValueError``/``TypeError`` for bad arrays,
``SimulationError`` for a diverging simulation) — never a panic, never a NaN.

Cases per kind (``max_examples``): task kwargs 2,000; sim_params 1,000; reset options 2,000;
action sequences 2,000; control functions 3,000 — 10,000 in all.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from tendon_env import ConfigError, SimulationError, _core, control

DEFAULTS = _core.PinchSpec().config()


def bounds(spec: _core.PinchSpec) -> tuple[np.ndarray, np.ndarray]:
    """The observation's bounds from a task's own spec (a stiffness range adds a field)."""
    fields = spec.observation_fields()
    low, high = ([np.full(f["stop"] - f["start"], f[k]) for f in fields] for k in ("low", "high"))
    return np.concatenate(low).astype(np.float32), np.concatenate(high).astype(np.float32)


LOW, HIGH = bounds(_core.PinchSpec())
FUZZ = settings(
    deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much], derandomize=True
)

# Values of every kind: extremes, non-finite, wrong types.
weird_float = st.sampled_from([math.nan, math.inf, -math.inf, 0.0, -0.0, 1e-300, -1e300, 1e300, 5e-324])
number = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-(10**20), 10**20), weird_float)
scalar = st.one_of(number, st.booleans(), st.none(), st.text(max_size=5))
value = st.one_of(
    scalar,
    st.lists(number, max_size=4),
    st.tuples(number, number),
    st.dictionaries(st.text(max_size=4), scalar, max_size=2),
)


def check_obs(obs: np.ndarray, low: np.ndarray = LOW, high: np.ndarray = HIGH) -> None:
    assert obs.dtype == np.float32 and obs.shape == low.shape
    assert np.isfinite(obs).all(), "never a NaN observation"
    assert (obs >= low).all() and (obs <= high).all(), "inside the observation space"


def run_briefly(env: _core.Pinch, steps: int = 2) -> None:
    """A reset and a few zero actions, each observation checked against the env's own space."""
    spec = env.spec()
    low, high = bounds(spec)
    obs, _ = env.reset(seed=0)
    check_obs(obs, low, high)
    for _ in range(steps):
        try:
            obs, reward, *_ = env.step(np.zeros(spec.action_len))
        except SimulationError:
            return  # a typed, documented outcome of wild physics parameters
        check_obs(obs, low, high)
        assert math.isfinite(reward)


def near_default(key: str) -> st.SearchStrategy:
    """A value of the right shape near the default of ``key`` (often valid), or a wild one."""
    d = DEFAULTS[key]
    if isinstance(d, list):
        return st.lists(st.one_of(st.floats(-0.05, 10.0), weird_float), min_size=len(d), max_size=len(d))
    if isinstance(d, float):
        return st.one_of(st.floats(-1.0, 20.0), weird_float)
    return value


kwargs = st.dictionaries(
    st.one_of(st.sampled_from(sorted(DEFAULTS)), st.text(min_size=1, max_size=6)), value, max_size=3
) | st.sampled_from(sorted(DEFAULTS)).flatmap(lambda k: near_default(k).map(lambda v: {k: v}))


@given(kwargs)
@settings(FUZZ, max_examples=2000)
@example(config={"stiffness_range_n_per_m": [10.0, 10.0]})  # a 7th action and an observation field
def test_task_kwargs(config: dict) -> None:
    try:
        env = _core.Pinch(config)
    except ConfigError as e:
        assert any(k in str(e) for k in config), f"the error names the field: {e}"
        return
    run_briefly(env, steps=1)


SIM_KEYS = {
    "timing": [
        "ticks_per_step",
        "physics_substeps",
        "ticks_per_physics_step",
        "implicit_tendon_springs",
        "solver_iterations",
        "solver_pgs_iterations",
        "static_contact_hz",
        "contact_hz",
        "contact_damping_ratio",
        "control_dt_s",
        "bogus",
    ],
    "scene": [
        "link_radius_m",
        "tip_pad_radius_m",
        "finger_friction",
        "thumb_pad_friction",
        "support_half_thickness_m",
        "gravity_m_per_s2",
        "start_posture_rad",
        "bogus",
    ],
    "failure": ["hard_tendon_force_n", "joint_limit_excess_rad", "max_joint_speed_rad_s"],
    "core": ["tension", "bogus"],
}
sim_value = st.one_of(
    st.integers(-3, 50),
    st.floats(-1.0, 2000.0),
    weird_float,
    st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=4),
    scalar,
)
sim_params = st.sampled_from(sorted(SIM_KEYS)).flatmap(
    lambda g: st.sampled_from(SIM_KEYS[g]).flatmap(lambda k: sim_value.map(lambda v: {g: {k: v}}))
)


@given(sim_params)
@settings(FUZZ, max_examples=1000)
def test_sim_params(params: dict) -> None:
    ((group, inner),) = params.items()
    ((key, _),) = inner.items()
    try:
        env = _core.Pinch(None, params)
    except ConfigError as e:
        assert key in str(e) or group in str(e), f"the error names the field: {e}"
        return
    run_briefly(env, steps=2)


OPTION_KEYS = [
    "object_size_m",
    "object_mass_kg",
    "object_friction",
    "object_offset_m",
    "target_force_n",
    "tendon_stiffness_scale",
    "object_colour",
]
options = st.dictionaries(
    st.sampled_from(OPTION_KEYS),
    st.one_of(value, st.floats(0.0, 0.02), st.tuples(st.floats(-0.012, 0.012), st.floats(-0.012, 0.012))),
    max_size=3,
)
ENV = _core.Pinch()


@given(options)
@example({"tendon_stiffness_scale": 6.0})  # accepted, and diverges within 11 ticks (a CI run found it)
@settings(FUZZ, max_examples=2000)
def test_reset_options(opts: dict) -> None:
    try:
        obs, info = ENV.reset(seed=1, options=opts)
    except ConfigError as e:
        assert any(k in str(e) for k in opts), f"the error names the option: {e}"
        ENV.reset(seed=1)  # the env keeps working
        return
    check_obs(obs)
    for k, v in opts.items():
        if k == "target_force_n" and v is not None:  # None leaves the value to the draw
            assert info["target_force_n"] == v
    try:
        check_obs(ENV.step(np.zeros(6))[0])
    except SimulationError:  # wild physics options (e.g. a 6× tendon stiffness) may diverge: typed
        obs, _ = ENV.reset(seed=1)  # the env keeps working
        check_obs(obs)
        check_obs(ENV.step(np.zeros(6))[0])


action = st.lists(st.one_of(st.floats(-2.0, 2.0), weird_float, st.integers(-3, 3)), min_size=5, max_size=7)


@given(st.lists(action, min_size=1, max_size=4), st.integers(0, 2**63 - 1))
@settings(FUZZ, max_examples=2000)
def test_action_sequences(actions: list, seed: int) -> None:
    ENV.reset(seed=seed)
    for a in actions:
        arr = np.array(a, dtype=np.float64)
        if arr.shape != (6,) or not np.isfinite(arr).all():
            with pytest.raises(ValueError):
                ENV.step(arr)
            continue
        obs, reward, terminated, truncated, info = ENV.step(arr)
        check_obs(obs)
        assert math.isfinite(reward) and math.isclose(
            reward, sum(v for k, v in info.items() if k.startswith("reward_")), abs_tol=1e-9
        )


arr = st.lists(st.one_of(st.floats(-2.0, 2.0), weird_float), min_size=2, max_size=5).map(
    lambda v: np.array(v, dtype=np.float64)
)
CONTROL = [
    ("forward_kinematics", lambda a, b: control.forward_kinematics(a)),
    ("jacobian", lambda a, b: control.jacobian(a)),
    ("jacobian_pinv", lambda a, b: control.jacobian_pinv(a)),
    ("distribute", lambda a, b: control.distribute(a)[0]),
    ("tendon_forces_9", lambda a, b: control.tendon_forces_9(a)),
    ("generic_21", lambda a, b: control.generic_21(a, b)),
    ("cartesian_law", lambda a, b: control.cartesian_law("generic", a, b, b)),
]


@given(st.sampled_from(CONTROL), arr, arr)
@settings(FUZZ, max_examples=3000)
def test_control_functions(case, a: np.ndarray, b: np.ndarray) -> None:
    _, f = case
    try:
        out = f(a, b)
    except (ValueError, ConfigError, SimulationError):
        return  # wrong length or non-finite input: a typed error
    assert np.isfinite(np.asarray(out)).all(), "finite output for accepted input"
