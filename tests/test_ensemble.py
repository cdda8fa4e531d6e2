"""Seed ensembles (training/ensemble.py): a config with ``ensemble_seeds`` trains one member per
seed, each exactly as train.py trains that seed alone; the benchmark loads the result as one
policy whose network action is the mean of the members'; malformed ensembles are refused."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from tendon_env.sb3 import TendonVecEnv

ROOT = Path(__file__).resolve().parents[1]
TRAINING = ROOT / "training"


@pytest.fixture()
def training_path():
    sys.path.insert(0, str(TRAINING))
    yield
    sys.path.remove(str(TRAINING))


def _tiny_ensemble(seeds: list[int]) -> dict:
    cfg = yaml.safe_load((TRAINING / "configs" / "tiny_residual.yaml").read_text())
    del cfg["seed"]
    return {**cfg, "ensemble_seeds": seeds, "total_timesteps": 512}


def _params(run: Path) -> list[np.ndarray]:
    from stable_baselines3 import PPO

    return [p.detach().numpy().copy() for p in PPO.load(run / "model.zip", device="cpu").policy.parameters()]


def test_an_ensemble_trains_a_member_per_seed_and_acts_as_their_mean(tmp_path, training_path) -> None:
    from ensemble import member_config
    from train import train

    from pinch_benchmark.distributed import pack
    from pinch_benchmark.policies import Policy

    cfg = _tiny_ensemble([0, 3])
    (tmp_path / "c.yaml").write_text(yaml.safe_dump(cfg))
    out = tmp_path / "run"
    cmd = [sys.executable, str(TRAINING / "train.py"), str(tmp_path / "c.yaml"), "--out", str(out), "--jobs", "2"]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    best = out / "best"
    assert yaml.safe_load((best / "ensemble.yaml").read_text()) == {"members": ["seed0", "seed3"]}
    assert yaml.safe_load((best / "config.yaml").read_text()) == cfg
    for k in (0, 3):
        member = yaml.safe_load((best / f"seed{k}" / "config.yaml").read_text())
        assert member == member_config(cfg, k) and member["seed"] == k and "ensemble_seeds" not in member
        assert (best / f"seed{k}" / "eval.csv").is_file()
    # A member trained beside another is the member trained alone (one core each, same seed).
    train(member_config(cfg, 3), tmp_path / "alone", progress_bar=False)
    for a, b in zip(_params(out / "seed3"), _params(tmp_path / "alone"), strict=True):
        assert np.array_equal(a, b)

    policy = Policy(str(best))
    assert policy.learned and policy.name == "ppo+scripted:run" and len(policy._members) == 2
    venv = TendonVecEnv(3, num_threads=1, tier="hard")
    venv.seed(5)
    obs = venv.reset()
    aug, state = policy._residual.observe(obs, None, np.ones(3, bool))
    one, two = (m._predict(aug) for m in policy._members)
    assert not np.allclose(one, two), "members of different seeds act differently"
    np.testing.assert_allclose(policy._predict(aug), (one + two) / 2, rtol=1e-6, atol=1e-7)
    action, _ = policy.act(obs, None, np.ones(3, bool), np.zeros(3, np.int64))
    assert action.shape == (3, 6) and np.all(np.abs(action) <= 1.0)
    assert {"ensemble.yaml", "seed0/model.zip", "seed3/vecnormalize.pkl"} <= set(pack(str(best)))


def test_malformed_ensembles_are_refused(tmp_path, training_path) -> None:
    from train import load_config

    from pinch_benchmark.policies import Policy

    for bad, why in (
        ({"seed": 0, "ensemble_seeds": [0, 1]}, "not both"),
        ({"ensemble_seeds": [1, 1]}, "distinct"),
        ({"ensemble_seeds": []}, "distinct"),
        ({"ensemble_seeds": [0, -2]}, "integers ≥ 0"),
    ):
        cfg = {**_tiny_ensemble([0]), **bad}
        (tmp_path / "c.yaml").write_text(yaml.safe_dump(cfg))
        with pytest.raises(SystemExit, match=why):
            load_config(tmp_path / "c.yaml")
    (tmp_path / "e").mkdir()
    (tmp_path / "e" / "ensemble.yaml").write_text("members: []\n")
    with pytest.raises(SystemExit, match="must list its members"):
        Policy(str(tmp_path / "e"))
    shipped = ROOT / "training" / "policies" / "ppo_residual_pinch"
    member = shipped if (shipped / "model.zip").is_file() else shipped / "seed0"  # an SB3 residual run
    (tmp_path / "e" / "ensemble.yaml").write_text(yaml.safe_dump({"members": [str(member), "nowhere"]}))
    with pytest.raises(SystemExit, match="not a training output"):
        Policy(str(tmp_path / "e"))
    shutil.copytree(member, tmp_path / "e" / "other", ignore=shutil.ignore_patterns("*.png", "*.csv"))
    cfg = yaml.safe_load((member / "config.yaml").read_text())
    cfg["residual"] = {**cfg["residual"], "scale": 0.1}
    (tmp_path / "e" / "other" / "config.yaml").write_text(yaml.safe_dump(cfg))
    (tmp_path / "e" / "ensemble.yaml").write_text(yaml.safe_dump({"members": [str(member), "other"]}))
    with pytest.raises(SystemExit, match="residual configs differ"):
        Policy(str(tmp_path / "e"))
