"""Soak: a long run of the native Pinch batch with random actions and autoresets, printing env
steps/s and resident memory every 10⁵ env steps; fails if memory grows after warm-up.

    python bench/soak.py [--steps 1000000] [--num-envs 64] [--threads 0] [--max-growth-mb 5]

Memory is the process's resident set (``/proc/self/statm``). Warm-up is the first report
(10⁵ steps): allocator pools, rayon threads and numpy buffers settle there. Exits with status 1
when the resident memory at the end exceeds the warm-up figure by more than ``--max-growth-mb``.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

import tendon_env


def rss_mb() -> float:
    with open(f"/proc/{os.getpid()}/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 1e6


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--steps", type=int, default=1_000_000, help="env steps in all (default 10⁶)")
    p.add_argument("--num-envs", type=int, default=64)
    p.add_argument("--threads", type=int, default=0, help="rayon threads (0: all cores)")
    p.add_argument("--report-every", type=int, default=100_000, help="env steps between reports")
    p.add_argument("--max-growth-mb", type=float, default=5.0)
    p.add_argument("--seed", type=int, default=0)
    a = p.parse_args(argv)
    n = a.num_envs
    env = tendon_env.make_vec(num_envs=n, num_threads=a.threads, autoreset_mode="same_step")
    env.reset(seed=a.seed)
    rng = np.random.default_rng(a.seed)
    done_steps, episodes, next_report = 0, 0, a.report_every
    warm = None
    t0 = t_last = time.perf_counter()
    last_steps = 0
    print(
        f"soak: {a.steps} env steps, {n} envs, {env.num_threads} threads, random actions, same-step autoreset",
        flush=True,
    )
    print(f"{'env steps':>10} | {'episodes':>8} | {'steps/s':>8} | {'RSS [MB]':>9}", flush=True)
    while done_steps < a.steps:
        obs, rew, term, trunc, info = env.step(rng.uniform(-1, 1, (n, 6)).astype(np.float32))
        if not np.isfinite(obs).all() or not np.isfinite(rew).all():
            print("non-finite observation or reward", file=sys.stderr)
            return 1
        episodes += int((term | trunc).sum())
        done_steps += n
        if done_steps >= next_report:
            now = time.perf_counter()
            rate = (done_steps - last_steps) / (now - t_last)
            rss = rss_mb()
            warm = rss if warm is None else warm
            print(f"{done_steps:>10} | {episodes:>8} | {rate:>8.0f} | {rss:>9.1f}", flush=True)
            t_last, last_steps, next_report = now, done_steps, next_report + a.report_every
    total = time.perf_counter() - t0
    end = rss_mb()
    growth = end - (warm if warm is not None else end)
    print(
        f"done: {done_steps} env steps, {episodes} episodes in {total:.0f} s ({done_steps / total:.0f} steps/s); "
        f"RSS after warm-up {warm:.1f} MB, at the end {end:.1f} MB, "
        f"growth {growth:+.1f} MB (limit {a.max_growth_mb} MB)",
        flush=True,
    )
    return 0 if growth <= a.max_growth_mb else 1


if __name__ == "__main__":
    sys.exit(main())
