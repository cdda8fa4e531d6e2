"""A privileged pinch controller: the scripted grasp on what only a simulation knows. It bounds
what the task allows from above (the benchmark's ``oracle`` column); it is not deployable.

:class:`PrivilegedPinch` reads ``observation_mode="dict"`` observations and uses only their
privileged block (``tendon_env.observation``): the true observation (no noise, no latency, the
true contact force), the episode's drawn action latency, shape, mass, friction and pad tilt, the
pull acting now and the target force ahead. Against :class:`~tendon_env.scripted.ScriptedPinch`
(whose approach speeds, leads and contact force it keeps) it

- detects contact on the true force (no noise threshold to learn) and rejects a side hit (a
  contact with the fingertip off the object's top: lift and approach again), and goes back to the
  approach if the contact is lost before the support withdraws;
- centres the fingertip, not x_d, over the object (an integral on the fingertip's offset: the
  impedance has a tracking offset);
- commands the target the force profile will have when the action acts (``target_force_ahead``
  at the drawn action latency), scaled by a gain adapted on the true grip force, and grips
  harder while a known pull acts, by what friction needs to hold it (within the ±20 % band in
  the last second, where success is counted);
- lets x_d follow the fingertip slowly while holding (no spring force offset builds up), and,
  for spheres while the support still holds them, rolls the fingertip over the sphere's centre
  along the (drawn) pad normal: a sphere pinched off that axis swings out after the withdrawal.

Each rule was measured on the validation seeds of ``hard`` (300000… and 500000…, 200 episodes
each): what did not pay was left out (``docs/oracle.md`` lists what was tried).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .scripted import ScriptedPinch

#: Gravity in the palm frame [m/s²] (the pinch axis z is horizontal).
GRAVITY = np.array([0.0, -9.81, 0.0])


class PrivilegedPinch:
    """The privileged grasp (module docstring); SB3's ``predict`` API on dict observations.

    Args:
        env: the env it acts on (for its configuration and layouts), in ``observation_mode="dict"``;
            None: the default Pinch-v1 configuration.
        clear_m: height above the expected contact x_d returns to after a side hit [m].
        center_ki: gain of the fingertip-centring integral [1/step]; ``center_max_m`` bounds it [m].
        contact_tan: a contact counts as the top when the fingertip is within ``contact_tan`` ×
            (object height + pad radius) of the object's centre, across the pinch axis [1].
        gain: adaptation rate of the grip gain on the true grip-force error [1/step].
        anchor: rate at which x_d,z follows the fingertip while holding [1/step].
        xy_track: rate at which x_d,x and x_d,y follow the fingertip while holding [1/step].
        lost_frac, lost_steps: the contact counts as lost below ``lost_frac`` × target for
            ``lost_steps`` steps (support still in place) [1].
        pull_safety: safety factor on the friction a known pull needs [1].
        band_from_s: from this time on the grip stays within [0.8, 1.15] × target [s].
        roll_gain, roll_until_s: sphere re-centring gain [1] and how long it acts [s].
        stiffness_n_per_m: the Cartesian stiffness kcp of eq. (27) held on an env with a
            stiffness action (:class:`~tendon_env.scripted.ScriptedPinch`'s argument; None: the
            nominal one) [N/m].
    """

    def __init__(
        self,
        env: Any = None,
        *,
        clear_m: float = 0.003,
        center_ki: float = 0.1,
        center_max_m: float = 0.006,
        center_max_speed_m_s: float = 0.02,
        contact_tan: float = 0.3,
        gain: float = 0.1,
        anchor: float = 0.05,
        xy_track: float = 0.05,
        lost_frac: float = 0.15,
        lost_steps: int = 4,
        pull_safety: float = 1.5,
        band_from_s: float = 3.9,
        roll_gain: float = 2.0,
        roll_until_s: float = 0.9,
        stiffness_n_per_m: float | None = None,
    ) -> None:
        self.base = ScriptedPinch(env, stiffness_n_per_m=stiffness_n_per_m)
        spec = self.base._spec
        self.dt_s = spec.dt_s
        self.max_grip_n = -float(spec.config()["force_low_n"][2]) - 0.1  # inside f_d,z's box
        self.priv = {f["name"]: slice(f["start"], f["stop"]) for f in spec.privileged_fields()}
        self.clear_m, self.center_ki, self.center_max_m = clear_m, center_ki, center_max_m
        self.center_max_speed = center_max_speed_m_s
        self.contact_tan, self.gain, self.anchor, self.xy_track = contact_tan, gain, anchor, xy_track
        self.lost_frac, self.lost_steps = lost_frac, lost_steps
        self.pull_safety, self.band_from_s = pull_safety, band_from_s
        self.roll_gain, self.roll_until_s = roll_gain, roll_until_s

    def initial_state(self, n: int) -> dict[str, np.ndarray]:
        """Per-env state: phase (0 approach, 1 hold), x_d, steps in contact, grip gain, centring
        integral, steps with the contact lost, steps since the episode began."""
        return {
            "phase": np.zeros(n, np.int64),
            "x_d": np.full((n, 3), np.nan),
            "touch": np.zeros(n, np.int64),
            "gain": np.ones(n),
            "center": np.zeros((n, 2)),
            "lost": np.zeros(n, np.int64),
            "k": np.zeros(n, np.int64),
        }

    def predict(
        self,
        obs: dict[str, np.ndarray],
        state: dict[str, np.ndarray] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """Actions for a batch of dict observations (or one)."""
        if not isinstance(obs, dict) or "privileged" not in obs:
            raise TypeError("PrivilegedPinch needs observation_mode='dict' observations (with 'privileged')")
        p = np.atleast_2d(np.asarray(obs["privileged"], np.float64))
        single, n = np.ndim(obs["privileged"]) == 1, len(p)
        if state is None:
            state = self.initial_state(n)
        if episode_start is not None:
            start = np.atleast_1d(episode_start).astype(bool)
            for k, v in self.initial_state(int(start.sum())).items():
                state[k][start] = v
        x_d, f_d = self._targets(p, state)
        action = self.base.to_action(x_d, f_d)
        return (action[0] if single else action), state

    def _targets(self, p: np.ndarray, s: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        L, b = self.base.layout, self.base
        tip, f = p[:, L["tip_position"]], -p[:, L["tip_force"]][:, 2]
        obj = p[:, L["object_rel_pad"]] + b.pad_top
        s["k"] += 1
        first = np.isnan(s["x_d"][:, 2])
        s["x_d"][first] = tip[first]
        height = obj[:, 2] - b.pad_top[2]  # the object's centre above the pad: half its thickness
        contact_z = obj[:, 2] + height + b.tip_radius
        far = tip[:, 2] > contact_z + b.slow_zone_m
        self._approach(p, s, tip, f, obj, height, contact_z, far)
        f_d = np.zeros((len(p), 3))
        hold = s["phase"] == 1
        if hold.any():
            f_d[hold, 2] = -self._hold(p[hold], s, hold, tip[hold], f[hold], obj[hold], contact_z[hold])
        return s["x_d"], f_d

    def _approach(self, p, s, tip, f, obj, height, contact_z, far) -> None:  # noqa: ANN001
        b, x_d = self.base, s["x_d"]
        approaching = s["phase"] == 0
        pressing = approaching & ~far & (f > b.contact_force_n)
        s["touch"] = np.where(pressing, s["touch"] + 1, 0)
        off = obj[:, :2] - tip[:, :2]
        side = np.hypot(off[:, 0], off[:, 1]) > self.contact_tan * (height + b.tip_radius)
        touched = approaching & (s["touch"] >= b.debounce)
        hit = touched & side  # a side hit, not the top: back above the expected contact
        s["touch"][hit] = 0
        x_d[hit, 2] = np.maximum(x_d[hit, 2], contact_z[hit] + self.clear_m)
        grasp = touched & ~side
        s["phase"][grasp], s["lost"][grasp] = 1, 0
        x_d[grasp] = tip[grasp]
        still = s["phase"] == 0
        slow = np.hypot(*p[:, self.base.layout["tip_velocity"]][:, :2].T) < self.center_max_speed
        centre = still & slow
        s["center"][centre] = np.clip(
            s["center"][centre] + self.center_ki * off[centre], -self.center_max_m, self.center_max_m
        )
        x_d[still, :2] = obj[still, :2] + s["center"][still]
        step, lead = np.where(far, b.fast_step_m, b.step_m), np.where(far, b.fast_lead_m, b.lead_m)
        x_d[still, 2] = np.maximum(x_d[still, 2] - step[still], tip[still, 2] - lead[still])

    def _hold(self, p, s, rows, tip, f, obj, contact_z) -> np.ndarray:  # noqa: ANN001
        """The grip command [N] of the holding envs ``rows`` (updates their x_d, gain, phase)."""
        L, P = self.base.layout, self.priv
        target = p[:, L["target_force"].start]
        support = p[:, L["support"].start] > 0.5
        lost = np.where(support & (f < self.lost_frac * target), s["lost"][rows] + 1, 0)
        s["lost"][rows] = lost
        relapse = lost >= self.lost_steps
        idx = np.flatnonzero(rows)
        x_d = s["x_d"][idx]
        g = np.clip(s["gain"][idx] + self.gain * (target - f) / np.maximum(target, 0.5), 0.3, 3.0)
        latency = p[:, P["sensing"].start + 2].astype(np.int64)
        ahead = p[:, P["target_force_ahead"]]
        planned = ahead[np.arange(len(p)), np.minimum(latency, ahead.shape[1] - 1)]
        desired = self._pull_grip(p, planned, (s["k"][idx] - 1 + latency + 1) * self.dt_s)
        cmd = np.clip(np.minimum(desired, self.max_grip_n) * g, 0.0, self.max_grip_n)
        x_d[:, 2] += self.anchor * (tip[:, 2] - x_d[:, 2])
        x_d[:, :2] += self.xy_track * (tip[:, :2] - x_d[:, :2])
        self._roll(p, s["k"][idx], support, tip, obj, x_d)
        # Lost before the withdrawal: back to the approach, from above the expected contact.
        x_d[relapse, 2] = np.maximum(s["x_d"][idx[relapse], 2], contact_z[relapse] + self.clear_m)
        x_d[relapse, :2] = s["x_d"][idx[relapse], :2]
        g[relapse], cmd[relapse] = 1.0, 0.0
        s["phase"][idx[relapse]], s["touch"][idx[relapse]] = 0, 0
        s["x_d"][idx], s["gain"][idx] = x_d, g
        return cmd

    def _pull_grip(self, p: np.ndarray, planned: np.ndarray, t_act_s: np.ndarray) -> np.ndarray:
        """The grip [N] that holds against the known pull (friction on both pads), at least the
        planned target, within the band from ``band_from_s`` on."""
        P = self.priv
        pull = p[:, P["pull"]]
        mass, mu_object = p[:, P["object_params"].start + 1], p[:, P["object_params"].start + 2]
        mu_pad = p[:, P["thumb_pad"].start + 5]
        mu_tip, mu_thumb = (mu_object + 1.0) / 2, (mu_object + mu_pad) / 2  # averaged pairs, tip pad μ = 1
        tangential = pull + mass[:, None] * GRAVITY
        need = (
            self.pull_safety * np.hypot(tangential[:, 0], tangential[:, 1]) + mu_thumb * np.maximum(pull[:, 2], 0.0)
        ) / (mu_tip + mu_thumb)
        pulled = np.any(pull != 0.0, axis=1)
        desired = np.where(pulled, np.maximum(planned, need), planned)
        in_band = pulled & (t_act_s >= self.band_from_s)
        return np.where(in_band, np.clip(desired, 0.8 * planned, 1.15 * planned), desired)

    def _roll(self, p, k, support, tip, obj, x_d) -> None:  # noqa: ANN001
        """Spheres on the support: aim the fingertip at the point above the centre along the pad normal."""
        P, b = self.priv, self.base
        sphere = p[:, P["object_shape"].start] > 0.5
        rolling = sphere & support & (k * self.dt_s < self.roll_until_s)
        if not rolling.any():
            return
        tilt_x, tilt_y = p[:, P["thumb_pad"].start + 3], p[:, P["thumb_pad"].start + 4]
        normal = np.stack([np.cos(tilt_x) * np.sin(tilt_y), -np.sin(tilt_x), np.cos(tilt_x) * np.cos(tilt_y)], axis=1)
        reach = (obj[:, 2] - b.pad_top[2] + b.tip_radius)[:, None]
        error = obj[:, :2] + reach * normal[:, :2] / normal[:, 2:3] - tip[:, :2]
        move = rolling & (np.hypot(error[:, 0], error[:, 1]) > 3e-4)
        x_d[move, :2] = tip[move, :2] + self.roll_gain * error[move]
