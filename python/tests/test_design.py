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
    pid = quadctl.AttitudePidConfig.paper()
    np.testing.assert_array_equal(pid.gains.kp, [3, 3, 3])  # Table 1
    np.testing.assert_array_equal(pid.gains.ki, [0.3, 0.3, 0.3])
    np.testing.assert_array_equal(pid.gains.kd, [0.2, 0.2, 0.2])
    assert pid.derivative == "on_measurement"
    assert quadctl.PdGains.paper().to_dict() == {"kp_xy": 16.0, "kd_xy": 8.0, "kp_z": 6.25, "kd_z": 5.0}


def test_gains_are_the_care_solutions() -> None:
    g = quadctl.Design.paper().build()
    A_z = np.array([[0.0, 1.0], [0.0, 0.0]])
    np.testing.assert_allclose(g.p_z, quadctl.solve_care(A_z, [[0.0], [1.0]], np.eye(2), [[0.03]]), rtol=1e-12)
    A_p = np.zeros((4, 4))
    A_p[0, 2] = A_p[1, 3] = 1.0
    B_p = np.zeros((4, 2))
    B_p[2, 0] = B_p[3, 1] = 1.0
    np.testing.assert_allclose(g.p_p, quadctl.solve_care(A_p, B_p, np.eye(4), 0.001 * np.eye(2)), rtol=1e-12)
    np.testing.assert_allclose(g.k_z, np.array([[0.0, 1.0]]) @ g.p_z / 0.03, rtol=1e-12)
    # alpha = lambda_min(Q) / lambda_max(P) (Theorems 1, 2)
    assert g.alpha_z == pytest.approx(1.0 / np.linalg.eigvalsh(g.p_z).max(), rel=1e-12)
    assert g.alpha_p == pytest.approx(1.0 / np.linalg.eigvalsh(g.p_p).max(), rel=1e-12)


@pytest.mark.parametrize(
    ("make", "field", "valid"),
    [
        (lambda: quadctl.Vehicle(mass=-1.0), "vehicle.mass", "> 0 [kg]"),
        (lambda: quadctl.Vehicle(mass=float("nan")), "vehicle.mass", "> 0 [kg]"),
        (lambda: quadctl.Vehicle(inertia=[1e-3, 0.0, 1e-3]), "vehicle.inertia[1] (Iyy)", "> 0 [kg m^2]"),
        (lambda: quadctl.Vehicle(arm_length=0), "vehicle.arm_length", "> 0 [m]"),
        (lambda: quadctl.Limits(max_tilt=2.0), "limits.max_tilt", "(0, pi/2)"),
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
        quadctl.Limits(max_tilt=0.5),
        quadctl.Design(gamma_z=0.05, q_p=np.diag([1.0, 2.0, 3.0, 4.0]), limits=quadctl.Limits(max_dt=0.5)),
        quadctl.PidGains(kp=[1, 2, 3]),
        quadctl.AttitudePidConfig(derivative="on_error"),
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
