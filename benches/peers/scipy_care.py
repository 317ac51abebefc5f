"""Peer timing for `cargo bench --bench care`: scipy.linalg.solve_continuous_are (and
python-control's care where installed) on the same matrices, median of repeated runs.

    OPENBLAS_NUM_THREADS=1 python benches/peers/scipy_care.py

(single-threaded BLAS, like the single-threaded Rust solver).

Run it in the same session as the criterion bench and compare ratios, not absolute numbers.
"""

import statistics
import timeit

import numpy as np
import scipy
from scipy.linalg import solve_continuous_are


def double_integrator(axes: int, gamma: float):
    a = np.zeros((2 * axes, 2 * axes))
    a[:axes, axes:] = np.eye(axes)
    b = np.vstack([np.zeros((axes, axes)), np.eye(axes)])
    return a, b, np.eye(2 * axes), gamma * np.eye(axes)


def hover_12x4():
    g, m, ixx, iyy, izz = 9.806, 1.0, 2.3e-3, 2.3e-3, 5.09e-3
    a = np.zeros((12, 12))
    a[:6, 6:] = np.eye(6)
    a[6, 4] = g
    a[7, 3] = -g
    b = np.zeros((12, 4))
    b[8, 0], b[9, 1], b[10, 2], b[11, 3] = 1 / m, 1 / ixx, 1 / iyy, 1 / izz
    return a, b, np.eye(12), np.eye(4)


def median_seconds(fn, number: int, repeat: int = 15) -> float:
    return statistics.median(t / number for t in timeit.repeat(fn, number=number, repeat=repeat))


def main() -> None:
    cases = {
        "care 2x2 f64": double_integrator(1, 0.03),
        "care 4x4 f64": double_integrator(2, 0.001),
        "care 12x4 f64": hover_12x4(),
    }
    print(f"scipy {scipy.__version__}, numpy {np.__version__}")
    for name, (a, b, q, r) in cases.items():
        t = median_seconds(lambda: solve_continuous_are(a, b, q, r), number=200)
        print(f"{name}: scipy solve_continuous_are median {t * 1e6:.1f} us")
        try:
            import control  # noqa: PLC0415

            t = median_seconds(lambda: control.care(a, b, q, r), number=100)
            print(f"{name}: python-control care median {t * 1e6:.1f} us")
        except Exception as exc:  # python-control missing or without slycot
            print(f"{name}: python-control care not timed ({type(exc).__name__})")


if __name__ == "__main__":
    main()
