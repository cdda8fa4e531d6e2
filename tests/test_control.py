"""tendon_env.control against a NumPy reference written here, independently, from the paper's
equations: (9), (17), (21), (24), (28), (30), (31), (32), to 1e-9 on random inputs."""

from __future__ import annotations

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from tendon_env import control

# Paper defaults (Sect. V) and the documented radii/lengths (rust/tendon-core/config/default.toml).
ALPHA, ALPHA_C, BETA, F0 = 10_000.0, 15.0, 100.0, 25.0
R1, R2, R3, R4, R5 = 0.008, 0.007, 0.0065, 0.006, 0.005
L = (0.045, 0.030, 0.024)


def ref_routing() -> np.ndarray:  # eq. (3)
    return np.array(
        [
            [R1, R1, 0, 0],
            [-R1, R1, 0, 0],
            [R1, -R1, 0, 0],
            [-R1, -R1, 0, 0],
            [R4, 0, R2, 0],
            [-R4, 0, -R2, 0],
            [R5, 0, R3, R3],
            [-R5, 0, -R3, -R3],
        ]
    )


def ref_fk_jacobian(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """x(q) and J(q) by central differences of an independent forward kinematics."""

    def fk(q):
        phi = np.cumsum(q[1:])
        rho = sum(length * np.cos(p) for length, p in zip(L, phi))
        h = sum(length * np.sin(p) for length, p in zip(L, phi))
        return np.array([rho * np.cos(q[0]), rho * np.sin(q[0]), -h])

    eps = 1e-7
    J = np.column_stack([(fk(q + eps * e) - fk(q - eps * e)) / (2 * eps) for e in np.eye(4)])
    return fk(q), J


R = ref_routing()
R_PINV = np.linalg.inv(R.T @ R) @ R.T  # (37)
F_T0 = F0 * np.ones(8)  # (10)-(11): 1 is in the null space of Rᵀ for (3)


def assume_regular(J):
    """(46) holds undamped where σ_min(J) ≥ 2 mm (tendon-core damps J⁺ only below that)."""
    assume(np.linalg.svd(J, compute_uv=False).min() > 0.002)


def pinv_right(J):  # (46)
    return J.T @ np.linalg.inv(J @ J.T)


vec4 = arrays(np.float64, 4, elements=st.floats(-0.3, 0.3))
vec3 = arrays(np.float64, 3, elements=st.floats(-3.0, 3.0))
posture = st.tuples(st.floats(-0.3, 0.3), st.floats(0.3, 1.2), st.floats(0.4, 1.3), st.floats(0.3, 1.1)).map(np.array)


def close(a, b, tol=1e-9):
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape
    assert np.max(np.abs(a - b)) <= tol * max(1.0, np.max(np.abs(b))), (a, b)


def test_routing_and_pretension():
    close(control.routing_matrix(), R, 1e-15)
    close(control.pretension(), F_T0)
    assert np.abs(R.T @ control.pretension()).max() < 1e-12


@given(posture)
@settings(max_examples=50, deadline=None)
def test_kinematics(q):
    x, J = ref_fk_jacobian(q)
    close(control.forward_kinematics(q), x, 1e-12)
    assert np.abs(control.jacobian(q) - J).max() < 1e-7  # finite-difference accuracy
    Jx = control.jacobian(q)
    if np.linalg.svd(Jx, compute_uv=False).min() > 0.002:
        close(control.jacobian_pinv(q), pinv_right(Jx), 1e-9)


@given(vec4)
@settings(max_examples=100, deadline=None)
def test_eq_9(tau_c):
    close(control.tendon_forces_9(tau_c), R_PINV.T @ tau_c + F_T0)


@given(vec4, vec4)
@settings(max_examples=100, deadline=None)
def test_eq_17_and_21(tau_d, tau_dq):
    close(control.position_17(tau_d, tau_dq), ALPHA * R @ (tau_d + tau_dq) + F_T0)
    close(control.generic_21(tau_d, tau_dq), R_PINV.T @ tau_d + ALPHA * R @ tau_dq + F_T0)
    # (21) is (9) with (20).
    close(control.tendon_forces_9(control.joint_law("generic", tau_d, tau_dq)), control.generic_21(tau_d, tau_dq))


@given(posture, vec3, vec3)
@settings(max_examples=100, deadline=None)
def test_eq_24_28_30_31(q, f_d, f_dx):
    J = control.jacobian(q)
    assume_regular(J)
    Jp = pinv_right(J)
    A = Jp.T @ R.T  # J⁺ᵀRᵀ, (23)
    A_pinv = A.T @ np.linalg.inv(A @ A.T)  # right inverse, App. B
    f_c = f_d + ALPHA_C * Jp.T @ R.T @ R @ Jp @ f_dx  # (28)
    close(control.combined_force_28(q, f_d, f_dx), f_c)
    close(control.cartesian_law("generic_tendon", q, f_d, f_dx), A_pinv @ f_c + F_T0)  # (24)
    close(control.cartesian_law("generic_30", q, f_d, f_dx), R.T @ A_pinv @ f_c)  # (30)
    close(control.cartesian_law("generic", q, f_d, f_dx), J.T @ f_d + ALPHA_C * R.T @ R @ Jp @ f_dx)  # (31)
    close(control.cartesian_law("transpose", q, f_d, f_dx), J.T @ (f_d + f_dx))


@given(posture, vec3, vec3, vec4)
@settings(max_examples=100, deadline=None)
def test_eq_32(q, f_d, f_dx, dq):
    J = control.jacobian(q)
    assume_regular(J)
    Jp = pinv_right(J)
    q_d = q + dq
    expected = J.T @ f_d + ALPHA_C * R.T @ R @ (Jp @ f_dx + BETA * (q_d - q))
    close(control.cartesian_law("generic_nullspace", q, f_d, f_dx, q_d=q_d), expected)


def test_tension_management_keeps_the_range():
    rng = np.random.default_rng(0)
    for _ in range(200):
        tau = rng.uniform(-1, 1, 4)
        f, saturated = control.distribute(tau)
        assert (f >= 12 - 1e-9).all() and (f <= 100 + 1e-9).all()
        if not saturated:
            close(R.T @ f, tau)


def test_bad_inputs_raise():
    import pytest

    with pytest.raises(ValueError, match="q"):
        control.jacobian([0.0, 0.5, 0.7])
    with pytest.raises(ValueError, match="not finite"):
        control.tendon_forces_9([0.0, np.nan, 0.0, 0.0])
    from tendon_env import ConfigError

    with pytest.raises(ConfigError, match="pid"):
        control.joint_law("pid", np.zeros(4), np.zeros(4))
    with pytest.raises(ConfigError, match="routing.radii.r1_m"):
        control.routing_matrix({"routing": {"radii": {"r1_m": -1.0}}})
    six = control.routing_matrix({"routing": {"preset": "six_tendon"}})
    assert six.shape == (6, 4)
