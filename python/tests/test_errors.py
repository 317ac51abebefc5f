"""Every error path raises the documented exception, and nothing else comes out.

The hierarchy (see `quadctl._core`): QuadctlError; bad arguments are InvalidArgumentError
(a ValueError) or InvalidArgumentTypeError (a TypeError); RiccatiError, DesignError and SimError
have one subclass per Rust variant; LogError per LogError variant. A hypothesis test feeds random
shapes, dtypes and values to the public functions: only QuadctlError subclasses may come out, in
particular never a PanicException (pyo3's translation of a Rust panic).
"""

from __future__ import annotations

import pickle
from pathlib import Path
from typing import Any, Callable

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import quadctl

EYE2 = np.eye(2)
A2 = np.array([[0.0, 1.0], [0.0, 0.0]])
B2 = np.array([[0.0], [1.0]])


def test_hierarchy() -> None:
    q = quadctl.QuadctlError
    assert issubclass(quadctl.InvalidArgumentError, q) and issubclass(quadctl.InvalidArgumentError, ValueError)
    assert issubclass(quadctl.InvalidArgumentTypeError, q) and issubclass(quadctl.InvalidArgumentTypeError, TypeError)
    riccati_values = [quadctl.NonFiniteError, quadctl.QNotSymmetricError, quadctl.QNotPositiveSemidefiniteError, quadctl.RNotPositiveDefiniteError]
    riccati_other = [quadctl.UnstabilizableError, quadctl.UndetectableError, quadctl.NoConvergenceError, quadctl.NotStabilizingError]
    for e in riccati_values:
        assert issubclass(e, quadctl.RiccatiError) and issubclass(e, ValueError)
    for e in riccati_other:
        assert issubclass(e, quadctl.RiccatiError) and not issubclass(e, ValueError)
    for e in (quadctl.InvalidParameterError, quadctl.InvalidWeightError, quadctl.InfeasibleError, quadctl.DesignRiccatiError):
        assert issubclass(e, quadctl.DesignError) and issubclass(e, ValueError) and issubclass(e, q)
    assert issubclass(quadctl.InvalidConfigError, quadctl.SimError) and issubclass(quadctl.InvalidConfigError, ValueError)
    assert issubclass(quadctl.SimDesignError, quadctl.SimError) and issubclass(quadctl.SimDesignError, ValueError)
    assert issubclass(quadctl.DivergedError, quadctl.SimError) and not issubclass(quadctl.DivergedError, ValueError)
    assert issubclass(quadctl.LogIoError, quadctl.LogError) and issubclass(quadctl.LogIoError, OSError)
    for e in (quadctl.McapError, quadctl.LogSerializationError, quadctl.LogStateError, quadctl.LogTimeError):
        assert issubclass(e, quadctl.LogError)
    assert issubclass(quadctl.LogError, q) and issubclass(quadctl.SimError, q) and issubclass(quadctl.RiccatiError, q)
    # Exceptions pickle (multiprocessing sends them back to the parent).
    e = pickle.loads(pickle.dumps(quadctl.UnstabilizableError("x")))
    assert type(e) is quadctl.UnstabilizableError and str(e) == "x"


@pytest.mark.parametrize(
    ("call", "exc", "message"),
    [
        # solve_care / lqr: shapes, dtypes, values
        (lambda: quadctl.solve_care(np.eye(3)[:2], B2, EYE2, [[1.0]]), quadctl.InvalidArgumentError, r"A: expected a square \(n, n\) matrix with n in 1..=12, got shape \(2, 3\)"),
        (lambda: quadctl.solve_care(np.eye(13), np.ones((13, 1)), np.eye(13), [[1.0]]), quadctl.InvalidArgumentError, "n in 1..=12"),
        (lambda: quadctl.solve_care(A2, np.ones((2, 5)), EYE2, np.eye(5)), quadctl.InvalidArgumentError, r"B: expected shape \(n, m\) = \(2, m\) with m in 1..=4, got shape \(2, 5\)"),
        (lambda: quadctl.solve_care(A2, B2, np.eye(3), [[1.0]]), quadctl.InvalidArgumentError, r"Q: expected shape \(n, n\) = \(2, 2\)"),
        (lambda: quadctl.solve_care(A2, B2, EYE2, EYE2), quadctl.InvalidArgumentError, r"R: expected shape \(m, m\) = \(1, 1\)"),
        (lambda: quadctl.solve_care(A2, [0.0, 1.0], EYE2, [[1.0]]), quadctl.InvalidArgumentError, r"B: expected a 2-D array \(matrix\), got shape \(2,\)"),
        (lambda: quadctl.solve_care(np.zeros((2, 2, 2)), B2, EYE2, [[1.0]]), quadctl.InvalidArgumentError, r"A: expected a 2-D array \(matrix\), got shape \(2, 2, 2\)"),
        (lambda: quadctl.solve_care(A2.astype(complex), B2, EYE2, [[1.0]]), quadctl.InvalidArgumentTypeError, "A: expected a real .* got dtype complex128"),
        (lambda: quadctl.solve_care("A", B2, EYE2, [[1.0]]), quadctl.InvalidArgumentTypeError, "A: expected an array of real numbers, got str"),
        (lambda: quadctl.solve_care(A2, B2, np.array([["a", "b"], ["c", "d"]]), [[1.0]]), quadctl.InvalidArgumentTypeError, "Q: expected a real"),
        (lambda: quadctl.solve_care(A2, B2, EYE2 > 0, [[1.0]]), quadctl.InvalidArgumentTypeError, "got dtype bool"),
        (lambda: quadctl.solve_care([[0, 1], [0]], B2, EYE2, [[1.0]]), quadctl.InvalidArgumentError, "A: expected an array of real numbers"),
        (lambda: quadctl.solve_care(A2, B2, EYE2, [[np.nan]]), quadctl.NonFiniteError, r"R: every entry must be finite"),
        (lambda: quadctl.lqr([[0.0, np.inf], [0.0, 0.0]], B2, EYE2, [[1.0]]), quadctl.NonFiniteError, "A: every entry must be finite"),
        (lambda: quadctl.solve_care(A2, B2, [[1.0, 2.0], [0.0, 1.0]], [[1.0]]), quadctl.QNotSymmetricError, "Q must be symmetric"),
        (lambda: quadctl.solve_care(A2, B2, -EYE2, [[1.0]]), quadctl.QNotPositiveSemidefiniteError, "Q must be positive semidefinite"),
        (lambda: quadctl.solve_care(A2, B2, EYE2, [[0.0]]), quadctl.RNotPositiveDefiniteError, "R must be symmetric positive definite"),
        (lambda: quadctl.solve_care(np.eye(2), np.zeros((2, 1)), EYE2, [[1.0]]), quadctl.UnstabilizableError, r"\(A, B\) is not stabilizable"),
        (lambda: quadctl.solve_care(np.diag([0.0, -1.0]), EYE2, np.diag([0.0, 1.0]), EYE2), quadctl.UndetectableError, r"\(A, Q\) is not detectable"),
        # design
        (lambda: quadctl.Vehicle(mass=-1), quadctl.InvalidParameterError, r"vehicle.mass = -1: must be finite and > 0 \[kg\]"),
        (lambda: quadctl.Vehicle(mass=True), quadctl.InvalidArgumentTypeError, "vehicle.mass: expected a real number, got bool"),
        (lambda: quadctl.Vehicle(inertia=[1, 2]), quadctl.InvalidArgumentError, r"vehicle.inertia: expected shape \(3,\), got shape \(2,\)"),
        (lambda: quadctl.Design(q_z=[[1, 0], [0, -1]]), quadctl.InvalidWeightError, "q_z must be finite, symmetric and positive definite"),
        (lambda: quadctl.Design(gamma_z=1e-300), quadctl.DesignRiccatiError, r"Riccati equation P_z \(20\)"),
        (lambda: quadctl.Design(integral=quadctl.IntegralAction(enabled=True), gamma_z=1e-300), quadctl.DesignRiccatiError, r"Riccati equation P_z \(20\) with integral"),
        (lambda: quadctl.Design(integral=True), quadctl.InvalidArgumentTypeError, "integral: expected a quadctl.IntegralAction, got bool"),
        (lambda: quadctl.IntegralAction(enabled=1), quadctl.InvalidArgumentTypeError, "integral.enabled: expected a bool, got int"),
        (
            lambda: quadctl.Design.for_vehicle(quadctl.Vehicle(mass=5)),
            quadctl.InfeasibleError,
            r"the vehicle cannot fly this design: hover thrust m g \[N\] \(against 0.8 of the rotors' full thrust\) = 49.0299\d*, must be < 31.4101\d*",
        ),
        (lambda: quadctl.Design.for_vehicle("x500"), quadctl.InvalidArgumentTypeError, "vehicle: expected a quadctl.Vehicle, got str"),
        (lambda: quadctl.Vehicle.preset("f450"), quadctl.InvalidArgumentError, 'unknown vehicle preset "f450"; valid: "paper", "crazyflie", "hummingbird", "x500"'),
        (lambda: quadctl.Vehicle(rotors=np.eye(4, 3), frame="plus"), quadctl.InvalidArgumentError, "not both"),
        (lambda: quadctl.Vehicle(rotors=[[0.2, 0, 1], [0, 0.2, 1], [-0.2, 0, 1], [0, -0.2, 1]]), quadctl.InvalidParameterError, r"airframe.rotors\[i\].spin = 4: must be two rotors clockwise and two counter-clockwise"),
        (lambda: quadctl.AttitudeSpec(damping=-1), quadctl.InvalidParameterError, r"attitude_spec.damping\[0\] \(roll\) = -1"),
        (lambda: quadctl.AttitudePidConfig.for_vehicle(quadctl.Vehicle(inertia=[1, 1, 1])), quadctl.InfeasibleError, r"attitude bandwidth \(roll\)"),
        (lambda: quadctl.State.from_quaternion([0, 0, 0], [0, 0, 0], [0, 0, 0, 0], [0, 0, 0]), quadctl.InvalidArgumentError, "q: must have a finite, non-zero norm"),
        (lambda: quadctl.Controller(law="mpc"), quadctl.InvalidArgumentError, 'law: unknown law "mpc"; valid: "ioc", "lqr", "pd"'),
        (lambda: quadctl.Controller(law=3), quadctl.InvalidArgumentTypeError, "law: expected a str"),
        (lambda: quadctl.Controller(design=1), quadctl.InvalidArgumentTypeError, "design: expected a quadctl.Design"),
        (lambda: quadctl.flag_names(-1), quadctl.InvalidArgumentError, "flags = -1"),
        # simulator
        (lambda: quadctl.simulate("hover"), quadctl.InvalidArgumentError, 'scenario: unknown scenario "hover"; valid: "step", "circle"'),
        (lambda: quadctl.simulate("step", model="quad"), quadctl.InvalidArgumentError, 'model: unknown model "quad"; valid: "paper", "rigid"'),
        (lambda: quadctl.simulate("step", integrator="rk45"), quadctl.InvalidArgumentError, 'valid: "rk4", "euler"'),
        (lambda: quadctl.simulate("step", controller=1), quadctl.InvalidArgumentTypeError, "controller: expected"),
        (lambda: quadctl.simulate("step", dt=0.1), quadctl.InvalidConfigError, r"dt = 0.1: must be finite, in \[1e-6, 0.01\] \[s\]"),
        (lambda: quadctl.simulate("step", duration=-1), quadctl.InvalidConfigError, "duration = -1"),
        (lambda: quadctl.simulate("step", control_period=0.0015), quadctl.InvalidConfigError, "control_period = 0.0015: must be a multiple of dt"),
        (lambda: quadctl.simulate("step", wind={"mean": [1, 0, 0]}), quadctl.InvalidConfigError, "options.drag"),
        (lambda: quadctl.simulate("step", wind={"speed": 1}), quadctl.InvalidArgumentError, "wind: unknown field 'speed'; valid: mean, gust_std, gust_time_constant"),
        (lambda: quadctl.Wind(gust_std=-1), quadctl.InvalidConfigError, "options.wind.gust_std = -1"),
        (lambda: quadctl.SensorNoise(attitude_std=1.0), quadctl.InvalidConfigError, r"options.noise.attitude_std = 1: must be finite, in \[0, 0.5\] \[rad\]"),
        (lambda: quadctl.Mismatch(mass_scale=20), quadctl.InvalidConfigError, "options.mismatch.mass_scale = 20"),
        (lambda: quadctl.simulate("step", seed=-1), quadctl.InvalidArgumentError, r"seed = -1: must be an int in \[0, 2\*\*64 - 1\]"),
        (lambda: quadctl.simulate("step", seed=1.5), quadctl.InvalidArgumentTypeError, "seed: expected an int"),
        (lambda: quadctl.simulate(quadctl.SimConfig(), dt=0.002), quadctl.InvalidArgumentError, "scenario is a SimConfig: give the other options in it"),
        (lambda: quadctl.simulate("step", controller=quadctl.Controller(), design=quadctl.Design()), quadctl.InvalidArgumentError, "do not pass design="),
        (
            lambda: quadctl.simulate("step", duration=0.1, design=quadctl.Design(vehicle=quadctl.Vehicle(mass=1e308)), mismatch={"mass_scale": 10}),
            quadctl.SimDesignError,
            "controller design: vehicle.mass = inf",
        ),
        (lambda: quadctl.simulate("step", duration=0.1, mcap="/nonexistent-dir/x.mcap"), quadctl.LogIoError, "log I/O"),
        (lambda: quadctl.simulate("step", duration=0.1, mcap=""), quadctl.InvalidArgumentError, "path: must not be empty"),
        (lambda: quadctl.simulate("step", duration=0.1, mcap=3), quadctl.InvalidArgumentTypeError, "path: expected a str"),
        (lambda: quadctl.monte_carlo("step", runs=0), quadctl.InvalidArgumentError, r"runs = 0: must be an int in \[1, 100000\]"),
        (lambda: quadctl.monte_carlo("step", mass_spread=2.0), quadctl.InvalidConfigError, "mass_spread = 2"),
        (lambda: quadctl.monte_carlo("step", wind_speed_max=1.0), quadctl.InvalidConfigError, "base.options.drag"),
    ],
)
def test_error_paths(call: Callable[[], Any], exc: type[BaseException], message: str) -> None:
    with pytest.raises(exc, match=message) as info:
        call()
    assert isinstance(info.value, quadctl.QuadctlError)


def test_design_riccati_error_has_the_riccati_error_as_cause() -> None:
    with pytest.raises(quadctl.DesignRiccatiError) as info:
        quadctl.Design(gamma_z=1e-300)
    assert info.value.equation == "P_z (20)"
    assert isinstance(info.value.__cause__, quadctl.RiccatiError)


def test_sim_design_error_has_the_design_error_as_cause() -> None:
    with pytest.raises(quadctl.SimDesignError) as info:
        quadctl.simulate("step", duration=0.1, design=quadctl.Design(vehicle=quadctl.Vehicle(mass=1e308)), mismatch={"mass_scale": 10})
    assert isinstance(info.value.__cause__, quadctl.InvalidParameterError)
    assert info.value.__cause__.name == "vehicle.mass"


def test_invalid_config_attributes() -> None:
    with pytest.raises(quadctl.InvalidConfigError) as info:
        quadctl.SimConfig(dt=-1.0)
    assert (info.value.field, info.value.value) == ("dt", -1.0)
    assert "[1e-6, 0.01]" in info.value.valid


def test_log_io_error_is_an_oserror(tmp_path: Path) -> None:
    r = quadctl.simulate("step", duration=0.01)
    with pytest.raises(OSError):
        r.to_mcap(tmp_path / "missing" / "x.mcap")


# --------------------------------------------------------------------------- random arguments

dtypes = st.sampled_from([np.float64, np.float32, np.int64, np.uint8, np.bool_, np.complex128, np.str_, object])
shapes = hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=13)
arrays = dtypes.flatmap(
    lambda dt: hnp.arrays(
        dt,
        shapes,
        elements=st.floats(allow_nan=True, allow_infinity=True, width=64) if dt in (np.float64,) else None,
    )
    if dt is not object
    else st.just(np.array([1, "a", None], dtype=object))
)
scalars = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.booleans(),
    st.none(),
    st.text(max_size=5),
    st.complex_numbers(),
    st.just(b"x"),
)
anything = st.one_of(
    arrays,
    scalars,
    st.lists(st.one_of(st.floats(), st.integers(-5, 5)), max_size=13),
    st.lists(st.lists(st.floats(-10, 10), min_size=0, max_size=4), max_size=4),
    st.dictionaries(st.text(max_size=4), scalars, max_size=2),
)
square = st.integers(1, 4).flatmap(lambda n: hnp.arrays(np.float64, (n, n), elements=st.floats(-1e3, 1e3)))


def only_documented(call: Callable[[], Any]) -> None:
    try:
        call()
    except quadctl.QuadctlError:
        pass
    except BaseException as e:  # PanicException derives from BaseException
        raise AssertionError(f"undocumented exception {type(e).__module__}.{type(e).__name__}: {e}") from e


FUZZ = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


@FUZZ
@given(anything, anything, anything, anything)
def test_fuzz_care_arguments(A: Any, B: Any, Q: Any, R: Any) -> None:
    only_documented(lambda: quadctl.solve_care(A, B, Q, R))
    only_documented(lambda: quadctl.lqr(A, B, Q, R))


@FUZZ
@given(square, st.integers(1, 4), st.data())
def test_fuzz_care_values(A: np.ndarray, m: int, data: st.DataObject) -> None:
    n = A.shape[0]
    B = data.draw(hnp.arrays(np.float64, (n, m), elements=st.floats(-1e3, 1e3)))
    Q = data.draw(hnp.arrays(np.float64, (n, n), elements=st.floats(-1e3, 1e3)))
    R = data.draw(hnp.arrays(np.float64, (m, m), elements=st.floats(-1e3, 1e3)))
    for q in (Q, Q @ Q.T, Q + Q.T):
        for r in (R, R @ R.T, R @ R.T + np.eye(m)):
            try:
                P = quadctl.solve_care(A, B, q, r)
            except quadctl.RiccatiError:
                continue
            except BaseException as e:
                raise AssertionError(f"undocumented exception {type(e).__name__}: {e}") from e
            assert P.shape == (n, n) and np.isfinite(P).all()


@FUZZ
@given(anything, anything, anything)
def test_fuzz_controller_step(state: Any, reference: Any, dt: Any) -> None:
    c = quadctl.Controller()
    try:
        cmd = c.step(state, reference, dt)
    except quadctl.QuadctlError:
        return
    except BaseException as e:
        raise AssertionError(f"undocumented exception {type(e).__name__}: {e}") from e
    # Whatever came in, a command came out finite (the Rust tick's guarantee).
    assert np.isfinite(cmd.thrust) and np.isfinite(cmd.torque).all() and np.isfinite(cmd.rotor_speed_sq).all()


@FUZZ
@given(anything, anything, anything)
def test_fuzz_step_batch(states: Any, references: Any, dt: Any) -> None:
    only_documented(lambda: quadctl.Controller(law="lqr").step_batch(states, references, dt))


VEHICLE_FIELDS = [
    "mass", "gravity", "inertia", "rotor_inertia", "frame", "arm_length", "thrust_factor", "drag_factor",
    "min_rotor_speed", "max_rotor_speed", "rotors",
]
layouts = st.one_of(
    hnp.arrays(np.float64, (4, 3), elements=st.floats(allow_nan=True, allow_infinity=True, width=64)),
    hnp.arrays(np.float64, (4, 3), elements=st.sampled_from([-1.0, 1.0, 0.0, 0.2, -0.2, 0.5])),
)


@FUZZ
@given(st.dictionaries(st.sampled_from(VEHICLE_FIELDS), st.one_of(anything, st.sampled_from(["plus", "x"])), max_size=3), st.one_of(st.none(), layouts))
def test_fuzz_vehicle(kwargs: dict[str, Any], rotors: Any) -> None:
    if rotors is not None:
        kwargs["rotors"] = rotors
    only_documented(lambda: quadctl.Vehicle(**kwargs))
    only_documented(lambda: quadctl.Vehicle.paper().replace(**kwargs))
    try:
        v = quadctl.Vehicle(**kwargs)
    except quadctl.QuadctlError:
        return
    # Whatever was accepted round-trips and designs (or refuses to, with a typed error).
    assert quadctl.Vehicle(**v.to_dict()) == v
    only_documented(lambda: quadctl.Design.for_vehicle(v))
    only_documented(lambda: quadctl.Controller.for_vehicle(v))


@FUZZ
@given(anything, anything, anything, anything, anything)
def test_fuzz_estimator_states(position: Any, velocity: Any, attitude: Any, body_rate: Any, order: Any) -> None:
    only_documented(lambda: quadctl.State.from_quaternion(position, velocity, attitude, body_rate, order=order))
    only_documented(lambda: quadctl.State.from_quaternion([0, 0, 0], [0, 0, 0], attitude, [0, 0, 0]))
    only_documented(lambda: quadctl.State.from_rotation(position, velocity, attitude, body_rate))


@FUZZ
@given(
    st.dictionaries(st.sampled_from(["enabled", "q_z", "q_p", "max_accel_z", "max_accel_p"]), st.one_of(anything, st.booleans()), max_size=3),
    st.dictionaries(st.sampled_from(["bandwidth", "damping", "integral_rate"]), anything, max_size=2),
    st.one_of(anything, st.floats(0.0, 50.0)),
)
def test_fuzz_integral_and_attitude_spec(integral: dict[str, Any], spec: dict[str, Any], max_thrust: Any) -> None:
    only_documented(lambda: quadctl.Design(integral=quadctl.IntegralAction(**integral)))
    only_documented(lambda: quadctl.IntegralAction.on(max_thrust))
    only_documented(lambda: quadctl.AttitudePidConfig.for_vehicle(quadctl.Vehicle.paper(), max_thrust, quadctl.AttitudeSpec(**spec)))


@FUZZ
@given(st.dictionaries(st.sampled_from(["q_z", "gamma_z", "q_p", "gamma_p", "limits", "acceleration_feedforward", "vehicle", "integral"]), anything, max_size=3))
def test_fuzz_design(kwargs: dict[str, Any]) -> None:
    only_documented(lambda: quadctl.Design(**kwargs))
    only_documented(lambda: quadctl.Controller(law="pd", design=kwargs.get("q_z")))


# Simulation options: durations stay short (or invalid) so that a run costs milliseconds.
short = st.one_of(st.floats(-1.0, 0.02), st.just(float("nan")), st.just(float("inf")), st.text(max_size=3), st.none())


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    scenario=st.one_of(st.sampled_from(["step", "circle"]), scalars),
    controller=st.one_of(st.sampled_from(["ioc", "lqr", "pd"]), scalars),
    model=st.one_of(st.sampled_from(["paper", "rigid"]), scalars),
    duration=short,
    dt=st.one_of(st.sampled_from([1e-3, 5e-4, 1e-4]), scalars),
    drag=st.one_of(st.none(), st.floats(-1, 200), arrays),
    wind=st.one_of(st.none(), st.dictionaries(st.sampled_from(["mean", "gust_std", "gust_time_constant"]), anything, max_size=2)),
    noise=st.one_of(st.none(), st.dictionaries(st.sampled_from(["position_std", "attitude_std"]), anything, max_size=2)),
    mismatch=st.one_of(st.none(), st.dictionaries(st.sampled_from(["mass_scale", "inertia_scale"]), anything, max_size=2)),
    ideal_attitude=st.one_of(st.booleans(), scalars),
    seed=st.one_of(st.integers(-5, 2**65), scalars),
)
def test_fuzz_simulate(**kwargs: Any) -> None:
    only_documented(lambda: quadctl.simulate(**kwargs))


@settings(max_examples=40, deadline=None)
@given(runs=st.one_of(st.integers(-2, 3), scalars), spread=st.one_of(st.floats(-1, 2), scalars), window=short)
def test_fuzz_monte_carlo(runs: Any, spread: Any, window: Any) -> None:
    base = quadctl.SimConfig(duration=0.05)
    only_documented(lambda: quadctl.monte_carlo(base, runs=runs, mass_spread=spread, converged_window=window))
