"""The workload that pgo/tendon.profdata is measured on (scripts/pgo_profile.sh runs it with the
instrumented extension): what training and the benchmarks run — single envs with random actions
and resets, on Pinch-v1's defaults and on ``hard`` (every object shape, disturbances, noise), and
the scripted grasp (contacts, force control, the support's withdrawal, tension management) on the
native vector env with 2 threads, with same-step autoresets.

    python pgo/workload.py   (~1 min instrumented on 2 cores)
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

import tendon_env
from tendon_env.scripted import ScriptedPinch


def random_single(tier: str, steps: int, seed: int) -> None:
    env = gym.make("tendon_env/Pinch-v1", tier=tier).unwrapped
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    k = 0
    for a in rng.uniform(-1, 1, (steps, 6)).astype(np.float32):
        _, _, term, trunc, _ = env.step(a)
        k += 1
        if term or trunc or k >= 250:
            env.reset()
            k = 0


def scripted_vector(tier: str, steps: int, seed: int) -> None:
    env = tendon_env.make_vec(num_envs=16, num_threads=2, autoreset_mode="same_step", tier=tier)
    policy = ScriptedPinch(env)
    obs, _ = env.reset(seed=seed)
    state, start = None, np.ones(env.num_envs, bool)
    for _ in range(steps):
        action, state = policy.predict(obs, state, start)
        obs, _, term, trunc, _ = env.step(action)
        start = term | trunc


def main() -> None:
    random_single("default", 15000, 0)
    random_single("hard", 10000, 1)
    for tier, seed in [("default", 2), ("hard", 3), ("disturbances", 4), ("shapes", 5)]:
        scripted_vector(tier, 500, seed)  # two episodes of each of the 16 envs


if __name__ == "__main__":
    main()
