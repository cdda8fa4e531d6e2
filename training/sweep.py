"""Hyperparameter sweep of train.py's SB3 configs with Ray Tune and an ASHA scheduler.

    python training/sweep.py training/configs/sweep_ppo.yaml --out runs/sweep [--address ADDRESS]

Needs ``pip install ".[ray]"``. Every trial runs ``train.train`` (the function behind
``train.py``, not a copy) on the base config with the trial's values merged in; after each of its
fixed-seed evaluations it reports ``timesteps``, ``success_rate``, ``mean_return`` and ``score``
(``train.score``, which ranks train.py's ``best/``), and ASHA stops the weaker trials early on
the evaluation's ``success_rate`` at the rungs of ``timesteps``; the best trial is the one with
the highest success rate at any evaluation.

Sweep config keys (YAML): ``base`` (a train.py config, relative to the sweep file), ``overrides``
(values merged into the base for every trial, e.g. a smaller ``total_timesteps``),
``search_space`` (nested like the base config; a leaf is ``{loguniform: [lo, hi]}``,
``{uniform: [lo, hi]}``, ``{randint: [lo, hi]}``, ``{choice: [...]}`` or ``{grid: [...]}``),
``num_samples``, ``seed`` (the search's random state), ``cpus_per_trial`` (also the trial's
simulation threads), ``max_concurrent_trials``, ``asha`` (``grace_period_steps``,
``reduction_factor``).

Writes into ``--out``: ``trials.csv`` and ``trials.md`` (one row per trial: its values, steps
reached, last and best success and score, status), ``best_config.yaml`` (a complete train.py
config: ``python training/train.py OUT/best_config.yaml --out ...``) and ``tune/`` (Tune's
experiment directory: every trial's train.py outputs and results).
"""

from __future__ import annotations

import argparse
import copy
import csv
import sys
from pathlib import Path
from typing import Any

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
import train  # noqa: E402
from ray_cluster import connect  # noqa: E402

KEYS = {"base", "overrides", "search_space", "num_samples", "seed", "cpus_per_trial", "max_concurrent_trials", "asha"}
SAMPLERS = {"loguniform", "uniform", "randint", "choice", "grid"}


def merge(base: dict[str, Any], extra: dict[str, Any]) -> dict[str, Any]:
    """``base`` with ``extra``'s leaves written over it (nested dicts merged, not replaced)."""
    out = copy.deepcopy(base)
    for k, v in extra.items():
        out[k] = merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else copy.deepcopy(v)
    return out


def space(node: Any, path: str = "search_space") -> Any:
    """The Tune search space of a ``search_space`` node."""
    from ray import tune

    if not isinstance(node, dict) or not node:
        raise SystemExit(f"{path}: expected a mapping, got {node!r}")
    if is_sampler(node):
        ((kind, arg),) = node.items()
        if kind in ("choice", "grid"):
            if not isinstance(arg, list) or not arg:
                raise SystemExit(f"{path}.{kind}: expected a non-empty list, got {arg!r}")
            return tune.choice(arg) if kind == "choice" else tune.grid_search(arg)
        if not (
            isinstance(arg, list)
            and len(arg) == 2
            and all(isinstance(x, (int, float)) for x in arg)
            and arg[0] < arg[1]
        ):
            raise SystemExit(f"{path}.{kind}: expected [lo, hi] with lo < hi, got {arg!r}")
        return getattr(tune, kind)(*arg)
    return {k: space(v, f"{path}.{k}") for k, v in node.items()}


def is_sampler(v: Any) -> bool:
    return isinstance(v, dict) and len(v) == 1 and next(iter(v)) in SAMPLERS


def leaves(d: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """Dotted name → value of a nested config (a search-space sampler counts as one value)."""
    out: dict[str, Any] = {}
    for k, v in d.items():
        out |= leaves(v, f"{prefix}{k}.") if isinstance(v, dict) and v and not is_sampler(v) else {f"{prefix}{k}": v}
    return out


def load(path: Path) -> tuple[dict[str, Any], dict[str, Any]]:
    """The sweep config and its base train.py config (with the overrides merged in)."""
    sweep = yaml.safe_load(path.read_text())
    unknown = set(sweep) - KEYS
    if unknown:
        raise SystemExit(f"{path}: unknown sweep keys {sorted(unknown)}; accepted: {sorted(KEYS)}")
    for key in ("base", "search_space"):
        if key not in sweep:
            raise SystemExit(f"{path}: '{key}' is required")
    base = merge(train.load_config((path.parent / sweep["base"]).resolve()), sweep.get("overrides", {}))
    cpus = sweep.get("cpus_per_trial", 1)
    base["num_threads"], base["torch_threads"] = cpus, 1  # a trial uses the CPUs Tune gave it
    # SB3 and PinchEnv arguments may be absent from the base (their defaults); others must exist.
    free = ("hyperparams.", "env_kwargs.", "normalize.")
    unknown = {k for k in leaves(sweep["search_space"]) if k not in leaves(base) and not k.startswith(free)}
    if unknown:
        raise SystemExit(f"{path}: search_space names {sorted(unknown)}, which are not in the base config")
    return sweep, base


def trainable(params: dict[str, Any]) -> None:
    """One Tune trial: train.train on the base config with the trial's values."""
    from ray import tune

    cfg = merge(params["base"], params["trial"])
    out = Path(tune.get_context().get_trial_dir()) / "run"

    def report(timesteps: int, success: float, mean_return: float) -> None:
        tune.report(
            {
                "timesteps": timesteps,
                "success_rate": success,
                "mean_return": mean_return,
                "score": train.score(success, mean_return),
            }
        )

    train.train(cfg, out, report=report, progress_bar=False)


def table(results: Any, trial_keys: list[str]) -> list[dict[str, Any]]:
    rows = []
    for r in results:
        hist = r.metrics_dataframe
        got = hist is not None and len(hist) > 0
        rows.append(
            {
                "trial": (r.metrics or {}).get("trial_id", Path(r.path).name),
                **{k: leaves(r.config["trial"]).get(k) for k in trial_keys},
                "timesteps": int(hist["timesteps"].iloc[-1]) if got else 0,
                "success_rate": float(hist["success_rate"].iloc[-1]) if got else float("nan"),
                "best_success_rate": float(hist["success_rate"].max()) if got else float("nan"),
                "best_score": float(hist["score"].max()) if got else float("nan"),
                "status": "error"
                if r.error
                else (
                    "stopped by ASHA"
                    if got and int(hist["timesteps"].iloc[-1]) < r.config["base"]["total_timesteps"]
                    else "finished"
                ),
            }
        )
    return sorted(
        rows,
        key=lambda row: -row["best_success_rate"]
        if row["best_success_rate"] == row["best_success_rate"]
        else float("inf"),
    )


def write_tables(rows: list[dict[str, Any]], out: Path) -> None:
    cols = list(rows[0])
    with (out / "trials.csv").open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        w.writerows(rows)

    def cell(v: Any) -> str:
        return f"{v:.4g}" if isinstance(v, float) else str(v)

    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)] + [
        "| " + " | ".join(cell(r[c]) for c in cols) + " |" for r in rows
    ]
    (out / "trials.md").write_text("\n".join(lines) + "\n")


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("config", type=Path)
    p.add_argument("--out", type=Path, required=True)
    p.add_argument(
        "--address", default=None, help="Ray cluster: 'auto' or HOST:PORT (default: start Ray in this process)"
    )
    a = p.parse_args(argv)
    sweep, base = load(a.config)
    param_space = {"base": base, "trial": space(sweep["search_space"])}
    ray = connect(a.address)
    ray.cloudpickle.register_pickle_by_value(train)  # trials run train.py's code on any node
    from ray import tune
    from ray.tune.schedulers import ASHAScheduler
    from ray.tune.search.basic_variant import BasicVariantGenerator

    asha = sweep.get("asha", {})
    a.out.mkdir(parents=True, exist_ok=True)
    tuner = tune.Tuner(
        tune.with_resources(trainable, {"cpu": sweep.get("cpus_per_trial", 1)}),
        param_space=param_space,
        tune_config=tune.TuneConfig(
            metric="success_rate",
            mode="max",
            num_samples=sweep.get("num_samples", 4),
            max_concurrent_trials=sweep.get("max_concurrent_trials"),
            search_alg=BasicVariantGenerator(random_state=sweep.get("seed", 0)),
            scheduler=ASHAScheduler(
                time_attr="timesteps",
                max_t=base["total_timesteps"],
                grace_period=asha.get("grace_period_steps", base["eval"]["every_steps"]),
                reduction_factor=asha.get("reduction_factor", 2),
            ),
        ),
        run_config=tune.RunConfig(storage_path=str((a.out / "tune").resolve()), name="sweep", verbose=1),
    )
    results = tuner.fit()
    rows = table(results, sorted(leaves(sweep["search_space"])))
    write_tables(rows, a.out)
    best = results.get_best_result(metric="success_rate", mode="max", scope="all")
    if best.config is None or best.metrics is None:
        raise SystemExit(f"no trial reported an evaluation; see {a.out / 'tune'}")
    cfg = merge(best.config["base"], best.config["trial"])
    (a.out / "best_config.yaml").write_text(
        f"# best trial of {a.config} (success rate {best.metrics['success_rate']:.4f})\n"
        + yaml.safe_dump(cfg, sort_keys=False)
    )
    print((a.out / "trials.md").read_text())
    print(f"best config: {a.out / 'best_config.yaml'}")


if __name__ == "__main__":
    main()
