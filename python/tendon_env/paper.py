"""Figs. 5–9 of the paper (Sect. V) regenerated through the research environments.

``python -m tendon_env.paper OUT_DIR [--seconds S]`` steps ``FingerJoint-v0`` /
``FingerCartesian-v0`` (``action_scale="si"``) on the paper's plants, commanding one target from
the rest state returned by ``reset()`` and holding it for every 20 ms step. The 1 kHz ticks of
all steps are concatenated into the traces (t = 0 is the rest state):

- Fig. 5 — joint angles, free space (``paper_free``): q_d of joint 3 +0.1 rad; generic (21) vs
  torque control (9) with τ_dq.
- Fig. 6 — joint torques, clamped (``paper_clamped``): q_d = rest q, τ_d of joint 3 +0.02 N·m;
  generic vs position_contact and position (17).
- Fig. 7 — endpoint position, free space: x_d +5 mm along z; generic (31) vs transpose Jᵀf_dx.
- Fig. 8 — endpoint force, clamped: x_d = rest tip position, f_d +1 N along z; generic vs
  position_contact.
- Fig. 9 — joint angles during a long (5 × S) free-space x_d step: generic, transpose and
  generic_nullspace (32); only (32) avoids a drift in the null space of J.

Each figure gets ``<name>.csv`` (long format ``law,t_s,<desired>,<actual>``; Fig. 9 has no
desired joint angles) and ``<name>.png``. The coupling table (peak |Δ| of each non-stepped
component over peak |Δ| of the stepped one; for Fig. 9 the null-space drift
‖(I − J⁺J)(q_end − q₀)‖ in rad, J at q_end) is printed and returned by :func:`generate`.
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from . import control

JOINT, AXIS = 2, 2  # joint 3 (PIP) and z: the paper's single-component steps
Q_STEP, TAU_STEP, X_STEP, F_STEP = 0.1, 0.02, 0.005, 1.0  # rad, N·m, m, N
DEFAULT_SECONDS = 0.6
LONG_FACTOR = 5.0  # Fig. 9 runs LONG_FACTOR × seconds (3 s by default)
_J, _C = "tendon_env/FingerJoint-v0", "tendon_env/FingerCartesian-v0"
_Q, _TAU, _X, _F = ("q1", "q2", "q3", "q4"), ("tau1", "tau2", "tau3", "tau4"), ("x", "y", "z"), ("fx", "fy", "fz")

# Per figure: env and plant, laws, stepped component k, tick key and columns of the actual trace,
# desired (CSV columns, slice of the action), plot unit and scale, title.
FIGURES: list[dict[str, Any]] = [
    dict(
        fig="fig5",
        name="fig5_joint_position_free",
        env=_J,
        plant="paper_free",
        laws=("generic", "torque"),
        k=JOINT,
        key="tick_q",
        cols=_Q,
        desired=(("q_d1", "q_d2", "q_d3", "q_d4"), slice(0, 4)),
        unit="rad",
        scale=1.0,
        title="Fig. 5. Desired and actual joint angles, free space: generic (21) vs torque control (9) with τ_dq",
    ),
    dict(
        fig="fig6",
        name="fig6_joint_torque_contact",
        env=_J,
        plant="paper_clamped",
        laws=("generic", "position_contact", "position"),
        k=JOINT,
        key="tick_tau",
        cols=_TAU,
        desired=(("tau_d1", "tau_d2", "tau_d3", "tau_d4"), slice(4, 8)),
        unit="N·m",
        scale=1.0,
        title="Fig. 6. Desired and actual joint torques in contact: generic (21) vs position control",
    ),
    dict(
        fig="fig7",
        name="fig7_endpoint_position_free",
        env=_C,
        plant="paper_free",
        laws=("generic", "transpose"),
        k=AXIS,
        key="tick_tip_position",
        cols=_X,
        desired=(("x_d", "y_d", "z_d"), slice(0, 3)),
        unit="mm",
        scale=1e3,
        title="Fig. 7. Desired and actual endpoint position, free space: generic (31) vs τ_c = Jᵀf_dx",
    ),
    dict(
        fig="fig8",
        name="fig8_endpoint_force_contact",
        env=_C,
        plant="paper_clamped",
        laws=("generic", "position_contact"),
        k=AXIS,
        key="tick_tip_force",
        cols=_F,
        desired=(("f_dx", "f_dy", "f_dz"), slice(3, 6)),
        unit="N",
        scale=1.0,
        title="Fig. 8. Desired and actual endpoint force in contact: generic (31) vs position control",
    ),
    dict(
        fig="fig9",
        name="fig9_joint_drift_free",
        env=_C,
        plant="paper_free",
        laws=("generic", "transpose", "generic_nullspace"),
        k=None,
        key="tick_q",
        cols=_Q,
        desired=None,
        unit="rad",
        scale=1.0,
        title="Fig. 9. Actual joint angles, endpoint control in free space: generic (31), Jᵀf_dx, combined (32)",
    ),
]


def _action(spec: dict[str, Any], rest: dict[str, np.ndarray]) -> np.ndarray:
    """The step's SI action from the rest state: [q_d, τ_d] or [x_d, f_d]."""
    if spec["env"] == _J:
        a = np.concatenate([rest["q"], np.zeros(4)])
        a[JOINT if spec["plant"] == "paper_free" else 4 + JOINT] += (
            Q_STEP if spec["plant"] == "paper_free" else TAU_STEP
        )
    else:
        a = np.concatenate([rest["tip_position"], np.zeros(3)])
        a[AXIS if spec["plant"] == "paper_free" else 3 + AXIS] += X_STEP if spec["plant"] == "paper_free" else F_STEP
    return a


def _run(
    spec: dict[str, Any], law: str, seconds: float, bar: Any
) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """One step response: (action, t_s, concatenated tick arrays)."""
    env = gym.make(spec["env"], controller=law, plant=spec["plant"], action_scale="si", max_episode_steps=10**9)
    try:
        _, rest = env.reset(seed=0)
        a = _action(spec, rest)
        box = env.action_space
        if not (np.all(a >= box.low) and np.all(a <= box.high)):
            raise ValueError(f"{spec['fig']} action {a} outside the action space {box}")
        n = max(1, round(seconds / env.unwrapped.dt))
        ticks: dict[str, list[np.ndarray]] = {}
        for _ in range(n):
            *_, info = env.step(a)
            for key in ("tick_q", "tick_tau", "tick_tip_position", "tick_tip_force"):
                ticks.setdefault(key, []).append(np.asarray(info[key], dtype=np.float64))
            if bar is not None:
                bar.update(1)
        out = {k: np.concatenate(v) for k, v in ticks.items()}
        t = np.arange(len(out["tick_q"])) * (env.unwrapped.dt / len(ticks["tick_q"][0]))
        return a, t, out
    finally:
        env.close()


def _coupling(actual: np.ndarray, k: int, cols: tuple[str, ...]) -> dict[str, float]:
    peak = np.max(np.abs(actual - actual[0]), axis=0)
    return {c: float(peak[i] / peak[k]) for i, c in enumerate(cols) if i != k}


def _nullspace_drift(q: np.ndarray) -> float:
    dq = q[-1] - q[0]
    j, jp = control.jacobian(q[-1]), control.jacobian_pinv(q[-1])
    return float(np.linalg.norm(dq - jp @ (j @ dq)))


def _write_csv(path: Path, spec: dict[str, Any], runs: dict[str, tuple]) -> None:
    dname = spec["desired"]
    dcols = list(dname[0]) if dname else []
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["law", "t_s", *dcols, *spec["cols"]])
        for law, (a, t, ticks) in runs.items():
            desired = a[dname[1]] if dname else np.zeros(0)
            for ti, row in zip(t, ticks[spec["key"]]):
                w.writerow([law, f"{ti:.4f}", *(f"{v:.9e}" for v in desired), *(f"{v:.9e}" for v in row)])


def _plot(path: Path, spec: dict[str, Any], runs: dict[str, tuple]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cols, s = spec["cols"], spec["scale"]
    fig, axes = plt.subplots(len(cols), 1, figsize=(8, 1.9 * len(cols) + 1), sharex=True)
    for i, (law, (_, t, ticks)) in enumerate(runs.items()):
        for c, ax in enumerate(axes):
            ax.plot(t, ticks[spec["key"]][:, c] * s, color=f"C{i}", label=law)
    if spec["desired"]:  # the same target for every law (same rest state)
        a, t, _ = next(iter(runs.values()))
        for c, ax in enumerate(axes):
            ax.plot(t, np.full_like(t, a[spec["desired"][1]][c] * s), "k--", lw=1.2, label="desired")
    spans = [np.ptp(np.concatenate([ln.get_ydata() for ln in ax.get_lines()])) for ax in axes]
    floor = 0.1 * max(spans)  # flat components (rounding noise) shown at a readable scale
    for c, ax in enumerate(axes):
        if spans[c] < floor:
            mid = np.mean(ax.get_ylim())
            ax.set_ylim(mid - floor / 2, mid + floor / 2)
        ax.set_ylabel(f"{cols[c]} [{spec['unit']}]")
        ax.grid(True, alpha=0.3)
        ax.ticklabel_format(axis="y", useOffset=False)
    axes[-1].set_xlabel("t [s]")
    axes[0].legend(fontsize=7, ncol=2, loc="best")
    fig.suptitle(spec["title"], fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def generate(
    out_dir: str | Path, seconds: float | None = None, *, progress: bool = True
) -> dict[str, dict[str, dict[str, float]]]:
    """Writes the five CSV/PNG pairs into ``out_dir`` and returns the coupling table.

    ``seconds`` is the duration of Figs. 5–8 (default 0.6 s); Fig. 9 lasts ``LONG_FACTOR`` times
    as long. Table: ``{"fig5": {"torque": {"q1": ratio, ...}, ...}, ..., "fig9": {law:
    {"nullspace_drift_rad": value}}}``.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    secs = DEFAULT_SECONDS if seconds is None else float(seconds)
    if secs <= 0:
        raise ValueError(f"seconds must be positive, got {secs}")
    dur = {spec["fig"]: secs * (LONG_FACTOR if spec["fig"] == "fig9" else 1.0) for spec in FIGURES}
    bar = None
    if progress:
        try:
            from tqdm import tqdm

            bar = tqdm(
                total=sum(round(dur[s["fig"]] / 0.02) * len(s["laws"]) for s in FIGURES),
                unit="step",
                desc="paper figures",
            )
        except ImportError:
            pass
    table: dict[str, dict[str, dict[str, float]]] = {}
    try:
        for spec in FIGURES:
            runs = {law: _run(spec, law, dur[spec["fig"]], bar) for law in spec["laws"]}
            _write_csv(out / f"{spec['name']}.csv", spec, runs)
            _plot(out / f"{spec['name']}.png", spec, runs)
            table[spec["fig"]] = {
                law: {"nullspace_drift_rad": _nullspace_drift(ticks["tick_q"])}
                if spec["k"] is None
                else _coupling(ticks[spec["key"]], spec["k"], spec["cols"])
                for law, (_, _, ticks) in runs.items()
            }
    finally:
        if bar is not None:
            bar.close()
    return table


def format_table(table: dict[str, dict[str, dict[str, float]]]) -> str:
    lines = ["figure  law                  coupling (peak |Δ other| / peak |Δ stepped|)"]
    for fig, laws in table.items():
        for law, vals in laws.items():
            if "nullspace_drift_rad" in vals:
                lines.append(f"{fig:<7} {law:<20} null-space drift {vals['nullspace_drift_rad']:.4e} rad")
            else:
                lines.append(f"{fig:<7} {law:<20} " + "  ".join(f"{c}:{v:.4f}" for c, v in vals.items()))
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="python -m tendon_env.paper", description=__doc__.splitlines()[0])
    ap.add_argument("out_dir", type=Path)
    ap.add_argument(
        "--seconds",
        type=float,
        default=None,
        help=f"duration of Figs. 5–8 [s] (default {DEFAULT_SECONDS}); Fig. 9 is {LONG_FACTOR:g}× longer",
    )
    args = ap.parse_args(argv)
    print(format_table(generate(args.out_dir, args.seconds)))
    print(f"wrote 5 CSV/PNG pairs to {args.out_dir}")


if __name__ == "__main__":
    main()
