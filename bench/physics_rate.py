"""The physics-rate study: rapier at 1 kHz (the default) against 500 Hz with the motors,
springs and inner loop still at 1 kHz (``timing.ticks_per_physics_step = 2``), with and without
the implicit tendon springs (``timing.implicit_tendon_springs``, rapier patch 0003).

    python bench/physics_rate.py [--episodes 400] [--tier hard ...] [--seed 500000]

For each setting: the scripted grasp's success per tier (Wilson 95 % interval) and its median
grip-force RMS error, the same episodes as ``training/benchmark.py``'s rows (validation seeds by
default), and the episodes per second of that run. The verdicts are the acceptance of the study:
success within the 1 kHz interval or above, grip-force RMS error within 10 % of the 1 kHz figure.
The settings also vary rapier's PGS sweeps per physics step (``timing.solver_pgs_iterations``),
and two references step rapier at 2 and 4 kHz (``--setting "4 kHz (reference)"``; slow).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "training"))

from tqdm import tqdm  # noqa: E402

from pinch_benchmark.policies import Policy  # noqa: E402
from pinch_benchmark.runner import run_policy  # noqa: E402
from pinch_benchmark.stats import metrics  # noqa: E402
from tendon_env.envs.pinch import TIERS  # noqa: E402

IMPLICIT_500_HZ = {"ticks_per_physics_step": 2, "implicit_tendon_springs": True}
SETTINGS: dict[str, dict[str, Any]] = {
    "1 kHz": {},
    "500 Hz, implicit springs": IMPLICIT_500_HZ,
    "500 Hz, semi-implicit": {"ticks_per_physics_step": 2},
    # rapier's warm-started contact solve converges over steps: 2 sweeps per 2 ms step leave it
    # short of the 1 kHz setting's (the same f_d presses > 1 N harder open loop).
    **{
        f"500 Hz, implicit springs, {k} PGS iterations": {**IMPLICIT_500_HZ, "solver_pgs_iterations": k}
        for k in (4, 6, 8)
    },
    # References: rapier at 2 and 4 kHz (the spring torques recomputed every physics step), to
    # tell which setting is nearer the converged physics where it differs from 1 kHz.
    "2 kHz (reference)": {"physics_substeps": 2},
    "4 kHz (reference)": {"physics_substeps": 4},
}
#: What runs without ``--setting``: 1 kHz and the 500 Hz candidates (the references are slow).
DEFAULT_SETTINGS = [
    "1 kHz",
    "500 Hz, implicit springs",
    "500 Hz, implicit springs, 6 PGS iterations",
    "500 Hz, implicit springs, 8 PGS iterations",
]


def study(tiers: list[str], episodes: int, seed: int, settings: list[str]) -> dict[str, dict[str, dict]]:
    """setting → tier → the scripted grasp's metrics row, plus ``episodes_per_s``."""
    seeds = list(range(seed, seed + episodes))
    out: dict[str, dict[str, dict]] = {}
    with tqdm(total=len(tiers) * len(settings) * episodes, desc="episodes") as bar:
        for name in settings:
            timing = SETTINGS[name]
            over = {"sim_params": {"timing": timing}} if timing else None
            for tier in tiers:
                t0 = time.perf_counter()
                eps = run_policy(Policy("scripted"), seeds, 8, bar, tier, num_threads=1, overrides=over)
                row = metrics(eps)
                row["episodes_per_s"] = episodes / (time.perf_counter() - t0)
                out.setdefault(name, {})[tier] = row
    return out


def table(rows: dict[str, dict[str, dict]], base: str = "1 kHz") -> str:
    """Markdown: one line per setting and tier, with the verdicts against ``base``."""
    lines = [
        "| setting | tier | success [95 % CI] | grip RMS error [N] | episodes/s | holds |",
        "|---|---|---|---|---|---|",
    ]
    for name, tiers in rows.items():
        for tier, r in tiers.items():
            b = rows[base][tier]
            ok_success = r["success"] >= b["ci_lo"]
            ok_rms = abs(r["force_rms_n"] - b["force_rms_n"]) <= 0.1 * b["force_rms_n"]
            verdict = "—" if name == base else ("yes" if ok_success and ok_rms else "**no**")
            lines.append(
                f"| {name} | {tier} | {r['success']:.3f} [{r['ci_lo']:.3f}, {r['ci_hi']:.3f}] "
                f"| {r['force_rms_n']:.3f} | {r['episodes_per_s']:.1f} | {verdict} |"
            )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--tier", action="append", choices=list(TIERS), help="a tier (repeatable; default: all)")
    p.add_argument("--episodes", type=int, default=400, help="episodes per tier and setting (default 400)")
    p.add_argument("--seed", type=int, default=500_000, help="first episode seed (default 500000, validation)")
    p.add_argument(
        "--setting",
        action="append",
        choices=list(SETTINGS),
        help="a setting (repeatable; default: 1 kHz and the 500 Hz candidates)",
    )
    p.add_argument("--json", type=Path, help="also write the rows as JSON here")
    a = p.parse_args(argv)
    if a.episodes < 1:
        p.error("--episodes must be at least 1")
    settings = ["1 kHz"] + [s for s in (a.setting or DEFAULT_SETTINGS) if s != "1 kHz"]
    rows = study([t for t in TIERS if t in (a.tier or TIERS)], a.episodes, a.seed, settings)
    if a.json:
        a.json.write_text(json.dumps(rows, indent=1))
    print(table(rows))


if __name__ == "__main__":
    main()
