"""Evaluate pinch policies on the graded benchmark tiers of Pinch-v1 and write a report with
plots and an animation per tier.

    python training/benchmark.py --policy scripted --policy runs/ppo/best --episodes 200 --out results \\
        [--tier hard ...] [--ray [auto|ADDRESS]]

A policy is ``scripted`` (tendon_env.scripted.ScriptedPinch), ``random`` (uniform actions, seeded
per episode: the floor), a training output directory holding ``model.zip``, ``vecnormalize.pkl``
and ``config.yaml`` (training/train.py), or an RLlib policy exported by training/train_rllib.py
(its ``best/`` or ``policy/``); ``oracle`` (``tendon_env.oracle.PrivilegedPinch``) and
``privileged:SPEC`` (policy SPEC fed the true observation) are privileged, not deployable. The
random policy always runs (``--no-random`` leaves it out).
``--stiffness-range LO HI`` runs every policy on the stiffness action (a seventh component: the
Cartesian stiffness kcp of eq. (27), log-uniform over [LO, HI] N/m); a trained policy must have
been trained on the same range (a policy trained on it is refused without the flag), and
``scripted@K`` / ``oracle@K`` hold kcp = K N/m (without ``@K``: the paper's 1333 N/m).
Every policy runs ``--episodes`` episodes on every tier (``--tier``, repeatable; default all of
``tendon_env.envs.pinch.TIERS``), with the same seeds on every tier, starting at ``--seed``
(default 900000): disjoint from training (``seed`` + env index) and evaluation (100000 + i) seeds.

The ceiling (``pinch_benchmark.ceiling``): on the first ``--ceiling-episodes`` seeds (default 80;
0: none) of every tier, the oracle and each learned policy fed the true observation run as well;
the report's last summary column is the better of them per tier, and says which. With
``--ablation-episodes N``, the grasps and the ceiling also run N episodes of ``hard`` with each
condition group off (``OUT/ablation.csv``, and a table in the report). With
``--record-failures N``, the first N failed episodes per tier and policy are re-run and recorded
for rerun's timeline viewer (``OUT/recordings/*.rrd``, linked from the report; ``rerun FILE``).

Writes ``OUT/benchmark.md`` (success by tier with 95 % Wilson intervals, the paired test of every two
grasps on their shared episodes (McNemar's exact test), each learned policy's share of the gap
between the scripted grasp and the ceiling on `hard` with its bootstrap interval, then per tier: time to a
stable grasp, grip-force RMS error against the target the observation shows, slip, peak tendon
force, tendon-range and torque-scaling ticks), ``OUT/episodes.csv`` (one row per episode: its
drawn conditions and results), ``OUT/success_vs_conditions.png`` (success against each varied
condition, on the tier that varies it), ``OUT/traces.png`` and ``OUT/pinch_<tier>.gif`` (one
episode per policy, side by side); ``--no-media`` writes only the report and the CSV. The same
arguments give the same files.

``--ray`` runs the episodes as Ray tasks (``pip install ".[ray]"``), ``--shard-size`` episodes
each, on Ray started in this process, on this machine's cluster (``auto``) or on the cluster at
``HOST:PORT``; the policy files travel with the tasks, so nodes need no shared filesystem. The
report is byte-identical to the local run: every episode depends only on its tier and seed.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import tendon_env
from tendon_env.envs.pinch import TIERS

from .ceiling import GROUPS, Job, ablation_jobs, ablation_rows, ceiling_jobs, ceiling_rows, gap_shares, without
from .distributed import run_on_ray
from .media import animation, plots
from .policies import Policy
from .report import episodes_csv, markdown
from .runner import Results, run_policy
from .stats import metrics, paired

#: The benchmark's first episode seed: its episodes are seeds 900000 and up, which no training,
#: evaluation or validation run uses.
BENCHMARK_SEED = 900_000


def add_stiffness_range(p: argparse.ArgumentParser) -> None:
    """``--stiffness-range LO HI``: the policies act on the env's stiffness action."""
    p.add_argument(
        "--stiffness-range",
        type=float,
        nargs=2,
        metavar=("LO", "HI"),
        help="every policy acts on the env's stiffness action (PinchConfig.stiffness_range_n_per_m = [LO, HI] "
        "N/m; a trained policy must have been trained on it); 'scripted@K' and 'oracle@K' hold K N/m",
    )


def action_kwargs(p: argparse.ArgumentParser, a: argparse.Namespace) -> dict[str, list[float]]:
    """The env options ``--stiffness-range`` asks for (none without it), checked by the spec: a bad
    range exits with the usage and the spec's message."""
    if a.stiffness_range is None:
        return {}
    try:
        tendon_env.PinchSpec({"stiffness_range_n_per_m": a.stiffness_range})
    except ValueError as e:
        p.error(f"--stiffness-range: {e}")
    return {"stiffness_range_n_per_m": a.stiffness_range}


def parser() -> argparse.ArgumentParser:
    """The command line of ``training/benchmark.py``."""
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument(
        "--policy", action="append", required=True, help="'scripted', 'random' or a training output directory"
    )
    p.add_argument("--tier", action="append", choices=list(TIERS), help="a tier to run (repeatable; default: all)")
    p.add_argument("--episodes", type=int, default=200, help="episodes per policy and tier (default 200)")
    p.add_argument("--seed", type=int, default=BENCHMARK_SEED, help=f"first episode seed (default {BENCHMARK_SEED})")
    p.add_argument(
        "--n-envs",
        type=int,
        default=32,
        help="native vector envs per policy (results do not depend on it; slots without an episode left idle, "
        "so more envs mean larger batches, fewer Python calls per episode)",
    )
    add_stiffness_range(p)
    p.add_argument("--out", type=Path, default=Path("results"))
    p.add_argument("--no-random", action="store_true", help="leave out the random policy (the floor)")
    p.add_argument(
        "--no-media", action="store_true", help="write only benchmark.md and episodes.csv (no plots, no GIFs)"
    )
    p.add_argument(
        "--ceiling-episodes",
        type=int,
        default=80,
        help="episodes per tier of the ceiling's privileged candidates (the first of --episodes' seeds; "
        "default 80; 0: no ceiling)",
    )
    p.add_argument(
        "--ablation-episodes",
        type=int,
        default=0,
        help="episodes per policy of `hard` with each condition group off (default 0: no ablation)",
    )
    p.add_argument(
        "--record-failures",
        type=int,
        default=0,
        metavar="N",
        help="record the first N failed episodes per tier and policy for rerun's viewer (OUT/recordings/*.rrd, "
        "linked from the report; needs the viewer extra)",
    )
    p.add_argument(
        "--ray",
        nargs="?",
        const="",
        default=None,
        metavar="auto|ADDRESS",
        help="run the episodes as Ray tasks: alone, on Ray started here; 'auto', on this machine's cluster; "
        "HOST:PORT, on that cluster's head",
    )
    p.add_argument(
        "--shard-size",
        type=int,
        default=25,
        help="episodes per Ray task (default 25; the report does not depend on it)",
    )
    return p


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    """The arguments, checked (a bad one exits with the usage)."""
    p = parser()
    a = p.parse_args(argv)
    if a.episodes < 1:
        p.error("--episodes must be at least 1")
    if a.n_envs < 1:
        p.error("--n-envs must be at least 1")
    if a.shard_size < 1:
        p.error("--shard-size must be at least 1")
    a.action_kwargs = action_kwargs(p, a)
    for flag in ("ceiling_episodes", "ablation_episodes", "record_failures"):
        if getattr(a, flag) < 0:
            p.error(f"--{flag.replace('_', '-')} must be at least 0")
    if a.ablation_episodes > min(a.ceiling_episodes, a.episodes):
        p.error(
            "--ablation-episodes must not exceed --ceiling-episodes and --episodes "
            "(its `hard` row reuses their episodes)"
        )
    return a


def run(a: argparse.Namespace, jobs: list[Job]) -> Results:
    """Every job's episodes (label → policy name → episodes, in the jobs' order), here or on Ray
    (``--ray``), with a progress bar and the throughput on stderr."""
    from tqdm import tqdm

    total = sum(len(j.seeds) for j in jobs)
    t0 = time.perf_counter()
    with tqdm(total=total, desc="episodes") as bar:
        if a.ray is not None:
            results = run_on_ray(a.ray or None, jobs, a.n_envs, a.shard_size, bar)
        else:
            results: Results = {}
            for j in jobs:
                eps = run_policy(j.policy, j.seeds, a.n_envs, bar, j.tier, overrides=j.overrides)
                results.setdefault(j.label, {})[j.policy.name] = eps
    wall = time.perf_counter() - t0
    print(f"{total} episodes in {wall:.1f} s ({total / wall:.2f} episodes/s)", file=sys.stderr)
    return results


def recorded_failures(a: argparse.Namespace, results: Results, policies: list[Policy]) -> list[str]:
    """Records the first ``--record-failures`` failed episodes per tier and policy; the report's
    section linking them."""
    from tqdm import tqdm

    from .recordings import record_failures, recordings_section

    with tqdm(desc="recording failures") as bar:
        found = record_failures(results, policies, a.record_failures, a.out, a.n_envs, bar)
    return recordings_section(found, a.out)


def split(done: Results, labels: list[str], names: list[str]) -> Results:
    """The episodes of ``names`` under ``labels`` (those that ran)."""
    return {t: {n: done[t][n] for n in names if n in done.get(t, {})} for t in labels}


def command_line(a: argparse.Namespace, tiers: list[str]) -> str:
    """The command the report names: the policies, episodes, seed and (when given) tiers."""
    tier_flags = "" if a.tier is None else " " + " ".join(f"--tier {t}" for t in tiers)
    policies = " ".join("--policy " + s for s in a.policy)
    extra = (
        ("" if a.stiffness_range is None else " --stiffness-range {:g} {:g}".format(*a.stiffness_range))
        + f" --ceiling-episodes {a.ceiling_episodes}"
        + (f" --ablation-episodes {a.ablation_episodes}" if a.ablation_episodes else "")
        + (f" --record-failures {a.record_failures}" if a.record_failures else "")
    )
    return f"python training/benchmark.py {policies} --episodes {a.episodes} --seed {a.seed}{tier_flags}{extra}"


def main(argv: list[str] | None = None) -> None:
    a = parse_args(argv)
    import torch

    torch.set_num_threads(1)  # one intra-op thread: the same floating-point sums on every machine
    a.out.mkdir(parents=True, exist_ok=True)
    specs = ([] if a.no_random or "random" in a.policy else ["random"]) + a.policy
    policies = [Policy(s, env_kwargs=a.action_kwargs) for s in specs]
    tiers = [t for t in TIERS if t in (a.tier or TIERS)]
    seeds = list(range(a.seed, a.seed + a.episodes))
    jobs = [Job(t, t, p, seeds) for t in tiers for p in policies]
    cseeds = seeds[: a.ceiling_episodes]
    jobs += ceiling_jobs(policies, tiers, cseeds) if cseeds else []
    jobs += ablation_jobs(policies, seeds[: a.ablation_episodes]) if a.ablation_episodes else []
    done = run(a, jobs)
    names = [pol.name for pol in policies]
    results = split(done, tiers, names)
    labels = [without(g) for g in GROUPS] if a.ablation_episodes else []
    privileged = {t: {n: e for n, e in done[t].items() if n not in names} for t in (tiers if cseeds else []) + labels}
    rows = {tier: {name: metrics(eps) for name, eps in res.items()} for tier, res in results.items()}
    ablation = split(done, labels, names)
    (a.out / "episodes.csv").write_text(episodes_csv({t: {**results[t], **privileged.get(t, {})} for t in tiers}))
    if labels:
        (a.out / "ablation.csv").write_text(episodes_csv({t: {**ablation[t], **privileged[t]} for t in labels}))
        ablated = (
            *ablation_rows({**results, **ablation}, privileged, policies, seeds[: a.ablation_episodes]),
            a.ablation_episodes,
        )
    if not a.no_media:
        plots(results, a.out)
        for tier in tiers:
            animation(policies, tier, seeds[0], a.out)
    ceiling = ceiling_rows({**results, **ablation}, privileged, policies)
    privileged_rows = {t: {n: metrics(e) for n, e in res.items()} for t, res in privileged.items()}
    report = markdown(
        rows,
        tiers,
        command_line(a, tiers),
        a.episodes,
        seeds,
        names,
        media=not a.no_media,
        ceiling=(ceiling, privileged_rows, len(cseeds)),
        ablation=ablated if labels else None,
        env_kwargs=a.action_kwargs,
        pairs=paired(results),
        shares=gap_shares(results, privileged, policies),
    )
    if a.record_failures:
        report += "\n" + "\n".join(recorded_failures(a, results, policies))
    (a.out / "benchmark.md").write_text(report)
    print(report)
