"""Train a pinch policy with stable-baselines3 on the native vector env.

    python training/train.py training/configs/ppo_pinch.yaml --out runs/ppo [--resume]

Config keys (YAML): ``algo`` (ppo | sac), ``seed``, ``n_envs``, ``num_threads``,
``total_timesteps``, ``env_kwargs`` (PinchEnv keyword arguments), ``normalize`` (VecNormalize
arguments), ``hyperparams`` (the SB3 algorithm's keyword arguments), ``eval`` (``every_steps``,
``episodes``, ``seed``: evaluation on a fixed seed set, the same every time), and
``checkpoint_every_steps``, ``torch_threads`` (PyTorch's intra-op threads, default 1: the
network is small and the simulation's rayon pool wants the cores) and ``residual`` (optional,
``{scale: s, during: all | hold, smoothing: β, obs_filter: α, deploy_smoothing: β'}``: the
policy learns a correction of at most ``s`` per action component on top of the scripted grasp,
in every phase or only while it holds, low-passed with β (β' when evaluated and deployed, if
given), from observations low-passed with α, seeing its last k observations with
``history: k``, on a base holding ``stiffness_n_per_m`` on an env with a stiffness action,
``tendon_env.residual``) and ``policy`` (``mlp``, SB3's ``MlpPolicy``, the
default; ``asymmetric``: :class:`tendon_env.asymmetric.AsymmetricActorCriticPolicy`, the critic
also reading the privileged block, PPO only, whose ``policy_kwargs.log_std_init`` may be one
value per action component; or ``privileged``: SB3's ``MultiInputPolicy``, actor
and critic reading it — a teacher or a ceiling, not deployable; both with the env in
``observation_mode="dict"``), and ``ensemble_seeds`` (a list of seeds instead of ``seed``: one
member trained per seed, deployed as the mean of their actions; ``training/ensemble.py``), and
``mix`` (``{tier: n, …}``: n of the ``n_envs`` training envs run that tier instead of
``env_kwargs``' own, with the same other options — a training mixture, e.g. ``hard`` with clean
``shapes`` episodes; the evaluation stays on ``env_kwargs``; :class:`tendon_env.sb3.ConcatVecEnv`).

Writes into ``--out``: ``config.yaml`` (as run), ``model.zip`` + ``vecnormalize.pkl`` (final),
``best/`` (best evaluation: model, statistics and config, loadable by benchmark.py),
``checkpoints/`` (periodic, with VecNormalize statistics), ``eval.csv`` (steps, wall time, mean
return, success rate), ``tb/`` (TensorBoard) and ``learning_curve.png``. ``--resume`` continues from
the newest checkpoint. Of an ensemble, ``--out`` holds one such directory per member and
``best/`` is the ensemble (``training/ensemble.py``); ``--jobs`` members train at once.
"""

from __future__ import annotations

import argparse
import csv
import shutil
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import torch
import yaml
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.callbacks import BaseCallback, CallbackList, CheckpointCallback
from stable_baselines3.common.vec_env import VecEnv, VecMonitor, VecNormalize

from tendon_env.asymmetric import AsymmetricActorCriticPolicy
from tendon_env.envs.pinch import TIERS
from tendon_env.residual import CONFIG_KEYS as RESIDUAL_KEYS
from tendon_env.residual import Residual, ResidualVecEnv, residual_kwargs
from tendon_env.sb3 import ConcatVecEnv, TendonVecEnv
from tendon_env.scripted import spec_of_env_kwargs

ALGOS = {"ppo": PPO, "sac": SAC}
KEYS = {
    "algo",
    "seed",
    "n_envs",
    "num_threads",
    "total_timesteps",
    "env_kwargs",
    "normalize",
    "hyperparams",
    "eval",
    "checkpoint_every_steps",
    "torch_threads",
    "residual",
    "policy",
    "ensemble_seeds",
    "mix",
}
#: The ``policy`` key's choices: SB3's policy of each.
POLICIES = {"mlp": "MlpPolicy", "asymmetric": AsymmetricActorCriticPolicy, "privileged": "MultiInputPolicy"}
#: The policies that read ``observation_mode="dict"`` (observation and privileged block).
DICT_POLICIES = ("asymmetric", "privileged")


Report = Callable[[int, float, float], None]
EVAL_FIELDS = ["timesteps", "wall_s", "mean_return", "success_rate"]


def score(success: float, mean_return: float) -> float:
    """How evaluations rank for ``best/``: success first, the mean return breaks ties."""
    return success + 1e-3 * mean_return


def log_eval(out: Path, timesteps: int, wall_s: float, mean_return: float, success: float) -> None:
    """Appends one evaluation to ``out/eval.csv`` (header on the first)."""
    csv_path = out / "eval.csv"
    new = not csv_path.exists()
    with csv_path.open("a", newline="") as f:
        w = csv.writer(f)
        if new:
            w.writerow(EVAL_FIELDS)
        w.writerow([timesteps, round(wall_s, 1), round(mean_return, 3), round(success, 4)])


def load_config(path: Path) -> dict[str, Any]:
    cfg = yaml.safe_load(path.read_text())
    unknown = set(cfg) - KEYS
    if unknown:
        raise SystemExit(f"{path}: unknown config keys {sorted(unknown)}; accepted: {sorted(KEYS)}")
    res = cfg.get("residual")
    if res is not None and not isinstance(res, dict):
        raise SystemExit(f"{path}: residual must be a mapping of {', '.join(map(repr, RESIDUAL_KEYS))}, got {res!r}")
    if res is not None:  # unknown keys and bad values, named by residual_kwargs and Residual
        for deploy in (False, True):
            try:
                Residual(spec_of_env_kwargs(cfg.get("env_kwargs")), **residual_kwargs(res, deploy))
            except ValueError as e:
                raise SystemExit(f"{path}: {'residual deploy_smoothing: ' if deploy else ''}{e}") from None
    seeds = cfg.get("ensemble_seeds")
    if seeds is not None:
        if "seed" in cfg:
            raise SystemExit(f"{path}: give seed or ensemble_seeds, not both")
        ok = isinstance(seeds, list) and seeds and all(type(k) is int and k >= 0 for k in seeds)
        if not ok or len(set(seeds)) != len(seeds):
            raise SystemExit(f"{path}: ensemble_seeds must be a list of distinct seeds (integers ≥ 0), got {seeds!r}")
    elif "seed" not in cfg:
        raise SystemExit(f"{path}: seed (or ensemble_seeds) is required")
    if cfg.get("algo") not in ALGOS:
        raise SystemExit(f"{path}: algo must be one of {sorted(ALGOS)}, got {cfg.get('algo')!r}")
    policy = cfg.get("policy", "mlp")
    if policy not in POLICIES:
        raise SystemExit(f"{path}: policy must be one of {sorted(POLICIES)}, got {policy!r}")
    if policy == "asymmetric" and cfg["algo"] != "ppo":
        raise SystemExit(f"{path}: policy asymmetric needs algo ppo (an actor–critic), got {cfg['algo']!r}")
    if policy in DICT_POLICIES and cfg.get("env_kwargs", {}).get("observation_mode", "dict") != "dict":
        raise SystemExit(f"{path}: policy {policy} reads observation_mode 'dict'; drop env_kwargs.observation_mode")
    log_std = cfg.get("hyperparams", {}).get("policy_kwargs", {}).get("log_std_init")
    if isinstance(log_std, list) and policy != "asymmetric":
        raise SystemExit(
            f"{path}: hyperparams.policy_kwargs.log_std_init: one value per action component needs "
            f"policy asymmetric (SB3's {POLICIES[policy]} takes one number), got {log_std!r}"
        )
    check_mix(path, cfg)
    return cfg


def check_mix(path: Path, cfg: dict[str, Any]) -> None:
    """``mix``: tiers → env counts (≥ 1 each) leaving at least one env on ``env_kwargs``' tier."""
    mix = cfg.get("mix")
    if mix is None:
        return
    ok = isinstance(mix, dict) and all(t in TIERS and type(n) is int and n >= 1 for t, n in mix.items())
    if not ok:
        raise SystemExit(f"{path}: mix must map tiers ({', '.join(TIERS)}) to env counts ≥ 1, got {mix!r}")
    if sum(mix.values()) >= cfg.get("n_envs", 1):
        raise SystemExit(f"{path}: mix takes {sum(mix.values())} envs of n_envs {cfg.get('n_envs', 1)}; leave one")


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

    def __init__(
        self,
        eval_env: VecNormalize,
        out: Path,
        every: int,
        episodes: int,
        seed: int,
        start_time: float,
        best: float = -np.inf,
        report: Report | None = None,
    ) -> None:
        super().__init__()
        self.eval_env, self.out, self.every, self.episodes, self.seed, self.report = (
            eval_env,
            out,
            every,
            episodes,
            seed,
            report,
        )
        self.next_at, self.best, self.start_time = every, best, start_time

    def _on_training_start(self) -> None:
        self.next_at = (self.num_timesteps // self.every + 1) * self.every  # also after --resume

    def _on_step(self) -> bool:
        if self.num_timesteps < self.next_at:
            return True
        self.next_at += self.every
        train_env = self.model.get_env()
        self.eval_env.obs_rms = train_env.obs_rms  # same normalisation as training
        mean, success = evaluate(self.model, self.eval_env, self.episodes, self.seed)
        log_eval(self.out, self.num_timesteps, time.time() - self.start_time, mean, success)
        self.logger.record("eval/mean_return", mean)
        self.logger.record("eval/success_rate", success)
        if self.report is not None:
            self.report(self.num_timesteps, success, mean)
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


def make_env(cfg: dict[str, Any], n_envs: int, deploy: bool = False) -> VecMonitor:
    """The training env (``deploy``: the evaluation env, with the residual's deployment filter)."""
    kwargs = dict(cfg.get("env_kwargs", {}))
    if cfg.get("policy") in DICT_POLICIES:  # the privileged block
        kwargs["observation_mode"] = "dict"
    mix = {} if deploy else cfg.get("mix") or {}  # the evaluation runs env_kwargs' own tier
    sizes = [(kwargs, n_envs - sum(mix.values()))] + [({**kwargs, "tier": t}, n) for t, n in mix.items()]
    parts = [TendonVecEnv(n, num_threads=cfg.get("num_threads", 0), **kw) for kw, n in sizes]
    env: VecEnv = parts[0] if len(parts) == 1 else ConcatVecEnv(parts)
    if cfg.get("residual") is not None:
        env = ResidualVecEnv(env, **residual_kwargs(cfg["residual"], deploy))
    return VecMonitor(env)


def make_callbacks(cfg: dict[str, Any], out: Path, start: float, best: float, report: Report | None) -> CallbackList:
    """The fixed-seed evaluation (on its own env, behind the deployment filter) and the checkpoints."""
    ev, norm = cfg.get("eval", {}), cfg.get("normalize", {})
    eval_env = VecNormalize(
        make_env(cfg, min(16, ev.get("episodes", 32)), deploy=True),
        training=False,
        norm_reward=False,
        clip_obs=norm.get("clip_obs", 10.0),
    )
    evaluation = FixedSeedEval(
        eval_env,
        out,
        ev.get("every_steps", 100_000),
        ev.get("episodes", 32),
        ev.get("seed", 100_000),
        start,
        best,
        report,
    )
    checkpoints = CheckpointCallback(
        save_freq=max(1, cfg.get("checkpoint_every_steps", 200_000) // cfg["n_envs"]),
        save_path=str(out / "checkpoints"),
        name_prefix="model",
        save_vecnormalize=True,
    )
    return CallbackList([evaluation, checkpoints])


def resume_eval_log(out: Path, timesteps: int) -> tuple[float, float]:
    """Cuts ``out/eval.csv`` back to the evaluations up to ``timesteps`` (the checkpoint resumed
    from); returns the wall time reached there and the best score so far."""
    if not (out / "eval.csv").exists():
        return 0.0, -np.inf
    with (out / "eval.csv").open() as f:
        rows = [r for r in csv.DictReader(f) if int(r["timesteps"]) <= timesteps]
    with (out / "eval.csv").open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=EVAL_FIELDS)
        w.writeheader()
        w.writerows(rows)
    wall = float(rows[-1]["wall_s"]) if rows else 0.0
    return wall, max((score(float(r["success_rate"]), float(r["mean_return"])) for r in rows), default=-np.inf)


def train(
    cfg: dict[str, Any], out: Path, resume: bool = False, report: Report | None = None, progress_bar: bool = True
) -> Any:
    """Trains ``cfg`` (a loaded config) into ``out`` (see the module docstring) and returns the
    model. ``report(timesteps, success_rate, mean_return)`` is called after every evaluation
    (``training/sweep.py`` passes Ray Tune's)."""
    if "ensemble_seeds" in cfg:
        raise ValueError("a config with ensemble_seeds trains through ensemble.train_ensemble, one member per seed")
    out.mkdir(parents=True, exist_ok=True)
    (out / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    algo = ALGOS[cfg["algo"]]
    torch.set_num_threads(int(cfg.get("torch_threads", 1)))
    norm = cfg.get("normalize", {})
    ckpts = sorted((out / "checkpoints").glob("model_*_steps.zip"), key=lambda f: int(f.stem.split("_")[1]))
    env = make_env(cfg, cfg["n_envs"])
    if resume and ckpts:
        last = ckpts[-1]
        steps = last.stem.split("_")[1]
        env = VecNormalize.load(str(out / "checkpoints" / f"model_vecnormalize_{steps}_steps.pkl"), env)
        model = algo.load(last, env=env, device="cpu", tensorboard_log=str(out / "tb"))
        print(f"resuming from {last} ({steps} steps)")
    else:
        env = VecNormalize(env, **norm)
        env.seed(cfg["seed"])
        model = algo(
            POLICIES[cfg.get("policy", "mlp")],
            env,
            seed=cfg["seed"],
            device="cpu",
            tensorboard_log=str(out / "tb"),
            verbose=0,
            **cfg.get("hyperparams", {}),
        )
    # On resume, keep the evaluations up to the checkpoint; the wall time continues from the last one.
    wall0, best = resume_eval_log(out, model.num_timesteps) if resume else (0.0, -np.inf)
    start = time.time() - wall0
    callbacks = make_callbacks(cfg, out, start, best, report)
    remaining = max(0, cfg["total_timesteps"] - model.num_timesteps)
    model.learn(
        total_timesteps=remaining,
        callback=callbacks,
        progress_bar=progress_bar,
        reset_num_timesteps=not resume,
        tb_log_name=cfg["algo"],
    )
    wall = time.time() - start
    model.save(out / "model.zip")
    env.save(str(out / "vecnormalize.pkl"))
    plot_curve(out)
    print(
        f"trained {model.num_timesteps} steps in {wall:.0f} s "
        f"({model.num_timesteps / max(wall, 1e-9):.0f} steps/s); outputs in {out}"
    )
    if not (out / "best").exists():
        shutil.copytree(out, out / "best", ignore=shutil.ignore_patterns("best", "checkpoints", "tb"))
    return model


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("config", type=Path)
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--resume", action="store_true")
    p.add_argument("--total-timesteps", type=int, default=None, help="override the config's total")
    p.add_argument("--jobs", type=int, default=None, help="ensemble members trained at once (default: one per core)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar (an ensemble's members run so)")
    a = p.parse_args(argv)
    if a.jobs is not None and a.jobs < 1:
        p.error("--jobs must be at least 1")
    cfg = load_config(a.config)
    if a.total_timesteps is not None:
        cfg["total_timesteps"] = a.total_timesteps
    if "ensemble_seeds" in cfg:
        from ensemble import train_ensemble

        train_ensemble(cfg, a.out, jobs=a.jobs, resume=a.resume)
    else:
        train(cfg, a.out, resume=a.resume, progress_bar=not a.no_progress)


if __name__ == "__main__":
    main()
