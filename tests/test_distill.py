"""The DAgger loop (training/distill.py): with β = 1 the envs follow the teacher's own
trajectory (to float32 rounding) and the labels are its actions as residuals; a fixed seed reproduces every label; the
student it writes is a train.py output that the benchmark loads."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

TRAINING = Path(__file__).resolve().parents[1] / "training"
sys.path.insert(0, str(TRAINING))

import distill  # noqa: E402

from pinch_benchmark.policies import Policy  # noqa: E402
from tendon_env.sb3 import TendonVecEnv  # noqa: E402


def tiny() -> dict:
    return distill.load_config(TRAINING / "configs" / "tiny_dagger.yaml")


def test_with_beta_one_the_envs_follow_the_teacher_and_the_labels_are_its_actions() -> None:
    cfg = tiny()
    loop = distill.Dagger(cfg)
    assert loop.collect(1.0) == 1.0
    env = TendonVecEnv(cfg["n_envs"], num_threads=1, observation_mode="dict", **cfg["env_kwargs"])
    env.seed(cfg["seed"])
    obs, teacher = env.reset(), Policy("oracle")
    state, starts = None, np.ones(cfg["n_envs"], bool)
    width = env.observation_space["observation"].shape[0]
    for t in range(cfg["dagger"]["steps_per_iteration"]):
        action, state = teacher.act(obs, state, starts, np.zeros(cfg["n_envs"], np.int64))
        # b + 2·r* rounds in float32: the executed action is the teacher's to ~1e-8.
        np.testing.assert_allclose(loop.obs[t][:, :width], obs["observation"], rtol=1e-5, atol=1e-6, err_msg=f"{t}")
        base = loop.obs[t][:, width : width + 6]  # the residual's base_action field of the newest frame
        np.testing.assert_allclose(base + 2.0 * loop.targets[t], action, atol=1e-6)
        obs, _, starts, _ = env.step(action)


def test_a_fixed_seed_reproduces_every_label_and_the_student_loads_in_the_benchmark(tmp_path) -> None:
    a = distill.run(tiny(), tmp_path / "a")
    b = distill.Dagger(tiny())
    for beta in (1.0, 0.5):
        b.collect(beta)
        b.fit()
    assert len(a.targets) == len(b.targets) == 32
    for x, y in zip(a.targets, b.targets):
        np.testing.assert_array_equal(x, y)
    rows = (tmp_path / "a" / "dagger.csv").read_text().splitlines()
    assert rows[0] == "iteration,beta,labels,fit_loss,teacher_share" and len(rows) == 3
    assert float(rows[1].split(",")[4]) == 1.0 and 0.0 < float(rows[2].split(",")[4]) < 1.0
    cfg = yaml.safe_load((tmp_path / "a" / "best" / "config.yaml").read_text())
    assert cfg["policy"] == "asymmetric" and cfg["residual"]["history"] == 3
    student = Policy(str(tmp_path / "a" / "best"))
    env = TendonVecEnv(2, num_threads=1, tier="hard")
    env.seed(5)
    action, _ = student.act(env.reset(), None, np.ones(2, bool), np.zeros(2, np.int64))
    assert action.shape == (2, 6) and np.all(np.abs(action) <= 1.0)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"teacher": "scripted"}, "not privileged"),
        ({"residual": {"scale": 2.0, "smoothing": 0.5}}, "smoothing must be 0"),
        ({"dagger": {"iterations": 1}}, "dagger needs exactly"),
        ({"lr": 1}, "unknown config keys"),
    ],
)
def test_bad_configs_are_refused_naming_the_key(tmp_path, change, message) -> None:
    cfg = {**yaml.safe_load((TRAINING / "configs" / "tiny_dagger.yaml").read_text()), **change}
    (tmp_path / "c.yaml").write_text(yaml.safe_dump(cfg))
    with pytest.raises(SystemExit, match=message):
        distill.Dagger(distill.load_config(tmp_path / "c.yaml"))
