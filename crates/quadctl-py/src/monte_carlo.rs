//! Monte Carlo: the distributions (`Fixed`, `Uniform`, `Normal`), `Dispersion`,
//! `MonteCarloConfig` (the Rust `McConfig`, picklable, so that a chunk of it runs in another
//! process), `monte_carlo` and `MonteCarloResult` (summary, runs, per-run columns as numpy
//! arrays, `to_pandas`).
//!
//! In process the batch runs on the rayon pool with the GIL released. With `executor=` the
//! batch goes out in chunks through `quadctl._distributed` (Dask or `concurrent.futures`): each
//! chunk is `MonteCarloConfig._run_range`, the Rust `run_range` on the worker's calling thread,
//! and its runs come back as bytes (`quadctl_sim::mc_wire`) that `_summarize` turns into the summary
//! with `McSummary::from_runs`, so the numbers are those of the in-process batch bit for bit.

use crate::class::{Frozen, apply};
use crate::convert::{Bool, Column, Conv, Obj, Real, U64, type_name, u64_arg};
use crate::errors::{invalid, invalid_type, sim};
use crate::sim::{SimConfig, config_of, metrics_dict};
use numpy::PyArray1;
use pyo3::exceptions::PyImportError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList, PyString, PyTuple};
use quadctl_sim::mc_table::{McColumn, OUTCOME_NAMES, metric_columns};
use quadctl_sim::mc_wire;
use quadctl_sim::monte_carlo::{MAX_RUNS, run_range};
use quadctl_sim::{
    Dispersion as CoreDispersion, Distribution, McConfig, McOutcome, McRun, McSummary, McTable,
    Percentiles, Scenario, SimConfig as CoreConfig,
};

// ------------------------------------------------------------------------ the distributions

/// Not dispersed: the base run's value (the Rust `Distribution::Fixed`). `None` means the same.
#[pyclass(module = "quadctl._core", frozen, eq, from_py_object)]
#[derive(Clone, PartialEq)]
pub(crate) struct Fixed {}

#[pymethods]
impl Fixed {
    #[new]
    fn new() -> Self {
        Self {}
    }
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        (slf.get_type(), PyTuple::empty(slf.py())).into_pyobject(slf.py())
    }
    fn __repr__(&self) -> &'static str {
        "Fixed()"
    }
}

/// The parameters of `Uniform` (NaN: not given).
#[derive(Clone, Copy, PartialEq)]
pub(crate) struct UniformLaw {
    low: f64,
    high: f64,
}

/// The parameters of `Normal` (NaN: not given).
#[derive(Clone, Copy, PartialEq)]
pub(crate) struct NormalLaw {
    mean: f64,
    std: f64,
    low: f64,
    high: f64,
}

impl From<UniformLaw> for Distribution {
    fn from(UniformLaw { low, high }: UniformLaw) -> Self {
        Distribution::uniform(low, high)
    }
}

impl From<NormalLaw> for Distribution {
    fn from(
        NormalLaw {
            mean,
            std,
            low,
            high,
        }: NormalLaw,
    ) -> Self {
        Distribution::normal(mean, std, low, high)
    }
}

/// The law's own check (`Distribution::check_law`), as an `InvalidArgumentError`.
fn check_law(d: impl Into<Distribution>) -> PyResult<()> {
    d.into().check_law().map_err(|e| invalid(e.to_string()))
}

frozen_class! {
    /// Uniform on `[low, high)` (both finite, `low < high`; the Rust `Distribution::Uniform`).
    /// Whether the bounds suit the quantity is checked by `Dispersion`.
    Uniform(UniformLaw) = UniformLaw { low: f64::NAN, high: f64::NAN }; prefix "Uniform.";
    check |u: &UniformLaw| check_law(*u);
    fields {
        /// Lower bound.
        low: Real => low,
        /// Upper bound.
        high: Real => high,
    }
    extra {}
}

frozen_class! {
    /// Normal `N(mean, std^2)` truncated to `[low, high]`: redrawn until inside (at most 64
    /// times, then clamped). All finite, `std >= 0`, `low <= mean <= high`, `low < high` (the
    /// Rust `Distribution::Normal`).
    Normal(NormalLaw) = NormalLaw { mean: f64::NAN, std: f64::NAN, low: f64::NAN, high: f64::NAN };
    prefix "Normal."; check |n: &NormalLaw| check_law(*n);
    fields {
        /// Mean.
        mean: Real => mean,
        /// Standard deviation (not the variance).
        std: Real => std,
        /// Lower bound of the truncation.
        low: Real => low,
        /// Upper bound of the truncation.
        high: Real => high,
    }
    extra {}
}

/// A `Distribution`: a `Fixed`, `Uniform` or `Normal` (or None, fixed).
pub(crate) struct Dist;
impl Conv<Distribution> for Dist {
    fn load(o: &Bound<'_, PyAny>, name: &str) -> PyResult<Distribution> {
        if o.is_instance_of::<Fixed>() {
            return Ok(Distribution::Fixed);
        }
        if let Ok(u) = o.cast::<Uniform>() {
            return Ok(u.get().inner.into());
        }
        if let Ok(n) = o.cast::<Normal>() {
            return Ok(n.get().inner.into());
        }
        Err(invalid_type(format!(
            "{name}: expected quadctl.Fixed(), quadctl.Uniform(low, high), \
             quadctl.Normal(mean, std, low, high) or None, got {}",
            type_name(o)
        )))
    }
    fn show<'py>(py: Python<'py>, v: &Distribution) -> PyResult<Bound<'py, PyAny>> {
        match *v {
            Distribution::Fixed => Ok(Bound::new(py, Fixed {})?.into_any()),
            Distribution::Uniform { low, high } => {
                Obj::<Uniform>::show(py, &UniformLaw { low, high })
            }
            Distribution::Normal {
                mean,
                std,
                low,
                high,
            } => Obj::<Normal>::show(
                py,
                &NormalLaw {
                    mean,
                    std,
                    low,
                    high,
                },
            ),
        }
    }
}

frozen_class! {
    /// What a Monte Carlo batch disperses on top of `mass_spread`/`inertia_spread`/
    /// `wind_speed_max`, each quantity with a `Fixed` (default), `Uniform` or `Normal` law,
    /// drawn from its own stream of the run's key (the Rust `Dispersion`). Scales multiply the
    /// base run's value; `rotor_time_constant` and `gust_std` replace it; the `initial_*`
    /// offsets are added to the base run's initial state, each component drawn independently.
    /// Bounds: `mass_scale`, `inertia_scale` in [0.1, 10]; `thrust_factor_scale` in [0.1, 2];
    /// `rotor_time_constant` in [1e-3, 1] s (rigid model: low >= 2 dt); `gust_std` in [0, 50]
    /// m/s (needs drag); `noise_scale` in [0, 10]; `initial_position` in [-100, 100] m,
    /// `initial_velocity` in [-20, 20] m/s, `initial_attitude` in [-1, 1] rad,
    /// `initial_attitude_rate` in [-10, 10] rad/s.
    Dispersion(CoreDispersion) = CoreDispersion::NONE; prefix "dispersion.";
    check |d: &CoreDispersion| d.validate().map_err(sim);
    fields {
        /// Plant mass scale.
        mass_scale: Dist => mass_scale,
        /// Plant inertia scale (per axis).
        inertia_scale: Dist => inertia_scale,
        /// Plant thrust factor scale.
        thrust_factor_scale: Dist => thrust_factor_scale,
        /// Rotor time constant [s].
        rotor_time_constant: Dist => rotor_time_constant,
        /// Gust standard deviation [m/s].
        gust_std: Dist => gust_std,
        /// Scale of every sensor noise level.
        noise_scale: Dist => noise_scale,
        /// Initial position offset per component [m].
        initial_position: Dist => initial_position,
        /// Initial velocity offset per component [m/s].
        initial_velocity: Dist => initial_velocity,
        /// Initial Euler angle offset per component [rad].
        initial_attitude: Dist => initial_attitude,
        /// Initial Euler angle rate offset per component [rad/s].
        initial_attitude_rate: Dist => initial_attitude_rate,
    }
    extra {}
}

// ------------------------------------------------------------------------------- the batch

/// The number of runs, an int in `[1, MAX_RUNS]`.
pub(crate) struct Runs;
impl Conv<usize> for Runs {
    fn load(o: &Bound<'_, PyAny>, name: &str) -> PyResult<usize> {
        let n = u64_arg(o, name).map_err(|e| {
            match e.is_instance_of::<pyo3::exceptions::PyTypeError>(o.py()) {
                true => e,
                false => invalid(format!("{name}: must be an int in [1, {MAX_RUNS}]")),
            }
        })?;
        if n == 0 || n > MAX_RUNS as u64 {
            return Err(invalid(format!(
                "{name} = {n}: must be an int in [1, {MAX_RUNS}]"
            )));
        }
        Ok(n as usize)
    }
    fn show<'py>(py: Python<'py>, v: &usize) -> PyResult<Bound<'py, PyAny>> {
        Ok(v.into_pyobject(py)?.into_any())
    }
}

/// A new base without `wind_speed_max` takes its default (2 m/s if it has drag, else 0).
fn default_wind(mc: &mut McConfig, given: &dyn Fn(&str) -> bool) -> PyResult<()> {
    if given("base") && !given("wind_speed_max") {
        mc.wind_speed_max = McConfig::new(mc.base.clone()).wind_speed_max;
    }
    Ok(())
}

frozen_class! {
    /// A Monte Carlo batch (the Rust `McConfig`), validated when made: run `i` scales mass by
    /// `U[1 - mass_spread, 1 + mass_spread)` (in [0, 0.9], default 0.1), each inertia by
    /// `U[1 - inertia_spread, ...)` (in [0, 0.9], default 0.2), adds a horizontal mean wind up to
    /// `wind_speed_max` [m/s] (in [0, 20]; needs drag in the base; default 2 if the base has
    /// drag, else 0), then the `dispersion`'s draws, and draws fresh gust/noise seeds, all from
    /// `(seed, i)` alone. A run converged if its 3-D error stayed <= `converged_tolerance` [m]
    /// (> 0, default 0.1) over the last `converged_window` [s] (in (0, duration], default 1); it
    /// lost control if its 3-D error exceeded `lost_control_distance` [m] (> 0, default 5) or
    /// its tilt 90 deg. `runs` in [1, 100000] (default 100), `seed` default 0. Picklable, so a
    /// chunk of it runs in another process.
    MonteCarloConfig(McConfig) =
        McConfig::new(CoreConfig::paper(Scenario::Step, quadctl_core::LawKind::InverseOptimal));
    prefix ""; check |m: &McConfig| m.validate().map_err(sim);
    after default_wind;
    fields {
        /// The nominal run (a `SimConfig` or a dict of its fields).
        base: Obj<SimConfig, true> => base,
        /// Number of runs.
        runs: Runs => runs,
        /// Batch seed.
        seed: U64 => seed,
        /// Half-width of the relative mass mismatch.
        mass_spread: Real => mass_spread,
        /// Half-width of the relative inertia mismatch (per axis).
        inertia_spread: Real => inertia_spread,
        /// Largest horizontal mean wind added to the base's [m/s].
        wind_speed_max: Real => wind_speed_max,
        /// Convergence tolerance on the 3-D error [m].
        converged_tolerance: Real => converged_tolerance,
        /// Final window of the convergence test [s].
        converged_window: Real => converged_window,
        /// 3-D error beyond which a run lost control [m].
        lost_control_distance: Real => lost_control_distance,
        /// The further dispersed quantities (a `Dispersion` or a dict of its fields).
        dispersion: Obj<Dispersion, true> => dispersion,
    }
    extra {
        /// Runs the whole batch in this process on the rayon pool, the GIL released.
        fn run(&self, py: Python<'_>) -> PyResult<MonteCarloResult> {
            let mc = self.inner.clone();
            let summary = py.detach(move || quadctl_sim::monte_carlo(&mc)).map_err(sim)?;
            Ok(MonteCarloResult { config: self.inner.clone(), summary })
        }
        /// The runs `start..end` on the calling thread (no rayon pool), the GIL released, as
        /// bytes for `_summarize` (one chunk of a distributed batch).
        fn _run_range<'py>(&self, py: Python<'py>, start: usize, end: usize)
            -> PyResult<Bound<'py, PyBytes>> {
            let mc = self.inner.clone();
            let runs = py.detach(move || run_range(&mc, start..end)).map_err(sim)?;
            Ok(PyBytes::new(py, &mc_wire::encode(&runs)))
        }
        /// The result from the chunks of `_run_range` covering every run in order.
        fn _summarize(&self, chunks: &Bound<'_, PyAny>) -> PyResult<MonteCarloResult> {
            summarize(&self.inner, chunks)
        }
    }
}

/// Puts the chunks (bytes of `_run_range`, in run order) back together and summarises them.
fn summarize(mc: &McConfig, chunks: &Bound<'_, PyAny>) -> PyResult<MonteCarloResult> {
    let mut results: Vec<McRun> = Vec::with_capacity(mc.runs);
    for (k, c) in chunks.try_iter()?.enumerate() {
        let c = c?;
        let bytes = c.cast::<PyBytes>().map_err(|_| {
            invalid_type(format!(
                "chunks[{k}]: expected the bytes of MonteCarloConfig._run_range, got {}",
                type_name(&c)
            ))
        })?;
        let runs = mc_wire::decode(bytes.as_bytes()).ok_or_else(|| {
            invalid(format!(
                "chunks[{k}]: not the bytes of MonteCarloConfig._run_range of this quadctl"
            ))
        })?;
        results.extend(runs);
    }
    if results.len() != mc.runs || results.iter().enumerate().any(|(i, r)| r.index != i) {
        return Err(invalid(format!(
            "chunks: must hold the runs 0..{} once each, in order ({} runs given)",
            mc.runs,
            results.len()
        )));
    }
    Ok(MonteCarloResult {
        config: mc.clone(),
        summary: McSummary::from_runs(mc, results),
    })
}

/// Monte Carlo around a base configuration: a `SimConfig` or a scenario name plus `law`
/// (or a whole `MonteCarloConfig`, then give nothing else of the batch); the batch's fields
/// as in `MonteCarloConfig`; `dispersion=` a `Dispersion`, or its fields one by one
/// (`mass_scale=quadctl.Uniform(0.9, 1.1)`, ...), not both. The base's events act in every run.
/// `controller=` is the deprecated name of `law=`.
///
/// `executor=None` runs the batch in this process on the rayon pool (GIL released). With a
/// `dask.distributed.Client` or a `concurrent.futures.Executor` the runs go out in chunks of
/// `chunk_size` (default: four chunks per worker), each run single-threaded in its worker,
/// and the summary is built from all runs: the numbers are bit-identical to the in-process
/// batch. `progress=True` shows the finished runs (tqdm if installed, else a counter on
/// stderr); off by default. `executor=None` with `progress` or `chunk_size` runs the chunks on
/// a thread pool of this process.
#[pyfunction]
#[pyo3(signature = (base=None, law=None, *, executor=None, chunk_size=None, progress=None,
    controller=None, **fields),
    text_signature = "(base=None, law=None, *, runs=None, seed=None, mass_spread=None, \
    inertia_spread=None, wind_speed_max=None, converged_tolerance=None, converged_window=None, \
    lost_control_distance=None, dispersion=None, mass_scale=None, inertia_scale=None, \
    thrust_factor_scale=None, rotor_time_constant=None, gust_std=None, noise_scale=None, \
    initial_position=None, initial_velocity=None, initial_attitude=None, \
    initial_attitude_rate=None, executor=None, chunk_size=None, progress=None, controller=None)")]
#[allow(clippy::too_many_arguments)]
pub(crate) fn monte_carlo(
    py: Python<'_>,
    base: Option<&Bound<'_, PyAny>>,
    law: Option<&Bound<'_, PyAny>>,
    executor: Option<&Bound<'_, PyAny>>,
    chunk_size: Option<&Bound<'_, PyAny>>,
    progress: Option<&Bound<'_, PyAny>>,
    controller: Option<&Bound<'_, PyAny>>,
    fields: Option<&Bound<'_, PyDict>>,
) -> PyResult<MonteCarloResult> {
    // The keywords given (not None): the batch's fields, and the dispersion's one by one.
    let (batch, per_quantity) = (PyDict::new(py), PyDict::new(py));
    for (k, v) in fields
        .into_iter()
        .flat_map(|d| d.iter())
        .filter(|(_, v)| !v.is_none())
    {
        let name = k.extract::<String>()?;
        match [MonteCarloConfig::FIELDS, Dispersion::FIELDS].map(|all| all.contains(&&*name)) {
            [true, _] => batch.set_item(k, v)?,
            [false, true] => per_quantity.set_item(k, v)?,
            _ => {
                return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                    "monte_carlo() got an unexpected keyword argument '{name}'"
                )));
            }
        }
    }
    let names = |ds: &[&Bound<'_, PyDict>]| {
        let keys = ds.iter().flat_map(|d| d.keys()).map(|k| format!("{k}="));
        keys.collect::<Vec<_>>().join(", ")
    };
    let mc = if let Some(c) = base.and_then(|b| b.cast::<MonteCarloConfig>().ok()) {
        if !batch.is_empty() || !per_quantity.is_empty() || law.is_some() || controller.is_some() {
            return Err(invalid(format!(
                "base is a MonteCarloConfig: give the batch's options in it, not as arguments ({})",
                names(&[&batch, &per_quantity])
            )));
        }
        c.get().inner.clone()
    } else {
        if controller.is_some_and(|c| !c.is_instance_of::<PyString>()) {
            return Err(invalid_type(
                "controller: expected \"ioc\", \"lqr\" or \"pd\" (give a SimConfig as base for more)",
            ));
        }
        let fields = PyDict::new(py);
        if let Some(l) = law {
            fields.set_item("law", l)?;
        }
        let fields = Some(&fields).filter(|d| !d.is_empty());
        let config = config_of(py, "monte_carlo", base, controller, fields)?;
        if !per_quantity.is_empty() {
            if batch.contains("dispersion")? {
                return Err(invalid(format!(
                    "dispersion: give a Dispersion or its fields as arguments ({}), not both",
                    names(&[&per_quantity])
                )));
            }
            batch.set_item("dispersion", per_quantity)?;
        }
        apply::<MonteCarloConfig>(McConfig::new(config), batch.iter(), "monte_carlo", false)?
    };
    let progress = progress
        .filter(|p| !p.is_none())
        .map(|p| Bool::load(p, "progress"))
        .transpose()?
        .unwrap_or(false);
    let chunk_size = chunk_size.filter(|c| !c.is_none());
    if executor.is_none_or(|e| e.is_none()) && chunk_size.is_none() && !progress {
        return MonteCarloConfig { inner: mc }.run(py);
    }
    let config = Bound::new(py, MonteCarloConfig { inner: mc.clone() })?;
    let chunks = py
        .import("quadctl._distributed")?
        .call_method1("run_chunks", (config, executor, chunk_size, progress))?;
    summarize(&mc, &chunks)
}

// ------------------------------------------------------------------------------ the result

/// A dict of the named fields of `src`, by name (inside a function returning `PyResult`).
macro_rules! fields_dict {
    ($py:expr, $src:expr; $($f:ident),+ $(,)?) => {{
        let d = PyDict::new($py);
        $(d.set_item(stringify!($f), $src.$f)?;)+
        d
    }};
}

fn percentiles<'py>(
    p: &Option<Percentiles>,
    py: Python<'py>,
) -> PyResult<Option<Bound<'py, PyDict>>> {
    let Some(p) = p else { return Ok(None) };
    Ok(Some(fields_dict!(py, p; count, min, p5, p50, p95, max)))
}

/// A column as a read-only numpy array that takes over its `Vec`.
fn array(py: Python<'_>, c: McColumn) -> Bound<'_, PyAny> {
    match c {
        McColumn::U64(v) => v.into_py(py),
        McColumn::U8(v) => v.into_py(py),
        McColumn::Bool(v) => v.into_py(py),
        McColumn::F64(v) => v.into_py(py),
        McColumn::F64x3(v) => v.into_py(py),
        McColumn::F64x4(v) => v.into_py(py),
    }
}

/// `McTable`'s columns by name, as arrays, with the suffixes of each vector column's pandas
/// columns (empty for a scalar column).
fn table_columns<'py>(
    py: Python<'py>,
    runs: &[McRun],
) -> Vec<(&'static str, Bound<'py, PyAny>, &'static [&'static str])> {
    let columns = McTable::from_runs(runs).columns().into_iter();
    columns.map(|(k, c, s)| (k, array(py, c), s)).collect()
}

/// The result of `monte_carlo`: the summary (a dict with the Rust `McSummary` names), every
/// run (a list of dicts, in index order), the per-run metrics and columns as numpy arrays
/// (NaN where a run diverged or a metric is undefined) and `to_pandas()`.
#[pyclass(module = "quadctl._core", frozen)]
pub(crate) struct MonteCarloResult {
    config: McConfig,
    summary: McSummary,
}

#[pymethods]
impl MonteCarloResult {
    /// The batch that was run.
    #[getter]
    fn config(&self) -> MonteCarloConfig {
        MonteCarloConfig {
            inner: self.config.clone(),
        }
    }
    /// `runs`; the outcome counts and shares `converged`, `diverged` (NaN state),
    /// `lost_control` (finished, but the 3-D error exceeded `lost_control_distance` [m] or the
    /// tilt 90 deg at some sample) and `converged_share`, `diverged_share`,
    /// `lost_control_share`; `within`: a list of dicts `{bound, count, share}` for the runs
    /// whose largest 3-D error over the final window (`converged_window`) is <= 0.1 m and
    /// <= 0.3 m; and the percentiles (dicts with count, min, p5, p50, p95, max, or None) of
    /// `rmse_3d`, `settling_time`, `final_error`, `max_tilt` over the finished runs.
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = &self.summary;
        let d = fields_dict!(py, s; runs, converged, diverged, lost_control,
            lost_control_distance, converged_share, diverged_share, lost_control_share);
        let within = s
            .within
            .iter()
            .map(|w| Ok(fields_dict!(py, w; bound, count, share)));
        d.set_item(
            "within",
            PyList::new(py, within.collect::<PyResult<Vec<_>>>()?)?,
        )?;
        for (k, p) in [
            ("rmse_3d", &s.rmse_3d),
            ("settling_time", &s.settling_time),
            ("final_error", &s.final_error),
            ("max_tilt", &s.max_tilt),
        ] {
            d.set_item(k, percentiles(p, py)?)?;
        }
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
        let runs = self.summary.results.iter().map(|r| {
            let d = fields_dict!(py, r; index, seed, mass_scale, inertia_scale, wind_mean,
                converged, final_window_error);
            d.set_item("outcome", r.outcome.name())?;
            d.set_item(
                "metrics",
                r.outcome
                    .metrics()
                    .map(|m| metrics_dict(py, m))
                    .transpose()?,
            )?;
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
            Ok(d)
        });
        PyList::new(py, runs.collect::<PyResult<Vec<_>>>()?)
    }
    /// Every metric of every run as an array keyed by the Rust `Metrics` names ((runs,), or
    /// (runs, 3) for the per-axis ones; NaN if the run diverged or the metric is undefined),
    /// plus `mass_scale`, `final_window_error` (NaN if diverged), `converged` and
    /// `lost_control` (bool).
    #[getter]
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let rs = &self.summary.results;
        let d = PyDict::new(py);
        for (k, c) in metric_columns(rs) {
            // A copy: these arrays are writable, the table's are not.
            d.set_item(k, array(py, c).call_method0("copy")?)?;
        }
        let t = McTable::from_runs(rs);
        let lost: Vec<bool> = t
            .outcome
            .iter()
            .map(|c| OUTCOME_NAMES[*c as usize] == "lost_control")
            .collect();
        d.set_item("mass_scale", PyArray1::from_vec(py, t.mass_scale))?;
        d.set_item(
            "final_window_error",
            PyArray1::from_vec(py, t.final_window_error),
        )?;
        d.set_item("converged", PyArray1::from_vec(py, t.converged))?;
        d.set_item("lost_control", PyArray1::from_vec(py, lost))?;
        Ok(d)
    }
    /// The per-run columns of the Rust `McTable` as read-only numpy arrays, in run order:
    /// `index`, `seed` (uint64), `outcome` (uint8: an index into `OUTCOME_NAMES`), `converged`
    /// (bool), `outcome_t` [s] (when control was lost or the run diverged, else NaN), the run's
    /// `mass_scale`, `inertia_scale` (runs, 3), `thrust_factor_scale`, `rotor_time_constant`
    /// [s], `wind_mean` (runs, 3) [m/s], `gust_std` [m/s], `noise_std` (runs, 4: position,
    /// velocity, attitude, rate), `initial_position`, `initial_velocity`, `initial_attitude`,
    /// `initial_attitude_rate` (runs, 3), and the metrics `rmse_3d`, `max_error`, `final_error`
    /// [m], `settling_time` [s], `max_tilt` [rad], `final_window_error` [m] (NaN if undefined).
    #[getter]
    fn table<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, a, _) in table_columns(py, &self.summary.results) {
            d.set_item(k, a)?;
        }
        Ok(d)
    }
    /// The `table` as a `pandas.DataFrame`, one row per run: vector columns split into
    /// `<name>_x/_y/_z` (`_phi/_theta/_psi` for attitudes, `noise_std_position`, ... for the
    /// noise), `outcome` as a categorical of `OUTCOME_NAMES`. Needs pandas
    /// (`pip install pandas`); an `ImportError` says so otherwise.
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pd = py.import("pandas").map_err(|e| {
            let err = PyImportError::new_err(
                "MonteCarloResult.to_pandas needs pandas: pip install pandas",
            );
            err.set_cause(py, Some(e));
            err
        })?;
        let d = PyDict::new(py);
        for (k, a, suffixes) in table_columns(py, &self.summary.results) {
            if k == "outcome" {
                let cat = pd
                    .getattr("Categorical")?
                    .call_method1("from_codes", (a, PyList::new(py, OUTCOME_NAMES)?))?;
                d.set_item(k, cat)?;
            } else if suffixes.is_empty() {
                d.set_item(k, a)?;
            } else {
                for (j, s) in suffixes.iter().enumerate() {
                    let column = a.get_item((pyo3::types::PySlice::full(py), j))?;
                    d.set_item(format!("{k}_{s}"), column)?;
                }
            }
        }
        pd.getattr("DataFrame")?.call1((d,))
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

/// The names of `MonteCarloResult.table["outcome"]`'s codes.
pub(crate) fn add_constants(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("OUTCOME_NAMES", PyTuple::new(m.py(), OUTCOME_NAMES)?)
}
