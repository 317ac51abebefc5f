"""Random stabilizable test systems shared by the CARE and LQR tests."""

from __future__ import annotations

import numpy as np

# A system is kept only if, for every eigenvalue lambda of A with Re >= 0,
# sigma_min([A - lambda I, B]) / sigma_max >= PBH_MARGIN (stabilizable with a margin, judged a
# priori, not by either solver).
PBH_MARGIN = 1e-2


def pbh_margin(A: np.ndarray, B: np.ndarray) -> float:
    n = A.shape[0]
    worst = np.inf
    for lam in np.linalg.eigvals(A):
        if lam.real >= -1e-9:
            s = np.linalg.svd(np.hstack([A - lam * np.eye(n), B]), compute_uv=False)
            worst = min(worst, s[-1] / s[0])
    return float(worst)


def random_system(rng: np.random.Generator, n: int, m: int) -> tuple[np.ndarray, ...]:
    while True:
        A = rng.standard_normal((n, n)) / np.sqrt(n)
        B = rng.standard_normal((n, m))
        if pbh_margin(A, B) >= PBH_MARGIN:
            break
    C = rng.standard_normal((n, n))
    Q = C.T @ C / n + 1e-2 * np.eye(n)
    D = rng.standard_normal((m, m))
    R = D.T @ D / m + 0.1 * np.eye(m)
    return A, B, Q, R


