"""PPO in plain PyTorch on the native Pinch vector env, the way CleanRL's
``ppo_continuous_action.py`` trains (one file, Gymnasium's vector wrapper stack, no RL library).

    python examples/cleanrl_ppo.py --env-id tendon_env/Pinch-v1 --total-timesteps 1000000 --out runs/cleanrl_ppo

The env stack is CleanRL's: ``RecordEpisodeStatistics``, ``ClipAction``, ``NormalizeObservation``,
``TransformObservation`` (clip to ±10), ``NormalizeReward`` and ``TransformReward`` (clip to ±10),
here on ``gymnasium.make_vec(..., vectorization_mode="vector_entry_point")``: N envs stepped by one
Rust call, next-step autoreset. The hyperparameters default to ``training/configs/ppo_pinch.yaml``
(16 envs × 256 steps per rollout, minibatches of 1024, 10 epochs, separate 256-256 tanh networks,
initial σ = e^−1.5, gradient norm clipped at 0.5) and its task weights. Every
``--eval-every`` steps the policy's mean action runs ``--eval-episodes`` fixed episodes from seed
``--eval-seed`` (as ``training/train.py`` evaluates: env i of 16 starts at seed + i); the results go
to ``OUT/eval.csv`` (``timesteps``, ``wall_s``, ``mean_return``, ``success_rate``), the learning
curve to ``OUT/learning_curve.png`` (``python training/plot_curves.py OUT --out FILE`` compares runs).
Needs ``pip install ".[train]"`` (torch, matplotlib, tqdm).
"""

from __future__ import annotations

import argparse
import csv
import json
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from gymnasium.wrappers import vector as vw
from torch import nn
from torch.distributions.normal import Normal
from tqdm import tqdm

import tendon_env  # noqa: F401  (registers the environments)

#: ``training/configs/ppo_pinch.yaml``'s task weights: force tracking weighs 3×, saturation 1×,
#: objects down to 8.5 mm.
ENV_KWARGS: dict[str, Any] = {"w_force": 3.0, "w_saturation": 1.0, "object_size_range_m": [0.0085, 0.014]}


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add = p.add_argument
    add("--env-id", default="tendon_env/Pinch-v1")
    add("--env-kwargs", type=json.loads, default=ENV_KWARGS, help="PinchEnv keyword arguments as JSON")
    add("--seed", type=int, default=0)
    add("--total-timesteps", type=int, default=1_000_000)
    add("--num-envs", type=int, default=16)
    add("--num-steps", type=int, default=256, help="steps per env per rollout")
    add("--num-minibatches", type=int, default=4)
    add("--update-epochs", type=int, default=10)
    add("--learning-rate", type=float, default=3e-4)
    add(
        "--anneal-lr",
        action="store_true",
        help="decay the learning rate linearly to 0 (CleanRL's default; off as in SB3)",
    )
    add("--gamma", type=float, default=0.99)
    add("--gae-lambda", type=float, default=0.95)
    add("--clip-coef", type=float, default=0.2)
    add("--clip-vloss", action="store_true", help="clip the value loss as CleanRL does (off as in SB3)")
    add("--ent-coef", type=float, default=0.0)
    add("--vf-coef", type=float, default=0.5)
    add("--max-grad-norm", type=float, default=0.5)
    add("--log-std-init", type=float, default=-1.5)
    add("--hidden", type=int, default=256)
    add("--eval-every", type=int, default=200_000)
    add("--eval-episodes", type=int, default=160)
    add("--eval-seed", type=int, default=100_000)
    add("--torch-threads", type=int, default=1)
    add("--out", type=Path, default=Path("runs/cleanrl_ppo"))
    return p.parse_args(argv)


def make_envs(
    env_id: str, num_envs: int, env_kwargs: dict[str, Any], gamma: float, base: Callable[[Any], Any] | None = None
) -> Any:
    """CleanRL's wrapper stack on the native vector env (``base`` may wrap the raw env first)."""
    envs = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point", **env_kwargs)
    if base is not None:
        envs = base(envs)
    envs = vw.RecordEpisodeStatistics(envs)
    envs = vw.ClipAction(envs)
    envs = vw.NormalizeObservation(envs)
    envs = vw.TransformObservation(envs, lambda obs: np.clip(obs, -10, 10), envs.observation_space)
    envs = vw.NormalizeReward(envs, gamma=gamma)
    return vw.TransformReward(envs, lambda r: np.clip(r, -10, 10))


def layer_init(layer: nn.Linear, std: float = np.sqrt(2), bias: float = 0.0) -> nn.Linear:
    torch.nn.init.orthogonal_(layer.weight, std)
    torch.nn.init.constant_(layer.bias, bias)
    return layer


class Agent(nn.Module):
    """Separate actor and critic MLPs (tanh), a state-independent log σ."""

    def __init__(self, obs_dim: int, act_dim: int, hidden: int, log_std_init: float) -> None:
        super().__init__()

        def mlp(out: int, std: float) -> nn.Sequential:
            return nn.Sequential(
                layer_init(nn.Linear(obs_dim, hidden)),
                nn.Tanh(),
                layer_init(nn.Linear(hidden, hidden)),
                nn.Tanh(),
                layer_init(nn.Linear(hidden, out), std),
            )

        self.critic = mlp(1, 1.0)
        self.actor_mean = mlp(act_dim, 0.01)
        self.actor_logstd = nn.Parameter(torch.full((1, act_dim), log_std_init))

    def get_value(self, x: torch.Tensor) -> torch.Tensor:
        return self.critic(x)

    def get_action_and_value(self, x: torch.Tensor, action: torch.Tensor | None = None) -> tuple[torch.Tensor, ...]:
        mean = self.actor_mean(x)
        dist = Normal(mean, self.actor_logstd.expand_as(mean).exp())
        if action is None:
            action = dist.sample()
        return action, dist.log_prob(action).sum(1), dist.entropy().sum(1), self.critic(x)


def find_wrapper(envs: Any, kind: type) -> Any:
    while not isinstance(envs, kind):
        envs = envs.env
    return envs


def evaluate(agent: Agent, args: argparse.Namespace, obs_rms: Any) -> tuple[float, float]:
    """Mean return and success rate of the mean action on the fixed evaluation episodes, with the
    training's observation statistics frozen (``training/train.py``'s protocol)."""
    n = min(16, args.eval_episodes)
    envs = vw.NormalizeObservation(
        gym.make_vec(args.env_id, num_envs=n, vectorization_mode="vector_entry_point", **args.env_kwargs)
    )
    envs.obs_rms, envs.update_running_mean = obs_rms, False
    targets = np.array([(args.eval_episodes + i) // n for i in range(n)])  # episodes per env
    returns: list[list[float]] = [[] for _ in range(n)]
    successes: list[list[bool]] = [[] for _ in range(n)]
    current, resetting = np.zeros(n), np.zeros(n, bool)
    obs, _ = envs.reset(seed=args.eval_seed)
    while any(len(r) < t for r, t in zip(returns, targets)):
        with torch.no_grad():
            action = agent.actor_mean(torch.as_tensor(np.clip(obs, -10, 10), dtype=torch.float32)).numpy()
        obs, reward, term, trunc, info = envs.step(np.clip(action, -1, 1))
        current[~resetting] += reward[~resetting]
        done = (term | trunc) & ~resetting
        for i in np.flatnonzero(done):
            if len(returns[i]) < targets[i]:
                returns[i].append(current[i])
                successes[i].append(bool(info["is_success"][i]))
            current[i] = 0.0
        resetting = done
    envs.close()
    return float(np.mean(np.concatenate(returns))), float(np.mean(np.concatenate(successes)))


def ppo_update(
    agent: Agent, optimizer: torch.optim.Optimizer, batch: dict[str, torch.Tensor], args: argparse.Namespace
) -> None:
    """``update_epochs`` passes of clipped-surrogate minibatch updates over one rollout's real
    steps (``batch`` holds only those)."""
    size = batch["obs"].shape[0]
    for _ in range(args.update_epochs):
        for idx in torch.randperm(size).chunk(args.num_minibatches):
            _, logp, entropy, value = agent.get_action_and_value(batch["obs"][idx], batch["actions"][idx])
            ratio = (logp - batch["logprobs"][idx]).exp()
            adv = batch["advantages"][idx]
            adv = (adv - adv.mean()) / (adv.std() + 1e-8)
            pg_loss = torch.max(-adv * ratio, -adv * ratio.clamp(1 - args.clip_coef, 1 + args.clip_coef)).mean()
            value = value.view(-1)
            v_loss = (value - batch["returns"][idx]) ** 2
            if args.clip_vloss:
                clipped = batch["values"][idx] + (value - batch["values"][idx]).clamp(-args.clip_coef, args.clip_coef)
                v_loss = torch.max(v_loss, (clipped - batch["returns"][idx]) ** 2)
            loss = pg_loss - args.ent_coef * entropy.mean() + args.vf_coef * 0.5 * v_loss.mean()
            optimizer.zero_grad()
            loss.backward()
            nn.utils.clip_grad_norm_(agent.parameters(), args.max_grad_norm)
            optimizer.step()


def advantages(buf: dict[str, torch.Tensor], next_value: torch.Tensor, gamma: float, lam: float) -> torch.Tensor:
    """GAE(λ) over one rollout of a next-step-autoreset env. When step t ends an episode, the
    observation stored at t + 1 is that episode's final observation (the env resets one step
    later), so a time-limit cut bootstraps from V(final observation) and only a termination
    cuts it; the reset step t + 1 itself (action ignored, reward 0) is left out of the loss."""
    rewards, values, term, done = buf["rewards"], buf["values"], buf["terminated"], buf["done"]
    adv = torch.zeros_like(rewards)
    last = torch.zeros_like(next_value)
    for t in reversed(range(rewards.shape[0])):
        nxt = next_value if t == rewards.shape[0] - 1 else values[t + 1]
        delta = rewards[t] + gamma * (1.0 - term[t]) * nxt - values[t]
        adv[t] = last = delta + gamma * lam * (1.0 - done[t]) * last
    return adv


def collect(
    agent: Agent, envs: Any, buf: dict[str, torch.Tensor], obs: torch.Tensor, episodes: list[tuple[int, float, int]]
) -> torch.Tensor:
    """Fills ``buf`` with one rollout from ``obs``; appends the episodes RecordEpisodeStatistics
    recorded; returns the next observation."""
    for t in range(buf["rewards"].shape[0]):
        buf["obs"][t] = obs
        buf["reset_step"][t] = buf["done"][t - 1] if t > 0 else buf["done"][-1]  # done at the previous step
        with torch.no_grad():
            action, logp, _, value = agent.get_action_and_value(obs)
        buf["actions"][t], buf["logprobs"][t], buf["values"][t] = action, logp, value.flatten()
        o, reward, term, trunc, info = envs.step(action.numpy())
        obs = torch.as_tensor(o, dtype=torch.float32)
        buf["rewards"][t] = torch.as_tensor(reward, dtype=torch.float32)
        buf["terminated"][t], buf["done"][t] = (
            torch.as_tensor(term, dtype=torch.float32),
            torch.as_tensor(term | trunc, dtype=torch.float32),
        )
        if "episode" in info:
            episodes += [
                (int(i), float(info["episode"]["r"][i]), int(info["episode"]["l"][i]))
                for i in np.flatnonzero(info["_episode"])
            ]
    return obs


def train(args: argparse.Namespace, base: Callable[[Any], Any] | None = None) -> list[tuple[int, float, int]]:
    """Trains; returns every episode that RecordEpisodeStatistics recorded as (env, return, length)."""
    torch.manual_seed(args.seed)
    torch.set_num_threads(args.torch_threads)
    args.out.mkdir(parents=True, exist_ok=True)
    envs = make_envs(args.env_id, args.num_envs, args.env_kwargs, args.gamma, base)
    obs_dim, act_dim = envs.single_observation_space.shape[0], envs.single_action_space.shape[0]
    agent = Agent(obs_dim, act_dim, args.hidden, args.log_std_init)
    optimizer = torch.optim.Adam(agent.parameters(), lr=args.learning_rate, eps=1e-5)
    T, N = args.num_steps, args.num_envs
    shapes = {
        "obs": (obs_dim,),
        "actions": (act_dim,),
        "logprobs": (),
        "rewards": (),
        "values": (),
        "terminated": (),
        "done": (),
        "reset_step": (),
    }
    buf = {k: torch.zeros((T, N, *shape)) for k, shape in shapes.items()}
    obs = torch.as_tensor(envs.reset(seed=args.seed)[0], dtype=torch.float32)
    episodes: list[tuple[int, float, int]] = []
    updates, start, next_eval = args.total_timesteps // (T * N), time.time(), args.eval_every
    with tqdm(total=updates * T * N, unit="step", desc="cleanrl ppo") as bar:
        for update in range(updates):
            if args.anneal_lr:
                optimizer.param_groups[0]["lr"] = (1.0 - update / updates) * args.learning_rate
            obs = collect(agent, envs, buf, obs, episodes)
            with torch.no_grad():
                adv = advantages(buf, agent.get_value(obs).flatten(), args.gamma, args.gae_lambda)
            real = buf["reset_step"].reshape(-1) == 0
            batch = {
                k: buf[k].reshape(T * N, *buf[k].shape[2:])[real] for k in ("obs", "actions", "logprobs", "values")
            }
            ppo_update(
                agent,
                optimizer,
                {**batch, "advantages": adv.reshape(-1)[real], "returns": (adv + buf["values"]).reshape(-1)[real]},
                args,
            )
            bar.update(T * N)
            if bar.n >= next_eval or update == updates - 1:
                next_eval += args.eval_every
                mean, success = evaluate(agent, args, find_wrapper(envs, vw.NormalizeObservation).obs_rms)
                log_eval(args.out, bar.n, time.time() - start, mean, success)
                bar.set_postfix(success=f"{success:.3f}")
    envs.close()
    torch.save(agent.state_dict(), args.out / "agent.pt")
    return episodes


def log_eval(out: Path, timesteps: int, wall_s: float, mean_return: float, success: float) -> None:
    new = not (out / "eval.csv").exists()
    with (out / "eval.csv").open("a", newline="") as f:
        w = csv.writer(f)
        if new:
            w.writerow(["timesteps", "wall_s", "mean_return", "success_rate"])
        w.writerow([timesteps, round(wall_s, 1), round(mean_return, 3), round(success, 4)])


def plot(out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with (out / "eval.csv").open() as f:
        rows = list(csv.DictReader(f))
    fig, ax = plt.subplots(figsize=(5, 3.2))
    ax.plot([int(r["timesteps"]) for r in rows], [float(r["success_rate"]) for r in rows], marker="o")
    ax.axhline(0.9, color="grey", ls="--", lw=1)
    ax.set(
        xlabel="env steps",
        ylabel="success rate (fixed evaluation seeds)",
        ylim=(-0.02, 1.02),
        title="CleanRL-style PPO on Pinch-v1",
    )
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "learning_curve.png", dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    a = parse_args()
    if (a.out / "eval.csv").exists():
        (a.out / "eval.csv").unlink()  # a fresh run's log
    train(a)
    plot(a.out)
    print(f"wrote {a.out / 'eval.csv'} and {a.out / 'learning_curve.png'}")
