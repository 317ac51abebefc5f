//! What a run flies, from Python: `Hover`, `Lemniscate`, `Waypoints`, `SampledTrajectory` (the
//! Rust `quadctl_sim::FlightReference` variants) and the `reference=` argument of `SimConfig`
//! and `simulate` ([`RefArg`]). Validation is the Rust crates'; its errors name the argument
//! (`waypoints.time at index 3 ...`, `sampled.t ...`) and are `InvalidReferenceError`s.

use crate::convert::{Conv, Obj, Real, V, arr1, arr2, column, numpy, rows, type_name};
use crate::errors::{invalid, invalid_type, sim};
use nalgebra::Vector3;
use pyo3::prelude::*;
use pyo3::types::{PyString, PyTuple};
use quadctl_core::reference::Setpoint;
use quadctl_core::{Lemniscate as CoreLemniscate, Waypoint};
use quadctl_sim::{FlightReference, SampledTrajectory as CoreSampled, SimError, WaypointList};

/// A reference's own check, as a `SimError::Reference` (so `InvalidReferenceError`).
fn reference_err(e: quadctl_core::DesignError) -> PyErr {
    sim(SimError::Reference(e))
}

frozen_class! {
    /// Hold `position` [m] (each finite; default `(1, 1, 1)`, the step's target) at `yaw` [rad]
    /// (finite, default 0): zero reference velocity and acceleration. A run flying it starts at
    /// rest at the position unless `initial_state=` says otherwise, for 10 s by default.
    Hover(Setpoint<f64>) = Setpoint::paper_step(); prefix "hover.";
    check |s: &Setpoint<f64>| s.validate().map_err(reference_err);
    fields {
        /// Position held [m].
        position: V<3> => position,
        /// Yaw held [rad].
        yaw: Real => yaw,
    }
    extra {}
}

frozen_class! {
    /// A figure-8 at constant height (Gerono's lemniscate, stretched): `P_d(t) = (cx + a sin wt,
    /// cy + b sin 2wt, cz)`, `w = 2 pi / period`, at constant `yaw`. `center` [m] finite,
    /// `half_length` a [m] and `half_width` b [m] finite and >= 0 (b = a / 2 is Gerono's),
    /// `period` [s] of one lap > 0. Default: the figure-8 scenario's (centre (0, 0, 1), a = 1,
    /// b = 0.5, 8 s, yaw 0). A run flying it lasts two laps by default.
    Lemniscate(CoreLemniscate<f64>) = CoreLemniscate::figure_eight(); prefix "lemniscate.";
    check |l: &CoreLemniscate<f64>| l.validate().map_err(reference_err);
    fields {
        /// Centre [m]; its z is the flight height.
        center: V<3> => center,
        /// Half-length a along x [m].
        half_length: Real => half_length,
        /// Half-width b along y [m].
        half_width: Real => half_width,
        /// Period of one lap [s].
        period: Real => period,
        /// Constant yaw [rad].
        yaw: Real => yaw,
    }
    extra {}
}

/// The getters of a reference made of samples (read-only arrays, in the constructor's order),
/// its `end_time` (the last time [s]), `len`, `__reduce__` (the getters are the constructor's
/// arguments) and `__repr__`.
macro_rules! samples_class {
    (
        $(#[$cm:meta])* $name:ident($core:ty), $s:ident => {
            $($(#[$m:meta])* $f:ident: $arr:ident($get:expr),)+
        }
        new { $($new:tt)* }
    ) => {
        frozen_struct!($(#[$cm])* $name($core));

        #[pymethods]
        impl $name {
            $($(#[$m])* #[getter]
            fn $f<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
                let $s = &self.inner;
                $arr(py, $get)
            })+
            /// The last time [s].
            #[getter]
            fn end_time(&self) -> f64 {
                self.inner.end_time()
            }
            fn __len__(&self) -> usize {
                self.inner.len()
            }
            fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
                let (py, s) = (slf.py(), slf.get());
                (slf.as_any().get_type(), ($(s.$f(py),)+)).into_pyobject(py)
            }
            fn __repr__(&self) -> String {
                let (n, end) = (self.inner.len(), self.inner.end_time());
                format!(concat!(stringify!($name), "(n={}, end_time={})"), n, end)
            }
            $($new)*
        }
    };
}

samples_class! {
    /// A waypoint mission: `position` (N, 3) [m], arrival `time` (N,) [s] strictly increasing, and
    /// `yaw` (N,) [rad] (default zeros), N >= 1. Consecutive waypoints are joined by minimum-jerk
    /// segments (at rest at every waypoint; yaw the shortest way round), any number of waypoints
    /// (the Rust `WaypointList`). Before the first time the first waypoint is held, after the last
    /// the last. A run flying it lasts until the last time + 2 s by default and starts at rest at
    /// the first waypoint. Errors name the entry: `waypoints.time at index 3 = ...: must be ...`.
    Waypoints(WaypointList), w => {
        /// Positions [m], (N, 3).
        position: arr2(w.points().iter().map(|p| p.position.into()).collect()),
        /// Arrival times [s], (N,).
        time: arr1(w.points().iter().map(|p| p.time).collect()),
        /// Yaws [rad], (N,).
        yaw: arr1(w.points().iter().map(|p| p.yaw).collect()),
    }
    new {
        #[new]
        #[pyo3(signature = (position, time, yaw=None))]
        fn new(
            position: &Bound<'_, PyAny>,
            time: &Bound<'_, PyAny>,
            yaw: Option<&Bound<'_, PyAny>>,
        ) -> PyResult<Self> {
            let p = rows::<3>(position, "waypoints.position")?;
            let t = column(time, "waypoints.time")?;
            let y = match yaw.filter(|y| !y.is_none()) {
                Some(y) => column(y, "waypoints.yaw")?,
                None => vec![0.0; p.len()],
            };
            for (name, n) in [("waypoints.time", t.len()), ("waypoints.yaw", y.len())] {
                if n != p.len() {
                    return Err(invalid(format!(
                        "{name}: expected {} entries (one per row of waypoints.position), got {n}",
                        p.len()
                    )));
                }
            }
            let points: Vec<Waypoint<f64>> = p
                .iter()
                .zip(&t)
                .zip(&y)
                .map(|((p, &t), &y)| Waypoint::new(Vector3::from(*p), y, t))
                .collect();
            Ok(Self {
                inner: WaypointList::new(&points).map_err(sim)?,
            })
        }
    }
}

/// `o` unless it is None.
fn given<'a, 'py>(o: Option<&'a Bound<'py, PyAny>>) -> Option<&'a Bound<'py, PyAny>> {
    o.filter(|o| !o.is_none())
}

/// `numpy.gradient(y, t, axis=0)` of `(n, 3)` rows (zeros for one row).
fn gradient(py: Python<'_>, y: &[[f64; 3]], t: &[f64], name: &str) -> PyResult<Vec<[f64; 3]>> {
    if y.len() < 2 {
        return Ok(vec![[0.0; 3]; y.len()]);
    }
    let kw = pyo3::types::PyDict::new(py);
    kw.set_item("axis", 0)?;
    let g = numpy(py)?
        .getattr("gradient")?
        .call((arr2(py, y.to_vec()), arr1(py, t.to_vec())), Some(&kw))?;
    rows::<3>(&g, name)
}

samples_class! {
    /// A sampled trajectory (a planner's output, a recorded flight): times `t` (N,) [s] strictly
    /// increasing, `position` (N, 3) [m], and optionally `velocity` (N, 3) [m/s], `acceleration`
    /// (N, 3) [m/s^2] and `yaw` (N,) [rad], all finite, float64 or any real array-like. Between
    /// samples each axis is the quintic Hermite interpolant through the given position, velocity
    /// and acceleration (the Rust core's `Sampled`); yaw is linear, the shortest way.
    ///
    /// A missing `velocity` is `numpy.gradient(position, t, axis=0)` (second-order central
    /// differences inside, first-order at the ends; zeros for a single sample), a missing
    /// `acceleration` the same gradient of the velocity, a missing `yaw` zeros. Errors name the
    /// argument and the entry: `sampled.t at index 2 = 0.5: must be finite and > the previous
    /// time`, `sampled.position: expected shape (N, 3)`, `sampled.velocity (x) at index 4 = nan`.
    SampledTrajectory(CoreSampled), s => {
        /// Sample times [s], (N,).
        t: arr1(s.times().to_vec()),
        /// Positions [m], (N, 3).
        position: arr2(s.position().to_vec()),
        /// Velocities [m/s], (N, 3) (as given or estimated).
        velocity: arr2(s.velocity().to_vec()),
        /// Accelerations [m/s^2], (N, 3) (as given or estimated).
        acceleration: arr2(s.acceleration().to_vec()),
        /// Yaws [rad], (N,).
        yaw: arr1(s.yaw().to_vec()),
    }
    new {
        #[new]
        #[pyo3(signature = (t, position, velocity=None, acceleration=None, yaw=None))]
        fn new(
            py: Python<'_>,
            t: &Bound<'_, PyAny>,
            position: &Bound<'_, PyAny>,
            velocity: Option<&Bound<'_, PyAny>>,
            acceleration: Option<&Bound<'_, PyAny>>,
            yaw: Option<&Bound<'_, PyAny>>,
        ) -> PyResult<Self> {
            let t = column(t, "sampled.t")?;
            let p = rows::<3>(position, "sampled.position")?;
            let v = given(velocity)
                .map(|v| rows::<3>(v, "sampled.velocity"))
                .transpose()?;
            let a = given(acceleration)
                .map(|a| rows::<3>(a, "sampled.acceleration"))
                .transpose()?;
            let y = match given(yaw) {
                Some(y) => column(y, "sampled.yaw")?,
                None => vec![0.0; t.len()],
            };
            // The times, positions and what was given are checked (and named) before any
            // derivative is estimated from them.
            let zeros = vec![[0.0; 3]; t.len()];
            CoreSampled::new(
                &t,
                &p,
                v.as_deref().unwrap_or(&zeros),
                a.as_deref().unwrap_or(&zeros),
                &y,
            )
            .map_err(sim)?;
            let v = match v {
                Some(v) => v,
                None => gradient(py, &p, &t, "sampled.velocity")?,
            };
            let a = match a {
                Some(a) => a,
                None => gradient(py, &v, &t, "sampled.acceleration")?,
            };
            Ok(Self {
                inner: CoreSampled::new(&t, &p, &v, &a, &y).map_err(sim)?,
            })
        }
    }
}

/// The `reference=` argument: a `Hover`, `Lemniscate`, `Waypoints` or `SampledTrajectory`
/// (a scenario name is redirected to `scenario=` by `SimConfig`, see [`crate::sim`]); shown
/// as that object, or None for the scenario's own path.
pub(crate) struct RefArg;
macro_rules! ref_arg {
    ($($class:ident => $variant:ident),+) => {
        // `clone` of the `Copy` references too: one arm for every variant.
        #[allow(clippy::clone_on_copy)]
        impl Conv<FlightReference> for RefArg {
            fn load(o: &Bound<'_, PyAny>, name: &str) -> PyResult<FlightReference> {
                $(if let Ok(r) = o.cast::<$class>() {
                    return Ok(FlightReference::$variant(r.get().inner.clone()));
                })+
                Err(invalid_type(format!(
                    "{name}: expected a scenario name, quadctl.Hover, quadctl.Lemniscate, \
                     quadctl.Waypoints or quadctl.SampledTrajectory, got {}",
                    type_name(o)
                )))
            }
            fn show<'py>(py: Python<'py>, v: &FlightReference) -> PyResult<Bound<'py, PyAny>> {
                Ok(match v {
                    FlightReference::Scenario => py.None().into_bound(py),
                    $(FlightReference::$variant(r) => {
                        Bound::new(py, $class { inner: r.clone() })?.into_any()
                    })+
                })
            }
        }
    };
}
ref_arg!(Hover => Hover, Lemniscate => Lemniscate, Waypoints => Waypoints,
    SampledTrajectory => Sampled);

/// `SimConfig(reference="circle")` is `scenario="circle"` flying the scenario's own path.
pub(crate) fn redirect_scenario_name<'py>(
    key: String,
    v: Bound<'py, PyAny>,
) -> PyResult<Vec<(String, Bound<'py, PyAny>)>> {
    if key == "reference" && v.is_instance_of::<PyString>() {
        let none = v.py().None().into_bound(v.py());
        return Ok(vec![("scenario".to_owned(), v), (key, none)]);
    }
    Ok(vec![(key, v)])
}

/// The `initial_state=` argument: a `quadctl.State` (or None: the reference's start).
pub(crate) struct InitialState;
impl Conv<Option<quadctl_core::State<f64>>> for InitialState {
    fn load(o: &Bound<'_, PyAny>, name: &str) -> PyResult<Option<quadctl_core::State<f64>>> {
        if o.hasattr("__len__")? {
            // A (12,) array, as `State.from_array` takes it.
            return crate::controller::state_arg(o, name).map(Some);
        }
        Obj::<crate::controller::State>::load(o, name).map(Some)
    }
    fn show<'py>(
        py: Python<'py>,
        v: &Option<quadctl_core::State<f64>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        match v {
            None => Ok(py.None().into_bound(py)),
            Some(s) => Obj::<crate::controller::State>::show(py, s),
        }
    }
}
