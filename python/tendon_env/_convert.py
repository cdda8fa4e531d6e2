"""Conversion of user values for the Rust core: numpy arrays and scalars become plain Python
lists and numbers (the core deserialises Python objects directly and names the offending field)."""

from __future__ import annotations

from typing import Any

import numpy as np


def plain(value: Any) -> Any:
    """``value`` with every numpy array/scalar (also inside dicts, lists, tuples) made plain."""
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, (np.ndarray, np.generic)):
        return value.tolist()
    return value
