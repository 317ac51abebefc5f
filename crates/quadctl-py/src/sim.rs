//! The simulator: `Wind`, `SensorNoise`, `Mismatch`, `SimConfig`, `simulate`, `compare`,
//! `reproduce` and their results. Runs release the GIL; a trace comes back as
//! numpy arrays that take over the Rust trace's `Vec`s (no copy).

use crate::class::{Frozen, apply};
use crate::controller::Controller;
use crate::convert::{Column, Conv, Obj, type_name};
use crate::design::{AttitudePidConfig, Design, PdGains};
use crate::errors::{Exc, err, invalid, invalid_type, sim};
use crate::events::applied_dict;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString, PyTuple};
use quadctl_sim::config::{MAX_CONTROL_PERIOD, MAX_DT, MAX_DURATION, MIN_DT};
use quadctl_sim::mcap_sink::McapSink;
use quadctl_sim::report;
use quadctl_sim::{
    Metrics, Mismatch as CoreMismatch, NullSink, SensorNoise as CoreNoise, SimConfig as CoreConfig,
    SimResult as CoreResult, Trace, Wind as CoreWind,
};
use std::path::PathBuf;

/// The converter of each kind token of the field lists of quadctl-sim
/// (`sim_config_fields!`, `wind_fields!`, `sensor_noise_fields!`, `mismatch_fields!`).
mod kind {
    pub(crate) use crate::convert::{Bool, Name, Real, U64, V3s};
    /// A 3-vector.
    pub(crate) type V3 = crate::convert::V<3>;
    pub(crate) use crate::reference::InitialState;
    /// A class of the bindings, or a dict of its fields.
    pub(crate) type Obj<P> = crate::convert::Obj<P, true>;
    pub(crate) type Events = crate::events::EventList;
    pub(crate) type Reference = crate::reference::RefArg;
}

/// `frozen_class!` with a field list of quadctl-sim, each kind token mapped to its converter
/// ([`kind`]).
macro_rules! listed_class {
    (
        head { $($head:tt)* }
        extra { $($extra:tt)* }
        fields {
            $( $(#[doc = $doc:literal])+ $f:ident: $k:ident $(<$arg:ident>)? => $($path:ident).+, )+
        }
    ) => {
        frozen_class! {
            $($head)*
            fields { $( $(#[doc = $doc])+ $f: kind::$k $(<$arg>)? => $($path).+, )+ }
            extra { $($extra)* }
        }
    };
}

/// The classes of `quadctl_sim::option_fields!`'s three lists, each a [`listed_class!`] with its
/// head here.
macro_rules! option_classes {
    (
        wind { $($wh:tt)* } sensor_noise { $($nh:tt)* } mismatch { $($mh:tt)* }
        wind $w:tt sensor_noise $n:tt mismatch $m:tt
    ) => {
        listed_class! { head { $($wh)* } extra {} fields $w }
        listed_class! { head { $($nh)* } extra {} fields $n }
        listed_class! { head { $($mh)* } extra {} fields $m }
    };
}

quadctl_sim::option_fields! {
    option_classes
    wind {
        /// Wind: a constant mean `(wx, wy, wz)` [m/s] (each |.| <= 50) plus Ornstein-Uhlenbeck
        /// gusts of stationary standard deviation `gust_std` [m/s] (in [0, 50]) and correlation
        /// time `gust_time_constant` [s] (in [0.01, 1000], default 2). Acts through the drag, so
        /// a run with wind needs `drag > 0`.
        Wind(CoreWind) = CoreWind::NONE; prefix "options.wind.";
        check |w: &CoreWind| w.validate().map_err(sim);
    }
    sensor_noise {
        /// White Gaussian noise on the measured state, per component and control tick: standard
        /// deviations (not variances) of position [m] (in [0, 10]), velocity [m/s] (in [0, 10]),
        /// attitude [rad] (in [0, 0.5]) and Euler-angle rate [rad/s] (in [0, 10]). Default 0.
        SensorNoise(CoreNoise) = CoreNoise::default(); prefix "options.noise.";
        check |n: &CoreNoise| n.validate().map_err(sim);
    }
    mismatch {
        /// Parameter mismatch: plant mass, inertia and rotor thrust factor = the controller's
        /// model values times these scales (mass and inertia in [0.1, 10], thrust factor in
        /// [0.1, 2], default 1). `inertia_scale` is a 3-vector or one number.
        Mismatch(CoreMismatch) = CoreMismatch::NONE; prefix "options.mismatch.";
        check |m: &CoreMismatch| m.validate().map_err(sim);
    }
}

/// A scenario or a reference given without a duration runs for the reference's default
/// (`FlightReference::default_duration`: the scenario's own for its path).
fn default_duration(c: &mut CoreConfig, given: &dyn Fn(&str) -> bool) -> PyResult<()> {
    if (given("scenario") || given("reference")) && !given("duration") {
        c.duration = c.reference.default_duration(c.scenario);
    }
    Ok(())
}

quadctl_sim::sim_config_fields! {
    listed_class
    head {
        /// Everything one run needs (the Rust `SimConfig`, field by field); validated when made,
        /// errors name the field and its range. `None` means the Rust default: paper model, RK4,
        /// dt = control_period = 1 ms, the scenario's duration (step 10 s, circle 20 s), no
        /// drag/wind/noise/mismatch, `Design.paper()`, Table 1 PID, seed 0, no events, the PD
        /// law's default gains. `events`: a list of at most 8 `quadctl.Event`s, each with `t` in
        /// [0, duration]. `reference`: what to fly (a `Hover`, `Lemniscate`, `Waypoints` or
        /// `SampledTrajectory`; a scenario name means `scenario=`; None the scenario's path); with
        /// no `duration` the run lasts the reference's default (waypoints, samples: the last time
        /// + 2 s; a lemniscate: two laps; a hover: 10 s). `initial_state`: the `State` at t = 0
        /// (None: at rest at the reference's start, or the scenario's). `attitude=` is the
        /// deprecated name of `attitude_pid=`.
        SimConfig(CoreConfig) = CoreConfig::paper(quadctl_sim::Scenario::Step, quadctl_core::LawKind::InverseOptimal);
        prefix ""; check |c: &CoreConfig| c.validate().map_err(sim);
        aliases [attitude => "attitude_pid"];
        redirect crate::reference::redirect_scenario_name;
        after default_duration;
    }
    extra {
        /// Number of control periods N (the trace has N + 1 samples).
        #[getter]
        fn ticks(&self) -> usize {
            self.inner.ticks()
        }
        /// Deprecated name of `attitude_pid`.
        #[getter]
        fn attitude(&self) -> AttitudePidConfig {
            AttitudePidConfig { inner: self.inner.attitude_pid }
        }
    }
}

/// One finished run: numpy arrays, one sample per control tick `t_k = k T_c` (N + 1 samples),
/// the metrics (a dict with the Rust names) and the configuration. The arrays are read-only.
#[pyclass(module = "quadctl._core", frozen)]
pub(crate) struct SimResult {
    config: CoreConfig,
    metrics: Metrics,
    events: Vec<quadctl_sim::AppliedEvent>,
    arrays: Py<PyDict>,
    len: usize,
    /// A Python controller ran in the loop (`simulate(controller=obj)`), not the config's law.
    external: bool,
}

/// The shape of a column's array in its getter's docstring, from its Rust element type.
macro_rules! column_shape {
    (f64) => {
        "Shape (N,), float64."
    };
    ([f64; $n:literal]) => {
        concat!("Shape (N, ", $n, "), float64.")
    };
    (u32) => {
        "Shape (N,), uint32."
    };
}

/// `SimResult`'s getters, its arrays and its pickled form from the trace's one column list
/// (`quadctl_sim::trace_fields!`, whose doc comments become the docstrings), and its other
/// methods (`extra`).
macro_rules! sim_result_methods {
    (
        extra { $($extra:tt)* }
        columns {
            |$($v:ident),*|
            $(
                #[doc = $doc:literal]
                $f:ident: $ty:tt, $unit:literal, [$($csv:literal),*]
                @ $at:literal $({ $($part:ident),+ })?
                <- $push:expr;
            )+
        }
    ) => {
        /// The trace as arrays by name.
        fn trace_arrays(py: Python<'_>, tr: Trace) -> PyResult<Bound<'_, PyDict>> {
            let d = PyDict::new(py);
            $(d.set_item(stringify!($f), tr.$f.into_py(py))?;)+
            Ok(d)
        }
        /// A `Trace` back from arrays (for unpickling and the metrics table).
        fn trace_from(d: &Bound<'_, PyDict>) -> PyResult<Trace> {
            let tr = Trace {$($f: d.get_item(stringify!($f))?.as_ref().and_then(Column::from_py)
                .ok_or_else(|| invalid(concat!("arrays: ", stringify!($f), " is missing or not a float64/uint32 array of the right width")))?,)+};
            if [$(tr.$f.len()),+].iter().any(|&n| n != tr.len()) {
                return Err(invalid("arrays: every array must have the same number of rows"));
            }
            Ok(tr)
        }
        #[pymethods]
        impl SimResult {
            $(#[doc = $doc]
            #[doc = ""]
            #[doc = column_shape!($ty)]
            #[getter]
            fn $f<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                self.get(py, stringify!($f))
            })+
            $($extra)*
        }
    };
}

impl SimResult {
    fn new(py: Python<'_>, r: CoreResult) -> PyResult<Self> {
        let len = r.trace.len();
        let arrays = trace_arrays(py, r.trace)?.unbind();
        Ok(Self {
            config: r.config,
            metrics: r.metrics,
            events: r.events,
            arrays,
            len,
            external: false,
        })
    }
    fn get<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        self.arrays
            .bind(py)
            .get_item(name)?
            .ok_or_else(|| invalid(format!("no array {name}")))
    }
    /// The Rust result again (the trace copied back from the arrays).
    fn core(&self, py: Python<'_>) -> PyResult<CoreResult> {
        let trace = trace_from(self.arrays.bind(py))?;
        Ok(CoreResult {
            config: self.config.clone(),
            trace,
            metrics: self.metrics,
            events: self.events.clone(),
        })
    }
}

/// The Rust `Metrics` as a dict with the same names (arrays as lists, `None` where undefined).
pub(crate) fn metrics_dict<'py>(py: Python<'py>, m: &Metrics) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    macro_rules! put { ($($f:ident),+) => { $(d.set_item(stringify!($f), m.$f)?;)+ }; }
    quadctl_sim::metric_fields!(put);
    Ok(d)
}

quadctl_sim::trace_fields! {
    sim_result_methods
    extra {
        /// The configuration that was run.
        #[getter]
        fn config(&self) -> SimConfig {
            SimConfig { inner: self.config.clone() }
        }
        /// The scenario's name.
        #[getter]
        fn scenario(&self) -> &'static str {
            self.config.scenario.name()
        }
        /// The position law's name, or `"external"` for a run with a Python controller.
        #[getter]
        fn law(&self) -> &'static str {
            match self.external {
                true => quadctl_sim::runner::EXTERNAL_CONTROLLER_NAME,
                false => self.config.law.name(),
            }
        }
        /// Figures of merit, with the Rust `Metrics` field names.
        #[getter]
        fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
            metrics_dict(py, &self.metrics)
        }
        /// The timed events as applied, in order: dicts with `tick`, `t` (that tick's time [s],
        /// at or after the event's), `event` (the `Event`) and the plant after it:
        /// `mass_scale`, `inertia_scale`, `thrust_scale` (relative to t = 0), `external_force`
        /// [N], `wind_mean` [m/s].
        #[getter]
        fn events<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
            let items: PyResult<Vec<_>> = self.events.iter().map(|a| applied_dict(py, a)).collect();
            PyList::new(py, items?)
        }
        /// Tracking error `position - position_ref` [m], (N, 3).
        #[getter]
        fn error<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
            self.get(py, "position")?.call_method1("__sub__", (self.get(py, "position_ref")?,))
        }
        /// Every array by name (read-only views, no copy).
        fn arrays<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
            self.arrays.bind(py).copy()
        }
        /// Writes the run's MCAP log (Foxglove) to `path`, exactly as a live run with an MCAP
        /// sink (and the CLI) writes it: the deterministic simulation is run again into the
        /// file, with the GIL released, and checked to reproduce this result bit for bit.
        fn to_mcap(&self, py: Python<'_>, path: &Bound<'_, PyAny>) -> PyResult<()> {
            if self.external {
                return Err(invalid(
                    "to_mcap: a run with a Python controller cannot be re-run from its \
                     configuration; pass mcap= to simulate to log it during the run",
                ));
            }
            let path = path_arg(py, path)?;
            let config = self.config.clone();
            let rerun = py.detach(move || quadctl_sim::simulate(&config, &mut McapSink::create(&path)?));
            if rerun.map_err(sim)?.trace != trace_from(self.arrays.bind(py))? {
                return Err(invalid("to_mcap: the re-run differs from this result"));
            }
            Ok(())
        }
        fn __len__(&self) -> usize {
            self.len
        }
        fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
            let (py, s) = (slf.py(), slf.get());
            let f = py.import("quadctl._core")?.getattr("_sim_result")?;
            (f, (SimConfig { inner: s.config.clone() }, s.arrays(py)?)).into_pyobject(py)
        }
        fn __repr__(&self) -> String {
            format!(
                "SimResult(scenario={:?}, law={:?}, samples={}, rmse_3d={:.6}, final_error={:.6})",
                self.scenario(), self.law(), self.len, self.metrics.rmse_3d, self.metrics.final_error
            )
        }
    }
}

/// Unpickles a `SimResult` (private: used by `SimResult.__reduce__`). The metrics are
/// recomputed from the arrays, which gives the same numbers. `pd`: the PD gains of a result
/// pickled before they were part of the configuration.
#[pyfunction]
#[pyo3(signature = (config, arrays, pd=None))]
pub(crate) fn _sim_result(
    py: Python<'_>,
    config: &Bound<'_, PyAny>,
    arrays: &Bound<'_, PyAny>,
    pd: Option<&Bound<'_, PyAny>>,
) -> PyResult<SimResult> {
    // The old form was (config, pd, arrays).
    let (arrays, pd) = match arrays.cast::<PyDict>() {
        Ok(_) => (arrays, pd),
        Err(_) => (pd.unwrap_or(arrays), Some(arrays).filter(|p| !p.is_none())),
    };
    let mut config = Obj::<SimConfig>::load(config, "config")?;
    if let Some(p) = pd {
        config.pd = Obj::<PdGains>::load(p, "pd")?;
    }
    let d = arrays
        .cast::<PyDict>()
        .map_err(|_| invalid_type("arrays: expected a dict of arrays"))?;
    let trace = trace_from(d)?;
    let metrics = Metrics::from_trace(&trace, &config.design.q_z, &config.design.q_p);
    let events = quadctl_sim::events::schedule(&config);
    SimResult::new(
        py,
        CoreResult {
            config,
            trace,
            metrics,
            events,
        },
    )
}

fn path_arg(py: Python<'_>, obj: &Bound<'_, PyAny>) -> PyResult<PathBuf> {
    let p = py
        .import("os")?
        .call_method1("fspath", (obj,))
        .map_err(|_| invalid_type("path: expected a str or os.PathLike"))?;
    let s: String = p
        .cast::<PyString>()
        .map_err(|_| invalid_type("path: expected a str path (not bytes)"))?
        .to_str()?
        .to_owned();
    if s.is_empty() {
        return Err(invalid("path: must not be empty"));
    }
    Ok(PathBuf::from(s))
}

/// The configuration of `simulate`/`compare`/`monte_carlo`: a `SimConfig` as it is, or a
/// scenario name with `fields` (the `SimConfig` fields, parsed straight into the Rust config)
/// and `controller` (a `Controller`, whose law, design, attitude PID and PD gains are used; a
/// law name is the deprecated spelling of `law=`).
pub(crate) fn config_of(
    py: Python<'_>,
    what: &str,
    scenario: Option<&Bound<'_, PyAny>>,
    controller: Option<&Bound<'_, PyAny>>,
    fields: Option<&Bound<'_, PyDict>>,
) -> PyResult<CoreConfig> {
    let names: Vec<String> = fields.map_or(Vec::new(), |d| {
        d.keys().iter().map(|k| k.to_string()).collect()
    });
    if let Some(c) = scenario.and_then(|s| s.cast::<SimConfig>().ok()) {
        if !names.is_empty() || controller.is_some() {
            let given = names
                .into_iter()
                .chain(controller.map(|_| "controller".to_owned()));
            return Err(invalid(format!(
                "scenario is a SimConfig: give the other options in it, not as arguments ({})",
                given.collect::<Vec<_>>().join(", ")
            )));
        }
        return Ok(c.get().inner.clone());
    }
    let mut base = SimConfig::default_inner();
    let mut pairs: Vec<(Bound<'_, PyAny>, Bound<'_, PyAny>)> = Vec::new();
    match controller {
        None => {}
        Some(c) if c.is_instance_of::<PyString>() => {
            let w = py.get_type::<pyo3::exceptions::PyDeprecationWarning>();
            PyErr::warn(
                py,
                w.as_any(),
                c"controller=<law name> is deprecated, use law=",
                2,
            )?;
            pairs.push((PyString::new(py, "law").into_any(), c.clone()));
        }
        Some(c) => {
            let ctl = c.cast::<Controller>().map_err(|_| {
                invalid_type(format!(
                    "controller: expected a quadctl.Controller (or a law name), got {}",
                    type_name(c)
                ))
            })?;
            let clash = ["law", "design", "attitude_pid", "attitude", "pd"];
            if names.iter().any(|n| clash.contains(&n.as_str())) {
                return Err(invalid(
                    "controller is a Controller: its law, design, attitude PID and PD gains are \
                     used; do not pass design=, attitude_pid=, law= or pd=",
                ));
            }
            let p = ctl.borrow().parts;
            (base.law, base.design, base.attitude_pid, base.pd) =
                (p.law, p.design, p.attitude_pid, p.pd);
        }
    }
    if let Some(s) = scenario {
        pairs.push((PyString::new(py, "scenario").into_any(), s.clone()));
    }
    let fields = fields.into_iter().flat_map(|d| d.iter());
    apply::<SimConfig>(base, pairs.into_iter().chain(fields), what, false)
}

/// Runs one simulation with the GIL released and returns its `SimResult`.
///
/// `scenario`: `"step"` (Figures 3-7), `"circle"` (Figures 8-15), `"figure8"`, `"mission"` or a
/// `SimConfig` (then give nothing else). `controller`: a `Controller` (its law, design,
/// attitude PID and PD gains are used; its PID memory is not), or any object with a method
/// `step(state, reference, dt)` (a `State`, a `Reference`, T_c [s]) returning a `Command`, a
/// `Wrench`, a `(thrust, torque)` pair or 4 rotor speeds squared. Such an object runs in the
/// loop in place of the law with the GIL held (not with `ideal_attitude`); an exception it
/// raises stops the run with a note of the tick's time; `chi_z`, `chi_p`, the Lyapunov values
/// and `cost_z`/`cost_p` are zero, the flags hold only the rotor saturation, `law` is
/// `"external"` (its cost per tick: BENCHMARKS.md "Python"). `mcap`: also write the MCAP log
/// to this path during the run. Every other keyword is a `SimConfig` field.
#[pyfunction]
#[pyo3(signature = (scenario=None, controller=None, mcap=None, **fields))]
pub(crate) fn simulate(
    py: Python<'_>,
    scenario: Option<&Bound<'_, PyAny>>,
    controller: Option<&Bound<'_, PyAny>>,
    mcap: Option<&Bound<'_, PyAny>>,
    fields: Option<&Bound<'_, PyDict>>,
) -> PyResult<SimResult> {
    let external = controller.filter(|c| crate::external::is_external(c));
    let builtin = controller.filter(|_| external.is_none());
    let config = config_of(py, "simulate", scenario, builtin, fields)?;
    let path = mcap.map(|p| path_arg(py, p)).transpose()?;
    if let Some(obj) = external {
        let res = match path {
            Some(p) => {
                let mut sink = McapSink::create(&p).map_err(|e| sim(e.into()))?;
                crate::external::run(obj, &config, &mut sink)?
            }
            None => crate::external::run(obj, &config, &mut NullSink)?,
        };
        let mut out = SimResult::new(py, res)?;
        out.external = true;
        return Ok(out);
    }
    let res = py.detach(move || match path {
        Some(p) => quadctl_sim::simulate(&config, &mut McapSink::create(&p)?),
        None => quadctl_sim::simulate(&config, &mut NullSink),
    });
    SimResult::new(py, res.map_err(sim)?)
}

/// The comparison of Figures 11-15: the same configuration with the three position laws
/// `["ioc", "lqr", "pd"]`, in parallel with the GIL released. `scenario` defaults to
/// `"circle"`; the keywords are `SimConfig` fields as in `simulate` (`law` is set per run).
#[pyfunction]
#[pyo3(signature = (scenario=None, **fields))]
pub(crate) fn compare(
    py: Python<'_>,
    scenario: Option<&Bound<'_, PyAny>>,
    fields: Option<&Bound<'_, PyDict>>,
) -> PyResult<Vec<SimResult>> {
    let circle = PyString::new(py, "circle").into_any();
    let config = config_of(
        py,
        "compare",
        Some(scenario.unwrap_or(&circle)),
        None,
        fields,
    )?;
    let runs = py
        .detach(move || quadctl_sim::compare(&config))
        .map_err(sim)?;
    runs.into_iter().map(|r| SimResult::new(py, r)).collect()
}

/// The runs of `reproduce`: `(name, SimConfig)` (the Rust `report::reproduce_runs`).
#[pyfunction]
pub(crate) fn reproduce_runs() -> Vec<(String, SimConfig)> {
    report::reproduce_runs()
        .into_iter()
        .map(|(n, c)| (n, SimConfig { inner: c }))
        .collect()
}

/// Runs every simulation of `reproduce_runs()` with the GIL released, writing `out/<name>.mcap`
/// during each run, and the metrics table (`metrics_table`) to `out/metrics.md`, as the CLI's
/// `quadctl reproduce` does. Returns `(name, result)` in order.
#[pyfunction]
pub(crate) fn reproduce(
    py: Python<'_>,
    out: &Bound<'_, PyAny>,
) -> PyResult<Vec<(String, SimResult)>> {
    let out = path_arg(py, out)?;
    let io = |e: std::io::Error, p: &std::path::Path| {
        err(Exc::LogIoError, format!("{}: {e}", p.display()))
    };
    std::fs::create_dir_all(&out).map_err(|e| io(e, &out))?;
    let dir = out.clone();
    let runs = py.detach(move || {
        report::reproduce_runs()
            .into_iter()
            .map(|(name, c)| {
                let mut sink = McapSink::create(dir.join(format!("{name}.mcap")))?;
                Ok((name, quadctl_sim::simulate(&c, &mut sink)?))
            })
            .collect::<Result<Vec<_>, quadctl_sim::SimError>>()
    });
    let runs = runs.map_err(sim)?;
    let rows: Vec<(String, &CoreResult)> =
        runs.iter().map(|(n, r)| (n.replace('-', " "), r)).collect();
    let table = report::metrics_table(
        &rows
            .iter()
            .map(|(l, r)| (l.as_str(), *r))
            .collect::<Vec<_>>(),
    );
    let path = out.join("metrics.md");
    std::fs::write(&path, table).map_err(|e| io(e, &path))?;
    runs.into_iter()
        .map(|(n, r)| Ok((n, SimResult::new(py, r)?)))
        .collect()
}

/// A markdown table of the runs' metrics, one row per `(label, run)` (the Rust
/// `report::metrics_table`, as the CLI prints it): RMSE per axis and 3-D, max and final error
/// [m], 2 % settling time [s], largest overshoot [%], max tilt [deg], time with a limit or guard
/// flag [s], final thrust [N] and the inverse-optimality ratios `cost / V(chi(0))` of (25) and
/// (48), printed only where Theorems 1-2 apply; elsewhere the cell gives the reason.
#[pyfunction]
pub(crate) fn metrics_table(
    py: Python<'_>,
    runs: Vec<(String, PyRef<'_, SimResult>)>,
) -> PyResult<String> {
    let core: Vec<(String, CoreResult)> = runs
        .iter()
        .map(|(l, r)| Ok((l.clone(), r.core(py)?)))
        .collect::<PyResult<_>>()?;
    Ok(report::metrics_table(
        &core
            .iter()
            .map(|(l, r)| (l.as_str(), r))
            .collect::<Vec<_>>(),
    ))
}

/// Limits of the configuration, exported for documentation and tests.
pub(crate) fn add_constants(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("MAX_DURATION", MAX_DURATION)?;
    m.add("MIN_DT", MIN_DT)?;
    m.add("MAX_DT", MAX_DT)?;
    m.add("MAX_CONTROL_PERIOD", MAX_CONTROL_PERIOD)
}
