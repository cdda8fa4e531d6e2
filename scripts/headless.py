"""Headless displays and browsers for the viewer's tests and screenshots (``docs/screenshots.py``):
an Xvfb display, rerun's web viewer served on loopback, and headless Chromium's screenshot of a
page. Xvfb and Chromium are Debian packages (``scripts/test_all.sh`` installs them)."""

from __future__ import annotations

import base64
import contextlib
import json
import os
import select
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


class DevTools:
    """Headless Chromium driven over its DevTools protocol on a pipe (``--remote-debugging-pipe``:
    the browser reads commands on fd 3 and answers on fd 4, NUL-separated JSON), so that waits are
    real time, not the virtual time of ``--screenshot``, and no websocket library is needed. The
    page is drawn by Chromium's software rasteriser (SwiftShader: no GPU here)."""

    def __init__(self, width: int = 1400, height: int = 800, timeout_s: float = 60) -> None:
        exe = shutil.which("chromium") or require("chromium-browser", "chromium")
        self.width, self.height, self.timeout_s = width, height, timeout_s
        self._profile = tempfile.TemporaryDirectory()
        to_browser, self._to_browser = os.pipe()
        self._from_browser, from_browser = os.pipe()

        def fds_3_and_4() -> None:  # in the child, before exec
            read, write = os.dup(to_browser), os.dup(from_browser)  # out of the way of 3 and 4
            os.dup2(read, 3)
            os.dup2(write, 4)

        cmd = [exe, "--headless=new", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"]
        cmd += ["--remote-debugging-pipe", f"--user-data-dir={self._profile.name}", "--no-first-run"]
        cmd += [f"--window-size={width},{height}", "about:blank"]
        # A stale DISPLAY makes Chromium try X and lose WebGL: headless needs none.
        env = {k: v for k, v in os.environ.items() if k != "DISPLAY"}
        self._proc = subprocess.Popen(
            cmd,
            env=env,
            preexec_fn=fds_3_and_4,
            pass_fds=(3, 4),
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,  # its renderer and GPU processes go with it
        )
        os.close(to_browser)
        os.close(from_browser)
        self._buffer, self._id = b"", 0
        self._session: str | None = None  # browser-level commands until a page is attached
        target = self.send("Target.createTarget", url="about:blank")["targetId"]
        self._session = self.send("Target.attachToTarget", targetId=target, flatten=True)["sessionId"]
        self.send("Emulation.setDeviceMetricsOverride", width=width, height=height, deviceScaleFactor=1, mobile=False)

    def send(self, method: str, **params: object) -> dict:
        """One command (on the page once attached); its result, events skipped."""
        self._id += 1
        message: dict = {"id": self._id, "method": method, "params": params}
        if self._session is not None:
            message["sessionId"] = self._session
        os.write(self._to_browser, json.dumps(message).encode() + b"\0")
        deadline = time.monotonic() + self.timeout_s
        while True:
            while b"\0" not in self._buffer:
                left = deadline - time.monotonic()
                if left <= 0 or not select.select([self._from_browser], [], [], left)[0]:
                    raise RuntimeError(f"Chromium did not answer {method} in {self.timeout_s:.0f} s")
                chunk = os.read(self._from_browser, 1 << 20)
                if not chunk:
                    raise RuntimeError(f"Chromium exited during {method}")
                self._buffer += chunk
            line, self._buffer = self._buffer.split(b"\0", 1)
            answer = json.loads(line)
            if answer.get("id") == self._id:
                if "error" in answer:
                    raise RuntimeError(f"{method}: {answer['error']}")
                return answer.get("result", {})

    def screenshot(self, out: Path) -> Path:
        out.write_bytes(base64.b64decode(self.send("Page.captureScreenshot", format="png")["data"]))
        return out

    def close(self) -> None:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(self._proc.pid, signal.SIGKILL)
        self._proc.wait()
        os.close(self._to_browser)
        os.close(self._from_browser)
        self._profile.cleanup()

    def __enter__(self) -> DevTools:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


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
    finger's pixels at 1400×800; rerun's loading screen has a few hundred of the object's)."""
    return counts[0] > 1000 and counts[1] > 1000


def viewer_screenshot(
    url: str, out: Path, width: int = 1400, height: int = 800, timeout_s: float = 180, settle_s: float = 0
) -> tuple[int, int, float]:
    """A screenshot of rerun's web viewer at ``url`` once it shows the scene (polled every 3 s of
    real time: the WebAssembly app compiles and draws in software, 20–30 s on 2 cores) and
    ``settle_s`` more (its plots fill in after the scene), or the last one after ``timeout_s``.
    Returns :func:`scene_pixels` of the screenshot written to ``out``."""
    with DevTools(width, height) as browser:
        browser.send("Page.navigate", url=url)
        deadline = time.monotonic() + timeout_s
        while True:
            time.sleep(3)
            counts = scene_pixels(browser.screenshot(out))
            if drawn(counts):
                time.sleep(settle_s)
                return scene_pixels(browser.screenshot(out))
            if time.monotonic() > deadline:
                return counts
