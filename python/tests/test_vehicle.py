"""`quadctl.Vehicle`: presets and their sources' numbers, the `plus` / `x` / custom layouts and
their allocation matrix, round trips (dict, replace, pickle), and errors that name the field.

The allocation oracle is written from the documented rows (crates/quadctl-core/src/airframe.rs):
`u1 = b sum W_i`, `u2 = b sum y_i W_i`, `u3 = -b sum x_i W_i`, `u4 = d sum s_i W_i`; for the
`plus` frame it is the paper's (52) with rotor 1 at +y, 2 at -x, 3 at -y, 4 at +x.
"""

from __future__ import annotations

import math
import pickle
from typing import Any

import numpy as np
import pytest

import quadctl

# (name, mass [kg], g, inertia [kg m^2], J, frame, arm [m], b [N s^2], d [N m s^2], Omega_max,
# full thrust 4 b Omega_max^2 [N]); sources in the core's Vehicle docs (the paper + Bouabdallah &
# Siegwart 2007; RotorPy's crazyflie and hummingbird parameters; PX4's Gazebo x500 model).
PRESETS = [
    ("paper", 1.0, 9.806, [2.3e-3, 2.3e-3, 5.09e-3], 6.5e-5, "plus", 0.23, 3.13e-5, 7.5e-7, 560.0, 39.26272),
    ("crazyflie", 0.03, 9.81, [1.43e-5, 1.43e-5, 2.89e-5], 0.0, "x", 0.043, 2.3e-8, 7.8e-10, 2500.0, 0.575),
    ("hummingbird", 0.5, 9.81, [3.65e-3, 3.68e-3, 7.03e-3], 0.0, "x", 0.17, 5.57e-6, 1.36e-7, 1500.0, 50.13),
    ("x500", 2.0, 9.81, [0.0216666666666666667, 0.0216666666666666667, 0.04], 0.0, "x", 0.174 * math.sqrt(2), 8.54858e-6, 0.016 * 8.54858e-6, 1000.0, 34.19432),
]
# An H-shaped custom layout: wider than long, spins alternating around the frame.
H_FRAME = np.array([[0.2, 0.15, 1.0], [-0.2, 0.15, -1.0], [-0.2, -0.15, 1.0], [0.2, -0.15, -1.0]])


def allocation(rotors: np.ndarray, b: float, d: float) -> np.ndarray:
    x, y, s = rotors.T
    return np.vstack([b * np.ones(4), b * y, -b * x, d * s])


@pytest.mark.parametrize("row", PRESETS, ids=[p[0] for p in PRESETS])
def test_presets_numbers(row: tuple[Any, ...]) -> None:
    name, m, g, inertia, J, frame, arm, b, d, w_max, full = row
    v = quadctl.Vehicle.preset(name)
    assert v == getattr(quadctl.Vehicle, name)()
    assert (v.mass, v.gravity, v.rotor_inertia) == (m, g, J)
    np.testing.assert_allclose(v.inertia, inertia, rtol=1e-15)
    assert (v.frame, v.thrust_factor, v.min_rotor_speed, v.max_rotor_speed) == (frame, b, 0.0, w_max)
    assert v.drag_factor == pytest.approx(d, rel=1e-15)
    assert v.arm_length == pytest.approx(arm, rel=1e-15)
    assert v.max_thrust() == pytest.approx(full, rel=1e-12)
    assert v.hover_thrust() == pytest.approx(m * g, rel=1e-15)
    # Layout: rotor axes at the arm length; the plus frame on the axes, the x frame on the
    # diagonals; numbered counter-clockwise from above, 1 and 3 clockwise.
    r = v.rotors
    assert r.shape == (4, 3)
    np.testing.assert_allclose(np.hypot(r[:, 0], r[:, 1]), arm, rtol=1e-15)
    np.testing.assert_array_equal(r[:, 2], [1.0, -1.0, 1.0, -1.0])
    a = arm if frame == "plus" else arm / math.sqrt(2)
    want = [[0, a], [-a, 0], [0, -a], [a, 0]] if frame == "plus" else [[a, a], [-a, a], [-a, -a], [a, -a]]
    np.testing.assert_allclose(r[:, :2], want, rtol=1e-15, atol=0)
    np.testing.assert_allclose(v.allocation, allocation(r, v.thrust_factor, v.drag_factor), rtol=1e-15, atol=0)


def test_paper_allocation_is_equation_52() -> None:
    v = quadctl.Vehicle.paper()
    b, d, l = 3.13e-5, 7.5e-7, 0.23
    eq52 = np.array([[b, b, b, b], [l * b, 0, -l * b, 0], [0, l * b, 0, -l * b], [d, -d, d, -d]])
    np.testing.assert_allclose(v.allocation, eq52, rtol=1e-15, atol=0)
    assert v == quadctl.Vehicle() == quadctl.Vehicle(frame="plus", arm_length=0.23)


def test_preset_names() -> None:
    assert quadctl.Vehicle.PRESETS == ("paper", "crazyflie", "hummingbird", "x500")
    with pytest.raises(quadctl.InvalidArgumentError) as info:
        quadctl.Vehicle.preset("f450")
    assert isinstance(info.value, ValueError)
    assert str(info.value) == 'name: unknown vehicle preset "f450"; valid: "paper", "crazyflie", "hummingbird", "x500"'
    with pytest.raises(quadctl.InvalidArgumentTypeError, match="name: expected a str"):
        quadctl.Vehicle.preset(3)  # type: ignore[arg-type]


def test_x_frame_from_arguments() -> None:
    v = quadctl.Vehicle(frame="x", arm_length=0.17, thrust_factor=5.57e-6, drag_factor=1.36e-7, max_rotor_speed=1500.0)
    assert v.frame == "x" and v.arm_length == 0.17
    hb = quadctl.Vehicle.hummingbird()
    paper = quadctl.Vehicle.paper()
    assert v == hb.replace(mass=paper.mass, gravity=paper.gravity, inertia=paper.inertia, rotor_inertia=paper.rotor_inertia)
    np.testing.assert_array_equal(v.rotors, hb.rotors)
    # Roll torque from the left rotors (+y), pitch torque from the rear ones (-x).
    w = np.array([1.0, 0.0, 0.0, 0.0]) * 1e5
    u = v.allocation @ w
    assert u[1] > 0 and u[2] < 0 and u[3] > 0


def test_custom_layout_round_trip() -> None:
    v = quadctl.Vehicle(mass=0.8, rotors=H_FRAME, thrust_factor=1e-5, drag_factor=2e-7, min_rotor_speed=50.0, max_rotor_speed=900.0)
    assert v.frame == "custom"
    np.testing.assert_array_equal(v.rotors, H_FRAME)
    assert v.arm_length == pytest.approx(0.25, rel=1e-15)  # the span: hypot(0.2, 0.15)
    np.testing.assert_allclose(v.allocation, allocation(H_FRAME, 1e-5, 2e-7), rtol=1e-15, atol=0)
    d = v.to_dict()
    assert list(d) == [
        "mass", "gravity", "inertia", "rotor_inertia", "frame", "arm_length", "thrust_factor",
        "drag_factor", "min_rotor_speed", "max_rotor_speed", "rotors",
    ]
    assert d["frame"] is None and d["arm_length"] is None
    np.testing.assert_array_equal(d["rotors"], H_FRAME)
    assert quadctl.Vehicle(**d) == v
    assert pickle.loads(pickle.dumps(v)) == v
    # replace keeps the custom layout unless the preset layout is asked for, and the other way.
    heavier = v.replace(mass=1.0)
    assert heavier.frame == "custom" and heavier.mass == 1.0
    np.testing.assert_array_equal(heavier.rotors, H_FRAME)
    x = v.replace(frame="x", arm_length=0.3)
    assert x.frame == "x" and x.arm_length == 0.3 and x.min_rotor_speed == 50.0
    back = x.replace(rotors=H_FRAME)
    assert back == v
    # A preset's to_dict gives the preset form; rotors given as the plus layout are the plus frame.
    p = quadctl.Vehicle.paper()
    assert (p.to_dict()["frame"], p.to_dict()["arm_length"], p.to_dict()["rotors"]) == ("plus", 0.23, None)
    assert quadctl.Vehicle(rotors=p.rotors) == p and quadctl.Vehicle(rotors=p.rotors).frame == "plus"
    # The custom vehicle designs and flies like any other.
    c = quadctl.Controller.for_vehicle(v)
    cmd = c.step(quadctl.State(), quadctl.Reference.setpoint([0.1, 0.0, 0.1]), 1e-3)
    assert np.isfinite(cmd.rotor_speed_sq).all() and (cmd.rotor_speed_sq >= 50.0**2).all()


@pytest.mark.parametrize(
    ("rotors", "name"),
    [
        (H_FRAME * [1, 1, 0] + [0, 0, 1], "airframe.rotors[i].spin"),  # all clockwise
        (H_FRAME + [[0, 0.1, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0]], "airframe.rotors[i].position (sum y_i)"),
        (H_FRAME + [[0.1, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0]], "airframe.rotors[i].position (sum x_i)"),
        # Spins balanced in count but not in place: the two left rotors clockwise.
        (H_FRAME * [1, 1, 0] + [[0, 0, 1], [0, 0, 1], [0, 0, -1], [0, 0, -1]], "airframe.rotors[i].position (sum s_i y_i)"),
        # All on the x axis: no roll torque.
        (np.array([[0.2, 0.0, 1], [0.1, 0.0, -1], [-0.2, 0.0, 1], [-0.1, 0.0, -1]]), "airframe.rotors[i].position"),
    ],
)
def test_bad_layouts_name_the_field(rotors: np.ndarray, name: str) -> None:
    with pytest.raises(quadctl.InvalidParameterError) as info:
        quadctl.Vehicle(rotors=rotors)
    assert info.value.name == name
    assert name in str(info.value)


@pytest.mark.parametrize(
    ("kwargs", "exc", "message"),
    [
        ({"rotors": H_FRAME[:, :2]}, quadctl.InvalidArgumentError, r"vehicle.rotors: expected shape \(4, 3\) \(one \[x, y, spin\] row per rotor\), got shape \(4, 2\)"),
        ({"rotors": H_FRAME[:3]}, quadctl.InvalidArgumentError, r"got shape \(3, 3\)"),
        ({"rotors": H_FRAME * [1, 1, 0.5]}, quadctl.InvalidArgumentError, r"vehicle.rotors\[0, 2\]: spin must be \+1 \(clockwise seen from above\) or -1"),
        ({"rotors": np.where(np.eye(4, 3, dtype=bool), np.nan, H_FRAME)}, quadctl.InvalidArgumentError, r"vehicle.rotors\[0\]: position \(x, y\) must be finite"),
        ({"rotors": [["a", "b", "c"]] * 4}, quadctl.InvalidArgumentTypeError, "vehicle.rotors: expected a real"),
        ({"rotors": H_FRAME, "frame": "x"}, quadctl.InvalidArgumentError, "give either rotors or frame/arm_length, not both"),
        ({"rotors": H_FRAME, "arm_length": 0.2}, quadctl.InvalidArgumentError, "give either rotors or frame/arm_length, not both"),
        ({"frame": "h"}, quadctl.InvalidArgumentError, 'frame: unknown frame "h"; valid: "plus", "x", or give rotors='),
        ({"frame": 4}, quadctl.InvalidArgumentTypeError, "vehicle.frame: expected a str"),
        ({"arm_length": -0.1}, quadctl.InvalidParameterError, r"vehicle.arm_length = -0.1: must be finite and > 0 \[m\]"),
        ({"arm_length": "0.2"}, quadctl.InvalidArgumentTypeError, "vehicle.arm_length: expected a real number, got str"),
        ({"drag_factor": float("nan")}, quadctl.InvalidParameterError, r"airframe.drag_factor = NaN: must be finite and > 0"),
        ({"max_rotor_speed": 0.0}, quadctl.InvalidParameterError, "airframe.max_rotor_speed = 0"),
        ({"min_rotor_speed": -1.0}, quadctl.InvalidParameterError, r"airframe.min_rotor_speed = -1: must be finite, in \[0, airframe.max_rotor_speed\)"),
        ({"rotor_inertia": -1e-5}, quadctl.InvalidParameterError, "vehicle.rotor_inertia"),
    ],
)
def test_bad_arguments(kwargs: dict[str, Any], exc: type[Exception], message: str) -> None:
    with pytest.raises(exc, match=message) as info:
        quadctl.Vehicle(**kwargs)
    assert isinstance(info.value, quadctl.QuadctlError)


def test_replace_errors() -> None:
    v = quadctl.Vehicle.paper()
    with pytest.raises(quadctl.InvalidArgumentError, match="Vehicle.replace: unknown field span; valid: mass, gravity"):
        v.replace(span=0.3)
    with pytest.raises(quadctl.InvalidArgumentError, match="not both"):
        v.replace(rotors=H_FRAME, arm_length=0.3)
    with pytest.raises(AttributeError):
        v.mass = 2.0  # type: ignore[misc]


@pytest.mark.parametrize("name", quadctl.Vehicle.PRESETS)
def test_presets_round_trip(name: str) -> None:
    v = quadctl.Vehicle.preset(name)
    assert quadctl.Vehicle(**v.to_dict()) == v
    assert pickle.loads(pickle.dumps(v)) == v
    assert v.replace() == v
    # The layout given as rotors is the same vehicle.
    assert v.replace(rotors=v.rotors) == v
    assert repr(v).startswith(f"Vehicle(mass={v.mass!r}")
