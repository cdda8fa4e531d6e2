"""Ray: the distributed benchmark equals the local run byte for byte (one node, a two-node local
cluster, and after a worker running a shard is killed), RLlib PPO trains, checkpoints, resumes and
exports a policy benchmark.py loads, a Tune sweep writes its table and a loadable best config, and
an unreachable address fails fast.

The cluster is started by the fixture on this machine only (``ray start --head`` and one
``ray start --address`` worker node, 1 CPU each, bound to 127.0.0.1, its own auth token) and
stopped at teardown even when a test fails.
"""

from __future__ import annotations

import filecmp
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
TRAINING = ROOT / "training"
POLICY = str(ROOT / "training" / "policies" / "ppo_residual_pinch")  # the shipped learned policy
# The benchmark runs it on the action it was trained on (its config's stiffness action, if any).
_RANGE = yaml.safe_load((Path(POLICY) / "config.yaml").read_text())["env_kwargs"].get("stiffness_range_n_per_m")
ACTION_FLAGS = [] if _RANGE is None else ["--stiffness-range", *(str(x) for x in _RANGE)]
sys.path.insert(0, str(TRAINING))
from ray_cluster import LocalCluster, local_cluster  # noqa: E402


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """A two-node Ray cluster on 127.0.0.1 (1 CPU per node), stopped at teardown."""
    with local_cluster(nodes=2, cpus_per_node=1, log_dir=tmp_path_factory.mktemp("ray_logs")) as c:
        yield c


def shard_workers(cluster: LocalCluster) -> list[psutil.Process]:
    """The cluster's worker processes running a benchmark shard right now."""
    found = []
    for p in cluster.processes():
        try:
            if " ".join(p.cmdline()).startswith("ray::run_shard"):
                found.append(p)
        except psutil.Error:
            pass
    return found


def bench_cmd(out: Path, *extra: str, policies: tuple[str, ...] = ("scripted",)) -> list[str]:
    pol = [x for p in policies for x in ("--policy", p)]
    return [
        sys.executable,
        str(TRAINING / "benchmark.py"),
        *pol,
        *ACTION_FLAGS,
        "--episodes",
        "16",
        "--n-envs",
        "4",
        "--tier",
        "default",
        "--tier",
        "hard",
        "--out",
        str(out),
        *extra,
    ]


def run(cmd: list[str], env: dict[str, str] | None = None, timeout: float = 300) -> subprocess.CompletedProcess:
    r = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=timeout)
    assert r.returncode == 0, r.stderr[-4000:]
    return r


def same_outputs(a: Path, b: Path) -> None:
    names = sorted(p.name for p in a.iterdir())
    assert names == sorted(p.name for p in b.iterdir())
    match, mismatch, errors = filecmp.cmpfiles(a, b, names, shallow=False)
    assert (mismatch, errors) == ([], []), f"differ: {mismatch} {errors}"


@pytest.fixture(scope="module")
def local_report(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("local")
    run(bench_cmd(out, policies=("scripted", POLICY)))
    return out


def test_distributed_benchmark_on_one_node_equals_the_local_run(local_report, tmp_path) -> None:
    # `--ray` alone: Ray started in the benchmark's process, one node; shards of 5 (not a divisor of 16).
    run(bench_cmd(tmp_path, "--ray", "--shard-size", "5", policies=("scripted", POLICY)))
    same_outputs(local_report, tmp_path)


def test_distributed_benchmark_on_two_nodes_equals_the_local_run(cluster, local_report, tmp_path) -> None:
    r = run(
        bench_cmd(tmp_path, "--ray", cluster.address, "--shard-size", "4", policies=("scripted", POLICY)),
        env=cluster.env,
    )
    same_outputs(local_report, tmp_path)
    # 16 × 2 tiers × 3 policies (random, scripted, PPO), and the ceiling's 16 × 3: the oracle on both
    # tiers and the PPO on the true observation on `hard` (on `default` it senses ideally: not rerun).
    assert "144 episodes in" in r.stderr


def test_distributed_benchmark_survives_a_killed_worker(cluster, local_report, tmp_path) -> None:
    proc = subprocess.Popen(
        bench_cmd(tmp_path, "--ray", cluster.address, "--shard-size", "4", policies=("scripted", POLICY)),
        cwd=ROOT,
        env=cluster.env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    killed = None
    deadline = time.time() + 120
    while killed is None and proc.poll() is None and time.time() < deadline:
        workers = shard_workers(cluster)
        if workers:
            killed = workers[0].pid
            os.kill(killed, signal.SIGKILL)
        time.sleep(0.02)
    _, err = proc.communicate(timeout=300)
    assert killed is not None, "no worker was seen running a shard"
    assert proc.returncode == 0, err[-4000:]
    same_outputs(local_report, tmp_path)


def test_unreachable_address_fails_fast_with_a_clear_error(tmp_path) -> None:
    for address in (f"127.0.0.1:{free_port()}", "10.255.255.1:6379"):  # refused; silently dropped
        t0 = time.time()
        r = subprocess.run(bench_cmd(tmp_path, "--ray", address), cwd=ROOT, capture_output=True, text=True, timeout=60)
        assert time.time() - t0 < 30
        assert r.returncode != 0
        assert f"--address {address}: no Ray head node answers there" in r.stderr
    r = subprocess.run(
        bench_cmd(tmp_path, "--ray", "not-an-address"), cwd=ROOT, capture_output=True, text=True, timeout=60
    )
    assert r.returncode != 0 and "expected 'auto' or HOST:PORT" in r.stderr


@pytest.fixture(scope="module")
def rllib_run(cluster, tmp_path_factory) -> Path:
    """One RLlib PPO iteration of the tiny config on the two-node cluster (2 EnvRunners), then
    one more resumed from its checkpoint."""
    out = tmp_path_factory.mktemp("rllib") / "rllib"
    cfg = ["training/configs/tiny_rllib.yaml", "--out", str(out), "--address", cluster.address]
    run([sys.executable, str(TRAINING / "train_rllib.py"), *cfg], env=cluster.env)
    assert (out / "checkpoints" / "iter_000001").is_dir()
    rows = (out / "eval.csv").read_text().splitlines()
    assert rows[0] == "timesteps,wall_s,mean_return,success_rate" and len(rows) == 2
    r = run(
        [sys.executable, str(TRAINING / "train_rllib.py"), *cfg, "--resume", "--total-timesteps", "512"],
        env=cluster.env,
    )
    assert "resuming from" in r.stdout and "iteration 1" in r.stdout
    return out


def test_rllib_ppo_trains_checkpoints_resumes_and_exports_a_policy_benchmark_loads(rllib_run, tmp_path) -> None:
    out = rllib_run
    # The resumed run continued from the checkpoint: iteration 2, its step count carried on.
    assert (out / "checkpoints" / "iter_000002").is_dir()
    steps = [int(line.split(",")[0]) for line in (out / "eval.csv").read_text().splitlines()[1:]]
    assert len(steps) == 2 and steps[1] > steps[0] >= 256
    bench = tmp_path / "bench"
    run(
        [
            sys.executable,
            str(TRAINING / "benchmark.py"),
            "--policy",
            "scripted",
            "--policy",
            str(out / "best"),
            "--episodes",
            "2",
            "--n-envs",
            "2",
            "--tier",
            "default",
            "--no-media",
            "--out",
            str(bench),
        ]
    )
    assert "| rllib:rllib |" in (bench / "benchmark.md").read_text()


def test_rllib_export_acts_as_the_trained_module(rllib_run) -> None:
    """The exported policy's deterministic action is the module's Gaussian mean on the
    MeanStdFilter-normalised observation, clipped to the action space."""
    import numpy as np
    import torch

    import tendon_env
    from tendon_env.rllib import RLlibPolicy

    pol = RLlibPolicy(rllib_run / "best")
    env = tendon_env.make_vec(num_envs=3)
    obs, _ = env.reset(seed=5)
    action, _ = pol.predict(obs)
    assert action.shape == (3, 6) and action.dtype == np.float32 and np.all(np.abs(action) <= 1)
    stats = pol._filter.running_stats
    assert pol._filter.demean and pol._filter.destd and pol._filter.clip == 10.0  # RLlib's MeanStdFilter defaults
    norm = np.clip((obs - stats.mean) / (stats.std + 1e-6), -10.0, 10.0)  # 1e-6: RLlib's SMALL_NUMBER
    with torch.no_grad():
        logits = pol.module.forward_inference({"obs": torch.from_numpy(norm.astype(np.float32))})[
            "action_dist_inputs"
        ].numpy()
    np.testing.assert_allclose(action, np.clip(logits[:, :6], -1, 1), rtol=1e-5, atol=1e-6)
    assert type(pol.module).__name__ == "SB3InitPPOModule", "the tiny config sets SB3's initialisation"


def test_rllib_export_keeps_the_reward_normalisation_statistics(rllib_run) -> None:
    """Both EnvRunners normalised their rewards; the export holds each one's return statistics
    and their merge, whose count is the sum (one per env step of each runner's envs)."""
    import json

    import numpy as np

    stats = json.loads((rllib_run / "best" / "reward_statistics.json").read_text())
    runners = stats["per_env_runner"]
    assert len(runners) == 2 and all(r["count"] > 1 and r["return_var"] > 0 for r in runners)
    assert stats["count"] == pytest.approx(sum(r["count"] for r in runners))
    lo, hi = sorted(r["return_mean"] for r in runners)
    assert lo <= stats["return_mean"] <= hi
    assert stats["reward_scale"] == pytest.approx(1 / np.sqrt(stats["return_var"] + 1e-8))


def test_sb3_initialisation_of_rllibs_ppo_module() -> None:
    """Orthogonal weights (gain √2 hidden, 0.01 action mean, 1 value), zero biases, log σ at its
    initial value; log_std_init without a free log σ is refused by name."""
    import dataclasses

    import gymnasium as gym
    import numpy as np
    import torch
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig

    from tendon_env.rllib_module import SB3InitPPOModule

    obs, act = gym.spaces.Box(-np.inf, np.inf, (12,), np.float32), gym.spaces.Box(-1, 1, (3,), np.float32)
    base = dataclasses.asdict(DefaultModelConfig(fcnet_hiddens=[16, 16], vf_share_layers=False, free_log_std=True))
    module = SB3InitPPOModule(
        observation_space=obs, action_space=act, model_config={**base, "log_std_init": -1.5, "orthogonal_init": True}
    )
    np.testing.assert_array_equal(module.pi.log_std.detach().numpy(), np.full(3, -1.5, np.float32))
    gains = {"encoder": 2.0, "pi": 1e-4, "vf": 1.0}  # squared gains: the Gram matrix's diagonal
    for name, param in module.named_parameters():
        if name.endswith("bias"):
            assert torch.all(param == 0), name
        elif param.dim() == 2:
            w = param.detach().double()
            gram = w @ w.T if w.shape[0] <= w.shape[1] else w.T @ w
            want = gains[name.split(".")[0]] * torch.eye(len(gram), dtype=torch.float64)
            torch.testing.assert_close(gram, want, rtol=0, atol=1e-5 * gains[name.split(".")[0]] + 1e-9)
    plain = SB3InitPPOModule(observation_space=obs, action_space=act, model_config=base)
    assert torch.all(plain.pi.log_std == 0), "without the keys it is RLlib's module"
    with pytest.raises(ValueError, match="log_std_init needs free_log_std"):
        SB3InitPPOModule(
            observation_space=obs, action_space=act, model_config={**base, "free_log_std": False, "log_std_init": -1.0}
        )


def test_rllib_env_creator_normalises_rewards_when_asked() -> None:
    import numpy as np

    from tendon_env.rllib import NORMALIZE_REWARD, _create

    raw = _create({"num_envs": 2})
    scaled = _create({"num_envs": 2, NORMALIZE_REWARD: 0.99})
    raw.reset(seed=3)
    scaled.reset(seed=3)
    action = np.zeros((2, 6), np.float32)
    for _ in range(5):
        r_raw = raw.step(action)[1]
        r_scaled = scaled.step(action)[1]
    var = scaled.return_rms.var
    np.testing.assert_allclose(r_scaled, r_raw / np.sqrt(var + scaled.epsilon), rtol=1e-6)
    assert not np.allclose(r_scaled, r_raw)


def test_tune_sweep_writes_the_table_and_a_loadable_best_config(tmp_path) -> None:
    out = tmp_path / "sweep"
    run([sys.executable, str(TRAINING / "sweep.py"), "training/configs/tiny_sweep.yaml", "--out", str(out)])
    rows = (out / "trials.csv").read_text().splitlines()
    assert rows[0].split(",") == [
        "trial",
        "hyperparams.learning_rate",
        "timesteps",
        "success_rate",
        "best_success_rate",
        "best_score",
        "status",
    ]
    assert sorted(float(r.split(",")[1]) for r in rows[1:]) == [0.0003, 0.001]
    assert all(int(r.split(",")[2]) == 1024 for r in rows[1:])
    assert (out / "trials.md").read_text().count("\n") == 4
    sys.path.insert(0, str(TRAINING))
    try:
        import train

        best = train.load_config(out / "best_config.yaml")
    finally:
        sys.path.remove(str(TRAINING))
    assert best["hyperparams"]["learning_rate"] in (0.0003, 0.001)
    tiny = yaml.safe_load((TRAINING / "configs" / "tiny.yaml").read_text())
    assert {k: v for k, v in best.items() if k not in ("hyperparams", "num_threads", "torch_threads")} == {
        k: v for k, v in tiny.items() if k not in ("hyperparams", "num_threads", "torch_threads")
    }
    shutil.rmtree(out / "tune")
