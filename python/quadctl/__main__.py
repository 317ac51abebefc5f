"""``python -m quadctl reproduce --out DIR``: the paper's simulations, figures, logs and metrics.

The runs, the MCAP logs and the metrics table are the Rust CLI's ``quadctl reproduce`` (the step
with the inverse optimal law, the circle with the inverse optimal law, LQR, PD and the
tilt-compensated LQR, on the paper's settings); this command adds the figures. It writes into
``DIR``:

* ``fig03_step_path_3d.png`` ... ``fig15_compare_thrust.png`` (see :mod:`quadctl.plot`; the
  comparison figures 11-15 use the circle's inverse optimal, LQR, PD and tilt-compensated LQR
  runs: the fourth panel shows how much of the paper's gain over LQR is the thrust's tilt
  compensation),
* ``metrics.md``: one markdown row per run (the Rust CLI's table),
* one MCAP log per run: ``step-ioc.mcap``, ``circle-ioc.mcap``, ``circle-lqr.mcap``,
  ``circle-pd.mcap``, ``circle-lqr_tilt.mcap`` (open them in Foxglove).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

import quadctl
from quadctl import _core
from quadctl._core import SimResult

RUNS: tuple[tuple[str, str, str], ...] = tuple((name, c.scenario, c.law) for name, c in _core.reproduce_runs())
"""(run name = MCAP file stem, scenario, law) of every run of ``reproduce``: the Rust
``quadctl_sim::report::reproduce_runs``, which the CLI's ``quadctl reproduce`` runs too."""

metrics_table = _core.metrics_table
"""The markdown table of ``[(label, SimResult), ...]``: the Rust one the CLI prints."""


def reproduce(out: Path, quiet: bool = False) -> dict[str, SimResult]:
    """Runs every simulation of :data:`RUNS` in Rust (:func:`quadctl.reproduce`: each MCAP log
    written during its run, then ``metrics.md``), then draws the figures. Returns the results by
    run name."""
    results = dict(_core.reproduce(out))
    if not quiet:
        for name, r in results.items():
            print(f"{name}: {r!r} -> {out / (name + '.mcap')}")
    from quadctl import plot

    comparison = [results[f"circle-{law}"] for law in ("ioc", "lqr", "pd", "lqr_tilt")]
    figures = plot.save_paper_figures(results["step-ioc"], results["circle-ioc"], comparison, out)
    if not quiet:
        for f in figures:
            print(f"figure: {f}")
        print(f"metrics: {out / 'metrics.md'}")
        print((out / "metrics.md").read_text(), end="")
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
