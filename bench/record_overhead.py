"""What recording costs: wall time of a scripted Pinch episode with and without
``tendon_env.record.RecordEpisode`` (the .rrd written to a temporary folder), interleaved
rounds, medians. The acceptance bound is +30 % per episode.

    python bench/record_overhead.py [--rounds 7] [--episodes 10] [--tier default]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import gymnasium as gym

from tendon_env.envs.pinch import TIER_IDS
from tendon_env.record import RecordEpisode
from tendon_env.scripted import ScriptedPinch


def episode(env, seed: int) -> None:
    pinch, state = ScriptedPinch(env), None
    obs, _ = env.reset(seed=seed)
    while True:
        action, state = pinch(obs, state)
        obs, _, term, trunc, _ = env.step(action)
        if term or trunc:
            return


def seconds_per_episode(env, seeds: range) -> float:
    """Wall time of consecutive episodes, per episode; a recorder's files are all written
    (``wait()``) before the clock stops, so a background write is counted."""
    t0 = time.perf_counter()
    for seed in seeds:
        episode(env, seed)
    if isinstance(env, RecordEpisode):
        env.wait()
    return (time.perf_counter() - t0) / len(seeds)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--rounds", type=int, default=7)
    p.add_argument("--episodes", type=int, default=10, help="consecutive episodes per round and variant")
    p.add_argument("--tier", default="default")
    a = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        plain = gym.make(TIER_IDS[a.tier])  # with the registered time limit
        recorded = RecordEpisode(gym.make(TIER_IDS[a.tier]), Path(tmp) / "ep-{episode}.rrd")
        seconds_per_episode(plain, range(1)), seconds_per_episode(recorded, range(1))  # warm-up: imports, first file
        per: dict[str, list[float]] = {"plain": [], "recorded": []}
        for r in range(a.rounds):
            order = [("plain", plain), ("recorded", recorded)]
            for name, env in order if r % 2 == 0 else order[::-1]:
                per[name].append(seconds_per_episode(env, range(1000, 1000 + a.episodes)))
        recorded.close()
    mp, mr = statistics.median(per["plain"]), statistics.median(per["recorded"])
    print(
        f"wall time per scripted episode, median of {a.rounds} interleaved rounds of {a.episodes} episodes ({a.tier}):"
    )
    print(f"  plain    {1e3 * mp:8.1f} ms")
    print(f"  recorded {1e3 * mr:8.1f} ms   (+{100 * (mr / mp - 1):.1f} %)")


if __name__ == "__main__":
    main()
