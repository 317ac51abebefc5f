"""`quadctl.lqr` against python-control's `control.lqr`: K, P and the closed-loop eigenvalues E."""

from __future__ import annotations

import control
import numpy as np
import pytest
import scipy.linalg

import quadctl
from _systems import random_system

SEED = 7
# Same backward-stable CARE on both sides: K and P agree to a small multiple of eps * cond(P).
REL_TOL = 1e-8
# Eigenvalues are compared within first-order perturbation theory: a perturbation dM of
# M = A - B K moves lambda_i by at most kappa_i ||dM||_2 (kappa_i = 1/|y_i^H x_i|, unit left and
# right eigenvectors), times this safety factor for second-order terms. Against numpy's eig of our
# own A - B K, dM is both solvers' backward error n eps ||M||; against python-control's E, it is
# B (K - K_ref) plus that.
EIG_PERTURBATION_SAFETY = 10.0
EPS = np.finfo(float).eps


def sort_eigs(e: np.ndarray) -> np.ndarray:
    return np.sort_complex(np.round(e, 12))


def check_against_control(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray) -> None:
    K, P, E = quadctl.lqr(A, B, Q, R)
    K_ref, P_ref, E_ref = control.lqr(A, B, Q, R)
    n, m = B.shape
    assert K.shape == (m, n) and P.shape == (n, n) and E.shape == (n,)
    assert np.iscomplexobj(E)
    np.testing.assert_allclose(K, K_ref, rtol=REL_TOL, atol=REL_TOL * np.abs(K_ref).max())
    np.testing.assert_allclose(P, P_ref, rtol=REL_TOL, atol=REL_TOL * np.abs(P_ref).max())
    M = A - B @ K
    _, vl, vr = scipy.linalg.eig(M, left=True, right=True)
    kappa = float((1.0 / np.abs(np.einsum("ij,ij->j", vl.conj(), vr))).max())
    backward = n * EPS * np.linalg.norm(M, 2)
    # E really are the eigenvalues of A - B K (our K), and stable.
    self_bound = EIG_PERTURBATION_SAFETY * kappa * backward
    np.testing.assert_allclose(sort_eigs(E), sort_eigs(np.linalg.eigvals(M)), rtol=0, atol=self_bound)
    assert E.real.max() < 0
    # And python-control's, up to how far its K moves them.
    bound = EIG_PERTURBATION_SAFETY * kappa * (np.linalg.norm(B @ (K - K_ref), 2) + backward)
    np.testing.assert_allclose(sort_eigs(E), sort_eigs(np.asarray(E_ref, dtype=complex)), rtol=0, atol=bound)


def test_paper_hover_lqr() -> None:
    # The LQR baseline's 6x3 hover problem: three double integrators, R = diag(gamma_p, gamma_p, gamma_z).
    A = np.zeros((6, 6))
    A[0:3, 3:6] = np.eye(3)
    B = np.zeros((6, 3))
    B[3:6, :] = np.eye(3)
    check_against_control(A, B, np.eye(6), np.diag([0.001, 0.001, 0.03]))


@pytest.mark.parametrize("case", range(30))
def test_random_systems(case: int) -> None:
    rng = np.random.default_rng([SEED, case])
    n = int(rng.integers(1, 13))
    m = int(rng.integers(1, 5))
    check_against_control(*random_system(rng, n, m))


def test_complex_closed_loop_eigenvalues() -> None:
    # A lightly damped oscillator: the closed-loop poles are a complex pair.
    A = np.array([[0.0, 1.0], [-4.0, -0.1]])
    B = np.array([[0.0], [1.0]])
    K, P, E = quadctl.lqr(A, B, np.diag([1.0, 0.0]), [[1.0]])
    assert np.abs(E.imag).max() > 1.0
    check_against_control(A, B, np.diag([1.0, 0.0]), np.array([[1.0]]))
