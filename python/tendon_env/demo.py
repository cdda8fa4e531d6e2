"""A short random-policy rollout of ``Pinch-v1`` with a saved video.

    python -m tendon_env.demo OUT_DIR [--steps N] [--seed S]

Writes ``OUT_DIR/pinch-episode-0.mp4`` (Rust-rendered frames through Gymnasium's
``RecordVideo``) and prints the episode's return and reward terms.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import gymnasium as gym
from gymnasium.wrappers import RecordVideo

import tendon_env  # noqa: F401  (registers the envs)


def rollout(out_dir: Path, steps: int = 150, seed: int = 0) -> dict[str, float]:
    """Runs one random episode (at most ``steps`` steps), recording it; returns summed terms.

    RecordVideo creates ``out_dir`` (and warns when it already holds videos, which it overwrites).
    """
    env = RecordVideo(
        gym.make("tendon_env/Pinch-v1", render_mode="rgb_array"),
        str(out_dir),
        name_prefix="pinch",
        episode_trigger=lambda e: e == 0,
        disable_logger=True,
    )
    env.reset(seed=seed)
    env.action_space.seed(seed)
    totals: dict[str, float] = {}
    for _ in range(steps):
        _, reward, term, trunc, info = env.step(env.action_space.sample())
        totals["return"] = totals.get("return", 0.0) + reward
        for k, v in info.items():
            if k.startswith("reward_"):
                totals[k] = totals.get(k, 0.0) + v
        if term or trunc:
            break
    env.close()
    return totals


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("out_dir", type=Path)
    p.add_argument("--steps", type=int, default=150)
    p.add_argument("--seed", type=int, default=0)
    a = p.parse_args(argv)
    totals = rollout(a.out_dir, a.steps, a.seed)
    print("random policy on Pinch-v1:", ", ".join(f"{k} {v:.2f}" for k, v in totals.items()))
    print("video:", *sorted(str(v) for v in a.out_dir.glob("*.mp4")))


if __name__ == "__main__":
    main()
