//! `Vehicle`: mass, inertia and the airframe (rotor layout, thrust and drag factors, rotor speed
//! range), flattened into one frozen object. The layout is a preset (`frame="plus"` or `"x"`
//! with `arm_length`) or a custom `rotors` array; a vehicle that came from Rust reports the preset
//! it is exactly, so `to_dict`, `replace` and pickling keep the form it was made in.

use crate::convert::{arr1, arr2, matrix, real, string};
use crate::design::{mat_out, or, reduce, replace_impl, repr_of, vec3};
use crate::errors::{design, invalid};
use nalgebra::Vector2;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use quadctl_core::{Airframe, DesignError, Rotor, Spin, Vehicle as CoreVehicle};

/// The `+` and `x` presets of [`Airframe`], by the name the Python API spells them.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Frame {
    Plus,
    X,
}

impl Frame {
    const NAMES: &'static str = "\"plus\", \"x\"";

    fn parse(name: &str) -> PyResult<Self> {
        match name {
            "plus" => Ok(Self::Plus),
            "x" => Ok(Self::X),
            _ => Err(invalid(format!(
                "frame: unknown frame {name:?}; valid: {}, or give rotors= for a custom layout",
                Self::NAMES
            ))),
        }
    }

    fn name(self) -> &'static str {
        match self {
            Self::Plus => "plus",
            Self::X => "x",
        }
    }

    /// The preset layout with arm length `arm` and the coefficients of `like`.
    fn airframe(self, arm: f64, like: &Airframe<f64>) -> Airframe<f64> {
        let make = match self {
            Self::Plus => Airframe::<f64>::plus,
            Self::X => Airframe::<f64>::x,
        };
        make(
            arm,
            like.thrust_factor,
            like.drag_factor,
            like.min_rotor_speed,
            like.max_rotor_speed,
        )
    }

    /// The preset and arm length that reproduce `frame` exactly, if there are any. The arm is
    /// recovered from rotor 1: `(0, l)` for `+`, `(a, a)` with `a = l / sqrt 2` for `x`. For `x`
    /// the product rounds, so several arms within a few ulps of `a sqrt 2` give the same layout;
    /// of those the one with the shortest decimal form is taken, which is the one a person typed
    /// (`Vehicle(frame="x", arm_length=0.17).arm_length == 0.17`).
    fn detect(frame: &Airframe<f64>) -> Option<(Self, f64)> {
        let p = frame.rotors[0].position;
        if p.y > 0.0 && Self::Plus.airframe(p.y, frame) == *frame {
            return Some((Self::Plus, p.y));
        }
        let centre = p.x / core::f64::consts::FRAC_1_SQRT_2;
        // For a positive float, adding k to its bits moves it k ulps (no `next_up` at the MSRV).
        let ulps = |k: i64| f64::from_bits(centre.to_bits().wrapping_add_signed(k));
        [0, 1, -1, 2, -2]
            .map(ulps)
            .into_iter()
            .filter(|&arm| centre > 0.0 && arm > 0.0 && Self::X.airframe(arm, frame) == *frame)
            .min_by_key(|arm| format!("{arm:?}").len())
            .map(|arm| (Self::X, arm))
    }
}

/// `rotors` as a (4, 3) array of `[x, y, spin]` rows, spin `+1` (clockwise seen from above) or
/// `-1` (counter-clockwise).
fn rotors_arg(obj: &Bound<'_, PyAny>) -> PyResult<[Rotor<f64>; 4]> {
    let m = matrix(obj, "vehicle.rotors")?;
    if m.rows != 4 || m.cols != 3 {
        return Err(invalid(format!(
            "vehicle.rotors: expected shape (4, 3) (one [x, y, spin] row per rotor), got shape ({}, {})",
            m.rows, m.cols
        )));
    }
    let mut rotors = [Rotor {
        position: Vector2::zeros(),
        spin: Spin::Clockwise,
    }; 4];
    for (i, (rotor, row)) in rotors.iter_mut().zip(m.data.chunks_exact(3)).enumerate() {
        if !(row[0].is_finite() && row[1].is_finite()) {
            return Err(invalid(format!(
                "vehicle.rotors[{i}]: position (x, y) must be finite [m], got ({}, {})",
                row[0], row[1]
            )));
        }
        rotor.position = Vector2::new(row[0], row[1]);
        rotor.spin = if row[2] == 1.0 {
            Spin::Clockwise
        } else if row[2] == -1.0 {
            Spin::CounterClockwise
        } else {
            return Err(invalid(format!(
                "vehicle.rotors[{i}, 2]: spin must be +1 (clockwise seen from above) or -1 \
                 (counter-clockwise), got {}",
                row[2]
            )));
        };
    }
    Ok(rotors)
}

/// Physical parameters of the quadrotor: mass, gravity, inertia, rotor inertia and the airframe
/// (rotor layout, thrust and drag factors, rotor speed range). `None` means the paper's value
/// (Section 4.1; mixer constants from Bouabdallah & Siegwart 2007). The layout is either a preset
/// (`frame="plus"` or `"x"` with `arm_length`) or `rotors`, a (4, 3) array of `[x, y, spin]`
/// rows (body frame x forward, y left [m]; spin +1 clockwise, -1 counter-clockwise seen from
/// above).
#[pyclass(module = "quadctl._core", frozen, eq, from_py_object)]
#[derive(Clone, PartialEq)]
pub(crate) struct Vehicle {
    pub(crate) inner: CoreVehicle<f64>,
}

fn from_core(inner: CoreVehicle<f64>) -> Vehicle {
    Vehicle { inner }
}

#[pymethods]
impl Vehicle {
    #[new]
    #[pyo3(signature = (mass=None, gravity=None, inertia=None, rotor_inertia=None, frame=None,
        arm_length=None, thrust_factor=None, drag_factor=None, min_rotor_speed=None,
        max_rotor_speed=None, rotors=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        mass: Option<&Bound<'_, PyAny>>,
        gravity: Option<&Bound<'_, PyAny>>,
        inertia: Option<&Bound<'_, PyAny>>,
        rotor_inertia: Option<&Bound<'_, PyAny>>,
        frame: Option<&Bound<'_, PyAny>>,
        arm_length: Option<&Bound<'_, PyAny>>,
        thrust_factor: Option<&Bound<'_, PyAny>>,
        drag_factor: Option<&Bound<'_, PyAny>>,
        min_rotor_speed: Option<&Bound<'_, PyAny>>,
        max_rotor_speed: Option<&Bound<'_, PyAny>>,
        rotors: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let p = CoreVehicle::<f64>::paper();
        let pa = &p.airframe;
        let mut airframe = Airframe {
            thrust_factor: or(thrust_factor, pa.thrust_factor, |o| {
                real(o, "vehicle.thrust_factor")
            })?,
            drag_factor: or(drag_factor, pa.drag_factor, |o| {
                real(o, "vehicle.drag_factor")
            })?,
            min_rotor_speed: or(min_rotor_speed, pa.min_rotor_speed, |o| {
                real(o, "vehicle.min_rotor_speed")
            })?,
            max_rotor_speed: or(max_rotor_speed, pa.max_rotor_speed, |o| {
                real(o, "vehicle.max_rotor_speed")
            })?,
            ..*pa
        };
        let given = |o: Option<&Bound<'_, PyAny>>| o.is_some_and(|o| !o.is_none());
        if given(rotors) {
            if given(frame) || given(arm_length) {
                return Err(invalid(
                    "vehicle.rotors: a custom layout replaces frame and arm_length; give either \
                     rotors or frame/arm_length, not both",
                ));
            }
            if let Some(r) = rotors {
                airframe.rotors = rotors_arg(r)?;
            }
        } else {
            let kind = or(frame, Frame::Plus, |o| {
                Frame::parse(&string(o, "vehicle.frame")?)
            })?;
            let arm = or(arm_length, 0.23, |o| real(o, "vehicle.arm_length"))?;
            if !(arm.is_finite() && arm > 0.0) {
                return Err(design(DesignError::InvalidParameter {
                    name: "vehicle.arm_length",
                    value: arm,
                    valid: "finite and > 0 [m]",
                }));
            }
            airframe = kind.airframe(arm, &airframe);
        }
        let inner = CoreVehicle {
            mass: or(mass, p.mass, |o| real(o, "vehicle.mass"))?,
            gravity: or(gravity, p.gravity, |o| real(o, "vehicle.gravity"))?,
            inertia: or(inertia, p.inertia, |o| vec3(o, "vehicle.inertia"))?,
            rotor_inertia: or(rotor_inertia, p.rotor_inertia, |o| {
                real(o, "vehicle.rotor_inertia")
            })?,
            airframe,
        };
        inner.validate().map_err(design)?;
        Ok(Self { inner })
    }

    /// The names `Vehicle.preset` accepts, a tuple.
    #[classattr]
    #[allow(non_snake_case)]
    fn PRESETS() -> (&'static str, &'static str, &'static str, &'static str) {
        let [a, b, c, d] = CoreVehicle::<f64>::PRESETS;
        (a, b, c, d)
    }

    /// The paper's vehicle (Section 4.1, `+` frame).
    #[staticmethod]
    fn paper() -> Self {
        from_core(CoreVehicle::paper())
    }
    /// A Crazyflie 2.x, about 30 g, `x` frame (RotorPy's parameters).
    #[staticmethod]
    fn crazyflie() -> Self {
        from_core(CoreVehicle::crazyflie())
    }
    /// The AscTec Hummingbird, 0.5 kg, `x` frame (RotorPy's parameters).
    #[staticmethod]
    fn hummingbird() -> Self {
        from_core(CoreVehicle::hummingbird())
    }
    /// The Holybro X500 of PX4's Gazebo simulation, 2 kg, `x` frame.
    #[staticmethod]
    fn x500() -> Self {
        from_core(CoreVehicle::x500())
    }
    /// A preset by name (see `Vehicle.PRESETS`).
    #[staticmethod]
    fn preset(name: &Bound<'_, PyAny>) -> PyResult<Self> {
        let name = string(name, "name")?;
        CoreVehicle::preset(&name).map(from_core).ok_or_else(|| {
            invalid(format!(
                "name: unknown vehicle preset {name:?}; valid: {}",
                CoreVehicle::<f64>::PRESETS
                    .map(|n| format!("{n:?}"))
                    .join(", ")
            ))
        })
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
    /// The layout: `"plus"` or `"x"` if the rotors are exactly that preset, else `"custom"`.
    #[getter]
    fn frame(&self) -> &'static str {
        Frame::detect(&self.inner.airframe).map_or("custom", |(f, _)| f.name())
    }
    /// The span [m]: the distance from the centre of mass to the farthest rotor axis; for the
    /// `plus` and `x` frames the arm length they were made with.
    #[getter]
    fn arm_length(&self) -> f64 {
        Frame::detect(&self.inner.airframe).map_or(self.inner.airframe.span(), |(_, arm)| arm)
    }
    /// Thrust factor `b` [N s^2], > 0: rotor thrust `b Omega^2`.
    #[getter]
    fn thrust_factor(&self) -> f64 {
        self.inner.airframe.thrust_factor
    }
    /// Drag factor `d` [N m s^2], > 0: rotor reaction torque `d Omega^2`.
    #[getter]
    fn drag_factor(&self) -> f64 {
        self.inner.airframe.drag_factor
    }
    /// Smallest rotor speed [rad/s], in `[0, max_rotor_speed)`.
    #[getter]
    fn min_rotor_speed(&self) -> f64 {
        self.inner.airframe.min_rotor_speed
    }
    /// Largest rotor speed [rad/s], > 0.
    #[getter]
    fn max_rotor_speed(&self) -> f64 {
        self.inner.airframe.max_rotor_speed
    }
    /// The rotors as a (4, 3) array of `[x, y, spin]` rows (positions [m] in the body frame,
    /// spin +1 clockwise, -1 counter-clockwise seen from above), numbered as `rotor_speed_sq`.
    #[getter]
    fn rotors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let mut data = Vec::with_capacity(12);
        for r in &self.inner.airframe.rotors {
            data.extend_from_slice(&[r.position.x, r.position.y, r.spin.sign::<f64>()]);
        }
        arr2(py, 4, 3, data)
    }
    /// The allocation matrix `E` (4x4): `(u1, u2, u3, u4) = E (Omega_1^2, ..., Omega_4^2)`;
    /// for the `plus` frame this is (52).
    #[getter]
    fn allocation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        mat_out(py, &self.inner.airframe.allocation())
    }
    /// Hover thrust `m g` [N].
    fn hover_thrust(&self) -> f64 {
        self.inner.hover_thrust()
    }
    /// The rotors' full collective thrust `4 b Omega_max^2` [N].
    fn max_thrust(&self) -> f64 {
        self.inner.airframe.max_thrust()
    }

    /// The fields as a dict, in constructor order: a preset layout as `frame` and `arm_length`
    /// (`rotors` None), any other as `rotors` (`frame`, `arm_length` None).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let a = &self.inner.airframe;
        let layout = Frame::detect(a);
        let d = PyDict::new(py);
        d.set_item("mass", self.inner.mass)?;
        d.set_item("gravity", self.inner.gravity)?;
        d.set_item("inertia", self.inertia(py))?;
        d.set_item("rotor_inertia", self.inner.rotor_inertia)?;
        d.set_item("frame", layout.map(|(f, _)| f.name()))?;
        d.set_item("arm_length", layout.map(|(_, arm)| arm))?;
        d.set_item("thrust_factor", a.thrust_factor)?;
        d.set_item("drag_factor", a.drag_factor)?;
        d.set_item("min_rotor_speed", a.min_rotor_speed)?;
        d.set_item("max_rotor_speed", a.max_rotor_speed)?;
        match layout {
            Some(_) => d.set_item("rotors", py.None())?,
            None => d.set_item("rotors", self.rotors(py)?)?,
        }
        Ok(d)
    }

    /// A copy with some fields changed (validated again). Giving `rotors` drops the preset
    /// layout; giving `frame` or `arm_length` drops a custom one (the other of the pair is kept,
    /// or takes its default).
    #[pyo3(signature = (**changes))]
    fn replace<'py>(
        slf: &Bound<'py, Self>,
        changes: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let py = slf.py();
        let current = slf.get().to_dict(py)?;
        if let Some(ch) = changes {
            let has =
                |k: &str| -> PyResult<bool> { Ok(ch.get_item(k)?.is_some_and(|v| !v.is_none())) };
            if has("rotors")? {
                current.set_item("frame", py.None())?;
                current.set_item("arm_length", py.None())?;
            } else if has("frame")? || has("arm_length")? {
                current.set_item("rotors", py.None())?;
            }
        }
        replace_impl(slf.get_type().as_any(), current, changes, "Vehicle")
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        reduce(slf.as_any(), slf.get().to_dict(slf.py())?)
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        repr_of("Vehicle", &self.to_dict(py)?)
    }
}
