//! `Vehicle`: mass, inertia and the airframe, flattened into one frozen object. The layout is a
//! preset (`frame="plus"` or `"x"` with `arm_length`) or a custom `rotors` array; a vehicle that
//! came from Rust reports the preset it is exactly, so `to_dict`, `replace` and pickling keep
//! the form it was made in.

use crate::convert::{Conv, Real, V, matrix, real, string, unknown};
use crate::errors::{design, invalid};
use nalgebra::Vector2;
use numpy::PyArray2;
use numpy::ndarray::Array2;
use pyo3::prelude::*;
use pyo3::types::PyString;
use quadctl_core::{Airframe, DesignError, Rotor, Spin, Vehicle as CoreVehicle};

use quadctl_sim::frame_preset::{FRAMES, default_arm, detect, preset};

fn none(py: Python<'_>) -> Bound<'_, PyAny> {
    py.None().into_bound(py)
}

/// The layout's preset name (`"custom"` if none); in `to_dict` None for a custom layout.
struct Frame;
impl Conv<Airframe<f64>> for Frame {
    fn load(_: &Bound<'_, PyAny>, name: &str) -> PyResult<Airframe<f64>> {
        Err(invalid(format!("{name}: is set from the airframe")))
    }
    fn set(o: &Bound<'_, PyAny>, name: &str, a: &mut Airframe<f64>) -> PyResult<()> {
        let s = string(o, name)?;
        if !FRAMES.contains(&s.as_str()) {
            return Err(unknown(
                name,
                "frame",
                &s,
                &FRAMES,
                ", or give rotors= for a custom layout",
            ));
        }
        *a = preset(&s, detect(a).map_or_else(default_arm, |(_, arm)| arm), a);
        Ok(())
    }
    fn show<'py>(py: Python<'py>, a: &Airframe<f64>) -> PyResult<Bound<'py, PyAny>> {
        Ok(PyString::new(py, detect(a).map_or("custom", |(f, _)| f)).into_any())
    }
    fn show_arg<'py>(py: Python<'py>, a: &Airframe<f64>) -> PyResult<Bound<'py, PyAny>> {
        Ok(detect(a).map_or_else(|| none(py), |(f, _)| PyString::new(py, f).into_any()))
    }
}

/// The preset's arm length (the span of a custom layout); in `to_dict` None for a custom one.
struct Arm;
impl Conv<Airframe<f64>> for Arm {
    fn load(o: &Bound<'_, PyAny>, name: &str) -> PyResult<Airframe<f64>> {
        Frame::load(o, name)
    }
    fn set(o: &Bound<'_, PyAny>, name: &str, a: &mut Airframe<f64>) -> PyResult<()> {
        let arm = real(o, name)?;
        if !(arm.is_finite() && arm > 0.0) {
            let valid = "finite and > 0 [m]";
            return Err(design(DesignError::InvalidParameter {
                name: "vehicle.arm_length",
                value: arm,
                valid,
            }));
        }
        *a = preset(detect(a).map_or("plus", |(f, _)| f), arm, a);
        Ok(())
    }
    fn show<'py>(py: Python<'py>, a: &Airframe<f64>) -> PyResult<Bound<'py, PyAny>> {
        Real::show(py, &detect(a).map_or(a.span(), |(_, arm)| arm))
    }
    fn show_arg<'py>(py: Python<'py>, a: &Airframe<f64>) -> PyResult<Bound<'py, PyAny>> {
        detect(a).map_or_else(|| Ok(none(py)), |(_, arm)| Real::show(py, &arm))
    }
}

/// The rotors as a (4, 3) array of `[x, y, spin]` rows; in `to_dict` None for a preset layout.
struct Rotors;
impl Conv<[Rotor<f64>; 4]> for Rotors {
    fn load(o: &Bound<'_, PyAny>, name: &str) -> PyResult<[Rotor<f64>; 4]> {
        let (r, c, data) = matrix(o, name)?;
        if (r, c) != (4, 3) {
            return Err(invalid(format!(
                "{name}: expected shape (4, 3) (one [x, y, spin] row per rotor), got shape ({r}, {c})"
            )));
        }
        let mut rotors = [Rotor {
            position: Vector2::zeros(),
            spin: Spin::Clockwise,
        }; 4];
        for (i, (rotor, row)) in rotors.iter_mut().zip(data.chunks_exact(3)).enumerate() {
            if !(row[0].is_finite() && row[1].is_finite()) {
                return Err(invalid(format!(
                    "{name}[{i}]: position (x, y) must be finite [m], got ({}, {})",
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
                    "{name}[{i}, 2]: spin must be +1 (clockwise seen from above) or -1 \
                     (counter-clockwise), got {}",
                    row[2]
                )));
            };
        }
        Ok(rotors)
    }
    fn show<'py>(py: Python<'py>, r: &[Rotor<f64>; 4]) -> PyResult<Bound<'py, PyAny>> {
        let rows = Array2::from_shape_fn((4, 3), |(i, j)| {
            [r[i].position.x, r[i].position.y, r[i].spin.sign::<f64>()][j]
        });
        Ok(PyArray2::from_owned_array(py, rows).into_any())
    }
    fn show_arg<'py>(py: Python<'py>, r: &[Rotor<f64>; 4]) -> PyResult<Bound<'py, PyAny>> {
        let like = Airframe {
            rotors: *r,
            ..CoreVehicle::<f64>::paper().airframe
        };
        detect(&like).map_or_else(|| Self::show(py, r), |_| Ok(none(py)))
    }
}

/// A custom layout replaces the preset's frame and arm length.
fn not_both(given: &dyn Fn(&str) -> bool) -> PyResult<()> {
    if given("rotors") && (given("frame") || given("arm_length")) {
        return Err(invalid(
            "vehicle.rotors: a custom layout replaces frame and arm_length; give either rotors \
             or frame/arm_length, not both",
        ));
    }
    Ok(())
}

frozen_class! {
    /// Physical parameters of the quadrotor: mass, gravity, inertia, rotor inertia and the
    /// airframe (rotor layout, thrust and drag factors, rotor speed range). `None` means the
    /// paper's value (Section 4.1; mixer constants from Bouabdallah & Siegwart 2007). The
    /// layout is either a preset (`frame="plus"` or `"x"` with `arm_length`) or `rotors`, a
    /// (4, 3) array of `[x, y, spin]` rows (body frame x forward, y left [m]; spin +1
    /// clockwise, -1 counter-clockwise seen from above).
    Vehicle(CoreVehicle<f64>) = CoreVehicle::paper(); prefix "vehicle.";
    check |v: &CoreVehicle<f64>| v.validate().map_err(design);
    before not_both;
    fields {
        /// Mass `m` [kg], > 0.
        mass: Real => mass,
        /// Gravitational acceleration `g` [m/s^2], > 0.
        gravity: Real => gravity,
        /// `(Ixx, Iyy, Izz)` [kg m^2], each > 0.
        inertia: V<3> => inertia,
        /// Rotor inertia `J` [kg m^2], >= 0.
        rotor_inertia: Real => rotor_inertia,
        /// The layout: `"plus"` or `"x"` if the rotors are exactly that preset, else
        /// `"custom"`.
        frame: Frame => airframe,
        /// The span [m]: the distance from the centre of mass to the farthest rotor axis; for
        /// the `plus` and `x` frames the arm length they were made with.
        arm_length: Arm => airframe,
        /// Thrust factor `b` [N s^2], > 0: rotor thrust `b Omega^2`.
        thrust_factor: Real => airframe.thrust_factor,
        /// Drag factor `d` [N m s^2], > 0: rotor reaction torque `d Omega^2`.
        drag_factor: Real => airframe.drag_factor,
        /// Smallest rotor speed [rad/s], in `[0, max_rotor_speed)`.
        min_rotor_speed: Real => airframe.min_rotor_speed,
        /// Largest rotor speed [rad/s], > 0.
        max_rotor_speed: Real => airframe.max_rotor_speed,
        /// The rotors as a (4, 3) array of `[x, y, spin]` rows (positions [m] in the body
        /// frame, spin +1 clockwise, -1 counter-clockwise seen from above), numbered as
        /// `rotor_speed_sq`.
        rotors: Rotors => airframe.rotors,
    }
    presets {
        /// The paper's vehicle (Section 4.1, `+` frame).
        paper,
        /// A Crazyflie 2.x, about 30 g, `x` frame (RotorPy's parameters).
        crazyflie,
        /// The AscTec Hummingbird, 0.5 kg, `x` frame (RotorPy's parameters).
        hummingbird,
        /// The Holybro X500 of PX4's Gazebo simulation, 2 kg, `x` frame.
        x500,
    }
    extra {
        /// The names `Vehicle.preset` accepts, a tuple.
        #[classattr]
        #[allow(non_snake_case)]
        fn PRESETS() -> (&'static str, &'static str, &'static str, &'static str) {
            let [a, b, c, d] = CoreVehicle::<f64>::PRESETS;
            (a, b, c, d)
        }
        /// A preset by name (see `Vehicle.PRESETS`).
        #[staticmethod]
        fn preset(name: &Bound<'_, PyAny>) -> PyResult<Self> {
            let name = string(name, "name")?;
            let all = CoreVehicle::<f64>::PRESETS;
            CoreVehicle::preset(&name)
                .map(|inner| Self { inner })
                .ok_or_else(|| unknown("name", "vehicle preset", &name, &all, ""))
        }
        /// The allocation matrix `E` (4x4): `(u1, u2, u3, u4) = E (Omega_1^2, ...,
        /// Omega_4^2)`; for the `plus` frame this is (52).
        #[getter]
        fn allocation<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
            crate::convert::mat_out(py, &self.inner.airframe.allocation())
        }
        /// Hover thrust `m g` [N].
        fn hover_thrust(&self) -> f64 {
            self.inner.hover_thrust()
        }
        /// The rotors' full collective thrust `4 b Omega_max^2` [N].
        fn max_thrust(&self) -> f64 {
            self.inner.airframe.max_thrust()
        }
    }
}
