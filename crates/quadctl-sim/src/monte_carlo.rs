//! Batch runs in parallel (rayon): a Monte Carlo over parameter mismatch and wind on top of a
//! base configuration (whose gusts and sensor noise are drawn afresh in every run, and whose
//! timed events every run shares), with a summary.
//!
//! Each run ends in one of three outcomes ([`McOutcome`]): it finished in control; it finished
//! but *lost control* at some sample (3-D position error above
//! [`McConfig::lost_control_distance`], default 5 m, or tilt `acos(cos(phi) cos(theta))` past
//! 90 deg); or its state became NaN or infinite (*diverged*). Independently, the summary counts
//! the runs whose largest 3-D error over the final window (`converged_window`, default the last
//! second) is within 0.1 m and within 0.3 m ([`WITHIN_BOUNDS`]).
//!
//! Run `i` draws its perturbation and its own seed from `Rng::new(batch seed, i)` alone, and the
//! results are collected in index order, so the batch is bit-identical whatever the number of
//! threads or the order in which they pick up runs. So is any part of it: [`run_range`] runs
//! the runs `start..end` alone (one thread, e.g. one chunk on a distributed worker), their
//! results are those runs of the full batch bit for bit, and [`McSummary::from_runs`]
//! summarises the chunks put back together exactly as [`monte_carlo`] does. [`McTable`] holds
//! the per-run numbers as flat arrays (one column per quantity, for numpy and pandas).

use crate::config::{ModelKind, SimConfig};
use crate::dispersion::{Dispersion, Draws};
use crate::disturbance::Mismatch;
use crate::error::{Quantity, SimError};
use crate::metrics::{Metrics, Percentiles};
use crate::rng::Rng;
use crate::runner::simulate;
use crate::sink::NullSink;
use crate::trace::Trace;
use quadctl_core::State;
use rayon::prelude::*;
use std::ops::Range;

/// Largest number of runs of one batch.
pub const MAX_RUNS: usize = 100_000;
/// The bounds [m] of [`McSummary::within`]: the share of runs whose largest 3-D error over the
/// final window is at most each.
pub const WITHIN_BOUNDS: [f64; 2] = [0.1, 0.3];
/// Default [`McConfig::lost_control_distance`] [m].
pub const DEFAULT_LOST_CONTROL_DISTANCE: f64 = 5.0;

/// A Monte Carlo batch. `Clone`; checked by [`McConfig::validate`].
///
/// Run `i` uses `base` with
///
/// ```text
/// mass_scale       = base mass_scale * U[1 - mass_spread, 1 + mass_spread)
/// inertia_scale[j] = base inertia_scale[j] * U[1 - inertia_spread, 1 + inertia_spread)   (each j)
/// wind.mean       += (s cos a, s sin a, 0),  s ~ U[0, wind_speed_max),  a ~ U[0, 2 pi)
/// seed             = a fresh 64-bit draw (gusts and noise of the run)
/// key              = a fresh 64-bit draw, the key of the `dispersion` draws
/// ```
///
/// all drawn from `Rng::new(seed, i)`, then the [`Dispersion`]'s quantities, each from its own
/// stream of `key` (see [`crate::dispersion`]). A run converged if it finished (no non-finite state) and
/// its 3-D tracking error stayed at or below `converged_tolerance` at every sample of the last
/// `converged_window` seconds. It lost control if at some sample its 3-D error exceeded
/// `lost_control_distance` or its tilt exceeded 90 deg.
#[derive(Debug, Clone, PartialEq)]
pub struct McConfig {
    /// The nominal run. Its seed is replaced in every run.
    pub base: SimConfig,
    /// Number of runs, in `[1, MAX_RUNS]`.
    pub runs: usize,
    /// Batch seed (any value).
    pub seed: u64,
    /// Half-width of the relative mass mismatch, finite, in `[0, 0.9]`.
    pub mass_spread: f64,
    /// Half-width of the relative inertia mismatch (each axis independently), finite, in
    /// `[0, 0.9]`.
    pub inertia_spread: f64,
    /// Largest horizontal mean wind speed added to the base wind [m/s], finite, in `[0, 20]`;
    /// when > 0 the base needs some drag (`base.options.drag`).
    pub wind_speed_max: f64,
    /// Convergence tolerance on the 3-D tracking error [m], finite and > 0.
    pub converged_tolerance: f64,
    /// Final window over which the tolerance must hold [s], finite, in `(0, base.duration]`.
    /// Also the window of [`McSummary::within`].
    pub converged_window: f64,
    /// 3-D position error beyond which a run has lost control [m], finite and > 0. Default
    /// [`DEFAULT_LOST_CONTROL_DISTANCE`] (5 m).
    pub lost_control_distance: f64,
    /// Further dispersed quantities (mass and inertia with any law, thrust factor, rotor lag,
    /// gusts, noise, initial state). Default none.
    pub dispersion: Dispersion,
}

impl McConfig {
    /// A batch around `base`: 100 runs, seed 0, mass +-10 %, inertia +-20 %, mean wind up to
    /// 2 m/s (only if `base` has drag, else 0), converged within 0.1 m over the last second,
    /// control lost beyond 5 m.
    ///
    /// The paper's laws have no integral action on position: a mass mismatch `dm` leaves a
    /// steady altitude error of about `g dm / (m k_z)` (`k_z = 5.8 s^-2` with the paper's
    /// weights, i.e. 17 cm for +10 %), so the tolerance is set where a +-10 % mismatch still
    /// counts as converged at its extremes only marginally.
    pub fn new(base: SimConfig) -> Self {
        let has_drag = base.options.drag != [0.0; 3];
        Self {
            base,
            runs: 100,
            seed: 0,
            mass_spread: 0.1,
            inertia_spread: 0.2,
            wind_speed_max: if has_drag { 2.0 } else { 0.0 },
            converged_tolerance: 0.1,
            converged_window: 1.0,
            lost_control_distance: DEFAULT_LOST_CONTROL_DISTANCE,
            dispersion: Dispersion::NONE,
        }
    }

    /// Checks every field (and the base configuration).
    pub fn validate(&self) -> Result<(), SimError> {
        self.base.validate()?;
        if self.runs == 0 || self.runs > MAX_RUNS {
            return Err(SimError::InvalidConfig {
                field: "runs",
                value: self.runs as f64,
                valid: "in [1, 100000]",
            });
        }
        SimError::check(
            "mass_spread",
            self.mass_spread,
            0.0,
            0.9,
            "finite, in [0, 0.9]",
        )?;
        SimError::check(
            "inertia_spread",
            self.inertia_spread,
            0.0,
            0.9,
            "finite, in [0, 0.9]",
        )?;
        SimError::check(
            "wind_speed_max",
            self.wind_speed_max,
            0.0,
            20.0,
            "finite, in [0, 20] [m/s]",
        )?;
        if self.wind_speed_max > 0.0 && self.base.options.drag == [0.0; 3] {
            return Err(SimError::InvalidConfig {
                field: "base.options.drag",
                value: 0.0,
                valid: "> 0 on some axis when wind_speed_max > 0 (wind acts only through drag)",
            });
        }
        SimError::check_positive(
            "converged_tolerance",
            self.converged_tolerance,
            f64::MAX,
            "finite and > 0 [m]",
        )?;
        SimError::check_positive(
            "converged_window",
            self.converged_window,
            self.base.duration,
            "finite, in (0, base.duration] [s]",
        )?;
        SimError::check_positive(
            "lost_control_distance",
            self.lost_control_distance,
            f64::MAX,
            "finite and > 0 [m]",
        )?;
        self.validate_dispersion()
    }

    /// The checks of [`McConfig::dispersion`] that depend on the base run.
    fn validate_dispersion(&self) -> Result<(), SimError> {
        let d = &self.dispersion;
        d.validate()?;
        let base = &self.base;
        if let Some([low, _]) = d.rotor_time_constant.bounds()
            && base.model == ModelKind::Rigid
            && low < 2.0 * base.dt
        {
            return Err(SimError::InvalidConfig {
                field: "dispersion.rotor_time_constant.low",
                value: low,
                valid: ">= 2 dt with the rigid model (explicit integration of the rotor lag)",
            });
        }
        if d.gust_std.bounds().is_some() && base.options.drag == [0.0; 3] {
            return Err(SimError::InvalidConfig {
                field: "base.options.drag",
                value: 0.0,
                valid: "> 0 on some axis when dispersion.gust_std is set (wind acts only through drag)",
            });
        }
        if let Some([_, high]) = d.noise_scale.bounds() {
            let mut loudest = base.options.noise;
            loudest.position_std *= high;
            loudest.velocity_std *= high;
            loudest.attitude_std *= high;
            loudest.rate_std *= high;
            loudest.validate()?;
        }
        if d.disperses_start() {
            d.validate_tilt(&base.start()?.attitude)?;
        }
        Ok(())
    }

    /// The configuration of run `index` (see the type's documentation).
    pub fn run_config(&self, index: usize) -> SimConfig {
        let mut rng = Rng::new(self.seed, index as u64);
        let mut c = self.base.clone();
        let base = self.base.options.mismatch;
        let ms = self.mass_spread;
        let is = self.inertia_spread;
        let mass = base.mass_scale * rng.uniform_in(1.0 - ms, 1.0 + ms);
        let inertia = base
            .inertia_scale
            .map(|s| s * rng.uniform_in(1.0 - is, 1.0 + is));
        c.options.mismatch = Mismatch {
            mass_scale: mass,
            inertia_scale: inertia,
            ..base
        };
        let speed = rng.uniform_in(0.0, self.wind_speed_max);
        let angle = rng.uniform_in(0.0, core::f64::consts::TAU);
        c.options.wind.mean[0] += speed * angle.cos();
        c.options.wind.mean[1] += speed * angle.sin();
        c.seed = rng.next_u64();
        let key = rng.next_u64();
        if self.dispersion != Dispersion::NONE {
            self.disperse(&mut c, &self.dispersion.draw(key));
        }
        c
    }

    /// Applies the dispersion's draws `w` to the run configuration `c`.
    fn disperse(&self, c: &mut SimConfig, w: &Draws) {
        let m = &mut c.options.mismatch;
        m.mass_scale *= w.mass_scale;
        for (s, f) in m.inertia_scale.iter_mut().zip(w.inertia_scale) {
            *s *= f;
        }
        m.thrust_factor_scale *= w.thrust_factor_scale;
        if let Some(tau) = w.rotor_time_constant {
            c.rotor_time_constant = tau;
        }
        if let Some(g) = w.gust_std {
            c.options.wind.gust_std = g;
        }
        let n = &mut c.options.noise;
        n.position_std *= w.noise_scale;
        n.velocity_std *= w.noise_scale;
        n.attitude_std *= w.noise_scale;
        n.rate_std *= w.noise_scale;
        if self.dispersion.disperses_start() {
            // `validate` checked the base start.
            if let Ok(start) = self.base.start() {
                c.initial_state = Some(w.offset(&start));
            }
        }
    }
}

/// Why a run counts as having lost control.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ControlLoss {
    /// The 3-D position error exceeded [`McConfig::lost_control_distance`].
    PositionError,
    /// The tilt `acos(cos(phi) cos(theta))` exceeded 90 deg (`cos(phi) cos(theta) < 0`).
    Tilt,
}

impl ControlLoss {
    /// `"position_error"` or `"tilt"`.
    pub const fn name(self) -> &'static str {
        match self {
            Self::PositionError => "position_error",
            Self::Tilt => "tilt",
        }
    }
}

/// How one run of a batch ended.
///
/// `Finished` is much larger than `Diverged` (clippy's `large_enum_variant`); the values live in
/// one `Vec` per batch, read once, so the padding costs a few hundred bytes per run and boxing
/// would only add an allocation per run.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum McOutcome {
    /// The run finished and stayed in control at every sample; its metrics.
    Finished(Metrics),
    /// The run finished (every state finite) but lost control: at sample time `t` the error or
    /// the tilt first went past its bound.
    LostControl {
        /// Its metrics.
        metrics: Metrics,
        /// First sample time past the bound [s].
        t: f64,
        /// Which bound.
        cause: ControlLoss,
    },
    /// The plant state became non-finite at `t`.
    Diverged {
        /// Time [s].
        t: f64,
        /// Which quantity.
        quantity: Quantity,
    },
}

impl McOutcome {
    /// The metrics if the run finished (in control or not).
    pub fn metrics(&self) -> Option<&Metrics> {
        match self {
            Self::Finished(m) | Self::LostControl { metrics: m, .. } => Some(m),
            Self::Diverged { .. } => None,
        }
    }

    /// `"finished"`, `"lost_control"` or `"diverged"`.
    pub const fn name(&self) -> &'static str {
        match self {
            Self::Finished(_) => "finished",
            Self::LostControl { .. } => "lost_control",
            Self::Diverged { .. } => "diverged",
        }
    }
}

/// One run of a batch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct McRun {
    /// Run index `i`.
    pub index: usize,
    /// The run's own seed (gusts, noise).
    pub seed: u64,
    /// Plant mass / model mass.
    pub mass_scale: f64,
    /// Plant inertia / model inertia per axis.
    pub inertia_scale: [f64; 3],
    /// Plant thrust factor / model thrust factor.
    pub thrust_factor_scale: f64,
    /// Rotor time constant of the run [s].
    pub rotor_time_constant: f64,
    /// Mean wind of the run [m/s].
    pub wind_mean: [f64; 3],
    /// Gust standard deviation of the run [m/s].
    pub gust_std: f64,
    /// Sensor noise of the run: position [m], velocity [m/s], attitude [rad], rate [rad/s]
    /// standard deviations.
    pub noise_std: [f64; 4],
    /// Initial state of the run.
    pub initial_state: State<f64>,
    /// How it ended.
    pub outcome: McOutcome,
    /// Largest 3-D error over the final window (`converged_window`) [m]; `None` if it diverged.
    pub final_window_error: Option<f64>,
    /// Whether it converged: `final_window_error <= converged_tolerance` (see [`McConfig`]).
    pub converged: bool,
}

/// How many runs stayed within `bound` over the final window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Within {
    /// The bound on the largest 3-D error over the final window [m].
    pub bound: f64,
    /// Number of runs at or below it (diverged runs never are).
    pub count: usize,
    /// `count / runs`.
    pub share: f64,
}

/// The summary of a batch.
#[derive(Debug, Clone, PartialEq)]
pub struct McSummary {
    /// Number of runs.
    pub runs: usize,
    /// Number of runs that converged.
    pub converged: usize,
    /// Number of runs whose state became non-finite.
    pub diverged: usize,
    /// Number of runs that finished but lost control ([`McOutcome::LostControl`]).
    pub lost_control: usize,
    /// The bound of `lost_control` on the 3-D error [m] ([`McConfig::lost_control_distance`]).
    pub lost_control_distance: f64,
    /// `converged / runs`.
    pub converged_share: f64,
    /// `diverged / runs`.
    pub diverged_share: f64,
    /// `lost_control / runs`.
    pub lost_control_share: f64,
    /// The runs within 0.1 m and within 0.3 m over the final window ([`WITHIN_BOUNDS`]).
    pub within: [Within; 2],
    /// Percentiles of the 3-D RMSE [m] over the finished runs (`None` if none finished).
    pub rmse_3d: Option<Percentiles>,
    /// Percentiles of the 3-D settling time [s] over the runs that settled.
    pub settling_time: Option<Percentiles>,
    /// Percentiles of the final 3-D error [m] over the finished runs.
    pub final_error: Option<Percentiles>,
    /// Percentiles of the largest tilt [rad] over the finished runs.
    pub max_tilt: Option<Percentiles>,
    /// Every run, in index order.
    pub results: Vec<McRun>,
}

/// Runs the batch on the current rayon pool (use `ThreadPool::install` to choose the threads)
/// and summarises it. Errors: a configuration error before anything runs; a run that fails for
/// a reason other than divergence (which is an outcome, not an error).
pub fn monte_carlo(mc: &McConfig) -> Result<McSummary, SimError> {
    mc.validate()?;
    let results: Vec<McRun> = (0..mc.runs)
        .into_par_iter()
        .map(|i| run_one(mc, i))
        .collect::<Result<_, _>>()?;
    Ok(McSummary::from_runs(mc, results))
}

/// Runs the runs `range` of the batch `mc` on the calling thread, in index order: the same
/// results, bit for bit, as those runs of [`monte_carlo`] (each run depends only on `mc` and its
/// index). For chunks on distributed workers; put the chunks back in order and summarise them
/// with [`McSummary::from_runs`].
///
/// Errors: a configuration error (as [`monte_carlo`]); [`SimError::InvalidArgument`] `"range"`
/// unless `start < end <= mc.runs`; a run that fails other than by diverging.
///
/// ```
/// use quadctl_core::LawKind;
/// use quadctl_sim::{McConfig, Scenario, SimConfig, monte_carlo::run_range};
/// let base = SimConfig { duration: 2.0, ..SimConfig::paper(Scenario::Step, LawKind::InverseOptimal) };
/// let mc = McConfig { runs: 4, converged_window: 0.5, ..McConfig::new(base) };
/// let chunk = run_range(&mc, 2..4)?;
/// assert_eq!((chunk.len(), chunk[0].index), (2, 2));
/// # Ok::<(), quadctl_sim::SimError>(())
/// ```
pub fn run_range(mc: &McConfig, range: Range<usize>) -> Result<Vec<McRun>, SimError> {
    mc.validate()?;
    if !(range.start < range.end && range.end <= mc.runs) {
        return Err(SimError::InvalidArgument {
            name: "range",
            value: range.end as f64,
            valid: "start..end with start < end <= runs",
        });
    }
    range.map(|i| run_one(mc, i)).collect()
}

impl McSummary {
    /// The summary of the batch `mc` from its runs `results` (all of them, in index order, as
    /// [`monte_carlo`] and the concatenated chunks of [`run_range`] give them).
    pub fn from_runs(mc: &McConfig, results: Vec<McRun>) -> Self {
        let finished = || results.iter().filter_map(|r| r.outcome.metrics());
        let runs = results.len();
        let share = |n: usize| n as f64 / runs.max(1) as f64;
        let converged = results.iter().filter(|r| r.converged).count();
        let diverged = runs - finished().count();
        let lost_control = results
            .iter()
            .filter(|r| matches!(r.outcome, McOutcome::LostControl { .. }))
            .count();
        let within = WITHIN_BOUNDS.map(|bound| {
            let count = results
                .iter()
                .filter(|r| r.final_window_error.is_some_and(|e| e <= bound))
                .count();
            Within {
                bound,
                count,
                share: share(count),
            }
        });
        Self {
            runs,
            converged,
            diverged,
            lost_control,
            lost_control_distance: mc.lost_control_distance,
            converged_share: share(converged),
            diverged_share: share(diverged),
            lost_control_share: share(lost_control),
            within,
            rmse_3d: Percentiles::of(finished().map(|m| m.rmse_3d)),
            settling_time: Percentiles::of(finished().filter_map(|m| m.settling_time)),
            final_error: Percentiles::of(finished().map(|m| m.final_error)),
            max_tilt: Percentiles::of(finished().map(|m| m.max_tilt)),
            results,
        }
    }
}

fn run_one(mc: &McConfig, index: usize) -> Result<McRun, SimError> {
    let config = mc.run_config(index);
    let initial_state = config.start()?;
    let (outcome, final_window_error) = match simulate(&config, &mut NullSink) {
        Ok(run) => {
            let metrics = run.metrics;
            let outcome = match control_loss(&run.trace, mc.lost_control_distance) {
                None => McOutcome::Finished(metrics),
                Some((t, cause)) => McOutcome::LostControl { metrics, t, cause },
            };
            let window_error = final_window_error(&run.trace, mc.converged_window);
            (outcome, window_error)
        }
        Err(SimError::NonFinite { t, quantity }) => (McOutcome::Diverged { t, quantity }, None),
        Err(e) => return Err(e),
    };
    let converged = final_window_error.is_some_and(|e| e <= mc.converged_tolerance);
    Ok(McRun {
        index,
        seed: config.seed,
        mass_scale: config.options.mismatch.mass_scale,
        inertia_scale: config.options.mismatch.inertia_scale,
        thrust_factor_scale: config.options.mismatch.thrust_factor_scale,
        rotor_time_constant: config.rotor_time_constant,
        wind_mean: config.options.wind.mean,
        gust_std: config.options.wind.gust_std,
        noise_std: {
            let n = &config.options.noise;
            [n.position_std, n.velocity_std, n.attitude_std, n.rate_std]
        },
        initial_state,
        outcome,
        final_window_error,
        converged,
    })
}

/// The 3-D error `|e_k|` of sample `k` (`None` past the end).
fn error_norm(trace: &Trace, k: usize) -> Option<f64> {
    trace
        .error(k)
        .map(|e| (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt())
}

/// The largest 3-D error over the samples with `t >= t_end - window` (`None` for an empty
/// trace). A NaN error (never in a finished run) makes it NaN, which no bound accepts.
fn final_window_error(trace: &Trace, window: f64) -> Option<f64> {
    let &t_end = trace.t.last()?;
    (0..trace.len())
        .rev()
        .take_while(|&k| trace.t[k] >= t_end - window - 1e-12)
        .map(|k| error_norm(trace, k).unwrap_or(f64::NAN))
        .reduce(|a, b| {
            if a.is_nan() || b.is_nan() {
                f64::NAN
            } else {
                a.max(b)
            }
        })
}

/// The first sample at which the 3-D error exceeds `distance` or the tilt exceeds 90 deg
/// (`cos(phi) cos(theta) < 0`), with its time and which bound; `None` if there is none.
fn control_loss(trace: &Trace, distance: f64) -> Option<(f64, ControlLoss)> {
    (0..trace.len()).find_map(|k| {
        let upside_down = |a: &[f64; 3]| a[0].cos() * a[1].cos() < 0.0;
        let cause = if error_norm(trace, k).is_some_and(|e| e > distance) {
            ControlLoss::PositionError
        } else if trace.attitude.get(k).is_some_and(upside_down) {
            ControlLoss::Tilt
        } else {
            return None;
        };
        Some((trace.t[k], cause))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Scenario;
    use quadctl_core::LawKind;

    fn small() -> McConfig {
        let mut base = SimConfig::paper(Scenario::Step, LawKind::InverseOptimal);
        base.duration = 8.0;
        base.options.drag = [0.1; 3];
        McConfig {
            runs: 6,
            ..McConfig::new(base)
        }
    }

    #[test]
    fn run_configs_depend_only_on_seed_and_index() {
        let mc = small();
        let a = mc.run_config(3);
        assert_eq!(a, mc.run_config(3));
        assert_ne!(a, mc.run_config(4));
        assert_ne!(
            a,
            McConfig {
                seed: 1,
                ..mc.clone()
            }
            .run_config(3)
        );
        let s = a.options.mismatch.mass_scale;
        assert!((0.9..1.1).contains(&s), "{s}");
        let w = a.options.wind.mean;
        assert!((w[0] * w[0] + w[1] * w[1]).sqrt() < 2.0 && w[2] == 0.0);
    }

    #[test]
    fn summary_counts_and_nominal_run_converges() {
        let mc = McConfig {
            mass_spread: 0.0,
            inertia_spread: 0.0,
            wind_speed_max: 0.0,
            ..small()
        };
        let s = monte_carlo(&mc).unwrap();
        assert_eq!(
            (s.runs, s.converged, s.diverged, s.lost_control),
            (6, 6, 0, 0)
        );
        assert_eq!(s.converged_share, 1.0);
        assert_eq!(s.within.map(|w| (w.count, w.share)), [(6, 1.0), (6, 1.0)]);
        assert!(s.results.iter().all(|r| r.outcome.name() == "finished"));
        assert_eq!(
            s.results.iter().map(|r| r.index).collect::<Vec<_>>(),
            (0..6).collect::<Vec<_>>()
        );
        // Without any perturbation every run is the nominal one: identical RMSE.
        let p = s.rmse_3d.unwrap();
        assert_eq!(p.min, p.max);
    }

    #[test]
    fn validate_names_fields() {
        let mc = small();
        let field = |m: McConfig| match m.validate() {
            Err(SimError::InvalidConfig { field, .. }) => field,
            other => panic!("{other:?}"),
        };
        assert_eq!(
            field(McConfig {
                runs: 0,
                ..mc.clone()
            }),
            "runs"
        );
        assert_eq!(
            field(McConfig {
                mass_spread: 1.0,
                ..mc.clone()
            }),
            "mass_spread"
        );
        assert_eq!(
            field(McConfig {
                converged_window: 100.0,
                ..mc.clone()
            }),
            "converged_window"
        );
        let mut no_drag = mc.clone();
        no_drag.base.options.drag = [0.0; 3];
        assert_eq!(field(no_drag), "base.options.drag");
        assert_eq!(
            field(McConfig {
                lost_control_distance: 0.0,
                ..mc.clone()
            }),
            "lost_control_distance"
        );
    }

    #[test]
    fn convergence_window() {
        let mut tr = Trace::default();
        for k in 0..=10 {
            tr.t.push(k as f64 * 0.1);
            tr.position.push([if k < 6 { 1.0 } else { 0.05 }, 0.0, 0.0]);
            tr.position_ref.push([0.0; 3]);
        }
        // Last 0.4 s (samples 6..=10) within 0.05; last 0.5 s includes sample 5.
        assert_eq!(final_window_error(&tr, 0.4), Some(0.05));
        assert_eq!(final_window_error(&tr, 0.5), Some(1.0));
        assert_eq!(final_window_error(&Trace::default(), 1.0), None);
    }

    #[test]
    fn control_loss_finds_the_first_sample_past_either_bound() {
        let mut tr = Trace::default();
        for k in 0..=10 {
            tr.t.push(k as f64 * 0.1);
            tr.position.push([if k >= 7 { 6.0 } else { 0.0 }, 0.0, 0.0]);
            tr.position_ref.push([0.0; 3]);
            // Pitch past 90 deg from sample 4 on (cos(phi) cos(theta) < 0).
            let pitch = if k >= 4 { 1.6 } else { 0.3 };
            tr.attitude.push([0.0, pitch, 2.0]);
        }
        assert_eq!(control_loss(&tr, 5.0), Some((tr.t[4], ControlLoss::Tilt)));
        // Roll and pitch both past 90 deg: upright again (cos * cos > 0), so only the error.
        for a in &mut tr.attitude {
            a[0] = a[1];
        }
        assert_eq!(
            control_loss(&tr, 5.0),
            Some((tr.t[7], ControlLoss::PositionError))
        );
        assert_eq!(control_loss(&tr, 6.5), None);
        assert_eq!(ControlLoss::Tilt.name(), "tilt");
    }

    /// A battery that sags to 20 % of its thrust factor at t = 1 s: the largest thrust is then
    /// 0.2 x 39.3 = 7.9 N < m g, the vehicle falls at >= 1.9 m/s^2 and passes 5 m of error
    /// (from about 0 at t = 1 s) before t = 1 + sqrt(2 * 5 / 1.9) = 3.3 s. Every run loses
    /// control by position error, none diverges, none is within 0.3 m at the end.
    #[test]
    fn a_thrust_collapse_is_lost_control_not_divergence() {
        let mut mc = McConfig {
            runs: 4,
            mass_spread: 0.05,
            ..small()
        };
        mc.base.events =
            crate::events::Events::new(&[crate::events::Event::thrust_factor_step(1.0, 0.2)])
                .unwrap();
        let s = monte_carlo(&mc).unwrap();
        assert_eq!(
            (s.runs, s.diverged, s.lost_control, s.converged),
            (4, 0, 4, 0)
        );
        assert_eq!((s.lost_control_share, s.diverged_share), (1.0, 0.0));
        assert_eq!(s.lost_control_distance, DEFAULT_LOST_CONTROL_DISTANCE);
        assert_eq!(s.within.map(|w| (w.bound, w.count)), [(0.1, 0), (0.3, 0)]);
        for r in &s.results {
            match r.outcome {
                McOutcome::LostControl { t, cause, .. } => {
                    assert_eq!(cause, ControlLoss::PositionError);
                    assert!((1.0..3.3).contains(&t), "t = {t}");
                }
                other => panic!("expected LostControl, got {}", other.name()),
            }
            assert!(r.final_window_error.is_some_and(|e| e > 5.0));
        }
        // Falling at most g for the 7 s left stays within 0.5 g 7^2 = 240 m: a 1 km bound holds.
        let lenient = McConfig {
            lost_control_distance: 1e3,
            ..mc.clone()
        };
        assert_eq!(monte_carlo(&lenient).unwrap().lost_control, 0);
    }
}
