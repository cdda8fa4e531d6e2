"""The report's statistics: Wilson intervals and the rule that separates two policies, the paired
test on the episodes two policies share, per-episode and per-tier metrics, success against a
drawn condition."""

from __future__ import annotations

import itertools
import math
import warnings
from collections.abc import Iterable
from typing import Any

import numpy as np

from .runner import Episode

#: tier → policy name → its metrics (``metrics``).
Rows = dict[str, dict[str, dict[str, float]]]


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95 % Wilson score interval of a success rate."""
    if n == 0:
        return (math.nan, math.nan)
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (max(c - h, 0.0), min(c + h, 1.0))  # clipped: rounding must not print −0.000


def disjoint(lo_a: Any, hi_a: Any, lo_b: Any, hi_b: Any) -> Any:
    """Whether two intervals are disjoint: the benchmark's rule for telling two policies apart
    (elementwise on numpy arrays)."""
    return (lo_a > hi_b) | (lo_b > hi_a)


def grasp_pairs(names: Iterable[str]) -> list[tuple[str, str]]:
    """Every two of the compared grasps, in order (random left out: it is the floor)."""
    return list(itertools.combinations([n for n in names if n != "random"], 2))


def separating_pairs(rows: Rows) -> dict[str, list[tuple[str, str]]]:
    """Per tier, the pairs of grasps (random left out: it is the floor) whose 95 % intervals are
    disjoint, better one first; every tier of ``rows``, in order, with its pairs (maybe none)."""
    out: dict[str, list[tuple[str, str]]] = {}
    for tier, res in rows.items():
        out[tier] = [
            (a, b) if res[a]["success"] > res[b]["success"] else (b, a)
            for a, b in grasp_pairs(res)
            if disjoint(res[a]["ci_lo"], res[a]["ci_hi"], res[b]["ci_lo"], res[b]["ci_hi"])
        ]
    return out


#: Per tier, per pair of grasps (a, b): the episodes a holds and b does not, the reverse, and the
#: exact two-sided p-value of McNemar's test on them.
Paired = dict[str, dict[tuple[str, str], tuple[int, int, float]]]


def mcnemar(wins: int, losses: int) -> float:
    """Exact two-sided McNemar p-value: under "the two grasps are equally good", each discordant
    episode is a fair coin (scipy's binomial test on them); 1 without a discordant episode."""
    from scipy.stats import binomtest  # the train extra's: only the report needs it

    return float(binomtest(wins, wins + losses, 0.5).pvalue) if wins + losses else 1.0


def paired(results: dict[str, dict[str, list[Episode]]]) -> Paired:
    """Every pair of grasps (random left out), on each tier, over the seeds both ran: the same
    episodes, so a paired test resolves differences that the two intervals do not."""
    out: Paired = {}
    for tier, res in results.items():
        won = {n: {e.seed: e.success for e in eps} for n, eps in res.items()}
        out[tier] = {}
        for a, b in grasp_pairs(res):
            seeds = won[a].keys() & won[b].keys()
            wins = sum(won[a][s] and not won[b][s] for s in seeds)
            losses = sum(won[b][s] and not won[a][s] for s in seeds)
            out[tier][(a, b)] = (wins, losses, mcnemar(wins, losses))
    return out


#: Per tier, per learned policy: its share of the gap between the scripted grasp and the ceiling,
#: with the 95 % bootstrap interval and the ceiling's seed count (``gap_share``).
GapShares = dict[str, dict[str, tuple[float, float, float, int]]]
#: The bootstrap resamples of ``gap_share``'s interval.
RESAMPLES = 10_000


def gap_share(
    base: list[bool], policy: list[bool], ceiling: list[bool], resamples: int = RESAMPLES
) -> tuple[float, float, float, int]:
    """(P − B) / (C − B) on the same seeds (one success flag per seed each): the share of the
    gap between a baseline B and the ceiling C that a policy P closes (D4RL's normalised score,
    with the baseline in the random policy's place and the ceiling in the expert's); 0 is the
    baseline, 1 the ceiling. Its 95 % interval is a paired percentile bootstrap
    (``scipy.stats.bootstrap``, each seed resampled with its three outcomes, a fixed generator);
    resamples without a positive gap have no share and are left out. nan where C ≤ B."""
    from scipy.stats import DegenerateDataWarning, bootstrap  # the train extra's: only the report needs it

    data = [np.asarray(x, dtype=float) for x in (base, policy, ceiling)]

    def share(b: Any, p: Any, c: Any, axis: int = -1) -> Any:
        gap = c.mean(axis) - b.mean(axis)
        return np.where(gap > 0, (p.mean(axis) - b.mean(axis)) / np.where(gap > 0, gap, 1.0), np.nan)

    point = float(share(*data))
    if not np.isfinite(point):
        return (math.nan, math.nan, math.nan, len(base))
    with warnings.catch_warnings():  # its own interval is nan where a resample has no share; ours skips those
        warnings.simplefilter("ignore", DegenerateDataWarning)
        res = bootstrap(data, share, n_resamples=resamples, paired=True, vectorized=True, method="percentile", rng=0)
    lo, hi = np.nanpercentile(res.bootstrap_distribution, [2.5, 97.5])
    return (point, float(lo), float(hi), len(base))


def time_to_stable(e: Episode) -> float:
    """Time from which the task's ``in_band`` holds until the end [s] (nan: never)."""
    idx = next((t for t in range(len(e.ok)) if all(e.ok[t:])), None)
    return idx * e.dt_s if idx is not None and idx < len(e.ok) else math.nan


def force_rms(e: Episode) -> float:
    """RMS error of the grip force against the target shown at each step, over the steps after
    the support withdrew (the task's ``time_since_withdraw_s`` > 0) [N]."""
    hold = np.array(e.since_withdraw_s) > 0.0
    if not hold.any():
        return math.nan
    return math.sqrt(float(np.mean((np.array(e.force)[hold] - np.array(e.target)[hold]) ** 2)))


def metrics(eps: list[Episode]) -> dict[str, float]:
    """One policy's row of a tier's table, from its episodes on that tier."""
    k = sum(e.success for e in eps)
    lo, hi = wilson(k, len(eps))
    stable = [t for t in map(time_to_stable, eps) if not math.isnan(t)]
    rms = [r for r in map(force_rms, eps) if not math.isnan(r)]
    ticks = sum(e.ticks for e in eps)
    return {
        "episodes": len(eps),
        "success": k / len(eps),
        "ci_lo": lo,
        "ci_hi": hi,
        "time_to_stable_s": float(np.median(stable)) if stable else math.nan,
        "force_rms_n": float(np.median(rms)) if rms else math.nan,
        "peak_tendon_n": float(np.max([e.peak_tendon_force_n for e in eps])),
        "range_frac": sum(e.range_ticks for e in eps) / ticks,
        "scaled_frac": sum(e.scaled_ticks for e in eps) / ticks,
        "slip_mm": float(np.median([e.slip_m for e in eps])) * 1e3,
        "slip_max_mm": float(np.max([e.slip_m for e in eps])) * 1e3,
        "fell": sum(e.fell for e in eps) / len(eps),
    }


def success_curve(eps: list[Episode], key: str) -> tuple[list[Any], list[float], list[int]]:
    """Success rate per value (categorical or small integers) or per quantile bin of ``key``."""
    x = [e.conditions[key] for e in eps]
    s = np.array([e.success for e in eps], float)
    if isinstance(x[0], str) or len(set(x)) <= 6:
        values = sorted(set(x), key=str)
        groups = [[i for i, v in enumerate(x) if v == u] for u in values]
        return values, [float(s[g].mean()) for g in groups], [len(g) for g in groups]
    xa = np.asarray(x, float)
    edges = np.unique(np.quantile(xa, np.linspace(0, 1, 6)))
    mids, rates, counts = [], [], []
    for a, b in zip(edges[:-1], edges[1:]):
        m = (xa >= a) & ((xa < b) | (b == edges[-1]))
        if m.any():
            mids.append(float(xa[m].mean()))
            rates.append(float(s[m].mean()))
            counts.append(int(m.sum()))
    return mids, rates, counts
