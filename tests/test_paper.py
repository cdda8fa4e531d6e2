"""Figs. 5–9 regenerated through the research envs (`python -m tendon_env.paper`)."""

from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("matplotlib")

from tendon_env import paper  # noqa: E402

NAMES = (
    "fig5_joint_position_free",
    "fig6_joint_torque_contact",
    "fig7_endpoint_position_free",
    "fig8_endpoint_force_contact",
    "fig9_joint_drift_free",
)


@pytest.fixture(scope="module")
def cli_out(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    out = tmp_path_factory.mktemp("paper_cli")
    proc = subprocess.run(
        [sys.executable, "-m", "tendon_env.paper", str(out), "--seconds", "0.3"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    return out, proc.stdout


@pytest.fixture(scope="module")
def table(tmp_path_factory: pytest.TempPathFactory) -> dict:
    return paper.generate(tmp_path_factory.mktemp("paper_fn"), seconds=0.3, progress=False)


@pytest.mark.parametrize("name", NAMES)
def test_cli_writes_figure_files(cli_out: tuple[Path, str], name: str) -> None:
    out, _ = cli_out
    png, table_csv = out / f"{name}.png", out / f"{name}.csv"
    assert png.stat().st_size > 10_000
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with table_csv.open() as fh:
        rows = list(csv.reader(fh))
    assert rows[0][:2] == ["law", "t_s"]
    assert len(rows) - 1 > 100
    assert all(len(r) == len(rows[0]) for r in rows)
    assert len({r[0] for r in rows[1:]}) >= 2  # generic and at least one comparison law


def test_cli_prints_coupling_table(cli_out: tuple[Path, str]) -> None:
    _, stdout = cli_out
    for fig in ("fig5", "fig6", "fig7", "fig8", "fig9"):
        assert fig in stdout
    assert "null-space drift" in stdout


def test_table_structure(table: dict) -> None:
    assert set(table) == {"fig5", "fig6", "fig7", "fig8", "fig9"}
    assert set(table["fig5"]["generic"]) == {"q1", "q2", "q4"}  # joint 3 is stepped
    assert set(table["fig7"]["generic"]) == {"x", "y"}  # z is stepped
    assert set(table["fig9"]) == {"generic", "transpose", "generic_nullspace"}


def test_fig5_generic_decoupled_torque_couples(table: dict) -> None:
    assert max(table["fig5"]["generic"].values()) < 0.01
    assert table["fig5"]["torque"]["q4"] > 0.05


def test_fig7_generic_decoupled_transpose_couples(table: dict) -> None:
    # Generic shows a ~1.3 % transient in x during its ~26 % overshoot of z (the kinematics are
    # nonlinear; the Rust example gives the same), so the bound here is 2 %, not 1 %.
    assert max(table["fig7"]["generic"].values()) < 0.02
    assert max(table["fig7"]["transpose"].values()) > 0.05
    assert max(table["fig7"]["generic"].values()) < 0.1 * max(table["fig7"]["transpose"].values())


def test_contact_figures_and_drift(table: dict) -> None:
    assert max(table["fig6"]["generic"].values()) < 0.01
    assert max(table["fig6"]["position_contact"].values()) > 0.05
    assert max(table["fig8"]["generic"].values()) < 0.01
    assert max(table["fig8"]["position_contact"].values()) > 0.05
    drift = {law: v["nullspace_drift_rad"] for law, v in table["fig9"].items()}
    assert drift["generic_nullspace"] < drift["generic"] < drift["transpose"]


def test_rejects_non_positive_seconds(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="seconds"):
        paper.generate(tmp_path, seconds=0.0, progress=False)
