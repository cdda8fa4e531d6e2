"""The graded Pinch-v1 benchmark's command (``python training/benchmark.py --help``); the code is
the package ``pinch_benchmark`` beside it. Importable with ``training/`` on ``sys.path``: it
re-exports the package's public names (``from benchmark import Policy, disjoint, wilson``)."""

from __future__ import annotations

from pinch_benchmark.cli import main
from pinch_benchmark.distributed import pack, run_on_ray, run_shard
from pinch_benchmark.media import PANELS, animation, plots
from pinch_benchmark.policies import Policy
from pinch_benchmark.report import HEADER, episodes_csv, markdown, paired_table, separations, summary, table
from pinch_benchmark.runner import Episode, drawn_conditions, run_policy
from pinch_benchmark.stats import (
    disjoint,
    force_rms,
    mcnemar,
    metrics,
    paired,
    separating_pairs,
    success_curve,
    time_to_stable,
    wilson,
)

__all__ = [
    "HEADER",
    "PANELS",
    "Episode",
    "Policy",
    "animation",
    "disjoint",
    "drawn_conditions",
    "episodes_csv",
    "force_rms",
    "main",
    "markdown",
    "mcnemar",
    "metrics",
    "paired",
    "paired_table",
    "pack",
    "plots",
    "run_on_ray",
    "run_policy",
    "run_shard",
    "separating_pairs",
    "separations",
    "success_curve",
    "summary",
    "table",
    "time_to_stable",
    "wilson",
]

if __name__ == "__main__":
    main()
