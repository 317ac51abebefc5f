"""`quadctl.simulate` / `compare`: array shapes, the paper's claims through Python, MCAP logs,
and bit-for-bit agreement with the Rust CLI (`quadctl simulate ... --mcap FILE`)."""

from __future__ import annotations

import os
import pickle
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import quadctl
from _mcap_io import arrays_from_mcap, assert_bitwise_equal

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tests" / "mcap"))
from check_mcap import check_file  # noqa: E402

# Paper claims (Section 4.2): the step (0,0,0) -> (1,1,1) is settled within 1 cm by 8 s, and u1
# returns to the hover thrust m g = 9.806 N.
STEP_ERROR_AT_8S = 0.01  # [m]
HOVER_THRUST_TOL = 1e-3  # [N], |u1 - m g| at the end of the 10 s run
FIXED_POINT_TOL = 1e-12  # [rad], quadctl_sim::runner::FIXED_POINT_TOL


@pytest.fixture(scope="module")
def step() -> quadctl.SimResult:
    return quadctl.simulate("step", controller="ioc")


@pytest.fixture(scope="module")
def circle_runs() -> list[quadctl.SimResult]:
    return quadctl.compare("circle")


def test_arrays_shapes_and_dtypes(step: quadctl.SimResult) -> None:
    n = len(step)
    assert n == step.config.ticks + 1 == 10001
    expected = {
        "t": (n,), "position": (n, 3), "velocity": (n, 3), "attitude": (n, 3), "attitude_rate": (n, 3), "tilt": (n,),
        "attitude_ref": (n, 3), "position_ref": (n, 3), "velocity_ref": (n, 3), "thrust": (n,),
        "torque": (n, 3), "rotor_speed": (n, 4), "chi_z": (n, 2), "chi_p": (n, 4), "integral": (n, 3), "lyapunov_z": (n,),
        "lyapunov_p": (n,), "v1": (n,), "gamma_alt": (n,), "u_p": (n, 2), "gamma_pos": (n,), "flags": (n,),
    }
    for name, shape in expected.items():
        a = getattr(step, name)
        assert a.shape == shape, name
        assert a.dtype == (np.uint32 if name == "flags" else np.float64), name
        assert not a.flags.writeable, name
        assert np.isfinite(a).all(), name
    np.testing.assert_allclose(step.t, np.arange(n) * 1e-3, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(step.error, step.position - step.position_ref)
    assert set(step.arrays()) == set(expected)


def test_metrics_have_the_rust_names(step: quadctl.SimResult) -> None:
    m = step.metrics
    assert set(m) == {
        "rmse", "rmse_3d", "max_error", "final_error", "settling_time", "settling_time_axis", "overshoot",
        "max_tilt", "time_saturated", "time_rotor_saturated", "thrust_effort", "torque_effort", "cost_z", "cost_p", "lyapunov_z0",
        "lyapunov_p0", "lyapunov_z_final", "lyapunov_p_final", "final_thrust",
    }
    err = np.linalg.norm(step.error, axis=1)
    assert m["final_error"] == err[-1]
    assert m["max_error"] == err.max()
    np.testing.assert_allclose(m["rmse_3d"], np.sqrt(np.mean(err**2)), rtol=1e-12)


def test_paper_claim_step_settles_and_hovers(step: quadctl.SimResult) -> None:
    k8 = int(np.argmin(np.abs(step.t - 8.0)))
    assert step.t[k8] == pytest.approx(8.0)
    assert np.linalg.norm(step.error[k8]) < STEP_ERROR_AT_8S
    assert np.linalg.norm(step.error[k8:], axis=1).max() < STEP_ERROR_AT_8S
    mg = step.config.design.vehicle.hover_thrust()
    assert mg == pytest.approx(9.806)
    assert abs(step.thrust[-1] - mg) < HOVER_THRUST_TOL
    assert step.thrust.min() > 0  # "u1 is positive" (Section 4.2)


def test_paper_claim_circle_ioc_beats_lqr_and_pd(circle_runs: list[quadctl.SimResult], record: Any) -> None:
    assert [r.law for r in circle_runs] == ["ioc", "lqr", "pd"]
    rmse = {r.law: r.metrics["rmse_3d"] for r in circle_runs}
    record("circle_rmse_3d", rmse)
    assert rmse["ioc"] < rmse["lqr"]
    assert rmse["ioc"] < rmse["pd"]


def test_compare_equals_three_simulates(circle_runs: list[quadctl.SimResult]) -> None:
    for r in circle_runs:
        single = quadctl.simulate("circle", controller=r.law)
        assert_bitwise_equal(single.arrays(), r.arrays())


def test_simulate_is_deterministic_and_config_round_trips(step: quadctl.SimResult) -> None:
    again = quadctl.simulate(step.config)
    assert_bitwise_equal(again.arrays(), step.arrays())
    assert again.metrics == step.metrics


def test_controller_object_and_custom_pd_gains() -> None:
    slow = quadctl.simulate("step", controller=quadctl.Controller(law="pd", pd=quadctl.PdGains(kp_xy=4.0, kd_xy=4.0)), duration=3)
    default = quadctl.simulate("step", controller="pd", duration=3)
    assert slow.law == default.law == "pd"
    # Softer horizontal gains: x lags further behind at 1 s.
    k = int(np.argmin(np.abs(default.t - 1.0)))
    assert slow.position[k, 0] < default.position[k, 0]
    # The PD gains survive the MCAP re-run and pickling.
    import pickle

    again = pickle.loads(pickle.dumps(slow))
    assert_bitwise_equal(again.arrays(), slow.arrays())


def test_options_change_the_run() -> None:
    base = quadctl.simulate("step", duration=2)
    windy = quadctl.simulate("step", duration=2, drag=0.1, wind=quadctl.Wind(mean=[2.0, 0.0, 0.0]))
    noisy = quadctl.simulate("step", duration=2, noise={"position_std": 0.01}, seed=3)
    heavy = quadctl.simulate("step", duration=2, mismatch=quadctl.Mismatch(mass_scale=1.2))
    ideal = quadctl.simulate("step", duration=2, ideal_attitude=True)
    for other in (windy, noisy, heavy, ideal):
        assert not np.array_equal(other.position, base.position)
    # The same seed reproduces the noise, another seed does not.
    assert np.array_equal(quadctl.simulate("step", duration=2, noise={"position_std": 0.01}, seed=3).position, noisy.position)
    assert not np.array_equal(quadctl.simulate("step", duration=2, noise={"position_std": 0.01}, seed=4).position, noisy.position)
    # Ideal attitude (Assumption 3): the attitude is the reference attitude of the tick, to the
    # runner's fixed-point tolerance (FIXED_POINT_TOL = 1e-12 rad). The fixed point stops at its
    # iteration cap on a few ticks while the thrust limit binds (ticks 5-7 of this run, gaps of a
    # few mrad), so the check starts at 0.1 s.
    late = ideal.t > 0.1
    np.testing.assert_allclose(ideal.attitude[late, :2], ideal.attitude_ref[late, :2], rtol=0, atol=FIXED_POINT_TOL)



def test_gravity_scale_is_a_checked_config_field() -> None:
    # The plant falls with 1.05 g, the law hovers on its model's g: the step settles below 1 m.
    heavy = quadctl.simulate("step", gravity_scale=1.05)
    assert heavy.config.gravity_scale == 1.05
    assert heavy.position[-1, 2] < 1.0 - 0.01
    assert quadctl.SimConfig().gravity_scale == 1.0
    for bad in (0.4, 2.5, float("nan")):
        with pytest.raises(quadctl.InvalidConfigError, match=r"gravity_scale.*\[0\.5, 2\]"):
            quadctl.SimConfig(gravity_scale=bad)

def test_rigid_model_runs() -> None:
    r = quadctl.simulate("step", model="rigid", duration=10)
    assert r.config.model == "rigid"
    assert np.linalg.norm(r.error[-1]) < 0.05


def test_to_mcap_matches_arrays_bit_for_bit_and_passes_the_checker(step: quadctl.SimResult, tmp_path: Path) -> None:
    path = tmp_path / "step.mcap"
    step.to_mcap(path)
    info = check_file(path)
    assert info["topics"]["/telemetry"] == len(step)
    assert info["metadata"]["quadctl.run"]["scenario"] == "step"
    assert info["metadata"]["quadctl.run"]["controller"] == "ioc"
    assert_bitwise_equal(step.arrays(), arrays_from_mcap(path))


def test_live_mcap_equals_to_mcap(tmp_path: Path) -> None:
    live = tmp_path / "live.mcap"
    r = quadctl.simulate("circle", controller="lqr", duration=1.0, mcap=live)
    after = tmp_path / "after.mcap"
    r.to_mcap(after)
    assert live.read_bytes() == after.read_bytes()
    check_file(live)


def _cli() -> list[str] | None:
    """The Rust CLI through `cargo run --release` (rebuilt if the tree changed, so that it runs
    the same sources as the installed extension); else a built binary; None if neither."""
    cargo = shutil.which("cargo")
    if cargo is not None:
        return [cargo, "run", "--quiet", "--release", "--manifest-path", str(REPO / "Cargo.toml"), "--bin", "quadctl", "--"]
    exe = REPO / "target" / "release" / "quadctl"
    if exe.is_file() and os.access(exe, os.X_OK):
        return [str(exe)]
    return None


@pytest.mark.parametrize(("scenario", "law"), [("step", "ioc"), ("circle", "pd")])
def test_simulate_equals_the_rust_cli_bit_for_bit(scenario: str, law: str, tmp_path: Path) -> None:
    cli = _cli()
    if cli is None:
        pytest.skip("neither target/*/quadctl nor cargo is available to run the Rust CLI")
    path = tmp_path / "cli.mcap"
    proc = subprocess.run(
        [*cli, "simulate", "--scenario", scenario, "--controller", law, "--mcap", str(path)],
        capture_output=True, text=True, timeout=900, cwd=REPO,
    )
    assert proc.returncode == 0, proc.stderr
    r = quadctl.simulate(scenario, controller=law)
    assert_bitwise_equal(r.arrays(), arrays_from_mcap(path))
    # The whole file is the same too (same messages, same deterministic compression).
    ours = tmp_path / "python.mcap"
    r.to_mcap(ours)
    assert ours.read_bytes() == path.read_bytes()


GIL_PROBE = r"""
import os, sys, threading, quadctl
fifo = sys.argv[1]
out = {}
def worker():
    try:
        out["result"] = quadctl.simulate("step", duration=0.05, mcap=fifo)
    except quadctl.QuadctlError as e:
        out["error"] = e
t = threading.Thread(target=worker)
t.start()
# The worker is now inside Rust, blocked in open() of the FIFO until a reader comes. This thread
# can run the next line only if the worker released the GIL; otherwise the process hangs.
fd = os.open(fifo, os.O_RDONLY)
data = b""
while chunk := os.read(fd, 1 << 16):
    data += chunk
os.close(fd)
t.join()
print(data[:8].hex(), type(out.get("error")).__name__)
"""


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs a POSIX FIFO")
def test_simulate_releases_the_gil(tmp_path: Path) -> None:
    fifo = tmp_path / "log.mcap"
    os.mkfifo(fifo)
    proc = subprocess.run([sys.executable, "-c", GIL_PROBE, str(fifo)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    magic, error = proc.stdout.split()
    assert bytes.fromhex(magic) == b"\x89MCAP0\r\n"  # read by this thread while Rust was writing
    # A FIFO cannot seek, so the MCAP writer fails after the header: the documented McapError.
    assert error == "McapError"


def test_law_is_the_name_and_the_old_spellings_warn() -> None:
    a = quadctl.simulate("step", law="lqr", duration=0.5)
    with pytest.warns(DeprecationWarning, match="use law="):
        b = quadctl.simulate("step", controller="lqr", duration=0.5)
    np.testing.assert_array_equal(a.position, b.position)
    pid = quadctl.AttitudePidConfig.paper().replace(derivative="on_measurement")
    with pytest.warns(DeprecationWarning, match="use attitude_pid="):
        c = quadctl.SimConfig(attitude=pid)
    assert c.attitude_pid == pid and c == quadctl.SimConfig(attitude_pid=pid)
    with pytest.raises(quadctl.InvalidArgumentError, match="simulate: unknown field speed"):
        quadctl.simulate("step", speed=1.0)  # type: ignore[call-arg]


def test_pd_gains_are_a_config_field() -> None:
    pd = quadctl.PdGains(kp_xy=4.0, kd_xy=4.0)
    r = quadctl.simulate("step", controller=quadctl.Controller(law="pd", pd=pd), duration=0.5)
    assert r.config == quadctl.SimConfig(law="pd", pd=pd, duration=0.5)
    again = quadctl.simulate(r.config)
    np.testing.assert_array_equal(again.position, r.position)
    assert pickle.loads(pickle.dumps(r)).config.pd == pd


def test_mismatch_thrust_factor_scale_weakens_the_rotors() -> None:
    # The plant's rotors give 0.8 of the model's thrust per Omega^2; the controller does not
    # know. At the hover the step ends in, thrust is m g either way, so the plant's rotor speeds
    # sit 1 / sqrt(0.8) above the matched run's.
    weak = quadctl.Mismatch(thrust_factor_scale=0.8)
    assert weak.thrust_factor_scale == 0.8 and weak.mass_scale == 1.0
    assert quadctl.Mismatch().thrust_factor_scale == 1.0
    assert weak.replace(thrust_factor_scale=None) == quadctl.Mismatch()
    runs = [quadctl.simulate("step", model="rigid", mismatch=m) for m in (quadctl.Mismatch(), weak)]
    matched, weakened = (r.rotor_speed[-1].mean() for r in runs)
    np.testing.assert_allclose(weakened / matched, 1 / np.sqrt(0.8), rtol=1e-3)
    with pytest.raises(quadctl.InvalidConfigError, match=r"options\.mismatch\.thrust_factor_scale = 3.*\[0\.1, 2\]"):
        quadctl.Mismatch(thrust_factor_scale=3.0)
