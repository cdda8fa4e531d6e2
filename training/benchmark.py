"""Evaluate pinch policies on the graded benchmark tiers of Pinch-v1 and write a report with
plots and an animation per tier.

    python training/benchmark.py --policy scripted --policy runs/ppo/best --episodes 200 --out results [--tier hard ...] [--ray [auto|ADDRESS]]

A policy is ``scripted`` (tendon_env.scripted.ScriptedPinch), ``random`` (uniform actions, seeded
per episode: the floor), a training output directory holding ``model.zip``, ``vecnormalize.pkl``
and ``config.yaml`` (training/train.py), or an RLlib policy exported by training/train_rllib.py
(its ``best/`` or ``policy/``). The random policy always runs (``--no-random`` leaves it out).
Every policy runs ``--episodes`` episodes on every tier (``--tier``, repeatable; default all of
``tendon_env.envs.pinch.TIERS``), with the same seeds on every tier, starting at ``--seed``
(default 900000): disjoint from training (``seed`` + env index) and evaluation (100000 + i) seeds.

Writes ``OUT/benchmark.md`` (success by tier with 95 % Wilson intervals, then per tier: time to a
stable grasp, grip-force RMS error against the target the observation shows, slip, peak tendon
force, tendon-range and torque-scaling ticks), ``OUT/episodes.csv`` (one row per episode: its
drawn conditions and results), ``OUT/success_vs_conditions.png`` (success against each varied
condition, on the tier that varies it), ``OUT/traces.png`` and ``OUT/pinch_<tier>.gif`` (one
episode per policy, side by side); ``--no-media`` writes only the report and the CSV. The same
arguments give the same files.

``--ray`` runs the episodes as Ray tasks (``pip install ".[ray]"``), ``--shard-size`` episodes
each, on Ray started in this process, on this machine's cluster (``auto``) or on the cluster at
``HOST:PORT``; the policy files travel with the tasks, so nodes need no shared filesystem. The
report is byte-identical to the local run: every episode depends only on its tier and seed.
"""

from __future__ import annotations

import argparse
import csv
import io
import math
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import tendon_env
from tendon_env.envs.pinch import TIER_IDS, TIERS, default_config
from tendon_env.scripted import ScriptedPinch

DT_S = 0.02
HOLD_FROM_S = float(default_config()["support_withdraw_time_s"])


@dataclass
class Episode:
    """One episode: where it ran, what it drew, how it went (traces per policy step)."""

    tier: str
    seed: int
    conditions: dict[str, float | str] = field(default_factory=dict)
    success: bool = False
    fell: bool = False
    force: list[float] = field(default_factory=list)
    target: list[float] = field(default_factory=list)
    tip_z: list[float] = field(default_factory=list)
    ok: list[bool] = field(default_factory=list)
    peak_tendon_force_n: float = 0.0
    range_ticks: int = 0
    scaled_ticks: int = 0
    ticks: int = 0
    slip_m: float = 0.0


def drawn_conditions(info: dict[str, Any]) -> dict[str, float | str]:
    """The conditions an episode drew (from its reset info), flat, for plots and the CSV."""
    ep, c = info["scene"], info["conditions"]
    o, plant = ep["object"], ep["plant_error"]
    radii = np.asarray(plant["routing_radii_scale"], float)
    return {
        "shape": o["shape"],
        "size_mm": 1e3 * o["size_m"],
        "mass_g": 1e3 * o["mass_kg"],
        "friction": o["friction"],
        "yaw_rad": o["yaw_rad"],
        "target_n": float(info["target_force_n"]),
        "force_changes": len(c["force_profile"]),
        "impulse_ns": c["impulse_ns"] if c["impulses"] else 0.0,
        "pull_n": c["pull_n"] if c["pulls"] else 0.0,
        "noise_scale": c["noise_scale"],
        "latency_steps": c["obs_latency_steps"] + c["action_latency_steps"],
        "pad_friction": ep["thumb_pad"]["friction"],
        "plant_radii_error": float(np.max(np.abs(radii - 1.0))),
        "plant_stiffness_scale": plant["tendon_stiffness_scale"],
        "plant_pretension_scale": plant["pretension_scale"],
    }


class Policy:
    """A named policy acting on raw Pinch-v1 observations of N envs.

    ``spec`` is ``scripted``, ``random``, an SB3 training output (``train.py --out`` or its
    ``best/``) or an RLlib export (``train_rllib.py``'s ``best/`` or ``policy/``). The name in the
    report comes from ``spec``; the files are read from ``root`` (default ``spec``: a Ray task
    passes the copy it unpacked)."""

    def __init__(self, spec: str, root: Path | None = None) -> None:
        self.spec = spec
        self._scripted, self._model, self._norm, self._random = None, None, None, False
        self._residual: Any = None  # tendon_env.residual.Residual of a residual policy
        if spec == "scripted":
            self.name, self._scripted = "scripted", ScriptedPinch()
            return
        if spec == "random":
            self.name, self._random = "random", True
            return
        run = Path(spec)
        root = run if root is None else root
        name = run.resolve().parent.name if run.name in ("best", "policy") else run.name
        from tendon_env import rllib

        if rllib.is_exported(root):
            self._model, self.name = rllib.RLlibPolicy(root), f"rllib:{name}"
            return
        import pickle

        import yaml
        from stable_baselines3 import PPO, SAC

        missing = [f for f in ("model.zip", "vecnormalize.pkl", "config.yaml") if not (root / f).is_file()]
        if missing:
            raise SystemExit(
                f"--policy {spec}: not a training output directory (missing {', '.join(missing)}); give 'scripted', 'random', "
                "a train.py --out (or its best/) or a train_rllib.py export (its best/ or policy/)"
            )
        cfg = yaml.safe_load((root / "config.yaml").read_text())
        algo = cfg.get("algo", "ppo")
        self._model = (SAC if algo == "sac" else PPO).load(root / "model.zip", device="cpu")
        with open(root / "vecnormalize.pkl", "rb") as f:
            self._norm = pickle.load(f)
        if cfg.get("residual") is not None:  # a correction on top of the scripted grasp
            from tendon_env.residual import Residual, residual_kwargs

            self._residual = Residual(**residual_kwargs(cfg["residual"], deploy=True))
            algo = f"{algo}+scripted"
        self.name = f"{algo}:{name}"

    def act(self, obs: np.ndarray, state: Any, starts: np.ndarray, seeds: np.ndarray) -> tuple[np.ndarray, Any]:
        """Actions for N envs; ``starts`` marks envs whose episode (of seed ``seeds[i]``) began."""
        if self._scripted is not None:
            return self._scripted.predict(obs, state, starts)
        if self._random:
            # One generator per env, reseeded from the episode's seed: the actions of an episode
            # do not depend on which env slot or shard runs it.
            rngs = state if state is not None else [np.random.default_rng(0) for _ in range(len(obs))]
            for i in np.flatnonzero(starts):
                rngs[i] = np.random.default_rng(int(seeds[i]))
            return np.stack([r.uniform(-1.0, 1.0, 6) for r in rngs]).astype(np.float32), rngs
        if self._residual is not None:
            aug, state = self._residual.observe(obs, state, starts)
            residual, _ = self._model.predict(self._norm.normalize_obs(aug), deterministic=True)
            return self._residual.act(residual, state), state
        action, _ = self._model.predict(
            obs if self._norm is None else self._norm.normalize_obs(obs), deterministic=True
        )
        return action, None


def run_policy(
    policy: Policy, seeds: list[int], n_envs: int, progress: Any, tier: str = "default", num_threads: int = 0
) -> list[Episode]:
    """Runs every seed once on a native vector env of the tier (``num_threads`` rayon threads,
    0 = all cores); returns per-episode traces. The policy always acts on a batch of ``n_envs``
    rows (padded when fewer seeds than envs): a network's floating-point sums depend on the
    batch size, so a shard of a Ray run gives the same episodes as the local run."""
    batch = n_envs
    n_envs = max(1, min(n_envs, len(seeds)))  # every env slot runs an episode
    env = tendon_env.make_vec(num_envs=n_envs, autoreset_mode="same_step", num_threads=num_threads, tier=tier)
    tol = float(env.config["force_tolerance"])
    todo = list(seeds)
    episodes: list[Episode] = []
    current: list[Episode | None] = [None] * n_envs
    obs = np.zeros((batch, *env.single_observation_space.shape), np.float32)
    tip_z = env.observation_layout["tip_position"].start + 2
    running = np.zeros(batch, np.int64)

    def start(i: int) -> None:
        seed = todo.pop(0)
        obs[i], info = env.reset_env(i, seed)  # the episode of `seed`
        current[i] = Episode(tier, seed, drawn_conditions(info))
        running[i] = seed

    active = np.zeros(batch, bool)
    for i in range(n_envs):
        if todo:
            start(i)
            active[i] = True
    state, starts = None, active.copy()
    while active.any():
        action, state = policy.act(obs, state, starts, running)
        action = np.where(active[:, None], action, 0.0).astype(np.float32)[:n_envs]
        obs[:n_envs], _, term, trunc, info = env.step(action)
        starts = np.zeros(batch, bool)
        done = term | trunc
        for i in np.flatnonzero(active):
            ep = current[i]
            src = info["final_info"] if done[i] else info
            f, target = float(src["grip_force_n"][i]), float(src["target_force_n"][i])
            ep.force.append(f)
            ep.target.append(target)
            ep.tip_z.append(float((info["final_obs"][i] if done[i] else obs[i])[tip_z]))
            ep.ok.append(bool(src["in_contact"][i]) and abs(f - target) <= tol * target)
            ep.peak_tendon_force_n = max(ep.peak_tendon_force_n, float(src["peak_tendon_force_n"][i]))
            ep.range_ticks += int(src["tendon_range_ticks"][i])
            ep.scaled_ticks += int(src["torque_scaled_ticks"][i])
            ep.ticks += 20
            if done[i]:
                ep.success, ep.fell, ep.slip_m = (
                    bool(src["is_success"][i]),
                    bool(src["object_fell"][i]),
                    float(src["slip_m"][i]),
                )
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
    if spec in ("scripted", "random"):
        return None
    from tendon_env import rllib

    root = Path(spec)
    files = (
        [f for f in root.rglob("*") if f.is_file()]
        if rllib.is_exported(root)
        else [root / n for n in ("model.zip", "vecnormalize.pkl", "config.yaml")]
    )
    return {str(f.relative_to(root)): f.read_bytes() for f in sorted(files)}


def run_shard(
    spec: str, files: dict[str, bytes] | None, seeds: list[int], n_envs: int, tier: str
) -> list[dict[str, Any]]:
    """One Ray task: ``run_policy`` on a shard of the seeds of one tier, with the policy unpacked
    from ``files``; returns the episodes as dicts."""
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
        return [asdict(e) for e in run_policy(policy, seeds, n_envs, _NoProgress(), tier, num_threads=1)]


def run_on_ray(
    address: str | None,
    policies: list[Policy],
    tiers: list[str],
    seeds: list[int],
    n_envs: int,
    shard_size: int,
    bar: Any,
) -> dict[str, dict[str, list[Episode]]]:
    """Every (tier, policy) pair's seeds in shards of ``shard_size``, one Ray task each (retried
    by Ray if its worker dies); the same episodes as the local run, whatever the shards."""
    from ray_cluster import connect

    ray = connect(address)
    if __name__ != "__main__":  # imported (not run as a script): ship this module's code by value
        ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])
    task = ray.remote(num_cpus=1, max_retries=3)(run_shard)
    pending: dict[Any, tuple[str, str]] = {}
    for tier in tiers:
        for pol in policies:
            files = ray.put(pack(pol.spec))
            for k in range(0, len(seeds), shard_size):
                shard = seeds[k : k + shard_size]
                pending[task.remote(pol.spec, files, shard, n_envs, tier)] = (tier, pol.name)
    collected: dict[tuple[str, str], list[Episode]] = {key: [] for key in pending.values()}
    while pending:
        done, _ = ray.wait(list(pending), num_returns=1)
        for ref in done:
            eps = [Episode(**d) for d in ray.get(ref)]
            collected[pending.pop(ref)].extend(eps)
            bar.update(len(eps))
    return {
        tier: {pol.name: sorted(collected[(tier, pol.name)], key=lambda e: e.seed) for pol in policies}
        for tier in tiers
    }


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95 % Wilson score interval of a success rate."""
    if n == 0:
        return (math.nan, math.nan)
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (c - h, c + h)


def time_to_stable(e: Episode) -> float:
    """Time from which the grip stays within the force band until the end [s] (nan: never)."""
    idx = next((t for t in range(len(e.ok)) if all(e.ok[t:])), None)
    return idx * DT_S if idx is not None and idx < len(e.ok) else math.nan


def force_rms(e: Episode) -> float:
    """RMS error of the grip force against the target shown at each step, over the hold [N]."""
    h0 = int(HOLD_FROM_S / DT_S)
    if len(e.force) <= h0:
        return math.nan
    return math.sqrt(float(np.mean((np.array(e.force[h0:]) - np.array(e.target[h0:])) ** 2)))


def metrics(eps: list[Episode]) -> dict[str, float]:
    k = sum(e.success for e in eps)
    lo, hi = wilson(k, len(eps))
    stable = [t for t in map(time_to_stable, eps) if not math.isnan(t)]
    rms = [r for r in map(force_rms, eps) if not math.isnan(r)]
    ticks = sum(e.ticks for e in eps)
    return {
        "episodes": len(eps),
        "success": k / len(eps),
        "ci_lo": lo,
        "ci_hi": hi,
        "time_to_stable_s": float(np.median(stable)) if stable else math.nan,
        "force_rms_n": float(np.median(rms)) if rms else math.nan,
        "peak_tendon_n": float(np.max([e.peak_tendon_force_n for e in eps])),
        "range_frac": sum(e.range_ticks for e in eps) / ticks,
        "scaled_frac": sum(e.scaled_ticks for e in eps) / ticks,
        "slip_mm": float(np.median([e.slip_m for e in eps])) * 1e3,
        "slip_max_mm": float(np.max([e.slip_m for e in eps])) * 1e3,
        "fell": sum(e.fell for e in eps) / len(eps),
    }


def _fmt(v: Any) -> str:
    if isinstance(v, bool):
        return str(int(v))
    if isinstance(v, float):
        return "nan" if math.isnan(v) else f"{v:.6g}"
    return str(v)


def episodes_csv(results: dict[str, dict[str, list[Episode]]]) -> str:
    """One row per (tier, policy, seed): the drawn conditions and the episode's results."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    first = next(e for res in results.values() for eps in res.values() for e in eps)
    cond_keys = list(first.conditions)
    w.writerow(
        [
            "tier",
            "policy",
            "seed",
            *cond_keys,
            "success",
            "fell",
            "steps",
            "time_to_stable_s",
            "force_rms_n",
            "slip_mm",
            "peak_tendon_force_n",
            "range_ticks",
            "scaled_ticks",
        ]
    )
    for tier, res in results.items():
        for name, eps in res.items():
            for e in eps:
                w.writerow(
                    [
                        tier,
                        name,
                        e.seed,
                        *(_fmt(e.conditions[k]) for k in cond_keys),
                        _fmt(e.success),
                        _fmt(e.fell),
                        len(e.force),
                        _fmt(time_to_stable(e)),
                        _fmt(force_rms(e)),
                        _fmt(1e3 * e.slip_m),
                        _fmt(e.peak_tendon_force_n),
                        e.range_ticks,
                        e.scaled_ticks,
                    ]
                )
    return buf.getvalue()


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


def success_curve(eps: list[Episode], key: str) -> tuple[list[Any], list[float], list[int]]:
    """Success rate per value (categorical or small integers) or per quantile bin of ``key``."""
    x = [e.conditions[key] for e in eps]
    s = np.array([e.success for e in eps], float)
    if isinstance(x[0], str) or len(set(x)) <= 6:
        values = sorted(set(x), key=str)
        groups = [[i for i, v in enumerate(x) if v == u] for u in values]
        return values, [float(s[g].mean()) for g in groups], [len(g) for g in groups]
    xa = np.asarray(x, float)
    edges = np.unique(np.quantile(xa, np.linspace(0, 1, 6)))
    mids, rates, counts = [], [], []
    for a, b in zip(edges[:-1], edges[1:]):
        m = (xa >= a) & ((xa < b) | (b == edges[-1]))
        if m.any():
            mids.append(float(xa[m].mean()))
            rates.append(float(s[m].mean()))
            counts.append(int(m.sum()))
    return mids, rates, counts


def plots(results: dict[str, dict[str, list[Episode]]], out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = [p for p in PANELS if p[0] in results]
    if panels:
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
    tier = "force_tracking" if "force_tracking" in results else next(iter(results))
    fig, ax = plt.subplots(2, 1, figsize=(6, 4.5), sharex=True)
    first = next(iter(results[tier].values()))[0]
    for name, eps in results[tier].items():
        e = eps[0]
        t = np.arange(1, len(e.force) + 1) * DT_S
        ax[0].plot(t, e.force, label=name)
        ax[1].plot(t, np.array(e.tip_z) * 1e3, label=name)
    ax[0].plot(np.arange(1, len(first.target) + 1) * DT_S, first.target, color="k", ls="--", lw=1, label="target")
    ax[0].axvline(HOLD_FROM_S, color="grey", ls=":", lw=1)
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
        env = tendon_env.make_vec(num_envs=1, render_mode="rgb_array", render_width=size, render_height=size, tier=tier)
        obs, _ = env.reset(seed=seed)
        state, starts, seq = None, np.ones(1, bool), []
        for t in range(250):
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
        draw.text((4, size - 13), f"{tier}  t = {3 * k * DT_S:.2f} s", fill=(20, 20, 20))
    joined[0].save(out / f"pinch_{tier}.gif", save_all=True, append_images=joined[1:], duration=60, loop=0)


HEADER = (
    "| policy | success (95 % CI) | dropped | time to stable grasp [s] (median) | grip-force RMS error, hold [N] (median) | peak tendon force [N] | ticks with tendon-range flag | ticks with torque scaling | slip [mm] (median / max) |",
    "|---|---|---|---|---|---|---|---|---|",
)


def table(rows: dict[str, dict[str, float]]) -> list[str]:
    return [*HEADER] + [
        f"| {name} | {m['success']:.3f} ({m['ci_lo']:.3f}–{m['ci_hi']:.3f}) | {m['fell']:.3f} | {m['time_to_stable_s']:.2f} | {m['force_rms_n']:.3f} | {m['peak_tendon_n']:.1f} "
        f"| {100 * m['range_frac']:.2f} % | {100 * m['scaled_frac']:.2f} % | {m['slip_mm']:.3f} / {m['slip_max_mm']:.3f} |"
        for name, m in rows.items()
    ]


def summary(rows: dict[str, dict[str, dict[str, float]]]) -> list[str]:
    """Success by tier (rows) and policy (columns), with the 95 % Wilson intervals."""
    names = list(next(iter(rows.values())))
    lines = ["| tier | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
    for tier, res in rows.items():
        lines.append(
            f"| `{tier}` | "
            + " | ".join(f"{m['success']:.3f} ({m['ci_lo']:.3f}–{m['ci_hi']:.3f})" for m in res.values())
            + " |"
        )
    return lines


def disjoint(lo_a: Any, hi_a: Any, lo_b: Any, hi_b: Any) -> Any:
    """Whether two intervals are disjoint: the benchmark's rule for telling two policies apart
    (elementwise on numpy arrays)."""
    return (lo_a > hi_b) | (lo_b > hi_a)


def separations(rows: dict[str, dict[str, dict[str, float]]]) -> list[str]:
    """Per tier, the pairs of grasps (random left out: it is the floor) whose 95 % intervals are
    disjoint, better one first: where the benchmark tells two policies apart."""
    lines = []
    for tier, res in rows.items():
        names = [n for n in res if n != "random"]
        pairs = [
            (a, b) if res[a]["success"] > res[b]["success"] else (b, a)
            for k, a in enumerate(names)
            for b in names[k + 1 :]
            if disjoint(res[a]["ci_lo"], res[a]["ci_hi"], res[b]["ci_lo"], res[b]["ci_hi"])
        ]
        if pairs:
            lines.append(f"- `{tier}`: " + "; ".join(f"{a} > {b}" for a, b in pairs))
    return lines or ["- none: on every tier the grasps' intervals overlap"]


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument(
        "--policy", action="append", required=True, help="'scripted', 'random' or a training output directory"
    )
    p.add_argument("--tier", action="append", choices=list(TIERS), help="a tier to run (repeatable; default: all)")
    p.add_argument("--episodes", type=int, default=200, help="episodes per policy and tier (default 200)")
    p.add_argument("--seed", type=int, default=900_000, help="first episode seed (default 900000)")
    p.add_argument("--n-envs", type=int, default=8, help="native vector envs per policy (results do not depend on it)")
    p.add_argument("--out", type=Path, default=Path("results"))
    p.add_argument("--no-random", action="store_true", help="leave out the random policy (the floor)")
    p.add_argument(
        "--no-media", action="store_true", help="write only benchmark.md and episodes.csv (no plots, no GIFs)"
    )
    p.add_argument(
        "--ray",
        nargs="?",
        const="",
        default=None,
        metavar="auto|ADDRESS",
        help="run the episodes as Ray tasks: alone, on Ray started here; 'auto', on this machine's cluster; HOST:PORT, on that cluster's head",
    )
    p.add_argument(
        "--shard-size",
        type=int,
        default=25,
        help="episodes per Ray task (default 25; the report does not depend on it)",
    )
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
    specs = ([] if a.no_random or "random" in a.policy else ["random"]) + a.policy
    policies = [Policy(s) for s in specs]
    tiers = [t for t in TIERS if t in (a.tier or TIERS)]
    seeds = list(range(a.seed, a.seed + a.episodes))
    results: dict[str, dict[str, list[Episode]]] = {t: {} for t in tiers}
    total = len(tiers) * len(policies) * a.episodes
    t0 = time.perf_counter()
    with tqdm(total=total, desc="episodes") as bar:
        if a.ray is not None:
            results = run_on_ray(a.ray or None, policies, tiers, seeds, a.n_envs, a.shard_size, bar)
        else:
            for tier in tiers:
                for pol in policies:
                    results[tier][pol.name] = run_policy(pol, seeds, a.n_envs, bar, tier)
    wall = time.perf_counter() - t0
    print(f"{total} episodes in {wall:.1f} s ({total / wall:.2f} episodes/s)", file=sys.stderr)
    rows = {tier: {name: metrics(eps) for name, eps in res.items()} for tier, res in results.items()}
    (a.out / "episodes.csv").write_text(episodes_csv(results))
    if not a.no_media:
        plots(results, a.out)
        for tier in tiers:
            animation(policies, tier, seeds[0], a.out)
    tier_flags = "" if a.tier is None else " " + " ".join(f"--tier {t}" for t in tiers)
    command = f"python training/benchmark.py {' '.join('--policy ' + s for s in a.policy)} --episodes {a.episodes} --seed {a.seed}{tier_flags}"
    lines = [
        "# Pinch-v1 benchmark: graded tiers",
        "",
        f"Generated by `{command}`. Every policy runs the same {a.episodes} episodes on every tier (seeds {seeds[0]}–{seeds[-1]}, "
        "disjoint from the training seeds 0… and the evaluation seeds 100000…). Success: the object held (slip < 5 mm) with the "
        "grip force within ±20 % of the target the observation shows over the last second of the 5 s episode. "
        "The tiers and their ranges: the README's tier table (`tendon_env.envs.pinch.tier_table()`). "
        "Every episode's drawn conditions and results: [`episodes.csv`](episodes.csv).",
        "",
        "## Success by tier (95 % Wilson interval)",
        "",
        *summary(rows),
        "",
        "Tiers that separate two grasps (disjoint 95 % intervals):",
        "",
        *separations(rows),
        "",
    ]
    if not a.no_media:
        lines += [
            "![success against each varied condition](success_vs_conditions.png)",
            "",
            "![traces](traces.png)",
            "",
        ]
    for tier in tiers:
        lines += [f"## `{tier}` — {TIERS[tier]} (`{TIER_IDS[tier]}`)", "", *table(rows[tier]), ""]
        if not a.no_media:
            lines += [
                f"![one episode per policy, {tier}, seed {seeds[0]}: {', '.join(pol.name for pol in policies)}](pinch_{tier}.gif)",
                "",
            ]
    (a.out / "benchmark.md").write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
