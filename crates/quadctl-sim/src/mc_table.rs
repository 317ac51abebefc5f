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
