"""Headless displays and browsers for the viewer's tests and screenshots (``docs/screenshots.py``):
an Xvfb display, rerun's web viewer served on loopback, and headless Chromium's screenshot of a
page. Xvfb and Chromium are Debian packages (``scripts/test_all.sh`` installs them)."""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from collections.abc import Iterator
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def require(program: str, package: str) -> str:
    path = shutil.which(program)
    if path is None:
        raise RuntimeError(f"{program} is not installed: apt-get install {package} (scripts/test_all.sh does)")
    return path


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@contextlib.contextmanager
def xvfb(width: int = 1024, height: int = 768) -> Iterator[str]:
    """A virtual X display (``:N``) for the block's duration."""
    exe = require("Xvfb", "xvfb")
    for n in range(99, 140):
        if not Path(f"/tmp/.X11-unix/X{n}").exists() and not Path(f"/tmp/.X{n}-lock").exists():
            break
    display = f":{n}"
    proc = subprocess.Popen(
        [exe, display, "-screen", "0", f"{width}x{height}x24", "-nolisten", "tcp"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + 20
        while not Path(f"/tmp/.X11-unix/X{n}").exists():
            if proc.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError(f"Xvfb {display} did not start")
            time.sleep(0.05)
        yield display
    finally:
        proc.terminate()
        proc.wait(10)


def wait_for_http(url: str, timeout_s: float = 60) -> None:
    deadline = time.monotonic() + timeout_s
    while True:
        try:
            with urllib.request.urlopen(url, timeout=2):
                return
        except OSError:
            if time.monotonic() > deadline:
                raise RuntimeError(f"nothing answered at {url}") from None
            time.sleep(0.2)


@contextlib.contextmanager
def served(policy: str, tier: str, seed: int, out: Path) -> Iterator[str]:
    """``training/view.py --serve`` of one episode on free loopback ports; yields the viewer URL."""
    web, grpc = free_port(), free_port()
    cmd = [sys.executable, str(ROOT / "training" / "view.py"), "--policy", policy, "--tier", tier, "--seed", str(seed)]
    cmd += ["--out", str(out), "--serve", "--web-port", str(web), "--grpc-port", str(grpc)]
    env = {**os.environ, "RERUN_ANALYTICS": "false"}
    log = out.with_suffix(".log")
    with open(log, "w") as sink:
        # Its own process group: view.py runs rerun's CLI, which runs the viewer's server.
        proc = subprocess.Popen(cmd, env=env, stdout=sink, stderr=subprocess.STDOUT, text=True, start_new_session=True)
        try:
            url = f"http://127.0.0.1:{web}/?url=rerun%2Bhttp%3A%2F%2F127.0.0.1%3A{grpc}%2Fproxy"
            try:
                wait_for_http(f"http://127.0.0.1:{web}/", 120)
            except RuntimeError as e:
                raise RuntimeError(f"{e}; view.py said:\n{log.read_text()}") from None
            yield url
        finally:
            os.killpg(proc.pid, signal.SIGTERM)
            with contextlib.suppress(subprocess.TimeoutExpired):
                proc.wait(10)
            # The server can outlive a SIGTERM of its parents: nothing of the group stays.
            with contextlib.suppress(ProcessLookupError):
                os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


def chromium_screenshot(
    url: str, out: Path, width: int = 1400, height: int = 800, wait_ms: int = 20000, profile: str | None = None
) -> Path:
    """Headless Chromium's screenshot of ``url`` after ``wait_ms`` of (virtual) time, drawn by
    its software rasteriser (SwiftShader: no GPU here); ``profile``: its user-data folder."""
    exe = shutil.which("chromium") or require("chromium-browser", "chromium")
    with tempfile.TemporaryDirectory() as scratch:
        cmd = [
            exe,
            "--headless=new",
            "--no-sandbox",
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            f"--user-data-dir={profile or scratch}",
            f"--window-size={width},{height}",
            f"--virtual-time-budget={wait_ms}",
            f"--screenshot={out}",
            url,
        ]
        subprocess.run(cmd, check=True, timeout=180, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return out


def scene_pixels(png: Path) -> tuple[int, int, float]:
    """(yellow, blue, std) of a viewer screenshot: pixels of the object's and the finger's
    colours (shaded), and the image's spread (0 for a blank page)."""
    import numpy as np
    from PIL import Image

    img = np.asarray(Image.open(png).convert("RGB")).astype(int)
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    yellow = (r > 170) & (g > 140) & (b < 110) & (r - b > 90)
    blue = (b > 150) & (r < 160) & (b - r > 50)
    return int(yellow.sum()), int(blue.sum()), float(img.std())


def drawn(counts: tuple[int, int, float]) -> bool:
    """Whether :func:`scene_pixels` shows the 3-D scene (thousands of the object's and the
    finger's pixels at 1400×800; rerun's loading animation has a few hundred at most)."""
    return counts[0] > 1000 and counts[1] > 1000


def viewer_screenshot(url: str, out: Path, width: int = 1400, height: int = 800) -> tuple[int, int, float]:
    """A screenshot of rerun's web viewer at ``url`` once it shows the scene. The viewer is a
    WebAssembly app drawn by a software rasteriser; Chromium's screenshot mode waits in virtual
    time, which runs ahead while the module compiles, so a busy machine may photograph it still
    starting: it is retried with longer waits and the profile (and its compiled-code cache) kept.
    Returns :func:`scene_pixels` of the last screenshot."""
    with tempfile.TemporaryDirectory() as profile:
        for wait_ms in (20_000, 40_000, 60_000, 90_000):
            counts = scene_pixels(chromium_screenshot(url, out, width, height, wait_ms, profile))
            if drawn(counts):
                break
    return counts
