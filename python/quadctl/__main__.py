"""``python -m quadctl reproduce --out DIR``: the paper's simulations, figures, logs and metrics.

Runs the step (Figures 3-7), the inverse optimal circle (Figures 8-10) and the circle with the
three position laws (Figures 11-15) with the paper's settings, and writes into ``DIR``:

* ``fig03_step_path_3d.png`` ... ``fig15_compare_thrust.png`` (see :mod:`quadctl.plot`),
* ``metrics.md``: one markdown row per run (the same columns as the Rust CLI's table),
* one MCAP log per run: ``step-ioc.mcap``, ``circle-ioc.mcap``, ``compare-ioc.mcap``,
  ``compare-lqr.mcap``, ``compare-pd.mcap`` (open them in Foxglove).
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Literal

import quadctl
from quadctl._core import SimResult

RUNS: tuple[tuple[str, Literal["step", "circle"], Literal["ioc", "lqr", "pd"]], ...] = (
    ("step-ioc", "step", "ioc"),
    ("circle-ioc", "circle", "ioc"),
    ("compare-ioc", "circle", "ioc"),
    ("compare-lqr", "circle", "lqr"),
    ("compare-pd", "circle", "pd"),
)
"""(run name = MCAP file stem, scenario, law) of every run of ``reproduce``. The names follow
the Rust CLI's ``step-ioc.mcap`` / ``circle-<law>.mcap``; the comparison's three runs get their
own files (``compare-ioc`` is the same configuration as ``circle-ioc``)."""


def _exp(x: float) -> str:
    """``x`` as Rust's ``{:.2e}`` prints it (``1.85e-4``, not ``1.85e-04``)."""
    if x == 0 or not math.isfinite(x):
        return f"{x:.2e}".replace("e+00", "e0")
    mantissa, exponent = f"{x:.2e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def theorem_gap(run: SimResult, axes: slice) -> str | None:
    """Why ``cost = V(chi(0))`` of Theorems 1-2 (ii) does not apply to the part of ``run`` on
    ``axes`` (``slice(2, 3)``: altitude, (25); ``slice(0, 2)``: position, (48)), or ``None`` when
    it does. The rule, in the order of the Rust CLI's ``report::theorem_gap``: the inverse optimal
    law, ideal attitude (Assumption 3), the paper's plant, no disturbance or mismatch, a reference
    whose velocity never changes on those axes ((16) and (37) leave out the reference
    acceleration), and no limit or guard flag on any tick."""
    c, nominal = run.config, quadctl.SimConfig()
    if c.law != "ioc":
        return "n/a: not IOC"
    if not c.ideal_attitude:
        return "n/a: attitude loop"
    if c.model != "paper":
        return "n/a: rotor lag"
    if any(c.drag) or (c.wind, c.noise, c.mismatch) != (nominal.wind, nominal.noise, nominal.mismatch):
        return "n/a: disturbed"
    if (run.velocity_ref[1:, axes] != run.velocity_ref[:-1, axes]).any():
        return "n/a: a_d != 0"
    if run.flags.any():
        return "n/a: limited"
    return None


def _ratio(run: SimResult, axes: slice, cost: float, v0: float) -> str:
    """The table cell of one part: ``cost / V(chi(0))`` where the theorem applies, else why not."""
    gap = theorem_gap(run, axes)
    if gap is not None:
        return gap
    return f"{cost / v0:.6f}" if v0 > 0 else "-"


def metrics_table(runs: Sequence[tuple[str, SimResult]]) -> str:
    """A markdown table of the runs' metrics, one row per ``(label, run)``: RMSE per axis and
    3-D, max and final error [m], 2 % settling time [s], largest overshoot over the axes [%], max
    tilt [deg], time with a limit or guard flag [s], final thrust [N] and the inverse-optimality
    ratios ``cost / V(chi(0))`` (1 along the ideal-attitude closed loop, (25) and (48)), printed
    only where the theorems apply (:func:`theorem_gap`); elsewhere the cell gives the reason."""
    lines = [
        "| run | RMSE x [m] | RMSE y [m] | RMSE z [m] | RMSE 3-D [m] | max err [m] | final err [m] "
        "| settling [s] | overshoot [%] | max tilt [deg] | limited [s] | final u1 [N] "
        "| cost_z/V_z(0) | cost_p/V_p(0) |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for label, run in runs:
        m = run.metrics
        settling = "-" if m["settling_time"] is None else f"{m['settling_time']:.3f}"
        over = [o for o in m["overshoot"] if o is not None]
        overshoot = f"{100 * max(over):.2f}" if over else "-"

        lines.append(
            f"| {label} | {m['rmse'][0]:.4f} | {m['rmse'][1]:.4f} | {m['rmse'][2]:.4f} | {m['rmse_3d']:.4f} "
            f"| {m['max_error']:.4f} | {_exp(m['final_error'])} | {settling} | {overshoot} "
            f"| {math.degrees(m['max_tilt']):.1f} | {m['time_saturated']:.3f} | {m['final_thrust']:.4f} "
            f"| {_ratio(run, slice(2, 3), m['cost_z'], m['lyapunov_z0'])} "
            f"| {_ratio(run, slice(0, 2), m['cost_p'], m['lyapunov_p0'])} |"
        )
    return "\n".join(lines) + "\n"


def reproduce(out: Path, quiet: bool = False) -> dict[str, SimResult]:
    """Runs every simulation of :data:`RUNS`, writing each MCAP log during its run, then the
    figures and ``metrics.md``. Returns the results by run name."""
    out.mkdir(parents=True, exist_ok=True)
    results: dict[str, SimResult] = {}
    for name, scenario, law in RUNS:
        path = out / f"{name}.mcap"
        results[name] = quadctl.simulate(scenario, controller=law, mcap=path)
        if not quiet:
            print(f"{name}: {results[name]!r} -> {path}")
    from quadctl import plot

    comparison = [results["compare-ioc"], results["compare-lqr"], results["compare-pd"]]
    figures = plot.save_paper_figures(results["step-ioc"], results["circle-ioc"], comparison, out)
    table = metrics_table([(name.replace("-", " "), r) for name, r in results.items()])
    (out / "metrics.md").write_text(table)
    if not quiet:
        for f in figures:
            print(f"figure: {f}")
        print(f"metrics: {out / 'metrics.md'}")
        print(table, end="")
    return results


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m quadctl", description=__doc__.split("\n")[0])
    parser.add_argument("--version", action="version", version=f"quadctl {quadctl.__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    rep = sub.add_parser("reproduce", help="the paper's simulations: figures (PNG), metrics.md, MCAP logs")
    rep.add_argument("--out", type=Path, default=Path("out"), help="output directory (default: out)")
    rep.add_argument("--quiet", action="store_true", help="print nothing")
    args = parser.parse_args(argv)
    if args.command == "reproduce":
        try:
            reproduce(args.out, quiet=args.quiet)
        except quadctl.QuadctlError as e:
            print(f"error: {type(e).__name__}: {e}", file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
