"""``render_mode="human"``: a pygame window showing the Rust renderer's frames at the env's
``render_fps``, with a small text overlay. pygame comes with the ``viewer`` extra
(``pip install "tendon_env[viewer]"``); it is imported only when a window opens."""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Sequence
from typing import Any

import gymnasium as gym
import numpy as np

from .errors import ViewerUnavailable

#: How to get what the viewer needs.
VIEWER_EXTRA = 'pip install "tendon_env[viewer]"'


def _pygame() -> Any:
    try:
        os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
        # The window shows frames drawn in Rust: SDL's software framebuffer is all it needs.
        # Without this SDL backs the window with OpenGL, which on Mesa loads its LLVM into the
        # process, and PyTorch's triton (imported by torch._dynamo, e.g. through SB3) then
        # segfaults loading its own LLVM.
        os.environ.setdefault("SDL_FRAMEBUFFER_ACCELERATION", "0")
        import pygame
    except ImportError as e:
        raise ViewerUnavailable(
            f"render_mode='human' needs pygame, which is not installed: {VIEWER_EXTRA}", missing="pygame"
        ) from e
    return pygame


def _check_display() -> None:
    """On X11/Wayland systems a window needs a display (SDL would fail with a vaguer message)."""
    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise ViewerUnavailable(
            "render_mode='human' needs a display, and neither DISPLAY nor WAYLAND_DISPLAY is set: run it in a "
            "desktop session or under a virtual one (xvfb-run), or use render_mode='rgb_array'",
            missing="display",
        )


class HumanWindow:
    """A window of ``width``×``height`` pixels that shows RGB frames, paced at ``fps``, with
    ``lines`` of text drawn over their top-left corner. Opened on the first :meth:`show`."""

    def __init__(self, title: str, width: int, height: int, fps: float) -> None:
        self.title, self.size, self.fps = title, (int(width), int(height)), float(fps)
        self._pg: Any = None
        self._screen: Any = None
        self._clock: Any = None
        self._font: Any = None

    @property
    def is_open(self) -> bool:
        return self._screen is not None

    def _open(self) -> None:
        _check_display()
        pg = _pygame()
        try:
            pg.display.init()
            pg.font.init()
            self._screen = pg.display.set_mode(self.size)
        except pg.error as e:
            raise ViewerUnavailable(f"render_mode='human' could not open a window: {e}", missing="display") from e
        pg.display.set_caption(self.title)
        self._pg, self._clock = pg, pg.time.Clock()
        # Legible on a 256-pixel frame, and scaled with bigger ones.
        self._font = pg.font.Font(None, max(14, self.size[1] // 16))

    def show(self, frame: np.ndarray, lines: Sequence[str] = ()) -> None:
        """Draws ``frame`` (height, width, 3) uint8 with the overlay and waits for the next tick."""
        if self._screen is None:
            self._open()
        pg = self._pg
        pg.event.pump()  # keeps the window responsive; closing it is the env's close()
        self._screen.blit(pg.surfarray.make_surface(np.ascontiguousarray(frame.swapaxes(0, 1))), (0, 0))
        if lines:
            rows = [self._font.render(line, True, (20, 20, 20)) for line in lines]
            box = pg.Surface((max(r.get_width() for r in rows) + 8, sum(r.get_height() for r in rows) + 6))
            box.set_alpha(190)
            box.fill((255, 255, 255))
            self._screen.blit(box, (0, 0))
            y = 3
            for r in rows:
                self._screen.blit(r, (4, y))
                y += r.get_height()
        pg.display.flip()
        self._clock.tick(self.fps)

    def pixels(self) -> np.ndarray:
        """What the window shows now, (height, width, 3) uint8 (for tests and screenshots)."""
        if self._screen is None:
            raise RuntimeError("the window is not open")
        return np.ascontiguousarray(self._pg.surfarray.array3d(self._screen).swapaxes(0, 1))

    def close(self) -> None:
        if self._screen is not None:
            self._pg.display.quit()
            self._screen = None


def usable_render_modes(modes: Sequence[str]) -> list[str]:
    """``modes`` without ``"human"`` where no window can open here (no viewer extra, no
    display): an env's instance metadata lists what works, so Gymnasium's env checker, which opens
    every listed mode, passes in a bare install and on a headless machine."""
    try:
        check_human()
    except ViewerUnavailable:
        return [m for m in modes if m != "human"]
    return list(modes)


def check_human() -> None:
    """Raises :class:`ViewerUnavailable` (naming what is missing) unless a window can open here."""
    _pygame()
    _check_display()


class HumanRendering:
    """What the envs share for ``render_mode="human"``: a window opened on the first ``reset``,
    redrawn on every ``reset`` and ``step`` (Gymnasium's contract: ``render()`` then returns
    None) and closed by ``close()``. The env gives its frame size, frames and overlay lines."""

    render_mode: str | None
    metadata: dict[str, Any]
    _window: HumanWindow | None = None
    _frame: Callable[[], np.ndarray]  # the env's Rust-rendered RGB frame (height, width, 3) uint8

    def _human_show(self, size: tuple[int, int], lines: Sequence[str]) -> None:
        """Shows the frame (of ``size`` = (width, height)) with ``lines`` over it, if human."""
        if self.render_mode != "human":
            return
        if self._window is None:
            self._window = HumanWindow(f"tendon_env: {type(self).__name__}", *size, self.metadata["render_fps"])
        self._window.show(self._frame(), lines)

    def render(self) -> Any:  # np.ndarray | None; Any: gym.Env's signature is generic
        """The Rust-rendered RGB frame (height, width, 3) uint8 when ``render_mode="rgb_array"``;
        with ``"human"`` the window is redrawn on every reset and step, and this returns None."""
        if self.render_mode is None:
            gym.logger.warn("render() called without render_mode; pass render_mode='rgb_array' or 'human'")
            return None
        if self.render_mode == "human":
            return None
        return self._frame()

    def close(self) -> None:
        """Closes the human-mode window, if open, then the env."""
        self._human_close()
        super().close()  # type: ignore[misc]

    def __getstate__(self) -> dict[str, Any]:
        # A copy or an unpickled env opens its own window.
        state = self.__dict__.copy()
        state.pop("_window", None)
        return state

    def _human_close(self) -> None:
        if self._window is not None:
            self._window.close()
            self._window = None

    @property
    def window(self) -> HumanWindow | None:
        """The human-mode window (None until the first reset in ``render_mode="human"``)."""
        return self._window
