"""Design objects: defaults mirror the Rust ones (the paper's values), validation names the
field and its range, they are immutable, `replace` re-validates, and they pickle."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import quadctl


def test_paper_defaults() -> None:
    v = quadctl.Vehicle.paper()
    assert v == quadctl.Vehicle()
    assert (v.mass, v.gravity, v.rotor_inertia) == (1.0, 9.806, 6.5e-5)
    np.testing.assert_array_equal(v.inertia, [2.3e-3, 2.3e-3, 5.09e-3])
    assert v.hover_thrust() == pytest.approx(9.806)
    d = quadctl.Design.paper()
    assert d == quadctl.Design()
    assert (d.gamma_z, d.gamma_p) == (0.03, 0.001)  # Table 1
    np.testing.assert_array_equal(d.q_z, np.eye(2))
    np.testing.assert_array_equal(d.q_p, np.eye(4))
    assert d.acceleration_feedforward is False
    assert d.integral == quadctl.IntegralAction.off() == quadctl.IntegralAction()
    assert d.integral.enabled is False
    pid = quadctl.AttitudePidConfig.paper()
    np.testing.assert_array_equal(pid.gains.kp, [3, 3, 3])  # Table 1
    np.testing.assert_array_equal(pid.gains.ki, [0.3, 0.3, 0.3])
    np.testing.assert_array_equal(pid.gains.kd, [0.2, 0.2, 0.2])
    # Section 4.1's Kd de/dt: the derivative of the error e = angle_d - angle (the core's default
    # since the airframe change; it was the measured rate before).
    assert pid.derivative == "on_error"
    assert quadctl.AttitudePidConfig() == pid
    assert quadctl.PdGains.paper().to_dict() == {"kp_xy": 16.0, "kd_xy": 8.0, "kp_z": 6.25, "kd_z": 5.0}


def test_gains_are_the_care_solutions() -> None:
    # Without integral action the augmented matrices carry the paper's P_z (2x2) and P_p (4x4)
    # in their lower-right blocks, with zero integral rows and columns.
    g = quadctl.Design.paper().build()
    assert g.integral is False
    assert (g.p_z.shape, g.p_p.shape, g.q_z.shape, g.q_p.shape) == ((3, 3), (6, 6), (3, 3), (6, 6))
    assert (g.k_z.shape, g.k_p.shape, g.integral_limit.shape) == ((1, 3), (2, 6), (3,))
    np.testing.assert_array_equal(g.integral_limit, [0.0, 0.0, 0.0])
    assert not g.p_z[0].any() and not g.p_z[:, 0].any() and not g.p_p[:2].any() and not g.p_p[:, :2].any()
    np.testing.assert_array_equal(g.q_z[1:, 1:], np.eye(2))
    np.testing.assert_array_equal(g.q_p[2:, 2:], np.eye(4))
    A_z = np.array([[0.0, 1.0], [0.0, 0.0]])
    np.testing.assert_allclose(g.p_z[1:, 1:], quadctl.solve_care(A_z, [[0.0], [1.0]], np.eye(2), [[0.03]]), rtol=1e-12)
    A_p = np.zeros((4, 4))
    A_p[0, 2] = A_p[1, 3] = 1.0
    B_p = np.zeros((4, 2))
    B_p[2, 0] = B_p[3, 1] = 1.0
    np.testing.assert_allclose(g.p_p[2:, 2:], quadctl.solve_care(A_p, B_p, np.eye(4), 0.001 * np.eye(2)), rtol=1e-12)
    np.testing.assert_allclose(g.k_z, np.array([[0.0, 0.0, 1.0]]) @ g.p_z / 0.03, rtol=1e-12)
    np.testing.assert_allclose(g.k_p, g.p_p[4:] / 0.001, rtol=1e-12)
    # alpha = lambda_min(Q) / lambda_max(P) over the paper's states (Theorems 1, 2)
    assert g.alpha_z == pytest.approx(1.0 / np.linalg.eigvalsh(g.p_z[1:, 1:]).max(), rel=1e-12)
    assert g.alpha_p == pytest.approx(1.0 / np.linalg.eigvalsh(g.p_p[2:, 2:]).max(), rel=1e-12)


def _chain(n_blocks: int, width: int) -> tuple[np.ndarray, np.ndarray]:
    """A chain of `n_blocks` integrators of width `width`: the augmented A and B."""
    n = n_blocks * width
    A = np.zeros((n, n))
    for k in range(n_blocks - 1):
        A[k * width : (k + 1) * width, (k + 1) * width : (k + 2) * width] = np.eye(width)
    B = np.zeros((n, width))
    B[-width:] = np.eye(width)
    return A, B


def test_integral_gains_are_the_augmented_cares_by_scipy() -> None:
    scipy_linalg = pytest.importorskip("scipy.linalg")
    ia = quadctl.IntegralAction(enabled=True, q_z=2.0, q_p=0.5, max_accel_z=3.0, max_accel_p=2.0)
    d = quadctl.Design(q_z=np.diag([1.0, 2.0]), integral=ia)
    assert d.integral == ia
    g = d.build()
    assert g.integral is True
    A_z, B_z = _chain(3, 1)
    Q_z = np.diag([2.0, 1.0, 2.0])
    np.testing.assert_array_equal(g.q_z, Q_z)
    np.testing.assert_allclose(g.p_z, scipy_linalg.solve_continuous_are(A_z, B_z, Q_z, [[0.03]]), rtol=1e-9)
    A_p, B_p = _chain(3, 2)
    Q_p = np.diag([0.5, 0.5, 1.0, 1.0, 1.0, 1.0])
    np.testing.assert_array_equal(g.q_p, Q_p)
    np.testing.assert_allclose(g.p_p, scipy_linalg.solve_continuous_are(A_p, B_p, Q_p, 0.001 * np.eye(2)), rtol=1e-9)
    np.testing.assert_allclose(g.k_z, B_z.T @ g.p_z / 0.03, rtol=1e-12)
    np.testing.assert_allclose(g.k_p, B_p.T @ g.p_p / 0.001, rtol=1e-12)
    # The anti-windup bounds: the integral terms command at most max_accel.
    k_pi = np.abs(g.k_p[:, :2]).max()
    np.testing.assert_allclose(g.integral_limit, [2.0 / k_pi, 2.0 / k_pi, 3.0 / abs(g.k_z[0, 0])], rtol=1e-15)
    assert g.alpha_z == pytest.approx(1.0 / np.linalg.eigvalsh(g.p_z).max(), rel=1e-12)  # lambda_min(Q_z) = 1
    assert g.alpha_p == pytest.approx(0.5 / np.linalg.eigvalsh(g.p_p).max(), rel=1e-12)


def test_integral_action_presets() -> None:
    off = quadctl.IntegralAction.off()
    assert off.to_dict() == {"enabled": False, "q_z": 1.0, "q_p": 1.0, "max_accel_z": 0.5 * 9.806, "max_accel_p": 0.3 * 9.806}
    on = quadctl.IntegralAction.on(9.81)
    assert on.to_dict() == {"enabled": True, "q_z": 1.0, "q_p": 1.0, "max_accel_z": 0.5 * 9.81, "max_accel_p": 0.3 * 9.81}
    assert off.replace(enabled=True) == quadctl.IntegralAction.on(9.806)


@pytest.mark.parametrize(
    ("make", "field", "valid"),
    [
        (lambda: quadctl.Vehicle(mass=-1.0), "vehicle.mass", "> 0 [kg]"),
        (lambda: quadctl.Vehicle(mass=float("nan")), "vehicle.mass", "> 0 [kg]"),
        (lambda: quadctl.Vehicle(inertia=[1e-3, 0.0, 1e-3]), "vehicle.inertia[1] (Iyy)", "> 0 [kg m^2]"),
        (lambda: quadctl.Vehicle(arm_length=0), "vehicle.arm_length", "> 0 [m]"),
        (lambda: quadctl.Vehicle(thrust_factor=-1e-5), "airframe.thrust_factor", "> 0 [N s^2]"),
        (lambda: quadctl.Vehicle(min_rotor_speed=600.0), "airframe.min_rotor_speed", "[0, airframe.max_rotor_speed)"),
        (lambda: quadctl.IntegralAction(q_z=0.0), "integral.q_z", "> 0"),
        (lambda: quadctl.IntegralAction(max_accel_p=float("inf")), "integral.max_accel_p", "> 0 [m/s^2]"),
        (lambda: quadctl.IntegralAction.on(-9.81), "gravity", "> 0 [m/s^2]"),
        (lambda: quadctl.AttitudeSpec(bandwidth=[36.0, 0.0, 24.0]), "attitude_spec.bandwidth[1] (pitch)", "> 0 [rad/s]"),
        (lambda: quadctl.AttitudeSpec(integral_rate=-0.1), "attitude_spec.integral_rate", ">= 0 [1/s]"),
        (lambda: quadctl.AttitudePidConfig.for_vehicle(quadctl.Vehicle.paper(), max_thrust=0.0), "max_thrust", "> 0 [N]"),
        (lambda: quadctl.Limits(max_tilt=2.0), "limits.actuator.max_tilt", "(0, pi/2) [rad]"),
        (lambda: quadctl.Limits(min_tilt_cosine=1.0), "limits.guards.min_tilt_cosine", "in (0, 1)"),
        (lambda: quadctl.Limits(max_thrust=0.0), "limits.actuator.max_thrust", "> limits.actuator.min_thrust [N]"),
        (lambda: quadctl.Limits(max_acceleration=0.0), "limits.input.max_acceleration", "> 0 [m/s^2]"),
        (lambda: quadctl.Design(gamma_z=0.0), "gamma_z", "> 0"),
        (lambda: quadctl.Design(gamma_p=-1e-3), "gamma_p", "> 0"),
        (lambda: quadctl.PidGains(kp=-1.0), "attitude_pid.gains.kp[0] (roll)", ">= 0"),
        (lambda: quadctl.AttitudePidConfig(integral_limit=[0.1, 0.0, 0.1]), "attitude_pid.integral_limit[1] (pitch)", "> 0"),
        (lambda: quadctl.PdGains(kd_z=0), "pd.kd_z", "> 0"),
    ],
)
def test_invalid_parameter_names_field_and_range(make, field: str, valid: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(quadctl.InvalidParameterError) as info:
        make()
    e = info.value
    assert isinstance(e, quadctl.DesignError) and isinstance(e, ValueError) and isinstance(e, quadctl.QuadctlError)
    assert e.name == field
    assert valid in e.valid
    assert field in str(e) and valid in str(e)


LIMITS_FIELDS = [
    "max_tilt", "min_tilt_cosine", "min_thrust", "max_thrust", "min_vertical_accel", "max_dt",
    "max_position", "max_velocity", "max_angle", "max_rate", "max_acceleration",
]


def test_limits_fields_map_onto_distinct_parts() -> None:
    paper = quadctl.Limits.paper()
    for i, name in enumerate(LIMITS_FIELDS):
        value = 0.5 + 0.01 * i
        limits = quadctl.Limits(**{name: value})
        assert getattr(limits, name) == value
        assert all(getattr(limits, other) == getattr(paper, other) for other in LIMITS_FIELDS if other != name), name
    # Positional arguments keep their places: the new max_acceleration is last.
    values = [getattr(paper, name) for name in LIMITS_FIELDS]
    assert quadctl.Limits(*values) == paper
    assert paper.max_acceleration == 1e3


@pytest.mark.parametrize("q_z", [np.array([[1.0, 0.5], [0.0, 1.0]]), -np.eye(2), np.array([[1.0, np.nan], [np.nan, 1.0]])])
def test_invalid_weight(q_z: np.ndarray) -> None:
    with pytest.raises(quadctl.InvalidWeightError) as info:
        quadctl.Design(q_z=q_z)
    assert info.value.name == "q_z"
    assert "positive definite" in info.value.valid


def test_weight_shape_and_type_errors() -> None:
    with pytest.raises(quadctl.InvalidArgumentError, match=r"q_p: expected shape \(4, 4\), got shape \(2, 2\)"):
        quadctl.Design(q_p=np.eye(2))
    with pytest.raises(quadctl.InvalidArgumentTypeError, match="vehicle: expected a quadctl.Vehicle"):
        quadctl.Design(vehicle={"mass": 1.0})  # type: ignore[arg-type]
    with pytest.raises(quadctl.InvalidArgumentTypeError, match="gamma_z: expected a real number, got str"):
        quadctl.Design(gamma_z="0.03")  # type: ignore[arg-type]
    with pytest.raises(quadctl.InvalidArgumentError, match='derivative: unknown policy "pid"'):
        quadctl.AttitudePidConfig(derivative="pid")  # type: ignore[arg-type]


def test_frozen_and_replace() -> None:
    d = quadctl.Design.paper()
    with pytest.raises(AttributeError):
        d.gamma_z = 1.0  # type: ignore[misc]
    d2 = d.replace(gamma_z=0.1, q_p=2 * np.eye(4))
    assert d2.gamma_z == 0.1 and d.gamma_z == 0.03
    np.testing.assert_array_equal(d2.q_p, 2 * np.eye(4))
    assert d2 != d
    with pytest.raises(quadctl.InvalidParameterError):
        d.replace(gamma_z=-1.0)
    with pytest.raises(quadctl.InvalidArgumentError, match="unknown field gama_z; valid: vehicle, q_z, gamma_z"):
        d.replace(gama_z=1.0)
    heavy = d.replace(vehicle=d.vehicle.replace(mass=2.0))
    assert heavy.vehicle.mass == 2.0


@pytest.mark.parametrize(
    "obj",
    [
        quadctl.Vehicle(mass=1.3, inertia=[1e-3, 2e-3, 3e-3]),
        quadctl.Vehicle.x500(),
        quadctl.Vehicle(rotors=[[0.2, 0.15, 1], [-0.2, 0.15, -1], [-0.2, -0.15, 1], [0.2, -0.15, -1]]),
        quadctl.IntegralAction.on(9.81),
        quadctl.Design.for_vehicle(quadctl.Vehicle.hummingbird()),
        quadctl.AttitudeSpec(bandwidth=20.0, damping=[1.0, 1.0, 0.7]),
        quadctl.AttitudePidConfig.for_vehicle(quadctl.Vehicle.crazyflie()),
        quadctl.Limits(max_tilt=0.5),
        quadctl.Design(gamma_z=0.05, q_p=np.diag([1.0, 2.0, 3.0, 4.0]), limits=quadctl.Limits(max_dt=0.5)),
        quadctl.PidGains(kp=[1, 2, 3]),
        quadctl.AttitudePidConfig(derivative="on_measurement"),
        quadctl.PdGains(kp_xy=9.0),
        quadctl.State(position=[1, 2, 3], attitude_rate=[0.1, 0, 0]),
        quadctl.Reference(position=[1, 1, 1], yaw=0.5),
        quadctl.Wind(mean=[1, 0, 0], gust_std=0.5),
        quadctl.SensorNoise(position_std=0.01),
        quadctl.Mismatch(mass_scale=1.1, inertia_scale=0.9),
        quadctl.SimConfig(scenario="circle", law="lqr", duration=3, drag=0.2, wind={"mean": [1, 0, 0]}, seed=7),
    ],
)
def test_configs_pickle(obj: object) -> None:
    again = pickle.loads(pickle.dumps(obj))
    assert type(again) is type(obj)
    assert again == obj


def test_configs_work_with_multiprocessing() -> None:
    import multiprocessing as mp

    configs = [quadctl.SimConfig(scenario="step", duration=1.0, seed=s, noise={"position_std": 0.01}) for s in range(3)]
    with mp.get_context("spawn").Pool(2) as pool:
        results = pool.map(quadctl.simulate, configs)
    for c, r in zip(configs, results):
        assert r.config == c
        assert np.array_equal(r.position, quadctl.simulate(c).position)


# ---------------------------------------------------------------------- vehicle-derived designs


@pytest.mark.parametrize("name", quadctl.Vehicle.PRESETS)
def test_design_for_every_preset(name: str) -> None:
    v = quadctl.Vehicle.preset(name)
    d = quadctl.Design.for_vehicle(v)
    assert d.vehicle == v
    assert d.limits == quadctl.Limits.for_vehicle(v)
    # The paper's weights, integral action and feed-forward on, the thrust limit 20 % under the
    # rotors' capacity, the tilt that holds altitude there (at most 60 deg).
    assert (d.gamma_z, d.gamma_p) == (0.03, 0.001)
    assert d.integral == quadctl.IntegralAction.on(v.gravity)
    assert d.acceleration_feedforward is True
    assert d.limits.max_thrust == pytest.approx(0.8 * v.max_thrust(), rel=1e-15)
    assert d.limits.min_thrust == 0.0  # every preset's rotors may stop
    tilt = min(np.arccos(v.hover_thrust() / d.limits.max_thrust), np.pi / 3)
    assert d.limits.max_tilt == pytest.approx(tilt, rel=1e-15)
    assert d.limits.min_vertical_accel == pytest.approx(0.1 * v.gravity, rel=1e-15)
    assert d.build().integral is True


def test_design_for_an_overweight_vehicle_is_infeasible() -> None:
    heavy = quadctl.Vehicle.paper().replace(mass=5.0)  # 49 N against 0.8 * 39.26 N
    with pytest.raises(quadctl.InfeasibleError) as info:
        quadctl.Design.for_vehicle(heavy)
    e = info.value
    assert isinstance(e, quadctl.DesignError) and isinstance(e, ValueError)
    assert "hover thrust m g" in e.quantity
    assert e.value == pytest.approx(5.0 * 9.806)
    assert e.bound == pytest.approx(0.8 * 4 * 3.13e-5 * 560.0**2)
    assert e.relation == "<"
    assert f"{e.quantity} = {e.value}, must be < {e.bound}" in str(e)
    # Light enough to hover, too heavy to tilt 15 deg at the thrust limit: acos(m g / T) < 15 deg.
    tilting = quadctl.Vehicle.paper().replace(mass=3.15)
    with pytest.raises(quadctl.InfeasibleError) as info:
        quadctl.Design.for_vehicle(tilting)
    assert "tilt" in info.value.quantity and info.value.relation == ">="
    assert info.value.bound == pytest.approx(np.radians(15.0))
    assert info.value.value == pytest.approx(np.arccos(3.15 * 9.806 / (0.8 * 4 * 3.13e-5 * 560.0**2)))
    # Limits.for_vehicle of a vehicle that cannot hover: no tilt left.
    with pytest.raises(quadctl.InvalidParameterError, match=r"limits\.actuator\.max_tilt"):
        quadctl.Limits.for_vehicle(heavy)


def test_attitude_pid_for_vehicle_scales_by_inertia() -> None:
    """Kp = I wn^2, Kd = 2 zeta wn I, Ki = rate Kp with wn = min(bandwidth, sqrt(tau / (I 0.1 rad)))
    (the core's documented rule), evaluated here from the allocation's authority at the thrust."""
    v = quadctl.Vehicle.paper()
    cfg = quadctl.AttitudePidConfig.for_vehicle(v)
    assert cfg == quadctl.AttitudePidConfig.for_vehicle(v, max_thrust=quadctl.Limits.for_vehicle(v).max_thrust, spec=quadctl.AttitudeSpec())
    assert cfg.derivative == "on_measurement"
    b, d, w_max = v.thrust_factor, v.drag_factor, v.max_rotor_speed**2
    I = v.inertia
    # Roll/pitch at the thrust limit: each rotor moves +-room around h = T / (4 b); the + frame's
    # two rotors on the axis give b room (2 l^2) / l = 2 b l room.
    h = quadctl.Limits.for_vehicle(v).max_thrust / (4 * b)
    tilt = 2 * b * v.arm_length * min(h, w_max - h)
    h_hover = v.hover_thrust() / (4 * b)
    yaw = 4 * d * min(h_hover, w_max - h_hover)
    spec = quadctl.AttitudeSpec()
    wn = np.minimum(spec.bandwidth, np.sqrt(np.array([tilt, tilt, yaw]) / (I * 0.1)))
    np.testing.assert_allclose(cfg.gains.kp, I * wn**2, rtol=1e-12)
    np.testing.assert_allclose(cfg.gains.kd, 2 * spec.damping * wn * I, rtol=1e-12)
    np.testing.assert_allclose(cfg.gains.ki, 0.1 * cfg.gains.kp, rtol=1e-12)
    # Roll and pitch reach the 36 rad/s bandwidth (Kp 2.98, Kd 0.199: Table 1's 3 and 0.2 within
    # 1 %); yaw is held to the rotors' authority at hover, 21.5 rad/s (Kp 2.35).
    np.testing.assert_allclose(cfg.gains.kp[:2], [2.9808, 2.9808], rtol=1e-12)
    assert wn[2] == pytest.approx(21.48, abs=0.01)
    # Anti-windup: 10 % of the authority at hover.
    tilt_hover = 2 * b * v.arm_length * min(h_hover, w_max - h_hover)
    np.testing.assert_allclose(cfg.integral_limit, 0.1 * np.array([tilt_hover, tilt_hover, yaw]), rtol=1e-12)
    # A slower spec is taken as given.
    slow = quadctl.AttitudePidConfig.for_vehicle(v, spec=quadctl.AttitudeSpec(bandwidth=12.0, damping=1.0, integral_rate=0.0))
    np.testing.assert_allclose(slow.gains.kp, I * 144.0, rtol=1e-12)
    np.testing.assert_array_equal(slow.gains.ki, [0.0, 0.0, 0.0])


def test_attitude_pid_for_a_vehicle_without_authority_is_infeasible() -> None:
    sluggish = quadctl.Vehicle.paper().replace(inertia=[1.0, 1.0, 1.0])
    with pytest.raises(quadctl.InfeasibleError) as info:
        quadctl.AttitudePidConfig.for_vehicle(sluggish)
    assert "attitude bandwidth (roll)" in info.value.quantity
    assert info.value.bound == 10.0 and info.value.relation == ">="
    with pytest.raises(quadctl.InvalidArgumentTypeError, match="spec: expected a quadctl.AttitudeSpec"):
        quadctl.AttitudePidConfig.for_vehicle(quadctl.Vehicle.paper(), spec={"bandwidth": 10})  # type: ignore[arg-type]


def test_attitude_spec_defaults_and_scalars() -> None:
    s = quadctl.AttitudeSpec()
    np.testing.assert_array_equal(s.bandwidth, [36.0, 36.0, 24.0])
    np.testing.assert_array_equal(s.damping, [1.2, 1.2, 0.8])
    assert s.integral_rate == 0.1
    np.testing.assert_array_equal(quadctl.AttitudeSpec(bandwidth=20).bandwidth, [20.0, 20.0, 20.0])
    assert s.replace(integral_rate=0.2).integral_rate == 0.2
