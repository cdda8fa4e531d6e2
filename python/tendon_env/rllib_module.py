"""RLlib's default PPO module, initialised as stable-baselines3's ``ActorCriticPolicy`` is.

Two of the differences that kept RLlib's PPO far below SB3's on the pinch (issue 25) sit in the
module's first weights, which RLlib's config has no key for:

- RLlib's free log-σ head (``TorchFreeLogStdMLPHead``) starts log σ at 0: σ = 1 on a [−1, 1]
  action box, so most early exploration is clipped into bang-bang actions. SB3 starts it at
  ``log_std_init`` (−1.5 in ``ppo_pinch.yaml``: σ ≈ 0.22).
- SB3 initialises every linear layer orthogonally (gain √2 in the hidden layers, 0.01 on the
  action mean, 1 on the value) with zero biases; RLlib uses PyTorch's default (Kaiming-uniform).

:class:`SB3InitPPOModule` reads two extra ``model_config`` keys, ``log_std_init`` (float; needs
``free_log_std``) and ``orthogonal_init`` (bool), and otherwise is RLlib's module: same layers,
same forward passes, same checkpoints (``RLModule.from_checkpoint`` finds the class by its path).
"""

from __future__ import annotations

import math

import torch
from ray.rllib.algorithms.ppo.torch.default_ppo_torch_rl_module import DefaultPPOTorchRLModule

#: The ``model_config`` keys this module adds to RLlib's ``DefaultModelConfig``.
EXTRA_KEYS = ("log_std_init", "orthogonal_init")


def _linears(module: torch.nn.Module) -> list[torch.nn.Linear]:
    return [m for m in module.modules() if isinstance(m, torch.nn.Linear)]


def _orthogonal(layers: list[torch.nn.Linear], gain: float) -> None:
    for layer in layers:
        torch.nn.init.orthogonal_(layer.weight, gain=gain)
        if layer.bias is not None:
            torch.nn.init.zeros_(layer.bias)


class SB3InitPPOModule(DefaultPPOTorchRLModule):
    """RLlib's default PPO torch module with SB3's initialisation (see the module docstring)."""

    def setup(self) -> None:
        super().setup()
        cfg = self.model_config
        if cfg.get("orthogonal_init", False):
            _orthogonal(_linears(self.encoder), math.sqrt(2.0))
            for head, out_gain in ((self.pi, 0.01), (self.vf, 1.0)):
                layers = _linears(head)
                _orthogonal(layers[:-1], math.sqrt(2.0))
                _orthogonal(layers[-1:], out_gain)
        if cfg.get("log_std_init") is not None:
            if not hasattr(self.pi, "log_std"):
                raise ValueError("model_config: log_std_init needs free_log_std: true (a state-independent log σ)")
            with torch.no_grad():
                self.pi.log_std.fill_(float(cfg["log_std_init"]))
