"""Checks of user input shared by the environments: keyword arguments, actions, options."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from .errors import ConfigError


def reject_unknown(kind: str, given: Mapping[str, Any], allowed: Iterable[str] = ()) -> None:
    """Raises ConfigError naming the first key of ``given`` not in ``allowed``."""
    allowed = set(allowed)
    for key in given:
        if key not in allowed:
            hint = f"; accepted: {', '.join(sorted(allowed))}" if allowed else ""
            raise ConfigError(f"unknown {kind} {key!r}{hint}", field=key, value=repr(given[key]))


def check_choice(field: str, value: Any, choices: Iterable[str]) -> str:
    choices = tuple(choices)
    if not isinstance(value, str) or value not in choices:
        raise ConfigError(f"{field}={value!r} is not one of {', '.join(choices)}", field=field, value=repr(value))
    return value


def check_number(
    field: str, value: Any, *, lo: float | None = None, hi: float | None = None, integer: bool = False
) -> float:
    """A finite real number (optionally an integer) within [lo, hi]; ConfigError otherwise."""
    ok_type = (
        isinstance(value, (int, np.integer)) if integer else isinstance(value, (int, float, np.integer, np.floating))
    )
    if isinstance(value, bool) or not ok_type or not np.isfinite(value):
        kind = "an integer" if integer else "a finite number"
        raise ConfigError(f"{field}={value!r} must be {kind}", field=field, value=repr(value))
    if (lo is not None and value < lo) or (hi is not None and value > hi):
        raise ConfigError(f"{field}={value!r} must lie in [{lo}, {hi}]", field=field, value=repr(value))
    return value


def check_range(field: str, value: Any, *, lo: float | None = None, hi: float | None = None) -> tuple[float, float]:
    """A (low, high) pair of finite numbers with low ≤ high within [lo, hi]."""
    try:
        a, b = value
    except (TypeError, ValueError):
        raise ConfigError(f"{field}={value!r} must be a (low, high) pair", field=field, value=repr(value)) from None
    a = float(check_number(field, a, lo=lo, hi=hi))
    b = float(check_number(field, b, lo=lo, hi=hi))
    if a > b:
        raise ConfigError(f"{field}={value!r}: low exceeds high", field=field, value=repr(value))
    return a, b


def as_action(action: Any, shape: tuple[int, ...]) -> np.ndarray:
    """Converts an action to a fresh float64 array, or raises.

    Lists, integer and float arrays of any precision are converted. Non-real dtypes (complex,
    bool, object, strings) raise TypeError; a wrong shape raises ValueError; NaN/inf raise
    ValueError naming the offending entries.
    """
    arr = np.asarray(action)
    if arr.dtype.kind not in "fiu":
        raise TypeError(f"action must be real-valued (float or integer), got dtype {arr.dtype}")
    if arr.shape != shape:
        raise ValueError(f"action must have shape {shape}, got {arr.shape}")
    out = arr.astype(np.float64, copy=True)
    bad = ~np.isfinite(out)
    if bad.any():
        idx = np.flatnonzero(bad).tolist()
        raise ValueError(f"action has non-finite entries at {idx}: {out[bad].tolist()}")
    return out
