"""Teacher–student distillation (DAgger) of a privileged pinch teacher into a deployable student.

    python training/distill.py training/configs/dagger_pinch.yaml --out runs/dagger

The teacher is any privileged policy of the benchmark (``oracle``:
:class:`tendon_env.oracle.PrivilegedPinch`, or ``privileged:RUN``: a trained policy fed the true
observation). The student is the actor of an SB3 PPO residual policy with an asymmetric critic
(``train.py``'s ``policy: asymmetric`` and ``residual`` keys): it acts on the residual's
observation — the sensed observation, the scripted action and phase, ``history`` frames of them —
so it deploys where the teacher cannot; ``benchmark.py --policy`` takes its output unchanged
(PPO fine-tuning from it is not wired into ``train.py`` yet).

DAgger (Ross, Gordon and Bagnell, 2011): in iteration i the envs run for ``steps_per_iteration``
steps, each env at each step executing the teacher's action with probability βᵢ = β₀·decayⁱ and
the student's otherwise; every visited state is labelled with the teacher's action, expressed as
the residual r* = clip((a_teacher − a_scripted) / scale, −1, 1) (exact where the teacher is within
the residual's reach; ``scale: 2`` reaches every action); the student's action mean is fitted to
all labels so far by least squares. With ``smoothing`` 0 and ``during: all`` the executed
teacher residual reproduces the teacher's action (to float32 rounding of b + scale·r*).

Config keys (YAML): ``seed``, ``n_envs``, ``num_threads``, ``torch_threads``, ``env_kwargs``,
``residual`` (as train.py; ``smoothing`` must be 0), ``normalize`` (VecNormalize of the student's
observation), ``hyperparams`` (PPO's, for the student network and later fine-tuning), ``teacher``
(a benchmark policy spec), ``dagger`` (``iterations``, ``steps_per_iteration``, ``beta0``,
``beta_decay``, ``epochs``, ``batch_size``, ``learning_rate``), ``eval`` (``episodes``, ``seed``:
train.py's fixed-seed evaluation after every iteration).

Writes into ``--out``: ``config.yaml`` (a train.py config of the student: ``policy: asymmetric``),
``model.zip`` + ``vecnormalize.pkl``, ``best/`` (the best evaluation), ``eval.csv`` (iteration's
env steps, wall time, mean return, success rate) and ``dagger.csv`` (per iteration: β, labels so
far, the fit's final loss, the share of steps the teacher acted).
"""

from __future__ import annotations

import argparse
import csv
import shutil
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch
import yaml
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecNormalize
from tqdm import tqdm

sys.path.insert(0, str(Path(__file__).resolve().parent))

from train import evaluate, log_eval, make_env, score  # noqa: E402

from pinch_benchmark.policies import Policy  # noqa: E402
from tendon_env.asymmetric import AsymmetricActorCriticPolicy, actor_input  # noqa: E402

KEYS = {
    "seed",
    "n_envs",
    "num_threads",
    "torch_threads",
    "env_kwargs",
    "residual",
    "normalize",
    "hyperparams",
    "teacher",
    "dagger",
    "eval",
}
DAGGER = {"iterations", "steps_per_iteration", "beta0", "beta_decay", "epochs", "batch_size", "learning_rate"}


def load_config(path: Path) -> dict[str, Any]:
    """The config at ``path``, its keys checked (``SystemExit`` naming what is wrong)."""
    cfg = yaml.safe_load(path.read_text())
    unknown = set(cfg) - KEYS
    if unknown:
        raise SystemExit(f"{path}: unknown config keys {sorted(unknown)}; accepted: {sorted(KEYS)}")
    missing = DAGGER - set(cfg.get("dagger", {}))
    if missing or set(cfg.get("dagger", {})) - DAGGER:
        raise SystemExit(f"{path}: dagger needs exactly the keys {sorted(DAGGER)}")
    if cfg.get("residual", {}).get("smoothing", 0.0) != 0.0:
        raise SystemExit(f"{path}: residual smoothing must be 0 (labels are the residual of each step)")
    if not 0.0 <= cfg["dagger"]["beta0"] <= 1.0 or not 0.0 <= cfg["dagger"]["beta_decay"] <= 1.0:
        raise SystemExit(f"{path}: dagger beta0 and beta_decay must lie in [0, 1]")
    return cfg


def student_config(cfg: dict[str, Any]) -> dict[str, Any]:
    """The train.py config of the student (what benchmark.py and a fine-tuning run read)."""
    return {
        "algo": "ppo",
        "policy": "asymmetric",
        **{k: cfg[k] for k in ("seed", "n_envs", "num_threads", "torch_threads", "env_kwargs", "residual")},
        "normalize": cfg.get("normalize", {}),
        "hyperparams": cfg.get("hyperparams", {}),
        "eval": cfg.get("eval", {}),
        "total_timesteps": 0,
    }


def student_env(cfg: dict[str, Any], n_envs: int, deploy: bool = False) -> VecNormalize:
    """The student's env (``deploy``: the evaluation env, its statistics frozen): the residual
    env in dict mode, only the student's observation normalised (the teacher reads the block raw)."""
    norm = {**cfg.get("normalize", {}), "norm_reward": False}
    env = make_env(student_config(cfg), n_envs, deploy=deploy)
    return VecNormalize(env, training=not deploy, norm_obs_keys=["observation"], **norm)


def labels(teacher_action: np.ndarray, base_action: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """The residual that moves the scripted action onto the teacher's: r* (module docstring)."""
    return np.clip((teacher_action - base_action) / scale, -1.0, 1.0).astype(np.float32)


class Dagger:
    """The DAgger loop's state: envs, teacher, student and the aggregated data set."""

    def __init__(self, cfg: dict[str, Any]) -> None:
        self.cfg, self.d = cfg, cfg["dagger"]
        torch.manual_seed(cfg["seed"])
        torch.set_num_threads(int(cfg.get("torch_threads", 1)))
        self.rng = np.random.default_rng(cfg["seed"])
        scfg = student_config(cfg)
        self.env = student_env(cfg, cfg["n_envs"])
        self.env.seed(cfg["seed"])
        self.model = PPO(
            AsymmetricActorCriticPolicy, self.env, seed=cfg["seed"], device="cpu", verbose=0, **scfg["hyperparams"]
        )
        self.residual = self._residual_env().residual
        self.teacher = Policy(cfg["teacher"])
        if self.teacher.observation_mode != "dict":
            raise SystemExit(f"teacher {cfg['teacher']!r} is not privileged: give 'oracle' or 'privileged:RUN'")
        if self.teacher.privileged_network:  # it would read the student's augmented observation
            raise SystemExit(
                f"teacher {cfg['teacher']!r} (policy: privileged) is not supported yet: "
                "give 'oracle' or 'privileged:RUN'"
            )
        self.optimizer = torch.optim.Adam(self.model.policy.parameters(), lr=float(self.d["learning_rate"]))
        self.obs: list[np.ndarray] = []
        self.targets: list[np.ndarray] = []
        self.steps = 0
        # The rollout runs on across iterations (episodes are not cut at an iteration's end).
        self._last = self.env.reset()
        self._t_state: Any = None
        self._starts = np.ones(self.env.num_envs, bool)

    def _residual_env(self) -> Any:
        env = self.env.venv
        while not hasattr(env, "residual"):
            env = env.venv
        return env

    def collect(self, beta: float) -> float:
        """One iteration's rollout with mixing β; labels every state; returns the teacher's share."""
        n, res_env = self.env.num_envs, self._residual_env()
        seeds = np.zeros(n, np.int64)  # the teachers that take seeds are not privileged ones
        acted = 0
        for _ in range(int(self.d["steps_per_iteration"])):
            raw = self.env.get_original_obs()
            teacher_action, self._t_state = self.teacher.act(raw, self._t_state, self._starts, seeds)
            target = labels(teacher_action, res_env.base_action, self.residual.scale)
            student, _ = self.model.predict(self._last, deterministic=True)
            use_teacher = self.rng.random(n) < beta
            acted += int(use_teacher.sum())
            self.obs.append(np.asarray(raw["observation"], np.float32).copy())
            self.targets.append(target)
            self._last, _, self._starts, _ = self.env.step(np.where(use_teacher[:, None], target, student))
            self.steps += n
        return acted / (n * int(self.d["steps_per_iteration"]))

    def fit(self) -> float:
        """Least squares of the student's action mean on every label so far; the last epoch's loss."""
        x = np.concatenate(self.obs)
        y = torch.as_tensor(np.concatenate(self.targets))
        obs = {k: torch.as_tensor(v) for k, v in actor_input(x, self.env.observation_space).items()}
        obs["observation"] = torch.as_tensor(self.env.normalize_obs({"observation": x})["observation"])
        policy, bs = self.model.policy, int(self.d["batch_size"])
        gen = torch.Generator().manual_seed(int(self.cfg["seed"]) + len(x))
        loss_value = float("nan")
        for _ in range(int(self.d["epochs"])):
            total = 0.0
            for idx in torch.randperm(len(x), generator=gen).split(bs):
                feats = policy.extract_features({k: v[idx] for k, v in obs.items()})[0]  # the actor's view
                mean = policy.action_net(policy.mlp_extractor.forward_actor(feats))
                loss = torch.nn.functional.mse_loss(mean, y[idx])
                self.optimizer.zero_grad()
                loss.backward()
                self.optimizer.step()
                total += loss.item() * len(idx)
            loss_value = total / len(x)
        return loss_value


def run(cfg: dict[str, Any], out: Path) -> Dagger:
    """The DAgger loop of ``cfg`` into ``out`` (module docstring)."""
    out.mkdir(parents=True, exist_ok=True)
    (out / "config.yaml").write_text(yaml.safe_dump(student_config(cfg), sort_keys=False))
    loop, ev = Dagger(cfg), cfg.get("eval", {})
    eval_env = student_env(cfg, min(16, ev.get("episodes", 32)), deploy=True)
    start, best = time.time(), -np.inf
    with (out / "dagger.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["iteration", "beta", "labels", "fit_loss", "teacher_share"])
        for i in tqdm(range(int(loop.d["iterations"])), desc="dagger"):
            beta = float(loop.d["beta0"]) * float(loop.d["beta_decay"]) ** i
            share = loop.collect(beta)
            fit = loop.fit()
            w.writerow([i, round(beta, 6), sum(len(o) for o in loop.obs), round(fit, 6), round(share, 4)])
            f.flush()
            eval_env.obs_rms = loop.env.obs_rms
            mean_return, success = evaluate(loop.model, eval_env, ev.get("episodes", 32), ev.get("seed", 100_000))
            log_eval(out, loop.steps, time.time() - start, mean_return, success)
            if score(success, mean_return) > best:
                best = score(success, mean_return)
                _save(loop, out / "best", cfg)
    _save(loop, out, cfg)
    return loop


def _save(loop: Dagger, where: Path, cfg: dict[str, Any]) -> None:
    where.mkdir(parents=True, exist_ok=True)
    loop.model.save(where / "model.zip")
    loop.env.save(str(where / "vecnormalize.pkl"))
    if where.name == "best":
        shutil.copy(where.parent / "config.yaml", where / "config.yaml")


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("config", type=Path)
    p.add_argument("--out", type=Path, required=True)
    a = p.parse_args(argv)
    run(load_config(a.config), a.out)


if __name__ == "__main__":
    main()
