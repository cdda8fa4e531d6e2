"""Train a pinch policy with RLlib PPO (new API stack), on this machine or a Ray cluster.

    python training/train_rllib.py training/configs/rllib_ppo_pinch.yaml --out runs/rllib [--address ADDRESS] [--resume]

Needs ``pip install ".[ray]"``. Without ``--address`` Ray starts in this process with the
machine's CPUs; ``--address auto`` joins the cluster running on this machine, ``HOST:PORT`` a
remote one. The driver holds the learner (``num_learners: 0``: one CPU process is the fastest
learner for a 2×256 MLP); ``num_env_runners`` EnvRunner actors (one CPU each) each hold one native
:class:`~tendon_env.PinchVectorEnv` of ``num_envs_per_env_runner`` envs.

Config keys (YAML): ``seed``; ``num_env_runners``, ``num_envs_per_env_runner``, ``num_threads``
(rayon threads per EnvRunner's vector env; 1 = the runner's CPU); ``total_timesteps``;
``env_kwargs`` (PinchEnv keyword arguments); ``observation_filter`` (RLlib's MeanStdFilter on the
observations, default true); ``normalize_reward`` (``{gamma: γ}``: rewards scaled by the running
std of the discounted return, as SB3's VecNormalize; default off); ``training``
(``PPOConfig.training`` arguments); ``model`` (``DefaultModelConfig`` fields, plus
``log_std_init`` and ``orthogonal_init`` of :class:`tendon_env.rllib_module.SB3InitPPOModule`,
which is used when either is set); ``eval`` (``every_steps``, ``episodes``, ``seed``: the same
fixed-seed evaluation as ``train.py``, by the same function); ``checkpoint_every_iterations``;
``torch_threads``.

Writes into ``--out``: ``config.yaml``; ``checkpoints/iter_NNNNNN`` (RLlib checkpoints, the newest
resumed by ``--resume``); ``policy/`` (the policy at the last evaluation) and ``best/`` (the best
evaluation), both exported by :func:`tendon_env.rllib.export` and loadable by
``benchmark.py --policy``; ``eval.csv``, ``learning_curve.png`` (as ``train.py``) and ``tb/``
(TensorBoard: every numeric training result).
"""

from __future__ import annotations

import argparse
import dataclasses
import shutil
import sys
import time
from pathlib import Path
from typing import Any

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
from ray_cluster import connect  # noqa: E402
from train import evaluate, log_eval, plot_curve, resume_eval_log, score  # noqa: E402

KEYS = {
    "seed",
    "num_env_runners",
    "num_envs_per_env_runner",
    "num_threads",
    "total_timesteps",
    "env_kwargs",
    "observation_filter",
    "normalize_reward",
    "training",
    "model",
    "eval",
    "checkpoint_every_iterations",
    "torch_threads",
}


def load_config(path: Path) -> dict[str, Any]:
    cfg = yaml.safe_load(path.read_text())
    unknown = set(cfg) - KEYS
    if unknown:
        raise SystemExit(f"{path}: unknown config keys {sorted(unknown)}; accepted: {sorted(KEYS)}")
    for key in ("num_env_runners", "num_envs_per_env_runner", "total_timesteps"):
        if not isinstance(cfg.get(key), int) or cfg[key] < (0 if key == "num_env_runners" else 1):
            raise SystemExit(f"{path}: {key} must be a positive integer, got {cfg.get(key)!r}")
    return cfg


def build(cfg: dict[str, Any]) -> Any:
    """The RLlib PPOConfig of ``cfg``."""
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.connectors.env_to_module.mean_std_filter import MeanStdFilter

    from tendon_env.rllib import NORMALIZE_REWARD, register

    use_filter = cfg.get("observation_filter", True)
    env_config = {"num_threads": cfg.get("num_threads", 1), **cfg.get("env_kwargs", {})}
    if cfg.get("normalize_reward"):
        env_config[NORMALIZE_REWARD] = float(cfg["normalize_reward"]["gamma"])
    return (
        PPOConfig()
        .environment(env=register(), env_config=env_config)
        .env_runners(
            num_env_runners=cfg["num_env_runners"],
            num_envs_per_env_runner=cfg["num_envs_per_env_runner"],
            gym_env_vectorize_mode="vector_entry_point",
            env_to_module_connector=(lambda env, spaces, device: MeanStdFilter()) if use_filter else None,
        )
        .learners(num_learners=0)
        .training(**cfg.get("training", {}))
        .rl_module(**module_args(cfg.get("model", {})))
        .debugging(seed=cfg["seed"])
    )


def module_args(model: dict[str, Any]) -> dict[str, Any]:
    """``AlgorithmConfig.rl_module`` arguments for the config's ``model``: RLlib's default PPO
    module, or :class:`~tendon_env.rllib_module.SB3InitPPOModule` when an initialisation key is set."""
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig
    from ray.rllib.core.rl_module.rl_module import RLModuleSpec

    from tendon_env.rllib_module import EXTRA_KEYS, SB3InitPPOModule

    fields = DefaultModelConfig(**{k: v for k, v in model.items() if k not in EXTRA_KEYS})
    extra = {k: model[k] for k in EXTRA_KEYS if k in model}
    if not extra:
        return {"model_config": fields}
    config = {**dataclasses.asdict(fields), **extra}
    return {"rl_module_spec": RLModuleSpec(module_class=SB3InitPPOModule, model_config=config)}


def steps_of(result: dict[str, Any]) -> int:
    return int(result["env_runners"]["num_env_steps_sampled_lifetime"])


def scalars(result: dict[str, Any], prefix: str = "") -> dict[str, float]:
    """The numeric leaves of a training result, as TensorBoard tags."""
    out: dict[str, float] = {}
    for k, v in result.items():
        if isinstance(v, dict):
            out |= scalars(v, f"{prefix}{k}/")
        elif isinstance(v, (int, float)) and not isinstance(v, bool):
            out[f"{prefix}{k}"] = float(v)
    return out


def evaluate_export(cfg: dict[str, Any], policy_dir: Path) -> tuple[float, float]:
    """``train.py``'s fixed-seed evaluation of an exported policy: mean return and success rate."""
    from stable_baselines3.common.vec_env import VecNormalize
    from train import make_env

    from tendon_env.rllib import RLlibPolicy

    ev = cfg.get("eval", {})
    env = VecNormalize(
        make_env({"num_threads": 1, "env_kwargs": cfg.get("env_kwargs", {})}, min(16, ev.get("episodes", 32))),
        training=False,
        norm_obs=False,
        norm_reward=False,
    )
    try:
        return evaluate(RLlibPolicy(policy_dir), env, ev.get("episodes", 32), ev.get("seed", 100_000))
    finally:
        env.close()


def train(cfg: dict[str, Any], out: Path, resume: bool = False) -> None:
    import torch
    from torch.utils.tensorboard import SummaryWriter
    from tqdm import tqdm

    from tendon_env.rllib import export

    torch.set_num_threads(int(cfg.get("torch_threads", 1)))
    out.mkdir(parents=True, exist_ok=True)
    (out / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    algo = build(cfg).build_algo()
    ckpts = sorted((out / "checkpoints").glob("iter_*"))
    timesteps = 0
    if resume and ckpts:
        algo.restore_from_path(str(ckpts[-1].resolve()))
        timesteps = int(algo.metrics.peek(("env_runners", "num_env_steps_sampled_lifetime"), default=0))
        print(f"resuming from {ckpts[-1]} (iteration {algo.iteration}, {timesteps} steps)")
    wall0, best = resume_eval_log(out, timesteps) if resume else (0.0, float("-inf"))
    start = time.time() - wall0
    ev = cfg.get("eval", {})
    every, k_ckpt = ev.get("every_steps", 100_000), cfg.get("checkpoint_every_iterations", 10)
    next_eval = (timesteps // every + 1) * every
    tb = SummaryWriter(str(out / "tb"))
    with tqdm(total=cfg["total_timesteps"], initial=timesteps, unit="step", desc="rllib ppo") as bar:
        while timesteps < cfg["total_timesteps"]:
            result = algo.train()
            now = steps_of(result)
            bar.update(now - timesteps)
            timesteps = now
            for tag, v in scalars(result).items():
                tb.add_scalar(tag, v, timesteps)
            done = timesteps >= cfg["total_timesteps"]
            if algo.iteration % k_ckpt == 0 or done:
                algo.save_to_path(str((out / "checkpoints" / f"iter_{algo.iteration:06d}").resolve()))
            if timesteps >= next_eval or done:
                next_eval = (timesteps // every + 1) * every
                export(algo, out / "policy", cfg)
                mean, success = evaluate_export(cfg, out / "policy")
                log_eval(out, timesteps, time.time() - start, mean, success)
                tb.add_scalar("eval/success_rate", success, timesteps)
                tb.add_scalar("eval/mean_return", mean, timesteps)
                bar.set_postfix(success=f"{success:.3f}")
                if score(success, mean) > best:
                    best = score(success, mean)
                    shutil.rmtree(out / "best", ignore_errors=True)
                    shutil.copytree(out / "policy", out / "best")
    tb.close()
    algo.stop()
    plot_curve(out)
    wall = time.time() - start
    print(f"trained {timesteps} steps in {wall:.0f} s ({timesteps / max(wall, 1e-9):.0f} steps/s); outputs in {out}")


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("config", type=Path)
    p.add_argument("--out", type=Path, required=True)
    p.add_argument(
        "--address", default=None, help="Ray cluster: 'auto' or HOST:PORT (default: start Ray in this process)"
    )
    p.add_argument("--resume", action="store_true", help="continue from the newest checkpoint in --out")
    p.add_argument("--total-timesteps", type=int, default=None, help="override the config's total")
    a = p.parse_args(argv)
    cfg = load_config(a.config)
    if a.total_timesteps is not None:
        cfg["total_timesteps"] = a.total_timesteps
    connect(a.address)
    train(cfg, a.out, a.resume)


if __name__ == "__main__":
    main()
