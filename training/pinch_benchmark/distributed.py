"""The episodes as Ray tasks: (tier, policy) seed lists in shards, the policy files shipped along."""

from __future__ import annotations

import sys
from dataclasses import asdict
from pathlib import Path
from typing import Any

from .ceiling import Job
from .policies import Policy
from .runner import Episode, NoProgress, Results, run_policy


def pack(spec: str) -> dict[str, bytes] | None:
    """The files a policy loads from (a Ray task on another node cannot read ours), or None."""
    from .policies import ENSEMBLE_FILE, PRIVILEGED, hand_written

    spec = spec.removeprefix(PRIVILEGED)  # a privileged policy loads its inner policy's files
    if spec == "random" or hand_written(spec):
        return None
    from tendon_env import rllib

    root = Path(spec)
    files = (
        [f for f in root.rglob("*") if f.is_file()]
        if rllib.is_exported(root) or (root / ENSEMBLE_FILE).is_file()
        else [root / n for n in ("model.zip", "vecnormalize.pkl", "config.yaml")]
    )
    return {str(f.relative_to(root)): f.read_bytes() for f in sorted(files)}


def run_shard(
    spec: str,
    files: dict[str, bytes] | None,
    seeds: list[int],
    n_envs: int,
    tier: str,
    overrides: dict[str, Any] | None = None,
    env_kwargs: dict[str, Any] | None = None,
) -> list[dict[str, Any]]:
    """One Ray task: ``run_policy`` on a shard of the seeds of one tier, with the policy unpacked
    from ``files`` (acting on an env with the action options ``env_kwargs``, ``Policy``'s);
    returns the episodes as dicts."""
    import tempfile

    import torch

    torch.set_num_threads(1)  # as the local run: the same floating-point sums
    with tempfile.TemporaryDirectory() as tmp:
        root = None
        if files is not None:
            root = Path(tmp)
            for rel, data in files.items():
                (root / rel).parent.mkdir(parents=True, exist_ok=True)
                (root / rel).write_bytes(data)
        policy = Policy(spec, root, env_kwargs)
        # One simulation thread: the task has one CPU (episodes do not depend on the thread count).
        eps = run_policy(policy, seeds, n_envs, NoProgress(), tier, num_threads=1, overrides=overrides)
        return [asdict(e) for e in eps]


def run_on_ray(address: str | None, jobs: list[Job], n_envs: int, shard_size: int, bar: Any) -> Results:
    """Every job's seeds in shards of ``shard_size``, one Ray task each (retried by Ray if its
    worker dies); the same episodes as the local run, whatever the shards (label → policy name →
    episodes, in the jobs' order)."""
    from ray_cluster import connect

    ray = connect(address)
    # A worker may run on a node without this checkout: ship the package's code with the tasks.
    # Registering the package covers every module in it (cloudpickle matches the name's prefix).
    ray.cloudpickle.register_pickle_by_value(sys.modules[__package__])
    task = ray.remote(num_cpus=1, max_retries=3)(run_shard)
    pending: dict[Any, tuple[str, str]] = {}
    files: dict[str, Any] = {}
    for j in jobs:
        if j.policy.spec not in files:
            files[j.policy.spec] = ray.put(pack(j.policy.spec))
        for k in range(0, len(j.seeds), shard_size):
            shard = j.seeds[k : k + shard_size]
            ref = task.remote(
                j.policy.spec, files[j.policy.spec], shard, n_envs, j.tier, j.overrides, j.policy.env_kwargs
            )
            pending[ref] = (j.label, j.policy.name)
    collected: dict[tuple[str, str], list[Episode]] = {(j.label, j.policy.name): [] for j in jobs}
    while pending:
        done, _ = ray.wait(list(pending), num_returns=1)
        for ref in done:
            eps = [Episode(**d) for d in ray.get(ref)]
            collected[pending.pop(ref)].extend(eps)
            bar.update(len(eps))
    results: Results = {}
    for (label, name), eps in collected.items():
        results.setdefault(label, {})[name] = sorted(eps, key=lambda e: e.seed)
    return results
