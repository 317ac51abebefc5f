"""The paper's figures from `SimResult`s (needs matplotlib: ``pip install "quadctl[plot]"``).

Each function takes one result or a sequence of results (the comparison figures: one panel per
controller, as Figures 11-15) and returns a :class:`matplotlib.figure.Figure`; references are
dashed, as in the paper. Axes are labelled with SI units and angles in radians.

==========================  =====================  =====================  ====================
figure                      step (IOC)             circle (IOC)           circle, 3 laws
==========================  =====================  =====================  ====================
3-D path vs reference       :func:`path_3d` Fig 3  Fig 8                  Fig 11
position per axis           :func:`position` 4     9                      12
attitude vs reference       :func:`attitude` 5     10                     13
thrust u1                   :func:`thrust` 6       (not in the paper)     15
torques u2..u4              :func:`torques` 7      (not in the paper)     14
==========================  =====================  =====================  ====================

:func:`paper_figures` makes all of them and :func:`save_paper_figures` writes them as PNG files.
The Agg backend is selected unless pyplot was already imported or MPLBACKEND is set, so this works on a
machine without a display.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import os
import sys

import matplotlib

if "matplotlib.pyplot" not in sys.modules and not os.environ.get("MPLBACKEND"):
    matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from quadctl._core import SimResult

__all__ = [
    "LAW_LABELS",
    "attitude",
    "paper_figures",
    "path_3d",
    "position",
    "save_paper_figures",
    "thrust",
    "torques",
]

LAW_LABELS: dict[str, str] = {
    "ioc": "inverse optimal",
    "lqr": "LQR",
    "pd": "PD",
    "lqr_tilt": "LQR, tilt-compensated",
}
"""Legend/title names of the position laws."""

REFERENCE_STYLE: dict[str, Any] = {"linestyle": "--", "color": "tab:blue", "linewidth": 1.2, "label": "reference"}
RESPONSE_STYLE: dict[str, Any] = {"linestyle": "-", "color": "tab:red", "linewidth": 1.4}

_AXIS_NAMES = ("x", "y", "z")
_ANGLE_NAMES = (r"roll $\phi$", r"pitch $\theta$", r"yaw $\psi$")
_TORQUE_NAMES = (r"$u_2$ (roll)", r"$u_3$ (pitch)", r"$u_4$ (yaw)")


def _results(results: SimResult | Sequence[SimResult]) -> list[SimResult]:
    if isinstance(results, Sequence):
        out = list(results)
    else:
        out = [results]
    if not out:
        raise ValueError("results: expected at least one SimResult")
    return out


def _flown(r: SimResult) -> str:
    """What the run flew: its scenario, or the kind of its `reference=` ("waypoints", ...)."""
    ref = r.config.reference
    if ref is None:
        return r.scenario
    return {"SampledTrajectory": "sampled"}.get(type(ref).__name__, type(ref).__name__.lower())


def _title(r: SimResult) -> str:
    return f"{LAW_LABELS.get(r.law, r.law)} ({_flown(r)})"


def _panel_labels(n: int) -> list[str]:
    return [f"({chr(ord('a') + i)}) " if n > 1 else "" for i in range(n)]


def path_3d(results: SimResult | Sequence[SimResult]) -> Figure:
    """3-D path (solid) vs reference (dashed): Figures 3, 8 and, with three results, 11."""
    rs = _results(results)
    fig = plt.figure(figsize=(5.0 * len(rs), 4.6), layout="constrained")
    for i, (r, tag) in enumerate(zip(rs, _panel_labels(len(rs)))):
        ax = fig.add_subplot(1, len(rs), i + 1, projection="3d")
        p, ref = r.position, r.position_ref
        if _flown(r) in ("step", "hover"):
            ax.plot(*ref[-1:].T, marker="x", markersize=9, **{**REFERENCE_STYLE, "linestyle": "none"})
            ax.plot(*np.vstack([p[:1], ref[-1:]]).T, **{**REFERENCE_STYLE, "label": None})
        else:
            ax.plot(*ref.T, **REFERENCE_STYLE)
        ax.plot(*p.T, label="quadrotor", **RESPONSE_STYLE)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        ax.set_title(tag + _title(r))
        ax.legend(loc="upper left", fontsize="small")
    return fig


def _tracking(rs: list[SimResult], names: Sequence[str], unit: str, column: str, legend: str) -> Figure:
    """Three rows (one a component of ``column``, solid, with ``column + "_ref"`` dashed) and a
    column of panels a run."""
    fig, axes = plt.subplots(3, len(rs), figsize=(4.6 * len(rs), 7.0), sharex="col", squeeze=False, layout="constrained")
    for j, (r, tag) in enumerate(zip(rs, _panel_labels(len(rs)))):
        for i, name in enumerate(names):
            ax: Axes = axes[i, j]
            ax.plot(r.t, getattr(r, column + "_ref")[:, i], **REFERENCE_STYLE)
            ax.plot(r.t, getattr(r, column)[:, i], label="quadrotor", **RESPONSE_STYLE)
            ax.set_ylabel(f"{name} [{unit}]")
            ax.grid(True, alpha=0.3)
        axes[0, j].set_title(tag + _title(r))
        axes[0, j].legend(loc=legend, fontsize="small")
        axes[-1, j].set_xlabel("time [s]")
    return fig


def position(results: SimResult | Sequence[SimResult]) -> Figure:
    """x, y, z against time (solid) with their references (dashed): Figures 4, 9, 12."""
    return _tracking(_results(results), _AXIS_NAMES, "m", "position", "lower right")


def attitude(results: SimResult | Sequence[SimResult]) -> Figure:
    """Roll, pitch, yaw (solid) with the reference attitude (dashed): Figures 5, 10, 13."""
    return _tracking(_results(results), _ANGLE_NAMES, "rad", "attitude", "upper right")


def thrust(results: SimResult | Sequence[SimResult]) -> Figure:
    """The altitude input u1 against time, with m g dotted: Figures 6 and 15."""
    rs = _results(results)
    fig, axes = plt.subplots(1, len(rs), figsize=(4.6 * len(rs), 3.4), squeeze=False, layout="constrained")
    for j, (r, tag) in enumerate(zip(rs, _panel_labels(len(rs)))):
        ax: Axes = axes[0, j]
        v = r.config.design.vehicle
        ax.axhline(v.hover_thrust(), linestyle=":", color="0.4", linewidth=1.0, label="m g")
        ax.plot(r.t, r.thrust, label=r"$u_1$", **RESPONSE_STYLE)
        ax.set_xlabel("time [s]")
        ax.set_ylabel(r"$u_1$ [N]")
        ax.set_title(tag + _title(r))
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize="small")
    return fig


def torques(results: SimResult | Sequence[SimResult]) -> Figure:
    """The attitude inputs u2, u3, u4 against time: Figures 7 and 14."""
    rs = _results(results)
    fig, axes = plt.subplots(3, len(rs), figsize=(4.6 * len(rs), 7.0), sharex="col", squeeze=False, layout="constrained")
    for j, (r, tag) in enumerate(zip(rs, _panel_labels(len(rs)))):
        for i, name in enumerate(_TORQUE_NAMES):
            ax: Axes = axes[i, j]
            ax.plot(r.t, r.torque[:, i], **RESPONSE_STYLE)
            ax.set_ylabel(f"{name} [N m]")
            ax.grid(True, alpha=0.3)
        axes[0, j].set_title(tag + _title(r))
        axes[-1, j].set_xlabel("time [s]")
    return fig


def paper_figures(step: SimResult, circle: SimResult, comparison: Sequence[SimResult]) -> dict[str, Figure]:
    """Every figure of the paper's Section 4, keyed by a file stem (``fig03_path_3d`` ...).

    ``step``: the step run (Figures 3-7); ``circle``: the inverse optimal circle run (Figures
    8-10); ``comparison``: the circle with the three laws, inverse optimal first (Figures 11-15).
    """
    return {
        "fig03_step_path_3d": path_3d(step),
        "fig04_step_position": position(step),
        "fig05_step_attitude": attitude(step),
        "fig06_step_thrust": thrust(step),
        "fig07_step_torques": torques(step),
        "fig08_circle_path_3d": path_3d(circle),
        "fig09_circle_position": position(circle),
        "fig10_circle_attitude": attitude(circle),
        "fig11_compare_path_3d": path_3d(comparison),
        "fig12_compare_position": position(comparison),
        "fig13_compare_attitude": attitude(comparison),
        "fig14_compare_torques": torques(comparison),
        "fig15_compare_thrust": thrust(comparison),
    }


def save_paper_figures(
    step: SimResult, circle: SimResult, comparison: Sequence[SimResult], out: str | Path, dpi: int = 110
) -> list[Path]:
    """Writes :func:`paper_figures` as ``out/<stem>.png`` and returns the paths."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for stem, fig in paper_figures(step, circle, comparison).items():
        path = out / f"{stem}.png"
        fig.savefig(path, dpi=dpi)
        plt.close(fig)
        paths.append(path)
    return paths
