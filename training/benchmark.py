"""Evaluate pinch policies on one held-out set of seeded, randomised Pinch-v1 episodes and write
a report with plots and an animation.

    python training/benchmark.py --policy scripted --policy runs/ppo/best --episodes 200 --out results [--ray [auto|ADDRESS]]

A policy is ``scripted`` (tendon_env.scripted.ScriptedPinch), a training output directory
holding ``model.zip``, ``vecnormalize.pkl`` and ``config.yaml`` (training/train.py), or an RLlib
policy exported by training/train_rllib.py (its ``best/`` or ``policy/``). Episode
seeds start at ``--seed`` (default 900000), disjoint from training (``seed`` + env index) and
evaluation (100000 + i) seeds. Each policy runs the set twice: with Pinch-v1's default
randomisation and under nominal conditions (``tendon_env.nominal_conditions()``: randomisation off).
Writes ``OUT/benchmark.md``, ``OUT/success_vs_target.png``, ``OUT/success_vs_size.png``,
``OUT/traces.png`` and ``OUT/pinch.gif``; the same arguments give the same report.

``--ray`` runs the episodes as Ray tasks (``pip install ".[ray]"``), ``--shard-size`` episodes
each, on Ray started in this process, on this machine's cluster (``auto``) or on the cluster at
``HOST:PORT``; the policy files travel with the tasks, so nodes need no shared filesystem. The
report is byte-identical to the local run: every episode depends only on its seed.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from dataclasses import asdict, dataclass, field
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
    """A named policy acting on raw Pinch-v1 observations of N envs.

    ``spec`` is ``scripted``, an SB3 training output (``train.py --out`` or its ``best/``) or an
    RLlib export (``train_rllib.py``'s ``best/`` or ``policy/``). The name in the report comes
    from ``spec``; the files are read from ``root`` (default ``spec``: a Ray task passes the
    copy it unpacked)."""

    def __init__(self, spec: str, root: Path | None = None) -> None:
        self.spec = spec
        if spec == "scripted":
            self.name, self._scripted, self._model = "scripted", ScriptedPinch(), None
            return
        run = Path(spec)
        root = run if root is None else root
        name = run.resolve().parent.name if run.name in ("best", "policy") else run.name
        self._scripted, self._norm = None, None
        from tendon_env import rllib

        if rllib.is_exported(root):
            self._model, self.name = rllib.RLlibPolicy(root), f"rllib:{name}"
            return
        import pickle

        from stable_baselines3 import PPO, SAC

        missing = [f for f in ("model.zip", "vecnormalize.pkl", "config.yaml") if not (root / f).is_file()]
        if missing:
            raise SystemExit(f"--policy {spec}: not a training output directory (missing {', '.join(missing)}); give 'scripted', "
                             "a train.py --out (or its best/) or a train_rllib.py export (its best/ or policy/)")
        algo = "sac" if "algo: sac" in (root / "config.yaml").read_text() else "ppo"
        self._model = (SAC if algo == "sac" else PPO).load(root / "model.zip", device="cpu")
        with open(root / "vecnormalize.pkl", "rb") as f:
            self._norm = pickle.load(f)
        self.name = f"{algo}:{name}"

    def act(self, obs: np.ndarray, state: Any, starts: np.ndarray) -> tuple[np.ndarray, Any]:
        if self._scripted is not None:
            return self._scripted.predict(obs, state, starts)
        action, _ = self._model.predict(obs if self._norm is None else self._norm.normalize_obs(obs), deterministic=True)
        return action, None


def run_policy(policy: Policy, seeds: list[int], n_envs: int, progress: Any, env_kwargs: dict[str, Any] | None = None, num_threads: int = 0) -> list[Episode]:
    """Runs every seed once on a native vector env of Pinch-v1 (default arguments unless
    ``env_kwargs``; ``num_threads`` rayon threads, 0 = all cores); returns per-episode traces."""
    env = tendon_env.make_vec(num_envs=n_envs, autoreset_mode="same_step", num_threads=num_threads, **(env_kwargs or {}))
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


class _NoProgress:
    def update(self, n: int) -> None:
        pass


def pack(spec: str) -> dict[str, bytes] | None:
    """The files a policy loads from (a Ray task on another node cannot read ours), or None."""
    if spec == "scripted":
        return None
    from tendon_env import rllib

    root = Path(spec)
    files = [f for f in root.rglob("*") if f.is_file()] if rllib.is_exported(root) else [root / n for n in ("model.zip", "vecnormalize.pkl", "config.yaml")]
    return {str(f.relative_to(root)): f.read_bytes() for f in sorted(files)}


def run_shard(spec: str, files: dict[str, bytes] | None, seeds: list[int], n_envs: int, env_kwargs: dict[str, Any]) -> list[dict[str, Any]]:
    """One Ray task: ``run_policy`` on a shard of the seeds, with the policy unpacked from
    ``files``; returns the episodes as dicts."""
    import tempfile

    import torch

    torch.set_num_threads(1)  # as the local run: the same floating-point sums
    with tempfile.TemporaryDirectory() as tmp:
        root = None
        if files is not None:
            root = Path(tmp)
            for rel, data in files.items():
                (root / rel).parent.mkdir(parents=True, exist_ok=True)
                (root / rel).write_bytes(data)
        policy = Policy(spec, root)
        # One simulation thread: the task has one CPU (episodes do not depend on the thread count).
        return [asdict(e) for e in run_policy(policy, seeds, n_envs, _NoProgress(), env_kwargs, num_threads=1)]


def run_on_ray(address: str | None, policies: list[Policy], sets: dict[str, dict[str, Any]], seeds: list[int], n_envs: int, shard_size: int,
               bar: Any) -> dict[str, dict[str, list[Episode]]]:
    """Every (condition set, policy) pair's seeds in shards of ``shard_size``, one Ray task each
    (retried by Ray if its worker dies); the same episodes as the local run, whatever the shards."""
    from ray_cluster import connect

    ray = connect(address)
    if __name__ != "__main__":  # imported (not run as a script): ship this module's code by value
        ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])
    task = ray.remote(num_cpus=1, max_retries=3)(run_shard)
    pending: dict[Any, tuple[str, str]] = {}
    for cond, kwargs in sets.items():
        for pol in policies:
            files = ray.put(pack(pol.spec))
            for k in range(0, len(seeds), shard_size):
                shard = seeds[k:k + shard_size]
                pending[task.remote(pol.spec, files, shard, min(n_envs, len(shard)), kwargs)] = (cond, pol.name)
    collected: dict[tuple[str, str], list[Episode]] = {key: [] for key in pending.values()}
    while pending:
        done, _ = ray.wait(list(pending), num_returns=1)
        for ref in done:
            eps = [Episode(**d) for d in ray.get(ref)]
            collected[pending.pop(ref)].extend(eps)
            bar.update(len(eps))
    return {cond: {pol.name: sorted(collected[(cond, pol.name)], key=lambda e: e.seed) for pol in policies} for cond in sets}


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
    p.add_argument("--ray", nargs="?", const="", default=None, metavar="auto|ADDRESS",
                   help="run the episodes as Ray tasks: alone, on Ray started here; 'auto', on this machine's cluster; HOST:PORT, on that cluster's head")
    p.add_argument("--shard-size", type=int, default=25, help="episodes per Ray task (default 25; the report does not depend on it)")
    a = p.parse_args(argv)
    if a.episodes < 1:
        p.error("--episodes must be at least 1")
    if a.n_envs < 1:
        p.error("--n-envs must be at least 1")
    if a.shard_size < 1:
        p.error("--shard-size must be at least 1")
    import torch
    from tqdm import tqdm

    torch.set_num_threads(1)  # one intra-op thread: the same floating-point sums on every machine
    a.out.mkdir(parents=True, exist_ok=True)
    policies = [Policy(s) for s in a.policy]
    seeds = list(range(a.seed, a.seed + a.episodes))
    sets = {"randomised": {}, "nominal": tendon_env.nominal_conditions()}
    results: dict[str, dict[str, list[Episode]]] = {k: {} for k in sets}
    total = len(sets) * len(policies) * a.episodes
    t0 = time.perf_counter()
    with tqdm(total=total, desc="episodes") as bar:
        if a.ray is not None:
            results = run_on_ray(a.ray or None, policies, sets, seeds, a.n_envs, a.shard_size, bar)
        else:
            for cond, kwargs in sets.items():
                for pol in policies:
                    results[cond][pol.name] = run_policy(pol, seeds, a.n_envs, bar, kwargs)
    wall = time.perf_counter() - t0
    print(f"{total} episodes in {wall:.1f} s ({total / wall:.2f} episodes/s)", file=sys.stderr)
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
