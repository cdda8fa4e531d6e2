"""Evaluate pinch policies on one held-out set of seeded, randomised Pinch-v1 episodes and write
a report with plots and an animation.

    python training/benchmark.py --policy scripted --policy runs/ppo/best --episodes 200 --out results

A policy is ``scripted`` (tendon_env.scripted.ScriptedPinch) or a training output directory
holding ``model.zip``, ``vecnormalize.pkl`` and ``config.yaml`` (training/train.py). Episode
seeds start at ``--seed`` (default 900000), disjoint from training (``seed`` + env index) and
evaluation (100000 + i) seeds. Each policy runs the set twice: with Pinch-v1's default
randomisation and under nominal conditions (``tendon_env.nominal_conditions()``: randomisation off).
Writes ``OUT/benchmark.md``, ``OUT/success_vs_target.png``, ``OUT/success_vs_size.png``,
``OUT/traces.png`` and ``OUT/pinch.gif``; the same arguments give the same report.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import tendon_env
from tendon_env.envs.pinch import default_config
from tendon_env.scripted import ScriptedPinch

DT_S = 0.02
HOLD_FROM_S = 1.0  # the support withdraws at 1 s


@dataclass
class Episode:
    seed: int
    target_force_n: float
    object_size_m: float
    success: bool = False
    force: list[float] = field(default_factory=list)
    tip_z: list[float] = field(default_factory=list)
    ok: list[bool] = field(default_factory=list)
    peak_tendon_force_n: float = 0.0
    range_ticks: int = 0
    scaled_ticks: int = 0
    ticks: int = 0
    slip_m: float = 0.0


class Policy:
    """A named policy acting on raw Pinch-v1 observations of N envs."""

    def __init__(self, spec: str) -> None:
        self.spec = spec
        if spec == "scripted":
            self.name, self._scripted, self._model = "scripted", ScriptedPinch(), None
            return
        import pickle

        from stable_baselines3 import PPO, SAC

        run = Path(spec)
        missing = [f for f in ("model.zip", "vecnormalize.pkl", "config.yaml") if not (run / f).is_file()]
        if missing:
            raise SystemExit(f"--policy {spec}: not a training output directory (missing {', '.join(missing)}); give 'scripted' or a train.py --out (or its best/)")
        algo = "sac" if "algo: sac" in (run / "config.yaml").read_text() else "ppo"
        self._model = (SAC if algo == "sac" else PPO).load(run / "model.zip", device="cpu")
        with open(run / "vecnormalize.pkl", "rb") as f:
            self._norm = pickle.load(f)
        name = run.resolve().parent.name if run.name == "best" else run.name
        self.name, self._scripted = f"{algo}:{name}", None

    def act(self, obs: np.ndarray, state: Any, starts: np.ndarray) -> tuple[np.ndarray, Any]:
        if self._scripted is not None:
            return self._scripted.predict(obs, state, starts)
        action, _ = self._model.predict(self._norm.normalize_obs(obs), deterministic=True)
        return action, None


def run_policy(policy: Policy, seeds: list[int], n_envs: int, progress: Any, env_kwargs: dict[str, Any] | None = None) -> list[Episode]:
    """Runs every seed once on a native vector env of Pinch-v1 (default arguments unless
    ``env_kwargs``); returns per-episode traces."""
    env = tendon_env.make_vec(num_envs=n_envs, autoreset_mode="same_step", **(env_kwargs or {}))
    todo = list(seeds)
    episodes: list[Episode] = []
    current: list[Episode | None] = [None] * n_envs
    obs = np.zeros((n_envs, *env.single_observation_space.shape), np.float32)
    tip_z = env.observation_layout["tip_position"].start + 2

    def start(i: int) -> None:
        seed = todo.pop(0)
        obs[i], o = env.reset_env(i, seed)  # the episode of `seed`
        current[i] = Episode(seed, float(o["target_force_n"]), float(o["episode"]["object"]["size_m"]))

    active = np.zeros(n_envs, bool)
    for i in range(n_envs):
        if todo:
            start(i)
            active[i] = True
    state, starts = None, active.copy()
    while active.any():
        action, state = policy.act(obs, state, starts)
        action = np.where(active[:, None], action, 0.0).astype(np.float32)
        obs, _, term, trunc, info = env.step(action)
        starts = np.zeros(n_envs, bool)
        done = term | trunc
        for i in np.flatnonzero(active):
            ep = current[i]
            src = info["final_info"] if done[i] else info
            ep.force.append(float(src["grip_force_n"][i]))
            ep.tip_z.append(float((info["final_obs"][i] if done[i] else obs[i])[tip_z]))
            ep.ok.append(bool(src["in_contact"][i]) and abs(src["grip_force_n"][i] - ep.target_force_n) <= 0.2 * ep.target_force_n)
            ep.peak_tendon_force_n = max(ep.peak_tendon_force_n, float(src["peak_tendon_force_n"][i]))
            ep.range_ticks += int(src["tendon_range_ticks"][i])
            ep.scaled_ticks += int(src["torque_scaled_ticks"][i])
            ep.ticks += 20
            if done[i]:
                ep.success, ep.slip_m = bool(src["is_success"][i]), float(src["slip_m"][i])
                episodes.append(ep)
                progress.update(1)
                if todo:
                    start(i)
                    starts[i] = True
                else:
                    active[i] = False
    return sorted(episodes, key=lambda e: e.seed)


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95 % Wilson score interval of a success rate."""
    if n == 0:
        return (math.nan, math.nan)
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (c - h, c + h)


def metrics(eps: list[Episode]) -> dict[str, float]:
    k = sum(e.success for e in eps)
    lo, hi = wilson(k, len(eps))
    h0 = int(HOLD_FROM_S / DT_S)
    stable = []
    for e in eps:
        # time from which the grip stays within ±20 % of the target until the end
        idx = next((t for t in range(len(e.ok)) if all(e.ok[t:])), None)
        if idx is not None and idx < len(e.ok):
            stable.append(idx * DT_S)
    rms = [math.sqrt(np.mean([(f - e.target_force_n) ** 2 for f in e.force[h0:]])) for e in eps if len(e.force) > h0]
    ticks = sum(e.ticks for e in eps)
    return {
        "episodes": len(eps), "success": k / len(eps), "ci_lo": lo, "ci_hi": hi,
        "time_to_stable_s": float(np.median(stable)) if stable else math.nan,
        "force_rms_n": float(np.median(rms)) if rms else math.nan,
        "peak_tendon_n": float(np.max([e.peak_tendon_force_n for e in eps])),
        "range_frac": sum(e.range_ticks for e in eps) / ticks,
        "scaled_frac": sum(e.scaled_ticks for e in eps) / ticks,
        "slip_mm": float(np.median([e.slip_m for e in eps])) * 1e3,
        "slip_max_mm": float(np.max([e.slip_m for e in eps])) * 1e3,
    }


def plots(results: dict[str, list[Episode]], out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    for key, label, unit, scale in [("target_force_n", "target grip force", "N", 1.0), ("object_size_m", "object half-extent", "mm", 1e3)]:
        fig, ax = plt.subplots(figsize=(5, 3.2))
        for name, eps in results.items():
            x = np.array([getattr(e, key) for e in eps]) * scale
            s = np.array([e.success for e in eps], float)
            edges = np.linspace(x.min(), x.max() + 1e-9, 6)
            mids, rates = [], []
            for a, b in zip(edges[:-1], edges[1:]):
                m = (x >= a) & (x < b)
                if m.any():
                    mids.append((a + b) / 2)
                    rates.append(s[m].mean())
            ax.plot(mids, rates, marker="o", label=name)
        ax.set(xlabel=f"{label} [{unit}]", ylabel="success rate", ylim=(-0.02, 1.02))
        ax.legend()
        fig.tight_layout()
        fig.savefig(out / f"success_vs_{key.split('_')[0] if key.startswith('target') else 'size'}.png", dpi=110)
        plt.close(fig)
    fig, ax = plt.subplots(2, 1, figsize=(6, 4.5), sharex=True)
    for name, eps in results.items():
        e = eps[0]
        t = np.arange(len(e.force)) * DT_S
        ax[0].plot(t, e.force, label=name)
        ax[1].plot(t, np.array(e.tip_z) * 1e3, label=name)
    ax[0].axhline(list(results.values())[0][0].target_force_n, color="k", ls="--", lw=1, label="target")
    ax[0].axvline(HOLD_FROM_S, color="grey", ls=":", lw=1)
    ax[0].set(ylabel="grip force [N]", title=f"episode seed {list(results.values())[0][0].seed}")
    ax[1].set(xlabel="t [s]", ylabel="fingertip z [mm]")
    ax[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "traces.png", dpi=110)
    plt.close(fig)


def animation(policies: list[Policy], seed: int, out: Path, size: int = 160) -> None:
    """One rendered episode per policy, side by side, as an animated GIF."""
    from PIL import Image, ImageDraw

    frames: list[list[np.ndarray]] = []
    for pol in policies:
        env = tendon_env.make_vec(num_envs=1, render_mode="rgb_array", render_width=size, render_height=size)
        obs, _ = env.reset(seed=seed)
        state, starts, seq = None, np.ones(1, bool), []
        for t in range(250):
            action, state = pol.act(obs, state, starts)
            starts = np.zeros(1, bool)
            obs, *_ = env.step(action.astype(np.float32))
            if t % 3 == 0:
                seq.append(env.render()[0])
        frames.append(seq)
    joined = [Image.fromarray(np.concatenate([f[k] for f in frames], axis=1)) for k in range(min(len(f) for f in frames))]
    for k, img in enumerate(joined):
        draw = ImageDraw.Draw(img)
        for j, pol in enumerate(policies):
            draw.text((4 + j * size, 3), pol.name, fill=(20, 20, 20))
        draw.text((4, size - 13), f"t = {3 * k * DT_S:.2f} s", fill=(20, 20, 20))
    joined[0].save(out / "pinch.gif", save_all=True, append_images=joined[1:], duration=60, loop=0)


def span(lo_hi: tuple[float, float], scale: float, unit: str) -> str:
    lo, hi = (round(v * scale, 6) for v in lo_hi)
    return f"{lo:g}–{hi:g} {unit}".rstrip()


def describe(ranges: dict[str, tuple[float, float]]) -> str:
    """Pinch-v1's randomisation ranges in words."""
    lo, hi = ranges["object_offset_m"]
    off = f"±{round(1e3 * hi, 6):g} mm" if lo == -hi else span((lo, hi), 1e3, "mm")
    return (f"object half-extent {span(ranges['object_size_m'], 1e3, 'mm')}, mass {span(ranges['object_mass_kg'], 1e3, 'g')}, "
            f"friction {span(ranges['object_friction'], 1, '')}, start offset {off}, target grip force {span(ranges['target_force_n'], 1, 'N')}, "
            f"tendon stiffness ×{span(ranges['tendon_stiffness_scale'], 1, '')}")


HEADER = (
    "| policy | success (95 % CI) | time to stable grasp [s] (median) | grip-force RMS error, hold phase [N] (median) | peak tendon force [N] | ticks with tendon-range flag | ticks with torque scaling | slip [mm] (median / max) |",
    "|---|---|---|---|---|---|---|---|",
)


def table(rows: dict[str, dict[str, float]]) -> list[str]:
    return [*HEADER] + [
        f"| {name} | {m['success']:.3f} ({m['ci_lo']:.3f}–{m['ci_hi']:.3f}) | {m['time_to_stable_s']:.2f} | {m['force_rms_n']:.3f} | {m['peak_tendon_n']:.1f} "
        f"| {100 * m['range_frac']:.2f} % | {100 * m['scaled_frac']:.2f} % | {m['slip_mm']:.3f} / {m['slip_max_mm']:.3f} |"
        for name, m in rows.items()
    ]


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--policy", action="append", required=True, help="'scripted' or a training output directory")
    p.add_argument("--episodes", type=int, default=200, help="episodes per policy and condition set (default 200)")
    p.add_argument("--seed", type=int, default=900_000, help="first episode seed (default 900000)")
    p.add_argument("--n-envs", type=int, default=8, help="native vector envs per policy (results do not depend on it)")
    p.add_argument("--out", type=Path, default=Path("results"))
    a = p.parse_args(argv)
    if a.episodes < 1:
        p.error("--episodes must be at least 1")
    import torch
    from tqdm import tqdm

    torch.set_num_threads(1)  # one intra-op thread: the same floating-point sums on every machine
    a.out.mkdir(parents=True, exist_ok=True)
    policies = [Policy(s) for s in a.policy]
    seeds = list(range(a.seed, a.seed + a.episodes))
    sets = {"randomised": {}, "nominal": tendon_env.nominal_conditions()}
    results: dict[str, dict[str, list[Episode]]] = {k: {} for k in sets}
    with tqdm(total=len(sets) * len(policies) * a.episodes, desc="episodes") as bar:
        for cond, kwargs in sets.items():
            for pol in policies:
                results[cond][pol.name] = run_policy(pol, seeds, a.n_envs, bar, kwargs)
    rows = {cond: {name: metrics(eps) for name, eps in res.items()} for cond, res in results.items()}
    plots(results["randomised"], a.out)
    animation(policies, seeds[0], a.out)
    cfg = default_config()
    ranges = {"object_size_m": cfg["object_size_range_m"], "object_mass_kg": cfg["object_mass_range_kg"], "object_friction": cfg["object_friction_range"],
              "object_offset_m": cfg["object_offset_range_m"], "target_force_n": cfg["target_force_range_n"], "tendon_stiffness_scale": cfg["tendon_stiffness_scale_range"]}
    command = f"python training/benchmark.py {' '.join('--policy ' + s for s in a.policy)} --episodes {a.episodes} --seed {a.seed}"
    nom = sets["nominal"]
    nominal = (f"object half-extent {1e3 * nom['object_size_range_m'][0]:g} mm, mass {1e3 * nom['object_mass_range_kg'][0]:g} g, "
               f"friction {nom['object_friction_range'][0]:g}, start offset {1e3 * nom['object_offset_range_m'][0]:g} mm, "
               f"tendon stiffness ×{nom['tendon_stiffness_scale_range'][0]:g}")
    lines = [
        "# Pinch-v1 benchmark", "",
        f"Generated by `{command}`. Every policy runs the same episodes (seeds {seeds[0]}–{seeds[-1]}, disjoint from the "
        "training seeds 0… and the evaluation seeds 100000…). Success: the object held (slip < 5 mm) with the grip force "
        "within ±20 % of the target over the last second of the 5 s episode.", "",
        f"## Held-out randomised episodes ({a.episodes})", "",
        f"Pinch-v1's default randomisation: {describe(ranges)}.", "",
        *table(rows["randomised"]), "",
        f"## Nominal conditions ({a.episodes}, randomisation off)", "",
        f"`tendon_env.nominal_conditions()`: {nominal}; the target grip force is still drawn from {span(ranges['target_force_n'], 1, 'N')}.", "",
        *table(rows["nominal"]), "",
        "![success vs target force](success_vs_target.png) ![success vs object size](success_vs_size.png)", "",
        "![traces](traces.png)", "",
        f"![one pinch per policy, seed {seeds[0]}: {', '.join(pol.name for pol in policies)}](pinch.gif)", "",
    ]
    (a.out / "benchmark.md").write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
