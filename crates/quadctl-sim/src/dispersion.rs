//! What a Monte Carlo batch disperses beyond its legacy spreads: mass, inertia, thrust factor,
//! rotor lag, gusts, sensor noise and the initial state, each with a [`Distribution`] (fixed,
//! uniform, or normal truncated to bounds).
//!
//! Each quantity draws from its own stream, `Rng::new(run key, stream)`, the run key coming
//! from `(batch seed, run index)` alone (see [`crate::monte_carlo`]): a run's draws do not depend
//! on the other runs, on the thread that ran it, or on which other quantities are dispersed.

use crate::config::MAX_INITIAL_TILT;
use crate::error::SimError;
use crate::rng::Rng;
use nalgebra::Vector3;
use quadctl_core::State;

/// Redraws of a truncated normal before it falls back to clamping the last draw.
pub const MAX_REDRAWS: usize = 64;

/// The law of one dispersed quantity. Default [`Distribution::Fixed`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Distribution {
    /// Not dispersed: the base value.
    #[default]
    Fixed,
    /// Uniform on `[low, high)` (`low < high`, both finite).
    Uniform {
        /// Lower bound.
        low: f64,
        /// Upper bound.
        high: f64,
    },
    /// Normal `N(mean, std^2)` truncated to `[low, high]`: redrawn until inside (at most
    /// [`MAX_REDRAWS`] times, then the last draw clamped). `std >= 0`, `low <= mean <= high`,
    /// all finite.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation (not the variance), >= 0.
        std: f64,
        /// Lower bound.
        low: f64,
        /// Upper bound.
        high: f64,
    },
}

impl Distribution {
    /// `Uniform { low, high }`.
    pub const fn uniform(low: f64, high: f64) -> Self {
        Self::Uniform { low, high }
    }

    /// `Normal { mean, std, low, high }`.
    pub const fn normal(mean: f64, std: f64, low: f64, high: f64) -> Self {
        Self::Normal {
            mean,
            std,
            low,
            high,
        }
    }

    /// The bounds the draws stay in, or `None` if fixed.
    pub fn bounds(&self) -> Option<[f64; 2]> {
        match *self {
            Self::Fixed => None,
            Self::Uniform { low, high } | Self::Normal { low, high, .. } => Some([low, high]),
        }
    }

    /// One draw from `rng`, or `fixed` if not dispersed.
    pub fn draw(&self, rng: &mut Rng, fixed: f64) -> f64 {
        match *self {
            Self::Fixed => fixed,
            Self::Uniform { low, high } => rng.uniform_in(low, high),
            Self::Normal {
                mean,
                std,
                low,
                high,
            } => {
                let mut x = mean;
                for _ in 0..MAX_REDRAWS {
                    x = mean + std * rng.normal();
                    if (low..=high).contains(&x) {
                        return x;
                    }
                }
                x.clamp(low, high)
            }
        }
    }

    /// Checks the law's own parameters, before any quantity's range: each finite (NaN means
    /// not given), `low < high`, and for a normal `std >= 0` and `low <= mean <= high`, in that
    /// order. The error names the parameter as `Uniform.<param>` or `Normal.<param>`.
    pub fn check_law(&self) -> Result<(), LawError> {
        let (law, params): (_, &[(&'static str, f64)]) = match *self {
            Self::Fixed => return Ok(()),
            Self::Uniform { low, high } => ("Uniform", &[("low", low), ("high", high)]),
            Self::Normal {
                mean,
                std,
                low,
                high,
            } => (
                "Normal",
                &[("mean", mean), ("std", std), ("low", low), ("high", high)],
            ),
        };
        if let Some(&(param, value)) = params.iter().find(|(_, v)| !v.is_finite()) {
            return Err(match value.is_nan() {
                true => LawError::Missing { law, param },
                false => LawError::NotFinite { law, param, value },
            });
        }
        if let Self::Normal { std, .. } = *self
            && std < 0.0
        {
            return Err(LawError::NegativeStd { std });
        }
        let Some([low, high]) = self.bounds() else {
            return Ok(());
        };
        if high <= low {
            return Err(LawError::Empty { law, low, high });
        }
        match *self {
            Self::Normal { mean, .. } if !(low..=high).contains(&mean) => {
                Err(LawError::MeanOutside { mean, low, high })
            }
            _ => Ok(()),
        }
    }

    /// Checks the parameters against the quantity's `range`; errors name `names.low`,
    /// `names.high`, `names.mean` or `names.std`.
    fn validate(&self, q: &Quantity) -> Result<(), SimError> {
        let [lo, hi] = q.range;
        let Some([low, high]) = self.bounds() else {
            return Ok(());
        };
        if let Self::Normal { mean, std, .. } = *self {
            SimError::check(
                q.std,
                std,
                0.0,
                hi - lo,
                "finite, >= 0, at most the range's width",
            )?;
            SimError::check(q.mean, mean, low, high, "finite, in [low, high]")?;
        }
        SimError::check(q.low, low, lo, hi, q.valid)?;
        SimError::check(q.high, high, lo, hi, q.valid)?;
        if high <= low {
            return Err(SimError::InvalidConfig {
                field: q.high,
                value: high,
                valid: "> low",
            });
        }
        Ok(())
    }
}

/// Why the parameters of a [`Distribution`] are not a law ([`Distribution::check_law`]); the
/// message names the parameter as the bindings spell it, `Uniform.high`, `Normal.std`, ...
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum LawError {
    /// A parameter was not given (NaN).
    #[error("{law}.{param}: required, a finite real number")]
    Missing {
        /// `"Uniform"` or `"Normal"`.
        law: &'static str,
        /// The parameter's name.
        param: &'static str,
    },
    /// A parameter is infinite.
    #[error("{law}.{param} = {value}: must be finite")]
    NotFinite {
        /// `"Uniform"` or `"Normal"`.
        law: &'static str,
        /// The parameter's name.
        param: &'static str,
        /// Its value.
        value: f64,
    },
    /// A normal's standard deviation is negative.
    #[error("Normal.std = {std}: must be >= 0")]
    NegativeStd {
        /// The standard deviation.
        std: f64,
    },
    /// `high <= low`.
    #[error("{law}.high = {high}: must be > low = {low}")]
    Empty {
        /// `"Uniform"` or `"Normal"`.
        law: &'static str,
        /// Lower bound.
        low: f64,
        /// Upper bound.
        high: f64,
    },
    /// A normal's mean is outside its bounds.
    #[error("Normal.mean = {mean}: must be in [low, high] = [{low}, {high}]")]
    MeanOutside {
        /// The mean.
        mean: f64,
        /// Lower bound.
        low: f64,
        /// Upper bound.
        high: f64,
    },
}

/// The names and the admissible range of one dispersed quantity.
struct Quantity {
    low: &'static str,
    high: &'static str,
    mean: &'static str,
    std: &'static str,
    range: [f64; 2],
    valid: &'static str,
}

/// `Quantity` of the field `dispersion.$name`.
macro_rules! quantity {
    ($name:literal, $lo:expr, $hi:expr, $valid:literal) => {
        Quantity {
            low: concat!("dispersion.", $name, ".low"),
            high: concat!("dispersion.", $name, ".high"),
            mean: concat!("dispersion.", $name, ".mean"),
            std: concat!("dispersion.", $name, ".std"),
            range: [$lo, $hi],
            valid: $valid,
        }
    };
}

const MASS: Quantity = quantity!("mass_scale", 0.1, 10.0, "finite, in [0.1, 10]");
const INERTIA: Quantity = quantity!("inertia_scale", 0.1, 10.0, "finite, in [0.1, 10]");
const THRUST: Quantity = quantity!("thrust_factor_scale", 0.1, 2.0, "finite, in [0.1, 2]");
const LAG: Quantity = quantity!("rotor_time_constant", 1e-3, 1.0, "finite, in [1e-3, 1] [s]");
const GUST: Quantity = quantity!("gust_std", 0.0, 50.0, "finite, in [0, 50] [m/s]");
const NOISE: Quantity = quantity!("noise_scale", 0.0, 10.0, "finite, in [0, 10]");
const POSITION: Quantity = quantity!(
    "initial_position",
    -100.0,
    100.0,
    "finite, in [-100, 100] [m]"
);
const VELOCITY: Quantity = quantity!(
    "initial_velocity",
    -20.0,
    20.0,
    "finite, in [-20, 20] [m/s]"
);
const ATTITUDE: Quantity = quantity!("initial_attitude", -1.0, 1.0, "finite, in [-1, 1] [rad]");
const RATE: Quantity = quantity!(
    "initial_attitude_rate",
    -10.0,
    10.0,
    "finite, in [-10, 10] [rad/s]"
);

/// The dispersed quantities of a batch, each [`Distribution::Fixed`] by default. Scales multiply
/// the base run's value (and the legacy spreads' draws); the rotor time constant and the gust
/// level replace it; the initial-state offsets are added to the base run's initial state, each
/// component drawn independently from the same law.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Dispersion {
    /// Plant mass scale, bounds in `[0.1, 10]`, multiplied on top of `McConfig::mass_spread`'s
    /// draw.
    pub mass_scale: Distribution,
    /// Plant inertia scale per axis (drawn per axis), bounds in `[0.1, 10]`, on top of
    /// `inertia_spread`'s.
    pub inertia_scale: Distribution,
    /// Plant thrust factor scale `b / b_model`, bounds in `[0.1, 2]`.
    pub thrust_factor_scale: Distribution,
    /// Rotor time constant [s], bounds in `[1e-3, 1]` (rigid model: `low >= 2 dt`).
    pub rotor_time_constant: Distribution,
    /// Gust standard deviation [m/s], bounds in `[0, 50]`; needs some drag.
    pub gust_std: Distribution,
    /// Scale of every sensor noise standard deviation of the base run, bounds in `[0, 10]`
    /// (the scaled levels must stay within their own ranges).
    pub noise_scale: Distribution,
    /// Offset of each initial position component [m], bounds in `[-100, 100]`.
    pub initial_position: Distribution,
    /// Offset of each initial velocity component [m/s], bounds in `[-20, 20]`.
    pub initial_velocity: Distribution,
    /// Offset of each initial Euler angle [rad], bounds in `[-1, 1]` (roll and pitch must stay
    /// within 1.5 rad).
    pub initial_attitude: Distribution,
    /// Offset of each initial Euler angle rate [rad/s], bounds in `[-10, 10]`.
    pub initial_attitude_rate: Distribution,
}

/// One run's draws of a [`Dispersion`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Draws {
    /// Mass scale (1 if fixed).
    pub mass_scale: f64,
    /// Inertia scale per axis (1 if fixed).
    pub inertia_scale: [f64; 3],
    /// Thrust factor scale (1 if fixed).
    pub thrust_factor_scale: f64,
    /// Rotor time constant [s] (`None` if fixed).
    pub rotor_time_constant: Option<f64>,
    /// Gust standard deviation [m/s] (`None` if fixed).
    pub gust_std: Option<f64>,
    /// Noise scale (1 if fixed).
    pub noise_scale: f64,
    /// Initial position offset [m].
    pub initial_position: [f64; 3],
    /// Initial velocity offset [m/s].
    pub initial_velocity: [f64; 3],
    /// Initial Euler angle offset [rad].
    pub initial_attitude: [f64; 3],
    /// Initial Euler angle rate offset [rad/s].
    pub initial_attitude_rate: [f64; 3],
}

impl Dispersion {
    /// No dispersion.
    pub const NONE: Self = Self {
        mass_scale: Distribution::Fixed,
        inertia_scale: Distribution::Fixed,
        thrust_factor_scale: Distribution::Fixed,
        rotor_time_constant: Distribution::Fixed,
        gust_std: Distribution::Fixed,
        noise_scale: Distribution::Fixed,
        initial_position: Distribution::Fixed,
        initial_velocity: Distribution::Fixed,
        initial_attitude: Distribution::Fixed,
        initial_attitude_rate: Distribution::Fixed,
    };

    /// True if the initial state is dispersed.
    pub fn disperses_start(&self) -> bool {
        [
            self.initial_position,
            self.initial_velocity,
            self.initial_attitude,
            self.initial_attitude_rate,
        ]
        .iter()
        .any(|d| *d != Distribution::Fixed)
    }

    /// Checks every distribution's parameters and bounds (errors name
    /// `"dispersion.<field>.low"`, `.high`, `.mean`, `.std`).
    pub fn validate(&self) -> Result<(), SimError> {
        for (d, q) in [
            (&self.mass_scale, &MASS),
            (&self.inertia_scale, &INERTIA),
            (&self.thrust_factor_scale, &THRUST),
            (&self.rotor_time_constant, &LAG),
            (&self.gust_std, &GUST),
            (&self.noise_scale, &NOISE),
            (&self.initial_position, &POSITION),
            (&self.initial_velocity, &VELOCITY),
            (&self.initial_attitude, &ATTITUDE),
            (&self.initial_attitude_rate, &RATE),
        ] {
            d.validate(q)?;
        }
        Ok(())
    }

    /// Checks that the base run's roll and pitch `attitude` [rad] plus any offset stay within
    /// [`MAX_INITIAL_TILT`].
    pub(crate) fn validate_tilt(&self, attitude: &Vector3<f64>) -> Result<(), SimError> {
        if let Some([low, high]) = self.initial_attitude.bounds() {
            let worst = attitude.x.abs().max(attitude.y.abs()) + low.abs().max(high.abs());
            if worst > MAX_INITIAL_TILT {
                return Err(SimError::InvalidConfig {
                    field: "dispersion.initial_attitude.high",
                    value: high,
                    valid: "such that the base roll and pitch plus the offset stay within 1.5 rad",
                });
            }
        }
        Ok(())
    }

    /// The draws of the run with key `key` (see the [module](self) docs).
    pub fn draw(&self, key: u64) -> Draws {
        let mut s = Streams { key, stream: 0 };
        Draws {
            mass_scale: s.one(&self.mass_scale, 1.0),
            inertia_scale: s.three(&self.inertia_scale, 1.0),
            thrust_factor_scale: s.one(&self.thrust_factor_scale, 1.0),
            rotor_time_constant: s.replacement(&self.rotor_time_constant),
            gust_std: s.replacement(&self.gust_std),
            noise_scale: s.one(&self.noise_scale, 1.0),
            initial_position: s.three(&self.initial_position, 0.0),
            initial_velocity: s.three(&self.initial_velocity, 0.0),
            initial_attitude: s.three(&self.initial_attitude, 0.0),
            initial_attitude_rate: s.three(&self.initial_attitude_rate, 0.0),
        }
    }
}

/// The streams of one run's draws: the next quantity draws from `Rng::new(key, stream + 1)`.
struct Streams {
    key: u64,
    stream: u64,
}

impl Streams {
    /// The next quantity's generator.
    fn next(&mut self) -> Rng {
        self.stream += 1;
        Rng::new(self.key, self.stream)
    }

    /// One draw of `d`, or `fixed`.
    fn one(&mut self, d: &Distribution, fixed: f64) -> f64 {
        d.draw(&mut self.next(), fixed)
    }

    /// Three independent draws of `d` (per axis), or `fixed` each.
    fn three(&mut self, d: &Distribution, fixed: f64) -> [f64; 3] {
        let mut rng = self.next();
        [(); 3].map(|()| d.draw(&mut rng, fixed))
    }

    /// One draw of `d`, or `None` if fixed (the base value stays).
    fn replacement(&mut self, d: &Distribution) -> Option<f64> {
        let x = self.one(d, f64::NAN);
        (*d != Distribution::Fixed).then_some(x)
    }
}

impl Draws {
    /// `start` with the initial-state offsets added.
    pub fn offset(&self, start: &State<f64>) -> State<f64> {
        State {
            position: start.position + Vector3::from(self.initial_position),
            velocity: start.velocity + Vector3::from(self.initial_velocity),
            attitude: start.attitude + Vector3::from(self.initial_attitude),
            attitude_rate: start.attitude_rate + Vector3::from(self.initial_attitude_rate),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn law_errors_name_the_parameter_in_check_order() {
        let msg = |d: Distribution| d.check_law().unwrap_err().to_string();
        assert_eq!(Distribution::Fixed.check_law(), Ok(()));
        assert_eq!(Distribution::normal(1.0, 0.1, 0.5, 1.5).check_law(), Ok(()));
        assert_eq!(
            msg(Distribution::uniform(0.9, f64::NAN)),
            "Uniform.high: required, a finite real number"
        );
        assert_eq!(
            msg(Distribution::uniform(0.0, f64::INFINITY)),
            "Uniform.high = inf: must be finite"
        );
        assert_eq!(
            msg(Distribution::uniform(1.0, 0.5)),
            "Uniform.high = 0.5: must be > low = 1"
        );
        // Finiteness first, then the std, then the bounds, then the mean.
        assert_eq!(
            msg(Distribution::normal(f64::NAN, -1.0, 1.0, 0.0)),
            "Normal.mean: required, a finite real number"
        );
        assert_eq!(
            msg(Distribution::normal(5.0, -1.0, 1.0, 0.0)),
            "Normal.std = -1: must be >= 0"
        );
        assert_eq!(
            msg(Distribution::normal(5.0, 1.0, 1.0, 0.0)),
            "Normal.high = 0: must be > low = 1"
        );
        assert_eq!(
            msg(Distribution::normal(5.0, 1.0, 0.0, 1.0)),
            "Normal.mean = 5: must be in [low, high] = [0, 1]"
        );
    }

    #[test]
    fn draws_stay_in_bounds_and_streams_are_separate() {
        let d = Dispersion {
            mass_scale: Distribution::normal(1.0, 0.5, 0.8, 1.3),
            initial_position: Distribution::uniform(-0.5, 0.5),
            ..Dispersion::NONE
        };
        assert!(d.validate().is_ok());
        let mut mean = 0.0;
        for key in 0..2000 {
            let w = d.draw(key);
            assert!((0.8..=1.3).contains(&w.mass_scale), "{}", w.mass_scale);
            assert!(w.initial_position.iter().all(|x| (-0.5..0.5).contains(x)));
            assert_eq!(w.initial_velocity, [0.0; 3]);
            assert_eq!((w.thrust_factor_scale, w.rotor_time_constant), (1.0, None));
            mean += w.initial_position[0] / 2000.0;
        }
        // Uniform on [-0.5, 0.5): std 0.29, so the mean of 2000 within 4 sigma = 0.026.
        assert!(mean.abs() < 0.026, "{mean}");
        // Switching another quantity on leaves this one's draws alone.
        let more = Dispersion {
            thrust_factor_scale: Distribution::uniform(0.9, 1.0),
            ..d
        };
        assert_eq!(more.draw(5).mass_scale, d.draw(5).mass_scale);
        assert_eq!(more.draw(5).initial_position, d.draw(5).initial_position);
        assert_ne!(more.draw(5).thrust_factor_scale, 1.0);
    }

    #[test]
    fn bad_parameters_are_named() {
        let field = |d: Dispersion| match d.validate() {
            Err(SimError::InvalidConfig { field, .. }) => field,
            other => panic!("{other:?}"),
        };
        let with = |mass_scale| Dispersion {
            mass_scale,
            ..Dispersion::NONE
        };
        assert_eq!(
            field(with(Distribution::uniform(1.2, 1.1))),
            "dispersion.mass_scale.high"
        );
        assert_eq!(
            field(with(Distribution::uniform(0.0, 1.1))),
            "dispersion.mass_scale.low"
        );
        assert_eq!(
            field(with(Distribution::normal(2.0, 0.1, 0.5, 1.5))),
            "dispersion.mass_scale.mean"
        );
        assert_eq!(
            field(with(Distribution::normal(1.0, -0.1, 0.5, 1.5))),
            "dispersion.mass_scale.std"
        );
        assert_eq!(
            field(Dispersion {
                rotor_time_constant: Distribution::uniform(0.0, f64::NAN),
                ..Dispersion::NONE
            }),
            "dispersion.rotor_time_constant.low"
        );
        let tilt = Dispersion {
            initial_attitude: Distribution::uniform(-0.9, 0.9),
            ..Dispersion::NONE
        };
        assert!(tilt.validate().is_ok());
        assert!(tilt.validate_tilt(&Vector3::new(0.5, 0.0, 0.0)).is_ok());
        assert!(tilt.validate_tilt(&Vector3::new(0.7, 0.0, 0.0)).is_err());
    }
}
