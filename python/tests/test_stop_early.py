"""Runs that stop early, read with the official `mcap` reader: Ctrl-C in the CLI leaves a finished
file (exit 130), and `crates/quadctl-sim/foxglove/recover_mcap.py` rebuilds a file cut short
(as SIGKILL leaves it). `tests/cli.rs` checks the same with the Rust `mcap` crate."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from mcap.reader import make_reader

import quadctl

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tests" / "mcap"))
sys.path.insert(0, str(REPO / "crates" / "quadctl-sim" / "foxglove"))
from check_mcap import check_file  # noqa: E402
from recover_mcap import recover  # noqa: E402

HANG_GUARD = 120.0
"""Seconds after which a child is killed and the test fails: a guard, not a measurement."""


def _binary() -> Path | None:
    """target/release/quadctl, rebuilt first when cargo is there (so it runs the current sources)."""
    cargo = shutil.which("cargo")
    if cargo is not None:
        subprocess.run([cargo, "build", "--quiet", "--release", "--bin", "quadctl"], cwd=REPO, check=True, timeout=900)
    exe = REPO / "target" / "release" / "quadctl"
    return exe if exe.is_file() and os.access(exe, os.X_OK) else None


@pytest.mark.skipif(not hasattr(signal, "SIGINT") or os.name != "posix", reason="needs POSIX signals")
def test_ctrl_c_finishes_the_mcap_file_and_exits_130(tmp_path: Path) -> None:
    exe = _binary()
    if exe is None:
        pytest.skip("neither cargo nor target/release/quadctl is available")
    path = tmp_path / "run.mcap"
    proc = subprocess.Popen([exe, "simulate", "--duration", "600", "--mcap", path], stderr=subprocess.PIPE, text=True)
    start = time.monotonic()
    while (path.stat().st_size if path.exists() else 0) < 1 << 20:
        assert proc.poll() is None, proc.communicate()[1]
        assert time.monotonic() - start < HANG_GUARD
        time.sleep(0.01)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=HANG_GUARD)
    assert proc.returncode == 130, err
    assert "was finished and is readable" in err
    with path.open("rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None
        count = sum(1 for _ in reader.iter_messages())
    assert 2 < count == summary.statistics.message_count < 2 * 600_001
    info = check_file(path, validate_every=200)
    assert info["topics"]["/telemetry"] == info["topics"]["/tf"] == count // 2 - 1


def test_recover_rebuilds_a_file_cut_short(tmp_path: Path) -> None:
    whole = tmp_path / "whole.mcap"
    quadctl.simulate("circle", duration=5.0, mcap=whole)
    data = whole.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) * 2 // 3])  # inside the data section, as a kill leaves it
    with cut.open("rb") as f, pytest.raises(Exception):
        make_reader(f).get_summary()
    fixed = tmp_path / "fixed.mcap"
    n = recover(str(cut), str(fixed))
    info = check_file(fixed, validate_every=200)
    assert 0 < n == sum(info["topics"].values())
    assert info["topics"]["/telemetry"] < 5001  # the ticks after the cut are gone
    assert info["metadata"]["quadctl.run"]["scenario"] == "circle"
