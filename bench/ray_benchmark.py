"""Benchmark throughput (episodes/s) of training/benchmark.py: the local process, Ray on one
node (``--ray``: Ray started in the benchmark's process with the machine's CPUs) and a two-node
local cluster (``ray start`` nodes on 127.0.0.1 with 1 CPU each), interleaved.

    python bench/ray_benchmark.py [--episodes 50] [--rounds 3] [--shard-size 25]

Each run evaluates the scripted grasp and the shipped PPO policy on ``--episodes`` episodes of the
nominal and default tiers (the main command runs every tier, with a random policy too, on 200).
Prints every run and the medians; the reports of all runs must be identical (checked). Needs ``pip
install ".[ray]"``.
"""

from __future__ import annotations

import argparse
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "training"))
from ray_cluster import local_cluster  # noqa: E402


def run(out: Path, episodes: int, extra: list[str], env: dict[str, str] | None = None) -> float:
    cmd = [
        sys.executable,
        str(ROOT / "training" / "benchmark.py"),
        "--policy",
        "scripted",
        "--policy",
        str(ROOT / "training" / "policies" / "ppo_pinch"),
        "--episodes",
        str(episodes),
        "--tier",
        "nominal",
        "--tier",
        "default",
        "--no-random",
        "--out",
        str(out),
        *extra,
    ]
    r = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(r.stderr[-3000:])
    return float(re.search(r"episodes in [\d.]+ s \(([\d.]+) episodes/s\)", r.stderr).group(1))


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--episodes", type=int, default=50)
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--shard-size", type=int, default=25)
    a = p.parse_args()
    shard = ["--shard-size", str(a.shard_size)]
    rates: dict[str, list[float]] = {"local process": [], "ray, 1 node": [], "ray, 2-node local cluster": []}
    with tempfile.TemporaryDirectory() as tmp, local_cluster(nodes=2, cpus_per_node=1) as cluster:
        reports = []
        for k in range(a.rounds):
            for name, extra, env in [
                ("local process", [], None),
                ("ray, 1 node", ["--ray", *shard], None),
                ("ray, 2-node local cluster", ["--ray", cluster.address, *shard], cluster.env),
            ]:
                out = Path(tmp) / f"{k}-{len(reports)}"
                rates[name].append(run(out, a.episodes, extra, env))
                reports.append((out / "benchmark.md").read_text())
                print(f"round {k + 1}: {name}: {rates[name][-1]:.2f} episodes/s", flush=True)
        assert all(r == reports[0] for r in reports), "the reports differ"
    total = 4 * a.episodes
    print(
        f"\n{total} episodes per run (2 policies × the nominal and default tiers × {a.episodes}), "
        f"medians of {a.rounds} interleaved rounds; reports identical"
    )
    base = statistics.median(rates["local process"])
    for name, r in rates.items():
        print(f"  {name:28s} {statistics.median(r):7.2f} episodes/s  ({statistics.median(r) / base:.2f}× local)")


if __name__ == "__main__":
    main()
