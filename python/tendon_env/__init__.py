"""tendon_env: reinforcement-learning environments of the tendon-driven DLR David index finger.

Importing the package registers ``tendon_env/Pinch-v1``, one ``tendon_env/Pinch<Tier>-v1`` per
benchmark tier (``tendon_env.envs.pinch.TIER_IDS``), ``tendon_env/FingerJoint-v0`` and
``tendon_env/FingerCartesian-v0`` with Gymnasium.
"""

from __future__ import annotations

import gymnasium as gym

from ._cpu import check_extension_loads

check_extension_loads()  # an ImportError, not SIGILL, for a v3 or v4 build on an older CPU

from . import _core, control  # noqa: E402
from .envs import FingerCartesianEnv, FingerJointEnv, PinchEnv, nominal_conditions  # noqa: E402
from .envs.pinch import TIER_IDS  # noqa: E402
from .errors import ConfigError, SimulationError, TendonEnvError, ViewerUnavailable  # noqa: E402
from .vector import PinchVectorEnv, make_vec  # noqa: E402

#: The pinch task's spec from a config, without building a world (``tendon_task::PinchSpec``).
PinchSpec = _core.PinchSpec

__version__ = _core.__version__

__all__ = [
    "PinchEnv",
    "nominal_conditions",
    "TIER_IDS",
    "FingerJointEnv",
    "FingerCartesianEnv",
    "TendonEnvError",
    "ConfigError",
    "SimulationError",
    "ViewerUnavailable",
    "control",
    "PinchSpec",
    "PinchVectorEnv",
    "make_vec",
    "__version__",
]


def _register() -> None:
    steps = _core.PinchSpec().max_episode_steps  # the task's episode length (no world is built)
    for name, entry, vector, limit in [
        ("tendon_env/Pinch-v1", "tendon_env.envs:PinchEnv", "tendon_env.vector:PinchVectorEnv", steps),
        ("tendon_env/FingerJoint-v0", "tendon_env.envs:FingerJointEnv", None, 500),
        ("tendon_env/FingerCartesian-v0", "tendon_env.envs:FingerCartesianEnv", None, 500),
    ]:
        if name not in gym.registry:
            gym.register(id=name, entry_point=entry, vector_entry_point=vector, max_episode_steps=limit)
    for tier, name in TIER_IDS.items():
        if name not in gym.registry:
            gym.register(
                id=name,
                entry_point="tendon_env.envs:PinchEnv",
                vector_entry_point="tendon_env.vector:PinchVectorEnv",
                max_episode_steps=steps,
                kwargs={"tier": tier},
            )


_register()
