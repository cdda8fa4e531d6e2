"""Residual policies: a learned correction on top of the scripted grasp.

Residual reinforcement learning (Johannink et al., ICRA 2019; Silver et al., 2018) learns an
additive correction to a hand-designed controller instead of the whole behaviour. Here the base is
:class:`~tendon_env.scripted.ScriptedPinch`; the agent's action ``r`` in [−1, 1]ⁿ (n the env's action
length: 6, or 7 with a stiffness action) changes the base's
normalised action ``b`` to ``clip(b + scale · r, −1, 1)`` — in every phase, or only while the base
holds the object (``during="hold"``: the approach and the contact detection stay the scripted ones,
exploration noise cannot knock the object off its support). ``smoothing`` β low-passes the residual,
r̄ₜ = β r̄ₜ₋₁ + (1 − β) rₜ (r̄ = 0 at an episode's start): a network reading noisy sensors passes
their noise on to its output, and the scripted base filters its own inputs (measured under sensor
noise alone: a residual trained on ``hard`` lost 14 points of success to the scripted grasp without
the filter, 4 with β = 0.8). ``obs_filter`` α low-passes the observation the agent sees instead (its
inputs rather than its output; the base still reads the raw one). A policy can be deployed behind a
heavier output filter than it was trained with (a config's ``deploy_smoothing``,
:func:`residual_kwargs`). The agent observes the env's (filtered) observation followed by ``b`` and
the base's phase (0 approach, 1 hold; :func:`extra_fields`), so it knows what it corrects. A zero
residual *is* the scripted grasp, bit for bit.

:class:`Residual` holds the rule (used by the benchmark on raw observations);
:class:`ResidualVecEnv` applies it to an SB3 ``VecEnv`` for training. Both accept either
observation mode: of a dict observation (``observation_mode="dict"``) the base and the agent's
augmented observation read the ``"observation"`` part, and the privileged block passes through
unchanged (``{"observation": augmented, "privileged": block}``: for an asymmetric critic).

``history`` k gives the agent memory: it observes its last k augmented observations, newest
first (an episode's first one repeated until k have been seen). Each carries the env's
``previous_action``, so the history holds the last k actions too: what a policy needs to infer the
sensing and action latencies that ``hard`` draws (up to 5 steps together).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper
from stable_baselines3.common.vec_env.base_vec_env import VecEnvObs, VecEnvStepReturn

from .scripted import ScriptedPinch


def extra_fields(action_len: int) -> tuple[tuple[str, int, float, float], ...]:
    """Fields the residual appends to the env's observation, in order: name, size, low, high —
    what the base does (its normalised action of ``action_len`` components, and its phase: 0
    approach, 1 hold). The base's filtered grip force, force correction and learnt sensor-noise σ
    were tried as well: no better on `hard` (0.46–0.54 evaluation success over 2M steps, against
    0.48–0.56 without)."""
    return (("base_action", action_len, -1.0, 1.0), ("base_hold", 1, 0.0, 1.0))


class Residual:
    """The scripted base and how a residual combines with it.

    Args:
        env: the env it acts on (for the action boxes, as :class:`ScriptedPinch`); None: Pinch-v1's.
        scale: how far the residual may move each normalised action component: a
            number or one per action component, each in (0, 2] [1].
        during: ``"all"`` (every step) or ``"hold"`` (only once the base holds the object).
        smoothing: β in [0, 1) of the residual's low-pass filter (0: none) [1].
        obs_filter: α in (0, 1], the weight of the newest observation in the low-pass of the
            env observation the agent sees, ōₜ = α oₜ + (1 − α) ōₜ₋₁ (ō = o at an episode's
            start; 1: none); the base always reads the raw observation [1].
        history: how many of its last augmented observations the agent sees, newest first (≥ 1).
        stiffness_n_per_m: the base's Cartesian stiffness on an env with a stiffness action
            (:class:`ScriptedPinch`'s argument; None: the nominal one) [N/m].
    """

    def __init__(
        self,
        env: Any = None,
        scale: float | list[float] = 0.2,
        during: str = "all",
        smoothing: float = 0.0,
        obs_filter: float = 1.0,
        history: int = 1,
        stiffness_n_per_m: float | None = None,
    ) -> None:
        if during not in ("all", "hold"):
            raise ValueError(f"residual during must be 'all' or 'hold', got {during!r}")
        if not (isinstance(smoothing, (int, float)) and 0.0 <= smoothing < 1.0):
            raise ValueError(f"residual smoothing must be a number in [0, 1), got {smoothing!r}")
        if not (isinstance(obs_filter, (int, float)) and 0.0 < obs_filter <= 1.0):
            raise ValueError(f"residual obs_filter must be a number in (0, 1], got {obs_filter!r}")
        if isinstance(history, bool) or not isinstance(history, int) or history < 1:
            raise ValueError(f"residual history must be an integer ≥ 1, got {history!r}")
        self.during, self.smoothing, self.obs_filter = during, float(smoothing), float(obs_filter)
        self.history = history
        try:
            s = np.asarray(scale, dtype=np.float64)
        except (TypeError, ValueError):
            s = np.full(1, np.nan)
        self.base = ScriptedPinch(env, stiffness_n_per_m=stiffness_n_per_m)
        self.action_len = n = int(self.base.spec.action_len)
        if s.shape not in ((), (n,)) or not np.all(np.isfinite(s)) or np.any(s <= 0) or np.any(s > 2):
            raise ValueError(f"residual scale must be a number or {n} numbers in (0, 2], got {scale!r}")
        self.scale = np.broadcast_to(s, (n,)).astype(np.float32)

    def observe(
        self, obs: np.ndarray, state: dict[str, np.ndarray] | None, starts: np.ndarray
    ) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """Runs the base on observations (N, obs_len) (``starts``: envs whose episode began) and
        returns the agent's observations (N, history · (obs_len + action length + 1)) and the new state (of dict
        observations: the agent's under ``"observation"``, the privileged block as it came)."""
        if isinstance(obs, dict):
            aug, state = self.observe(obs["observation"], state, starts)
            return {"observation": aug, "privileged": np.asarray(obs["privileged"], np.float32)}, state
        base_action, state = self.base.predict(obs, state, starts)
        state["base_action"] = base_action
        if "residual" not in state:
            state["residual"] = np.zeros_like(base_action)
        start = np.asarray(starts, bool)
        state["residual"][start] = 0.0
        o = np.asarray(obs, np.float32)
        if self.obs_filter < 1.0:
            a = np.float32(self.obs_filter)
            state["obs"] = np.where(start[:, None], o, a * o + (np.float32(1.0) - a) * state.get("obs", o))
        else:
            state["obs"] = o
        aug = self.augment(state)
        if self.history == 1:
            return aug, state
        if "history" not in state:
            state["history"] = np.repeat(aug[:, None], self.history, axis=1)
        frames = np.concatenate([aug[:, None], state["history"][:, :-1]], axis=1)
        frames[start] = aug[start, None]
        state["history"] = frames
        return frames.reshape(len(aug), -1), state

    @staticmethod
    def augment(state: dict[str, np.ndarray]) -> np.ndarray:
        """The agent's observation: the (filtered) env observation followed by the base's action and phase."""
        extra = [state["obs"], state["base_action"], state["phase"][:, None]]
        return np.concatenate([np.asarray(e, np.float32).reshape(len(state["obs"]), -1) for e in extra], axis=1)

    def act(self, residual: np.ndarray, state: dict[str, np.ndarray]) -> np.ndarray:
        """The env's action: the base's last action plus the scaled, filtered residual, clipped
        (updates the filter in ``state``)."""
        r = np.clip(np.asarray(residual, np.float32), -1.0, 1.0)
        if self.during == "hold":
            r = r * (state["phase"] == 1)[:, None]
        if self.smoothing > 0.0:
            b = np.float32(self.smoothing)
            r = b * state["residual"] + (np.float32(1.0) - b) * r
        state["residual"] = r.astype(np.float32)
        return np.clip(state["base_action"] + self.scale * r, -1.0, 1.0).astype(np.float32)

    def observation_space(self, space: spaces.Space) -> spaces.Space:
        """The agent's observation space, given the env's (a Box, or a Dict of two in dict mode)."""
        if isinstance(space, spaces.Dict):
            inner = self.observation_space(space["observation"])
            return spaces.Dict({"observation": inner, "privileged": space["privileged"]})
        assert isinstance(space, spaces.Box)
        low, high = self._extra_bounds()
        low, high = np.concatenate([space.low, low]), np.concatenate([space.high, high])
        return spaces.Box(np.tile(low, self.history), np.tile(high, self.history), dtype=np.float32)

    def layout(self, layout: dict[str, slice]) -> dict[str, slice]:
        """The agent's observation layout, given the env's: the newest frame's fields by name, the
        older frames together under ``"history"``."""
        out, at = dict(layout), max(s.stop for s in layout.values())
        for name, k, _, _ in extra_fields(self.action_len):
            out[name] = slice(at, at + k)
            at += k
        if self.history > 1:
            out["history"] = slice(at, at * self.history)
        return out

    def _extra_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        fields = extra_fields(self.action_len)
        low = np.concatenate([np.full(k, lo) for _, k, lo, _ in fields]).astype(np.float32)
        high = np.concatenate([np.full(k, hi) for _, k, _, hi in fields]).astype(np.float32)
        return low, high


#: The keys of a training config's ``residual`` mapping (training/train.py).
CONFIG_KEYS = ("scale", "during", "smoothing", "obs_filter", "history", "stiffness_n_per_m", "deploy_smoothing")


def residual_kwargs(config: dict[str, Any], deploy: bool) -> dict[str, Any]:
    """:class:`Residual`'s arguments from a training config's ``residual`` mapping: for training
    (``deploy=False``) or for evaluation and deployment (``deploy=True``), where
    ``deploy_smoothing``, if given, replaces ``smoothing``. A policy trained with a light filter
    can be deployed behind a heavier one: its corrections are slow, the sensor noise it passes on
    is not (measured: training/policies/ppo_residual_pinch/README.md)."""
    unknown = set(config) - set(CONFIG_KEYS)
    if unknown:
        raise ValueError(f"residual: unknown keys {sorted(unknown)}; accepted: {list(CONFIG_KEYS)}")
    kwargs = {k: v for k, v in config.items() if k != "deploy_smoothing"}
    if deploy and config.get("deploy_smoothing") is not None:
        kwargs["smoothing"] = config["deploy_smoothing"]
    return kwargs


class ResidualVecEnv(VecEnvWrapper):
    """An SB3 ``VecEnv`` whose actions are residuals on the scripted grasp (module docstring).

    ``infos[i]["terminal_observation"]`` is augmented too: with what the base would have done
    there, so value bootstrapping at a time limit sees the same features as every other step.
    """

    def __init__(self, venv: VecEnv, **residual: Any) -> None:
        """``residual``: :class:`Residual`'s keyword arguments (scale, during, smoothing, obs_filter, history,
        stiffness_n_per_m)."""
        self.residual = Residual(venv, **residual)
        super().__init__(
            venv,
            observation_space=self.residual.observation_space(venv.observation_space),
            action_space=venv.action_space,
        )
        self._state: dict[str, np.ndarray] | None = None

    @property
    def observation_layout(self) -> dict[str, slice]:
        """Name → slice of each field of the agent's observation."""
        return self.residual.layout(self.venv.observation_layout)

    @property
    def base_action(self) -> np.ndarray:
        """The scripted grasp's action (N, action length) on the current observations (after a reset or step)."""
        if self._state is None:
            raise RuntimeError("reset() the residual env first")
        return self._state["base_action"]

    def reset(self) -> VecEnvObs:
        obs = self.venv.reset()
        aug, self._state = self.residual.observe(obs, None, np.ones(self.num_envs, bool))
        return aug

    def step_async(self, actions: np.ndarray) -> None:
        if self._state is None:
            raise RuntimeError("reset() the residual env before stepping it")
        self.venv.step_async(self.residual.act(actions, self._state))

    def step_wait(self) -> VecEnvStepReturn:
        obs, rewards, dones, infos = self.venv.step_wait()
        assert self._state is not None
        done = np.flatnonzero(dones)
        if len(done):
            # The base's view of each final observation, from a copy of the finished envs' state.
            finals = [infos[i]["terminal_observation"] for i in done]
            last = (
                {k: np.stack([f[k] for f in finals]) for k in finals[0]}
                if isinstance(finals[0], dict)
                else np.stack(finals)
            )
            aug_last, _ = self.residual.observe(
                last, {k: v[done].copy() for k, v in self._state.items()}, np.zeros(len(done), bool)
            )
            for row, i in enumerate(done):
                infos[i]["terminal_observation"] = (
                    {k: v[row] for k, v in aug_last.items()} if isinstance(aug_last, dict) else aug_last[row]
                )
        aug, self._state = self.residual.observe(obs, self._state, dones)
        return aug, rewards, dones, infos
