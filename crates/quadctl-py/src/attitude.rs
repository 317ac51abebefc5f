//! The attitude PID objects: `PidGains`, `AttitudeSpec` (bandwidth and damping, from which
//! `AttitudePidConfig.for_vehicle` scales the gains by inertia) and `AttitudePidConfig`.

use crate::convert::{arr1, real, string};
use crate::design::{expect, or, reduce, replace_impl, repr_of, vec3_or_scalar};
use crate::errors::{design, invalid};
use crate::vehicle::Vehicle;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use quadctl_core::pid::{
    AttitudePidConfig as CoreAttitude, AttitudeSpec as CoreSpec, DerivativePolicy,
    PidGains as CorePidGains,
};
use quadctl_core::{DesignError, Limits as CoreLimits};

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

/// Bandwidth and damping of the attitude loop, from which `AttitudePidConfig.for_vehicle`
/// scales the gains by inertia. `bandwidth` [rad/s] and `damping` are 3-vectors `(roll, pitch,
/// yaw)` or one number for all axes; `integral_rate` = `Ki / Kp` [1/s]. Defaults (36, 36, 24)
/// rad/s, (1.2, 1.2, 0.8), 0.1: Table 1 on the paper's vehicle.
#[pyclass(module = "quadctl._core", frozen, eq, from_py_object)]
#[derive(Clone, PartialEq)]
pub(crate) struct AttitudeSpec {
    pub(crate) inner: CoreSpec<f64>,
}

#[pymethods]
impl AttitudeSpec {
    #[new]
    #[pyo3(signature = (bandwidth=None, damping=None, integral_rate=None))]
    fn new(
        bandwidth: Option<&Bound<'_, PyAny>>,
        damping: Option<&Bound<'_, PyAny>>,
        integral_rate: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let p = CoreSpec::<f64>::default();
        let inner = CoreSpec {
            bandwidth: or(bandwidth, p.bandwidth, |o| {
                vec3_or_scalar(o, "attitude_spec.bandwidth")
            })?,
            damping: or(damping, p.damping, |o| {
                vec3_or_scalar(o, "attitude_spec.damping")
            })?,
            integral_rate: or(integral_rate, p.integral_rate, |o| {
                real(o, "attitude_spec.integral_rate")
            })?,
        };
        inner.validate().map_err(design)?;
        Ok(Self { inner })
    }
    /// Natural frequency per axis [rad/s], each > 0 (an upper bound: the rotors' authority may
    /// lower it).
    #[getter]
    fn bandwidth<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.bandwidth.as_slice())
    }
    /// Damping ratio per axis, each > 0.
    #[getter]
    fn damping<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.damping.as_slice())
    }
    /// `Ki / Kp` [1/s], >= 0.
    #[getter]
    fn integral_rate(&self) -> f64 {
        self.inner.integral_rate
    }
    /// The fields as a dict, in constructor order.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("bandwidth", self.bandwidth(py))?;
        d.set_item("damping", self.damping(py))?;
        d.set_item("integral_rate", self.inner.integral_rate)?;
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
            "AttitudeSpec",
        )
    }
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        reduce(slf.as_any(), slf.get().to_dict(slf.py())?)
    }
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        repr_of("AttitudeSpec", &self.to_dict(py)?)
    }
}

/// The attitude PID of Section 4.1: gains, anti-windup bound on `|Ki int e|` [N m] per axis
/// (default (0.1, 0.1, 0.02)), and what the derivative differentiates: `"on_error"` (default,
/// the paper's `Kd de/dt`) or `"on_measurement"` (`-Kd` times the measured rate: no kick when
/// the reference jumps).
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

    /// Table 1 gains, derivative on the error, integral limit (0.1, 0.1, 0.02) N m.
    #[staticmethod]
    fn paper() -> Self {
        Self {
            inner: CoreAttitude::paper(),
        }
    }

    /// Gains scaled by `vehicle`'s inertia from `spec` (default `AttitudeSpec()`), for thrust up
    /// to `max_thrust` [N] (default `Limits.for_vehicle(vehicle).max_thrust`); derivative on
    /// measurement. Raises `InfeasibleError` when the rotors cannot give the loop 10 rad/s.
    #[staticmethod]
    #[pyo3(signature = (vehicle, max_thrust=None, spec=None))]
    fn for_vehicle(
        vehicle: &Bound<'_, PyAny>,
        max_thrust: Option<&Bound<'_, PyAny>>,
        spec: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let v = expect::<Vehicle>(vehicle, "vehicle", "Vehicle")?.inner;
        let max_thrust = or(max_thrust, CoreLimits::for_vehicle(&v).max_thrust, |o| {
            real(o, "max_thrust")
        })?;
        if !(max_thrust.is_finite() && max_thrust > 0.0) {
            return Err(design(DesignError::InvalidParameter {
                name: "max_thrust",
                value: max_thrust,
                valid: "finite and > 0 [N]",
            }));
        }
        let spec = or(spec, CoreSpec::default(), |o| {
            expect::<AttitudeSpec>(o, "spec", "AttitudeSpec").map(|s| s.inner)
        })?;
        let inner = CoreAttitude::for_vehicle(&v, max_thrust, &spec).map_err(design)?;
        Ok(Self { inner })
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
    /// `"on_error"` or `"on_measurement"`.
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
