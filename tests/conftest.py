import os
import sys
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
import headless  # noqa: E402


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(1234)


@pytest.fixture(scope="session", autouse=True)
def display() -> Iterator[str]:
    """An X display for the whole run: Gymnasium's env checker opens every render mode of the
    metadata, ``"human"`` included (a window), as a user's desktop would. An Xvfb started here
    unless a display is already set (``scripts/test_all.sh`` installs Xvfb)."""
    if os.environ.get("DISPLAY"):
        yield os.environ["DISPLAY"]
        return
    with headless.xvfb() as d:
        os.environ["DISPLAY"] = d
        try:
            yield d
        finally:
            del os.environ["DISPLAY"]
