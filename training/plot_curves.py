"""Success over env steps and over wall time of several training runs in one figure.

    python training/plot_curves.py runs/rllib_ppo training/policies/ppo_pinch --out curves.png [--label NAME ...]

Each run is a directory with the ``eval.csv`` that train.py and train_rllib.py write (the same
fixed-seed evaluation), or such a CSV itself (e.g. ``results/rllib_vs_sb3/rllib_eval.csv``);
labels default to the directory or file names.
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("runs", type=Path, nargs="+")
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--label", action="append", default=[], help="one per run, in order")
    a = p.parse_args(argv)
    if a.label and len(a.label) != len(a.runs):
        p.error("give one --label per run, or none")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 2, figsize=(9, 3.2), sharey=True)
    for run, label in zip(a.runs, a.label or [r.stem if r.suffix == ".csv" else r.name for r in a.runs]):
        log = run if run.suffix == ".csv" else run / "eval.csv"
        if not log.is_file():
            raise SystemExit(f"{run}: no eval.csv (not a train.py / train_rllib.py output)")
        with log.open() as f:
            rows = list(csv.DictReader(f))
        success = [float(r["success_rate"]) for r in rows]
        ax[0].plot([int(r["timesteps"]) for r in rows], success, marker="o", label=label)
        ax[1].plot([float(r["wall_s"]) / 60 for r in rows], success, marker="o", label=label)
    ax[0].set(xlabel="env steps", ylabel="success rate (fixed evaluation seeds)", ylim=(-0.02, 1.02))
    ax[0].ticklabel_format(axis="x", style="sci", scilimits=(0, 0))
    ax[1].set(xlabel="wall time [min]")
    for x in ax:
        x.axhline(0.9, color="grey", ls="--", lw=1)
        x.grid(alpha=0.3)
    ax[1].legend(fontsize=8)
    fig.tight_layout()
    a.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(a.out, dpi=110)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
