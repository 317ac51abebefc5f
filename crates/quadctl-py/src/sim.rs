//! The simulator: `Wind`, `SensorNoise`, `Mismatch`, `SimConfig`, `simulate`, `compare`,
//! `monte_carlo`, and their results. Runs release the GIL; trajectories come back as numpy
//! arrays built from the Rust trace's `Vec`s in one copy each.

use crate::controller::{Controller, build_core, law_kind};
use crate::convert::{arr2, boolean, is_number, real, string, vector};
use crate::design::{AttitudePidConfig, Design};
use crate::errors::{invalid, invalid_type, sim};
use crate::events::{applied_dict, events_arg, events_list};
use numpy::prelude::*;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString, PyTuple};
use quadctl_core::{LawKind, PdGains as CorePdGains};
use quadctl_sim::config::{MAX_CONTROL_PERIOD, MAX_DT, MAX_DURATION, MIN_DT};
use quadctl_sim::events::AppliedEvent;
use quadctl_sim::mcap_sink::McapSink;
use quadctl_sim::{
    Events, IntegratorKind, McConfig, McOutcome, McSummary, Metrics, Mismatch as CoreMismatch,
    ModelKind, NullSink, Options, Percentiles, Scenario, SensorNoise as CoreNoise,
    SimConfig as CoreConfig, SimError, SimResult as CoreResult, Sink, Trace, Wind as CoreWind,
};

fn opt<'a, 'py>(obj: Option<&'a Bound<'py, PyAny>>) -> Option<&'a Bound<'py, PyAny>> {
    obj.filter(|o| !o.is_none())
}

fn or<T>(
    obj: Option<&Bound<'_, PyAny>>,
    default: T,
    f: impl FnOnce(&Bound<'_, PyAny>) -> PyResult<T>,
) -> PyResult<T> {
    match opt(obj) {
        Some(o) => f(o),
        None => Ok(default),
    }
}

fn arr3_or_scalar(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; 3]> {
    if is_number(obj)? {
        let x = real(obj, name)?;
        return Ok([x; 3]);
    }
    vector::<3>(obj, name)
}

fn u64_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<u64> {
    if obj.is_instance_of::<pyo3::types::PyBool>() || !is_number(obj)? {
        return Err(invalid_type(format!(
            "{name}: expected an int in [0, 2**64 - 1]"
        )));
    }
    let index = obj.call_method0("__index__").map_err(|_| {
        invalid_type(format!(
            "{name}: expected an int in [0, 2**64 - 1], got a non-integer"
        ))
    })?;
    index.extract::<u64>().map_err(|_| {
        invalid(format!(
            "{name} = {index}: must be an int in [0, 2**64 - 1]"
        ))
    })
}

fn usize_arg(obj: &Bound<'_, PyAny>, name: &str, max: usize) -> PyResult<usize> {
    let v = u64_arg(obj, name).map_err(|e| {
        Python::attach(|py| {
            if e.is_instance_of::<pyo3::exceptions::PyTypeError>(py) {
                e
            } else {
                invalid(format!("{name}: must be an int in [1, {max}]"))
            }
        })
    })?;
    if v == 0 || v > max as u64 {
        return Err(invalid(format!(
            "{name} = {v}: must be an int in [1, {max}]"
        )));
    }
    Ok(v as usize)
}

fn scenario_kind(name: &str, arg: &str) -> PyResult<Scenario> {
    Scenario::from_name(name).ok_or_else(|| {
        invalid(format!(
            "{arg}: unknown scenario {name:?}; valid: \"step\", \"circle\", \"figure8\", \"mission\""
        ))
    })
}

fn model_kind(name: &str) -> PyResult<ModelKind> {
    ModelKind::from_name(name).ok_or_else(|| {
        invalid(format!(
            "model: unknown model {name:?}; valid: \"paper\", \"rigid\""
        ))
    })
}

fn integrator_kind(name: &str) -> PyResult<IntegratorKind> {
    IntegratorKind::from_name(name).ok_or_else(|| {
        invalid(format!(
            "integrator: unknown integrator {name:?}; valid: \"rk4\", \"euler\""
        ))
    })
}

/// A config object argument: an instance of `T`, or a dict of its constructor arguments.
fn config_arg<'py, T>(obj: &Bound<'py, PyAny>, name: &str, class: &str) -> PyResult<T>
where
    T: pyo3::PyClass<Frozen = pyo3::pyclass::boolean_struct::True> + Sync + Clone,
{
    if let Ok(b) = obj.cast::<T>() {
        return Ok(b.get().clone());
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let ty = obj.py().get_type::<T>();
        let valid = ty.call0()?.call_method0("to_dict")?.cast_into::<PyDict>()?;
        for k in d.keys() {
            if !valid.contains(&k)? {
                let names: Vec<String> = valid.keys().iter().map(|k| k.to_string()).collect();
                return Err(invalid(format!(
                    "{name}: unknown field {}; valid: {}",
                    k.repr()?,
                    names.join(", ")
                )));
            }
        }
        let made = ty.call((), Some(d))?;
        return Ok(made
            .cast::<T>()
            .map_err(|_| invalid_type(format!("{name}: expected a quadctl.{class}")))?
            .get()
            .clone());
    }
    Err(invalid_type(format!(
        "{name}: expected a quadctl.{class} or a dict of its fields, got {}",
        obj.get_type()
            .name()
            .map(|n| n.to_string())
            .unwrap_or_default()
    )))
}

fn reduce_from_dict<'py>(
    slf: &Bound<'py, PyAny>,
    d: Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyTuple>> {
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

fn list3<'py>(py: Python<'py>, v: &[f64; 3]) -> PyResult<Bound<'py, PyList>> {
    PyList::new(py, v.iter())
}

// ---------------------------------------------------------------------------------------------

/// Wind: a constant mean `(wx, wy, wz)` [m/s] (each |.| <= 50) plus Ornstein-Uhlenbeck gusts of
/// stationary standard deviation `gust_std` [m/s] (in [0, 50]) and correlation time
/// `gust_time_constant` [s] (in [0.01, 1000], default 2). Acts through the drag, so a run with
/// wind needs `drag > 0`.
#[pyclass(module = "quadctl._core", frozen, eq, from_py_object)]
#[derive(Clone, PartialEq)]
pub(crate) struct Wind {
    inner: CoreWind,
}

#[pymethods]
impl Wind {
    #[new]
    #[pyo3(signature = (mean=None, gust_std=None, gust_time_constant=None))]
    fn new(
        mean: Option<&Bound<'_, PyAny>>,
        gust_std: Option<&Bound<'_, PyAny>>,
        gust_time_constant: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let d = CoreWind::NONE;
        let inner = CoreWind {
            mean: or(mean, d.mean, |o| vector::<3>(o, "options.wind.mean"))?,
            gust_std: or(gust_std, d.gust_std, |o| real(o, "options.wind.gust_std"))?,
            gust_time_constant: or(gust_time_constant, d.gust_time_constant, |o| {
                real(o, "options.wind.gust_time_constant")
            })?,
        };
        inner.validate().map_err(sim)?;
        Ok(Self { inner })
    }
    /// Mean wind [m/s].
    #[getter]
    fn mean<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.mean)
    }
    /// Gust standard deviation [m/s].
    #[getter]
    fn gust_std(&self) -> f64 {
        self.inner.gust_std
    }
    /// Gust correlation time [s].
    #[getter]
    fn gust_time_constant(&self) -> f64 {
        self.inner.gust_time_constant
    }
    /// The fields as a dict, in constructor order.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("mean", list3(py, &self.inner.mean)?)?;
        d.set_item("gust_std", self.inner.gust_std)?;
        d.set_item("gust_time_constant", self.inner.gust_time_constant)?;
        Ok(d)
    }
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        reduce_from_dict(slf.as_any(), slf.get().to_dict(slf.py())?)
    }
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        repr_of("Wind", &self.to_dict(py)?)
    }
}

/// White Gaussian noise on the measured state, per component and control tick: standard
/// deviations (not variances) of position [m] (in [0, 10]), velocity [m/s] (in [0, 10]),
/// attitude [rad] (in [0, 0.5]) and Euler-angle rate [rad/s] (in [0, 10]). Default 0.
#[pyclass(module = "quadctl._core", frozen, eq, from_py_object)]
#[derive(Clone, PartialEq)]
pub(crate) struct SensorNoise {
    inner: CoreNoise,
}

#[pymethods]
impl SensorNoise {
    #[new]
    #[pyo3(signature = (position_std=None, velocity_std=None, attitude_std=None, rate_std=None))]
    fn new(
        position_std: Option<&Bound<'_, PyAny>>,
        velocity_std: Option<&Bound<'_, PyAny>>,
        attitude_std: Option<&Bound<'_, PyAny>>,
        rate_std: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let inner = CoreNoise {
            position_std: or(position_std, 0.0, |o| real(o, "options.noise.position_std"))?,
            velocity_std: or(velocity_std, 0.0, |o| real(o, "options.noise.velocity_std"))?,
            attitude_std: or(attitude_std, 0.0, |o| real(o, "options.noise.attitude_std"))?,
            rate_std: or(rate_std, 0.0, |o| real(o, "options.noise.rate_std"))?,
        };
        inner.validate().map_err(sim)?;
        Ok(Self { inner })
    }
    /// Position noise std [m].
    #[getter]
    fn position_std(&self) -> f64 {
        self.inner.position_std
    }
    /// Velocity noise std [m/s].
    #[getter]
    fn velocity_std(&self) -> f64 {
        self.inner.velocity_std
    }
    /// Attitude noise std [rad].
    #[getter]
    fn attitude_std(&self) -> f64 {
        self.inner.attitude_std
    }
    /// Euler-angle rate noise std [rad/s].
    #[getter]
    fn rate_std(&self) -> f64 {
        self.inner.rate_std
    }
    /// The fields as a dict, in constructor order.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("position_std", self.inner.position_std)?;
        d.set_item("velocity_std", self.inner.velocity_std)?;
        d.set_item("attitude_std", self.inner.attitude_std)?;
        d.set_item("rate_std", self.inner.rate_std)?;
        Ok(d)
    }
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        reduce_from_dict(slf.as_any(), slf.get().to_dict(slf.py())?)
    }
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        repr_of("SensorNoise", &self.to_dict(py)?)
    }
}

/// Parameter mismatch: plant mass and inertia = the controller's model values times these
/// scales (each in [0.1, 10], default 1). `inertia_scale` is a 3-vector or one number.
#[pyclass(module = "quadctl._core", frozen, eq, from_py_object)]
#[derive(Clone, PartialEq)]
pub(crate) struct Mismatch {
    inner: CoreMismatch,
}

#[pymethods]
impl Mismatch {
    #[new]
    #[pyo3(signature = (mass_scale=None, inertia_scale=None))]
    fn new(
        mass_scale: Option<&Bound<'_, PyAny>>,
        inertia_scale: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let inner = CoreMismatch {
            mass_scale: or(mass_scale, 1.0, |o| real(o, "options.mismatch.mass_scale"))?,
            inertia_scale: or(inertia_scale, [1.0; 3], |o| {
                arr3_or_scalar(o, "options.mismatch.inertia_scale")
            })?,
            ..CoreMismatch::NONE
        };
        inner.validate().map_err(sim)?;
        Ok(Self { inner })
    }
    /// Plant mass / model mass.
    #[getter]
    fn mass_scale(&self) -> f64 {
        self.inner.mass_scale
    }
    /// Plant inertia / model inertia per axis.
    #[getter]
    fn inertia_scale<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.inertia_scale)
    }
    /// The fields as a dict, in constructor order.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("mass_scale", self.inner.mass_scale)?;
        d.set_item("inertia_scale", list3(py, &self.inner.inertia_scale)?)?;
        Ok(d)
    }
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        reduce_from_dict(slf.as_any(), slf.get().to_dict(slf.py())?)
    }
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        repr_of("Mismatch", &self.to_dict(py)?)
    }
}

// ---------------------------------------------------------------------------------------------

/// Everything one run needs (mirrors the Rust `SimConfig`); validated when made, errors name
/// the field and its range. `None` means the Rust default: paper model, RK4, dt = control_period
/// = 1 ms, the scenario's duration (step 10 s, circle 20 s), no drag/wind/noise/mismatch,
/// `Design.paper()`, Table 1 PID, seed 0, no events. `events`: a list of at most 8
/// `quadctl.Event`s, each with `t` in [0, duration].
#[pyclass(module = "quadctl._core", frozen, eq, from_py_object)]
#[derive(Clone, PartialEq)]
pub(crate) struct SimConfig {
    pub(crate) inner: CoreConfig,
}

fn integrator_name(k: IntegratorKind) -> &'static str {
    k.name()
}

#[pymethods]
impl SimConfig {
    #[new]
    #[pyo3(signature = (scenario=None, law=None, model=None, integrator=None, duration=None, dt=None,
        control_period=None, ideal_attitude=None, rotor_time_constant=None, drag=None, wind=None,
        noise=None, mismatch=None, design=None, attitude=None, seed=None, events=None),
        text_signature = "(scenario='step', law='ioc', model='paper', integrator='rk4', duration=None, dt=0.001, control_period=0.001, ideal_attitude=False, rotor_time_constant=0.005, drag=None, wind=None, noise=None, mismatch=None, design=None, attitude=None, seed=0, events=None)")]
    #[allow(clippy::too_many_arguments)]
    fn new(
        scenario: Option<&Bound<'_, PyAny>>,
        law: Option<&Bound<'_, PyAny>>,
        model: Option<&Bound<'_, PyAny>>,
        integrator: Option<&Bound<'_, PyAny>>,
        duration: Option<&Bound<'_, PyAny>>,
        dt: Option<&Bound<'_, PyAny>>,
        control_period: Option<&Bound<'_, PyAny>>,
        ideal_attitude: Option<&Bound<'_, PyAny>>,
        rotor_time_constant: Option<&Bound<'_, PyAny>>,
        drag: Option<&Bound<'_, PyAny>>,
        wind: Option<&Bound<'_, PyAny>>,
        noise: Option<&Bound<'_, PyAny>>,
        mismatch: Option<&Bound<'_, PyAny>>,
        design: Option<&Bound<'_, PyAny>>,
        attitude: Option<&Bound<'_, PyAny>>,
        seed: Option<&Bound<'_, PyAny>>,
        events: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let scenario = or(scenario, Scenario::Step, |o| {
            scenario_kind(&string(o, "scenario")?, "scenario")
        })?;
        let law = or(law, LawKind::InverseOptimal, |o| {
            law_kind(&string(o, "law")?, "law")
        })?;
        let mut c = CoreConfig::paper(scenario, law);
        c.model = or(model, c.model, |o| model_kind(&string(o, "model")?))?;
        c.integrator = or(integrator, c.integrator, |o| {
            integrator_kind(&string(o, "integrator")?)
        })?;
        c.duration = or(duration, c.duration, |o| real(o, "duration"))?;
        c.dt = or(dt, c.dt, |o| real(o, "dt"))?;
        c.control_period = or(control_period, c.control_period, |o| {
            real(o, "control_period")
        })?;
        c.ideal_attitude = or(ideal_attitude, c.ideal_attitude, |o| {
            boolean(o, "ideal_attitude")
        })?;
        c.rotor_time_constant = or(rotor_time_constant, c.rotor_time_constant, |o| {
            real(o, "rotor_time_constant")
        })?;
        c.options = Options {
            drag: or(drag, c.options.drag, |o| arr3_or_scalar(o, "options.drag"))?,
            wind: or(wind, c.options.wind, |o| {
                config_arg::<Wind>(o, "wind", "Wind").map(|w| w.inner)
            })?,
            noise: or(noise, c.options.noise, |o| {
                config_arg::<SensorNoise>(o, "noise", "SensorNoise").map(|w| w.inner)
            })?,
            mismatch: or(mismatch, c.options.mismatch, |o| {
                config_arg::<Mismatch>(o, "mismatch", "Mismatch").map(|w| w.inner)
            })?,
        };
        c.design = or(design, c.design, |o| {
            config_arg::<Design>(o, "design", "Design").map(|d| d.inner)
        })?;
        c.attitude_pid = or(attitude, c.attitude_pid, |o| {
            config_arg::<AttitudePidConfig>(o, "attitude", "AttitudePidConfig").map(|a| a.inner)
        })?;
        c.seed = or(seed, c.seed, |o| u64_arg(o, "seed"))?;
        c.events = or(events, Events::NONE, events_arg)?;
        c.validate().map_err(sim)?;
        Ok(Self { inner: c })
    }

    /// `"step"` or `"circle"`.
    #[getter]
    fn scenario(&self) -> &'static str {
        self.inner.scenario.name()
    }
    /// `"ioc"`, `"lqr"` or `"pd"`.
    #[getter]
    fn law(&self) -> &'static str {
        self.inner.law.name()
    }
    /// `"paper"` or `"rigid"`.
    #[getter]
    fn model(&self) -> &'static str {
        self.inner.model.name()
    }
    /// `"rk4"` or `"euler"`.
    #[getter]
    fn integrator(&self) -> &'static str {
        integrator_name(self.inner.integrator)
    }
    /// Simulated time [s], in (0, 3600].
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration
    }
    /// Integration step [s], in [1e-6, 0.01].
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.dt
    }
    /// Control period [s], a multiple of dt in [dt, 0.1].
    #[getter]
    fn control_period(&self) -> f64 {
        self.inner.control_period
    }
    /// Ideal-attitude mode (Assumption 3).
    #[getter]
    fn ideal_attitude(&self) -> bool {
        self.inner.ideal_attitude
    }
    /// Rotor time constant of the rigid model [s].
    #[getter]
    fn rotor_time_constant(&self) -> f64 {
        self.inner.rotor_time_constant
    }
    /// Linear drag per earth axis [N s/m].
    #[getter]
    fn drag<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.options.drag)
    }
    /// Wind.
    #[getter]
    fn wind(&self) -> Wind {
        Wind {
            inner: self.inner.options.wind,
        }
    }
    /// Sensor noise.
    #[getter]
    fn noise(&self) -> SensorNoise {
        SensorNoise {
            inner: self.inner.options.noise,
        }
    }
    /// Parameter mismatch.
    #[getter]
    fn mismatch(&self) -> Mismatch {
        Mismatch {
            inner: self.inner.options.mismatch,
        }
    }
    /// The controller's design.
    #[getter]
    fn design(&self) -> Design {
        Design {
            inner: self.inner.design,
        }
    }
    /// The attitude PID.
    #[getter]
    fn attitude(&self) -> AttitudePidConfig {
        AttitudePidConfig {
            inner: self.inner.attitude_pid,
        }
    }
    /// Seed of every random draw of the run.
    #[getter]
    fn seed(&self) -> u64 {
        self.inner.seed
    }
    /// Number of control periods N (the trace has N + 1 samples).
    #[getter]
    fn ticks(&self) -> usize {
        self.inner.ticks()
    }
    /// The timed events, as given (a list of `Event`).
    #[getter]
    fn events<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        events_list(py, &self.inner.events)
    }

    /// The fields as a dict, in constructor order.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("scenario", self.scenario())?;
        d.set_item("law", self.law())?;
        d.set_item("model", self.model())?;
        d.set_item("integrator", self.integrator())?;
        d.set_item("duration", self.inner.duration)?;
        d.set_item("dt", self.inner.dt)?;
        d.set_item("control_period", self.inner.control_period)?;
        d.set_item("ideal_attitude", self.inner.ideal_attitude)?;
        d.set_item("rotor_time_constant", self.inner.rotor_time_constant)?;
        d.set_item("drag", list3(py, &self.inner.options.drag)?)?;
        d.set_item("wind", self.wind())?;
        d.set_item("noise", self.noise())?;
        d.set_item("mismatch", self.mismatch())?;
        d.set_item("design", self.design())?;
        d.set_item("attitude", self.attitude())?;
        d.set_item("seed", self.inner.seed)?;
        d.set_item("events", self.events(py)?)?;
        Ok(d)
    }
    /// A copy with some fields changed (validated again).
    #[pyo3(signature = (**changes))]
    fn replace<'py>(
        slf: &Bound<'py, Self>,
        changes: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let current = slf.get().to_dict(slf.py())?;
        if let Some(ch) = changes {
            for (k, v) in ch.iter() {
                if !current.contains(&k)? {
                    let names: Vec<String> = current.keys().iter().map(|k| k.to_string()).collect();
                    return Err(invalid(format!(
                        "SimConfig.replace: unknown field {k}; valid: {}",
                        names.join(", ")
                    )));
                }
                current.set_item(k, v)?;
            }
        }
        slf.get_type().call((), Some(&current))
    }
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        reduce_from_dict(slf.as_any(), slf.get().to_dict(slf.py())?)
    }
    fn __repr__(&self) -> String {
        format!(
            "SimConfig(scenario={:?}, law={:?}, model={:?}, duration={}, dt={}, control_period={}, seed={})",
            self.scenario(),
            self.law(),
            self.model(),
            self.inner.duration,
            self.inner.dt,
            self.inner.control_period,
            self.inner.seed
        )
    }
}

// ---------------------------------------------------------------------------------------------

/// Runs `config` (with custom PD gains if given) into `sink`.
fn run<S: Sink + ?Sized>(
    config: &CoreConfig,
    pd: Option<&CorePdGains<f64>>,
    sink: &mut S,
) -> Result<CoreResult, SimError> {
    match pd {
        None => quadctl_sim::simulate(config, sink),
        Some(pd) => {
            config.validate()?;
            let ctl = build_core(config.law, &config.design, &config.attitude_pid, Some(pd))?;
            let trace = quadctl_sim::run_controller(config, ctl, sink)?;
            let metrics = Metrics::from_trace(&trace, &config.design.q_z, &config.design.q_p);
            Ok(CoreResult {
                config: config.clone(),
                trace,
                metrics,
                events: quadctl_sim::events::schedule(config),
            })
        }
    }
}

/// The Rust `Metrics` as a dict with the same names (arrays as lists, `None` where undefined).
pub(crate) fn metrics_dict<'py>(py: Python<'py>, m: &Metrics) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("rmse", list3(py, &m.rmse)?)?;
    d.set_item("rmse_3d", m.rmse_3d)?;
    d.set_item("max_error", m.max_error)?;
    d.set_item("final_error", m.final_error)?;
    d.set_item("settling_time", m.settling_time)?;
    d.set_item(
        "settling_time_axis",
        PyList::new(py, m.settling_time_axis.iter())?,
    )?;
    d.set_item("overshoot", PyList::new(py, m.overshoot.iter())?)?;
    d.set_item("max_tilt", m.max_tilt)?;
    d.set_item("time_saturated", m.time_saturated)?;
    d.set_item("time_rotor_saturated", m.time_rotor_saturated)?;
    d.set_item("thrust_effort", m.thrust_effort)?;
    d.set_item("torque_effort", m.torque_effort)?;
    d.set_item("cost_z", m.cost_z)?;
    d.set_item("cost_p", m.cost_p)?;
    d.set_item("lyapunov_z0", m.lyapunov_z0)?;
    d.set_item("lyapunov_p0", m.lyapunov_p0)?;
    d.set_item("lyapunov_z_final", m.lyapunov_z_final)?;
    d.set_item("lyapunov_p_final", m.lyapunov_p_final)?;
    d.set_item("final_thrust", m.final_thrust)?;
    Ok(d)
}

/// Names and widths of the trace arrays, in `SimResult` order.
const FIELDS: [(&str, usize); 21] = [
    ("t", 1),
    ("position", 3),
    ("velocity", 3),
    ("attitude", 3),
    ("attitude_rate", 3),
    ("position_ref", 3),
    ("velocity_ref", 3),
    ("attitude_ref", 3),
    ("thrust", 1),
    ("torque", 3),
    ("rotor_speed", 4),
    ("chi_z", 2),
    ("chi_p", 4),
    ("integral", 3),
    ("lyapunov_z", 1),
    ("lyapunov_p", 1),
    ("v1", 1),
    ("gamma_alt", 1),
    ("u_p", 2),
    ("gamma_pos", 1),
    ("flags", 1),
];

fn flat<const N: usize>(v: &[[f64; N]]) -> Vec<f64> {
    v.iter().flat_map(|r| r.iter().copied()).collect()
}

fn col1<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyAny> {
    let a = PyArray1::from_slice(py, v);
    let _ = a.readwrite().make_nonwriteable();
    a.into_any()
}

fn colk<'py, const N: usize>(py: Python<'py>, v: &[[f64; N]]) -> PyResult<Bound<'py, PyAny>> {
    let a = arr2(py, v.len(), N, flat(v))?;
    let _ = a.readwrite().make_nonwriteable();
    Ok(a.into_any())
}

/// The trace as read-only numpy arrays keyed by field name.
fn trace_arrays<'py>(py: Python<'py>, tr: &Trace) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("t", col1(py, &tr.t))?;
    d.set_item("position", colk(py, &tr.position)?)?;
    d.set_item("velocity", colk(py, &tr.velocity)?)?;
    d.set_item("attitude", colk(py, &tr.attitude)?)?;
    d.set_item("attitude_rate", colk(py, &tr.attitude_rate)?)?;
    d.set_item("position_ref", colk(py, &tr.position_ref)?)?;
    d.set_item("velocity_ref", colk(py, &tr.velocity_ref)?)?;
    d.set_item("attitude_ref", colk(py, &tr.attitude_ref)?)?;
    d.set_item("thrust", col1(py, &tr.thrust))?;
    d.set_item("torque", colk(py, &tr.torque)?)?;
    d.set_item("rotor_speed", colk(py, &tr.rotor_speed)?)?;
    d.set_item("chi_z", colk(py, &tr.chi_z)?)?;
    d.set_item("chi_p", colk(py, &tr.chi_p)?)?;
    d.set_item("integral", colk(py, &tr.integral)?)?;
    d.set_item("lyapunov_z", col1(py, &tr.lyapunov_z))?;
    d.set_item("lyapunov_p", col1(py, &tr.lyapunov_p))?;
    d.set_item("v1", col1(py, &tr.v1))?;
    d.set_item("gamma_alt", col1(py, &tr.gamma_alt))?;
    d.set_item("u_p", colk(py, &tr.u_p)?)?;
    d.set_item("gamma_pos", col1(py, &tr.gamma_pos))?;
    let flags = PyArray1::from_slice(py, &tr.flags);
    let _ = flags.readwrite().make_nonwriteable();
    d.set_item("flags", flags)?;
    Ok(d)
}

/// One finished run: numpy arrays, one sample per control tick `t_k = k T_c` (N + 1 samples),
/// the metrics (a dict with the Rust names) and the configuration. The arrays are read-only.
#[pyclass(module = "quadctl._core", frozen)]
pub(crate) struct SimResult {
    config: CoreConfig,
    pd: Option<CorePdGains<f64>>,
    metrics: Metrics,
    events: Vec<AppliedEvent>,
    arrays: Py<PyDict>,
    len: usize,
}

impl SimResult {
    fn from_core(py: Python<'_>, r: CoreResult, pd: Option<CorePdGains<f64>>) -> PyResult<Self> {
        let arrays = trace_arrays(py, &r.trace)?.unbind();
        Ok(Self {
            config: r.config,
            pd,
            metrics: r.metrics,
            events: r.events,
            len: r.trace.len(),
            arrays,
        })
    }

    fn get<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        self.arrays
            .bind(py)
            .get_item(name)?
            .ok_or_else(|| invalid(format!("no array {name}")))
    }
}

/// Rebuilds a `Trace` from arrays (for unpickling); every array must have `n` rows.
fn trace_from_arrays(d: &Bound<'_, PyDict>) -> PyResult<Trace> {
    fn col(d: &Bound<'_, PyDict>, name: &str) -> PyResult<Vec<f64>> {
        let a = d
            .get_item(name)?
            .ok_or_else(|| invalid(format!("state: missing array {name}")))?;
        let a = a
            .cast_into::<PyArray1<f64>>()
            .map_err(|_| invalid(format!("state: {name} must be a float64 (N,) array")))?;
        Ok(a.readonly().as_array().to_vec())
    }
    fn cols<const N: usize>(d: &Bound<'_, PyDict>, name: &str) -> PyResult<Vec<[f64; N]>> {
        let a = d
            .get_item(name)?
            .ok_or_else(|| invalid(format!("state: missing array {name}")))?;
        let a = a
            .cast_into::<PyArray2<f64>>()
            .map_err(|_| invalid(format!("state: {name} must be a float64 (N, {N}) array")))?;
        let ro = a.readonly();
        let v = ro.as_array();
        if v.ncols() != N {
            return Err(invalid(format!("state: {name} must have {N} columns")));
        }
        Ok(v.rows()
            .into_iter()
            .map(|r| {
                let mut out = [0.0; N];
                for (o, x) in out.iter_mut().zip(r.iter()) {
                    *o = *x;
                }
                out
            })
            .collect())
    }
    let flags = d
        .get_item("flags")?
        .ok_or_else(|| invalid("state: missing array flags"))?;
    let flags = flags
        .cast_into::<PyArray1<u32>>()
        .map_err(|_| invalid("state: flags must be a uint32 array"))?;
    let tr = Trace {
        t: col(d, "t")?,
        position: cols(d, "position")?,
        velocity: cols(d, "velocity")?,
        attitude: cols(d, "attitude")?,
        attitude_rate: cols(d, "attitude_rate")?,
        position_ref: cols(d, "position_ref")?,
        velocity_ref: cols(d, "velocity_ref")?,
        attitude_ref: cols(d, "attitude_ref")?,
        thrust: col(d, "thrust")?,
        torque: cols(d, "torque")?,
        rotor_speed: cols(d, "rotor_speed")?,
        chi_z: cols(d, "chi_z")?,
        chi_p: cols(d, "chi_p")?,
        integral: cols(d, "integral")?,
        lyapunov_z: col(d, "lyapunov_z")?,
        lyapunov_p: col(d, "lyapunov_p")?,
        v1: col(d, "v1")?,
        gamma_alt: col(d, "gamma_alt")?,
        u_p: cols(d, "u_p")?,
        gamma_pos: col(d, "gamma_pos")?,
        flags: flags.readonly().as_array().to_vec(),
    };
    let n = tr.t.len();
    let lens = [
        tr.position.len(),
        tr.velocity.len(),
        tr.attitude.len(),
        tr.attitude_rate.len(),
        tr.position_ref.len(),
        tr.velocity_ref.len(),
        tr.attitude_ref.len(),
        tr.thrust.len(),
        tr.torque.len(),
        tr.rotor_speed.len(),
        tr.chi_z.len(),
        tr.chi_p.len(),
        tr.integral.len(),
        tr.lyapunov_z.len(),
        tr.lyapunov_p.len(),
        tr.v1.len(),
        tr.gamma_alt.len(),
        tr.u_p.len(),
        tr.gamma_pos.len(),
        tr.flags.len(),
    ];
    if lens.iter().any(|&l| l != n) {
        return Err(invalid(
            "state: every array must have the same number of rows",
        ));
    }
    Ok(tr)
}

/// Unpickles a `SimResult` (private: used by `SimResult.__reduce__`). The metrics are
/// recomputed from the arrays, which gives the same numbers.
#[pyfunction]
#[pyo3(signature = (config, pd, arrays))]
pub(crate) fn _sim_result(
    py: Python<'_>,
    config: &Bound<'_, PyAny>,
    pd: &Bound<'_, PyAny>,
    arrays: &Bound<'_, PyAny>,
) -> PyResult<SimResult> {
    let config = config_arg::<SimConfig>(config, "config", "SimConfig")?.inner;
    let pd = if pd.is_none() {
        None
    } else {
        Some(config_arg::<crate::design::PdGains>(pd, "pd", "PdGains")?.inner)
    };
    let d = arrays
        .cast::<PyDict>()
        .map_err(|_| invalid_type("arrays: expected a dict of arrays"))?;
    let trace = trace_from_arrays(d)?;
    let metrics = Metrics::from_trace(&trace, &config.design.q_z, &config.design.q_p);
    SimResult::from_core(
        py,
        CoreResult {
            events: quadctl_sim::events::schedule(&config),
            config,
            trace,
            metrics,
        },
        pd,
    )
}

#[pymethods]
impl SimResult {
    /// Time t_k [s], (N,).
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.get(py, "t")?.cast_into::<PyArray1<f64>>()?)
    }
    /// True position (X, Y, Z) [m], (N, 3).
    #[getter]
    fn position<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(self.get(py, "position")?.cast_into::<PyArray2<f64>>()?)
    }
    /// True velocity [m/s], (N, 3).
    #[getter]
    fn velocity<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(self.get(py, "velocity")?.cast_into::<PyArray2<f64>>()?)
    }
    /// True Euler angles (phi, theta, psi) [rad], (N, 3).
    #[getter]
    fn attitude<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(self.get(py, "attitude")?.cast_into::<PyArray2<f64>>()?)
    }
    /// True Euler angle rates [rad/s], (N, 3).
    #[getter]
    fn attitude_rate<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(self
            .get(py, "attitude_rate")?
            .cast_into::<PyArray2<f64>>()?)
    }
    /// Reference position [m], (N, 3).
    #[getter]
    fn position_ref<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(self.get(py, "position_ref")?.cast_into::<PyArray2<f64>>()?)
    }
    /// Reference velocity [m/s], (N, 3).
    #[getter]
    fn velocity_ref<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(self.get(py, "velocity_ref")?.cast_into::<PyArray2<f64>>()?)
    }
    /// Reference attitude (phi_d, theta_d, psi_d) [rad], (N, 3).
    #[getter]
    fn attitude_ref<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(self.get(py, "attitude_ref")?.cast_into::<PyArray2<f64>>()?)
    }
    /// Commanded thrust u1 [N], (N,).
    #[getter]
    fn thrust<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.get(py, "thrust")?.cast_into::<PyArray1<f64>>()?)
    }
    /// Commanded torques (u2, u3, u4) [N m], (N, 3).
    #[getter]
    fn torque<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(self.get(py, "torque")?.cast_into::<PyArray2<f64>>()?)
    }
    /// Rotor speeds Omega_i [rad/s], (N, 4).
    #[getter]
    fn rotor_speed<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(self.get(py, "rotor_speed")?.cast_into::<PyArray2<f64>>()?)
    }
    /// chi_z = [z - z_d, zdot - zdot_d] (14), (N, 2).
    #[getter]
    fn chi_z<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(self.get(py, "chi_z")?.cast_into::<PyArray2<f64>>()?)
    }
    /// chi_p (36), (N, 4).
    #[getter]
    fn chi_p<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(self.get(py, "chi_p")?.cast_into::<PyArray2<f64>>()?)
    }
    /// (int e_x, int e_y, int e_z) [m s] of the integral action (zeros without), (N, 3).
    #[getter]
    fn integral<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(self.get(py, "integral")?.cast_into::<PyArray2<f64>>()?)
    }
    /// V_z = chi_z^T P_z chi_z, (N,).
    #[getter]
    fn lyapunov_z<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.get(py, "lyapunov_z")?.cast_into::<PyArray1<f64>>()?)
    }
    /// V_p = chi_p^T P_p chi_p, (N,).
    #[getter]
    fn lyapunov_p<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.get(py, "lyapunov_p")?.cast_into::<PyArray1<f64>>()?)
    }
    /// Pseudo altitude input v1 [N] (17), (N,).
    #[getter]
    fn v1<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.get(py, "v1")?.cast_into::<PyArray1<f64>>()?)
    }
    /// gamma_alt = T1^2 gamma_z (19), (N,).
    #[getter]
    fn gamma_alt<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.get(py, "gamma_alt")?.cast_into::<PyArray1<f64>>()?)
    }
    /// Position input u_p = [u11, u22] (39), (N, 2).
    #[getter]
    fn u_p<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(self.get(py, "u_p")?.cast_into::<PyArray2<f64>>()?)
    }
    /// gamma_p u1~^2 (41), (N,).
    #[getter]
    fn gamma_pos<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.get(py, "gamma_pos")?.cast_into::<PyArray1<f64>>()?)
    }
    /// Guard/limit flags per tick (see quadctl.FLAGS), (N,) uint32.
    #[getter]
    fn flags<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<u32>>> {
        Ok(self.get(py, "flags")?.cast_into::<PyArray1<u32>>()?)
    }
    /// The configuration that was run.
    #[getter]
    fn config(&self) -> SimConfig {
        SimConfig {
            inner: self.config.clone(),
        }
    }
    /// `"step"` or `"circle"`.
    #[getter]
    fn scenario(&self) -> &'static str {
        self.config.scenario.name()
    }
    /// The position law: `"ioc"`, `"lqr"` or `"pd"`.
    #[getter]
    fn law(&self) -> &'static str {
        self.config.law.name()
    }
    /// Figures of merit, with the Rust `Metrics` field names.
    #[getter]
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        metrics_dict(py, &self.metrics)
    }
    /// The timed events as applied, in order: dicts with `tick`, `t` (that tick's time [s],
    /// at or after the event's), `event` (the `Event`) and the plant after it: `mass_scale`,
    /// `inertia_scale`, `thrust_scale` (relative to t = 0), `external_force` [N], `wind_mean`
    /// [m/s].
    #[getter]
    fn events<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let out = PyList::empty(py);
        for a in &self.events {
            out.append(applied_dict(py, a)?)?;
        }
        Ok(out)
    }
    /// Tracking error `position - position_ref` [m], (N, 3).
    #[getter]
    fn error<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let p = self.position(py)?;
        let r = self.position_ref(py)?;
        let e = &p.readonly().as_array() - &r.readonly().as_array();
        Ok(PyArray2::from_owned_array(py, e))
    }
    /// Every array by name (read-only views, no copy).
    fn arrays<'py>(&self, py: Python<'py>) -> Bound<'py, PyDict> {
        self.arrays
            .bind(py)
            .copy()
            .unwrap_or_else(|_| PyDict::new(py))
    }
    /// Writes the run's MCAP log (Foxglove) to `path`, exactly as a live run with an MCAP sink
    /// (and the CLI) writes it: the deterministic simulation is run again into the file, with
    /// the GIL released, and checked to reproduce this result bit for bit.
    fn to_mcap(&self, py: Python<'_>, path: &Bound<'_, PyAny>) -> PyResult<()> {
        let path = path_arg(py, path)?;
        let config = self.config.clone();
        let pd = self.pd;
        let res = py.detach(move || -> Result<CoreResult, SimError> {
            let mut sink = McapSink::create(&path)?;
            run(&config, pd.as_ref(), &mut sink)
        });
        let rerun = res.map_err(sim)?;
        let again = trace_arrays(py, &rerun.trace)?;
        for (name, _) in FIELDS {
            let a = again.get_item(name)?;
            let b = self.get(py, name)?;
            let same: bool = match a {
                Some(a) => crate::convert::numpy(py)?
                    .call_method1("array_equal", (a, b))?
                    .extract()?,
                None => false,
            };
            if !same {
                return Err(invalid(format!(
                    "to_mcap: the re-run's {name} differs from this result"
                )));
            }
        }
        Ok(())
    }
    fn __len__(&self) -> usize {
        self.len
    }
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let s = slf.get();
        let f = py.import("quadctl._core")?.getattr("_sim_result")?;
        let pd: Bound<'py, PyAny> = match s.pd {
            Some(p) => Bound::new(py, crate::design::PdGains { inner: p })?.into_any(),
            None => py.None().into_bound(py),
        };
        let args = PyTuple::new(
            py,
            [
                SimConfig {
                    inner: s.config.clone(),
                }
                .into_pyobject(py)?
                .into_any(),
                pd,
                s.arrays(py).into_any(),
            ],
        )?;
        PyTuple::new(py, [f, args.into_any()])
    }
    fn __repr__(&self) -> String {
        format!(
            "SimResult(scenario={:?}, law={:?}, samples={}, rmse_3d={:.6}, final_error={:.6})",
            self.scenario(),
            self.law(),
            self.len,
            self.metrics.rmse_3d,
            self.metrics.final_error
        )
    }
}

fn path_arg(py: Python<'_>, obj: &Bound<'_, PyAny>) -> PyResult<std::path::PathBuf> {
    let os = py.import("os")?;
    let p = os
        .call_method1("fspath", (obj,))
        .map_err(|_| invalid_type("path: expected a str or os.PathLike"))?;
    let s = p
        .cast::<PyString>()
        .map_err(|_| invalid_type("path: expected a str path (not bytes)"))?;
    let s = s.to_str()?;
    if s.is_empty() {
        return Err(invalid("path: must not be empty"));
    }
    Ok(std::path::PathBuf::from(s))
}

/// Builds the config of `simulate`/`compare`/`monte_carlo` from a `SimConfig` or keywords.
#[allow(clippy::too_many_arguments)]
fn config_from_args<'py>(
    py: Python<'py>,
    scenario: Option<&Bound<'py, PyAny>>,
    law: Option<&Bound<'py, PyAny>>,
    kwargs: &[(&str, Option<&Bound<'py, PyAny>>)],
    design: Option<&Bound<'py, PyAny>>,
    attitude: Option<&Bound<'py, PyAny>>,
) -> PyResult<CoreConfig> {
    if let Some(s) = opt(scenario) {
        if let Ok(c) = s.cast::<SimConfig>() {
            let given: Vec<&str> = kwargs
                .iter()
                .filter(|(_, v)| opt(*v).is_some())
                .map(|(k, _)| *k)
                .chain(opt(law).map(|_| "controller"))
                .chain(opt(design).map(|_| "design"))
                .chain(opt(attitude).map(|_| "attitude"))
                .collect();
            if !given.is_empty() {
                return Err(invalid(format!(
                    "scenario is a SimConfig: give the other options in it, not as arguments ({})",
                    given.join(", ")
                )));
            }
            return Ok(c.get().inner.clone());
        }
    }
    let kw = PyDict::new(py);
    if let Some(s) = opt(scenario) {
        kw.set_item("scenario", s)?;
    }
    if let Some(l) = opt(law) {
        kw.set_item("law", l)?;
    }
    for (k, v) in kwargs {
        if let Some(v) = opt(*v) {
            kw.set_item(*k, v)?;
        }
    }
    if let Some(d) = opt(design) {
        kw.set_item("design", d)?;
    }
    if let Some(a) = opt(attitude) {
        kw.set_item("attitude", a)?;
    }
    let made = py.get_type::<SimConfig>().call((), Some(&kw))?;
    Ok(made.cast::<SimConfig>()?.get().inner.clone())
}

/// `controller` as (law name object, design, attitude, pd): a str passes through; a
/// `Controller` gives its law, design, attitude PID and PD gains.
#[allow(clippy::type_complexity)]
fn controller_arg<'py>(
    py: Python<'py>,
    controller: Option<&Bound<'py, PyAny>>,
    design: Option<&Bound<'py, PyAny>>,
    attitude: Option<&Bound<'py, PyAny>>,
) -> PyResult<(
    Option<Bound<'py, PyAny>>,
    Option<Bound<'py, PyAny>>,
    Option<Bound<'py, PyAny>>,
    Option<CorePdGains<f64>>,
)> {
    match opt(controller) {
        Some(c) if c.cast::<Controller>().is_ok() => {
            if opt(design).is_some() || opt(attitude).is_some() {
                return Err(invalid(
                    "controller is a Controller: its design and attitude PID are used; do not pass design= or attitude=",
                ));
            }
            let ctl = c.cast::<Controller>()?.borrow();
            let (kind, d, a, pd) = ctl.parts();
            let law = PyString::new(py, kind.name()).into_any();
            let d = Bound::new(py, Design { inner: d })?.into_any();
            let a = Bound::new(py, AttitudePidConfig { inner: a })?.into_any();
            Ok((Some(law), Some(d), Some(a), pd))
        }
        Some(c) if c.is_instance_of::<PyString>() => {
            Ok((Some(c.clone()), design.cloned(), attitude.cloned(), None))
        }
        Some(c) => Err(invalid_type(format!(
            "controller: expected \"ioc\", \"lqr\", \"pd\" or a quadctl.Controller, got {}",
            c.get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_default()
        ))),
        None => Ok((None, design.cloned(), attitude.cloned(), None)),
    }
}

/// Runs one simulation with the GIL released and returns its `SimResult`.
///
/// `scenario`: `"step"` (Figures 3-7), `"circle"` (Figures 8-15) or a `SimConfig` (then give no
/// other option). `controller`: `"ioc"`, `"lqr"`, `"pd"` or a `Controller` (its law, design,
/// attitude PID and PD gains are used; its PID memory is not). `mcap`: also write the MCAP log
/// to this path during the run. `events`: a list of `quadctl.Event` (see `Event`). Every other
/// option is a `SimConfig` field.
#[pyfunction]
#[pyo3(signature = (scenario=None, controller=None, model=None, duration=None, dt=None, control_period=None,
    integrator=None, ideal_attitude=None, wind=None, noise=None, mismatch=None, drag=None, design=None,
    attitude=None, rotor_time_constant=None, seed=None, mcap=None, events=None),
    text_signature = "(scenario='step', controller='ioc', model='paper', duration=None, dt=0.001, control_period=0.001, integrator='rk4', ideal_attitude=False, wind=None, noise=None, mismatch=None, drag=None, design=None, attitude=None, rotor_time_constant=0.005, seed=0, mcap=None, events=None)")]
#[allow(clippy::too_many_arguments)]
pub(crate) fn simulate<'py>(
    py: Python<'py>,
    scenario: Option<&Bound<'py, PyAny>>,
    controller: Option<&Bound<'py, PyAny>>,
    model: Option<&Bound<'py, PyAny>>,
    duration: Option<&Bound<'py, PyAny>>,
    dt: Option<&Bound<'py, PyAny>>,
    control_period: Option<&Bound<'py, PyAny>>,
    integrator: Option<&Bound<'py, PyAny>>,
    ideal_attitude: Option<&Bound<'py, PyAny>>,
    wind: Option<&Bound<'py, PyAny>>,
    noise: Option<&Bound<'py, PyAny>>,
    mismatch: Option<&Bound<'py, PyAny>>,
    drag: Option<&Bound<'py, PyAny>>,
    design: Option<&Bound<'py, PyAny>>,
    attitude: Option<&Bound<'py, PyAny>>,
    rotor_time_constant: Option<&Bound<'py, PyAny>>,
    seed: Option<&Bound<'py, PyAny>>,
    mcap: Option<&Bound<'py, PyAny>>,
    events: Option<&Bound<'py, PyAny>>,
) -> PyResult<SimResult> {
    let (law, design, attitude, pd) = controller_arg(py, controller, design, attitude)?;
    let kwargs = [
        ("model", model),
        ("duration", duration),
        ("dt", dt),
        ("control_period", control_period),
        ("integrator", integrator),
        ("ideal_attitude", ideal_attitude),
        ("wind", wind),
        ("noise", noise),
        ("mismatch", mismatch),
        ("drag", drag),
        ("rotor_time_constant", rotor_time_constant),
        ("seed", seed),
        ("events", events),
    ];
    let config = config_from_args(
        py,
        scenario,
        law.as_ref(),
        &kwargs,
        design.as_ref(),
        attitude.as_ref(),
    )?;
    let path = match opt(mcap) {
        Some(p) => Some(path_arg(py, p)?),
        None => None,
    };
    let res = py.detach(move || -> Result<CoreResult, SimError> {
        match path {
            Some(p) => {
                let mut sink = McapSink::create(&p)?;
                run(&config, pd.as_ref(), &mut sink)
            }
            None => run(&config, pd.as_ref(), &mut NullSink),
        }
    });
    SimResult::from_core(py, res.map_err(sim)?, pd)
}

/// The comparison of Figures 11-15: the same configuration with the three position laws
/// `["ioc", "lqr", "pd"]`, in parallel with the GIL released. Same options as `simulate` (the
/// law is set per run).
#[pyfunction]
#[pyo3(signature = (scenario=None, model=None, duration=None, dt=None, control_period=None, integrator=None,
    ideal_attitude=None, wind=None, noise=None, mismatch=None, drag=None, design=None, attitude=None,
    rotor_time_constant=None, seed=None, events=None),
    text_signature = "(scenario='circle', model='paper', duration=None, dt=0.001, control_period=0.001, integrator='rk4', ideal_attitude=False, wind=None, noise=None, mismatch=None, drag=None, design=None, attitude=None, rotor_time_constant=0.005, seed=0, events=None)")]
#[allow(clippy::too_many_arguments)]
pub(crate) fn compare<'py>(
    py: Python<'py>,
    scenario: Option<&Bound<'py, PyAny>>,
    model: Option<&Bound<'py, PyAny>>,
    duration: Option<&Bound<'py, PyAny>>,
    dt: Option<&Bound<'py, PyAny>>,
    control_period: Option<&Bound<'py, PyAny>>,
    integrator: Option<&Bound<'py, PyAny>>,
    ideal_attitude: Option<&Bound<'py, PyAny>>,
    wind: Option<&Bound<'py, PyAny>>,
    noise: Option<&Bound<'py, PyAny>>,
    mismatch: Option<&Bound<'py, PyAny>>,
    drag: Option<&Bound<'py, PyAny>>,
    design: Option<&Bound<'py, PyAny>>,
    attitude: Option<&Bound<'py, PyAny>>,
    rotor_time_constant: Option<&Bound<'py, PyAny>>,
    seed: Option<&Bound<'py, PyAny>>,
    events: Option<&Bound<'py, PyAny>>,
) -> PyResult<Vec<SimResult>> {
    let circle = PyString::new(py, "circle").into_any();
    let scenario = opt(scenario).unwrap_or(&circle);
    let kwargs = [
        ("model", model),
        ("duration", duration),
        ("dt", dt),
        ("control_period", control_period),
        ("integrator", integrator),
        ("ideal_attitude", ideal_attitude),
        ("wind", wind),
        ("noise", noise),
        ("mismatch", mismatch),
        ("drag", drag),
        ("rotor_time_constant", rotor_time_constant),
        ("seed", seed),
        ("events", events),
    ];
    let config = config_from_args(py, Some(scenario), None, &kwargs, design, attitude)?;
    let runs = py
        .detach(move || quadctl_sim::compare(&config))
        .map_err(sim)?;
    runs.into_iter()
        .map(|r| SimResult::from_core(py, r, None))
        .collect()
}

// ---------------------------------------------------------------------------------------------

fn percentiles_dict<'py>(py: Python<'py>, p: &Option<Percentiles>) -> PyResult<Bound<'py, PyAny>> {
    match p {
        None => Ok(py.None().into_bound(py)),
        Some(p) => {
            let d = PyDict::new(py);
            d.set_item("count", p.count)?;
            d.set_item("min", p.min)?;
            d.set_item("p5", p.p5)?;
            d.set_item("p50", p.p50)?;
            d.set_item("p95", p.p95)?;
            d.set_item("max", p.max)?;
            Ok(d.into_any())
        }
    }
}

/// The result of `monte_carlo`: the summary (a dict with the Rust `McSummary` names), every
/// run (a list of dicts, in index order) and the per-run metrics as arrays (NaN where a run
/// diverged or a metric is undefined).
#[pyclass(module = "quadctl._core", frozen)]
pub(crate) struct MonteCarloResult {
    summary: McSummary,
}

#[pymethods]
impl MonteCarloResult {
    /// `runs`; the outcome counts and shares `converged`, `diverged` (NaN state),
    /// `lost_control` (finished, but the 3-D error exceeded `lost_control_distance` [m] or the
    /// tilt 90 deg at some sample) and `converged_share`, `diverged_share`,
    /// `lost_control_share`; `within`: a list of dicts `{bound, count, share}` for the runs whose
    /// largest 3-D error over the final window (`converged_window`) is <= 0.1 m and <= 0.3 m; and
    /// the percentiles (dicts with count, min, p5, p50, p95, max, or None) of `rmse_3d`,
    /// `settling_time`, `final_error`, `max_tilt` over the finished runs.
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = &self.summary;
        let d = PyDict::new(py);
        d.set_item("runs", s.runs)?;
        d.set_item("converged", s.converged)?;
        d.set_item("diverged", s.diverged)?;
        d.set_item("lost_control", s.lost_control)?;
        d.set_item("lost_control_distance", s.lost_control_distance)?;
        d.set_item("converged_share", s.converged_share)?;
        d.set_item("diverged_share", s.diverged_share)?;
        d.set_item("lost_control_share", s.lost_control_share)?;
        let within = PyList::empty(py);
        for w in &s.within {
            let e = PyDict::new(py);
            e.set_item("bound", w.bound)?;
            e.set_item("count", w.count)?;
            e.set_item("share", w.share)?;
            within.append(e)?;
        }
        d.set_item("within", within)?;
        d.set_item("rmse_3d", percentiles_dict(py, &s.rmse_3d)?)?;
        d.set_item("settling_time", percentiles_dict(py, &s.settling_time)?)?;
        d.set_item("final_error", percentiles_dict(py, &s.final_error)?)?;
        d.set_item("max_tilt", percentiles_dict(py, &s.max_tilt)?)?;
        Ok(d)
    }
    /// Every run: index, seed, mass_scale, inertia_scale, wind_mean, outcome (`"finished"`,
    /// `"lost_control"` or `"diverged"`), final_window_error [m] (None if it diverged),
    /// converged, metrics (dict, or None if it diverged); for a run that lost control
    /// `lost_control_t` [s] (the first sample past the bound) and `lost_control_cause`
    /// (`"position_error"` or `"tilt"`); for a diverged run `diverged_t` [s] and
    /// `diverged_quantity`.
    #[getter]
    fn runs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let out = PyList::empty(py);
        for r in &self.summary.results {
            let d = PyDict::new(py);
            d.set_item("index", r.index)?;
            d.set_item("seed", r.seed)?;
            d.set_item("mass_scale", r.mass_scale)?;
            d.set_item("inertia_scale", list3(py, &r.inertia_scale)?)?;
            d.set_item("wind_mean", list3(py, &r.wind_mean)?)?;
            d.set_item("converged", r.converged)?;
            d.set_item("outcome", r.outcome.name())?;
            d.set_item("final_window_error", r.final_window_error)?;
            match r.outcome.metrics() {
                Some(m) => d.set_item("metrics", metrics_dict(py, m)?)?,
                None => d.set_item("metrics", py.None())?,
            }
            match &r.outcome {
                McOutcome::Finished(_) => {}
                McOutcome::LostControl { t, cause, .. } => {
                    d.set_item("lost_control_t", *t)?;
                    d.set_item("lost_control_cause", cause.name())?;
                }
                McOutcome::Diverged { t, quantity } => {
                    d.set_item("diverged_t", *t)?;
                    d.set_item("diverged_quantity", quantity.name())?;
                }
            }
            out.append(d)?;
        }
        Ok(out)
    }
    /// Per-run scalar metrics as (runs,) arrays keyed by the Rust names (`rmse_3d`,
    /// `max_error`, `final_error`, `settling_time`, `max_tilt`, `time_saturated`,
    /// `thrust_effort`, `torque_effort`, `cost_z`, `cost_p`, `final_thrust`), plus `mass_scale`,
    /// `final_window_error` (NaN if diverged), `converged` and `lost_control` (bool) and `rmse`
    /// (runs, 3).
    #[getter]
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let rs = &self.summary.results;
        let get = |f: &dyn Fn(&Metrics) -> f64| -> Vec<f64> {
            rs.iter()
                .map(|r| r.outcome.metrics().map_or(f64::NAN, f))
                .collect()
        };
        let d = PyDict::new(py);
        d.set_item("rmse_3d", PyArray1::from_vec(py, get(&|m| m.rmse_3d)))?;
        d.set_item("max_error", PyArray1::from_vec(py, get(&|m| m.max_error)))?;
        d.set_item(
            "final_error",
            PyArray1::from_vec(py, get(&|m| m.final_error)),
        )?;
        d.set_item(
            "settling_time",
            PyArray1::from_vec(py, get(&|m| m.settling_time.unwrap_or(f64::NAN))),
        )?;
        d.set_item("max_tilt", PyArray1::from_vec(py, get(&|m| m.max_tilt)))?;
        d.set_item(
            "time_saturated",
            PyArray1::from_vec(py, get(&|m| m.time_saturated)),
        )?;
        d.set_item(
            "thrust_effort",
            PyArray1::from_vec(py, get(&|m| m.thrust_effort)),
        )?;
        d.set_item(
            "torque_effort",
            PyArray1::from_vec(py, get(&|m| m.torque_effort)),
        )?;
        d.set_item("cost_z", PyArray1::from_vec(py, get(&|m| m.cost_z)))?;
        d.set_item("cost_p", PyArray1::from_vec(py, get(&|m| m.cost_p)))?;
        d.set_item(
            "final_thrust",
            PyArray1::from_vec(py, get(&|m| m.final_thrust)),
        )?;
        let rmse: Vec<f64> = rs
            .iter()
            .flat_map(|r| r.outcome.metrics().map_or([f64::NAN; 3], |m| m.rmse))
            .collect();
        d.set_item("rmse", arr2(py, rs.len(), 3, rmse)?)?;
        d.set_item(
            "mass_scale",
            PyArray1::from_vec(py, rs.iter().map(|r| r.mass_scale).collect()),
        )?;
        d.set_item(
            "converged",
            PyArray1::from_vec(py, rs.iter().map(|r| r.converged).collect()),
        )?;
        d.set_item(
            "final_window_error",
            PyArray1::from_vec(
                py,
                rs.iter()
                    .map(|r| r.final_window_error.unwrap_or(f64::NAN))
                    .collect(),
            ),
        )?;
        d.set_item(
            "lost_control",
            PyArray1::from_vec(
                py,
                rs.iter()
                    .map(|r| matches!(r.outcome, McOutcome::LostControl { .. }))
                    .collect(),
            ),
        )?;
        Ok(d)
    }
    fn __len__(&self) -> usize {
        self.summary.runs
    }
    fn __repr__(&self) -> String {
        let s = &self.summary;
        format!(
            "MonteCarloResult(runs={}, converged={}, lost_control={}, diverged={})",
            s.runs, s.converged, s.lost_control, s.diverged
        )
    }
}

/// A Monte Carlo batch around a base configuration (a `SimConfig`, or a scenario name plus
/// `controller`), run in parallel with the GIL released: run `i` scales mass by
/// `U[1 - mass_spread, 1 + mass_spread)`, each inertia by `U[1 - inertia_spread, ...)`, adds a
/// horizontal mean wind up to `wind_speed_max` [m/s] (needs drag in the base; default 2 if the
/// base has drag, else 0), and draws fresh gust/noise seeds; bit-identical whatever the number of
/// threads. A run converged if its 3-D error stayed <= `converged_tolerance` [m] over the last
/// `converged_window` [s]; it lost control if at some sample its 3-D error exceeded
/// `lost_control_distance` [m] (> 0, default 5) or its tilt 90 deg. The base's events act in
/// every run.
#[pyfunction]
#[pyo3(signature = (base=None, controller=None, runs=None, seed=None, mass_spread=None, inertia_spread=None,
    wind_speed_max=None, converged_tolerance=None, converged_window=None, lost_control_distance=None),
    text_signature = "(base='step', controller='ioc', runs=100, seed=0, mass_spread=0.1, inertia_spread=0.2, wind_speed_max=None, converged_tolerance=0.1, converged_window=1.0, lost_control_distance=5.0)")]
#[allow(clippy::too_many_arguments)]
pub(crate) fn monte_carlo<'py>(
    py: Python<'py>,
    base: Option<&Bound<'py, PyAny>>,
    controller: Option<&Bound<'py, PyAny>>,
    runs: Option<&Bound<'py, PyAny>>,
    seed: Option<&Bound<'py, PyAny>>,
    mass_spread: Option<&Bound<'py, PyAny>>,
    inertia_spread: Option<&Bound<'py, PyAny>>,
    wind_speed_max: Option<&Bound<'py, PyAny>>,
    converged_tolerance: Option<&Bound<'py, PyAny>>,
    converged_window: Option<&Bound<'py, PyAny>>,
    lost_control_distance: Option<&Bound<'py, PyAny>>,
) -> PyResult<MonteCarloResult> {
    if let Some(c) = opt(controller) {
        if !c.is_instance_of::<PyString>() {
            return Err(invalid_type(
                "controller: expected \"ioc\", \"lqr\" or \"pd\" (give a SimConfig as base for more)",
            ));
        }
    }
    let config = config_from_args(py, base, controller, &[], None, None)?;
    let mut mc = McConfig::new(config);
    mc.runs = or(runs, mc.runs, |o| {
        usize_arg(o, "runs", quadctl_sim::monte_carlo::MAX_RUNS)
    })?;
    mc.seed = or(seed, mc.seed, |o| u64_arg(o, "seed"))?;
    mc.mass_spread = or(mass_spread, mc.mass_spread, |o| real(o, "mass_spread"))?;
    mc.inertia_spread = or(inertia_spread, mc.inertia_spread, |o| {
        real(o, "inertia_spread")
    })?;
    mc.wind_speed_max = or(wind_speed_max, mc.wind_speed_max, |o| {
        real(o, "wind_speed_max")
    })?;
    mc.converged_tolerance = or(converged_tolerance, mc.converged_tolerance, |o| {
        real(o, "converged_tolerance")
    })?;
    mc.converged_window = or(converged_window, mc.converged_window, |o| {
        real(o, "converged_window")
    })?;
    mc.lost_control_distance = or(lost_control_distance, mc.lost_control_distance, |o| {
        real(o, "lost_control_distance")
    })?;
    mc.validate().map_err(sim)?;
    let summary = py
        .detach(move || quadctl_sim::monte_carlo(&mc))
        .map_err(sim)?;
    Ok(MonteCarloResult { summary })
}

/// Limits of the configuration, exported for documentation and tests.
pub(crate) fn add_constants(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("MAX_DURATION", MAX_DURATION)?;
    m.add("MIN_DT", MIN_DT)?;
    m.add("MAX_DT", MAX_DT)?;
    m.add("MAX_CONTROL_PERIOD", MAX_CONTROL_PERIOD)?;
    Ok(())
}
