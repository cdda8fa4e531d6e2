"""Watching episodes: body poses, render_mode="human" under Xvfb, recordings read back with
rerun's own reader, rerun's web viewer drawing one in headless Chromium."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import gymnasium as gym
import headless  # scripts/, on the path by conftest.py  # noqa: E402, I001
import numpy as np

import tendon_env
from tendon_env.record import RecordEpisode
from tendon_env.scripted import ScriptedPinch

ROOT = Path(__file__).resolve().parents[1]


def run_python(code: str, env: dict[str, str]) -> subprocess.CompletedProcess[str]:
    """``code`` in a fresh interpreter (SDL and pygame keep process-wide state)."""
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)], env=env, capture_output=True, text=True, timeout=300
    )


def test_body_poses_follow_the_readouts_and_the_research_ticks() -> None:
    env = tendon_env.PinchEnv(tier="shapes")
    env.reset(seed=3)
    bodies = env.bodies()
    assert [b["name"] for b in bodies] == tendon_env._core.BODIES
    obj = bodies[tendon_env._core.BODIES.index("object")]
    size = env.task.episode()["scene"]["object"]["size_m"]
    sizes = {"ball": ("radius_m", size), "cuboid": ("half_extents_m", [size] * 3), "cylinder": ("radius_m", size)}
    key, want = sizes.get(obj["shape"], ("radius_m", size))  # a capsule's radius is its size too
    assert obj[key] == want, obj
    pinch, state = ScriptedPinch(env), None
    obs, _ = env.reset(seed=3)
    for _ in range(60):
        action, state = pinch(obs, state)
        obs, *_ = env.step(action)
        poses, enabled = env.body_poses()
        r = env.readouts()
        assert poses.shape == (len(bodies), 7) and enabled.dtype == bool
        np.testing.assert_array_equal(poses[5, :3], r["tip_position"])  # the fingertip pad
        np.testing.assert_array_equal(poses[7, :3], r["object_position"])
        np.testing.assert_allclose(np.linalg.norm(poses[:, 3:], axis=1), 1.0, atol=1e-12)
        assert enabled[8] == bool(r["support_enabled"][0])
    research = gym.make("tendon_env/FingerCartesian-v0").unwrapped
    research.reset()
    _, _, _, _, info = research.step(research.action_space.sample())
    ticks = info["tick_body_poses"]
    assert ticks.shape == (len(info["tick_q"]), len(bodies), 7)
    np.testing.assert_array_equal(ticks[:, 5, :3], info["tick_tip_position"])
    paper = gym.make("tendon_env/FingerJoint-v0", plant="paper_free").unwrapped
    paper.reset()
    _, _, _, _, info = paper.step(paper.action_space.sample())
    assert paper.bodies() == [] and info["tick_body_poses"].shape[1:] == (0, 7), "the paper plants have no scene"


HUMAN_EPISODE = """
    import json, subprocess, numpy as np, gymnasium as gym, tendon_env
    from tendon_env.scripted import ScriptedPinch
    env = gym.make("tendon_env/Pinch-v1", render_mode="human", render_width=200, render_height=160)
    assert "human" in env.metadata["render_modes"]
    obs, _ = env.reset(seed=5)
    window = env.unwrapped.window
    pinch, shots, state = ScriptedPinch(env), {}, None
    for t in range(1, 61):
        action, state = pinch(obs, state)
        obs, r, term, trunc, info = env.step(action)
        assert env.render() is None  # the window is redrawn by step()
        if t in (1, 60):
            shots[t] = window.pixels()
    geometry = subprocess.run(["xwininfo", "-name", window.title], capture_output=True, text=True).stdout
    env.close()
    closed = subprocess.run(["xwininfo", "-name", window.title], capture_output=True, text=True).returncode
    research = gym.make("tendon_env/FingerCartesian-v0", render_mode="human", render_width=120, render_height=100)
    research.reset()
    research.step(research.action_space.sample())
    research_size = research.unwrapped.window.pixels().shape
    research.close()
    print(json.dumps({
        "size": list(shots[1].shape), "changed": float(np.abs(shots[60].astype(int) - shots[1]).mean()),
        "geometry": geometry, "closed": closed, "research": list(research_size),
        "overlay_dark": int((shots[60][:20, :60] < 60).all(axis=2).sum()),
    }))
"""


def test_human_mode_shows_changing_frames_in_a_window_of_the_render_size() -> None:
    with headless.xvfb() as display:
        r = run_python(HUMAN_EPISODE, {**os.environ, "DISPLAY": display})
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["size"] == [160, 200, 3]
    assert "Width: 200" in out["geometry"] and "Height: 160" in out["geometry"], out["geometry"]
    assert out["changed"] > 1.0, "the finger moved between step 1 and step 60"
    assert out["overlay_dark"] > 20, "the overlay's text is drawn in the top-left corner"
    assert out["closed"] != 0, "close() closed the window"
    assert out["research"] == [100, 120, 3]


def test_a_human_window_leaves_pytorch_loadable_in_the_same_process() -> None:
    """Watching and training in one process: the window must not load Mesa's LLVM (an OpenGL
    framebuffer would), on which PyTorch's triton, imported by torch._dynamo, segfaults."""
    code = """
        import gymnasium as gym, tendon_env
        env = gym.make("tendon_env/Pinch-v1", render_mode="human", render_width=64, render_height=64)
        env.reset(seed=0)
        env.step(env.action_space.sample())
        maps = open("/proc/self/maps").read()
        import torch._dynamo
        print("llvm" if "libLLVM" in maps else "no llvm", "| torch", torch.__version__)
        env.close()
    """
    with headless.xvfb() as display:
        r = run_python(code, {**os.environ, "DISPLAY": display})
    assert r.returncode == 0, f"exit {r.returncode}: {r.stderr[-2000:]}"
    assert r.stdout.strip().splitlines()[-1].startswith("no llvm |"), r.stdout


def test_without_a_display_or_the_extra_the_error_names_what_is_missing() -> None:
    no_display = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    code = """
        import tendon_env
        try:
            tendon_env.PinchEnv(render_mode="human")
        except tendon_env.ViewerUnavailable as e:
            print(e.missing, "|", e)
    """
    r = run_python(code, no_display)
    assert r.returncode == 0 and r.stdout.startswith("display |"), r.stdout + r.stderr
    assert "DISPLAY" in r.stdout and "xvfb-run" in r.stdout
    hidden = """
        import sys
        sys.modules["pygame"] = None  # as if not installed
        sys.modules["rerun"] = None
        import gymnasium, tendon_env
        from tendon_env.record import RecordEpisode
        human = lambda: tendon_env.PinchEnv(render_mode="human")
        recorder = lambda: RecordEpisode(tendon_env.PinchEnv(), "x.rrd")
        for make in (human, recorder):
            try:
                make()
            except gymnasium.error.DependencyNotInstalled as e:
                print(e.missing, "|", e)
    """
    r = run_python(hidden, {**os.environ, "DISPLAY": ":0"})
    lines = r.stdout.strip().splitlines()
    assert [line.split(" |")[0] for line in lines] == ["pygame", "rerun-sdk"], r.stdout + r.stderr
    assert all('pip install "tendon_env[viewer]"' in line for line in lines)


def read_columns(path: Path) -> dict[str, list]:
    """Entity → its chunks as arrow record batches, read by rerun's own reader."""
    import rerun as rr

    out: dict[str, list] = {}
    for chunk in rr.chunk.RrdReader(path).stream():
        out.setdefault(chunk.entity_path, []).append(chunk.to_record_batch())
    return out


def column(batches: list, name: str) -> np.ndarray:
    # An entity's static chunk (e.g. its series names) holds other columns.
    rows = [row for rb in batches if name in rb.schema.names for row in rb.column(name).to_pylist()]
    return np.array(rows, dtype=np.float64)


def test_a_recorded_episode_reads_back_with_the_env_readouts_bit_for_bit(tmp_path: Path) -> None:
    # Stacked as users stack it: gym.make's wrappers, then the recorder.
    env = RecordEpisode(gym.make("tendon_env/PinchDisturbances-v1"), tmp_path / "ep-{episode}-{seed}.rrd")
    pinch, state = ScriptedPinch(env), None
    obs, _ = env.reset(seed=11)
    forces, objects = [env.unwrapped.readouts()["tendon_forces"]], [env.unwrapped.readouts()["object_position"]]
    done = False
    while not done:
        action, state = pinch(obs, state)
        obs, _, term, trunc, _ = env.step(action)
        forces.append(env.unwrapped.readouts()["tendon_forces"])
        objects.append(env.unwrapped.readouts()["object_position"])
        done = term or trunc
    assert env.wait() == [tmp_path / "ep-0-11.rrd"]
    cols = read_columns(env.paths[0])
    for body in tendon_env._core.BODIES:
        assert f"/scene/{body}" in cols
    for entity in ("shape", "tip_force", "f_d", "x_d"):
        assert any(e.endswith(entity) for e in cols), entity
    for entity in ("/tendons/force", "/tendons/bars", "/grip/force", "/slip/slip_mm", "/joints/q", "/reward/terms"):
        assert entity in cols, entity
    assert "/disturbance" in cols and "/conditions" in cols
    np.testing.assert_array_equal(column(cols["/tendons/force"], "Scalars:scalars"), np.stack(forces))
    translations = column(cols["/scene/object"], "Transform3D:translation")
    # rerun stores 3-D positions as float32: the poses are the readouts rounded to it.
    np.testing.assert_array_equal(translations.reshape(len(objects), 3), np.stack(objects).astype(np.float32))
    steps = [v for rb in cols["/tendons/force"] if "step" in rb.schema.names for v in rb.column("step").to_pylist()]
    assert steps == list(range(len(forces)))
    env.close()
    assert len(env.paths) == 1, "close() after a finished episode writes nothing more"


def test_the_web_viewer_served_on_loopback_draws_the_episode_in_headless_chromium(tmp_path: Path) -> None:
    with headless.served("scripted", "hard", 900_000, tmp_path / "episode.rrd") as url:
        assert url.startswith("http://127.0.0.1:")
        counts = headless.viewer_screenshot(url, tmp_path / "viewer.png")
    assert counts[2] > 10, f"a blank page: {counts}"
    assert headless.drawn(counts), f"the viewer never drew the object and the finger: {counts}"
