"""The probability that the benchmark separates two policies: that their 95 % Wilson intervals
(as `benchmark.py` reports them) are disjoint, when each runs ``n`` episodes with the given true
success rates. Exact (a sum over both binomial outcomes), for choosing ``--episodes`` before a run.

    python training/power.py --success 0.970 0.8925 --episodes 200 300 400 500

The rates should come from validation seeds, not from the benchmark's own seeds.
"""

from __future__ import annotations

import argparse

import numpy as np
from scipy.stats import binom

from benchmark import disjoint, wilson  # its neighbour in training/: the report's interval and rule


def separation_probability(p_a: float, p_b: float, n: int) -> float:
    """P(the intervals of a and b are disjoint) with n episodes each, outcomes independent."""
    bounds = np.array([wilson(k, n) for k in range(n + 1)])
    lo, hi = bounds[:, 0], bounds[:, 1]
    k = np.arange(n + 1)
    pmf_a, pmf_b = (np.exp(binom.logpmf(k, n, p)) for p in (p_a, p_b))  # logpmf: pmf overflows for p near 1e-308
    return float(pmf_a @ disjoint(lo[:, None], hi[:, None], lo[None, :], hi[None, :]) @ pmf_b)


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument(
        "--success",
        type=float,
        nargs=2,
        required=True,
        metavar=("P_A", "P_B"),
        help="the two policies' true success rates",
    )
    p.add_argument("--episodes", type=int, nargs="+", default=[200, 400], help="episodes per policy (default 200 400)")
    a = p.parse_args(argv)
    if not all(0.0 <= s <= 1.0 for s in a.success):
        p.error("--success rates must lie in [0, 1]")
    if not all(n >= 1 for n in a.episodes):
        p.error("--episodes must be at least 1")
    for n in a.episodes:
        print(f"{n} episodes: P(disjoint 95 % intervals) = {separation_probability(*a.success, n):.3f}")


if __name__ == "__main__":
    main()
