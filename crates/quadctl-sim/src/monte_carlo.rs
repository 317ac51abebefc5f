//! Batch runs in parallel (rayon): a Monte Carlo over parameter mismatch and wind on top of a
//! base configuration (whose gusts and sensor noise are drawn afresh in every run), with a
//! summary.
//!
//! Run `i` draws its perturbation and its own seed from `Rng::new(batch seed, i)` alone, and the
//! results are collected in index order, so the batch is bit-identical whatever the number of
//! threads or the order in which they pick up runs.

use crate::config::SimConfig;
use crate::disturbance::Mismatch;
use crate::error::{Quantity, SimError};
use crate::metrics::{Metrics, Percentiles};
use crate::rng::Rng;
use crate::runner::simulate;
use crate::sink::NullSink;
use crate::trace::Trace;
use rayon::prelude::*;

/// Largest number of runs of one batch.
pub const MAX_RUNS: usize = 100_000;

/// A Monte Carlo batch. `Copy`; checked by [`McConfig::validate`].
///
/// Run `i` uses `base` with
///
/// ```text
/// mass_scale       = base mass_scale * U[1 - mass_spread, 1 + mass_spread)
/// inertia_scale[j] = base inertia_scale[j] * U[1 - inertia_spread, 1 + inertia_spread)   (each j)
/// wind.mean       += (s cos a, s sin a, 0),  s ~ U[0, wind_speed_max),  a ~ U[0, 2 pi)
/// seed             = a fresh 64-bit draw (gusts and noise of the run)
/// ```
///
/// all drawn from `Rng::new(seed, i)`. A run converged if it finished (no non-finite state) and
/// its 3-D tracking error stayed at or below `converged_tolerance` at every sample of the last
/// `converged_window` seconds.
#[derive(Debug, Clone, Copy, PartialEq)]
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
    pub converged_window: f64,
}

impl McConfig {
    /// A batch around `base`: 100 runs, seed 0, mass +-10 %, inertia +-20 %, mean wind up to
    /// 2 m/s (only if `base` has drag, else 0), converged within 0.1 m over the last second.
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
        SimError::check_above(
            "converged_tolerance",
            self.converged_tolerance,
            0.0,
            f64::MAX,
            "finite and > 0 [m]",
        )?;
        SimError::check_above(
            "converged_window",
            self.converged_window,
            0.0,
            self.base.duration,
            "finite, in (0, base.duration] [s]",
        )
    }

    /// The configuration of run `index` (see the type's documentation).
    pub fn run_config(&self, index: usize) -> SimConfig {
        let mut rng = Rng::new(self.seed, index as u64);
        let mut c = self.base;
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
        };
        let speed = rng.uniform_in(0.0, self.wind_speed_max);
        let angle = rng.uniform_in(0.0, core::f64::consts::TAU);
        c.options.wind.mean[0] += speed * angle.cos();
        c.options.wind.mean[1] += speed * angle.sin();
        c.seed = rng.next_u64();
        c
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
    /// The run finished; its metrics.
    Finished(Metrics),
    /// The plant state became non-finite at `t`.
    Diverged {
        /// Time [s].
        t: f64,
        /// Which quantity.
        quantity: Quantity,
    },
}

impl McOutcome {
    /// The metrics if the run finished.
    pub fn metrics(&self) -> Option<&Metrics> {
        match self {
            Self::Finished(m) => Some(m),
            Self::Diverged { .. } => None,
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
    /// Mean wind of the run [m/s].
    pub wind_mean: [f64; 3],
    /// How it ended.
    pub outcome: McOutcome,
    /// Whether it converged (see [`McConfig`]).
    pub converged: bool,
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
    /// `converged / runs`.
    pub converged_share: f64,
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
    let finished = || results.iter().filter_map(|r| r.outcome.metrics());
    let converged = results.iter().filter(|r| r.converged).count();
    let diverged = results.len() - finished().count();
    Ok(McSummary {
        runs: results.len(),
        converged,
        diverged,
        converged_share: converged as f64 / results.len() as f64,
        rmse_3d: Percentiles::of(finished().map(|m| m.rmse_3d)),
        settling_time: Percentiles::of(finished().filter_map(|m| m.settling_time)),
        final_error: Percentiles::of(finished().map(|m| m.final_error)),
        max_tilt: Percentiles::of(finished().map(|m| m.max_tilt)),
        results,
    })
}

fn run_one(mc: &McConfig, index: usize) -> Result<McRun, SimError> {
    let config = mc.run_config(index);
    let (outcome, converged) = match simulate(&config, &mut NullSink) {
        Ok(run) => {
            let ok = converged(&run.trace, mc.converged_tolerance, mc.converged_window);
            (McOutcome::Finished(run.metrics), ok)
        }
        Err(SimError::NonFinite { t, quantity }) => (McOutcome::Diverged { t, quantity }, false),
        Err(e) => return Err(e),
    };
    Ok(McRun {
        index,
        seed: config.seed,
        mass_scale: config.options.mismatch.mass_scale,
        inertia_scale: config.options.mismatch.inertia_scale,
        wind_mean: config.options.wind.mean,
        outcome,
        converged,
    })
}

/// True if the 3-D error is at most `tolerance` at every sample with `t >= t_end - window`.
fn converged(trace: &Trace, tolerance: f64, window: f64) -> bool {
    let Some(&t_end) = trace.t.last() else {
        return false;
    };
    (0..trace.len())
        .rev()
        .take_while(|&k| trace.t[k] >= t_end - window - 1e-12)
        .all(|k| {
            trace
                .error(k)
                .is_some_and(|e| (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt() <= tolerance)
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
        assert_ne!(a, McConfig { seed: 1, ..mc }.run_config(3));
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
        assert_eq!((s.runs, s.converged, s.diverged), (6, 6, 0));
        assert_eq!(s.converged_share, 1.0);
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
        assert_eq!(field(McConfig { runs: 0, ..mc }), "runs");
        assert_eq!(
            field(McConfig {
                mass_spread: 1.0,
                ..mc
            }),
            "mass_spread"
        );
        assert_eq!(
            field(McConfig {
                converged_window: 100.0,
                ..mc
            }),
            "converged_window"
        );
        let mut no_drag = mc;
        no_drag.base.options.drag = [0.0; 3];
        assert_eq!(field(no_drag), "base.options.drag");
    }

    #[test]
    fn convergence_window() {
        let mut tr = Trace::default();
        for k in 0..=10 {
            tr.t.push(k as f64 * 0.1);
            tr.position.push([if k < 6 { 1.0 } else { 0.05 }, 0.0, 0.0]);
            tr.position_ref.push([0.0; 3]);
        }
        // Last 0.4 s (samples 6..=10) within 0.1; last 0.5 s includes sample 5.
        assert!(converged(&tr, 0.1, 0.4));
        assert!(!converged(&tr, 0.1, 0.5));
        assert!(!converged(&Trace::default(), 0.1, 1.0));
    }
}
