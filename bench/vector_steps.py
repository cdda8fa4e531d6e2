"""Env steps/s of ``Pinch-v1`` vectorised in different ways, side by side in one run.

    python bench/vector_steps.py [--sizes 1 8 64 256] [--seconds 3] [--mem-envs 1024]

For each N: the native vector env on 1 thread and on all threads; Gymnasium SyncVectorEnv and
AsyncVectorEnv over single envs; SB3 DummyVecEnv and SubprocVecEnv (one process per env, as SB3 runs
it); a Python loop over N single envs. Random actions, resets included (async and subprocess
variants run up to N = 64: one process per env). Prints medians of 3 timed windows per cell, then
the memory per env of the native batch at ``--mem-envs`` envs (RSS growth / N).
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import time

import gymnasium as gym
import numpy as np

import tendon_env


def timed(step, n: int, seconds: float) -> float:
    """Median env steps/s of three windows of ~seconds/3 each (after one warm-up step)."""
    step()
    rates = []
    for _ in range(3):
        k, t0 = 0, time.perf_counter()
        while time.perf_counter() - t0 < seconds / 3:
            step()
            k += 1
        rates.append(k * n / (time.perf_counter() - t0))
    return statistics.median(rates)


def native(n: int, threads: int, seconds: float) -> float:
    env = tendon_env.make_vec(num_envs=n, num_threads=threads)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    return timed(lambda: env.step(rng.uniform(-1, 1, (n, 6)).astype(np.float32)), n, seconds)


def gym_vector(n: int, kind: str, seconds: float) -> float:
    fns = [lambda: gym.make("tendon_env/Pinch-v1") for _ in range(n)]
    env = gym.vector.SyncVectorEnv(fns) if kind == "sync" else gym.vector.AsyncVectorEnv(fns)
    env.reset(seed=0)
    rate = timed(lambda: env.step(env.action_space.sample()), n, seconds)
    env.close()
    return rate


def sb3_vector(n: int, kind: str, seconds: float) -> float:
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    fns = [lambda: gym.make("tendon_env/Pinch-v1") for _ in range(n)]
    env = DummyVecEnv(fns) if kind == "dummy" else SubprocVecEnv(fns, start_method="fork")
    env.reset()
    rng = np.random.default_rng(0)

    def step():
        env.step(rng.uniform(-1, 1, (n, 6)).astype(np.float32))

    rate = timed(step, n, seconds)
    env.close()
    return rate


def python_loop(n: int, seconds: float) -> float:
    envs = [gym.make("tendon_env/Pinch-v1").unwrapped for _ in range(n)]
    for i, e in enumerate(envs):
        e.reset(seed=i)
    rng = np.random.default_rng(0)
    steps = [0] * n

    def step():
        for i, e in enumerate(envs):
            try:
                _, _, term, _, _ = e.step(rng.uniform(-1, 1, 6))
            except tendon_env.SimulationError:  # a single env raises where the native one truncates
                term = True
            steps[i] += 1
            if term or steps[i] >= 250:
                e.reset()
                steps[i] = 0

    return timed(step, n, seconds)


def rss_mib() -> float:
    with open(f"/proc/{os.getpid()}/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--sizes", type=int, nargs="+", default=[1, 8, 64, 256])
    p.add_argument("--seconds", type=float, default=3.0)
    p.add_argument("--mem-envs", type=int, default=1024)
    a = p.parse_args()
    cores = os.cpu_count() or 1
    cols = [
        "native 1 thread",
        f"native {cores} threads",
        "gym Sync",
        "gym Async",
        "SB3 Dummy",
        "SB3 Subproc",
        "Python loop",
    ]
    print(f"Pinch-v1 env steps/s (median of 3 windows of {a.seconds / 3:.1f} s), random actions, {cores} cores")
    print(f"{'N':>5} | " + " | ".join(f"{c:>16}" for c in cols))
    for n in a.sizes:
        row = [
            native(n, 1, a.seconds),
            native(n, 0, a.seconds),
            gym_vector(n, "sync", a.seconds),
            gym_vector(n, "async", a.seconds) if n <= 64 else float("nan"),
            sb3_vector(n, "dummy", a.seconds),
            sb3_vector(n, "subproc", a.seconds) if n <= 64 else float("nan"),
            python_loop(n, a.seconds),
        ]
        print(f"{n:>5} | " + " | ".join(f"{v:>16.0f}" for v in row), flush=True)
    two = sb3_vector(2, "subproc", a.seconds)
    print(f"SB3 SubprocVecEnv with 2 workers (2 envs): {two:.0f} env steps/s")
    before = rss_mib()
    env = tendon_env.make_vec(num_envs=a.mem_envs)
    env.reset(seed=0)
    env.step(np.zeros((a.mem_envs, 6), np.float32))
    per_env = (rss_mib() - before) * 1024 / a.mem_envs
    print(f"memory of the native batch at N = {a.mem_envs}: {per_env:.0f} KiB per env (RSS growth)")
    print(f"peak RSS of this process: {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MiB")


if __name__ == "__main__":
    main()
