"""Train a pinch policy with stable-baselines3 on the native vector env.

    python training/train.py training/configs/ppo_pinch.yaml --out runs/ppo [--resume]

Config keys (YAML): ``algo`` (ppo | sac), ``seed``, ``n_envs``, ``num_threads``,
``total_timesteps``, ``env_kwargs`` (PinchEnv keyword arguments), ``normalize`` (VecNormalize
arguments), ``hyperparams`` (the SB3 algorithm's keyword arguments), ``eval`` (``every_steps``,
``episodes``, ``seed``: evaluation on a fixed seed set, the same every time), and
``checkpoint_every_steps`` and ``torch_threads`` (PyTorch's intra-op threads, default 1: the
network is small and the simulation's rayon pool wants the cores).

Writes into ``--out``: ``config.yaml`` (as run), ``model.zip`` + ``vecnormalize.pkl`` (final),
``best/`` (best evaluation: model, statistics and config, loadable by benchmark.py), ``checkpoints/`` (periodic, with VecNormalize statistics),
``eval.csv`` (steps, wall time, mean return, success rate), ``tb/`` (TensorBoard) and
``learning_curve.png``. ``--resume`` continues from the newest checkpoint.
"""

from __future__ import annotations

import argparse
import csv
import shutil
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch
import yaml
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.callbacks import BaseCallback, CallbackList, CheckpointCallback
from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

from tendon_env.sb3 import TendonVecEnv

ALGOS = {"ppo": PPO, "sac": SAC}
KEYS = {"algo", "seed", "n_envs", "num_threads", "total_timesteps", "env_kwargs", "normalize", "hyperparams", "eval", "checkpoint_every_steps", "torch_threads"}


EVAL_FIELDS = ["timesteps", "wall_s", "mean_return", "success_rate"]


def score(success: float, mean_return: float) -> float:
    """How evaluations rank for ``best/``: success first, the mean return breaks ties."""
    return success + 1e-3 * mean_return


def load_config(path: Path) -> dict[str, Any]:
    cfg = yaml.safe_load(path.read_text())
    unknown = set(cfg) - KEYS
    if unknown:
        raise SystemExit(f"{path}: unknown config keys {sorted(unknown)}; accepted: {sorted(KEYS)}")
    if cfg.get("algo") not in ALGOS:
        raise SystemExit(f"{path}: algo must be one of {sorted(ALGOS)}, got {cfg.get('algo')!r}")
    return cfg


def evaluate(model: Any, env: VecNormalize, episodes: int, seed: int) -> tuple[float, float]:
    """Mean return and success rate over ``episodes`` episodes on the fixed seed set.

    As SB3's ``evaluate_policy``: env i runs a fixed number of episodes (``episodes`` split
    evenly over the envs), so that short episodes (drops) are not over-represented by the envs
    that finish first. The seeds are ``seed, seed+1, …`` (env i starts at ``seed + i``).
    """
    n = env.num_envs
    targets = np.array([(episodes + i) // n for i in range(n)])  # sums to `episodes`
    env.seed(seed)
    obs = env.reset()
    returns: list[list[float]] = [[] for _ in range(n)]
    successes: list[list[bool]] = [[] for _ in range(n)]
    current = np.zeros(n)
    while any(len(r) < t for r, t in zip(returns, targets)):
        action, _ = model.predict(obs, deterministic=True)
        obs, reward, done, infos = env.step(action)
        current += env.get_original_reward()
        for i in np.flatnonzero(done):
            if len(returns[i]) < targets[i]:
                returns[i].append(current[i])
                successes[i].append(bool(infos[i].get("is_success", False)))
            current[i] = 0.0
    return float(np.mean(np.concatenate(returns))), float(np.mean(np.concatenate(successes)))


class FixedSeedEval(BaseCallback):
    """Evaluates on the same seed set every ``every`` steps; saves the best model; logs eval.csv."""

    def __init__(self, eval_env: VecNormalize, out: Path, every: int, episodes: int, seed: int, start_time: float, best: float = -np.inf) -> None:
        super().__init__()
        self.eval_env, self.out, self.every, self.episodes, self.seed = eval_env, out, every, episodes, seed
        self.next_at, self.best, self.start_time = every, best, start_time
        self.csv = out / "eval.csv"

    def _on_training_start(self) -> None:
        self.next_at = (self.num_timesteps // self.every + 1) * self.every  # also after --resume

    def _on_step(self) -> bool:
        if self.num_timesteps < self.next_at:
            return True
        self.next_at += self.every
        train_env = self.model.get_env()
        self.eval_env.obs_rms = train_env.obs_rms  # same normalisation as training
        mean, success = evaluate(self.model, self.eval_env, self.episodes, self.seed)
        wall = time.time() - self.start_time
        new = not self.csv.exists()
        with self.csv.open("a", newline="") as f:
            w = csv.writer(f)
            if new:
                w.writerow(EVAL_FIELDS)
            w.writerow([self.num_timesteps, round(wall, 1), round(mean, 3), round(success, 4)])
        self.logger.record("eval/mean_return", mean)
        self.logger.record("eval/success_rate", success)
        if score(success, mean) > self.best:
            self.best = score(success, mean)
            (self.out / "best").mkdir(exist_ok=True)
            self.model.save(self.out / "best" / "model.zip")
            train_env.save(str(self.out / "best" / "vecnormalize.pkl"))
            shutil.copy(self.out / "config.yaml", self.out / "best" / "config.yaml")
        return True


def plot_curve(out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if not (out / "eval.csv").exists():
        return
    with (out / "eval.csv").open() as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return
    steps = [int(r["timesteps"]) for r in rows]
    success = [float(r["success_rate"]) for r in rows]
    fig, ax = plt.subplots(1, 3, figsize=(12, 3.2))
    ax[0].plot(steps, success, marker="o")
    ax[0].set(xlabel="env steps", ylabel="success rate", ylim=(-0.02, 1.02), title="evaluation (fixed seeds)")
    ax[1].plot([float(r["wall_s"]) / 60 for r in rows], success, marker="o")
    ax[1].set(xlabel="wall time [min]", ylabel="success rate", ylim=(-0.02, 1.02))
    ax[2].plot(steps, [float(r["mean_return"]) for r in rows], marker="o", color="C1")
    ax[2].set(xlabel="env steps", ylabel="mean return")
    for i in (0, 2):
        ax[i].ticklabel_format(axis="x", style="sci", scilimits=(0, 0))
    for i in (0, 1):
        ax[i].axhline(0.9, color="grey", ls="--", lw=1)
    for a in ax:
        a.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "learning_curve.png", dpi=110)
    plt.close(fig)


def make_env(cfg: dict[str, Any], n_envs: int) -> VecMonitor:
    return VecMonitor(TendonVecEnv(n_envs, num_threads=cfg.get("num_threads", 0), **cfg.get("env_kwargs", {})))


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("config", type=Path)
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--resume", action="store_true")
    p.add_argument("--total-timesteps", type=int, default=None, help="override the config's total")
    a = p.parse_args(argv)
    cfg = load_config(a.config)
    if a.total_timesteps is not None:
        cfg["total_timesteps"] = a.total_timesteps
    a.out.mkdir(parents=True, exist_ok=True)
    (a.out / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    algo = ALGOS[cfg["algo"]]
    torch.set_num_threads(int(cfg.get("torch_threads", 1)))
    norm = cfg.get("normalize", {})
    ckpts = sorted((a.out / "checkpoints").glob("model_*_steps.zip"), key=lambda f: int(f.stem.split("_")[1]))
    env = make_env(cfg, cfg["n_envs"])
    if a.resume and ckpts:
        last = ckpts[-1]
        steps = last.stem.split("_")[1]
        env = VecNormalize.load(str(a.out / "checkpoints" / f"model_vecnormalize_{steps}_steps.pkl"), env)
        model = algo.load(last, env=env, device="cpu", tensorboard_log=str(a.out / "tb"))
        print(f"resuming from {last} ({steps} steps)")
    else:
        env = VecNormalize(env, **norm)
        env.seed(cfg["seed"])
        model = algo("MlpPolicy", env, seed=cfg["seed"], device="cpu", tensorboard_log=str(a.out / "tb"), verbose=0, **cfg.get("hyperparams", {}))
    ev = cfg.get("eval", {})
    eval_env = VecNormalize(make_env(cfg, min(16, ev.get("episodes", 32))), training=False, norm_reward=False, clip_obs=norm.get("clip_obs", 10.0))
    start = time.time()
    if a.resume and (a.out / "eval.csv").exists():
        # Keep the evaluations up to the checkpoint; the wall time continues from the last one.
        with (a.out / "eval.csv").open() as f:
            rows = [r for r in csv.DictReader(f) if int(r["timesteps"]) <= model.num_timesteps]
        with (a.out / "eval.csv").open("w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=EVAL_FIELDS)
            w.writeheader()
            w.writerows(rows)
        start -= float(rows[-1]["wall_s"]) if rows else 0.0
        best = max((score(float(r["success_rate"]), float(r["mean_return"])) for r in rows), default=-np.inf)
    else:
        best = -np.inf
    callbacks = CallbackList([
        FixedSeedEval(eval_env, a.out, ev.get("every_steps", 100_000), ev.get("episodes", 32), ev.get("seed", 100_000), start, best),
        CheckpointCallback(save_freq=max(1, cfg.get("checkpoint_every_steps", 200_000) // cfg["n_envs"]), save_path=str(a.out / "checkpoints"), name_prefix="model", save_vecnormalize=True),
    ])
    remaining = max(0, cfg["total_timesteps"] - model.num_timesteps)
    model.learn(total_timesteps=remaining, callback=callbacks, progress_bar=True, reset_num_timesteps=not a.resume, tb_log_name=cfg["algo"])
    wall = time.time() - start
    model.save(a.out / "model.zip")
    env.save(str(a.out / "vecnormalize.pkl"))
    plot_curve(a.out)
    print(f"trained {model.num_timesteps} steps in {wall:.0f} s ({model.num_timesteps / max(wall, 1e-9):.0f} steps/s); outputs in {a.out}")
    if not (a.out / "best").exists():
        shutil.copytree(a.out, a.out / "best", ignore=shutil.ignore_patterns("best", "checkpoints", "tb"))


if __name__ == "__main__":
    main()
