"""The asymmetric actor–critic policy: the actor never reads the privileged block (garbage there,
NaN included, gives the same action), the critic does (its value changes); it trains and reloads.
A ``policy: privileged`` run (actor and critic on the block) is kept out of the deployable rows."""

from __future__ import annotations

import numpy as np
import pytest
from stable_baselines3 import PPO

from tendon_env.asymmetric import AsymmetricActorCriticPolicy
from tendon_env.sb3 import TendonVecEnv


def test_the_actor_ignores_the_privileged_block_and_the_critic_reads_it(tmp_path) -> None:
    venv = TendonVecEnv(2, observation_mode="dict", tier="hard", max_episode_steps=20)
    model = PPO(AsymmetricActorCriticPolicy, venv, n_steps=16, batch_size=16, n_epochs=1, seed=0, device="cpu")
    model.learn(32)  # the networks move off their initialisation
    venv.seed(1)
    obs = venv.reset()
    rng = np.random.default_rng(0)
    for privileged in (np.full_like(obs["privileged"], np.nan), rng.normal(0, 100, obs["privileged"].shape)):
        other = {"observation": obs["observation"], "privileged": privileged.astype(np.float32)}
        assert np.array_equal(model.predict(obs, deterministic=True)[0], model.predict(other, deterministic=True)[0])
    policy = model.policy
    value = lambda o: policy.predict_values(policy.obs_to_tensor(o)[0]).detach().numpy()  # noqa: E731
    shifted = {"observation": obs["observation"], "privileged": obs["privileged"] + 1.0}
    assert not np.allclose(value(obs), value(shifted)), "the critic reads the privileged block"
    model.save(tmp_path / "m.zip")
    back = PPO.load(tmp_path / "m.zip", device="cpu")
    assert np.array_equal(back.predict(obs, deterministic=True)[0], model.predict(obs, deterministic=True)[0])
    with pytest.raises(TypeError, match="dict"):
        PPO(AsymmetricActorCriticPolicy, TendonVecEnv(1), device="cpu")


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"policy": "transformer"}, "policy must be one of"),
        ({"policy": "asymmetric", "algo": "sac"}, "needs algo ppo"),
        ({"policy": "asymmetric", "env_kwargs": {"observation_mode": "flat"}}, "observation_mode 'dict'"),
    ],
)
def test_train_rejects_bad_policy_choices_naming_them(tmp_path, change, message) -> None:
    import sys
    from pathlib import Path

    import yaml

    training = Path(__file__).resolve().parents[1] / "training"
    cfg = {**yaml.safe_load((training / "configs" / "tiny_residual.yaml").read_text()), **change}
    (tmp_path / "c.yaml").write_text(yaml.safe_dump(cfg))
    sys.path.insert(0, str(training))
    try:
        from train import load_config

        with pytest.raises(SystemExit, match=message):
            load_config(tmp_path / "c.yaml")
    finally:
        sys.path.remove(str(training))


def test_a_privileged_run_reads_the_block_and_the_benchmark_keeps_it_out_of_the_deployable_rows(tmp_path) -> None:
    """``policy: privileged`` (SB3's MultiInputPolicy on the dict observation): its action changes
    with the privileged block, and the benchmark names it ``oracle:…`` and never counts it as a
    learned (deployable) policy, so neither the ceiling's candidates nor the report's learned rows take it."""
    import sys
    from pathlib import Path

    import yaml

    training = Path(__file__).resolve().parents[1] / "training"
    cfg = {**yaml.safe_load((training / "configs" / "tiny_residual.yaml").read_text()), "policy": "privileged"}
    cfg["residual"] = {**cfg["residual"], "history": 1}
    sys.path.insert(0, str(training))
    try:
        from train import train

        from pinch_benchmark.ceiling import candidates
        from pinch_benchmark.policies import Policy

        train(cfg, tmp_path / "run", progress_bar=False)
        policy = Policy(str(tmp_path / "run"))
        assert policy.observation_mode == "dict" and policy.name.startswith("oracle:") and not policy.learned
        assert [c.spec for c in candidates([policy])] == ["oracle"]
        venv = TendonVecEnv(2, observation_mode="dict", tier="hard")
        venv.seed(3)
        obs = venv.reset()
        action, _ = policy.act(obs, None, np.ones(2, bool), np.zeros(2, np.int64))
        assert action.shape == (2, 6) and np.all(np.abs(action) <= 1.0)
        aug, _ = policy._residual.observe(obs, None, np.ones(2, bool))
        shifted = {"observation": aug["observation"], "privileged": aug["privileged"] + 5.0}
        assert not np.array_equal(policy._predict(aug), policy._predict(shifted)), "its actor reads the block"
    finally:
        sys.path.remove(str(training))


def test_log_std_init_may_give_each_action_component_its_own_exploration(tmp_path) -> None:
    venv = TendonVecEnv(2, observation_mode="dict", max_episode_steps=20)
    init = [-2.0, -2.0, -2.0, -2.0, -2.0, -2.0]
    init[4] = -0.5
    kwargs = {"log_std_init": init}
    model = PPO(AsymmetricActorCriticPolicy, venv, n_steps=16, batch_size=16, n_epochs=1, policy_kwargs=kwargs)
    np.testing.assert_allclose(model.policy.log_std.detach().numpy(), init)
    model.learn(16)
    assert any(p is model.policy.log_std for g in model.policy.optimizer.param_groups for p in g["params"])
    assert not np.allclose(model.policy.log_std.detach().numpy(), init), "the optimizer trains the per-component σ"
    model.save(tmp_path / "m.zip")
    back = PPO.load(tmp_path / "m.zip", device="cpu")
    np.testing.assert_array_equal(back.policy.log_std.detach().numpy(), model.policy.log_std.detach().numpy())
    with pytest.raises(ValueError, match="log_std_init must be a number or 6"):
        PPO(AsymmetricActorCriticPolicy, venv, policy_kwargs={"log_std_init": [-2.0, -1.0]}, device="cpu")
