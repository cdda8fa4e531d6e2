"""The written results: ``episodes.csv`` (one row per episode) and the markdown report."""

from __future__ import annotations

import csv
import io
import math
from typing import Any

import tendon_env
from tendon_env.envs.pinch import TIER_IDS, TIERS, tier_overrides

from .ceiling import ABLATED, CEILING
from .runner import Results
from .stats import RESAMPLES, GapShares, Paired, Rows, force_rms, separating_pairs, time_to_stable

#: Per task label: the ceiling's metrics and which candidate it is (``ceiling.ceiling_rows``).
Ceiling = dict[str, tuple[dict[str, float], str]]


def _fmt(v: Any) -> str:
    if isinstance(v, bool):
        return str(int(v))
    if isinstance(v, float):
        return "nan" if math.isnan(v) else f"{v:.6g}"
    return str(v)


#: The CSV's columns of an episode's trajectory (after its drawn conditions and outcome).
TRAJECTORY_COLUMNS = (
    "steps",
    "time_to_stable_s",
    "force_rms_n",
    "slip_mm",
    "peak_tendon_force_n",
    "range_ticks",
    "scaled_ticks",
)


def episodes_csv(results: Results) -> str:
    """One row per (tier, policy, seed): the drawn conditions and the episode's results."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    first = next(e for res in results.values() for eps in res.values() for e in eps)
    cond_keys = list(first.conditions)
    w.writerow(
        [
            "tier",
            "policy",
            "seed",
            *cond_keys,
            "success",
            "fell",
            *TRAJECTORY_COLUMNS,
        ]
    )
    for tier, res in results.items():
        for name, eps in res.items():
            for e in eps:
                w.writerow(
                    [
                        tier,
                        name,
                        e.seed,
                        *(_fmt(e.conditions[k]) for k in cond_keys),
                        _fmt(e.success),
                        _fmt(e.fell),
                        len(e.force),
                        _fmt(time_to_stable(e)),
                        _fmt(force_rms(e)),
                        _fmt(1e3 * e.slip_m),
                        _fmt(e.peak_tendon_force_n),
                        e.range_ticks,
                        e.scaled_ticks,
                    ]
                )
    return buf.getvalue()


HEADER = (
    "| policy | success (95 % CI) | dropped | time to stable grasp [s] (median) "
    "| grip-force RMS error, hold [N] (median) | peak tendon force [N] | ticks with tendon-range flag "
    "| ticks with torque scaling | slip [mm] (median / max) |",
    "|---|---|---|---|---|---|---|---|---|",
)


def table(rows: dict[str, dict[str, float]]) -> list[str]:
    """A tier's table: one row per policy."""
    return [*HEADER] + [
        f"| {name} | {m['success']:.3f} ({m['ci_lo']:.3f}–{m['ci_hi']:.3f}) | {m['fell']:.3f} "
        f"| {m['time_to_stable_s']:.2f} | {m['force_rms_n']:.3f} | {m['peak_tendon_n']:.1f} "
        f"| {100 * m['range_frac']:.2f} % | {100 * m['scaled_frac']:.2f} % "
        f"| {m['slip_mm']:.3f} / {m['slip_max_mm']:.3f} |"
        for name, m in rows.items()
    ]


def _cell(m: dict[str, float]) -> str:
    return f"{m['success']:.3f} ({m['ci_lo']:.3f}–{m['ci_hi']:.3f})"


def summary(rows: Rows, ceiling: Ceiling | None = None) -> list[str]:
    """Success by tier (rows) and policy (columns), with the 95 % Wilson intervals; with
    ``ceiling``, its column last."""
    names = list(next(iter(rows.values()))) + ([CEILING] if ceiling else [])
    lines = ["| tier | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
    for tier, res in rows.items():
        cells = [_cell(m) for m in res.values()] + ([_cell(ceiling[tier][0])] if ceiling else [])
        lines.append(f"| `{tier}` | " + " | ".join(cells) + " |")
    return lines


def ceiling_notes(ceiling: Ceiling, tiers: list[str], episodes: int) -> list[str]:
    """What the ceiling column is, and which candidate it is on each tier."""
    return [
        f"`{CEILING}`: the better (point estimate) of the privileged candidates on the first {episodes} "
        "seeds of each tier — the hand-written oracle `oracle:PrivilegedPinch` "
        "(`tendon_env.oracle`: the scripted grasp on the true state, the drawn episode and what acts "
        "next) and each learned policy fed the true observation. They read the privileged block "
        '(`observation_mode="dict"`), so they bound what the task allows; no deployed policy can run them. '
        "On each tier it is:",
        "",
        *(f"- `{t}`: {ceiling[t][1]}" for t in tiers),
    ]


def ablation_table(rows: Rows, ceiling: Ceiling, episodes: int) -> list[str]:
    """``hard`` and ``hard`` with each condition group off, on the same seeds: success of each
    grasp and the ceiling."""
    names = list(next(iter(rows.values())))
    lines = [
        f"## What each condition costs on `{ABLATED}`",
        "",
        f"`{ABLATED}` with one condition group switched off (its fields at their defaults; the groups are "
        f"the tiers `hard` combines), on the first {episodes} seeds; the `{ABLATED}` row is the same "
        f"{episodes} episodes of the runs above. The gap between a row and the `{ABLATED}` row is what "
        "that group costs each grasp (at this sample size, roughly: the intervals are wide).",
        "",
        "| task | " + " | ".join([*names, CEILING]) + " |",
        "|---|" + "---|" * (len(names) + 1),
    ]
    for t, res in rows.items():
        lines.append(f"| `{t}` | " + " | ".join([_cell(res[n]) for n in names] + [_cell(ceiling[t][0])]) + " |")
    return lines


def separations(rows: Rows) -> list[str]:
    """Per tier, the pairs of grasps (random left out: it is the floor) whose 95 % intervals are
    disjoint, better one first: where the benchmark tells two policies apart."""
    lines = [
        f"- `{tier}`: " + "; ".join(f"{a} > {b}" for a, b in pairs)
        for tier, pairs in separating_pairs(rows).items()
        if pairs
    ]
    return lines or ["- none: on every tier the grasps' intervals overlap"]


def paired_table(pairs: Paired) -> list[str]:
    """The paired comparison: per tier and pair of grasps, the episodes each holds that the other
    drops and McNemar's exact p-value on them."""
    cols = list(next(iter(pairs.values())))
    if not cols:
        return []
    lines = [
        "## Paired on the same episodes (exact McNemar test)",
        "",
        "Every grasp ran the same seeds, so two grasps differ only on the episodes one holds and the other "
        "drops. A cell `+w −l (p = …)`: the first grasp holds w episodes that the second drops, drops l that "
        "it holds; p is the exact two-sided McNemar p-value (a fair coin per discordant episode, "
        "`scipy.stats.binomtest`), which resolves differences that overlapping intervals do not.",
        "",
        "| tier | " + " | ".join(f"{a} vs {b}" for a, b in cols) + " |",
        "|---|" + "---|" * len(cols),
    ]
    for tier, res in pairs.items():
        lines.append(f"| `{tier}` | " + " | ".join(f"+{w} −{lost} (p = {p:.2g})" for w, lost, p in res.values()) + " |")
    return [*lines, ""]


def gap_table(shares: GapShares) -> list[str]:
    """Each learned policy's share of the gap between the scripted grasp and the ceiling, with
    its bootstrap interval (``stats.gap_share``), on the tiers it was measured on."""
    rows = [(t, n, v) for t, res in shares.items() for n, v in res.items()]
    if not rows:
        return []
    lines = [
        "## Share of the gap to the ceiling",
        "",
        "On the ceiling's seeds, each learned policy's (P − S) / (C − S): S the scripted grasp's success, C the "
        "ceiling's, P the policy's, so 0 is the scripted grasp and 1 the ceiling (D4RL's normalised score, with "
        "the scripted grasp in the random policy's place and the ceiling in the expert's). The interval is a "
        f"paired percentile bootstrap over those seeds (`scipy.stats.bootstrap`, {RESAMPLES:,} resamples, each seed "
        "with its three outcomes; resamples where C ≤ S are left out).",
        "",
        "| tier | policy | share (95 % interval) | seeds |",
        "|---|---|---|---|",
    ]
    lines += [f"| `{t}` | {n} | {share_cell(v)} | {v[3]} |" for t, n, v in rows]
    return [*lines, ""]


def share_cell(v: tuple[float, float, float, int]) -> str:
    """A share and its interval as the report prints them ("n/a" where C ≤ S)."""
    if math.isnan(v[0]):
        return "n/a (the ceiling is not above the scripted grasp)"
    return f"{v[0]:.2f} ({v[1]:.2f}–{v[2]:.2f})"


def success_rule(tiers: list[str]) -> str:
    """The success rule as the tasks of ``tiers`` count it (from their specs, so the report says
    what the task counts); one sentence when every tier counts alike, else one per tier."""

    def rule(tier: str) -> str:
        spec = tendon_env.PinchSpec(tier_overrides(tier))
        c = spec.config()
        window = "second" if c["success_window_s"] == 1.0 else f"{c['success_window_s']:g} s"
        return (
            f"the object held (slip < {1e3 * c['slip_limit_m']:g} mm) with the grip force within "
            f"±{100 * c['force_tolerance']:g} % of the target the observation shows over the last {window} "
            f"of the {spec.max_episode_steps * spec.dt_s:g} s episode"
        )

    rules = {t: rule(t) for t in tiers}
    if len(set(rules.values())) == 1:
        return f"Success: {next(iter(rules.values()))}. "
    return "Success: " + "; ".join(f"`{t}`: {r}" for t, r in rules.items()) + ". "


def action_note(env_kwargs: dict[str, Any]) -> str:
    """The report's sentence on the action every policy emits (the benchmark's action options)."""
    if "stiffness_range_n_per_m" not in env_kwargs:
        return ""  # Pinch-v1's six components (x_d, f_d), at the paper's fixed 1333 N/m
    lo, hi = env_kwargs["stiffness_range_n_per_m"]
    return (
        "Action: seven components, x_d, f_d and the stiffness action (the Cartesian stiffness kcp of eq. (27), "
        f"log-uniform over {lo:g}–{hi:g} N/m: `stiffness_range_n_per_m`); a grasp named `… (K N/m)` holds kcp = K, "
        "`scripted` the paper's 1333 N/m. "
    )


def markdown(
    rows: Rows,
    tiers: list[str],
    command: str,
    episodes: int,
    seeds: list[int],
    policy_names: list[str],
    media: bool,
    ceiling: tuple[Ceiling, Rows, int] | None = None,
    ablation: tuple[Rows, Ceiling, int] | None = None,
    env_kwargs: dict[str, Any] | None = None,
    pairs: Paired | None = None,
    shares: GapShares | None = None,
) -> str:
    """``benchmark.md``: how it was made, success by tier (with the ceiling) and the tiers that
    separate two grasps, the ``hard`` ablation, then one table per tier (the ceiling's candidates
    below the compared policies), the paired test (``pairs``: ``stats.paired``), the share of the
    gap to the ceiling (``shares``: ``ceiling.gap_shares``); ``media`` links
    the plots and GIFs; ``env_kwargs``: the benchmark's action options (``Policy.env_kwargs``)."""
    best, privileged, ceiling_episodes = ceiling if ceiling and ceiling[2] else ({}, {}, 0)
    lines = [
        "# Pinch-v1 benchmark: graded tiers",
        "",
        f"Generated by `{command}`. Every policy runs the same {episodes} episodes on every tier "
        f"(seeds {seeds[0]}–{seeds[-1]}, "
        "disjoint from the training seeds 0… and the evaluation seeds 100000…). "
        + success_rule(tiers)
        + action_note(env_kwargs or {})
        + "The tiers and their ranges: the README's tier table (`tendon_env.envs.pinch.tier_table()`). "
        "Every episode's drawn conditions and results: [`episodes.csv`](episodes.csv).",
        "",
        "## Success by tier (95 % Wilson interval)",
        "",
        *summary(rows, {t: best[t] for t in tiers} if best else None),
        "",
        *(ceiling_notes(best, tiers, ceiling_episodes) + [""] if best else []),
        "Tiers that separate two grasps (disjoint 95 % intervals):",
        "",
        *separations(rows),
        "",
        *(paired_table(pairs) if pairs else []),
        *(gap_table(shares) if shares else []),
    ]
    if media:
        lines += [
            "![success against each varied condition](success_vs_conditions.png)",
            "",
            "![traces](traces.png)",
            "",
        ]
    if ablation:
        lines += [*ablation_table(*ablation), ""]
    for tier in tiers:
        lines += [
            f"## `{tier}` — {TIERS[tier]} (`{TIER_IDS[tier]}`)",
            "",
            *table({**rows[tier], **privileged.get(tier, {})}),
            "",
        ]
        if privileged.get(tier):
            lines += [f"Rows `oracle:…`: privileged, on the first {ceiling_episodes} seeds.", ""]
        if media:
            lines += [
                f"![one episode per policy, {tier}, seed {seeds[0]}: {', '.join(policy_names)}](pinch_{tier}.gif)",
                "",
            ]
    return "\n".join(lines)
