"""Observation modes of the pinch envs: ``"flat"`` (the default: the observation alone, a Box) or
``"dict"`` (``Dict({"observation", "privileged"})``: the same observation and the task's
privileged block, for asymmetric critics, teachers and oracles).

The privileged block (``tendon_task::privileged``; layout: ``PinchSpec.privileged_fields()``)
starts with the true observation — the observation's fields, noise- and latency-free — then
the object's true state relative to the pads and the fingertip, the true contact, the episode's
drawn parameters, the disturbance over the coming step and the target force of the next second.
A deployable policy must not read it. Rust writes each row as the observation followed by the
block; :class:`ObservationView` splits it.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from ._validation import check_choice

OBSERVATION_MODES = ("flat", "dict")


def spaces_of(fields: list[dict[str, Any]]) -> tuple[dict[str, slice], spaces.Box]:
    """The layout (name → slice) and the float32 Box of the Rust layout's fields."""
    layout = {f["name"]: slice(f["start"], f["stop"]) for f in fields}
    lo = np.concatenate([np.full(f["stop"] - f["start"], f["low"]) for f in fields]).astype(np.float32)
    hi = np.concatenate([np.full(f["stop"] - f["start"], f["high"]) for f in fields]).astype(np.float32)
    return layout, spaces.Box(lo, hi, dtype=np.float32)


def wants_privileged(mode: str) -> bool:
    """Whether observation mode ``mode`` needs the privileged block (``ConfigError`` for a mode
    that is not one of ``OBSERVATION_MODES``)."""
    check_choice("observation_mode", mode, OBSERVATION_MODES)
    return mode == "dict"


class ObservationView:
    """The observation space of one env in ``mode`` and the map from Rust's rows onto it.

    Attributes:
        mode: ``"flat"`` or ``"dict"``.
        observation_layout: name → slice of each observation field.
        privileged_layout: name → slice of each field of the privileged block.
        space: one env's observation space (a Box, or a Dict of two Boxes).
        width: length of a Rust row (observation, plus the block in dict mode).
    """

    def __init__(self, spec: Any, mode: str) -> None:
        self.mode = mode
        dict_mode = wants_privileged(mode)
        self.observation_layout, obs_box = spaces_of(spec.observation_fields())
        self.privileged_layout, priv_box = spaces_of(spec.privileged_fields())
        self._obs_len = obs_box.shape[0]
        if dict_mode:
            self.space: spaces.Space = spaces.Dict({"observation": obs_box, "privileged": priv_box})
            self.width = self._obs_len + priv_box.shape[0]
        else:
            self.space = obs_box
            self.width = self._obs_len

    @property
    def privileged(self) -> bool:
        """Whether Rust writes the privileged block after each observation."""
        return self.mode == "dict"

    def split(self, rows: np.ndarray) -> Any:
        """One row or a batch (…, width) as this mode's observation (copies, never views)."""
        if self.mode == "flat":
            return rows.copy()
        n = self._obs_len
        return {"observation": rows[..., :n].copy(), "privileged": rows[..., n:].copy()}


def observation_part(obs: Any) -> np.ndarray:
    """The deployable observation of either mode (a Box observation as it is)."""
    return obs["observation"] if isinstance(obs, dict) else obs


def true_observation(obs: dict[str, np.ndarray]) -> np.ndarray:
    """The true observation in a dict observation: the privileged block's first part, in the
    observation's layout (equal to ``obs["observation"]`` bit for bit where sensing is ideal)."""
    n = np.shape(obs["observation"])[-1]
    return np.asarray(obs["privileged"])[..., :n]
