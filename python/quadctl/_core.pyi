"""Type stubs of the extension module quadctl._core (checked by `python -m mypy.stubtest quadctl._core`).

SI units and radians. "None" for an optional field means the Rust default (the paper's value).
"""

from collections.abc import Iterable, Sequence
from os import PathLike
from typing import (
    Any,
    ClassVar,
    Final,
    Generic,
    Literal,
    Protocol,
    Self,
    SupportsIndex,
    TypeAlias,
    TypedDict,
    TypeVar,
    Unpack,
    final,
)

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "__version__",
    "MAX_STATES",
    "MAX_INPUTS",
    "QuadctlError",
    "InvalidArgumentError",
    "InvalidArgumentTypeError",
    "RiccatiError",
    "NonFiniteError",
    "QNotSymmetricError",
    "QNotPositiveSemidefiniteError",
    "RNotPositiveDefiniteError",
    "UnstabilizableError",
    "UndetectableError",
    "NoConvergenceError",
    "NotStabilizingError",
    "DesignError",
    "InvalidParameterError",
    "InvalidWeightError",
    "InfeasibleError",
    "DesignRiccatiError",
    "SimError",
    "InvalidConfigError",
    "SimDesignError",
    "DivergedError",
    "LogError",
    "LogIoError",
    "McapError",
    "LogSerializationError",
    "LogStateError",
    "LogTimeError",
    "FLAGS",
    "solve_care",
    "lqr",
    "flag_names",
    "Vehicle",
    "Limits",
    "IntegralAction",
    "Design",
    "Gains",
    "PidGains",
    "AttitudeSpec",
    "AttitudePidConfig",
    "PdGains",
    "State",
    "Reference",
    "Command",
    "Controller",
    "Wind",
    "SensorNoise",
    "Mismatch",
    "Event",
    # issue 11, references and the open-loop plant (py11a)
    "InvalidReferenceError",
    "PlantArgumentError",
    "Hover",
    "Lemniscate",
    "Waypoints",
    "SampledTrajectory",
    "Wrench",
    "PlantState",
    "Plant",
    # end py11a
    "SimConfig",
    "SimResult",
    # Monte Carlo (monte_carlo.rs)
    "Fixed",
    "Uniform",
    "Normal",
    "Dispersion",
    "MonteCarloConfig",
    "MonteCarloResult",
    "monte_carlo",
    "OUTCOME_NAMES",
    # end Monte Carlo
    "simulate",
    "compare",
    "_sim_result",
    "reproduce_runs",
    "reproduce",
    "metrics_table",
    "MAX_DURATION",
    "MIN_DT",
    "MAX_DT",
    "MAX_CONTROL_PERIOD",
]

__version__: Final[str]
MAX_STATES: Final[int]
MAX_INPUTS: Final[int]
MAX_DURATION: Final[float]
MIN_DT: Final[float]
MAX_DT: Final[float]
MAX_CONTROL_PERIOD: Final[float]
FLAGS: Final[dict[str, int]]

_FloatArray: TypeAlias = NDArray[np.float64]
_Real: TypeAlias = float | int | np.floating[Any] | np.integer[Any]
_LawName: TypeAlias = Literal["ioc", "lqr", "pd", "lqr_tilt"]
_FrameName: TypeAlias = Literal["plus", "x"]
_DerivativePolicy: TypeAlias = Literal["on_error", "on_measurement"]
_ScenarioName: TypeAlias = Literal["step", "circle", "figure8", "mission"]
_ModelName: TypeAlias = Literal["paper", "rigid"]
_IntegratorName: TypeAlias = Literal["rk4", "euler"]
_EventKind: TypeAlias = Literal["mass_step", "thrust_factor_step", "external_force", "wind_step"]

class _Picklable:
    """What every picklable, comparable value class has (`__reduce__` gives its constructor's
    arguments)."""

    def __reduce__(self) -> tuple[Any, ...]: ...
    def __eq__(self, value: object, /) -> bool: ...

class _Frozen(_Picklable):
    """What every frozen configuration class has (made in Rust from one field list)."""

    def to_dict(self) -> dict[str, Any]: ...
    def replace(self, **changes: Any) -> Self: ...

class _Samples(_Picklable):
    """What every reference made of samples has (made in Rust by one macro, `samples_class!`)."""

    @property
    def end_time(self) -> float: ...
    def __len__(self) -> int: ...

_S = TypeVar("_S")
_B = TypeVar("_B")

class _Motion:
    """Position `(X, Y, Z)` [m] and velocity [m/s], earth frame: what states, references and
    runs have (a run's are `(N, 3)` arrays)."""

    @property
    def position(self) -> _FloatArray: ...
    @property
    def velocity(self) -> _FloatArray: ...

class _Pose(_Motion):
    """... and the Euler angles `(phi, theta, psi)` [rad]: states and runs."""

    @property
    def attitude(self) -> _FloatArray: ...

class _Thrust(Generic[_S]):
    """A wrench: thrust `u1` [N] (`_S`: a float for one tick, an `(N,)` array for a run) and
    torques `(u2, u3, u4)` [N m]."""

    @property
    def thrust(self) -> _S: ...
    @property
    def torque(self) -> _FloatArray: ...

class _Diagnostics(_Thrust[_S], Generic[_S, _B]):
    """The law's signals, for one tick (`Command`: `_S` float, `_B` int) or per tick of a run
    (`SimResult`: `(N,)` arrays and a uint32 array of flag bits), with the same names."""

    @property
    def chi_z(self) -> _FloatArray: ...
    @property
    def chi_p(self) -> _FloatArray: ...
    @property
    def integral(self) -> _FloatArray: ...
    @property
    def lyapunov_z(self) -> _S: ...
    @property
    def lyapunov_p(self) -> _S: ...
    @property
    def v1(self) -> _S: ...
    @property
    def gamma_alt(self) -> _S: ...
    @property
    def u_p(self) -> _FloatArray: ...
    @property
    def gamma_pos(self) -> _S: ...
    @property
    def attitude_ref(self) -> _FloatArray: ...
    @property
    def flags(self) -> _B: ...

class _LawParts:
    """The controller a `Controller` runs and a `SimConfig` configures: the position law's name,
    the design and the attitude PID."""

    @property
    def law(self) -> str: ...
    @property
    def design(self) -> Design: ...
    @property
    def attitude_pid(self) -> AttitudePidConfig: ...
    @property
    def attitude(self) -> AttitudePidConfig: ...  # deprecated name of attitude_pid

# ----------------------------------------------------------------------------------- exceptions

class QuadctlError(Exception): ...
class InvalidArgumentError(QuadctlError, ValueError): ...
class InvalidArgumentTypeError(QuadctlError, TypeError): ...
class RiccatiError(QuadctlError): ...
class NonFiniteError(RiccatiError, ValueError): ...
class QNotSymmetricError(RiccatiError, ValueError): ...
class QNotPositiveSemidefiniteError(RiccatiError, ValueError): ...
class RNotPositiveDefiniteError(RiccatiError, ValueError): ...
class UnstabilizableError(RiccatiError): ...
class UndetectableError(RiccatiError): ...
class NoConvergenceError(RiccatiError): ...
class NotStabilizingError(RiccatiError): ...

class DesignError(QuadctlError, ValueError): ...

class InvalidParameterError(DesignError):
    name: str
    value: float
    valid: str

class InvalidWeightError(DesignError):
    name: str
    valid: str

class InfeasibleError(DesignError):
    quantity: str
    value: float
    bound: float
    relation: str

class DesignRiccatiError(DesignError):
    equation: str

class SimError(QuadctlError): ...

class InvalidConfigError(SimError, ValueError):
    field: str
    value: float
    valid: str

class SimDesignError(SimError, ValueError): ...

# issue 11 (py11a): a bad reference, a bad Plant argument or Python controller command.
class InvalidReferenceError(InvalidArgumentError, InvalidConfigError): ...
class PlantArgumentError(InvalidArgumentError, InvalidConfigError): ...

class DivergedError(SimError):
    t: float
    quantity: str

class LogError(QuadctlError): ...
class LogIoError(LogError, OSError): ...
class McapError(LogError): ...
class LogSerializationError(LogError): ...
class LogStateError(LogError): ...
class LogTimeError(LogError): ...

# ------------------------------------------------------------------------------------- Riccati

def solve_care(A: ArrayLike, B: ArrayLike, Q: ArrayLike, R: ArrayLike) -> _FloatArray: ...
def lqr(
    A: ArrayLike, B: ArrayLike, Q: ArrayLike, R: ArrayLike
) -> tuple[_FloatArray, _FloatArray, NDArray[np.complex128]]: ...
def flag_names(flags: int) -> list[str]: ...

# -------------------------------------------------------------------------------------- design

@final
class Vehicle(_Frozen):
    PRESETS: ClassVar[tuple[str, ...]]
    def __new__(
        cls,
        mass: _Real | None = None,
        gravity: _Real | None = None,
        inertia: ArrayLike | None = None,
        rotor_inertia: _Real | None = None,
        frame: _FrameName | None = None,
        arm_length: _Real | None = None,
        thrust_factor: _Real | None = None,
        drag_factor: _Real | None = None,
        min_rotor_speed: _Real | None = None,
        max_rotor_speed: _Real | None = None,
        rotors: ArrayLike | None = None,
    ) -> Self: ...
    @staticmethod
    def paper() -> Vehicle: ...
    @staticmethod
    def crazyflie() -> Vehicle: ...
    @staticmethod
    def hummingbird() -> Vehicle: ...
    @staticmethod
    def x500() -> Vehicle: ...
    @staticmethod
    def preset(name: str) -> Vehicle: ...
    @property
    def mass(self) -> float: ...
    @property
    def gravity(self) -> float: ...
    @property
    def inertia(self) -> _FloatArray: ...
    @property
    def rotor_inertia(self) -> float: ...
    @property
    def frame(self) -> Literal["plus", "x", "custom"]: ...
    @property
    def arm_length(self) -> float: ...
    @property
    def thrust_factor(self) -> float: ...
    @property
    def drag_factor(self) -> float: ...
    @property
    def min_rotor_speed(self) -> float: ...
    @property
    def max_rotor_speed(self) -> float: ...
    @property
    def rotors(self) -> _FloatArray: ...
    @property
    def allocation(self) -> _FloatArray: ...
    def hover_thrust(self) -> float: ...
    def max_thrust(self) -> float: ...

@final
class Limits(_Frozen):
    def __new__(
        cls,
        max_tilt: _Real | None = None,
        min_tilt_cosine: _Real | None = None,
        min_thrust: _Real | None = None,
        max_thrust: _Real | None = None,
        min_vertical_accel: _Real | None = None,
        max_dt: _Real | None = None,
        max_position: _Real | None = None,
        max_velocity: _Real | None = None,
        max_angle: _Real | None = None,
        max_rate: _Real | None = None,
        max_acceleration: _Real | None = None,
    ) -> Self: ...
    @staticmethod
    def paper() -> Limits: ...
    @staticmethod
    def for_vehicle(vehicle: Vehicle) -> Limits: ...
    @property
    def max_tilt(self) -> float: ...
    @property
    def min_tilt_cosine(self) -> float: ...
    @property
    def min_thrust(self) -> float: ...
    @property
    def max_thrust(self) -> float: ...
    @property
    def min_vertical_accel(self) -> float: ...
    @property
    def max_dt(self) -> float: ...
    @property
    def max_position(self) -> float: ...
    @property
    def max_velocity(self) -> float: ...
    @property
    def max_angle(self) -> float: ...
    @property
    def max_rate(self) -> float: ...
    @property
    def max_acceleration(self) -> float: ...

@final
class IntegralAction(_Frozen):
    def __new__(
        cls,
        enabled: bool | None = None,
        q_z: _Real | None = None,
        q_p: _Real | None = None,
        max_accel_z: _Real | None = None,
        max_accel_p: _Real | None = None,
    ) -> Self: ...
    @staticmethod
    def off() -> IntegralAction: ...
    @staticmethod
    def on(gravity: _Real) -> IntegralAction: ...
    @property
    def enabled(self) -> bool: ...
    @property
    def q_z(self) -> float: ...
    @property
    def q_p(self) -> float: ...
    @property
    def max_accel_z(self) -> float: ...
    @property
    def max_accel_p(self) -> float: ...

@final
class Design(_Frozen):
    def __new__(
        cls,
        vehicle: Vehicle | None = None,
        q_z: ArrayLike | None = None,
        gamma_z: _Real | None = None,
        q_p: ArrayLike | None = None,
        gamma_p: _Real | None = None,
        limits: Limits | None = None,
        acceleration_feedforward: bool | None = None,
        integral: IntegralAction | None = None,
    ) -> Self: ...
    @staticmethod
    def paper() -> Design: ...
    @staticmethod
    def for_vehicle(vehicle: Vehicle) -> Design: ...
    @property
    def vehicle(self) -> Vehicle: ...
    @property
    def q_z(self) -> _FloatArray: ...
    @property
    def gamma_z(self) -> float: ...
    @property
    def q_p(self) -> _FloatArray: ...
    @property
    def gamma_p(self) -> float: ...
    @property
    def limits(self) -> Limits: ...
    @property
    def acceleration_feedforward(self) -> bool: ...
    @property
    def integral(self) -> IntegralAction: ...
    def build(self) -> Gains: ...

@final
class Gains:
    @property
    def p_z(self) -> _FloatArray: ...
    @property
    def p_p(self) -> _FloatArray: ...
    @property
    def q_z(self) -> _FloatArray: ...
    @property
    def q_p(self) -> _FloatArray: ...
    @property
    def k_z(self) -> _FloatArray: ...
    @property
    def k_p(self) -> _FloatArray: ...
    @property
    def integral(self) -> bool: ...
    @property
    def integral_limit(self) -> _FloatArray: ...
    @property
    def alpha_z(self) -> float: ...
    @property
    def alpha_p(self) -> float: ...
    def to_dict(self) -> dict[str, Any]: ...

@final
class PidGains(_Frozen):
    def __new__(
        cls, kp: ArrayLike | None = None, ki: ArrayLike | None = None, kd: ArrayLike | None = None) -> Self: ...
    @staticmethod
    def paper() -> PidGains: ...
    @property
    def kp(self) -> _FloatArray: ...
    @property
    def ki(self) -> _FloatArray: ...
    @property
    def kd(self) -> _FloatArray: ...

@final
class AttitudeSpec(_Frozen):
    def __new__(
        cls,
        bandwidth: ArrayLike | None = None,
        damping: ArrayLike | None = None,
        integral_rate: _Real | None = None,
    ) -> Self: ...
    @property
    def bandwidth(self) -> _FloatArray: ...
    @property
    def damping(self) -> _FloatArray: ...
    @property
    def integral_rate(self) -> float: ...

@final
class AttitudePidConfig(_Frozen):
    def __new__(
        cls,
        gains: PidGains | None = None,
        integral_limit: ArrayLike | None = None,
        derivative: _DerivativePolicy | None = None,
    ) -> Self: ...
    @staticmethod
    def paper() -> AttitudePidConfig: ...
    @staticmethod
    def for_vehicle(
        vehicle: Vehicle, max_thrust: _Real | None = None, spec: AttitudeSpec | None = None
    ) -> AttitudePidConfig: ...
    @property
    def gains(self) -> PidGains: ...
    @property
    def integral_limit(self) -> _FloatArray: ...
    @property
    def derivative(self) -> _DerivativePolicy: ...

@final
class PdGains(_Frozen):
    def __new__(
        cls,
        kp_xy: _Real | None = None,
        kd_xy: _Real | None = None,
        kp_z: _Real | None = None,
        kd_z: _Real | None = None,
    ) -> Self: ...
    @staticmethod
    def paper() -> PdGains: ...
    @property
    def kp_xy(self) -> float: ...
    @property
    def kd_xy(self) -> float: ...
    @property
    def kp_z(self) -> float: ...
    @property
    def kd_z(self) -> float: ...

# ---------------------------------------------------------------------------------- controller

@final
class State(_Frozen, _Pose):
    def __new__(
        cls,
        position: ArrayLike | None = None,
        velocity: ArrayLike | None = None,
        attitude: ArrayLike | None = None,
        attitude_rate: ArrayLike | None = None,
    ) -> Self: ...
    @staticmethod
    def from_array(a: ArrayLike) -> State: ...
    @staticmethod
    def from_quaternion(
        position: ArrayLike,
        velocity: ArrayLike,
        q: ArrayLike,
        body_rate: ArrayLike,
        order: Literal["wxyz", "xyzw"] = "wxyz",
    ) -> State: ...
    @staticmethod
    def from_rotation(position: ArrayLike, velocity: ArrayLike, rotation: ArrayLike, body_rate: ArrayLike) -> State: ...
    @property
    def attitude_rate(self) -> _FloatArray: ...
    def to_array(self) -> _FloatArray: ...

@final
class Reference(_Frozen, _Motion):
    def __new__(
        cls,
        position: ArrayLike | None = None,
        velocity: ArrayLike | None = None,
        acceleration: ArrayLike | None = None,
        yaw: _Real | None = None,
    ) -> Self: ...
    @staticmethod
    def setpoint(position: ArrayLike) -> Reference: ...
    @staticmethod
    def from_array(a: ArrayLike) -> Reference: ...
    @property
    def acceleration(self) -> _FloatArray: ...
    @property
    def yaw(self) -> float: ...
    def to_array(self) -> _FloatArray: ...

@final
class Command(_Diagnostics[float, int]):
    @property
    def u1(self) -> float: ...
    @property
    def u2(self) -> float: ...
    @property
    def u3(self) -> float: ...
    @property
    def u4(self) -> float: ...
    @property
    def rotor_speed_sq(self) -> _FloatArray: ...
    @property
    def attitude_error(self) -> _FloatArray: ...
    @property
    def achieved_thrust(self) -> float: ...
    @property
    def achieved_torque(self) -> _FloatArray: ...
    @property
    def flag_names(self) -> list[str]: ...
    def to_dict(self) -> dict[str, Any]: ...

@final
class Controller(_LawParts):
    def __new__(
        cls,
        law: _LawName | None = None,
        design: Design | None = None,
        attitude_pid: AttitudePidConfig | None = None,
        pd: PdGains | None = None,
        attitude: AttitudePidConfig | None = None,  # deprecated name of attitude_pid
    ) -> Self: ...
    @staticmethod
    def paper() -> Controller: ...
    @staticmethod
    def for_vehicle(vehicle: Vehicle) -> Controller: ...
    @property
    def pd(self) -> PdGains | None: ...
    @property
    def position_integral(self) -> _FloatArray: ...
    def reset(self) -> None: ...
    def step(self, state: State | ArrayLike, reference: Reference | ArrayLike, dt: _Real) -> Command: ...
    def step_batch(
        self, states: ArrayLike, references: Reference | ArrayLike, dt: _Real
    ) -> dict[str, NDArray[Any]]: ...

# ------------------------------------------------------------------------------------ simulator

@final
class Wind(_Frozen):
    def __new__(
        cls,
        mean: ArrayLike | None = None,
        gust_std: _Real | None = None,
        gust_time_constant: _Real | None = None,
    ) -> Self: ...
    @property
    def mean(self) -> _FloatArray: ...
    @property
    def gust_std(self) -> float: ...
    @property
    def gust_time_constant(self) -> float: ...

@final
class SensorNoise(_Frozen):
    def __new__(
        cls,
        position_std: _Real | None = None,
        velocity_std: _Real | None = None,
        attitude_std: _Real | None = None,
        rate_std: _Real | None = None,
    ) -> Self: ...
    @property
    def position_std(self) -> float: ...
    @property
    def velocity_std(self) -> float: ...
    @property
    def attitude_std(self) -> float: ...
    @property
    def rate_std(self) -> float: ...

@final
class Mismatch(_Frozen):
    def __new__(
        cls,
        mass_scale: _Real | None = None,
        inertia_scale: ArrayLike | None = None,
        thrust_factor_scale: _Real | None = None,
    ) -> Self: ...
    @property
    def mass_scale(self) -> float: ...
    @property
    def inertia_scale(self) -> _FloatArray: ...
    @property
    def thrust_factor_scale(self) -> float: ...

@final
class Event(_Picklable):
    """A timed plant change; make one with a static constructor, e.g.
    ``Event.mass_step(t=5.0, factor=1.2)``. Acts at the first control tick at or after ``t``."""

    def __new__(
        cls,
        kind: _EventKind,
        t: _Real,
        factor: _Real | None = None,
        force: ArrayLike | None = None,
        mean: ArrayLike | None = None,
        scale_inertia: bool | None = None,
    ) -> Self: ...
    @staticmethod
    def mass_step(t: _Real, factor: _Real, scale_inertia: bool = False) -> Event: ...
    @staticmethod
    def thrust_factor_step(t: _Real, factor: _Real) -> Event: ...
    @staticmethod
    def external_force(force: ArrayLike, t: _Real = 0.0) -> Event: ...
    @staticmethod
    def wind_step(t: _Real, mean: ArrayLike) -> Event: ...
    @property
    def kind(self) -> _EventKind: ...
    @property
    def t(self) -> float: ...
    @property
    def factor(self) -> float | None: ...
    @property
    def force(self) -> _FloatArray | None: ...
    @property
    def mean(self) -> _FloatArray | None: ...
    @property
    def scale_inertia(self) -> bool: ...
    def to_dict(self) -> dict[str, Any]: ...

# ------------------------------------------------ issue 11 (py11a): references, the plant

@final
class Hover(_Frozen):
    def __new__(cls, position: ArrayLike | None = None, yaw: _Real | None = None) -> Self: ...
    @property
    def position(self) -> _FloatArray: ...
    @property
    def yaw(self) -> float: ...

@final
class Lemniscate(_Frozen):
    def __new__(
        cls,
        center: ArrayLike | None = None,
        half_length: _Real | None = None,
        half_width: _Real | None = None,
        period: _Real | None = None,
        yaw: _Real | None = None,
    ) -> Self: ...
    @property
    def center(self) -> _FloatArray: ...
    @property
    def half_length(self) -> float: ...
    @property
    def half_width(self) -> float: ...
    @property
    def period(self) -> float: ...
    @property
    def yaw(self) -> float: ...

@final
class Waypoints(_Samples):
    def __new__(cls, position: ArrayLike, time: ArrayLike, yaw: ArrayLike | None = None) -> Self: ...
    @property
    def position(self) -> _FloatArray: ...
    @property
    def time(self) -> _FloatArray: ...
    @property
    def yaw(self) -> _FloatArray: ...

@final
class SampledTrajectory(_Samples):
    def __new__(
        cls,
        t: ArrayLike,
        position: ArrayLike,
        velocity: ArrayLike | None = None,
        acceleration: ArrayLike | None = None,
        yaw: ArrayLike | None = None,
    ) -> Self: ...
    @property
    def t(self) -> _FloatArray: ...
    @property
    def position(self) -> _FloatArray: ...
    @property
    def velocity(self) -> _FloatArray: ...
    @property
    def acceleration(self) -> _FloatArray: ...
    @property
    def yaw(self) -> _FloatArray: ...

_ReferenceLike: TypeAlias = _ScenarioName | Hover | Lemniscate | Waypoints | SampledTrajectory

@final
class Wrench(_Frozen, _Thrust[float]):
    def __new__(cls, thrust: _Real | None = None, torque: ArrayLike | None = None) -> Self: ...

_CommandLike: TypeAlias = Wrench | Command | tuple[_Real, ArrayLike] | ArrayLike

@final
class PlantState(_Pose):
    @staticmethod
    def paper(position: ArrayLike, velocity: ArrayLike, attitude: ArrayLike, attitude_rate: ArrayLike) -> PlantState: ...
    @staticmethod
    def rigid(
        position: ArrayLike, velocity: ArrayLike, attitude: ArrayLike, body_rate: ArrayLike, rotor_speed: ArrayLike
    ) -> PlantState: ...
    @property
    def model(self) -> _ModelName: ...
    @property
    def attitude_rate(self) -> _FloatArray | None: ...
    @property
    def body_rate(self) -> _FloatArray | None: ...
    @property
    def rotor_speed(self) -> _FloatArray | None: ...
    def to_dict(self) -> dict[str, Any]: ...
    def __eq__(self, value: object, /) -> bool: ...

class _ControllerLike(Protocol):
    """What `simulate(controller=...)` runs in the loop besides a `Controller`."""

    def step(self, state: State, reference: Reference, dt: float, /) -> _CommandLike: ...

@final
class Plant:
    def __new__(
        cls, config: SimConfig | None = None, vehicle: Vehicle | None = None, **fields: Unpack[_SimFields]
    ) -> Self: ...
    @property
    def config(self) -> SimConfig: ...
    @property
    def model(self) -> _ModelName: ...
    @property
    def control_period(self) -> float: ...
    @property
    def time(self) -> float: ...
    def initial_state(self, state: State | None = None) -> PlantState: ...
    def step(self, state: PlantState, command: _CommandLike, dt: _Real) -> PlantState: ...
    def observe(self, state: PlantState) -> State: ...
    def measure(self, state: PlantState) -> State: ...
    def rotor_speed(self, state: PlantState, command: _CommandLike) -> _FloatArray: ...

# ------------------------------------------------------------------------------ end py11a

_WindLike: TypeAlias = Wind | dict[str, Any]
_NoiseLike: TypeAlias = SensorNoise | dict[str, Any]
_MismatchLike: TypeAlias = Mismatch | dict[str, Any]

@final
class SimConfig(_Frozen, _LawParts):
    def __new__(
        cls,
        scenario: _ScenarioName | None = None,
        law: _LawName | None = None,
        model: _ModelName | None = None,
        integrator: _IntegratorName | None = None,
        duration: _Real | None = None,
        dt: _Real | None = None,
        control_period: _Real | None = None,
        ideal_attitude: bool | None = None,
        rotor_time_constant: _Real | None = None,
        gravity_scale: _Real | None = None,
        drag: ArrayLike | None = None,
        wind: _WindLike | None = None,
        noise: _NoiseLike | None = None,
        mismatch: _MismatchLike | None = None,
        design: Design | dict[str, Any] | None = None,
        attitude_pid: AttitudePidConfig | dict[str, Any] | None = None,
        seed: SupportsIndex | None = None,
        events: Sequence[Event] | None = None,
        pd: PdGains | dict[str, Any] | None = None,
        reference: _ReferenceLike | None = None,
        initial_state: State | ArrayLike | None = None,
        attitude: AttitudePidConfig | dict[str, Any] | None = None,  # deprecated name of attitude_pid
    ) -> Self: ...
    @property
    def scenario(self) -> str: ...
    @property
    def model(self) -> str: ...
    @property
    def integrator(self) -> str: ...
    @property
    def duration(self) -> float: ...
    @property
    def dt(self) -> float: ...
    @property
    def control_period(self) -> float: ...
    @property
    def ideal_attitude(self) -> bool: ...
    @property
    def rotor_time_constant(self) -> float: ...
    @property
    def gravity_scale(self) -> float: ...
    @property
    def drag(self) -> _FloatArray: ...
    @property
    def wind(self) -> Wind: ...
    @property
    def noise(self) -> SensorNoise: ...
    @property
    def mismatch(self) -> Mismatch: ...
    @property
    def seed(self) -> int: ...
    @property
    def ticks(self) -> int: ...
    @property
    def events(self) -> list[Event]: ...
    @property
    def pd(self) -> PdGains: ...
    @property
    def reference(self) -> Hover | Lemniscate | Waypoints | SampledTrajectory | None: ...
    @property
    def initial_state(self) -> State | None: ...

@final
class SimResult(_Pose, _Diagnostics[_FloatArray, NDArray[np.uint32]]):
    @property
    def t(self) -> _FloatArray: ...
    @property
    def attitude_rate(self) -> _FloatArray: ...
    @property
    def tilt(self) -> _FloatArray: ...
    @property
    def position_ref(self) -> _FloatArray: ...
    @property
    def velocity_ref(self) -> _FloatArray: ...
    @property
    def rotor_speed(self) -> _FloatArray: ...
    @property
    def config(self) -> SimConfig: ...
    @property
    def scenario(self) -> str: ...
    @property
    def law(self) -> str: ...
    @property
    def metrics(self) -> dict[str, Any]: ...
    @property
    def events(self) -> list[dict[str, Any]]: ...
    @property
    def error(self) -> _FloatArray: ...
    def arrays(self) -> dict[str, NDArray[Any]]: ...
    def to_mcap(self, path: str | PathLike[str]) -> None: ...
    def __len__(self) -> int: ...
    def __reduce__(self) -> tuple[Any, ...]: ...

class _SimFields(TypedDict, total=False):
    """The `SimConfig` fields, as keywords of `simulate` and `compare`."""

    law: _LawName
    model: _ModelName
    integrator: _IntegratorName
    duration: _Real
    dt: _Real
    control_period: _Real
    ideal_attitude: bool
    rotor_time_constant: _Real
    gravity_scale: _Real
    drag: ArrayLike
    wind: _WindLike
    noise: _NoiseLike
    mismatch: _MismatchLike
    design: Design | dict[str, Any]
    attitude_pid: AttitudePidConfig | dict[str, Any]
    seed: SupportsIndex
    events: Sequence[Event]
    pd: PdGains | dict[str, Any]
    reference: _ReferenceLike
    initial_state: State | ArrayLike
    attitude: AttitudePidConfig  # deprecated name of attitude_pid

def simulate(
    scenario: _ScenarioName | SimConfig | None = None,
    controller: Controller | _ControllerLike | _LawName | None = None,
    mcap: str | PathLike[str] | None = None,
    **fields: Unpack[_SimFields],
) -> SimResult: ...
def compare(scenario: _ScenarioName | SimConfig | None = None, **fields: Unpack[_SimFields]) -> list[SimResult]: ...
def _sim_result(config: SimConfig, arrays: dict[str, NDArray[Any]], pd: PdGains | None = None) -> SimResult: ...
def reproduce_runs() -> list[tuple[str, SimConfig]]: ...
def reproduce(out: str | PathLike[str]) -> list[tuple[str, SimResult]]: ...
def metrics_table(runs: Sequence[tuple[str, SimResult]]) -> str: ...

# ---------------------------------------------------------------------------------- Monte Carlo

OUTCOME_NAMES: Final[tuple[str, str, str]]

@final
class Fixed(_Picklable):
    def __new__(cls) -> Self: ...

@final
class Uniform(_Frozen):
    def __new__(cls, low: _Real | None = None, high: _Real | None = None) -> Self: ...
    @property
    def low(self) -> float: ...
    @property
    def high(self) -> float: ...

@final
class Normal(_Frozen):
    def __new__(
        cls,
        mean: _Real | None = None,
        std: _Real | None = None,
        low: _Real | None = None,
        high: _Real | None = None,
    ) -> Self: ...
    @property
    def mean(self) -> float: ...
    @property
    def std(self) -> float: ...
    @property
    def low(self) -> float: ...
    @property
    def high(self) -> float: ...

_Distribution: TypeAlias = Fixed | Uniform | Normal

@final
class Dispersion(_Frozen):
    def __new__(
        cls,
        mass_scale: _Distribution | None = None,
        inertia_scale: _Distribution | None = None,
        thrust_factor_scale: _Distribution | None = None,
        rotor_time_constant: _Distribution | None = None,
        gust_std: _Distribution | None = None,
        noise_scale: _Distribution | None = None,
        initial_position: _Distribution | None = None,
        initial_velocity: _Distribution | None = None,
        initial_attitude: _Distribution | None = None,
        initial_attitude_rate: _Distribution | None = None,
    ) -> Self: ...
    @property
    def mass_scale(self) -> _Distribution: ...
    @property
    def inertia_scale(self) -> _Distribution: ...
    @property
    def thrust_factor_scale(self) -> _Distribution: ...
    @property
    def rotor_time_constant(self) -> _Distribution: ...
    @property
    def gust_std(self) -> _Distribution: ...
    @property
    def noise_scale(self) -> _Distribution: ...
    @property
    def initial_position(self) -> _Distribution: ...
    @property
    def initial_velocity(self) -> _Distribution: ...
    @property
    def initial_attitude(self) -> _Distribution: ...
    @property
    def initial_attitude_rate(self) -> _Distribution: ...

@final
class MonteCarloConfig(_Frozen):
    def __new__(
        cls,
        base: SimConfig | dict[str, Any] | None = None,
        runs: SupportsIndex | None = None,
        seed: SupportsIndex | None = None,
        mass_spread: _Real | None = None,
        inertia_spread: _Real | None = None,
        wind_speed_max: _Real | None = None,
        converged_tolerance: _Real | None = None,
        converged_window: _Real | None = None,
        lost_control_distance: _Real | None = None,
        dispersion: Dispersion | dict[str, Any] | None = None,
    ) -> Self: ...
    @property
    def base(self) -> SimConfig: ...
    @property
    def runs(self) -> int: ...
    @property
    def seed(self) -> int: ...
    @property
    def mass_spread(self) -> float: ...
    @property
    def inertia_spread(self) -> float: ...
    @property
    def wind_speed_max(self) -> float: ...
    @property
    def converged_tolerance(self) -> float: ...
    @property
    def converged_window(self) -> float: ...
    @property
    def lost_control_distance(self) -> float: ...
    @property
    def dispersion(self) -> Dispersion: ...
    def run(self) -> MonteCarloResult: ...
    def _run_range(self, start: int, end: int) -> bytes: ...
    def _summarize(self, chunks: Iterable[bytes]) -> MonteCarloResult: ...

@final
class MonteCarloResult:
    @property
    def config(self) -> MonteCarloConfig: ...
    @property
    def summary(self) -> dict[str, Any]: ...
    @property
    def runs(self) -> list[dict[str, Any]]: ...
    @property
    def metrics(self) -> dict[str, NDArray[Any]]: ...
    @property
    def table(self) -> dict[str, NDArray[Any]]: ...
    def to_pandas(self) -> Any: ...
    def __len__(self) -> int: ...

def monte_carlo(
    base: _ScenarioName | SimConfig | MonteCarloConfig | None = None,
    law: _LawName | None = None,
    *,
    runs: SupportsIndex | None = None,
    seed: SupportsIndex | None = None,
    mass_spread: _Real | None = None,
    inertia_spread: _Real | None = None,
    wind_speed_max: _Real | None = None,
    converged_tolerance: _Real | None = None,
    converged_window: _Real | None = None,
    lost_control_distance: _Real | None = None,
    dispersion: Dispersion | dict[str, Any] | None = None,
    mass_scale: _Distribution | None = None,
    inertia_scale: _Distribution | None = None,
    thrust_factor_scale: _Distribution | None = None,
    rotor_time_constant: _Distribution | None = None,
    gust_std: _Distribution | None = None,
    noise_scale: _Distribution | None = None,
    initial_position: _Distribution | None = None,
    initial_velocity: _Distribution | None = None,
    initial_attitude: _Distribution | None = None,
    initial_attitude_rate: _Distribution | None = None,
    executor: object = None,
    chunk_size: SupportsIndex | None = None,
    progress: bool | None = None,
    controller: _LawName | None = None,  # deprecated name of law
) -> MonteCarloResult: ...
