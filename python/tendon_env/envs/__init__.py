"""The Gymnasium environments of tendon_env."""

from .pinch import PinchEnv, nominal_conditions
from .research import FingerCartesianEnv, FingerJointEnv

__all__ = ["PinchEnv", "nominal_conditions", "FingerJointEnv", "FingerCartesianEnv"]
