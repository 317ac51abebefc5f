"""The plant from Python (issue 11, item 3): `quadctl.Plant.step` fed a closed-loop run's
commands reproduces the run's states bit for bit, and `simulate(controller=obj)` with a Python
object in the loop (a wrapper of `quadctl.Controller`) reproduces the built-in run."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import quadctl

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tests" / "mcap"))
from check_mcap import check_file  # noqa: E402


def busy(model: str, integrator: str = "rk4", events: bool = True) -> quadctl.SimConfig:
    """Everything that makes the plant change over time (as tests/open_loop.rs): gusts, drag,
    noise, mismatch, events, substeps (dt = T_c / 4), the circle from a perturbed state."""
    return quadctl.SimConfig(
        scenario="circle",
        model=model,
        integrator=integrator,
        duration=1.5,
        dt=2.5e-4,
        control_period=1e-3,
        seed=11,
        initial_state=quadctl.State(
            position=[0.1, 0.9, 0.0], velocity=[0.3, -0.2, 0.1], attitude=[0.05, -0.04, 0.2],
            attitude_rate=[0.1, 0.0, -0.1],
        ),
        drag=[0.1, 0.1, 0.2],
        wind=quadctl.Wind(mean=[1.0, -0.5, 0.0], gust_std=0.8, gust_time_constant=0.5),
        noise=quadctl.SensorNoise(position_std=0.005, attitude_std=0.002),
        mismatch=quadctl.Mismatch(mass_scale=1.1),
        events=[
            quadctl.Event.mass_step(t=0.3, factor=1.2),
            quadctl.Event.thrust_factor_step(t=0.7, factor=0.9),
            quadctl.Event.external_force(t=1.0, force=[0.5, 0.0, -1.0]),
            quadctl.Event.wind_step(t=1.2, mean=[0.0, 2.0, 0.0]),
        ] if events else None,
    )


def bits(a: Any) -> np.ndarray:
    return np.asarray(a, dtype=np.float64).view(np.uint64)


def assert_states_bitwise(plant: quadctl.Plant, x: quadctl.PlantState, run: quadctl.SimResult, k: int) -> None:
    s = plant.observe(x)
    for name in ("position", "velocity", "attitude", "attitude_rate"):
        np.testing.assert_array_equal(bits(getattr(s, name)), bits(getattr(run, name)[k]), err_msg=f"{name} tick {k}")


@pytest.mark.parametrize("model", ["paper", "rigid"])
@pytest.mark.parametrize("integrator", ["rk4", "euler"])
@pytest.mark.parametrize("events", [False, True])
def test_plant_replays_a_closed_loop_run_bit_for_bit(model: str, integrator: str, events: bool) -> None:
    config = busy(model, integrator, events)
    run = quadctl.simulate(config)
    plant = quadctl.Plant(config)
    assert plant.model == model and plant.control_period == 1e-3 and plant.config == config
    x = plant.initial_state()
    assert x.model == model
    for k in range(len(run)):
        assert_states_bitwise(plant, x, run, k)
        if model == "rigid":
            np.testing.assert_array_equal(bits(x.rotor_speed), bits(run.rotor_speed[k]))
        if k + 1 < len(run):
            # The recorded wrench: the allocator gives the rotor speeds the run commanded.
            x = plant.step(x, quadctl.Wrench(thrust=run.thrust[k], torque=run.torque[k]), config.control_period)
    assert plant.time == run.t[-1]


def test_plant_fields_commands_and_errors() -> None:
    plant = quadctl.Plant(model="rigid", vehicle=quadctl.Vehicle.crazyflie(), rotor_time_constant=0.02, dt=5e-4)
    assert plant.config.design.vehicle == quadctl.Vehicle.crazyflie() and plant.config.dt == 5e-4
    x0 = plant.initial_state(quadctl.State(position=[0, 0, 1]))
    hover = quadctl.Vehicle.crazyflie().hover_thrust()
    w = plant.rotor_speed(x0, (hover, [0, 0, 0])) ** 2
    # The same command three ways: a Wrench, a (thrust, torque) pair, rotor speeds squared.
    a = plant.step(x0, quadctl.Wrench(thrust=hover, torque=[0, 0, 0]), 2e-3)
    b = quadctl.Plant(plant.config).step(x0, (hover, np.zeros(3)), 2e-3)
    c = quadctl.Plant(plant.config).step(x0, w, 2e-3)
    assert a == b
    np.testing.assert_allclose(c.position, a.position, rtol=0, atol=1e-12)
    assert abs(a.position[2] - 1.0) < 1e-9 and plant.time == 2e-3  # hovers
    paper = quadctl.Plant()
    p0 = paper.initial_state()
    assert p0.body_rate is None and p0.attitude_rate is not None and paper.model == "paper"
    with pytest.raises(quadctl.PlantArgumentError, match="dt") as e:
        paper.step(p0, (9.806, [0, 0, 0]), 1.5e-3)
    assert e.value.field == "dt"
    with pytest.raises(quadctl.PlantArgumentError, match=r"command.thrust = NaN"):
        paper.step(p0, (np.nan, [0, 0, 0]), 1e-3)
    with pytest.raises(quadctl.PlantArgumentError, match=r"command.rotor_speed_sq\[1\]"):
        paper.step(p0, [1.0, -1.0, 1.0, 1.0], 1e-3)
    with pytest.raises(quadctl.PlantArgumentError, match="rigid"):
        paper.step(x0, (9.806, [0, 0, 0]), 1e-3)
    with pytest.raises(quadctl.InvalidArgumentError, match=r"command \(rotor speeds squared\): expected shape \(4,\)"):
        paper.step(p0, [1.0, 2.0, 3.0], 1e-3)
    with pytest.raises(quadctl.InvalidArgumentTypeError, match="command: expected a quadctl.Wrench"):
        paper.step(p0, "up", 1e-3)
    with pytest.raises(quadctl.InvalidArgumentTypeError, match="state: expected a quadctl.PlantState"):
        paper.step(quadctl.State(), (9.806, [0, 0, 0]), 1e-3)
    with pytest.raises(quadctl.InvalidArgumentError, match="vehicle"):
        quadctl.Plant(quadctl.SimConfig(), vehicle=quadctl.Vehicle.x500())
    with pytest.raises(quadctl.InvalidArgumentError, match="Plant: unknown field"):
        quadctl.Plant(mass=2.0)
    assert paper.time == 0.0  # no failed call moved the clock
    s = quadctl.PlantState.rigid([0, 0, 1], [0, 0, 0], [0, 0, 0], [0, 0, 0], x0.rotor_speed)
    assert s == x0 and s.to_dict()["model"] == "rigid"


class Wrapped:
    """A Python controller that is quadctl's own: the built-in law, called from Python."""

    def __init__(self, config: quadctl.SimConfig) -> None:
        self.inner = quadctl.Controller(law=config.law, design=config.design, attitude_pid=config.attitude_pid)
        self.commands: list[np.ndarray] = []

    def step(self, state: quadctl.State, reference: quadctl.Reference, dt: float) -> quadctl.Command:
        c = self.inner.step(state, reference, dt)
        self.commands.append(c.rotor_speed_sq)
        return c


# What a Python controller's run reproduces: everything computed from the states and the
# commands. Its commands carry no diagnostics (the law's chi, Lyapunov values and flags stay in
# the Python object), so the trace's chi_z, chi_p, lyapunov_*, v1, u_p, gamma_* are zero, the
# flags hold only the allocator's rotor saturation, and the metrics made from them (cost_*,
# lyapunov_*, time_saturated) differ.
SAME_METRICS = ("rmse", "rmse_3d", "max_error", "final_error", "settling_time", "settling_time_axis", "overshoot",
                "max_tilt", "time_rotor_saturated", "thrust_effort", "torque_effort", "final_thrust")


@pytest.mark.parametrize("model", ["paper", "rigid"])
def test_a_python_controller_reproduces_the_builtin_run(model: str) -> None:
    config = busy(model)
    builtin = quadctl.simulate(config)
    ours = Wrapped(config)
    run = quadctl.simulate(config, controller=ours)
    assert len(ours.commands) == len(builtin) and run.law == "external"
    # Bit for bit: the object gets the very measured state and reference the built-in law gets
    # (f64 values, no conversion), runs the same Rust law on them, and its wrench goes through
    # the same allocator (the design vehicle's mixer), so every command and state is identical.
    for name in ("t", "position", "velocity", "attitude", "attitude_rate", "thrust", "torque", "rotor_speed",
                 "position_ref", "velocity_ref"):
        np.testing.assert_array_equal(bits(getattr(run, name)), bits(getattr(builtin, name)), err_msg=name)
    for name in SAME_METRICS:
        assert run.metrics[name] == builtin.metrics[name], name
    assert not np.any(run.chi_z) and not np.any(run.lyapunov_p) and run.metrics["cost_z"] == 0.0
    assert np.any(builtin.chi_z)
    # The recorded rotor speeds squared, replayed open loop, give the states again.
    plant = quadctl.Plant(config)
    x = plant.initial_state()
    for k in range(len(run)):
        assert_states_bitwise(plant, x, run, k)
        if k + 1 < len(run):
            u = ours.commands[k] if model == "rigid" else (run.thrust[k], run.torque[k])
            x = plant.step(x, u, 1e-3)


def test_python_controllers_return_any_command_kind_and_errors_propagate(tmp_path: Path) -> None:
    config = quadctl.SimConfig(duration=0.5)
    hover = [9.806 / 4 / quadctl.Vehicle.paper().thrust_factor] * 4

    class Const:
        def __init__(self, u: Any) -> None:
            self.u = u

        def step(self, state: quadctl.State, reference: quadctl.Reference, dt: float) -> Any:
            return self.u

    for u in ((9.806, [0, 0, 0]), quadctl.Wrench(thrust=9.806), np.array(hover)):
        r = quadctl.simulate(config, controller=Const(u))
        assert np.abs(r.position).max() < 1e-9, u  # hover thrust: stays at the origin

    class Fails:
        calls = 0

        def step(self, state: quadctl.State, reference: quadctl.Reference, dt: float) -> Any:
            self.calls += 1
            if self.calls > 100:
                raise ZeroDivisionError("my law divided by zero")
            return (9.806, [0.0, 0.0, 0.0])

    path = tmp_path / "fails.mcap"
    with pytest.raises(ZeroDivisionError, match="my law divided by zero") as e:
        quadctl.simulate(config, controller=Fails(), mcap=path)
    assert any("t = 0.1 s" in n for n in e.value.__notes__)
    assert check_file(path)["topics"]["/telemetry"] == 100  # the file is finished, 100 ticks in it
    with pytest.raises(quadctl.InvalidArgumentTypeError, match=r"controller.step\(\) return value"):
        quadctl.simulate(config, controller=Const("up"))
    with pytest.raises(quadctl.PlantArgumentError, match="command.thrust = NaN"):
        quadctl.simulate(config, controller=Const((np.nan, [0, 0, 0])))
    with pytest.raises(quadctl.InvalidConfigError, match="ideal_attitude"):
        quadctl.simulate(config.replace(ideal_attitude=True), controller=Const((9.806, [0, 0, 0])))
    r = quadctl.simulate(config, controller=Const((9.806, [0, 0, 0])))
    with pytest.raises(quadctl.InvalidArgumentError, match="to_mcap: a run with a Python controller"):
        r.to_mcap(tmp_path / "no.mcap")
    live = tmp_path / "live.mcap"
    quadctl.simulate(config, controller=Const((9.806, [0, 0, 0])), mcap=live)
    info = check_file(live)
    assert info["metadata"]["quadctl.run"]["controller"] == "external"
