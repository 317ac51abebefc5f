//! A Monte Carlo batch's per-run numbers as flat columns, one `Vec` per quantity in run order,
//! so that the Python side turns each into a numpy array (and a pandas frame) without per-run
//! work. A missing value (a diverged run's metrics, a run that never settled) is NaN.

use crate::monte_carlo::{McOutcome, McRun};

/// The outcome codes of [`McTable::outcome`], by index: `0` finished in control, `1` finished
/// but lost control, `2` diverged.
pub const OUTCOME_NAMES: [&str; 3] = ["finished", "lost_control", "diverged"];

/// Per-run columns of a batch (every `Vec` has one entry per run, in run order).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct McTable {
    /// Run index.
    pub index: Vec<u64>,
    /// The run's own seed (gusts, noise).
    pub seed: Vec<u64>,
    /// Outcome code, an index into [`OUTCOME_NAMES`].
    pub outcome: Vec<u8>,
    /// Whether the run converged.
    pub converged: Vec<bool>,
    /// Time the run lost control or diverged [s] (NaN if it finished in control).
    pub outcome_t: Vec<f64>,
    /// Plant mass / model mass.
    pub mass_scale: Vec<f64>,
    /// Plant inertia / model inertia per axis.
    pub inertia_scale: Vec<[f64; 3]>,
    /// Plant thrust factor / model thrust factor.
    pub thrust_factor_scale: Vec<f64>,
    /// Rotor time constant [s].
    pub rotor_time_constant: Vec<f64>,
    /// Mean wind [m/s].
    pub wind_mean: Vec<[f64; 3]>,
    /// Gust standard deviation [m/s].
    pub gust_std: Vec<f64>,
    /// Noise standard deviations: position [m], velocity [m/s], attitude [rad], rate [rad/s].
    pub noise_std: Vec<[f64; 4]>,
    /// Initial position [m].
    pub initial_position: Vec<[f64; 3]>,
    /// Initial velocity [m/s].
    pub initial_velocity: Vec<[f64; 3]>,
    /// Initial Euler angles [rad].
    pub initial_attitude: Vec<[f64; 3]>,
    /// Initial Euler angle rates [rad/s].
    pub initial_attitude_rate: Vec<[f64; 3]>,
    /// 3-D RMSE [m].
    pub rmse_3d: Vec<f64>,
    /// Largest 3-D error [m].
    pub max_error: Vec<f64>,
    /// Final 3-D error [m].
    pub final_error: Vec<f64>,
    /// 3-D settling time [s] (NaN if it never settled).
    pub settling_time: Vec<f64>,
    /// Largest tilt [rad].
    pub max_tilt: Vec<f64>,
    /// Largest 3-D error over the final window [m].
    pub final_window_error: Vec<f64>,
}

impl McTable {
    /// The columns of `runs`.
    pub fn from_runs(runs: &[McRun]) -> Self {
        let mut t = Self::default();
        for r in runs {
            t.push(r);
        }
        t
    }

    /// Number of runs.
    pub fn len(&self) -> usize {
        self.index.len()
    }

    /// True if there is no run.
    pub fn is_empty(&self) -> bool {
        self.index.is_empty()
    }

    /// Appends run `r`.
    pub fn push(&mut self, r: &McRun) {
        let (code, t) = match r.outcome {
            McOutcome::Finished(_) => (0, f64::NAN),
            McOutcome::LostControl { t, .. } => (1, t),
            McOutcome::Diverged { t, .. } => (2, t),
        };
        let m = r.outcome.metrics();
        let metric = |f: fn(&crate::Metrics) -> f64| m.map_or(f64::NAN, f);
        self.index.push(r.index as u64);
        self.seed.push(r.seed);
        self.outcome.push(code);
        self.converged.push(r.converged);
        self.outcome_t.push(t);
        self.mass_scale.push(r.mass_scale);
        self.inertia_scale.push(r.inertia_scale);
        self.thrust_factor_scale.push(r.thrust_factor_scale);
        self.rotor_time_constant.push(r.rotor_time_constant);
        self.wind_mean.push(r.wind_mean);
        self.gust_std.push(r.gust_std);
        self.noise_std.push(r.noise_std);
        let s = &r.initial_state;
        self.initial_position.push(s.position.into());
        self.initial_velocity.push(s.velocity.into());
        self.initial_attitude.push(s.attitude.into());
        self.initial_attitude_rate.push(s.attitude_rate.into());
        self.rmse_3d.push(metric(|m| m.rmse_3d));
        self.max_error.push(metric(|m| m.max_error));
        self.final_error.push(metric(|m| m.final_error));
        self.settling_time
            .push(metric(|m| m.settling_time.unwrap_or(f64::NAN)));
        self.max_tilt.push(metric(|m| m.max_tilt));
        self.final_window_error
            .push(r.final_window_error.unwrap_or(f64::NAN));
    }
}

/// One column of a batch's numbers: one entry per run, in run order.
#[derive(Debug, Clone, PartialEq)]
pub enum McColumn {
    /// Unsigned integers (index, seed).
    U64(Vec<u64>),
    /// Codes (the outcome, an index into [`OUTCOME_NAMES`]).
    U8(Vec<u8>),
    /// Flags.
    Bool(Vec<bool>),
    /// One value per run (NaN where undefined).
    F64(Vec<f64>),
    /// Three values per run (`x, y, z` or `phi, theta, psi`).
    F64x3(Vec<[f64; 3]>),
    /// Four values per run (the noise levels).
    F64x4(Vec<[f64; 4]>),
}

macro_rules! mc_column_from {
    ($($t:ty => $v:ident),+) => {$(
        impl From<Vec<$t>> for McColumn {
            fn from(v: Vec<$t>) -> Self {
                Self::$v(v)
            }
        }
    )+};
}
mc_column_from!(u64 => U64, u8 => U8, bool => Bool, f64 => F64, [f64; 3] => F64x3,
    [f64; 4] => F64x4);

/// The component names of a position-like column.
const XYZ: &[&str] = &["x", "y", "z"];
/// The component names of an attitude-like column.
const EULER: &[&str] = &["phi", "theta", "psi"];
/// The component names of [`McTable::noise_std`].
const NOISE: &[&str] = &["position", "velocity", "attitude", "rate"];

impl McTable {
    /// Every column by its field name, with the names of a vector column's components (empty
    /// for a scalar): a data frame's `<name>_<component>` columns.
    pub fn columns(self) -> Vec<(&'static str, McColumn, &'static [&'static str])> {
        // The destructuring names every field: one added to `McTable` fails to compile here.
        macro_rules! cols { ($($f:ident $(/ $s:ident)?),+) => {{
            let McTable { $($f),+ } = self;
            vec![$((stringify!($f), $f.into(), cols!(@s $($s)?))),+]
        }}; (@s) => { &[] }; (@s $s:ident) => { $s }; }
        cols!(
            index,
            seed,
            outcome,
            converged,
            outcome_t,
            mass_scale,
            inertia_scale / XYZ,
            thrust_factor_scale,
            rotor_time_constant,
            wind_mean / XYZ,
            gust_std,
            noise_std / NOISE,
            initial_position / XYZ,
            initial_velocity / XYZ,
            initial_attitude / EULER,
            initial_attitude_rate / EULER,
            rmse_3d,
            max_error,
            final_error,
            settling_time,
            max_tilt,
            final_window_error
        )
    }
}

/// A [`crate::Metrics`] field's value in an [`McColumn`] (NaN where undefined).
trait NanValue: Copy {
    /// The column of this value over `runs`.
    fn column(runs: &[McRun], f: impl Fn(&crate::Metrics) -> Self) -> McColumn;
}

impl NanValue for f64 {
    fn column(runs: &[McRun], f: impl Fn(&crate::Metrics) -> Self) -> McColumn {
        let v = runs
            .iter()
            .map(|r| r.outcome.metrics().map_or(f64::NAN, &f));
        McColumn::F64(v.collect())
    }
}

impl NanValue for Option<f64> {
    fn column(runs: &[McRun], f: impl Fn(&crate::Metrics) -> Self) -> McColumn {
        f64::column(runs, |m| f(m).unwrap_or(f64::NAN))
    }
}

impl<T: Copy + Into<Option<f64>>> NanValue for [T; 3] {
    fn column(runs: &[McRun], f: impl Fn(&crate::Metrics) -> Self) -> McColumn {
        let row = |m: Option<&crate::Metrics>| {
            let a = m.map(&f);
            std::array::from_fn(|i| a.and_then(|a| a[i].into()).unwrap_or(f64::NAN))
        };
        McColumn::F64x3(runs.iter().map(|r| row(r.outcome.metrics())).collect())
    }
}

/// Every [`crate::Metrics`] field over `runs` (a scalar or a per-axis column, NaN where a run
/// diverged or the metric is undefined), by its name, in declaration order.
pub fn metric_columns(runs: &[McRun]) -> Vec<(&'static str, McColumn)> {
    macro_rules! columns { ($($f:ident),+) => {
        vec![$((stringify!($f), NanValue::column(runs, |m| m.$f))),+]
    }; }
    crate::metric_fields!(columns)
}
