"""`python -m quadctl reproduce --out DIR`: PNGs, the metrics table and one MCAP per run."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import quadctl
from quadctl.__main__ import RUNS, metrics_table

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tests" / "mcap"))
from check_mcap import check_file  # noqa: E402


@pytest.fixture(scope="module")
def out(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("reproduce")
    proc = subprocess.run(
        [sys.executable, "-m", "quadctl", "reproduce", "--out", str(out)],
        capture_output=True, text=True, timeout=600, env={"MPLBACKEND": "", **__import__("os").environ, "CI": "true"},
    )
    assert proc.returncode == 0, proc.stderr
    assert "metrics" in proc.stdout
    return out


def test_writes_every_figure(out: Path) -> None:
    pngs = sorted(p.name for p in out.glob("*.png"))
    assert len(pngs) == 13
    assert pngs[0].startswith("fig03") and pngs[-1].startswith("fig15")
    for p in out.glob("*.png"):
        assert p.stat().st_size > 10_000


def test_writes_one_valid_mcap_per_run(out: Path) -> None:
    names = sorted(p.stem for p in out.glob("*.mcap"))
    assert names == sorted(name for name, _, _ in RUNS)
    assert names == ["circle-ioc", "circle-lqr", "circle-lqr_tilt", "circle-pd", "step-ioc"]
    for name, scenario, law in RUNS:
        info = check_file(out / f"{name}.mcap", validate_every=50)
        assert info["metadata"]["quadctl.run"]["scenario"] == scenario
        assert info["metadata"]["quadctl.run"]["controller"] == law
        assert info["topics"]["/telemetry"] == (10001 if scenario == "step" else 20001)


def test_metrics_table(out: Path) -> None:
    table = (out / "metrics.md").read_text()
    lines = table.strip().splitlines()
    assert lines[0].startswith("| run | RMSE x [m]")
    assert [ln.split("|")[1].strip() for ln in lines[2:]] == ["step ioc", "circle ioc", "circle lqr", "circle pd", "circle lqr_tilt"]
    # The table is the metrics of the runs.
    step = quadctl.simulate("step")
    assert metrics_table([("step ioc", step)]).splitlines()[2] == lines[2]
    # None of reproduce's runs is the theorems' closed loop (real attitude loop, LQR, PD).
    for row in lines[2:]:
        cells = [c.strip() for c in row.split("|")[-3:-1]]
        assert cells in (["n/a: attitude loop"] * 2, ["n/a: not IOC"] * 2), row


def _ratio_cells(run: quadctl.SimResult) -> list[str]:
    return [c.strip() for c in metrics_table([("run", run)]).splitlines()[2].split("|")[-3:-1]]


def test_theorem_ratios_only_where_they_apply() -> None:
    """cost/V(0) is printed where Theorems 1-2 hold, and is 1 there (to the 1e-5 that
    tests/paper_claims.rs demands at 1 ms); elsewhere the cell says why not (as the Rust CLI)."""
    free = quadctl.Limits(max_thrust=100.0)
    design = quadctl.Design(vehicle=quadctl.Vehicle(max_rotor_speed=1000.0), limits=free)
    ideal = quadctl.simulate("step", ideal_attitude=True, design=design)
    for cell in _ratio_cells(ideal):
        assert float(cell) == pytest.approx(1.0, abs=2e-5) and len(cell.split(".")[1]) == 6
    assert _ratio_cells(quadctl.simulate("step")) == ["n/a: attitude loop"] * 2
    assert _ratio_cells(quadctl.simulate("step", controller="lqr", ideal_attitude=True, design=design)) == ["n/a: not IOC"] * 2
    assert _ratio_cells(quadctl.simulate("step", ideal_attitude=True)) == ["n/a: limited"] * 2
    assert _ratio_cells(quadctl.simulate("step", model="rigid", ideal_attitude=True, design=design)) == ["n/a: rotor lag"] * 2
    assert _ratio_cells(quadctl.simulate("step", ideal_attitude=True, design=design, drag=0.1)) == ["n/a: disturbed"] * 2
    tilt = quadctl.Limits(max_thrust=100.0, max_tilt=1.55, min_tilt_cosine=0.001)
    circle = quadctl.simulate("circle", ideal_attitude=True, design=design.replace(limits=tilt))
    z, p = _ratio_cells(circle)
    assert float(z) == pytest.approx(1.0, abs=2e-5) and p == "n/a: a_d != 0"


def test_version_and_usage() -> None:
    proc = subprocess.run([sys.executable, "-m", "quadctl", "--version"], capture_output=True, text=True)
    assert proc.returncode == 0 and proc.stdout.strip() == f"quadctl {quadctl.__version__}"
    proc = subprocess.run([sys.executable, "-m", "quadctl"], capture_output=True, text=True)
    assert proc.returncode == 2 and "reproduce" in proc.stderr
