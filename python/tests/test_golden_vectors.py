"""The golden-vector file through the installed Python package.

`tests/data/golden_vectors.bin` holds controller inputs and the host's f32 and f64 outputs; the
firmware under QEMU (`scripts/embedded-run.sh`) and `tests/golden_vectors.rs` read it too. The
layout is documented in `tests/embedded/src/golden.rs`. Python's controller is the f64 Rust
controller, so its outputs must be the file's f64 outputs bit for bit: same code, same libm.
Regenerate the file with `cargo run --release -p quadctl-sim --example golden_vectors`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import numpy.typing as npt
import pytest

import quadctl

GOLDEN = Path(__file__).resolve().parents[2] / "tests" / "data" / "golden_vectors.bin"
REGENERATE = "regenerate with: cargo run --release -p quadctl-sim --example golden_vectors"

HEADER = np.dtype(
    [
        ("magic", "S8"),
        ("version", "<u4"),
        ("count", "<u4"),
        ("record_size", "<u4"),
        ("gains", "<f4", (60,)),
    ]
)
RECORD = np.dtype(
    [
        ("reset", "<u4"),
        ("group", "<u4"),
        ("state", "<f4", (12,)),
        ("reference", "<f4", (10,)),
        ("dt", "<f4"),
        ("out_f32", "<f4", (11,)),
        ("flags_f32", "<u4"),
        ("out_f64", "<f8", (11,)),
        ("flags_f64", "<u4"),
    ]
)


def _load() -> tuple[np.void, npt.NDArray[np.void]]:
    raw = GOLDEN.read_bytes()
    header = np.frombuffer(raw, dtype=HEADER, count=1)[0]
    assert header["magic"] == b"QCGOLDEN"
    assert header["version"] == 1, REGENERATE
    assert header["record_size"] == RECORD.itemsize == 240
    records = np.frombuffer(raw, dtype=RECORD, offset=HEADER.itemsize)
    assert len(records) == header["count"]
    return header, records


def _outputs(cmd: quadctl.Command) -> npt.NDArray[np.float64]:
    return np.concatenate(([cmd.thrust], cmd.torque, cmd.rotor_speed_sq, cmd.attitude_ref))


def test_python_controller_reproduces_the_f64_outputs_exactly() -> None:
    _, records = _load()
    controller = quadctl.Controller.paper()
    mismatches = []
    for i, r in enumerate(records):
        if r["reset"]:
            controller.reset()
        s = r["state"].astype(np.float64)
        ref = r["reference"].astype(np.float64)
        state = quadctl.State(position=s[0:3], velocity=s[3:6], attitude=s[6:9], attitude_rate=s[9:12])
        reference = quadctl.Reference(
            position=ref[0:3], velocity=ref[3:6], acceleration=ref[6:9], yaw=float(ref[9])
        )
        cmd = controller.step(state, reference, float(r["dt"]))
        got = _outputs(cmd)
        if not np.array_equal(got, r["out_f64"]) or cmd.flags != r["flags_f64"]:
            mismatches.append((i, got, r["out_f64"], cmd.flags, int(r["flags_f64"])))
    assert not mismatches, f"{len(mismatches)} vectors differ, first {mismatches[0]}; {REGENERATE}"


def test_bad_inputs_come_back_as_the_flagged_safe_command() -> None:
    _, records = _load()
    bad = records[records["group"] == 3]
    non_finite = ~np.isfinite(np.column_stack((bad["state"], bad["reference"], bad["dt"]))).all(axis=1)
    # One NaN or infinity in each of the 22 state and reference values, and NaN, +Inf, -Inf dt.
    assert non_finite.sum() >= 22 + 3
    for flags in bad["flags_f64"][non_finite]:
        names = quadctl.flag_names(int(flags))
        assert "SAFE_COMMAND" in names, names
        assert "NON_FINITE_INPUT" in names or "BAD_DT" in names, names
    # The safe command is hover thrust with zero torque, and no output is ever NaN.
    assert np.all(np.isfinite(records["out_f64"]))
    safe = (bad["flags_f64"] & (1 << 9)) != 0
    np.testing.assert_array_equal(bad["out_f64"][safe][:, 1:4], 0.0)
    np.testing.assert_allclose(bad["out_f64"][safe][:, 0], quadctl.Vehicle.paper().hover_thrust(), rtol=1e-15)


def test_the_f32_design_in_the_header_agrees_with_the_f64_design() -> None:
    header, _ = _load()
    g = quadctl.Design.paper().build()
    f64 = np.concatenate(
        [np.asarray(m, dtype=np.float64).flatten(order="F") for m in (g.p_z, g.p_p, g.k_z, g.k_p)]
    )
    f32 = header["gains"].astype(np.float64)
    # Measured: at most 7.4e-7 relative (about 6 f32 epsilons). 84 f32 epsilons (1e-5) is the
    # bound the core's own f32 CARE tests accept against the closed form; the zero entries of
    # P_p and k_p must stay zero to within that of the largest entry.
    scale = np.abs(f64).max()
    np.testing.assert_allclose(f32, f64, rtol=84 * np.finfo(np.float32).eps, atol=84 * np.finfo(np.float32).eps * scale)
    assert np.abs(f32 - f64).max() > 0, "the f32 design is not f32"
