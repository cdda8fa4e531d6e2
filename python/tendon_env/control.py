"""The paper's routing, kinematics and laws as functions on numpy arrays.

Every function computes in Rust (tendon-core) and returns fresh float64 arrays. ``params``
takes a dict of tendon-core parameters (e.g. ``{"routing": {"preset": "six_tendon"}}``);
defaults are the paper's values and the documented assumptions.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from . import _core

JOINT_LAWS: tuple[str, ...] = tuple(_core.JOINT_LAWS)
CARTESIAN_LAWS: tuple[str, ...] = tuple(_core.CARTESIAN_LAWS)


def _p(params: dict[str, Any] | None) -> str:
    return json.dumps(params or {})


def _a(x: Any, name: str) -> np.ndarray:
    a = np.asarray(x, dtype=np.float64)
    if a.ndim != 1:
        raise ValueError(f"{name} must be a 1-D array, got shape {a.shape}")
    return np.ascontiguousarray(a)


def routing_matrix(params: dict[str, Any] | None = None) -> np.ndarray:
    """R (m×n) [m], eq. (3) by default."""
    return _core.routing_matrix(_p(params))


def pretension(params: dict[str, Any] | None = None) -> np.ndarray:
    """f_t0 = f₀p with Rᵀf_t0 = 0, eqs. (10)–(11) [N]."""
    return _core.pretension(_p(params))


def forward_kinematics(q: Any, params: dict[str, Any] | None = None) -> np.ndarray:
    """Endpoint x(q) in the palm frame [m]."""
    return _core.forward_kinematics(_a(q, "q"), _p(params))


def jacobian(q: Any, params: dict[str, Any] | None = None) -> np.ndarray:
    """J(q) ∈ ℝ^{3×4} [m/rad], eq. (7)."""
    return _core.jacobian(_a(q, "q"), _p(params))


def jacobian_pinv(q: Any, params: dict[str, Any] | None = None) -> np.ndarray:
    """J⁺(q) = Jᵀ(JJᵀ)⁻¹, eq. (46) (damped only within 2 mm of a singular value)."""
    return _core.jacobian_pinv(_a(q, "q"), _p(params))


def tendon_forces_9(tau_c: Any, params: dict[str, Any] | None = None) -> np.ndarray:
    """Eq. (9): f_td = R⁺ᵀτ_c + f_t0, without range management [N]."""
    return _core.tendon_forces_9(_a(tau_c, "tau_c"), _p(params))


def distribute(tau_c: Any, params: dict[str, Any] | None = None) -> tuple[np.ndarray, bool]:
    """Eq. (9) with tension management into [f_min, f_max]: (f_td, saturated)."""
    return _core.distribute(_a(tau_c, "tau_c"), _p(params))


def position_17(tau_d: Any, tau_dq: Any, params: dict[str, Any] | None = None) -> np.ndarray:
    """Eq. (17): f_td = αR(τ_d + τ_dq) + f_t0 [N]."""
    return _core.position_17(_a(tau_d, "tau_d"), _a(tau_dq, "tau_dq"), _p(params))


def generic_21(tau_d: Any, tau_dq: Any, params: dict[str, Any] | None = None) -> np.ndarray:
    """Eq. (21): f_td = R⁺ᵀτ_d + αRτ_dq + f_t0 [N]."""
    return _core.generic_21(_a(tau_d, "tau_d"), _a(tau_dq, "tau_dq"), _p(params))


def joint_law(
    law: str, tau_d: Any, tau_dq: Any, tau: Any = (0, 0, 0, 0), params: dict[str, Any] | None = None
) -> np.ndarray:
    """τ_c of a joint law by name (`JOINT_LAWS`), for (9) [N·m]; ``tau`` is the measured torque."""
    return _core.joint_law(law, _a(tau_d, "tau_d"), _a(tau_dq, "tau_dq"), _a(tau, "tau"), _p(params))


def cartesian_law(
    law: str,
    q: Any,
    f_d: Any,
    f_dx: Any,
    *,
    f: Any = None,
    tau: Any = None,
    q_d: Any = None,
    params: dict[str, Any] | None = None,
) -> np.ndarray:
    """A Cartesian law by name (`CARTESIAN_LAWS`) at posture q.

    Returns τ_c [N·m] for (9): ``transpose`` Jᵀ(f_d + f_dx), ``generic`` (31), ``generic_30``
    (30), ``generic_nullspace`` (32) with posture ``q_d``, ``position_contact`` with measured
    ``f`` and ``tau``; for ``generic_tendon`` the tendon forces of (24) with (28) plus f_t0 [N].
    """
    opt = lambda x, n: None if x is None else _a(x, n)  # noqa: E731
    return _core.cartesian_law(
        law, _a(q, "q"), _a(f_d, "f_d"), _a(f_dx, "f_dx"), opt(f, "f"), opt(tau, "tau"), opt(q_d, "q_d"), _p(params)
    )


def combined_force_28(q: Any, f_d: Any, f_dx: Any, params: dict[str, Any] | None = None) -> np.ndarray:
    """Eq. (28): f_c = f_d + α_cJ⁺ᵀRᵀRJ⁺f_dx [N]."""
    return _core.combined_force_28(_a(q, "q"), _a(f_d, "f_d"), _a(f_dx, "f_dx"), _p(params))


__all__ = [
    "JOINT_LAWS",
    "CARTESIAN_LAWS",
    "routing_matrix",
    "pretension",
    "forward_kinematics",
    "jacobian",
    "jacobian_pinv",
    "tendon_forces_9",
    "distribute",
    "position_17",
    "generic_21",
    "joint_law",
    "cartesian_law",
    "combined_force_28",
]
