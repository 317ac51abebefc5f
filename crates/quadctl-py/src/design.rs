//! The design objects: `Limits`, `IntegralAction`, `Design` (-> `Gains`) and `PdGains`, and the
//! helpers every design object shares (`Vehicle` is in [`crate::vehicle`], the attitude PID
//! objects in [`crate::attitude`]). Each is frozen (immutable, like the `Copy` Rust structs),
//! validated when it is made (the error names the field and its range), has `paper()`,
//! `replace(**changes)`, `to_dict()`, `==` and pickles through `__reduce__`.

pub(crate) use crate::attitude::AttitudePidConfig;
use crate::convert::{arr1, arr2, boolean, is_number, matrix, real, vector};
use crate::errors::{design, invalid, invalid_type};
pub(crate) use crate::vehicle::Vehicle;
use nalgebra::{SMatrix, Vector3};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use quadctl_core::baseline_pd::PdGains as CorePdGains;
use quadctl_core::{
    Design as CoreDesign, DesignError, Gains as CoreGains, IntegralAction as CoreIntegral,
    Limits as CoreLimits,
};

/// The value of optional argument `obj`, or `default` when it is `None`/absent.
pub(crate) fn or<T>(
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
pub(crate) fn vec3_or_scalar(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vector3<f64>> {
    if is_number(obj)? {
        return Ok(Vector3::repeat(real(obj, name)?));
    }
    let v = vector::<3>(obj, name)?;
    Ok(Vector3::from(v))
}

pub(crate) fn vec3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vector3<f64>> {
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

pub(crate) fn mat_out<'py, const R: usize, const C: usize>(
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
pub(crate) fn replace_impl<'py>(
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
pub(crate) fn reduce<'py>(
    slf: &Bound<'py, PyAny>,
    d: Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyTuple>> {
    let args = PyTuple::new(slf.py(), d.values().iter())?;
    PyTuple::new(slf.py(), [slf.get_type().into_any(), args.into_any()])
}

pub(crate) fn repr_of(name: &str, d: &Bound<'_, PyDict>) -> PyResult<String> {
    let mut parts = Vec::new();
    for (k, v) in d.iter() {
        parts.push(format!("{}={}", k, v.repr()?));
    }
    Ok(format!("{name}({})", parts.join(", ")))
}

/// Downcasts a design-object argument or raises `InvalidArgumentTypeError`.
pub(crate) fn expect<
    'py,
    T: pyo3::PyClass<Frozen = pyo3::pyclass::boolean_struct::True> + Sync + Clone,
>(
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
            // The core's own bound since issue 12 (default as before); not yet a Python argument.
            max_acceleration: p.max_acceleration,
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

    /// Limits derived from `vehicle`: `max_thrust = 0.8 * 4 b Omega_max^2` (headroom for the
    /// attitude loop), `min_thrust = 4 b Omega_min^2`, `max_tilt = min(acos(m g / max_thrust),
    /// 60 deg)`, `min_vertical_accel = 0.1 g`, the rest as `Limits.paper()`. Raises
    /// `InvalidParameterError` (`limits.max_tilt`) for a vehicle that cannot hover with that
    /// thrust (`Design.for_vehicle` reports it as `InfeasibleError`).
    #[staticmethod]
    fn for_vehicle(vehicle: &Bound<'_, PyAny>) -> PyResult<Self> {
        let v = expect::<Vehicle>(vehicle, "vehicle", "Vehicle")?;
        let inner = CoreLimits::for_vehicle(&v.inner);
        inner.validate().map_err(design)?;
        Ok(Self { inner })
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

/// Integral action on the position errors (an extension of the paper; off in `Design.paper()`,
/// on in `Design.for_vehicle`): the error states gain `int e_z` and `(int e_x, int e_y)`, and
/// the augmented CAREs give the gains. `None` means the value of `IntegralAction.off()`.
#[pyclass(module = "quadctl._core", frozen, eq, from_py_object)]
#[derive(Clone, PartialEq)]
pub(crate) struct IntegralAction {
    pub(crate) inner: CoreIntegral<f64>,
}

impl IntegralAction {
    /// Every field in range, whether enabled or not (the error names the field). The core checks
    /// the same ranges, with the same names, only when a design with the integrals enabled is
    /// built.
    fn validate(a: &CoreIntegral<f64>) -> Result<(), DesignError> {
        DesignError::positive("integral.q_z", a.q_z, "finite and > 0")?;
        DesignError::positive("integral.q_p", a.q_p, "finite and > 0")?;
        DesignError::positive(
            "integral.max_accel_z",
            a.max_accel_z,
            "finite and > 0 [m/s^2]",
        )?;
        DesignError::positive(
            "integral.max_accel_p",
            a.max_accel_p,
            "finite and > 0 [m/s^2]",
        )
    }
}

#[pymethods]
impl IntegralAction {
    #[new]
    #[pyo3(signature = (enabled=None, q_z=None, q_p=None, max_accel_z=None, max_accel_p=None))]
    fn new(
        enabled: Option<&Bound<'_, PyAny>>,
        q_z: Option<&Bound<'_, PyAny>>,
        q_p: Option<&Bound<'_, PyAny>>,
        max_accel_z: Option<&Bound<'_, PyAny>>,
        max_accel_p: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let p = CoreIntegral::<f64>::off();
        let inner = CoreIntegral {
            enabled: or(enabled, p.enabled, |o| boolean(o, "integral.enabled"))?,
            q_z: or(q_z, p.q_z, |o| real(o, "integral.q_z"))?,
            q_p: or(q_p, p.q_p, |o| real(o, "integral.q_p"))?,
            max_accel_z: or(max_accel_z, p.max_accel_z, |o| {
                real(o, "integral.max_accel_z")
            })?,
            max_accel_p: or(max_accel_p, p.max_accel_p, |o| {
                real(o, "integral.max_accel_p")
            })?,
        };
        Self::validate(&inner).map_err(design)?;
        Ok(Self { inner })
    }

    /// No integral action (the paper's law); the other fields as `on(9.806)`.
    #[staticmethod]
    fn off() -> Self {
        Self {
            inner: CoreIntegral::off(),
        }
    }
    /// Integral action with weights 1 and bounds `0.5 g` (vertical), `0.3 g` (horizontal) for
    /// gravity `g` [m/s^2], > 0.
    #[staticmethod]
    fn on(gravity: &Bound<'_, PyAny>) -> PyResult<Self> {
        let g = real(gravity, "gravity")?;
        DesignError::positive("gravity", g, "finite and > 0 [m/s^2]").map_err(design)?;
        Ok(Self {
            inner: CoreIntegral::on(g),
        })
    }
    /// Whether the integrals are part of the design.
    #[getter]
    fn enabled(&self) -> bool {
        self.inner.enabled
    }
    /// Weight on `(int e_z)^2` in the augmented `Q_z`, > 0.
    #[getter]
    fn q_z(&self) -> f64 {
        self.inner.q_z
    }
    /// Weight on `(int e_x)^2 + (int e_y)^2` in the augmented `Q_p`, > 0.
    #[getter]
    fn q_p(&self) -> f64 {
        self.inner.q_p
    }
    /// Largest vertical acceleration the integral term may command [m/s^2], > 0 (anti-windup).
    #[getter]
    fn max_accel_z(&self) -> f64 {
        self.inner.max_accel_z
    }
    /// Largest horizontal acceleration per axis the integral terms may command [m/s^2], > 0.
    #[getter]
    fn max_accel_p(&self) -> f64 {
        self.inner.max_accel_p
    }
    /// The fields as a dict, in constructor order.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("enabled", self.inner.enabled)?;
        d.set_item("q_z", self.inner.q_z)?;
        d.set_item("q_p", self.inner.q_p)?;
        d.set_item("max_accel_z", self.inner.max_accel_z)?;
        d.set_item("max_accel_p", self.inner.max_accel_p)?;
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
            "IntegralAction",
        )
    }
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        reduce(slf.as_any(), slf.get().to_dict(slf.py())?)
    }
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        repr_of("IntegralAction", &self.to_dict(py)?)
    }
}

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
        acceleration_feedforward=None, integral=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        vehicle: Option<&Bound<'_, PyAny>>,
        q_z: Option<&Bound<'_, PyAny>>,
        gamma_z: Option<&Bound<'_, PyAny>>,
        q_p: Option<&Bound<'_, PyAny>>,
        gamma_p: Option<&Bound<'_, PyAny>>,
        limits: Option<&Bound<'_, PyAny>>,
        acceleration_feedforward: Option<&Bound<'_, PyAny>>,
        integral: Option<&Bound<'_, PyAny>>,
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
            integral: or(integral, p.integral, |o| {
                expect::<IntegralAction>(o, "integral", "IntegralAction").map(|v| v.inner)
            })?,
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

    /// A design for flying `vehicle`: the paper's weights, limits from the vehicle
    /// (`Limits.for_vehicle`), integral action and acceleration feed-forward on. Raises
    /// `InfeasibleError` when the vehicle cannot hover with headroom or tilt enough.
    #[staticmethod]
    fn for_vehicle(vehicle: &Bound<'_, PyAny>) -> PyResult<Self> {
        let v = expect::<Vehicle>(vehicle, "vehicle", "Vehicle")?;
        let inner = CoreDesign::for_vehicle(&v.inner).map_err(design)?;
        // Also solvable (the core checks feasibility, not the Riccati equations).
        inner.build().map_err(design)?;
        Ok(Self { inner })
    }

    /// The vehicle.
    #[getter]
    fn vehicle(&self) -> Vehicle {
        Vehicle {
            inner: self.inner.vehicle,
        }
    }
    /// Altitude state weight `Q_z` (2x2) over `[e_z, de_z]`, symmetric positive definite.
    #[getter]
    fn q_z<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        mat_out(py, &self.inner.q_z)
    }
    /// Altitude input weight `gamma_z`, > 0 (Table 1: 0.03).
    #[getter]
    fn gamma_z(&self) -> f64 {
        self.inner.gamma_z
    }
    /// Horizontal state weight `Q_p` (4x4) over `[e_x, e_y, de_x, de_y]`, symmetric positive
    /// definite.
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
    /// Integral action (extension, off by default).
    #[getter]
    fn integral(&self) -> IntegralAction {
        IntegralAction {
            inner: self.inner.integral,
        }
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
        d.set_item("integral", self.integral())?;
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

/// The designed gains (immutable): the Riccati solutions and the per-tick constants, over the
/// augmented error states `chi_z = [int e_z, e_z, de_z]` and
/// `chi_p = [int e_x, int e_y, e_x, e_y, de_x, de_y]`. Without integral action the integral rows
/// and columns are zero and the rest is exactly the paper's.
#[pyclass(module = "quadctl._core", frozen)]
#[derive(Clone)]
pub(crate) struct Gains {
    inner: CoreGains<f64>,
}

#[pymethods]
impl Gains {
    /// Stabilizing solution `P_z` (3x3) of the altitude CARE (20), augmented.
    #[getter]
    fn p_z<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        mat_out(py, &self.inner.p_z)
    }
    /// Stabilizing solution `P_p` (6x6) of the position CARE, augmented.
    #[getter]
    fn p_p<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        mat_out(py, &self.inner.p_p)
    }
    /// The augmented altitude state weight (3x3): `blockdiag(integral.q_z, Q_z)`, or
    /// `blockdiag(0, Q_z)` without integral action.
    #[getter]
    fn q_z<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        mat_out(py, &self.inner.q_z)
    }
    /// The augmented horizontal state weight (6x6): `blockdiag(integral.q_p I, Q_p)`, or
    /// `blockdiag(0, Q_p)` without integral action.
    #[getter]
    fn q_p<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        mat_out(py, &self.inner.q_p)
    }
    /// `k_z = B_z0^T P_z / gamma_z` (1x3).
    #[getter]
    fn k_z<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        mat_out(py, &self.inner.k_z)
    }
    /// `k_p = B_p0^T P_p / gamma_p` (2x6).
    #[getter]
    fn k_p<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        mat_out(py, &self.inner.k_p)
    }
    /// Whether the design has integral action.
    #[getter]
    fn integral(&self) -> bool {
        self.inner.integral
    }
    /// Bounds on `(|int e_x|, |int e_y|, |int e_z|)` [m s] (anti-windup), (3,); zero without
    /// integral action.
    #[getter]
    fn integral_limit<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.integral_limit.as_slice())
    }
    /// Guaranteed decay rate of `V_z` [1/s]: `lambda_min(Q_z) / lambda_max(P_z)` over the active
    /// states (`[e_z, de_z]` without integral action, all three with it).
    #[getter]
    fn alpha_z(&self) -> f64 {
        self.inner.alpha_z()
    }
    /// Guaranteed decay rate of `V_p` [1/s]: `lambda_min(Q_p) / lambda_max(P_p)` over the active
    /// states.
    #[getter]
    fn alpha_p(&self) -> f64 {
        self.inner.alpha_p()
    }
    fn __repr__(&self) -> String {
        format!(
            "Gains(integral={}, p_z={:?}, p_p={:?})",
            if self.inner.integral { "True" } else { "False" },
            self.inner.p_z.as_slice(),
            self.inner.p_p.as_slice()
        )
    }
}

// ---------------------------------------------------------------------------------------------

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
