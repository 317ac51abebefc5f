"""The cascade through Python: `Controller.step`, `step_batch`, commands and diagnostics."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import quadctl

DT = 1e-3


def test_paper_controller_first_tick() -> None:
    c = quadctl.Controller.paper()
    assert c.law == "ioc"
    cmd = c.step(quadctl.State(), quadctl.Reference.setpoint([1.0, 1.0, 1.0]), DT)
    assert cmd.thrust > 9.806  # climbing
    assert cmd.u1 == cmd.thrust
    np.testing.assert_array_equal(cmd.torque, [cmd.u2, cmd.u3, cmd.u4])
    np.testing.assert_array_equal(cmd.chi_z, [-1.0, 0.0])
    np.testing.assert_array_equal(cmd.chi_p, [-1.0, -1.0, 0.0, 0.0])
    # The paper's law has no integral action: the integrals are zero and V is over the paper's
    # states, the lower-right blocks of the augmented P_z (3x3) and P_p (6x6).
    g = quadctl.Design.paper().build()
    np.testing.assert_array_equal(cmd.integral, [0.0, 0.0, 0.0])
    assert cmd.lyapunov_z == pytest.approx(cmd.chi_z @ g.p_z[1:, 1:] @ cmd.chi_z, rel=1e-12)
    assert cmd.lyapunov_p == pytest.approx(cmd.chi_p @ g.p_p[2:, 2:] @ cmd.chi_p, rel=1e-12)
    # u1 = v1 + m g / (cos phi cos theta) at level attitude (21).
    assert cmd.thrust == pytest.approx(cmd.v1 + 9.806, rel=1e-12)
    assert cmd.rotor_speed_sq.shape == (4,) and (cmd.rotor_speed_sq >= 0).all()
    assert cmd.attitude_ref.shape == (3,)
    assert isinstance(cmd.flags, int)
    assert cmd.flag_names == quadctl.flag_names(cmd.flags)
    d = cmd.to_dict()
    assert d["thrust"] == cmd.thrust and d["flag_names"] == cmd.flag_names
    np.testing.assert_array_equal(d["integral"], cmd.integral)


def test_arrays_and_objects_are_the_same_inputs() -> None:
    s = quadctl.State(position=[0.1, -0.2, 0.3], velocity=[0.0, 0.1, 0.0], attitude=[0.01, 0.02, 0.03])
    r = quadctl.Reference(position=[1, 1, 1], yaw=0.2)
    assert quadctl.State.from_array(s.to_array()) == s
    assert quadctl.Reference.from_array(r.to_array()) == r
    a = quadctl.Controller().step(s, r, DT).to_dict()
    b = quadctl.Controller().step(s.to_array(), r.to_array(), DT).to_dict()
    for k in a:
        np.testing.assert_array_equal(a[k], b[k])


@pytest.mark.parametrize("law", ["ioc", "lqr", "pd"])
def test_step_batch_equals_repeated_step(law: str) -> None:
    rng = np.random.default_rng(1)
    states = rng.normal(scale=0.2, size=(50, 12))
    refs = np.tile(np.r_[1.0, 1.0, 1.0, np.zeros(7)], (50, 1))
    one = quadctl.Controller(law=law)
    singles = [one.step(s, r, DT) for s, r in zip(states, refs)]
    batch = quadctl.Controller(law=law).step_batch(states, refs, DT)
    np.testing.assert_array_equal(batch["thrust"], [c.thrust for c in singles])
    np.testing.assert_array_equal(batch["torque"], [c.torque for c in singles])
    np.testing.assert_array_equal(batch["rotor_speed_sq"], [c.rotor_speed_sq for c in singles])
    np.testing.assert_array_equal(batch["chi_p"], [c.chi_p for c in singles])
    np.testing.assert_array_equal(batch["attitude_ref"], [c.attitude_ref for c in singles])
    np.testing.assert_array_equal(batch["integral"], [c.integral for c in singles])
    np.testing.assert_array_equal(batch["flags"], [c.flags for c in singles])
    assert batch["flags"].dtype == np.uint32
    # One (10,) reference is broadcast to every row.
    again = quadctl.Controller(law=law).step_batch(states, quadctl.Reference.setpoint([1, 1, 1]), DT)
    np.testing.assert_array_equal(again["torque"], batch["torque"])


def test_reset_clears_the_pid_memory() -> None:
    c = quadctl.Controller()
    s, r = quadctl.State(attitude=[0.1, 0.0, 0.0]), quadctl.Reference.setpoint([0, 0, 0])
    first = c.step(s, r, DT).torque
    for _ in range(100):
        c.step(s, r, DT)
    assert not np.array_equal(c.step(s, r, DT).torque, first)  # the integrator wound up
    c.reset()
    np.testing.assert_array_equal(c.step(s, r, DT).torque, first)


@pytest.mark.parametrize(
    ("state", "dt", "flag"),
    [
        (np.r_[np.nan, np.zeros(11)], DT, "NON_FINITE_INPUT"),
        (np.r_[1e9, np.zeros(11)], DT, "INPUT_OUT_OF_BOUNDS"),
        (np.zeros(12), 0.0, "BAD_DT"),
        (np.zeros(12), float("inf"), "BAD_DT"),
    ],
)
def test_bad_values_give_the_safe_command_not_an_exception(state: np.ndarray, dt: float, flag: str) -> None:
    cmd = quadctl.Controller().step(state, quadctl.Reference.setpoint([1, 1, 1]), dt)
    assert {"SAFE_COMMAND", flag} <= set(cmd.flag_names)
    assert cmd.thrust == pytest.approx(9.806)
    np.testing.assert_array_equal(cmd.torque, [0.0, 0.0, 0.0])
    assert all(np.isfinite(v).all() for v in cmd.to_dict().values() if not isinstance(v, list))


def test_lqr_and_pd_and_custom_design() -> None:
    s, r = quadctl.State(), quadctl.Reference.setpoint([1, 1, 1])
    thrusts = {law: quadctl.Controller(law=law).step(s, r, DT).thrust for law in ("ioc", "lqr", "pd")}
    assert len(set(thrusts.values())) == 3
    pd = quadctl.Controller(law="pd", pd=quadctl.PdGains(kp_z=1.0))
    assert pd.pd == quadctl.PdGains(kp_z=1.0)
    assert pd.step(s, r, DT).thrust < thrusts["pd"]
    stiff = quadctl.Controller(design=quadctl.Design(gamma_z=0.003))
    assert stiff.step(s, r, DT).thrust > thrusts["ioc"]
    assert stiff.design.gamma_z == 0.003
    assert quadctl.Controller().pd is None


def test_controller_argument_errors() -> None:
    with pytest.raises(quadctl.InvalidArgumentError, match='law: unknown law "mpc"; valid: "ioc", "lqr", "pd"'):
        quadctl.Controller(law="mpc")  # type: ignore[arg-type]
    with pytest.raises(quadctl.InvalidArgumentError, match='pd: PD gains apply only to law="pd"'):
        quadctl.Controller(law="ioc", pd=quadctl.PdGains())
    c = quadctl.Controller()
    with pytest.raises(quadctl.InvalidArgumentError, match=r"state: expected shape \(12,\), got shape \[3\]"):
        c.step(np.zeros(3), np.zeros(10), DT)
    with pytest.raises(quadctl.InvalidArgumentTypeError, match="dt: expected a real number, got str"):
        c.step(np.zeros(12), np.zeros(10), "1e-3")  # type: ignore[arg-type]
    with pytest.raises(quadctl.InvalidArgumentError, match="references: expected 5 rows"):
        c.step_batch(np.zeros((5, 12)), np.zeros((4, 10)), DT)


# ------------------------------------------------------------------ vehicle-derived controller

HOVER_TICKS = 200


def test_for_vehicle_integrates_the_position_error_and_reset_clears_it() -> None:
    c = quadctl.Controller.for_vehicle(quadctl.Vehicle.paper())
    assert c.law == "ioc" and c.design.integral.enabled and c.attitude.derivative == "on_measurement"
    np.testing.assert_array_equal(c.position_integral, [0.0, 0.0, 0.0])
    # Level hover 5 cm off the setpoint on each axis: no limit binds, so the trapezoid integrates
    # the constant error e = P - P_d, (n - 1) dt e after n ticks (the first tick has no
    # previous sample).
    e = np.array([0.05, -0.05, 0.05])
    s, r = quadctl.State(position=e), quadctl.Reference.setpoint([0.0, 0.0, 0.0])
    for _ in range(HOVER_TICKS):
        cmd = c.step(s, r, DT)
        assert "POSITION_INTEGRAL_HELD" not in cmd.flag_names
    np.testing.assert_allclose(c.position_integral, (HOVER_TICKS - 1) * DT * e, rtol=1e-12, atol=0)
    np.testing.assert_array_equal(cmd.integral, c.position_integral)
    # V over the augmented states [int e_z, e_z, de_z] and [int e_x, int e_y, e_x, e_y, de_x, de_y].
    g = c.design.build()
    chi_z = np.r_[cmd.integral[2], cmd.chi_z]
    chi_p = np.r_[cmd.integral[:2], cmd.chi_p]
    assert cmd.lyapunov_z == pytest.approx(chi_z @ g.p_z @ chi_z, rel=1e-12)
    assert cmd.lyapunov_p == pytest.approx(chi_p @ g.p_p @ chi_p, rel=1e-12)
    c.reset()
    np.testing.assert_array_equal(c.position_integral, [0.0, 0.0, 0.0])
    # The paper's controller never integrates.
    paper = quadctl.Controller.paper()
    paper.step(s, r, DT)
    paper.step(s, r, DT)
    np.testing.assert_array_equal(paper.position_integral, [0.0, 0.0, 0.0])


def test_the_integral_holds_while_a_limit_binds() -> None:
    c = quadctl.Controller.for_vehicle(quadctl.Vehicle.paper())
    r = quadctl.Reference.setpoint([0.0, 0.0, 0.0])
    far = quadctl.State(position=[-20.0, 0.0, -20.0])  # the law asks for more than the limits
    first = c.step(far, r, DT)
    assert {"THRUST_LIMIT", "TILT_LIMIT"} & set(first.flag_names)
    held = c.step(far, r, DT)
    assert "POSITION_INTEGRAL_HELD" in held.flag_names
    np.testing.assert_array_equal(c.position_integral, [0.0, 0.0, 0.0])
    assert quadctl.FLAGS["POSITION_INTEGRAL_HELD"] == 1 << 10
    assert quadctl.flag_names(1 << 10) == ["POSITION_INTEGRAL_HELD"]


# The x500's rotors give yaw only 7.6 rad/s at hover (below), so the core refuses its attitude
# loop; the other presets fly.
FLYING_PRESETS = [n for n in quadctl.Vehicle.PRESETS if n != "x500"]


@pytest.mark.parametrize("name", FLYING_PRESETS)
def test_for_vehicle_is_the_vehicle_design_and_pid(name: str) -> None:
    v = quadctl.Vehicle.preset(name)
    c = quadctl.Controller.for_vehicle(v)
    assert c.design == quadctl.Design.for_vehicle(v)
    assert c.attitude == quadctl.AttitudePidConfig.for_vehicle(v)
    # A controller built from those parts steps bit for bit like the Rust for_vehicle.
    parts = quadctl.Controller(design=c.design, attitude=c.attitude)
    rng = np.random.default_rng(7)
    states = rng.normal(scale=0.02, size=(100, 12))  # near hover: the limits rarely bind
    ref = quadctl.Reference.setpoint([0.05, -0.05, 0.05])
    a, b = c.step_batch(states, ref, DT), parts.step_batch(states, ref, DT)
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)
    assert np.isfinite(a["thrust"]).all() and np.abs(a["integral"]).max() > 0


def test_x500_yaw_authority_is_below_the_attitude_bandwidth_floor() -> None:
    """AttitudePidConfig.for_vehicle asks every axis for 10 rad/s within 0.1 rad of linear range:
    yaw authority at hover 4 d min(W_h, W_max - W_h) = 0.233 N m against Izz = 0.04 kg m^2 gives
    sqrt(0.233 / (0.04 * 0.1)) = 7.6 rad/s. Its Design.for_vehicle is feasible."""
    v = quadctl.Vehicle.x500()
    quadctl.Design.for_vehicle(v)
    w_h = v.hover_thrust() / (4 * v.thrust_factor)
    yaw = 4 * v.drag_factor * min(w_h, v.max_rotor_speed**2 - w_h)
    for make in (quadctl.Controller.for_vehicle, quadctl.AttitudePidConfig.for_vehicle):
        with pytest.raises(quadctl.InfeasibleError) as info:
            make(v)
        assert "attitude bandwidth (yaw)" in info.value.quantity
        assert info.value.value == pytest.approx(np.sqrt(yaw / (v.inertia[2] * 0.1)), rel=1e-12)
        assert (info.value.bound, info.value.relation) == (10.0, ">=")


def test_for_vehicle_errors() -> None:
    with pytest.raises(quadctl.InvalidArgumentTypeError, match="vehicle: expected a quadctl.Vehicle"):
        quadctl.Controller.for_vehicle("paper")  # type: ignore[arg-type]
    with pytest.raises(quadctl.InfeasibleError, match="hover thrust"):
        quadctl.Controller.for_vehicle(quadctl.Vehicle.paper().replace(mass=5.0))


# ----------------------------------------------------------------- estimator-style state inputs

# Euler angles (phi, theta, psi) away from gimbal lock, and body rates.
ATTITUDES = [(0.1, -0.2, 0.3), (-1.2, 0.9, -2.8), (0.0, 0.0, 3.1), (1.4, -1.3, 0.5), (2.9, 0.4, -0.7)]
BODY_RATE = np.array([0.3, -0.7, 1.1])
EULER_TOL = 1e-12  # [rad], [rad/s] relative to the rates' size


def euler_rates(phi: float, theta: float, w: np.ndarray) -> np.ndarray:
    """(3): Euler-angle rates from body rates, with trigonometry."""
    sf, cf, tt, ct = np.sin(phi), np.cos(phi), np.tan(theta), np.cos(theta)
    return np.array([w[0] + sf * tt * w[1] + cf * tt * w[2], cf * w[1] - sf * w[2], (sf * w[1] + cf * w[2]) / ct])


@pytest.mark.parametrize("angles", ATTITUDES)
def test_quaternion_and_rotation_give_the_euler_state(angles: tuple[float, float, float]) -> None:
    spatial = pytest.importorskip("scipy.spatial.transform")
    phi, theta, psi = angles
    # (2) is R = Rz(psi) Ry(theta) Rx(phi), body to earth: scipy's intrinsic "ZYX".
    rot = spatial.Rotation.from_euler("ZYX", [psi, theta, phi])
    xyzw = rot.as_quat()  # scalar last
    wxyz = np.r_[xyzw[3], xyzw[:3]]
    p, v = [0.1, -0.2, 0.3], [0.5, 0.1, -0.2]
    euler = quadctl.State(position=p, velocity=v, attitude=[phi, theta, psi], attitude_rate=euler_rates(phi, theta, BODY_RATE))
    states = [
        quadctl.State.from_quaternion(p, v, wxyz, BODY_RATE),
        quadctl.State.from_quaternion(p, v, wxyz, BODY_RATE, order="wxyz"),
        quadctl.State.from_quaternion(p, v, xyzw, BODY_RATE, order="xyzw"),
        quadctl.State.from_quaternion(p, v, -3.0 * wxyz, BODY_RATE),  # not normalised, other sign
        quadctl.State.from_rotation(p, v, rot.as_matrix(), BODY_RATE),
    ]
    scale = max(1.0, np.abs(euler.attitude_rate).max())
    for s in states:
        np.testing.assert_array_equal(s.position, p)
        np.testing.assert_array_equal(s.velocity, v)
        np.testing.assert_allclose(s.attitude, euler.attitude, rtol=0, atol=EULER_TOL)
        np.testing.assert_allclose(s.attitude_rate, euler.attitude_rate, rtol=0, atol=EULER_TOL * scale)
    # The wrong order is a different rotation, not the same one.
    swapped = quadctl.State.from_quaternion(p, v, wxyz, BODY_RATE, order="xyzw")
    assert np.abs(swapped.attitude - euler.attitude).max() > 1e-3
    # And the controller's command from the quaternion state is the Euler one's.
    ref = quadctl.Reference.setpoint([1.0, 1.0, 1.0])
    a = quadctl.Controller.for_vehicle(quadctl.Vehicle.paper()).step(states[2], ref, DT)
    b = quadctl.Controller.for_vehicle(quadctl.Vehicle.paper()).step(euler, ref, DT)
    assert a.thrust == pytest.approx(b.thrust, rel=0, abs=EULER_TOL)
    np.testing.assert_allclose(a.torque, b.torque, rtol=0, atol=EULER_TOL)
    assert a.flags == b.flags


@pytest.mark.parametrize(
    ("call", "exc", "message"),
    [
        (lambda: quadctl.State.from_quaternion(np.zeros(3), np.zeros(3), np.zeros(4), np.zeros(3)), quadctl.InvalidArgumentError, "q: must have a finite, non-zero norm"),
        (lambda: quadctl.State.from_quaternion(np.zeros(3), np.zeros(3), [1, 0, 0, np.nan], np.zeros(3)), quadctl.InvalidArgumentError, "q: every entry must be finite"),
        (lambda: quadctl.State.from_quaternion(np.zeros(3), np.zeros(3), [1, 0, 0], np.zeros(3)), quadctl.InvalidArgumentError, r"q: expected shape \(4,\), got shape \(3,\)"),
        (lambda: quadctl.State.from_quaternion(np.zeros(3), np.zeros(3), [1, 0, 0, 0], np.zeros(3), order="zyx"), quadctl.InvalidArgumentError, 'order: unknown quaternion order "zyx"; valid: "wxyz", "xyzw"'),
        (lambda: quadctl.State.from_quaternion(np.zeros(3), np.zeros(3), [1, 0, 0, 0], np.zeros(2)), quadctl.InvalidArgumentError, r"body_rate: expected shape \(3,\)"),
        (lambda: quadctl.State.from_rotation(np.zeros(3), np.zeros(3), 2 * np.eye(3), np.zeros(3)), quadctl.InvalidArgumentError, r"rotation: expected a rotation matrix \(R\^T R = I and det R = \+1 within 1e-6\)"),
        (lambda: quadctl.State.from_rotation(np.zeros(3), np.zeros(3), np.diag([1.0, 1.0, -1.0]), np.zeros(3)), quadctl.InvalidArgumentError, "det R = -1"),
        (lambda: quadctl.State.from_rotation(np.zeros(3), np.zeros(3), np.eye(2), np.zeros(3)), quadctl.InvalidArgumentError, r"rotation: expected shape \(3, 3\), got shape \(2, 2\)"),
        (lambda: quadctl.State.from_rotation(np.zeros(3), np.zeros(3), np.full((3, 3), np.inf), np.zeros(3)), quadctl.InvalidArgumentError, "rotation: every entry must be finite"),
    ],
)
def test_estimator_state_errors(call: Any, exc: type[Exception], message: str) -> None:
    with pytest.raises(exc, match=message):
        call()


def test_gimbal_lock_gives_the_safe_command() -> None:
    # Pitch +90 deg: the Euler rates of (3) are not finite; the tick answers with its safe command.
    s = quadctl.State.from_rotation(np.zeros(3), np.zeros(3), [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]], [0.0, 0.1, 0.0])
    assert s.attitude[1] == pytest.approx(np.pi / 2)
    cmd = quadctl.Controller.paper().step(s, quadctl.Reference(), DT)
    assert {"SAFE_COMMAND", "NON_FINITE_INPUT"} <= set(cmd.flag_names)
