"""The figures: success against each varied condition, force and position traces, one GIF per tier."""

from __future__ import annotations

import itertools
import math
from pathlib import Path
from typing import Any

import numpy as np

import tendon_env

from .policies import Policy
from .runner import Results
from .stats import success_curve

#: The panels of success_vs_conditions.png: (tier, condition key, label).
PANELS = [
    ("shapes", "shape", "object shape"),
    ("shapes", "size_mm", "object radius / half-extent [mm]"),
    ("shapes", "friction", "object friction [1]"),
    ("force_tracking", "force_changes", "target changes in the hold"),
    ("disturbances", "impulse_ns", "impulse magnitude [N·s]"),
    ("disturbances", "pull_n", "pull magnitude [N]"),
    ("sensing", "noise_scale", "sensor noise scale [1]"),
    ("sensing", "latency_steps", "observation + action latency [steps]"),
    ("model_error", "plant_stiffness_scale", "plant tendon stiffness / model [1]"),
    ("model_error", "plant_radii_error", "largest routing radius error [1]"),
]


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plots(results: Results, out: Path) -> None:
    """``success_vs_conditions.png`` (when a tier of ``PANELS`` ran) and ``traces.png``."""
    panels = [p for p in PANELS if p[0] in results]
    if panels:
        _success_vs_conditions(results, panels, out)
    _traces(results, out)


def _success_vs_conditions(results: Results, panels: list[tuple[str, str, str]], out: Path) -> None:
    """Success against each condition of ``panels`` on the tier that varies it, one line per policy."""
    plt = _pyplot()
    cols = min(5, len(panels))
    rows = math.ceil(len(panels) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.8 * rows), squeeze=False)
    for ax, (tier, key, label) in zip(axes.flat, panels):
        for name, eps in results[tier].items():
            xs, rates, _ = success_curve(eps, key)
            if isinstance(xs[0], str):
                ax.plot(range(len(xs)), rates, marker="o", label=name)
                ax.set_xticks(range(len(xs)), xs)
            else:
                ax.plot(xs, rates, marker="o", label=name)
        ax.set(xlabel=label, ylim=(-0.03, 1.03), title=tier)
        ax.grid(alpha=0.3)
    for ax in axes.flat[len(panels) :]:
        ax.axis("off")
    axes[0][0].set_ylabel("success rate")
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "success_vs_conditions.png", dpi=100)
    plt.close(fig)


def _traces(results: Results, out: Path) -> None:
    """Grip force (and the target) and fingertip height over the first episode of one tier
    (``force_tracking`` if it ran), one line per policy."""
    plt = _pyplot()
    tier = "force_tracking" if "force_tracking" in results else next(iter(results))
    fig, ax = plt.subplots(2, 1, figsize=(6, 4.5), sharex=True)
    first = next(iter(results[tier].values()))[0]
    for name, eps in results[tier].items():
        e = eps[0]
        t = np.arange(1, len(e.force) + 1) * e.dt_s
        ax[0].plot(t, e.force, label=name)
        ax[1].plot(t, np.array(e.tip_z) * 1e3, label=name)
    ax[0].plot(np.arange(1, len(first.target) + 1) * first.dt_s, first.target, color="k", ls="--", lw=1, label="target")
    ax[0].axvline(first.dt_s - first.since_withdraw_s[0], color="grey", ls=":", lw=1)  # the withdrawal
    ax[0].set(ylabel="grip force [N]", title=f"{tier}, episode seed {first.seed}")
    ax[1].set(xlabel="t [s]", ylabel="fingertip z [mm]")
    ax[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "traces.png", dpi=110)
    plt.close(fig)


def animation(policies: list[Policy], tier: str, seed: int, out: Path, size: int = 144) -> None:
    """One rendered episode of ``tier`` per policy, side by side, as an animated GIF."""
    from PIL import Image, ImageDraw

    frames: list[list[np.ndarray]] = []
    for pol in policies:
        env = tendon_env.make_vec(
            num_envs=1, render_mode="rgb_array", render_width=size, render_height=size, tier=tier, **pol.env_kwargs
        )
        obs, _ = env.reset(seed=seed)
        state, starts, seq, dt_s = None, np.ones(1, bool), [], env.task_spec.dt_s
        for t in itertools.count():  # until the task ends the episode or its time limit does
            action, state = pol.act(obs, state, starts, np.array([seed]))
            starts = np.zeros(1, bool)
            obs, _, term, trunc, _ = env.step(action.astype(np.float32))
            if t % 3 == 0:
                seq.append(env.render()[0])
            if term[0] or trunc[0]:
                break
        frames.append(seq)
    n = max(len(f) for f in frames)
    joined = [Image.fromarray(np.concatenate([f[min(k, len(f) - 1)] for f in frames], axis=1)) for k in range(n)]
    for k, img in enumerate(joined):
        draw = ImageDraw.Draw(img)
        for j, pol in enumerate(policies):
            draw.text((4 + j * size, 3), pol.name, fill=(20, 20, 20))
        draw.text((4, size - 13), f"{tier}  t = {3 * k * dt_s:.2f} s", fill=(20, 20, 20))
    joined[0].save(out / f"pinch_{tier}.gif", save_all=True, append_images=joined[1:], duration=60, loop=0)
