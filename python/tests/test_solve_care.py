"""`quadctl.solve_care` against `scipy.linalg.solve_continuous_are` on random stabilizable systems.

Every size the bindings dispatch (n in 1..=12 states, m in 1..=4 inputs) is covered, five seeded
systems each (240 in all). A system is kept only if it is stabilizable with a margin, judged a
priori by the PBH test (not by either solver): for every eigenvalue lambda of A with Re >= 0,
sigma_min([A - lambda I, B]) / sigma_max >= PBH_MARGIN.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
import scipy.linalg

import quadctl
from _systems import PBH_MARGIN, random_system

SEED = 20240611
PER_SIZE = 5
# Residual of the CARE normalised by the size of its terms (backward error); the solver is
# backward stable, so this is a small multiple of eps.
RESIDUAL_TOL = 1e-12
# Forward error vs scipy: relative Frobenius difference, allowed to grow with the conditioning of
# P (both solvers are backward stable, so their difference is ~ eps * cond).
FORWARD_TOL_PER_COND = 1e3 * np.finfo(float).eps
FORWARD_TOL_FLOOR = 1e-12


def normalised_residual(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray, P: np.ndarray) -> float:
    G = B @ np.linalg.solve(R, B.T)
    res = A.T @ P + P @ A - P @ G @ P + Q
    scale = 2 * np.linalg.norm(A) * np.linalg.norm(P) + np.linalg.norm(P) ** 2 * np.linalg.norm(G) + np.linalg.norm(Q)
    return float(np.linalg.norm(res) / scale)


def systems() -> list[tuple[int, int, int]]:
    return [(n, m, k) for n in range(1, 13) for m in range(1, 5) for k in range(PER_SIZE)]


def test_random_systems_match_scipy(record: Any) -> None:
    rng = np.random.default_rng(SEED)
    worst_rel, worst_res, worst_ratio = 0.0, 0.0, 0.0
    worst_case = None
    count = 0
    for n, m, _ in systems():
        A, B, Q, R = random_system(rng, n, m)
        P = quadctl.solve_care(A, B, Q, R)
        P_ref = scipy.linalg.solve_continuous_are(A, B, Q, R)
        assert P.shape == (n, n) and P.dtype == np.float64
        np.testing.assert_allclose(P, P.T, rtol=0, atol=1e-12 * np.abs(P).max())
        res = normalised_residual(A, B, Q, R, P)
        rel = float(np.linalg.norm(P - P_ref) / np.linalg.norm(P_ref))
        cond = float(np.linalg.cond(P_ref))
        assert res <= RESIDUAL_TOL, (n, m, res)
        assert rel <= max(FORWARD_TOL_PER_COND * cond, FORWARD_TOL_FLOOR), (n, m, rel, cond)
        # Stabilizing: A - B R^-1 B^T P is Hurwitz.
        K = np.linalg.solve(R, B.T @ P)
        assert np.linalg.eigvals(A - B @ K).real.max() < 0
        count += 1
        worst_res = max(worst_res, res)
        worst_ratio = max(worst_ratio, rel / (np.finfo(float).eps * cond))
        if rel > worst_rel:
            worst_rel, worst_case = rel, (n, m, cond)
    assert count >= 200
    record("care_systems", count)
    record("care_worst_relative_error_vs_scipy", worst_rel)
    record("care_worst_case_n_m_cond", worst_case)
    record("care_worst_normalised_residual", worst_res)
    record("care_worst_relative_error_over_eps_cond", worst_ratio)


def test_paper_double_integrator_closed_form() -> None:
    # P_z of (20) for A_z = [[0,1],[0,0]], B = [0,1]^T, Q = I, R = gamma: closed form.
    gamma = 0.03
    A = np.array([[0.0, 1.0], [0.0, 0.0]])
    B = np.array([[0.0], [1.0]])
    P = quadctl.solve_care(A, B, np.eye(2), [[gamma]])
    # Entries (1,1), (2,2), (1,2) of the CARE: 1 - p12^2/gamma = 0, 1 + 2 p12 - p22^2/gamma = 0,
    # p11 - p12 p22 / gamma = 0.
    p12 = np.sqrt(gamma)
    p22 = np.sqrt(gamma * (1 + 2 * p12))
    p11 = p12 * p22 / gamma
    np.testing.assert_allclose(P, [[p11, p12], [p12, p22]], rtol=1e-12)


def test_scalar_r_accepted_and_lists() -> None:
    P = quadctl.solve_care([[0.0, 1.0], [0.0, 0.0]], [[0.0], [1.0]], np.eye(2), 0.03)
    assert P.shape == (2, 2)


def test_stabilizable_but_uncontrollable() -> None:
    # A stable mode the input cannot reach is fine (stabilizable, not controllable).
    A = np.diag([-1.0, 2.0])
    B = np.array([[0.0], [1.0]])
    P = quadctl.solve_care(A, B, np.eye(2), np.eye(1))
    np.testing.assert_allclose(P, scipy.linalg.solve_continuous_are(A, B, np.eye(2), np.eye(1)), rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("n", [1, 3, 12])
def test_unstabilizable_raises(n: int) -> None:
    # An unstable mode (eigenvalue +1) that B cannot move.
    rng = np.random.default_rng(n)
    A = np.zeros((n, n))
    A[0, 0] = 1.0
    if n > 1:
        A[1:, 1:] = rng.standard_normal((n - 1, n - 1)) / np.sqrt(n)
    B = np.zeros((n, 2))
    if n > 1:
        B[1:, :] = rng.standard_normal((n - 1, 2))
    with pytest.raises(quadctl.UnstabilizableError):
        quadctl.solve_care(A, B, np.eye(n), np.eye(2))
    with pytest.raises(quadctl.RiccatiError):
        quadctl.lqr(A, B, np.eye(n), np.eye(2))


def test_no_stabilizing_solution_raises() -> None:
    # A mode on the imaginary axis (eigenvalue 0) that the cost does not see (Q = 0 on it): the
    # scalar CARE there is -p^2 = 0, so p = 0 and the closed loop keeps the eigenvalue 0.
    A = np.diag([0.0, -1.0])
    B = np.eye(2)
    Q = np.diag([0.0, 1.0])
    with pytest.raises(quadctl.RiccatiError) as info:
        quadctl.solve_care(A, B, Q, np.eye(2))
    assert not isinstance(info.value, ValueError)  # not a bad argument: no stabilizing solution
