"""The asymmetric actor–critic policy: the actor never reads the privileged block (garbage there,
NaN included, gives the same action), the critic does (its value changes); it trains and reloads."""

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
