"""Seed ensembles: one member trained per seed of a config's ``ensemble_seeds``, deployed as one
policy that averages the members' network actions (``pinch_benchmark.policies.Policy`` reads the
``ensemble.yaml`` this writes).

    python training/train.py training/configs/ppo_residual_pinch.yaml --out runs/ppo_residual_pinch [--jobs 2]

Why: one run's ``best/`` is one checkpoint of one seed, chosen on a 160-episode evaluation
(±0.075 at 95 %), and on `hard` the spread between seeds and between the checkpoints of one run is
as large as the gain of a better config (training/policies/ppo_residual_pinch/README.md). The mean
of several seeds' residuals averages that draw away instead of betting on it.

Each member is ``train.py`` on the config with ``seed: k`` and without ``ensemble_seeds``, in its
own process (one core each: ``num_threads`` and ``torch_threads`` of the config), ``--jobs`` at a
time; a member's result does not depend on what runs beside it. Writes into ``--out``:
``config.yaml`` (as run), ``seed<k>/`` (each member's ``train.py`` output and ``train.log``),
``ensemble.yaml`` (the members' ``best/``, so ``--out`` is loadable by benchmark.py) and ``best/``
(self-contained, what is shipped: ``ensemble.yaml``, ``config.yaml`` and per member its ``best/``
files, ``eval.csv`` and ``learning_curve.png``), and ``learning_curve.png`` (every member's
evaluation curve).
"""

from __future__ import annotations

import csv
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import yaml

from pinch_benchmark.policies import ENSEMBLE_FILE

#: Of a member's training output, what the shipped ensemble keeps beside its ``best/`` files.
MEMBER_RECORDS = ("eval.csv", "learning_curve.png")


def member_config(cfg: dict[str, Any], seed: int) -> dict[str, Any]:
    """The config of the member of ``seed``: the ensemble's with that seed, in the same key order."""
    out = {"seed": seed} if "seed" not in cfg else {}
    for k, v in cfg.items():
        if k != "ensemble_seeds":
            out[k] = seed if k == "seed" else v
    return out


def _evaluated_steps(run: Path) -> int:
    """The newest evaluation's step count in ``run/eval.csv`` (0 before the first)."""
    try:
        with (run / "eval.csv").open() as f:
            rows = list(csv.DictReader(f))
    except FileNotFoundError:
        return 0
    return int(rows[-1]["timesteps"]) if rows else 0


def train_ensemble(cfg: dict[str, Any], out: Path, jobs: int | None = None, resume: bool = False) -> None:
    """Trains every member of ``cfg["ensemble_seeds"]`` into ``out`` (see the module docstring)."""
    from tqdm import tqdm

    seeds = list(cfg["ensemble_seeds"])
    jobs = max(1, min(jobs or os.cpu_count() or 1, len(seeds)))
    out.mkdir(parents=True, exist_ok=True)
    (out / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    runs = {k: out / f"seed{k}" for k in seeds}
    todo, running, failed = list(seeds), {}, []
    total = cfg["total_timesteps"] * len(seeds)
    t0 = time.time()
    with tqdm(total=total, desc=f"{len(seeds)} members, {jobs} at a time", unit="step", unit_scale=True) as bar:
        while todo or running:
            while todo and len(running) < jobs:
                k = todo.pop(0)
                runs[k].mkdir(parents=True, exist_ok=True)
                (runs[k] / "member.yaml").write_text(yaml.safe_dump(member_config(cfg, k), sort_keys=False))
                cmd = [sys.executable, str(Path(__file__).with_name("train.py")), str(runs[k] / "member.yaml")]
                cmd += ["--out", str(runs[k]), "--no-progress"] + (["--resume"] if resume else [])
                log = (runs[k] / "train.log").open("w")
                running[k] = (subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT), log)
            time.sleep(2.0)
            for k, (proc, log) in list(running.items()):
                if proc.poll() is not None:
                    log.close()
                    del running[k]
                    if proc.returncode != 0:
                        failed.append(k)
            bar.n = min(total, sum(_evaluated_steps(r) for r in runs.values()))
            bar.refresh()
    if failed:
        logs = ", ".join(str(runs[k] / "train.log") for k in failed)
        raise SystemExit(f"ensemble members of seeds {failed} failed; see {logs}")
    write_ensemble(cfg, out, runs)
    print(f"trained {len(seeds)} members in {time.time() - t0:.0f} s; the ensemble of their best/ is {out / 'best'}")


def write_ensemble(cfg: dict[str, Any], out: Path, runs: dict[int, Path]) -> None:
    """``out/ensemble.yaml`` over the members' ``best/``, the self-contained ``out/best/`` and
    the members' curves in one plot."""
    members = {k: r.relative_to(out) for k, r in runs.items()}
    (out / ENSEMBLE_FILE).write_text(yaml.safe_dump({"members": [f"{m}/best" for m in members.values()]}))
    best = out / "best"
    if best.exists():
        shutil.rmtree(best)
    best.mkdir()
    for k, run in runs.items():
        shutil.copytree(run / "best", best / members[k])
        for name in MEMBER_RECORDS:
            if (run / name).is_file():
                shutil.copy(run / name, best / members[k] / name)
    (best / ENSEMBLE_FILE).write_text(yaml.safe_dump({"members": [str(m) for m in members.values()]}))
    (best / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    plot_members(out, runs)
    shutil.copy(out / "learning_curve.png", best / "learning_curve.png")


def plot_members(out: Path, runs: dict[int, Path]) -> None:
    """``out/learning_curve.png``: each member's evaluation success against env steps."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.4))
    for k, run in runs.items():
        with (run / "eval.csv").open() as f:
            rows = list(csv.DictReader(f))
        steps, success = [int(r["timesteps"]) for r in rows], [float(r["success_rate"]) for r in rows]
        ax.plot(steps, success, marker="o", label=f"seed {k}")
    ax.set(xlabel="env steps", ylabel="success rate", title="members' evaluation (fixed seeds)")
    ax.ticklabel_format(axis="x", style="sci", scilimits=(0, 0))
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "learning_curve.png", dpi=110)
    plt.close(fig)
