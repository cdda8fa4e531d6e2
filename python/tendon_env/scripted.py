"""A scripted pinch on the agent's own interface (normalised x_d / f_d), using only the
observation: approach the object from above, close until the fingertip touches it, then switch to
force control — x_d held at the contact point, f_d along the pad normal at the target grip force
with an integral correction on the measured grip force — and hold. This is the paper's intended use
of endpoint control ("x_d is set to x as soon as a stiff contact with friction is realized", Sect.
IV).

``ScriptedPinch(env).predict(obs, state, episode_start)`` follows stable-baselines3's policy API,
so it runs on single envs, vector envs and SB3 VecEnvs alike, in either observation mode (of a
dict observation it reads the ``"observation"`` part only: the deployable one). It reads the
observation by name (the env's ``observation_layout``) and turns SI targets into actions with the
task's own map.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import _core
from .observation import observation_part


def task_spec(env: Any, sim_params: dict[str, Any] | None = None) -> Any:
    """The task spec of a single env, vector env or SB3 VecEnv (``task_spec``, also through
    wrappers), a spec itself, or the default Pinch-v1 spec (with ``sim_params``) for None."""
    if isinstance(env, _core.PinchSpec):
        return env
    seen = set()
    while env is not None and id(env) not in seen:
        seen.add(id(env))
        for obj in (env, getattr(env, "unwrapped", None)):
            spec = getattr(obj, "task_spec", None)
            if spec is not None and hasattr(spec, "action_of"):
                return spec
        env = getattr(env, "venv", None) or getattr(env, "env", None)
    from ._convert import plain

    return _core.PinchSpec(None, plain(sim_params))


def spec_of_env_kwargs(env_kwargs: dict[str, Any] | None) -> Any:
    """The task spec of an env made with these keyword arguments (a training config's
    ``env_kwargs``), without building it: their config fields and ``sim_params`` (a ``tier``
    only draws conditions; the action map, a stiffness action included, is in the fields)."""
    from ._convert import plain

    kw = dict(env_kwargs or {})
    fields = set(_core.PinchSpec().config())
    config = {k: v for k, v in kw.items() if k in fields}
    return _core.PinchSpec(plain(config) or None, plain(kw.get("sim_params")))


class ScriptedPinch:
    """The scripted grasp.

    Approach: x_d above the object's (filtered) centre, descending fast until the fingertip is
    ``slow_zone_m`` above where it will touch the object (its top: the object's centre is as high
    above the thumb pad as the object is thick, whatever its shape), then at ``approach_speed_m_s``
    with at most ``lead_m`` ahead of the fingertip, until the fingertip has pressed for ``debounce``
    steps in the slow zone (a filtered normal force above ``contact_force_n`` and above 3σ of the
    sensor noise, learnt while the fingertip is far from everything and in the first steps: noise
    alone does not trip it). Hold: x_d frozen at the contact point, f_d along −z at the target grip
    force the observation shows now (it follows a force profile) plus an integral correction on the
    measured grip force (``force_gain``: the plant's tendons and routing may differ from the
    controller's model, so the commanded force is not the exerted one), limited to
    ±``max_correction`` of the target; while the object moves faster than ``slip_speed_m_s`` the
    grip presses ``slip_boost`` harder (within the task's ±20 % band).

    Args:
        env: the env it acts on (single, vector or SB3 VecEnv) or its ``PinchSpec``, for its
            configuration (action boxes, stiffness action); None: the default Pinch-v1 one.
        sim_params: the env's tendon-sim parameters, if not the defaults (scene geometry).
        approach_speed_m_s: how fast x_d descends in the last ``slow_zone_m`` above the
            expected contact [m/s].
        contact_force_n: filtered fingertip normal force that counts as contact [N].
        lead_m: how far x_d leads the fingertip in the slow zone [m].
        fast_speed_m_s: how fast x_d descends above the slow zone [m/s].
        fast_lead_m: how far x_d leads the fingertip above the slow zone [m].
        slow_zone_m: height above the expected contact (the object's top, estimated from its
            centre's height above the thumb pad, plus the fingertip pad's radius) in which the
            approach slows down [m].
        debounce: consecutive steps above the contact force before holding [1].
        filter_alpha: weight of the newest sample in the force and position filters [1].
        force_gain: integral gain of the grip-force correction [1/step].
        max_correction: bound of the correction, relative to the target [1].
        slip_speed_m_s: object speed that counts as slipping [m/s].
        slip_boost: relative extra grip while slipping [1].
        stiffness_n_per_m: the Cartesian stiffness kcp of eq. (27) the grasp sets on an env
            with a stiffness action (``stiffness_range_n_per_m``), fixed over the episode; None:
            the nominal one, the paper's 1333 N/m unless ``sim_params`` change it [N/m]. Ignored
            by an env without a stiffness action (its kcp is the sim parameters').
    """

    def __init__(
        self,
        env: Any = None,
        *,
        sim_params: dict[str, Any] | None = None,
        approach_speed_m_s: float = 0.015,
        contact_force_n: float = 0.3,
        lead_m: float = 0.002,
        fast_speed_m_s: float = 0.04,
        fast_lead_m: float = 0.006,
        slow_zone_m: float = 0.005,
        debounce: int = 2,
        filter_alpha: float = 0.5,
        force_gain: float = 0.1,
        max_correction: float = 0.5,
        slip_speed_m_s: float = 0.02,
        slip_boost: float = 0.1,
        stiffness_n_per_m: float | None = None,
    ) -> None:
        self._spec = task_spec(env, sim_params)
        if stiffness_n_per_m is not None and not (
            isinstance(stiffness_n_per_m, (int, float)) and np.isfinite(stiffness_n_per_m) and stiffness_n_per_m > 0
        ):
            raise ValueError(f"stiffness_n_per_m must be a finite number > 0 [N/m], got {stiffness_n_per_m!r}")
        self.stiffness_n_per_m = None if stiffness_n_per_m is None else float(stiffness_n_per_m)
        self.layout = {f["name"]: slice(f["start"], f["stop"]) for f in self._spec.observation_fields()}
        self.pad_top = np.asarray(self._spec.thumb_pad_top_m, dtype=np.float64)
        self.tip_radius = self._spec.tip_pad_radius_m
        self.step_m = approach_speed_m_s * self._spec.dt_s
        self.fast_step_m = fast_speed_m_s * self._spec.dt_s
        self.contact_force_n = contact_force_n
        self.lead_m = lead_m
        self.fast_lead_m = fast_lead_m
        self.slow_zone_m = slow_zone_m
        self.debounce = debounce
        self.alpha = filter_alpha
        self.force_gain = force_gain
        self.max_correction = max_correction
        self.slip_speed = slip_speed_m_s
        self.slip_boost = slip_boost

    @property
    def spec(self) -> Any:
        """The task spec it acts on (action map, observation layout)."""
        return self._spec

    def initial_state(self, n: int) -> dict[str, np.ndarray]:
        """Per-env state: phase (0 approach, 1 hold), the held x_d, the filtered grip force and
        object position, the steps in contact, the force correction and the force sensor's
        noise power [N²]."""
        return {
            "phase": np.zeros(n, dtype=np.int64),
            "x_d": np.full((n, 3), np.nan),
            "f_n": np.full(n, np.nan),
            "obj": np.full((n, 3), np.nan),
            "touch": np.zeros(n, dtype=np.int64),
            "correction": np.zeros(n),
            "noise": np.zeros(n),
            "steps": np.zeros(n, dtype=np.int64),
        }

    def to_action(self, x_d: np.ndarray, f_d: np.ndarray) -> np.ndarray:
        """SI targets (N, 3) → normalised actions (N, action length) by the task's inverse action map."""
        return self._spec.action_of(np.atleast_2d(x_d), np.atleast_2d(f_d), self.stiffness_n_per_m).astype(np.float32)

    def predict(
        self,
        obs: Any,
        state: dict[str, np.ndarray] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """Actions for a batch (N, obs_len) or a single observation (obs_len,), or their dicts."""
        obs = observation_part(obs)
        single = np.ndim(obs) == 1
        o = np.atleast_2d(np.asarray(obs, dtype=np.float64))
        n, L = len(o), self.layout
        if state is None:
            state = self.initial_state(n)
        if episode_start is not None:
            start = np.atleast_1d(episode_start).astype(bool)
            fresh_state = self.initial_state(int(start.sum()))
            for k, v in fresh_state.items():
                state[k][start] = v
        tip, f_n_now = o[:, L["tip_position"]], -o[:, L["tip_force"]][:, 2]
        obj_now = o[:, L["object_rel_pad"]] + self.pad_top
        target = o[:, L["target_force"].start]
        a = self.alpha
        first = np.isnan(state["f_n"])
        state["f_n"] = np.where(first, f_n_now, a * f_n_now + (1 - a) * state["f_n"])
        state["obj"] = np.where(first[:, None], obj_now, a * obj_now + (1 - a) * state["obj"])
        f_n, obj, x_d = state["f_n"], state["obj"], state["x_d"]
        approaching = state["phase"] == 0
        # Where the fingertip will touch: the object's top (its centre is as high above the pad
        # as the object is thick along the pinch axis, whatever its shape) plus the pad radius.
        contact_z = obj[:, 2] + (obj[:, 2] - self.pad_top[2]) + self.tip_radius
        far = tip[:, 2] > contact_z + self.slow_zone_m
        # The force sensor's noise, learnt while the fingertip is far from everything and in the
        # first steps (it reads 0 N there): a contact must stand out of it (3σ of the filtered reading).
        state["steps"] += 1
        learn = approaching & (far | (state["steps"] <= 5))
        state["noise"] = np.where(learn, 0.9 * state["noise"] + 0.1 * f_n_now**2, state["noise"])
        threshold = np.maximum(self.contact_force_n, 3.0 * np.sqrt(state["noise"] * a / (2 - a)))
        pressing = approaching & ~far & (f_n > threshold)
        state["touch"] = np.where(pressing, state["touch"] + 1, 0)
        touched = approaching & (state["touch"] >= self.debounce)
        state["phase"][touched] = 1
        x_d[touched] = tip[touched]  # freeze x_d at the contact
        still = state["phase"] == 0
        fresh = still & np.isnan(x_d[:, 2])
        x_d[fresh] = tip[fresh]
        # Approach: above the object's centre, descending at a bounded lead ahead of the tip;
        # fast until the slow zone above the expected contact height.
        step = np.where(far, self.fast_step_m, self.step_m)
        lead = np.where(far, self.fast_lead_m, self.lead_m)
        x_d[still, 0] = obj[still, 0]
        x_d[still, 1] = obj[still, 1]
        x_d[still, 2] = np.maximum(x_d[still, 2] - step[still], tip[still, 2] - lead[still])
        hold = state["phase"] == 1
        # Integral correction on the measured grip force, bounded relative to the target.
        err = np.where(hold, target - f_n, 0.0)
        bound = self.max_correction * target
        state["correction"] = np.clip(state["correction"] + self.force_gain * err, -bound, bound)
        slipping = np.linalg.norm(o[:, L["object_velocity"]], axis=1) > self.slip_speed
        grip = target * (1 + self.slip_boost * slipping) + state["correction"]
        f_d = np.zeros((n, 3))
        f_d[hold, 2] = -np.maximum(grip[hold], 0.0)
        action = self.to_action(x_d, f_d)
        return (action[0] if single else action), state

    def __call__(self, obs: np.ndarray, state: Any = None) -> tuple[np.ndarray, Any]:
        return self.predict(obs, state)
