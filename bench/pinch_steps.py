"""Single-env ``Pinch-v1`` throughput with random actions, and the share of step time spent in
Python (everything outside the Rust calls: the one ``step`` call per step and the resets).

    python bench/pinch_steps.py [--steps N] [--repeats K] [--sim-params JSON]

Prints the median over K repeats of N steps each (resets included, as in training). ``--sim-params``
passes tendon-sim parameters, e.g. the 500 Hz physics of ``bench/physics_rate.py``:
``'{"timing": {"ticks_per_physics_step": 2, "implicit_tendon_springs": true}}'``.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import gymnasium as gym
import numpy as np

import tendon_env  # noqa: F401  (registers the envs)


class _Timed:
    """Forwards to the Rust task, adding the time spent in ``step`` and ``reset`` to ``rust``."""

    def __init__(self, task):
        self._task, self.rust = task, 0.0

    def _timed(self, f, *args):
        t0 = time.perf_counter()
        out = f(*args)
        self.rust += time.perf_counter() - t0
        return out

    def step(self, *args):
        return self._timed(self._task.step, *args)

    def reset(self, *args):
        return self._timed(self._task.reset, *args)

    def __getattr__(self, name):
        return getattr(self._task, name)


def run(steps: int, seed: int, sim_params: dict | None = None) -> tuple[float, float]:
    # No checker wrappers: what a trainer sees.
    env = gym.make("tendon_env/Pinch-v1", sim_params=sim_params).unwrapped
    timed = _Timed(env._env)
    env._env = timed
    rng = np.random.default_rng(seed)
    actions = rng.uniform(-1, 1, (steps, 6)).astype(np.float32)
    env.reset(seed=seed)
    timed.rust = 0.0
    t0 = time.perf_counter()
    k = 0
    for a in actions:
        _, _, term, trunc, _ = env.step(a)
        k += 1
        if term or trunc or k >= 250:  # the registered TimeLimit
            env.reset()
            k = 0
    total = time.perf_counter() - t0
    return steps / total, 1.0 - timed.rust / total


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--steps", type=int, default=2000)
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--sim-params", type=json.loads, default=None, help="tendon-sim parameters (JSON)")
    args = p.parse_args()
    results = [run(args.steps, seed, args.sim_params) for seed in range(args.repeats)]
    sps = statistics.median(r[0] for r in results)
    share = statistics.median(r[1] for r in results)
    extra = f", sim_params {json.dumps(args.sim_params)}" if args.sim_params else ""
    print(f"Pinch-v1, 1 env, random actions, {args.repeats}×{args.steps} steps{extra}")
    print(f"  env steps/s (median): {sps:8.0f}")
    print(f"  Python share of step time (median): {100 * share:5.1f} %")
    print(f"  per-repeat steps/s: {[round(r[0]) for r in results]}")


if __name__ == "__main__":
    main()
