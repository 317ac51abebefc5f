"""`reference=` and `initial_state=` (issue 11, items 1-2): waypoint missions, lemniscates,
hovers and sampled numpy arrays flown by `simulate`, typed errors for bad arrays, and the
initial state in the trace's first row and in the MCAP file (read back with the official
`mcap` reader)."""

from __future__ import annotations

import json
import pickle
import sys
from pathlib import Path

import numpy as np
import pytest

import quadctl
from _mcap_io import arrays_from_mcap, assert_bitwise_equal, telemetry

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tests" / "mcap"))
from check_mcap import check_file  # noqa: E402

# A square mission at 1.5 m: 2 m sides, 4 s per side, yaw turning with the path.
SQUARE = np.array([[0, 0, 1.5], [2, 0, 1.5], [2, 2, 1.5], [0, 2, 1.5], [0, 0, 1.5]], dtype=float)
SQUARE_T = np.array([0.0, 4.0, 8.0, 12.0, 16.0])
SQUARE_YAW = np.array([0.0, 0.5, 1.0, 1.5, 2.0])
# The rigid body reaches each corner (where the reference is at rest) within this [m].
CORNER_TOL = 0.05
# Interpolating 1 ms samples of the figure-8 with their exact derivatives: the quintic Hermite
# error is O(h^6) (far below rounding), so the sampled reference is the analytic one to rounding.
SAMPLED_REF_TOL = 1e-9  # [m], [m/s]
# numpy.gradient (second order) of 1 ms samples of the figure-8: O(h^2 |P'''|) ~ 1e-6.
GRADIENT_TOL = 1e-5  # [m/s]


def test_a_waypoint_mission_is_flown_by_the_rigid_body() -> None:
    w = quadctl.Waypoints(SQUARE, SQUARE_T, SQUARE_YAW)
    r = quadctl.simulate(reference=w, model="rigid")
    assert r.config.duration == pytest.approx(16.0 + 2.0)  # last time + 2 s by default
    assert r.config.reference == w
    np.testing.assert_array_equal(r.position[0], SQUARE[0])  # starts at rest at waypoint 0
    for p, t, yaw in zip(SQUARE, SQUARE_T, SQUARE_YAW):
        k = int(np.argmin(np.abs(r.t - t)))
        np.testing.assert_array_equal(r.position_ref[k], p)  # the reference passes the corner
        assert r.attitude_ref[k, 2] == pytest.approx(yaw, abs=1e-12)
        assert np.linalg.norm(r.position[k] - p) < CORNER_TOL, (t, r.position[k])
    assert np.linalg.norm(r.error[-1]) < 0.01
    assert r.metrics["max_tilt"] < np.radians(20)


def test_a_lemniscate_is_the_figure8_scenario_bit_for_bit() -> None:
    fig8 = quadctl.simulate("figure8", model="rigid", duration=4.0)
    ours = quadctl.simulate(reference=quadctl.Lemniscate(), model="rigid", duration=4.0)
    for name in ("position", "velocity", "attitude", "position_ref", "thrust"):
        np.testing.assert_array_equal(getattr(ours, name), getattr(fig8, name), err_msg=name)
    wide = quadctl.Lemniscate(center=[1, 0, 2], half_length=2.0, half_width=0.5, period=10.0)
    r = quadctl.simulate(reference=wide)
    assert r.config.duration == 20.0  # two laps
    np.testing.assert_allclose(r.position_ref[:, 2], 2.0)
    assert r.position_ref[:, 0].max() == pytest.approx(3.0, abs=1e-6)


def test_a_hover_holds_its_point_and_a_scenario_name_is_the_scenario() -> None:
    r = quadctl.simulate(reference=quadctl.Hover(position=[1, 2, 3], yaw=0.5), duration=2.0)
    np.testing.assert_array_equal(r.position[0], [1, 2, 3])
    assert np.abs(r.error).max() < 1e-9
    assert r.attitude[0, 2] == 0.5
    by_name = quadctl.simulate(reference="circle", duration=1.0)
    circle = quadctl.simulate("circle", duration=1.0)
    np.testing.assert_array_equal(by_name.position, circle.position)
    assert by_name.config == circle.config and by_name.config.reference is None
    assert quadctl.SimConfig(reference="mission").duration == 15.0


def lemniscate_samples(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The figure-8's analytic P, V, A (Lemniscate() defaults: a = 1, b = 0.5, 8 s, z = 1)."""
    w, a, b = 2 * np.pi / 8.0, 1.0, 0.5
    p = np.stack([a * np.sin(w * t), b * np.sin(2 * w * t), np.ones_like(t)], axis=1)
    v = np.stack([a * w * np.cos(w * t), 2 * b * w * np.cos(2 * w * t), 0 * t], axis=1)
    acc = np.stack([-a * w**2 * np.sin(w * t), -4 * b * w**2 * np.sin(2 * w * t), 0 * t], axis=1)
    return p, v, acc


def test_sampled_arrays_fly_as_the_analytic_reference() -> None:
    t = np.arange(0, 4001) * 1e-3
    p, v, acc = lemniscate_samples(t)
    sampled = quadctl.SampledTrajectory(t, p, v, acc)
    assert len(sampled) == 4001 and sampled.end_time == 4.0
    r = quadctl.simulate(reference=sampled, duration=4.0)
    exact = quadctl.simulate(reference=quadctl.Lemniscate(), duration=4.0)
    np.testing.assert_allclose(r.position_ref, exact.position_ref, rtol=0, atol=SAMPLED_REF_TOL)
    np.testing.assert_allclose(r.velocity_ref, exact.velocity_ref, rtol=0, atol=SAMPLED_REF_TOL)
    np.testing.assert_allclose(r.position, exact.position, rtol=0, atol=1e-6)
    # Lists and integer arrays are array-likes too.
    assert quadctl.SampledTrajectory([0, 1], [[0, 0, 1], [1, 0, 1]]).end_time == 1.0


def test_missing_derivatives_are_numpy_gradients() -> None:
    t = np.arange(0, 2001) * 1e-3
    p, v, acc = lemniscate_samples(t)
    s = quadctl.SampledTrajectory(t, p)
    np.testing.assert_array_equal(s.velocity, np.gradient(p, t, axis=0))
    np.testing.assert_array_equal(s.acceleration, np.gradient(s.velocity, t, axis=0))
    np.testing.assert_allclose(s.velocity[1:-1], v[1:-1], rtol=0, atol=GRADIENT_TOL)
    np.testing.assert_array_equal(s.yaw, np.zeros(len(t)))
    one = quadctl.SampledTrajectory([0.0], [[1.0, 2.0, 3.0]])
    np.testing.assert_array_equal(one.velocity, np.zeros((1, 3)))


@pytest.mark.parametrize(
    ("make", "exc", "match"),
    [
        (lambda: quadctl.SampledTrajectory([0, 1, 1], np.zeros((3, 3))), quadctl.InvalidReferenceError,
         r"sampled.t at index 2 = 1: must be"),
        (lambda: quadctl.SampledTrajectory([0, 2, 1], np.zeros((3, 3))), quadctl.InvalidReferenceError,
         "sampled.t at index 2"),
        (lambda: quadctl.SampledTrajectory([0, np.nan], np.zeros((2, 3))), quadctl.InvalidReferenceError,
         "sampled.t at index 1 = NaN"),
        (lambda: quadctl.SampledTrajectory([0, 1], [[0, 0, 0], [0, np.nan, 0]]), quadctl.InvalidReferenceError,
         r"sampled.position \(y\) at index 1 = NaN"),
        (lambda: quadctl.SampledTrajectory([0, 1], np.zeros((2, 3)), yaw=[0, np.inf]), quadctl.InvalidReferenceError,
         "sampled.yaw at index 1 = inf"),
        (lambda: quadctl.SampledTrajectory([0, 1], np.zeros((2, 3)), velocity=np.zeros((3, 3))),
         quadctl.InvalidReferenceError, "sampled.velocity"),
        (lambda: quadctl.SampledTrajectory([], np.zeros((0, 3))), quadctl.InvalidReferenceError,
         "sampled.t has 0 entries: must have at least 1"),
        (lambda: quadctl.SampledTrajectory([0, 1], np.zeros((2, 2))), quadctl.InvalidArgumentError,
         r"sampled.position: expected shape \(N, 3\), got shape \[2, 2\]"),
        (lambda: quadctl.SampledTrajectory(np.zeros((2, 1)), np.zeros((2, 3))), quadctl.InvalidArgumentError,
         r"sampled.t: expected shape \(N,\)"),
        (lambda: quadctl.SampledTrajectory(["a", "b"], np.zeros((2, 3))), quadctl.InvalidArgumentTypeError,
         "sampled.t: expected a real"),
        (lambda: quadctl.Waypoints(np.zeros((0, 3)), []), quadctl.InvalidReferenceError,
         "waypoints has 0 entries: must have at least 1"),
        (lambda: quadctl.Waypoints(SQUARE, [0, 4, 4, 12, 16]), quadctl.InvalidReferenceError,
         "waypoints.time at index 2 = 4"),
        (lambda: quadctl.Waypoints(SQUARE, SQUARE_T, [0, 0, np.nan, 0, 0]), quadctl.InvalidReferenceError,
         "waypoints.yaw at index 2 = NaN"),
        (lambda: quadctl.Waypoints(SQUARE, SQUARE_T[:3]), quadctl.InvalidArgumentError,
         r"waypoints.time: expected 5 entries \(one per row of waypoints.position\), got 3"),
        (lambda: quadctl.Lemniscate(period=0), quadctl.InvalidReferenceError, r"lemniscate.period = 0"),
        (lambda: quadctl.Lemniscate(center=[0, 0]), quadctl.InvalidArgumentError,
         r"lemniscate.center: expected shape \(3,\)"),
        (lambda: quadctl.Hover(position=[0, np.nan, 1]), quadctl.InvalidArgumentError,
         r"hover.position: every entry must be finite"),
        (lambda: quadctl.Hover(yaw=np.inf), quadctl.InvalidReferenceError, "setpoint.yaw = inf"),
        (lambda: quadctl.simulate(reference=42), quadctl.InvalidArgumentTypeError,
         "reference: expected a scenario name, quadctl.Hover"),
        (lambda: quadctl.simulate(reference="loop"), quadctl.InvalidArgumentError, "unknown scenario \"loop\""),
        (lambda: quadctl.simulate(initial_state=quadctl.State(position=[0, np.nan, 0])), quadctl.InvalidConfigError,
         r"initial_state.position\[1\]"),
        (lambda: quadctl.simulate(initial_state="rest"), quadctl.InvalidArgumentTypeError, "initial_state"),
    ],
)
def test_bad_references_raise_typed_errors_naming_the_argument(make, exc, match) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(exc, match=match) as info:
        make()
    if exc is quadctl.InvalidReferenceError:
        # Bad arguments (ValueError) and bad configuration alike.
        assert isinstance(info.value, quadctl.InvalidArgumentError)
        assert isinstance(info.value, quadctl.InvalidConfigError)
        assert isinstance(info.value, ValueError)


def test_references_round_trip_through_config_pickle_and_replace() -> None:
    t = np.linspace(0, 2, 21)
    p, v, acc = lemniscate_samples(t)
    for ref in (quadctl.Waypoints(SQUARE, SQUARE_T), quadctl.SampledTrajectory(t, p, v, acc, yaw=t),
                quadctl.Hover(position=[0, 0, 2]), quadctl.Lemniscate(period=5.0)):
        c = quadctl.SimConfig(reference=ref, initial_state=quadctl.State(velocity=[0.1, 0, 0]))
        assert c.reference == ref
        assert pickle.loads(pickle.dumps(ref)) == ref
        assert pickle.loads(pickle.dumps(c)) == c
        assert quadctl.SimConfig(**c.to_dict()) == c
        back = c.replace(reference=None)
        assert back.reference is None and back.initial_state == c.initial_state
    c = quadctl.SimConfig(reference=quadctl.Waypoints(SQUARE, SQUARE_T))
    assert c.replace(reference="step").duration == 10.0
    w = quadctl.Waypoints(SQUARE, SQUARE_T, SQUARE_YAW)
    np.testing.assert_array_equal(w.position, SQUARE)
    np.testing.assert_array_equal(w.time, SQUARE_T)
    np.testing.assert_array_equal(w.yaw, SQUARE_YAW)
    assert len(w) == 5 and w.end_time == 16.0


PERTURBED = quadctl.State(
    position=[0.2, -0.1, 0.5], velocity=[0.3, -0.2, 0.1], attitude=[0.05, -0.04, 0.2], attitude_rate=[0.1, 0.0, -0.1]
)


def test_initial_state_is_the_first_row_and_in_the_mcap_file(tmp_path: Path) -> None:
    path = tmp_path / "perturbed.mcap"
    r = quadctl.simulate("step", model="rigid", duration=2.0, initial_state=PERTURBED, mcap=path)
    assert r.config.initial_state == PERTURBED
    for name in ("position", "velocity", "attitude"):
        np.testing.assert_array_equal(getattr(r, name)[0], getattr(PERTURBED, name), err_msg=name)
    np.testing.assert_allclose(r.attitude_rate[0], PERTURBED.attitude_rate, rtol=0, atol=1e-15)
    info = check_file(path)
    meta = json.loads(info["metadata"]["quadctl.run"]["initial_state"])
    assert [meta["position"][k] for k in "xyz"] == list(PERTURBED.position)
    assert [meta["velocity"][k] for k in "xyz"] == list(PERTURBED.velocity)
    assert [meta["attitude"][k] for k in ("roll", "pitch", "yaw")] == list(PERTURBED.attitude)
    first = telemetry(path)[0]["state"]
    assert [first["position"][k] for k in "xyz"] == list(PERTURBED.position)
    assert_bitwise_equal(r.arrays(), arrays_from_mcap(path))
    # A (12,) array is a State too.
    again = quadctl.simulate("step", model="rigid", duration=2.0, initial_state=PERTURBED.to_array())
    np.testing.assert_array_equal(again.position, r.position)


def test_initial_state_from_a_quaternion() -> None:
    half = 0.15  # a 0.3 rad yaw
    s = quadctl.State.from_quaternion([0, 0, 1], [0, 0, 0], [np.cos(half), 0, 0, np.sin(half)], [0, 0, 0.2])
    r = quadctl.simulate(reference=quadctl.Hover(position=[0, 0, 1]), duration=5.0, initial_state=s)
    assert r.attitude[0, 2] == pytest.approx(0.3, abs=1e-15)
    assert r.attitude_rate[0, 2] == pytest.approx(0.2, abs=1e-15)
    assert abs(r.attitude[-1, 2]) < 0.01  # turned back to the hover's yaw 0
