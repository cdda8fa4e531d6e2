"""Checks of the Python-side keyword arguments (what Rust does not own: unknown keywords, render
modes); everything the tasks own is checked in Rust."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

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
