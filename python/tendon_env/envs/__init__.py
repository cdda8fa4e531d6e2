"""The Gymnasium environments of tendon_env."""

from .pinch import PinchEnv
from .research import FingerCartesianEnv, FingerJointEnv

__all__ = ["PinchEnv", "FingerJointEnv", "FingerCartesianEnv"]
