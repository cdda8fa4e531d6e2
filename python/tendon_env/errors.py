"""Exceptions of tendon_env. Raised by the Rust core through one mapping (rust/tendon-py/src/errors.rs)
and by the Python environments for bad actions, options and keyword arguments."""

from __future__ import annotations

from typing import Any

from gymnasium.error import DependencyNotInstalled


class TendonEnvError(Exception):
    """Base class of every tendon_env error. Details are attributes (``field``, ``value``, ...)."""

    def __init__(self, message: str, **details: Any) -> None:
        super().__init__(message)
        self.details = details
        for key, val in details.items():
            setattr(self, key, val)


class ConfigError(TendonEnvError, ValueError):
    """An invalid configuration: unknown or out-of-range keyword argument, option or parameter.

    Attributes:
        field: the name (or dotted path) of the offending setting.
        value: the rejected value, as text.
    """


class SimulationError(TendonEnvError, RuntimeError):
    """The simulation diverged (non-finite state, a joint far past its limit, a tendon force beyond
    the hard limit, a body quarantined by rapier). The environment must be reset.

    Attributes:
        tick: control tick since reset at which it was detected.
        quantity: which state (e.g. ``"tendon_forces"``).
        index: which entry.
        value: its value.
    """


class ViewerUnavailable(TendonEnvError, DependencyNotInstalled):
    """``render_mode="human"`` or a recording cannot run here: the ``viewer`` extra is not
    installed, or there is no display to open a window on. The message names what is missing.

    Attributes:
        missing: ``"pygame"``, ``"rerun-sdk"`` or ``"display"``.
    """


__all__ = ["TendonEnvError", "ConfigError", "SimulationError", "ViewerUnavailable"]
