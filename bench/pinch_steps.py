"""Single-env ``Pinch-v0`` throughput with random actions, and the share of step time spent in
Python (everything outside the one Rust call per step).

    python bench/pinch_steps.py [--steps N] [--repeats K]

Prints the median over K repeats of N steps each (resets included, as in training).
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import numpy as np

import tendon_env  # noqa: F401  (registers the envs)


def run(steps: int, seed: int) -> tuple[float, float]:
    env = gym.make("tendon_env/Pinch-v0").unwrapped  # no checker wrappers: what a trainer sees
    sim = env.sim
    rust = 0.0
    step = sim.step

    def timed(*args, **kwargs):
        nonlocal rust
        t0 = time.perf_counter()
        out = step(*args, **kwargs)
        rust += time.perf_counter() - t0
        return out

    env._sim = _Proxy(sim, timed)
    rng = np.random.default_rng(seed)
    actions = rng.uniform(-1, 1, (steps, 6)).astype(np.float32)
    env.reset(seed=seed)
    t0 = time.perf_counter()
    for a in actions:
        _, _, term, trunc, _ = env.step(a)
        if term or trunc or env._task.steps[0] >= 250:
            env.reset()
    total = time.perf_counter() - t0
    return steps / total, 1.0 - rust / total


class _Proxy:
    """Forwards to the Rust Sim, timing ``step``."""

    def __init__(self, sim, step):
        self._sim, self.step = sim, step

    def __getattr__(self, name):
        return getattr(self._sim, name)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--steps", type=int, default=2000)
    p.add_argument("--repeats", type=int, default=5)
    args = p.parse_args()
    results = [run(args.steps, seed) for seed in range(args.repeats)]
    sps = statistics.median(r[0] for r in results)
    share = statistics.median(r[1] for r in results)
    print(f"Pinch-v0, 1 env, random actions, {args.repeats}×{args.steps} steps")
    print(f"  env steps/s (median): {sps:8.0f}")
    print(f"  Python share of step time (median): {100 * share:5.1f} %")
    print(f"  per-repeat steps/s: {[round(r[0]) for r in results]}")


if __name__ == "__main__":
    main()
