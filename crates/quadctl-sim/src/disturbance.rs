//! Disturbances and model errors, all off by default and all seeded: linear drag, wind (a mean
//! plus Ornstein-Uhlenbeck gusts), sensor noise on the measured state, and parameter mismatch
//! between the controller's model and the plant.

use crate::error::{SimError, component_names};
use crate::rng::Rng;
use nalgebra::Vector3;
use quadctl_core::{State, Vehicle};

/// Wind: a constant mean plus gusts, acting through the linear drag.
///
/// The gust on each earth axis is an independent Ornstein-Uhlenbeck process with stationary
/// standard deviation `sigma` and correlation time `tau`:
///
/// ```text
/// dw = -(w / tau) dt + sigma sqrt(2 / tau) dW
/// ```
///
/// sampled exactly at the control ticks (`a = exp(-T_c / tau)`):
/// `w_{k+1} = a w_k + sigma sqrt(1 - a^2) n_k`, `n_k ~ N(0, 1)`, with `w_0` drawn from the
/// stationary law `N(0, sigma^2)`, and held between ticks. The statistics do not depend on the
/// control period; the realisation does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wind {
    /// Mean wind velocity `(wx, wy, wz)` in the earth frame [m/s], each finite with magnitude
    /// <= 50. Default 0.
    pub mean: [f64; 3],
    /// Stationary standard deviation `sigma` of the gust on each axis [m/s], finite, in
    /// `[0, 50]`. Default 0 (no gusts).
    pub gust_std: f64,
    /// Gust correlation time `tau` [s], finite, in `[0.01, 1000]`. Default 2 s.
    pub gust_time_constant: f64,
}

impl Wind {
    /// No wind.
    pub const NONE: Self = Self {
        mean: [0.0; 3],
        gust_std: 0.0,
        gust_time_constant: 2.0,
    };

    /// True if the wind is not identically zero.
    pub fn is_active(&self) -> bool {
        self.mean != [0.0; 3] || self.gust_std != 0.0
    }

    /// Checks every field's range.
    pub fn validate(&self) -> Result<(), SimError> {
        const NAMES: [&str; 3] = component_names!("options.wind.mean");
        for (name, &m) in NAMES.iter().zip(&self.mean) {
            SimError::check(name, m, -50.0, 50.0, "finite, in [-50, 50] [m/s]")?;
        }
        SimError::check(
            "options.wind.gust_std",
            self.gust_std,
            0.0,
            50.0,
            "finite, in [0, 50] [m/s]",
        )?;
        SimError::check(
            "options.wind.gust_time_constant",
            self.gust_time_constant,
            0.01,
            1000.0,
            "finite, in [0.01, 1000] [s]",
        )
    }
}

impl Default for Wind {
    fn default() -> Self {
        Self::NONE
    }
}

/// The running wind process of one simulation.
#[derive(Debug, Clone)]
pub(crate) struct WindProcess {
    mean: Vector3<f64>,
    gust: Vector3<f64>,
    /// `a = exp(-T_c / tau)`.
    decay: f64,
    /// `sigma sqrt(1 - a^2)`.
    drive: f64,
    rng: Rng,
}

impl WindProcess {
    /// Starts the process for control period `control_period` [s], drawing from `rng`.
    pub(crate) fn new(wind: &Wind, control_period: f64, mut rng: Rng) -> Self {
        let decay = (-control_period / wind.gust_time_constant).exp();
        let sigma = wind.gust_std;
        let gust = if sigma > 0.0 {
            Vector3::new(rng.normal(), rng.normal(), rng.normal()) * sigma
        } else {
            Vector3::zeros()
        };
        Self {
            mean: Vector3::from(wind.mean),
            gust,
            decay,
            drive: sigma * (1.0 - decay * decay).max(0.0).sqrt(),
            rng,
        }
    }

    /// The wind velocity now [m/s].
    #[inline]
    pub(crate) fn velocity(&self) -> Vector3<f64> {
        self.mean + self.gust
    }

    /// Sets the mean wind to `mean` [m/s] (a wind step); the gusts go on.
    pub(crate) fn set_mean(&mut self, mean: [f64; 3]) {
        self.mean = Vector3::from(mean);
    }

    /// Advances the gusts by one control period.
    #[inline]
    pub(crate) fn advance(&mut self) {
        if self.drive > 0.0 {
            let n = Vector3::new(self.rng.normal(), self.rng.normal(), self.rng.normal());
            self.gust = self.gust * self.decay + n * self.drive;
        }
    }
}

/// White Gaussian noise added to the state the controller measures, drawn independently per
/// component and per control tick. Standard deviations (not variances), all finite and >= 0;
/// default 0 (no noise).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SensorNoise {
    /// Position noise standard deviation [m], in `[0, 10]`.
    pub position_std: f64,
    /// Velocity noise standard deviation [m/s], in `[0, 10]`.
    pub velocity_std: f64,
    /// Attitude noise standard deviation [rad], in `[0, 0.5]`.
    pub attitude_std: f64,
    /// Euler angle rate noise standard deviation [rad/s], in `[0, 10]`.
    pub rate_std: f64,
}

impl SensorNoise {
    /// No noise.
    pub const NONE: Self = Self::new(0.0, 0.0, 0.0, 0.0);

    /// The standard deviations of position [m], velocity [m/s], attitude [rad] and Euler angle
    /// rates [rad/s] noise (unchecked: see [`SensorNoise::validate`]).
    pub const fn new(
        position_std: f64,
        velocity_std: f64,
        attitude_std: f64,
        rate_std: f64,
    ) -> Self {
        Self {
            position_std,
            velocity_std,
            attitude_std,
            rate_std,
        }
    }

    /// True if any standard deviation is non-zero.
    pub fn is_active(&self) -> bool {
        *self != Self::NONE
    }

    /// Checks every field's range.
    pub fn validate(&self) -> Result<(), SimError> {
        let fields = [
            (
                "options.noise.position_std",
                self.position_std,
                10.0,
                "finite, in [0, 10] [m]",
            ),
            (
                "options.noise.velocity_std",
                self.velocity_std,
                10.0,
                "finite, in [0, 10] [m/s]",
            ),
            (
                "options.noise.attitude_std",
                self.attitude_std,
                0.5,
                "finite, in [0, 0.5] [rad]",
            ),
            (
                "options.noise.rate_std",
                self.rate_std,
                10.0,
                "finite, in [0, 10] [rad/s]",
            ),
        ];
        for (name, value, max, valid) in fields {
            SimError::check(name, value, 0.0, max, valid)?;
        }
        Ok(())
    }

    /// Adds one draw of the noise to `state`. With `attitude_too == false` (ideal-attitude
    /// mode) the attitude and its rate are left exact.
    pub(crate) fn corrupt(&self, state: &mut State<f64>, rng: &mut Rng, attitude_too: bool) {
        fn add(v: &mut Vector3<f64>, std: f64, rng: &mut Rng) {
            if std > 0.0 {
                *v += Vector3::new(rng.normal(), rng.normal(), rng.normal()) * std;
            }
        }
        add(&mut state.position, self.position_std, rng);
        add(&mut state.velocity, self.velocity_std, rng);
        if attitude_too {
            add(&mut state.attitude, self.attitude_std, rng);
            add(&mut state.attitude_rate, self.rate_std, rng);
        }
    }
}

/// Parameter mismatch: the plant's mass, inertia and rotor thrust factor are the controller's
/// model values times these scales. Default 1 (no mismatch).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mismatch {
    /// Plant mass / model mass, finite, in `[0.1, 10]`. Default 1.
    pub mass_scale: f64,
    /// Plant inertia / model inertia per axis `(Ixx, Iyy, Izz)`, each finite, in `[0.1, 10]`.
    /// Default 1.
    pub inertia_scale: [f64; 3],
    /// Plant rotor thrust factor `b` / model `b`, finite, in `[0.1, 2]` (a weaker battery or
    /// other propellers: `< 1`). Default 1. The drag factor `d` is unchanged.
    pub thrust_factor_scale: f64,
}

impl Mismatch {
    /// No mismatch.
    pub const NONE: Self = Self {
        mass_scale: 1.0,
        inertia_scale: [1.0; 3],
        thrust_factor_scale: 1.0,
    };

    /// Checks every field's range.
    pub fn validate(&self) -> Result<(), SimError> {
        SimError::check(
            "options.mismatch.mass_scale",
            self.mass_scale,
            0.1,
            10.0,
            "finite, in [0.1, 10]",
        )?;
        const NAMES: [&str; 3] = component_names!("options.mismatch.inertia_scale");
        for (name, &s) in NAMES.iter().zip(&self.inertia_scale) {
            SimError::check(name, s, 0.1, 10.0, "finite, in [0.1, 10]")?;
        }
        SimError::check(
            "options.mismatch.thrust_factor_scale",
            self.thrust_factor_scale,
            0.1,
            2.0,
            "finite, in [0.1, 2]",
        )
    }

    /// The plant's vehicle: `model` with mass, inertia and thrust factor scaled.
    pub fn apply(&self, model: &Vehicle<f64>) -> Vehicle<f64> {
        let mut v = Vehicle {
            mass: model.mass * self.mass_scale,
            inertia: model
                .inertia
                .component_mul(&Vector3::from(self.inertia_scale)),
            ..*model
        };
        v.airframe.thrust_factor *= self.thrust_factor_scale;
        v
    }
}

impl Default for Mismatch {
    fn default() -> Self {
        Self::NONE
    }
}

/// All the options of a run, each off by default.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Options {
    /// Linear drag coefficients per earth axis [N s/m], each finite, in `[0, 100]`: the plant
    /// feels `-drag (v - w)`. Default 0 (no drag).
    pub drag: [f64; 3],
    /// Wind (acts through `drag`, so it needs some drag). Default none.
    pub wind: Wind,
    /// Sensor noise on the measured state. Default none.
    pub noise: SensorNoise,
    /// Mass, inertia and thrust factor of the plant relative to the controller's model. Default none.
    pub mismatch: Mismatch,
}

impl Options {
    /// Checks every option's range, and that wind comes with drag.
    pub fn validate(&self) -> Result<(), SimError> {
        const NAMES: [&str; 3] = component_names!("options.drag");
        for (name, &c) in NAMES.iter().zip(&self.drag) {
            SimError::check(name, c, 0.0, 100.0, "finite, in [0, 100] [N s/m]")?;
        }
        self.wind.validate()?;
        if self.wind.is_active() && self.drag == [0.0; 3] {
            return Err(SimError::InvalidConfig {
                field: "options.drag",
                value: 0.0,
                valid: "> 0 on some axis when options.wind is set (wind acts only through drag)",
            });
        }
        self.noise.validate()?;
        self.mismatch.validate()
    }
}

/// Calls `$callback! { <the tokens after the callback> wind { ... } sensor_noise { ... }
/// mismatch { ... } }` with the field lists of the Python `Wind`, `SensorNoise` and `Mismatch`,
/// each in constructor order and in the form of [`crate::sim_config_fields!`]: the one list the
/// bindings build each class from. A new field is its line in the struct, here, and its property
/// in `python/quadctl/_core.pyi`; a field missing here fails to compile (the test below).
#[macro_export]
macro_rules! option_fields {
    ($callback:ident $($with:tt)*) => {
        $callback! {
            $($with)*
            wind {
                /// Mean wind [m/s].
                mean: V3 => mean,
                /// Gust standard deviation [m/s].
                gust_std: Real => gust_std,
                /// Gust correlation time [s].
                gust_time_constant: Real => gust_time_constant,
            }
            sensor_noise {
                /// Position noise std [m].
                position_std: Real => position_std,
                /// Velocity noise std [m/s].
                velocity_std: Real => velocity_std,
                /// Attitude noise std [rad].
                attitude_std: Real => attitude_std,
                /// Euler-angle rate noise std [rad/s].
                rate_std: Real => rate_std,
            }
            mismatch {
                /// Plant mass / model mass.
                mass_scale: Real => mass_scale,
                /// Plant inertia / model inertia per axis.
                inertia_scale: V3s => inertia_scale,
                /// Plant rotor thrust factor / model thrust factor.
                thrust_factor_scale: Real => thrust_factor_scale,
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each Python field list names every field of its struct: the destructuring below is
    /// built from the list and is exhaustive, so a struct field the list leaves out (and the
    /// bindings would silently not expose) fails to compile.
    #[test]
    fn the_python_field_lists_cover_every_field() {
        macro_rules! exhaustive {
            ($ty:ident, $value:expr, { $( $(#[doc = $d:literal])+ $f:ident: $k:ident => $path:ident, )+ }) => {{
                let $ty { $($path: _),+ } = $value;
                [$(stringify!($f)),+]
            }};
        }
        macro_rules! named {
            (wind $w:tt sensor_noise $n:tt mismatch $m:tt) => {
                (
                    exhaustive!(Wind, Wind::NONE, $w).to_vec(),
                    exhaustive!(SensorNoise, SensorNoise::default(), $n).len(),
                    exhaustive!(Mismatch, Mismatch::NONE, $m).to_vec(),
                )
            };
        }
        let (wind, noise, mismatch) = crate::option_fields!(named);
        assert_eq!(wind, ["mean", "gust_std", "gust_time_constant"]);
        assert_eq!(noise, 4);
        assert_eq!(
            mismatch,
            ["mass_scale", "inertia_scale", "thrust_factor_scale"]
        );
    }

    /// Long-run sample std of the gust process against sigma: 200 000 ticks at T_c = 1 ms with
    /// tau = 0.05 s give about 2000 correlation times, so the relative standard error of the
    /// sample variance is about sqrt(2 / 2000) ~ 3 %; the tolerance is 15 % on the std.
    #[test]
    fn gust_has_the_stationary_std() {
        const STD_TOL: f64 = 0.15;
        let wind = Wind {
            mean: [1.0, 0.0, 0.0],
            gust_std: 2.0,
            gust_time_constant: 0.05,
        };
        let mut p = WindProcess::new(&wind, 1e-3, Rng::new(5, 1));
        let (mut s, mut s2, n) = (0.0, 0.0, 200_000);
        for _ in 0..n {
            p.advance();
            let g = p.velocity().y;
            s += g;
            s2 += g * g;
        }
        let mean = s / n as f64;
        let std = (s2 / n as f64 - mean * mean).sqrt();
        assert!((std - 2.0).abs() < STD_TOL * 2.0, "std {std}");
        assert_eq!(p.velocity().x - p.gust.x, 1.0);
        let gust = p.gust;
        p.set_mean([0.0, -3.0, 0.0]);
        assert_eq!(p.velocity(), Vector3::new(0.0, -3.0, 0.0) + gust);
    }

    #[test]
    fn no_wind_is_zero_and_needs_no_drag() {
        let mut p = WindProcess::new(&Wind::NONE, 1e-3, Rng::new(0, 0));
        p.advance();
        assert_eq!(p.velocity(), Vector3::zeros());
        assert!(Options::default().validate().is_ok());
        let o = Options {
            wind: Wind {
                mean: [2.0, 0.0, 0.0],
                ..Wind::NONE
            },
            ..Options::default()
        };
        assert!(matches!(
            o.validate(),
            Err(SimError::InvalidConfig {
                field: "options.drag",
                ..
            })
        ));
        let o = Options {
            drag: [0.1; 3],
            ..o
        };
        assert!(o.validate().is_ok());
    }

    #[test]
    fn mismatch_scales_what_it_names_only() {
        let m = Mismatch {
            mass_scale: 1.2,
            inertia_scale: [0.8, 1.0, 1.5],
            ..Mismatch::NONE
        };
        let v = m.apply(&Vehicle::paper());
        let p = Vehicle::<f64>::paper();
        assert_eq!(v.mass, 1.2);
        assert_eq!(
            v.inertia,
            Vector3::new(p.inertia.x * 0.8, p.inertia.y, p.inertia.z * 1.5)
        );
        assert_eq!(v.airframe.thrust_factor, p.airframe.thrust_factor);
        let weak = Mismatch {
            thrust_factor_scale: 0.8,
            ..Mismatch::NONE
        }
        .apply(&p);
        assert_eq!(weak.airframe.thrust_factor, 0.8 * p.airframe.thrust_factor);
        assert_eq!(weak.airframe.drag_factor, p.airframe.drag_factor);
        assert_eq!(weak.mass, p.mass);
        let bad = Mismatch {
            mass_scale: 0.0,
            ..Mismatch::NONE
        };
        assert!(matches!(
            bad.validate(),
            Err(SimError::InvalidConfig {
                field: "options.mismatch.mass_scale",
                ..
            })
        ));
    }

    #[test]
    fn noise_leaves_attitude_exact_in_ideal_mode() {
        let noise = SensorNoise {
            position_std: 0.1,
            velocity_std: 0.1,
            attitude_std: 0.1,
            rate_std: 0.1,
        };
        let mut s = State::at_rest(Vector3::zeros());
        noise.corrupt(&mut s, &mut Rng::new(1, 2), false);
        assert_ne!(s.position, Vector3::zeros());
        assert_eq!(s.attitude, Vector3::zeros());
        assert_eq!(s.attitude_rate, Vector3::zeros());
        noise.corrupt(&mut s, &mut Rng::new(1, 2), true);
        assert_ne!(s.attitude, Vector3::zeros());
        let bad = SensorNoise {
            rate_std: -1.0,
            ..SensorNoise::NONE
        };
        assert!(bad.validate().is_err());
    }
}
