"""quadctl against its peers, measured in one process and one run (issue 9, item 7).

    pip install . rotorpy numpy scipy threadpoolctl      # rotorpy is NOT a CI dependency
    OPENBLAS_NUM_THREADS=1 python benches/peers/peers.py [--quick]

Times, each as the median of repeated runs (wall clock, single thread):

(a) quadctl through its Python package: closed-loop steps/s of ``quadctl.simulate`` (paper model,
    RK4, 1 ms, the ascending circle, trace and metrics included) and the cascade tick
    (``Controller.step`` per call, ``Controller.step_batch`` per state);
(b) the per-tick inverse optimal law (11)-(44) written in numpy, a benchmark peer defined below
    (checked against quadctl's output first, so that both compute the same thing);
(c) RotorPy's simulator at 1 kHz with its SE3 controller (Crazyflie parameters, aerodynamics on,
    a circular trajectory), and ``SE3Control.update`` alone;
(d) scipy's ``solve_continuous_are`` against ``quadctl.solve_care`` on the paper's CAREs and the
    12x4 hover linearisation.

Prints a markdown table of times and ratios for BENCHMARKS.md. Compare ratios inside one run;
these machines are shared and absolute numbers move from day to day.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from importlib.metadata import version

import numpy as np
import scipy
from scipy.linalg import solve_continuous_are

import quadctl
from scipy_care import double_integrator, hover_12x4, median_seconds

DT = 1e-3
"""Sample time of every closed loop here [s] (the paper's 1 ms; RotorPy's sim_rate = 1000)."""


# ---------------------------------------------------------------------------------------------
# (b) BENCHMARK PEER, NOT AN API: the inverse optimal law written in numpy, as a numpy user would
# write it, to time it. quadctl has one implementation of the law, in Rust; this one exists only
# for the comparison, and is checked against it in `check_numpy_law` before it is timed.
# ---------------------------------------------------------------------------------------------


class NumpyLaw:
    """The paper's per-tick law with gains from scipy's CARE (Table 1 weights, Q = I)."""

    def __init__(self, mass: float = 1.0, gravity: float = 9.806, gamma_z: float = 0.03, gamma_p: float = 0.001):
        self.m, self.g = mass, gravity
        a_z = np.array([[0.0, 1.0], [0.0, 0.0]])
        b_z = np.array([[0.0], [1.0]])
        p_z = solve_continuous_are(a_z, b_z, np.eye(2), np.array([[gamma_z]]))
        self.k_z = (b_z.T @ p_z / gamma_z)[0]  # (17)-(20): v1 = -k_z chi_z / T1
        a_p, b_p, _, r_p = double_integrator(2, gamma_p)
        p_p = solve_continuous_are(a_p, b_p, np.eye(4), r_p)
        self.k_p = b_p.T @ p_p / gamma_p  # (39)-(40): u_p = -T2^-1 k_p chi_p

    def step(self, state: np.ndarray, reference: np.ndarray) -> tuple[float, float, float]:
        """``state`` = [P, V, Theta, rates] (12), ``reference`` = [P_d, V_d, a_d, yaw] (10).
        Returns (u1, phi_d, theta_d)."""
        pos, vel, att = state[0:3], state[3:6], state[6:9]
        chi_z = np.array([pos[2] - reference[2], vel[2] - reference[5]])  # (14)
        chi_p = np.array([pos[0] - reference[0], pos[1] - reference[1], vel[0] - reference[3], vel[1] - reference[4]])  # (36)
        c = np.cos(att[0]) * np.cos(att[1])
        t1 = c / self.m  # (13)
        v1 = -(self.k_z @ chi_z) / t1  # (17), (21)
        u1 = v1 + self.g * self.m / c  # (21)
        u1_tilde = t1 * u1  # (30)
        psi = att[2]
        t2 = u1_tilde * np.array([[np.cos(psi), np.sin(psi)], [np.sin(psi), -np.cos(psi)]])  # (34)
        u_p = np.linalg.solve(t2, -(self.k_p @ chi_p))  # (39)
        theta_d = np.arctan(u_p[0])  # (43)
        phi_d = np.arctan(u_p[1] * np.cos(theta_d))  # (44)
        return float(u1), float(phi_d), float(theta_d)


def check_numpy_law(law: NumpyLaw) -> float:
    """Largest difference between the numpy peer and quadctl's law (through the cascade's
    diagnostics) over random states where no limit acts; raises if they disagree."""
    rng = np.random.default_rng(1)
    ctl = quadctl.Controller()
    worst = 0.0
    for _ in range(200):
        state = np.concatenate([rng.uniform(-1, 1, 3), rng.uniform(-1, 1, 3), rng.uniform(-0.4, 0.4, 3), np.zeros(3)])
        ref = quadctl.Reference.setpoint(rng.uniform(-1, 1, 3))
        cmd = ctl.step(state, ref, DT)
        ctl.reset()
        if cmd.flags:
            continue
        u1, phi_d, theta_d = law.step(state, ref.to_array())
        worst = max(worst, abs(u1 - cmd.thrust) / cmd.thrust, abs(phi_d - cmd.attitude_ref[0]), abs(theta_d - cmd.attitude_ref[1]))
    if worst > 1e-9:
        raise SystemExit(f"the numpy peer disagrees with quadctl by {worst:.2e}: fix it before timing it")
    return worst


# ---------------------------------------------------------------------------------------------
# (c) RotorPy
# ---------------------------------------------------------------------------------------------


def circle(traj_class):  # type: ignore[no-untyped-def]
    """RotorPy's circle in the horizontal plane: radius 1 m, 0.2 laps/s."""
    return traj_class(center=np.zeros(3), radius=np.array([1.0, 1.0, 0.0]), freq=np.array([0.2, 0.2, 0.0]))


def rotorpy_env():  # type: ignore[no-untyped-def]
    """RotorPy's environment at 1 kHz: Crazyflie parameters, aerodynamics on, SE3 control."""
    from rotorpy.controllers.quadrotor_control import SE3Control
    from rotorpy.environments import Environment
    from rotorpy.trajectories.circular_traj import ThreeDCircularTraj
    from rotorpy.vehicles.crazyflie_params import quad_params
    from rotorpy.vehicles.multirotor import Multirotor

    return Environment(
        vehicle=Multirotor(quad_params, aero=True),
        controller=SE3Control(quad_params),
        trajectory=circle(ThreeDCircularTraj),
        sim_rate=round(1 / DT),
    )


def rotorpy_steps_per_s(t_final: float, repeat: int) -> tuple[float, int]:
    """Median steps/s of ``Environment.run`` over ``repeat`` runs of ``t_final`` s."""
    rates, steps = [], 0
    for _ in range(repeat):
        env = rotorpy_env()
        t0 = time.perf_counter()
        result = env.run(t_final=t_final, terminate=False, plot=False, animate_bool=False, verbose=False)
        wall = time.perf_counter() - t0
        steps = len(result["time"]) - 1
        rates.append(steps / wall)
    return statistics.median(rates), steps


def rotorpy_controller_seconds(number: int) -> float:
    """Median seconds of one ``SE3Control.update`` on a hover state."""
    from rotorpy.controllers.quadrotor_control import SE3Control
    from rotorpy.trajectories.circular_traj import ThreeDCircularTraj
    from rotorpy.vehicles.crazyflie_params import quad_params

    ctl, traj = SE3Control(quad_params), circle(ThreeDCircularTraj)
    state = {"x": np.zeros(3), "v": np.zeros(3), "q": np.array([0.0, 0.0, 0.0, 1.0]), "w": np.zeros(3)}
    flat = traj.update(0.3)
    return median_seconds(lambda: ctl.update(0.3, state, flat), number=number)


# ---------------------------------------------------------------------------------------------


def blas_info() -> str:
    try:
        from threadpoolctl import threadpool_info
    except ImportError:
        return "threadpoolctl not installed"
    return "; ".join(f"{p.get('internal_api')} {p.get('version')} {p.get('architecture')} x{p.get('num_threads')}" for p in threadpool_info())


def row(what: str, ours: str, peer: str, ratio: float | None) -> str:
    return f"| {what} | {ours} | {peer} | {'' if ratio is None else f'{ratio:,.0f}x'} |"


def us(seconds: float) -> str:
    return f"{seconds * 1e6:,.2f} us" if seconds < 1e-4 else f"{seconds * 1e6:,.0f} us"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="fewer repetitions (a smoke run, not for the table)")
    args = parser.parse_args()
    reps = 3 if args.quick else 15
    t_rotorpy = 2.0 if args.quick else 10.0

    print(f"date {time.strftime('%Y-%m-%d %H:%M %Z')}; {platform.processor() or platform.machine()}, {os.cpu_count()} cores; load {os.getloadavg()}")
    print(
        f"python {platform.python_version()}, quadctl {quadctl.__version__}, numpy {np.__version__}, scipy {scipy.__version__}, "
        f"rotorpy {version('rotorpy')}; BLAS: {blas_info()}"
    )
    lines = ["| what | quadctl | peer | ratio |", "|---|---:|---:|---:|"]

    # (a) + (c): closed loops at 1 kHz.
    duration = 20.0
    ticks = round(duration / DT)
    sim_s = median_seconds(lambda: quadctl.simulate("circle", duration=duration), number=1, repeat=reps)
    ours_rate = ticks / sim_s
    rotorpy_rate, rotorpy_steps = rotorpy_steps_per_s(t_rotorpy, repeat=max(3, reps // 5))
    lines.append(
        row(
            "closed loop at 1 kHz, steps/s (quadctl: `simulate('circle')`, 20 s, paper model, RK4, cascade; RotorPy: "
            f"`Environment.run`, {t_rotorpy:g} s circle, SE3, aero on)",
            f"{ours_rate:,.0f}",
            f"{rotorpy_rate:,.0f} (RotorPy)",
            ours_rate / rotorpy_rate,
        )
    )

    # Ticks: quadctl's cascade from Python, numpy's law alone, RotorPy's controller.
    ctl = quadctl.Controller()
    state = np.concatenate([[0.2, -0.1, 0.3], [0.1, 0.0, -0.2], [0.05, -0.03, 0.1], np.zeros(3)])
    ref = quadctl.Reference.setpoint([1.0, 1.0, 1.0])
    step_s = median_seconds(lambda: ctl.step(state, ref, DT), number=2000, repeat=reps)
    batch = np.tile(state, (10_000, 1))
    batch_s = median_seconds(lambda: ctl.step_batch(batch, ref, DT), number=5, repeat=reps) / len(batch)
    law = NumpyLaw()
    agreement = check_numpy_law(law)
    ref_array = ref.to_array()
    numpy_s = median_seconds(lambda: law.step(state, ref_array), number=2000, repeat=reps)
    se3_s = rotorpy_controller_seconds(number=500)
    lines.append(row("cascade tick `Controller.step`, one call from Python vs the numpy law (b)", us(step_s), f"{us(numpy_s)} (numpy law)", numpy_s / step_s))
    lines.append(row("cascade tick, `Controller.step_batch` per state (10,000 states) vs the numpy law", us(batch_s), f"{us(numpy_s)} (numpy law)", numpy_s / batch_s))
    lines.append(row("cascade tick `Controller.step` vs RotorPy `SE3Control.update`", us(step_s), f"{us(se3_s)} (RotorPy SE3)", se3_s / step_s))

    # (d) CARE.
    for name, (a, b, q, r) in {
        "CARE 2x2 (altitude, gamma_z = 0.03)": double_integrator(1, 0.03),
        "CARE 4x4 (position, gamma_p = 0.001)": double_integrator(2, 0.001),
        "CARE 12x4 (hover linearisation)": hover_12x4(),
    }.items():
        ours = median_seconds(lambda: quadctl.solve_care(a, b, q, r), number=500, repeat=reps)
        peer = median_seconds(lambda: solve_continuous_are(a, b, q, r), number=100, repeat=reps)
        diff = float(np.max(np.abs(quadctl.solve_care(a, b, q, r) - solve_continuous_are(a, b, q, r))))
        lines.append(row(f"{name}, `quadctl.solve_care` vs scipy `solve_continuous_are` (max diff {diff:.1e})", us(ours), f"{us(peer)} (scipy)", peer / ours))

    print(f"numpy peer agrees with quadctl's law to {agreement:.1e}; RotorPy run: {rotorpy_steps} steps")
    print(f"load after the run {os.getloadavg()}")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
