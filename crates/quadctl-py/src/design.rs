//! The design objects: `Vehicle`, `Limits`, `Design` (-> `Gains`), `PidGains`,
//! `AttitudePidConfig` and `PdGains`. Each is frozen (immutable, like the `Copy` Rust structs),
//! validated when it is made (the error names the field and its range), has `paper()`,
//! `replace(**changes)`, `to_dict()`, `==` and pickles through `__reduce__`.

use crate::convert::{arr1, arr2, boolean, is_number, matrix, real, string, vector};
use crate::errors::{design, invalid, invalid_type};
use nalgebra::{SMatrix, Vector3};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use quadctl_core::baseline_pd::PdGains as CorePdGains;
use quadctl_core::pid::{
    AttitudePidConfig as CoreAttitude, DerivativePolicy, PidGains as CorePidGains,
};
use quadctl_core::{
    Design as CoreDesign, Gains as CoreGains, Limits as CoreLimits, Vehicle as CoreVehicle,
};

/// The value of optional argument `obj`, or `default` when it is `None`/absent.
fn or<T>(
    obj: Option<&Bound<'_, PyAny>>,
    default: T,
    f: impl FnOnce(&Bound<'_, PyAny>) -> PyResult<T>,
) -> PyResult<T> {
    match obj {
        Some(o) if !o.is_none() => f(o),
        _ => Ok(default),
    }
}

/// A 3-vector, or one number for all three axes.
fn vec3_or_scalar(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vector3<f64>> {
    if is_number(obj)? {
        return Ok(Vector3::repeat(real(obj, name)?));
    }
    let v = vector::<3>(obj, name)?;
    Ok(Vector3::from(v))
}

fn vec3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vector3<f64>> {
    Ok(Vector3::from(vector::<3>(obj, name)?))
}

fn square<const N: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<SMatrix<f64, N, N>> {
    let m = matrix(obj, name)?;
    if m.rows != N || m.cols != N {
        return Err(invalid(format!(
            "{name}: expected shape ({N}, {N}), got shape ({}, {})",
            m.rows, m.cols
        )));
    }
    Ok(SMatrix::<f64, N, N>::from_row_slice(&m.data))
}

fn mat_out<'py, const R: usize, const C: usize>(
    py: Python<'py>,
    m: &SMatrix<f64, R, C>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let mut data = Vec::with_capacity(R * C);
    for i in 0..R {
        for j in 0..C {
            data.push(m[(i, j)]);
        }
    }
    arr2(py, R, C, data)
}

/// `cls(**merged)` where `merged` is `current` updated with `changes`; unknown names are an
/// `InvalidArgumentError` that lists the valid ones.
fn replace_impl<'py>(
    cls: &Bound<'py, PyAny>,
    current: Bound<'py, PyDict>,
    changes: Option<&Bound<'py, PyDict>>,
    what: &str,
) -> PyResult<Bound<'py, PyAny>> {
    if let Some(ch) = changes {
        for (k, v) in ch.iter() {
            if !current.contains(&k)? {
                let names: Vec<String> = current.keys().iter().map(|k| k.to_string()).collect();
                return Err(invalid(format!(
                    "{what}.replace: unknown field {k}; valid: {}",
                    names.join(", ")
                )));
            }
            current.set_item(k, v)?;
        }
    }
    cls.call((), Some(&current))
}

/// `(cls, tuple(to_dict().values()))`: the constructor's positional order is the dict's order.
fn reduce<'py>(slf: &Bound<'py, PyAny>, d: Bound<'py, PyDict>) -> PyResult<Bound<'py, PyTuple>> {
    let args = PyTuple::new(slf.py(), d.values().iter())?;
    PyTuple::new(slf.py(), [slf.get_type().into_any(), args.into_any()])
}

fn repr_of(name: &str, d: &Bound<'_, PyDict>) -> PyResult<String> {
    let mut parts = Vec::new();
    for (k, v) in d.iter() {
        parts.push(format!("{}={}", k, v.repr()?));
    }
    Ok(format!("{name}({})", parts.join(", ")))
}

/// Downcasts a design-object argument or raises `InvalidArgumentTypeError`.
fn expect<'py, T: pyo3::PyClass<Frozen = pyo3::pyclass::boolean_struct::True> + Sync + Clone>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    class: &str,
) -> PyResult<T> {
    match obj.cast::<T>() {
        Ok(b) => Ok(b.get().clone()),
        Err(_) => Err(invalid_type(format!(
            "{name}: expected a quadctl.{class}, got {}",
            obj.get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_default()
        ))),
    }
}

// ---------------------------------------------------------------------------------------------

/// Physical parameters of the quadrotor (paper Section 4.1; mixer constants from Bouabdallah &
/// Siegwart 2007). `None` means the paper's default.
#[pyclass(module = "quadctl._core", frozen, eq, from_py_object)]
#[derive(Clone, PartialEq)]
pub(crate) struct Vehicle {
    pub(crate) inner: CoreVehicle<f64>,
}

#[pymethods]
impl Vehicle {
    #[new]
    #[pyo3(signature = (mass=None, gravity=None, inertia=None, rotor_inertia=None, arm_length=None,
        thrust_factor=None, drag_factor=None, max_rotor_speed=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        mass: Option<&Bound<'_, PyAny>>,
        gravity: Option<&Bound<'_, PyAny>>,
        inertia: Option<&Bound<'_, PyAny>>,
        rotor_inertia: Option<&Bound<'_, PyAny>>,
        arm_length: Option<&Bound<'_, PyAny>>,
        thrust_factor: Option<&Bound<'_, PyAny>>,
        drag_factor: Option<&Bound<'_, PyAny>>,
        max_rotor_speed: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let p = CoreVehicle::<f64>::paper();
        let inner = CoreVehicle {
            mass: or(mass, p.mass, |o| real(o, "vehicle.mass"))?,
            gravity: or(gravity, p.gravity, |o| real(o, "vehicle.gravity"))?,
            inertia: or(inertia, p.inertia, |o| vec3(o, "vehicle.inertia"))?,
            rotor_inertia: or(rotor_inertia, p.rotor_inertia, |o| {
                real(o, "vehicle.rotor_inertia")
            })?,
            arm_length: or(arm_length, p.arm_length, |o| real(o, "vehicle.arm_length"))?,
            thrust_factor: or(thrust_factor, p.thrust_factor, |o| {
                real(o, "vehicle.thrust_factor")
            })?,
            drag_factor: or(drag_factor, p.drag_factor, |o| {
                real(o, "vehicle.drag_factor")
            })?,
            max_rotor_speed: or(max_rotor_speed, p.max_rotor_speed, |o| {
                real(o, "vehicle.max_rotor_speed")
            })?,
        };
        inner.validate().map_err(design)?;
        Ok(Self { inner })
    }

    /// The paper's vehicle.
    #[staticmethod]
    fn paper() -> Self {
        Self {
            inner: CoreVehicle::paper(),
        }
    }

    /// Mass `m` [kg], > 0.
    #[getter]
    fn mass(&self) -> f64 {
        self.inner.mass
    }
    /// Gravitational acceleration `g` [m/s^2], > 0.
    #[getter]
    fn gravity(&self) -> f64 {
        self.inner.gravity
    }
    /// `(Ixx, Iyy, Izz)` [kg m^2], each > 0.
    #[getter]
    fn inertia<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.inertia.as_slice())
    }
    /// Rotor inertia `J` [kg m^2], >= 0.
    #[getter]
    fn rotor_inertia(&self) -> f64 {
        self.inner.rotor_inertia
    }
    /// Arm length `l` [m], > 0.
    #[getter]
    fn arm_length(&self) -> f64 {
        self.inner.arm_length
    }
    /// Thrust factor `b` [N s^2], > 0.
    #[getter]
    fn thrust_factor(&self) -> f64 {
        self.inner.thrust_factor
    }
    /// Drag factor `d` [N m s^2], > 0.
    #[getter]
    fn drag_factor(&self) -> f64 {
        self.inner.drag_factor
    }
    /// Largest rotor speed [rad/s], > 0.
    #[getter]
    fn max_rotor_speed(&self) -> f64 {
        self.inner.max_rotor_speed
    }
    /// Hover thrust `m g` [N].
    fn hover_thrust(&self) -> f64 {
        self.inner.hover_thrust()
    }

    /// The fields as a dict, in constructor order.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("mass", self.inner.mass)?;
        d.set_item("gravity", self.inner.gravity)?;
        d.set_item("inertia", self.inertia(py))?;
        d.set_item("rotor_inertia", self.inner.rotor_inertia)?;
        d.set_item("arm_length", self.inner.arm_length)?;
        d.set_item("thrust_factor", self.inner.thrust_factor)?;
        d.set_item("drag_factor", self.inner.drag_factor)?;
        d.set_item("max_rotor_speed", self.inner.max_rotor_speed)?;
        Ok(d)
    }

    /// A copy with some fields changed (validated again).
    #[pyo3(signature = (**changes))]
    fn replace<'py>(
        slf: &Bound<'py, Self>,
        changes: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        replace_impl(
            slf.get_type().as_any(),
            slf.get().to_dict(slf.py())?,
            changes,
            "Vehicle",
        )
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        reduce(slf.as_any(), slf.get().to_dict(slf.py())?)
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        repr_of("Vehicle", &self.to_dict(py)?)
    }
}

// ---------------------------------------------------------------------------------------------

/// Limits and guards the cascade enforces each tick. `None` means the default.
#[pyclass(module = "quadctl._core", frozen, eq, from_py_object)]
#[derive(Clone, PartialEq)]
pub(crate) struct Limits {
    pub(crate) inner: CoreLimits<f64>,
}

macro_rules! limits_fields {
    ($mac:ident) => {
        $mac!(
            max_tilt,
            "Largest reference roll/pitch [rad], in (0, pi/2)."
        );
        $mac!(
            min_tilt_cosine,
            "Smallest cos(phi) cos(theta) the laws divide by, in (0, 1)."
        );
        $mac!(min_thrust, "Smallest thrust u1 [N], >= 0.");
        $mac!(max_thrust, "Largest thrust u1 [N], > min_thrust.");
        $mac!(min_vertical_accel, "Floor on u1~ (30) [m/s^2], > 0.");
        $mac!(max_dt, "Largest dt a tick accepts [s], > 0.");
        $mac!(max_position, "Largest |position| component [m], > 0.");
        $mac!(
            max_velocity,
            "Largest |velocity| or reference acceleration component, > 0."
        );
        $mac!(max_angle, "Largest |angle| [rad], > 0.");
        $mac!(max_rate, "Largest |angle rate| [rad/s], > 0.");
    };
}

#[pymethods]
impl Limits {
    #[new]
    #[pyo3(signature = (max_tilt=None, min_tilt_cosine=None, min_thrust=None, max_thrust=None,
        min_vertical_accel=None, max_dt=None, max_position=None, max_velocity=None, max_angle=None,
        max_rate=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        max_tilt: Option<&Bound<'_, PyAny>>,
        min_tilt_cosine: Option<&Bound<'_, PyAny>>,
        min_thrust: Option<&Bound<'_, PyAny>>,
        max_thrust: Option<&Bound<'_, PyAny>>,
        min_vertical_accel: Option<&Bound<'_, PyAny>>,
        max_dt: Option<&Bound<'_, PyAny>>,
        max_position: Option<&Bound<'_, PyAny>>,
        max_velocity: Option<&Bound<'_, PyAny>>,
        max_angle: Option<&Bound<'_, PyAny>>,
        max_rate: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let p = CoreLimits::<f64>::paper();
        macro_rules! field {
            ($f:ident) => {
                or($f, p.$f, |o| real(o, concat!("limits.", stringify!($f))))?
            };
        }
        let inner = CoreLimits {
            max_tilt: field!(max_tilt),
            min_tilt_cosine: field!(min_tilt_cosine),
            min_thrust: field!(min_thrust),
            max_thrust: field!(max_thrust),
            min_vertical_accel: field!(min_vertical_accel),
            max_dt: field!(max_dt),
            max_position: field!(max_position),
            max_velocity: field!(max_velocity),
            max_angle: field!(max_angle),
            max_rate: field!(max_rate),
        };
        inner.validate().map_err(design)?;
        Ok(Self { inner })
    }

    /// The defaults (they do not bind on the paper's scenarios).
    #[staticmethod]
    fn paper() -> Self {
        Self {
            inner: CoreLimits::paper(),
        }
    }

    /// Largest reference roll/pitch [rad], in (0, pi/2).
    #[getter]
    fn max_tilt(&self) -> f64 {
        self.inner.max_tilt
    }
    /// Smallest cos(phi) cos(theta) the laws divide by, in (0, 1).
    #[getter]
    fn min_tilt_cosine(&self) -> f64 {
        self.inner.min_tilt_cosine
    }
    /// Smallest thrust u1 [N], >= 0.
    #[getter]
    fn min_thrust(&self) -> f64 {
        self.inner.min_thrust
    }
    /// Largest thrust u1 [N], > min_thrust.
    #[getter]
    fn max_thrust(&self) -> f64 {
        self.inner.max_thrust
    }
    /// Floor on the vertical specific force u1~ (30) [m/s^2], > 0.
    #[getter]
    fn min_vertical_accel(&self) -> f64 {
        self.inner.min_vertical_accel
    }
    /// Largest dt a tick accepts [s], > 0.
    #[getter]
    fn max_dt(&self) -> f64 {
        self.inner.max_dt
    }
    /// Largest |position| component [m], > 0.
    #[getter]
    fn max_position(&self) -> f64 {
        self.inner.max_position
    }
    /// Largest |velocity| [m/s] or reference acceleration [m/s^2] component, > 0.
    #[getter]
    fn max_velocity(&self) -> f64 {
        self.inner.max_velocity
    }
    /// Largest |angle| [rad], > 0.
    #[getter]
    fn max_angle(&self) -> f64 {
        self.inner.max_angle
    }
    /// Largest |angle rate| [rad/s], > 0.
    #[getter]
    fn max_rate(&self) -> f64 {
        self.inner.max_rate
    }

    /// The fields as a dict, in constructor order.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        macro_rules! put {
            ($f:ident, $doc:literal) => {
                d.set_item(stringify!($f), self.inner.$f)?;
            };
        }
        limits_fields!(put);
        Ok(d)
    }

    /// A copy with some fields changed (validated again).
    #[pyo3(signature = (**changes))]
    fn replace<'py>(
        slf: &Bound<'py, Self>,
        changes: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        replace_impl(
            slf.get_type().as_any(),
            slf.get().to_dict(slf.py())?,
            changes,
            "Limits",
        )
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        reduce(slf.as_any(), slf.get().to_dict(slf.py())?)
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        repr_of("Limits", &self.to_dict(py)?)
    }
}

// ---------------------------------------------------------------------------------------------

/// Everything the inverse optimal controller is designed from (Table 1 defaults, `Q = I`).
/// Construction validates every field and solves both Riccati equations (20).
#[pyclass(module = "quadctl._core", frozen, eq, from_py_object)]
#[derive(Clone, PartialEq)]
pub(crate) struct Design {
    pub(crate) inner: CoreDesign<f64>,
}

#[pymethods]
impl Design {
    #[new]
    #[pyo3(signature = (vehicle=None, q_z=None, gamma_z=None, q_p=None, gamma_p=None, limits=None,
        acceleration_feedforward=None))]
    fn new(
        vehicle: Option<&Bound<'_, PyAny>>,
        q_z: Option<&Bound<'_, PyAny>>,
        gamma_z: Option<&Bound<'_, PyAny>>,
        q_p: Option<&Bound<'_, PyAny>>,
        gamma_p: Option<&Bound<'_, PyAny>>,
        limits: Option<&Bound<'_, PyAny>>,
        acceleration_feedforward: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let p = CoreDesign::<f64>::paper();
        let inner = CoreDesign {
            vehicle: or(vehicle, p.vehicle, |o| {
                expect::<Vehicle>(o, "vehicle", "Vehicle").map(|v| v.inner)
            })?,
            q_z: or(q_z, p.q_z, |o| square::<2>(o, "q_z"))?,
            gamma_z: or(gamma_z, p.gamma_z, |o| real(o, "gamma_z"))?,
            q_p: or(q_p, p.q_p, |o| square::<4>(o, "q_p"))?,
            gamma_p: or(gamma_p, p.gamma_p, |o| real(o, "gamma_p"))?,
            limits: or(limits, p.limits, |o| {
                expect::<Limits>(o, "limits", "Limits").map(|v| v.inner)
            })?,
            acceleration_feedforward: or(
                acceleration_feedforward,
                p.acceleration_feedforward,
                |o| boolean(o, "acceleration_feedforward"),
            )?,
        };
        inner.build().map_err(design)?;
        Ok(Self { inner })
    }

    /// The paper's design: Table 1 gains, Section 4.1 vehicle, `Q_z = I`, `Q_p = I`.
    #[staticmethod]
    fn paper() -> Self {
        Self {
            inner: CoreDesign::paper(),
        }
    }

    /// The vehicle.
    #[getter]
    fn vehicle(&self) -> Vehicle {
        Vehicle {
            inner: self.inner.vehicle,
        }
    }
    /// Altitude state weight `Q_z` (2x2), symmetric positive definite.
    #[getter]
    fn q_z<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        mat_out(py, &self.inner.q_z)
    }
    /// Altitude input weight `gamma_z`, > 0 (Table 1: 0.03).
    #[getter]
    fn gamma_z(&self) -> f64 {
        self.inner.gamma_z
    }
    /// Horizontal state weight `Q_p` (4x4), symmetric positive definite.
    #[getter]
    fn q_p<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        mat_out(py, &self.inner.q_p)
    }
    /// Horizontal input weight `gamma_p`, > 0 (Table 1: 0.001).
    #[getter]
    fn gamma_p(&self) -> f64 {
        self.inner.gamma_p
    }
    /// The per-tick limits.
    #[getter]
    fn limits(&self) -> Limits {
        Limits {
            inner: self.inner.limits,
        }
    }
    /// Reference acceleration feed-forward (extension, off by default).
    #[getter]
    fn acceleration_feedforward(&self) -> bool {
        self.inner.acceleration_feedforward
    }

    /// Solves the Riccati equations and returns the gains.
    fn build(&self) -> PyResult<Gains> {
        self.inner
            .build()
            .map(|inner| Gains { inner })
            .map_err(design)
    }

    /// The fields as a dict, in constructor order.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("vehicle", self.vehicle())?;
        d.set_item("q_z", self.q_z(py)?)?;
        d.set_item("gamma_z", self.inner.gamma_z)?;
        d.set_item("q_p", self.q_p(py)?)?;
        d.set_item("gamma_p", self.inner.gamma_p)?;
        d.set_item("limits", self.limits())?;
        d.set_item(
            "acceleration_feedforward",
            self.inner.acceleration_feedforward,
        )?;
        Ok(d)
    }

    /// A copy with some fields changed (validated again).
    #[pyo3(signature = (**changes))]
    fn replace<'py>(
        slf: &Bound<'py, Self>,
        changes: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        replace_impl(
            slf.get_type().as_any(),
            slf.get().to_dict(slf.py())?,
            changes,
            "Design",
        )
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        reduce(slf.as_any(), slf.get().to_dict(slf.py())?)
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        repr_of("Design", &self.to_dict(py)?)
    }
}

/// The designed gains (immutable): the Riccati solutions and the per-tick constants.
#[pyclass(module = "quadctl._core", frozen)]
#[derive(Clone)]
pub(crate) struct Gains {
    inner: CoreGains<f64>,
}

#[pymethods]
impl Gains {
    /// Stabilizing solution `P_z` (2x2) of the altitude CARE (20).
    #[getter]
    fn p_z<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        mat_out(py, &self.inner.p_z)
    }
    /// Stabilizing solution `P_p` (4x4) of the position CARE.
    #[getter]
    fn p_p<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        mat_out(py, &self.inner.p_p)
    }
    /// `k_z = B_z0^T P_z / gamma_z` (1x2).
    #[getter]
    fn k_z<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        mat_out(py, &self.inner.k_z)
    }
    /// `k_p = B_p0^T P_p / gamma_p` (2x4).
    #[getter]
    fn k_p<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        mat_out(py, &self.inner.k_p)
    }
    /// Guaranteed decay rate of `V_z` [1/s]: `lambda_min(Q_z) / lambda_max(P_z)`.
    #[getter]
    fn alpha_z(&self) -> f64 {
        self.inner.alpha_z()
    }
    /// Guaranteed decay rate of `V_p` [1/s]: `lambda_min(Q_p) / lambda_max(P_p)`.
    #[getter]
    fn alpha_p(&self) -> f64 {
        self.inner.alpha_p()
    }
    fn __repr__(&self) -> String {
        format!(
            "Gains(p_z={:?}, p_p={:?})",
            self.inner.p_z.as_slice(),
            self.inner.p_p.as_slice()
        )
    }
}

// ---------------------------------------------------------------------------------------------

/// Attitude PID gains per axis `(roll, pitch, yaw)` (Table 1: Kp = 3, Ki = 0.3, Kd = 0.2). Each
/// argument is a 3-vector or one number for all axes.
#[pyclass(module = "quadctl._core", frozen, eq, from_py_object)]
#[derive(Clone, PartialEq)]
pub(crate) struct PidGains {
    pub(crate) inner: CorePidGains<f64>,
}

#[pymethods]
impl PidGains {
    #[new]
    #[pyo3(signature = (kp=None, ki=None, kd=None))]
    fn new(
        kp: Option<&Bound<'_, PyAny>>,
        ki: Option<&Bound<'_, PyAny>>,
        kd: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let p = CorePidGains::<f64>::paper();
        let inner = CorePidGains {
            kp: or(kp, p.kp, |o| vec3_or_scalar(o, "attitude_pid.gains.kp"))?,
            ki: or(ki, p.ki, |o| vec3_or_scalar(o, "attitude_pid.gains.ki"))?,
            kd: or(kd, p.kd, |o| vec3_or_scalar(o, "attitude_pid.gains.kd"))?,
        };
        CoreAttitude {
            gains: inner,
            ..CoreAttitude::paper()
        }
        .validate()
        .map_err(design)?;
        Ok(Self { inner })
    }

    /// Table 1.
    #[staticmethod]
    fn paper() -> Self {
        Self {
            inner: CorePidGains::paper(),
        }
    }
    /// Proportional gains [N m/rad], each >= 0.
    #[getter]
    fn kp<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.kp.as_slice())
    }
    /// Integral gains [N m/(rad s)], each >= 0.
    #[getter]
    fn ki<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.ki.as_slice())
    }
    /// Derivative gains [N m s/rad], each >= 0.
    #[getter]
    fn kd<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.kd.as_slice())
    }
    /// The fields as a dict, in constructor order.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("kp", self.kp(py))?;
        d.set_item("ki", self.ki(py))?;
        d.set_item("kd", self.kd(py))?;
        Ok(d)
    }
    /// A copy with some fields changed (validated again).
    #[pyo3(signature = (**changes))]
    fn replace<'py>(
        slf: &Bound<'py, Self>,
        changes: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        replace_impl(
            slf.get_type().as_any(),
            slf.get().to_dict(slf.py())?,
            changes,
            "PidGains",
        )
    }
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        reduce(slf.as_any(), slf.get().to_dict(slf.py())?)
    }
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        repr_of("PidGains", &self.to_dict(py)?)
    }
}

/// The attitude PID of Section 4.1: gains, anti-windup bound on `|Ki int e|` [N m] per axis
/// (default (0.1, 0.1, 0.02)), and what the derivative differentiates: `"on_measurement"`
/// (default) or `"on_error"`.
#[pyclass(module = "quadctl._core", frozen, eq, from_py_object)]
#[derive(Clone, PartialEq)]
pub(crate) struct AttitudePidConfig {
    pub(crate) inner: CoreAttitude<f64>,
}

fn policy_name(p: DerivativePolicy) -> &'static str {
    match p {
        DerivativePolicy::OnMeasurement => "on_measurement",
        DerivativePolicy::OnError => "on_error",
    }
}

#[pymethods]
impl AttitudePidConfig {
    #[new]
    #[pyo3(signature = (gains=None, integral_limit=None, derivative=None))]
    fn new(
        gains: Option<&Bound<'_, PyAny>>,
        integral_limit: Option<&Bound<'_, PyAny>>,
        derivative: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let p = CoreAttitude::<f64>::paper();
        let inner = CoreAttitude {
            gains: or(gains, p.gains, |o| {
                expect::<PidGains>(o, "gains", "PidGains").map(|g| g.inner)
            })?,
            integral_limit: or(integral_limit, p.integral_limit, |o| {
                vec3_or_scalar(o, "attitude_pid.integral_limit")
            })?,
            derivative: or(derivative, p.derivative, |o| {
                let s = string(o, "derivative")?;
                match s.as_str() {
                    "on_measurement" => Ok(DerivativePolicy::OnMeasurement),
                    "on_error" => Ok(DerivativePolicy::OnError),
                    _ => Err(invalid(format!(
                        "derivative: unknown policy {s:?}; valid: \"on_measurement\", \"on_error\""
                    ))),
                }
            })?,
        };
        inner.validate().map_err(design)?;
        Ok(Self { inner })
    }

    /// Table 1 gains, derivative on measurement, integral limit (0.1, 0.1, 0.02) N m.
    #[staticmethod]
    fn paper() -> Self {
        Self {
            inner: CoreAttitude::paper(),
        }
    }
    /// The per-axis gains.
    #[getter]
    fn gains(&self) -> PidGains {
        PidGains {
            inner: self.inner.gains,
        }
    }
    /// Anti-windup bound on `|Ki int e|` [N m] per axis, each > 0.
    #[getter]
    fn integral_limit<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.integral_limit.as_slice())
    }
    /// `"on_measurement"` or `"on_error"`.
    #[getter]
    fn derivative(&self) -> &'static str {
        policy_name(self.inner.derivative)
    }
    /// The fields as a dict, in constructor order.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("gains", self.gains())?;
        d.set_item("integral_limit", self.integral_limit(py))?;
        d.set_item("derivative", self.derivative())?;
        Ok(d)
    }
    /// A copy with some fields changed (validated again).
    #[pyo3(signature = (**changes))]
    fn replace<'py>(
        slf: &Bound<'py, Self>,
        changes: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        replace_impl(
            slf.get_type().as_any(),
            slf.get().to_dict(slf.py())?,
            changes,
            "AttitudePidConfig",
        )
    }
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        reduce(slf.as_any(), slf.get().to_dict(slf.py())?)
    }
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        repr_of("AttitudePidConfig", &self.to_dict(py)?)
    }
}

/// Gains of the PD position baseline (defaults: kp_xy = 16, kd_xy = 8, kp_z = 6.25, kd_z = 5).
#[pyclass(module = "quadctl._core", frozen, eq, from_py_object)]
#[derive(Clone, PartialEq)]
pub(crate) struct PdGains {
    pub(crate) inner: CorePdGains<f64>,
}

#[pymethods]
impl PdGains {
    #[new]
    #[pyo3(signature = (kp_xy=None, kd_xy=None, kp_z=None, kd_z=None))]
    fn new(
        kp_xy: Option<&Bound<'_, PyAny>>,
        kd_xy: Option<&Bound<'_, PyAny>>,
        kp_z: Option<&Bound<'_, PyAny>>,
        kd_z: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let p = CorePdGains::<f64>::paper();
        let inner = CorePdGains {
            kp_xy: or(kp_xy, p.kp_xy, |o| real(o, "pd.kp_xy"))?,
            kd_xy: or(kd_xy, p.kd_xy, |o| real(o, "pd.kd_xy"))?,
            kp_z: or(kp_z, p.kp_z, |o| real(o, "pd.kp_z"))?,
            kd_z: or(kd_z, p.kd_z, |o| real(o, "pd.kd_z"))?,
        };
        inner.validate().map_err(design)?;
        Ok(Self { inner })
    }
    /// The documented defaults.
    #[staticmethod]
    fn paper() -> Self {
        Self {
            inner: CorePdGains::paper(),
        }
    }
    /// Horizontal proportional gain [1/s^2], > 0.
    #[getter]
    fn kp_xy(&self) -> f64 {
        self.inner.kp_xy
    }
    /// Horizontal derivative gain [1/s], > 0.
    #[getter]
    fn kd_xy(&self) -> f64 {
        self.inner.kd_xy
    }
    /// Vertical proportional gain [1/s^2], > 0.
    #[getter]
    fn kp_z(&self) -> f64 {
        self.inner.kp_z
    }
    /// Vertical derivative gain [1/s], > 0.
    #[getter]
    fn kd_z(&self) -> f64 {
        self.inner.kd_z
    }
    /// The fields as a dict, in constructor order.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("kp_xy", self.inner.kp_xy)?;
        d.set_item("kd_xy", self.inner.kd_xy)?;
        d.set_item("kp_z", self.inner.kp_z)?;
        d.set_item("kd_z", self.inner.kd_z)?;
        Ok(d)
    }
    /// A copy with some fields changed (validated again).
    #[pyo3(signature = (**changes))]
    fn replace<'py>(
        slf: &Bound<'py, Self>,
        changes: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        replace_impl(
            slf.get_type().as_any(),
            slf.get().to_dict(slf.py())?,
            changes,
            "PdGains",
        )
    }
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        reduce(slf.as_any(), slf.get().to_dict(slf.py())?)
    }
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        repr_of("PdGains", &self.to_dict(py)?)
    }
}
