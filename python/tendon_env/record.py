"""Recorded Pinch episodes for rerun's 3-D timeline viewer (``rerun episode.rrd``).

:class:`RecordEpisode` wraps a Pinch env (``gym.make("tendon_env/Pinch-v1")`` or a tier's, any
wrapper stack) and writes each episode to one ``.rrd`` file: the bodies as 3-D shapes at their
poses (``PinchEnv.bodies()`` / ``body_poses()``), the measured fingertip contact force and the
commanded f_d as arrows at the fingertip, the commanded x_d as a point, each tendon's force as a
bar and a time series, the joint angles, grip force against its target, slip, the disturbance
and every reward term as time series, and the episode's drawn conditions as text. Timelines:
``step`` (policy steps; 0 = after reset) and ``time`` (simulated). A step only copies a few arrays;
the episode is logged at its end in one columnar batch per entity (``rr.send_columns``), by a
background thread while the next episode runs.

rerun-sdk comes with the ``viewer`` extra (``pip install "tendon_env[viewer]"``).

Each episode is its own rerun recording (its own recording id). rerun 0.46 never frees a
recording made from Python (rerun-io/rerun#2116): each recorded episode keeps about 1.5 MB and
two idle threads of rerun's until the process exits (measured on `default`'s scripted episodes).
Record thousands of episodes across several processes.
"""

from __future__ import annotations

from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from .errors import ConfigError, ViewerUnavailable
from .viewer import VIEWER_EXTRA

__all__ = ["RecordEpisode", "EpisodeLog", "write_rrd", "rerun_module"]

#: Arrow length per newton of force [m/N]: 1 N draws 5 mm (a pinch is 1–10 N, the scene ~10 cm).
FORCE_SCALE_M_PER_N = 0.005


def rerun_module() -> Any:
    """The ``rerun`` module, or :class:`ViewerUnavailable` naming the extra."""
    try:
        import rerun
    except ImportError as e:
        raise ViewerUnavailable(
            f"recording needs rerun-sdk, which is not installed: {VIEWER_EXTRA}", missing="rerun-sdk"
        ) from e
    return rerun


@dataclass
class EpisodeLog:
    """One episode's per-step data, appended as it runs (row 0 is the state after reset; the
    action, reward and info of row k > 0 are those of step k). A row is a few array copies: the
    flat readouts, the body poses, the commanded targets and the info entries of :attr:`keys`."""

    bodies: list[dict[str, Any]]
    header: dict[str, Any]
    #: Name → (start, stop) of the flat readouts.
    layout: dict[str, tuple[int, int]]
    readouts: list[np.ndarray] = field(default_factory=list)
    poses: list[np.ndarray] = field(default_factory=list)
    enabled: list[np.ndarray] = field(default_factory=list)
    targets: list[np.ndarray] = field(default_factory=list)
    keys: list[str] = field(default_factory=list)
    values: list[list[float]] = field(default_factory=list)

    #: The step-info entries each row keeps (besides the reward terms).
    INFO = ("grip_force_n", "target_force_n", "slip_m", "pull_force_n", "impulse_ns", "is_success", "in_band")

    def add_state(self, flat_readouts: np.ndarray, poses: tuple[np.ndarray, np.ndarray]) -> None:
        self.readouts.append(flat_readouts)
        self.poses.append(poses[0])
        self.enabled.append(poses[1])

    def add_step(self, targets: np.ndarray, reward: float, info: dict[str, Any]) -> None:
        if not self.keys:
            self.keys = [k for k in info if k.startswith("reward_")] + list(self.INFO)
        self.targets.append(targets)
        self.values.append([reward, *(info[k] for k in self.keys)])

    @property
    def steps(self) -> int:
        return len(self.targets)

    def readout(self, name: str) -> np.ndarray:
        """Readout ``name`` of every row, (rows, size)."""
        a, b = self.layout[name]
        return np.stack(self.readouts)[:, a:b]

    def info(self) -> dict[str, np.ndarray]:
        """Each kept info entry (and ``reward``) over the steps."""
        table = np.array(self.values, np.float64).reshape(self.steps, 1 + len(self.keys))
        return {k: table[:, i] for i, k in enumerate(["reward", *self.keys])}


def _quat_xyzw(wxyz: np.ndarray) -> np.ndarray:
    return wxyz[..., [1, 2, 3, 0]]


def _z_to(direction: np.ndarray) -> np.ndarray:
    """The unit quaternion (x, y, z, w) turning +z onto ``direction`` (rerun's capsule and
    cylinder axis is their local z)."""
    d = direction / np.linalg.norm(direction)
    z = np.array([0.0, 0.0, 1.0])
    axis, c = np.cross(z, d), float(np.dot(z, d))
    if np.linalg.norm(axis) < 1e-12:
        return np.array([0.0, 0.0, 0.0, 1.0]) if c > 0 else np.array([1.0, 0.0, 0.0, 0.0])
    q = np.array([*axis, 1.0 + c])
    return q / np.linalg.norm(q)


def _shape(rr: Any, body: dict[str, Any]) -> Any:
    """The rerun archetype drawing ``body`` in its own frame (None for a bare frame)."""
    colour, kind, label = [body["colour"]], body["shape"], [body["name"]]
    if kind == "ball":
        r = body["radius_m"]
        return rr.Ellipsoids3D(half_sizes=[[r, r, r]], colors=colour, fill_mode="solid", labels=label)
    if kind == "cuboid":
        return rr.Boxes3D(half_sizes=[body["half_extents_m"]], colors=colour, fill_mode="solid", labels=label)
    if kind == "capsule":
        a, b = np.asarray(body["a_m"]), np.asarray(body["b_m"])
        return rr.Capsules3D(
            lengths=[float(np.linalg.norm(b - a))],
            radii=[body["radius_m"]],
            translations=[a],
            quaternions=[_z_to(b - a)],
            colors=colour,
            labels=label,
        )
    if kind == "cylinder":  # parry's axis is y
        return rr.Cylinders3D(
            lengths=[2.0 * body["half_height_m"]],
            radii=[body["radius_m"]],
            quaternions=[_z_to(np.array([0.0, 1.0, 0.0]))],
            colors=colour,
            fill_mode="solid",
            labels=label,
        )
    return None


def _conditions_text(header: dict[str, Any], log: EpisodeLog) -> str:
    lines = [f"# {header.get('title', 'Pinch episode')}", ""]
    for k, v in header.items():
        if k != "title":
            lines.append(f"- **{k}**: {v}")
    if log.steps:
        success = bool(log.info()["is_success"][-1])
        lines.append(f"- **outcome**: {'success' if success else 'failure'} after {log.steps} steps")
    return "\n".join(lines)


def _blueprint(rrb: Any) -> Any:
    return rrb.Blueprint(
        rrb.Horizontal(
            # The Rust renderer's camera (tendon_sim::render::Camera::default): the pinch from the side.
            rrb.Spatial3DView(
                origin="scene",
                name="scene",
                eye_controls=rrb.EyeControls3D(
                    position=[0.09, 0.25, 0.0], look_target=[0.03, 0.0, -0.058], eye_up=[0, 0, 1]
                ),
            ),
            rrb.Vertical(
                rrb.TimeSeriesView(origin="grip", name="grip force [N]"),
                rrb.TimeSeriesView(origin="tendons/force", name="tendon forces [N]"),
                rrb.Spatial2DView(origin="tendons/bars", name="tendon forces now"),
                rrb.TimeSeriesView(origin="reward", name="reward terms"),
            ),
            rrb.Vertical(
                rrb.TextDocumentView(origin="conditions", name="conditions"),
                rrb.TimeSeriesView(origin="joints", name="q [rad]"),
                rrb.TimeSeriesView(origin="disturbance", name="disturbance"),
                rrb.TimeSeriesView(origin="slip", name="slip [mm]"),
            ),
            column_shares=[3, 2, 1],
        ),
        collapse_panels=True,
    )


def write_rrd(log: EpisodeLog, path: str | Path, recording_id: str | None = None) -> Path:
    """Writes ``log`` as one rerun recording at ``path`` (columnar: one batch per entity)."""
    rr = rerun_module()
    import rerun.blueprint as rrb

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    rec = rr.RecordingStream("tendon_env", recording_id=recording_id or path.stem)
    rec.save(path, default_blueprint=_blueprint(rrb))
    n = len(log.poses)
    time_s = log.readout("time_s")[:, 0]
    steps = np.arange(n)
    index = [rr.TimeColumn("step", sequence=steps), rr.TimeColumn("time", duration=time_s)]
    acted = [rr.TimeColumn("step", sequence=steps[1:]), rr.TimeColumn("time", duration=time_s[1:])]
    rec.log("scene", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    rec.log("conditions", rr.TextDocument(_conditions_text(log.header, log), media_type="text/markdown"), static=True)
    poses, enabled = np.stack(log.poses), np.stack(log.enabled)
    for i, body in enumerate(log.bodies):
        entity = f"scene/{body['name']}"
        shape = _shape(rr, body)
        if shape is not None:
            rec.log(f"{entity}/shape", shape, static=True)
        # A body out of the simulation (a withdrawn support) shrinks to a millionth: out of sight,
        # and still an invertible transform (rerun rejects a zero scale).
        scale = np.repeat(np.where(enabled[:, i : i + 1], 1.0, 1e-6), 3, axis=1)
        cols = rr.Transform3D.columns(translation=poses[:, i, :3], quaternion=_quat_xyzw(poses[:, i, 3:]), scale=scale)
        rec.send_columns(entity, indexes=index, columns=cols)
    tip = log.readout("tip_position")
    red, blue = [[200, 30, 30]], [[30, 30, 200]]
    force = FORCE_SCALE_M_PER_N * log.readout("tip_force")
    rec.send_columns(
        "scene/tip_force", indexes=index, columns=rr.Arrows3D.columns(origins=tip, vectors=force, colors=red * n)
    )
    if log.steps:
        targets = np.stack(log.targets)  # x_d (3), ẋ_d (3), f_d (3)
        f_d = rr.Arrows3D.columns(
            origins=tip[1:], vectors=FORCE_SCALE_M_PER_N * targets[:, 6:9], colors=blue * log.steps
        )
        rec.send_columns("scene/f_d", indexes=acted, columns=f_d)
        x_d = rr.Points3D.columns(positions=targets[:, :3], radii=[0.0015] * log.steps, colors=blue * log.steps)
        rec.send_columns("scene/x_d", indexes=acted, columns=x_d)
    _log_series(rr, rec, log, index, acted)
    rec.flush()
    # Closes the file and frees the file sink's buffers: rerun never drops a Python recording
    # (rerun-io/rerun#2116); left connected, one of 1.1 MB kept 4.5 MB alive, disconnected 0.7 MB.
    rec.disconnect()
    return path


def _series(rr: Any, rec: Any, entity: str, index: Any, values: np.ndarray, names: list[str] | None = None) -> None:
    if names is not None:
        rec.log(entity, rr.SeriesLines(names=names), static=True)
    rec.send_columns(entity, indexes=index, columns=rr.Scalars.columns(scalars=values))


def _log_series(rr: Any, rec: Any, log: EpisodeLog, index: Any, acted: Any) -> None:
    forces = log.readout("tendon_forces")
    n, m = forces.shape
    _series(rr, rec, "tendons/force", index, forces, [f"tendon {k + 1}" for k in range(m)])
    # The bar chart: one box per tendon, growing upwards from 0 (rerun's 2-D y points down).
    x = np.tile(np.arange(m, dtype=np.float64), n)
    f = forces.reshape(-1)
    bars = rr.Boxes2D.columns(
        centers=np.stack([x, -0.5 * f], axis=1),
        half_sizes=np.stack([np.full(n * m, 0.4), 0.5 * f], axis=1),
        labels=[f"{k + 1}" for k in range(m)] * n,
    ).partition([m] * n)
    rec.send_columns("tendons/bars", indexes=index, columns=bars)
    _series(rr, rec, "joints/q", index, log.readout("q"), ["q1 ab/ad", "q2 MCP", "q3 PIP", "q4 DIP"])
    if not log.steps:
        return
    info = log.info()
    grip = np.stack([info["grip_force_n"], info["target_force_n"]], axis=1)
    _series(rr, rec, "grip/force", acted, grip, ["grip force [N]", "target [N]"])
    _series(rr, rec, "slip/slip_mm", acted, 1e3 * info["slip_m"][:, None], ["slip [mm]"])
    pulls = np.stack([info["pull_force_n"], info["impulse_ns"]], axis=1)
    _series(rr, rec, "disturbance", acted, pulls, ["pull [N]", "impulse [N·s]"])
    terms = [k for k in info if k.startswith("reward_")]
    values = np.stack([info[k] for k in terms] + [info["reward"]], axis=1)
    _series(rr, rec, "reward/terms", acted, values, [k.removeprefix("reward_") for k in terms] + ["total"])


class RecordEpisode(gym.Wrapper):
    """Writes every episode of a Pinch env to ``path`` (a ``.rrd`` file; ``{episode}`` and
    ``{seed}`` in it are filled in, so ``"runs/ep-{episode:03d}.rrd"`` keeps one file per
    episode; a path without them is overwritten by each episode). ``header`` adds lines to the
    recording's conditions text (e.g. the policy's name).

    An episode is written when it ends, by a background thread, while the next one runs:
    :meth:`wait` (and ``close()``) returns once every file is complete, and raises what a write
    raised. ``paths`` lists the files, in episode order."""

    def __init__(self, env: gym.Env, path: str | Path, header: dict[str, Any] | None = None) -> None:
        super().__init__(env)
        base = env.unwrapped
        if not (hasattr(base, "body_poses") and hasattr(base, "task_spec")):
            raise ConfigError(
                f"RecordEpisode records Pinch envs; {type(base).__name__} is not one",
                field="env",
                value=type(base).__name__,
            )
        rerun_module()
        from . import _core

        self._layout = _core.readout_layout(base.task_spec.tendons)
        self.path_template = str(path)
        self.header = dict(header or {})
        self.paths: list[Path] = []
        self._log: EpisodeLog | None = None
        self._episode, self._seed = 0, None
        self._writer = ThreadPoolExecutor(max_workers=1, thread_name_prefix="tendon_env.record")
        self._pending: list[Future[Path]] = []

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        self._finish()
        obs, info = self.env.reset(seed=seed, options=options)
        base = self.env.unwrapped
        self._seed = seed
        header = {"seed": seed, **self.header, **_drawn(info)}
        self._log = EpisodeLog(bodies=base.bodies(), header=header, layout=self._layout)
        self._log.add_state(base.task.readouts(), base.body_poses())
        return obs, info

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        if self._log is not None:
            base = self.env.unwrapped
            self._log.add_step(base.task_spec.targets_of(np.asarray(action, np.float64)), reward, info)
            self._log.add_state(base.task.readouts(), base.body_poses())
            if terminated or truncated:
                self._finish()
        return obs, reward, terminated, truncated, info

    def _finish(self) -> None:
        self._raise_failed()
        if self._log is None:
            return
        path = Path(self.path_template.format(episode=self._episode, seed=self._seed))
        self.paths.append(path)
        self._pending.append(self._writer.submit(write_rrd, self._log, path, path.stem))
        self._log, self._episode = None, self._episode + 1

    def _raise_failed(self) -> None:
        done = [f for f in self._pending if f.done()]
        self._pending = [f for f in self._pending if not f.done()]
        for f in done:
            f.result()  # re-raises a failed write here, in the env's thread

    def wait(self) -> list[Path]:
        """Waits until every finished episode is written; returns ``paths``."""
        for f in self._pending:
            f.result()
        self._pending = []
        return self.paths

    def close(self) -> None:
        """Writes the episode in progress (if any), waits for every file, closes the env."""
        self._finish()
        self.wait()
        self._writer.shutdown()
        super().close()


def _drawn(info: dict[str, Any]) -> dict[str, Any]:
    """The episode's drawn conditions (from the reset info), as text lines."""
    scene, c = info.get("scene", {}), info.get("conditions", {})
    o = scene.get("object", {})
    out: dict[str, Any] = {}
    if o:
        out["object"] = (
            f"{o['shape']} {1e3 * o['size_m']:.1f} mm, {1e3 * o['mass_kg']:.1f} g, friction {o['friction']:.2f}"
        )
    if "target_force_n" in info:
        out["target force"] = f"{float(info['target_force_n']):.2f} N"
    for k, v in c.items():
        out[k] = v
    return out
