"""An asymmetric actor–critic policy for stable-baselines3 PPO on ``observation_mode="dict"``:
the critic reads the observation and the privileged block, the actor the observation alone — so
the trained actor deploys on what a real finger senses (Pinto et al., *Asymmetric Actor Critic
for Image-Based Robot Learning*, 2018; SB3 has none built in: its issues #1182 and #1514).

``PPO(AsymmetricActorCriticPolicy, env)`` with ``env`` a dict-mode ``TendonVecEnv`` (or the
residual wrapper over one). Both feature views have the same width (SB3's ``MlpExtractor`` takes
one), the actor's with zeros where the privileged block would be: never multiplied by it, so no
value there — not even NaN — reaches the actor.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.policies import MultiInputActorCriticPolicy
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor


class _View(BaseFeaturesExtractor):
    """[observation, privileged block] (the critic's view) or [observation, zeros] (the actor's)."""

    privileged = True

    def __init__(self, observation_space: spaces.Dict) -> None:
        if not isinstance(observation_space, spaces.Dict) or set(observation_space) != {"observation", "privileged"}:
            raise TypeError("the asymmetric policy needs observation_mode='dict' observations")
        n_obs, n_priv = observation_space["observation"].shape[0], observation_space["privileged"].shape[0]
        super().__init__(observation_space, n_obs + n_priv)

    def forward(self, obs: dict[str, th.Tensor]) -> th.Tensor:
        p = obs["privileged"]
        return th.cat([obs["observation"], p if self.privileged else th.zeros_like(p)], dim=1)


class CriticView(_View):
    """The critic's features: the observation and the privileged block."""


class ActorView(_View):
    """The actor's features: the observation, zeros for the privileged block."""

    privileged = False


class AsymmetricActorCriticPolicy(MultiInputActorCriticPolicy):
    """SB3's actor–critic with the actor on the observation and the critic on both (module docs);
    every other argument as ``MultiInputActorCriticPolicy`` (``net_arch``, ``activation_fn``, …),
    except that ``log_std_init`` may also be one value per action component (the exploration of
    each: a stiffness component wants more than small x_d corrections do)."""

    def __init__(self, observation_space: spaces.Dict, action_space: spaces.Space, lr_schedule: Any, **kwargs: Any):
        kwargs["share_features_extractor"] = False
        kwargs["features_extractor_class"] = CriticView
        per_component = kwargs.get("log_std_init")
        if isinstance(per_component, (list, tuple)):
            n = int(np.prod(action_space.shape))
            if len(per_component) != n or not all(np.isfinite(v) for v in per_component):
                raise ValueError(f"log_std_init must be a number or {n} finite numbers, got {per_component!r}")
            kwargs["log_std_init"] = 0.0
        super().__init__(observation_space, action_space, lr_schedule, **kwargs)
        if isinstance(per_component, (list, tuple)):
            with th.no_grad():  # the same Parameter, which the optimizer already holds
                self.log_std.copy_(th.as_tensor(per_component, dtype=self.log_std.dtype))
        # Parameterless views: swapping the actor's after the optimizer was built loses nothing.
        self.pi_features_extractor = self.features_extractor = ActorView(observation_space)


def actor_input(obs: np.ndarray, space: spaces.Dict) -> dict[str, np.ndarray]:
    """What a deployed asymmetric policy is fed: its observations (N, n) and zeros for the
    privileged block that only its critic read in training (the actor never reads it)."""
    obs = np.asarray(obs, np.float32)
    return {"observation": obs, "privileged": np.zeros((len(obs), *space["privileged"].shape), np.float32)}
