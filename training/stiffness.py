"""The Cartesian stiffness kcp (eq. 27) as a lever: a policy's success on a tier at several fixed
kcp values, and what choosing kcp per episode could give — the share of episodes that succeed at
one kcp or another, chosen with hindsight (an upper bound on an agent that picks kcp once per
episode; it also counts episodes that one stiffness wins by chance). For deciding whether a
variable-impedance action is worth an env version. Use validation seeds (300000…, 500000…),
never the benchmark's (900000…).

    python training/stiffness.py --policy scripted --tier hard --episodes 200 --seed 500000 \\
        --kcp 150 300 600 1333 3000
"""

from __future__ import annotations

import argparse
import itertools

from pinch_benchmark.cli import BENCHMARK_SEED  # the benchmark's package, beside this script
from pinch_benchmark.policies import Policy
from pinch_benchmark.runner import run_policy

#: The benchmark's seeds (``training/benchmark.py --seed`` and up): this script refuses them.
BENCHMARK_SEEDS = range(BENCHMARK_SEED, 1_000_000)

#: Success per kcp [N/m], per seed.
Sweep = dict[float, dict[int, bool]]


def sweep(spec: str, tier: str, seeds: list[int], kcps: list[float], progress) -> Sweep:
    """Runs ``spec`` on every seed of ``tier`` once per stiffness (the benchmark's runner, 8
    envs, one thread: the episodes ``benchmark.py`` would play with that kcp)."""
    policy = Policy(spec)
    out: Sweep = {}
    for kcp in kcps:
        sim = {"core": {"cartesian": {"kcp_n_per_m": kcp}}}
        episodes = run_policy(policy, seeds, 8, progress, tier, num_threads=1, overrides={"sim_params": sim})
        out[kcp] = {e.seed: bool(e.success) for e in episodes}
    return out


def chosen(results: Sweep, kcps: tuple[float, ...]) -> float:
    """The share of seeds that succeed at one of ``kcps`` at least (the best choice per episode)."""
    seeds = results[kcps[0]]
    return sum(any(results[k][s] for k in kcps) for s in seeds) / len(seeds)


def best_pair(results: Sweep) -> tuple[tuple[float, float], float]:
    """The two stiffnesses whose per-episode choice succeeds most often, and that share."""
    pairs = itertools.combinations(sorted(results), 2)
    return max(((pair, chosen(results, pair)) for pair in pairs), key=lambda x: x[1])


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--policy", default="scripted", help="a benchmark.py policy spec (default scripted)")
    p.add_argument("--tier", default="hard")
    p.add_argument("--episodes", type=int, default=200)
    p.add_argument("--seed", type=int, default=500_000, help="first seed (default 500000, validation)")
    p.add_argument("--kcp", type=float, nargs="+", default=[300.0, 600.0, 1333.0], help="stiffnesses [N/m]")
    a = p.parse_args(argv)
    if a.episodes < 1:
        p.error(f"--episodes must be >= 1, got {a.episodes}")
    if any(not k > 0 for k in a.kcp) or len(set(a.kcp)) < 2:
        p.error(f"--kcp needs two or more distinct stiffnesses > 0 N/m, got {a.kcp}")
    if a.seed < BENCHMARK_SEEDS.stop and a.seed + a.episodes > BENCHMARK_SEEDS.start:
        p.error(f"--seed {a.seed}: seeds {BENCHMARK_SEEDS.start}… are the benchmark's; use validation seeds")
    from tqdm import tqdm

    seeds = list(range(a.seed, a.seed + a.episodes))
    with tqdm(total=len(seeds) * len(a.kcp), desc="episodes") as bar:
        results = sweep(a.policy, a.tier, seeds, a.kcp, bar)
    print(f"{a.policy} on {a.tier}, seeds {seeds[0]}–{seeds[-1]}")
    for kcp, wins in results.items():
        print(f"  kcp {kcp:g} N/m: success {sum(wins.values()) / len(seeds):.3f}")
    pair, share = best_pair(results)
    print(f"  chosen per episode among all: {chosen(results, tuple(results)):.3f}")
    print(f"  chosen per episode between {pair[0]:g} and {pair[1]:g} N/m (the best pair): {share:.3f}")


if __name__ == "__main__":
    main()
