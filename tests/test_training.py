"""training/train.py runs a tiny config end to end, writes a loadable model, and resumes."""

from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def train(out: Path, *extra: str) -> subprocess.CompletedProcess:
    cmd = [sys.executable, str(ROOT / "training" / "train.py"), str(ROOT / "training" / "configs" / "tiny.yaml"), "--out", str(out), *extra]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=600, check=True)


def test_train_tiny_config_end_to_end_and_resume(tmp_path) -> None:
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    from tendon_env.sb3 import TendonVecEnv

    out = tmp_path / "run"
    done = train(out)
    assert "trained 1024 steps" in done.stdout, done.stdout + done.stderr
    for name in ("model.zip", "vecnormalize.pkl", "config.yaml", "eval.csv", "learning_curve.png", "best/model.zip", "best/vecnormalize.pkl"):
        assert (out / name).exists(), name
    with (out / "eval.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert rows and 0.0 <= float(rows[-1]["success_rate"]) <= 1.0
    assert list((out / "checkpoints").glob("model_*_steps.zip"))
    assert list((out / "tb").iterdir()), "TensorBoard logs"
    # The saved model and statistics load and act.
    env = VecNormalize.load(str(out / "vecnormalize.pkl"), TendonVecEnv(2))
    env.training = False
    model = PPO.load(out / "model.zip", device="cpu")
    action, _ = model.predict(env.reset(), deterministic=True)
    assert action.shape == (2, 6) and np.isfinite(action).all()
    # Resume: continues from the newest checkpoint up to the new total.
    resumed = train(out, "--resume", "--total-timesteps", "2048")
    assert "resuming from" in resumed.stdout and "trained 2048 steps" in resumed.stdout, resumed.stdout + resumed.stderr


def test_benchmark_writes_the_report_plots_and_animation(tmp_path) -> None:
    cmd = [sys.executable, str(ROOT / "training" / "benchmark.py"), "--policy", "scripted", "--episodes", "4", "--n-envs", "2", "--out", str(tmp_path)]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600, check=True)
    report = (tmp_path / "benchmark.md").read_text()
    assert "| scripted |" in report, done.stdout + done.stderr
    for name in ("success_vs_target.png", "success_vs_size.png", "traces.png", "pinch.gif"):
        assert (tmp_path / name).stat().st_size > 1000, name
