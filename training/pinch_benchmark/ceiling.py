"""The ceiling: what privileged controllers reach on each tier (they bound the task from above;
they are not deployable), and the ``hard`` ablation (``hard`` with each condition group off).

The candidates of a tier are the hand-written oracle (``oracle``:
:class:`tendon_env.oracle.PrivilegedPinch`) and every learned policy of the run fed the true
observation (``privileged:SPEC``, a teacher). The ceiling of a tier is the better of them (point
estimates), and the report names which. Where a tier's sensing is ideal
(``PinchSpec.ideal_sensing``), a learned policy's true observation *is* its observation, bit for
bit, so its own episodes are its privileged ones: they are reused, not run again.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import tendon_env
from tendon_env import _core
from tendon_env.envs.pinch import tier_overrides

from .policies import PRIVILEGED, Policy
from .runner import Episode, Results
from .stats import GapShares, Rows, gap_share, metrics

#: The name of the ceiling column (the better candidate per tier).
CEILING = "oracle (privileged, not deployable)"
#: The base tier of the ablation and its condition groups (each a tier of its own).
ABLATED = "hard"
GROUPS = list(_core.PINCH_GROUPS)


@dataclass
class Job:
    """One policy's episodes on one task: a tier, maybe with overrides, under a label."""

    label: str
    tier: str
    policy: Policy
    seeds: list[int]
    overrides: dict[str, Any] | None = None


def without(group: str) -> str:
    """The ablation's label of ``hard`` without ``group``."""
    return f"{ABLATED} − {group}"


def ideal_sensing(tier: str, overrides: dict[str, Any] | None = None) -> bool:
    """Whether every episode of the task senses ideally (its spec says; no world is built)."""
    return bool(tendon_env.PinchSpec({**tier_overrides(tier), **(overrides or {})}).ideal_sensing)


def candidates(policies: list[Policy]) -> list[Policy]:
    """The ceiling's candidates: the oracle (on the compared policies' action, at the nominal
    stiffness it was tuned at: at 600 N/m it drops `shapes` from 1.00 to 0.82, validation seeds)
    and each learned policy fed the true observation."""
    oracle = Policy("oracle", env_kwargs=policies[0].env_kwargs)
    return [oracle] + [Policy(PRIVILEGED + p.spec, env_kwargs=p.env_kwargs) for p in policies if p.learned]


def teacher_of(cand: Policy, policies: list[Policy]) -> Policy | None:
    """The compared policy a privileged candidate feeds the true observation (None: the oracle)."""
    return next((p for p in policies if cand.spec == PRIVILEGED + p.spec), None)


def ceiling_jobs(policies: list[Policy], tiers: list[str], seeds: list[int]) -> list[Job]:
    """The candidates' runs on every tier (a teacher only where sensing is not ideal)."""
    return [
        Job(t, t, c, seeds)
        for t in tiers
        for c in candidates(policies)
        if teacher_of(c, policies) is None or not ideal_sensing(t)
    ]


def ablation_jobs(policies: list[Policy], seeds: list[int]) -> list[Job]:
    """``hard`` without each group: the compared grasps (not random) and the ceiling's candidates."""
    jobs = []
    for g in GROUPS:
        over = dict(_core.pinch_without_overrides(g))
        for p in [p for p in policies if p.spec != "random"] + candidates(policies):
            if teacher_of(p, policies) is None or not ideal_sensing(ABLATED, over):
                jobs.append(Job(without(g), ABLATED, p, seeds, over))
    return jobs


def best_episodes(
    own: dict[str, list[Episode]], privileged: dict[str, list[Episode]], policies: list[Policy]
) -> tuple[list[Episode], str]:
    """The ceiling on one task: the better candidate's episodes and which it is. ``own``: the
    compared policies' episodes there; ``privileged``: the candidates' (a teacher is missing
    where sensing is ideal: its policy's own episodes are its privileged ones)."""
    scored: list[tuple[float, int, str, list[Episode]]] = []
    for k, c in enumerate(candidates(policies)):
        teacher = teacher_of(c, policies)
        if c.name in privileged:
            eps, which = privileged[c.name], c.name
        elif teacher is not None and teacher.name in own:
            eps, which = own[teacher.name], f"{c.name} (ideal sensing: {teacher.name}'s own episodes)"
        else:
            continue
        scored.append((metrics(eps)["success"], -k, which, eps))  # ties: the first candidate (the oracle)
    _, _, which, eps = max(scored, key=lambda t: (t[0], t[1]))
    return eps, which


def best(
    own: dict[str, list[Episode]], privileged: dict[str, list[Episode]], policies: list[Policy]
) -> tuple[dict[str, float], str]:
    """The ceiling on one task: the better candidate's metrics and which it is (``best_episodes``)."""
    eps, which = best_episodes(own, privileged, policies)
    return metrics(eps), which


def gap_shares(results: Results, privileged: Results, policies: list[Policy]) -> GapShares:
    """On ``hard`` (where the grasps break): each learned policy's share of the gap between the
    scripted grasp and the ceiling, on the ceiling's seeds (``stats.gap_share``). Empty without
    a scripted grasp, a learned policy or the ceiling's ``hard`` runs."""
    names = [p.name for p in policies]
    if ABLATED not in results or ABLATED not in privileged or "scripted" not in names:
        return {}
    ceiling, _ = best_episodes(results[ABLATED], privileged[ABLATED], policies)
    won = {e.seed: e.success for e in ceiling}
    flags = {n: {e.seed: e.success for e in results[ABLATED][n]} for n in names}
    seeds = sorted(won)
    base = [flags["scripted"][s] for s in seeds]
    top = [won[s] for s in seeds]
    return {ABLATED: {p.name: gap_share(base, [flags[p.name][s] for s in seeds], top) for p in policies if p.learned}}


def ceiling_rows(own: Results, privileged: Results, policies: list[Policy]) -> dict[str, tuple[dict[str, float], str]]:
    """Per task label: the ceiling's metrics and which candidate it is."""
    return {label: best(own.get(label, {}), privileged[label], policies) for label in privileged}


def ablation_rows(
    results: Results, privileged: Results, policies: list[Policy], seeds: list[int]
) -> tuple[Rows, dict[str, tuple[dict[str, float], str]]]:
    """The ablation table's rows (task label → compared policy → metrics) and its ceiling: first
    ``hard`` itself on the ablation's ``seeds`` (the same episodes of the full runs, where they
    ran), then ``hard`` without each group."""
    names = [p.name for p in policies if p.spec != "random"]
    first = set(seeds)
    own: Results = {}
    priv: Results = {}
    if ABLATED in results and ABLATED in privileged:
        own[ABLATED] = {n: [e for e in results[ABLATED][n] if e.seed in first] for n in names}
        priv[ABLATED] = {n: [e for e in eps if e.seed in first] for n, eps in privileged[ABLATED].items()}
    for g in GROUPS:
        own[without(g)] = {n: results[without(g)][n] for n in names}
        priv[without(g)] = privileged[without(g)]
    rows = {t: {n: metrics(e) for n, e in res.items()} for t, res in own.items()}
    return rows, ceiling_rows(own, priv, policies)
