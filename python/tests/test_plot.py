"""`quadctl.plot`: the paper's figures as PNG, with labelled axes and dashed references."""

from __future__ import annotations

from pathlib import Path

import matplotlib
import pytest

import quadctl

matplotlib.use("Agg")
from quadctl import plot  # noqa: E402

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def runs() -> tuple[quadctl.SimResult, quadctl.SimResult, list[quadctl.SimResult]]:
    step = quadctl.simulate("step", duration=3.0)
    comparison = quadctl.compare("circle", duration=3.0)
    return step, comparison[0], comparison


def _labels(fig):  # type: ignore[no-untyped-def]
    out = []
    for ax in fig.axes:
        labels = [ax.get_xlabel(), ax.get_ylabel()]
        if hasattr(ax, "get_zlabel"):
            labels.append(ax.get_zlabel())
        out.append(labels)
    return out


def test_every_axis_is_labelled_with_units(runs) -> None:  # type: ignore[no-untyped-def]
    figures = plot.paper_figures(*runs)
    assert len(figures) == 13
    for stem, fig in figures.items():
        assert fig.axes, stem
        for ax, labels in zip(fig.axes, _labels(fig)):
            ylabel = labels[1]
            assert ylabel and "[" in ylabel and "]" in ylabel, (stem, ylabel)
            if not hasattr(ax, "get_zlabel"):
                # Bottom panels carry the time axis; shared-x panels above may leave it blank.
                assert labels[0] in ("", "time [s]"), (stem, labels[0])
            else:
                assert labels == ["x [m]", "y [m]", "z [m]"], (stem, labels)
            assert ax.get_title() or stem.endswith(("position", "attitude", "torques")), stem
        assert any(ax.get_xlabel() in ("time [s]", "x [m]") for ax in fig.axes), stem
        matplotlib.pyplot.close(fig)


def test_specific_labels_and_dashed_references(runs) -> None:  # type: ignore[no-untyped-def]
    step = runs[0]
    fig = plot.position(step)
    assert [ax.get_ylabel() for ax in fig.axes] == ["x [m]", "y [m]", "z [m]"]
    assert fig.axes[-1].get_xlabel() == "time [s]"
    for ax in fig.axes:
        styles = {line.get_label(): line.get_linestyle() for line in ax.get_lines()}
        assert styles["reference"] == "--"
        assert styles["quadrotor"] == "-"
    fig = plot.attitude(step)
    assert [ax.get_ylabel() for ax in fig.axes] == [r"roll $\phi$ [rad]", r"pitch $\theta$ [rad]", r"yaw $\psi$ [rad]"]
    fig = plot.thrust(step)
    assert fig.axes[0].get_ylabel() == r"$u_1$ [N]"
    fig = plot.torques(step)
    assert [ax.get_ylabel() for ax in fig.axes] == [r"$u_2$ (roll) [N m]", r"$u_3$ (pitch) [N m]", r"$u_4$ (yaw) [N m]"]
    matplotlib.pyplot.close("all")


def test_comparison_figures_have_one_panel_per_law(runs) -> None:  # type: ignore[no-untyped-def]
    comparison = runs[2]
    fig = plot.path_3d(comparison)
    assert [ax.get_title() for ax in fig.axes] == ["(a) inverse optimal (circle)", "(b) LQR (circle)", "(c) PD (circle)"]
    assert len(plot.position(comparison).axes) == 9
    assert len(plot.thrust(comparison).axes) == 3
    with pytest.raises(ValueError, match="at least one SimResult"):
        plot.position([])
    matplotlib.pyplot.close("all")


def test_save_paper_figures_writes_non_empty_pngs(runs, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    paths = plot.save_paper_figures(*runs, tmp_path / "figs")
    assert [p.name for p in paths][0] == "fig03_step_path_3d.png"
    assert len(paths) == 13
    for p in paths:
        data = p.read_bytes()
        assert data[:8] == PNG_MAGIC, p
        assert len(data) > 10_000, p  # a rendered figure, not an empty canvas


def test_core_package_does_not_import_matplotlib() -> None:
    import subprocess
    import sys

    code = "import sys, quadctl; quadctl.simulate('step', duration=0.01); print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert out == "False"


def test_path_3d_of_a_reference_run_draws_the_reference_path() -> None:
    w = quadctl.Waypoints([[0, 0, 1], [1, 0, 1], [1, 1, 1]], [0, 1, 2])
    fig = plot.path_3d(quadctl.simulate(reference=w, duration=3.0))
    ax = fig.axes[0]
    assert ax.get_title() == "inverse optimal (waypoints)"
    ref = [line for line in ax.get_lines() if line.get_label() == "reference"]
    assert len(ref) == 1 and len(ref[0].get_xdata()) == 3001  # the whole path, not a target point
    hover = plot.path_3d(quadctl.simulate(reference=quadctl.Hover(), duration=1.0))
    assert hover.axes[0].get_title() == "inverse optimal (hover)"
