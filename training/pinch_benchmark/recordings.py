"""Recorded episodes (``tendon_env.record``) of benchmark policies: one episode of a policy on a
tier and seed, as ``training/view.py`` and ``benchmark.py --record-failures`` write them."""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import gymnasium as gym
import numpy as np

from tendon_env.envs.pinch import TIER_IDS
from tendon_env.record import RecordEpisode

from .runner import Batch

if TYPE_CHECKING:
    from .policies import Policy
    from .runner import Episode, Results


@dataclass
class Recording:
    """A recorded episode: its file, its outcome and its grip-force trace."""

    path: Path
    seed: int
    success: bool
    force: list[float]


def record_episode(
    policy: Policy,
    tier: str,
    seed: int,
    path: Path,
    batch: int = 1,
    overrides: dict[str, Any] | None = None,
) -> Recording:
    """Runs ``policy`` on episode ``seed`` of ``tier`` and writes it to ``path``. The policy acts on
    ``batch`` rows (the episode in row 0), as in a benchmark run of ``batch`` envs."""
    # gym.make: the registered time limit ends the episode as in the benchmark.
    options = {**policy.env_kwargs, **(overrides or {})}  # the policy's action, then the task's fields
    env = gym.make(TIER_IDS[tier], observation_mode=policy.observation_mode, **options)
    rec = RecordEpisode(env, path, header={"title": f"{policy.name} on `{tier}`, seed {seed}", "policy": policy.name})
    rows = Batch(env.observation_space, batch)
    obs, _ = rec.reset(seed=seed)
    rows.set(0, obs)
    state, starts, seeds = None, np.zeros(batch, bool), np.full(batch, seed, np.int64)
    starts[0] = True
    force, success = [], False
    while True:
        action, state = policy.act(rows.obs(), state, starts, seeds)
        starts[0] = False
        obs, _, term, trunc, info = rec.step(np.asarray(action[0], np.float32))
        rows.set(0, obs)
        force.append(float(info["grip_force_n"]))
        if term or trunc:
            success = bool(info["is_success"])
            break
    rec.close()
    return Recording(Path(path), seed, success, force)


def slug(name: str) -> str:
    """A file-name part of a policy name (``ppo+scripted:ppo_residual_pinch`` → ``ppo-scripted-ppo_residual_pinch``)."""
    return re.sub(r"[^A-Za-z0-9_.]+", "-", name).strip("-")


def record_failures(
    results: Results, policies: list[Policy], n: int, out: Path, batch: int, progress: Any = None
) -> dict[str, dict[str, list[tuple[Recording, bool]]]]:
    """The first ``n`` failed episodes per tier and policy, recorded to ``out/recordings/``; each
    with whether its re-run reproduced the benchmark's episode (its grip-force trace, bit for bit)."""
    found: dict[str, dict[str, list[tuple[Recording, bool]]]] = {}
    for tier, res in results.items():
        for pol in policies:
            failed: list[Episode] = [e for e in res.get(pol.name, []) if not e.success][:n]
            for e in failed:
                path = out / "recordings" / f"{tier}-{slug(pol.name)}-seed{e.seed}.rrd"
                r = record_episode(pol, tier, e.seed, path, batch=batch)
                found.setdefault(tier, {}).setdefault(pol.name, []).append((r, r.force == e.force))
                if progress is not None:
                    progress.update(1)
    return found


def recordings_section(found: dict[str, dict[str, list[tuple[Recording, bool]]]], out: Path) -> list[str]:
    """The report's links to the recorded failures (``rerun FILE`` opens one)."""
    lines = [
        "## Recorded failures",
        "",
        "The first failed episodes of each policy per tier, recorded for rerun's timeline viewer "
        '(`pip install "tendon_env[viewer]"`, then `rerun FILE`): the scene in 3-D, tendon forces, x_d / f_d, '
        "grip force against the target, the disturbance and the reward terms, step by step.",
        "",
    ]
    for tier, by_policy in found.items():
        for name, recs in by_policy.items():
            links = ", ".join(
                f"[seed {r.seed}]({r.path.relative_to(out).as_posix()})" + ("" if same else " (re-run differs)")
                for r, same in recs
            )
            lines.append(f"- `{tier}`, {name}: {links}")
    return [*lines, ""]
