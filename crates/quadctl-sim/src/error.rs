//! The simulator's error type, by domain: configuration, controller design, numerics, logging.

use crate::sink::LogError;
use core::fmt;
use quadctl_core::{DesignError, TrajectoryError};

/// Which part of the plant state stopped being finite.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Quantity {
    /// Position `(X, Y, Z)` [m].
    Position,
    /// Velocity [m/s].
    Velocity,
    /// Euler angles `(phi, theta, psi)` [rad].
    Attitude,
    /// Euler angle rates [rad/s] (paper model) or body rates `(p, q, r)` [rad/s] (rigid body).
    AngularRate,
    /// Rotor speeds `Omega_i` [rad/s].
    RotorSpeed,
}

impl Quantity {
    /// The name used in messages, e.g. `"attitude"`.
    pub const fn name(self) -> &'static str {
        match self {
            Self::Position => "position",
            Self::Velocity => "velocity",
            Self::Attitude => "attitude",
            Self::AngularRate => "angular rate",
            Self::RotorSpeed => "rotor speed",
        }
    }
}

impl fmt::Display for Quantity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Why a simulation could not be run or did not finish.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A configuration field is outside its valid range.
    #[error("invalid configuration: {field} = {value}: must be {valid}")]
    InvalidConfig {
        /// The field's path as spelled in the API, e.g. `"control_period"`.
        field: &'static str,
        /// The value given (NaN reported as NaN).
        value: f64,
        /// The valid range in words, e.g. `"a multiple of dt (within 1e-9) in [dt, 0.1] [s]"`.
        valid: &'static str,
    },
    /// An argument of a call (not a configuration field) is outside its valid range, e.g. the
    /// `dt` of [`crate::OpenLoopPlant::step`] or a component of a command.
    #[error("invalid argument: {name} = {value}: must be {valid}")]
    InvalidArgument {
        /// The argument as spelled in the API, e.g. `"command.thrust"`.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The valid range in words.
        valid: &'static str,
    },
    /// A plant state of one model was given to a plant of the other
    /// ([`crate::OpenLoopPlant`]).
    #[error("state: a {got} model's state given to the {expected} model")]
    WrongStateKind {
        /// The plant's model name.
        expected: &'static str,
        /// The state's model name.
        got: &'static str,
    },
    /// A waypoint list or sampled trajectory was rejected (the error names the argument, the
    /// entry's index and the valid range).
    #[error("reference: {0}")]
    Trajectory(#[from] TrajectoryError),
    /// A hover or lemniscate reference has a parameter outside its range (named in the error).
    #[error("reference: {0}")]
    Reference(DesignError),
    /// The controller could not be designed from the configuration's design parameters.
    #[error("controller design: {0}")]
    Design(#[from] DesignError),
    /// The plant state became NaN or infinite: the run stopped (the sink was finished first).
    #[error("non-finite {quantity} at t = {t} s: the simulation diverged")]
    NonFinite {
        /// Simulation time at the end of the integration step that produced it [s].
        t: f64,
        /// Which part of the state.
        quantity: Quantity,
    },
    /// The sink failed (the run stopped; the sink's `finish` was still called).
    #[error("log: {0}")]
    Log(#[from] LogError),
}

/// The names of the components of the field `$field`, `["$field[0]", "$field[1]", ...]`, for
/// the indices given (default `0, 1, 2`): what a vector field's errors name.
macro_rules! component_names {
    ($field:literal) => {
        $crate::error::component_names!($field; 0, 1, 2)
    };
    ($field:literal; $($i:literal),+) => {
        [$(concat!($field, "[", $i, "]")),+]
    };
}
pub(crate) use component_names;

impl SimError {
    /// Checks that `value` is finite and in `[lo, hi]`, else an [`SimError::InvalidConfig`].
    pub(crate) fn check(
        field: &'static str,
        value: f64,
        lo: f64,
        hi: f64,
        valid: &'static str,
    ) -> Result<(), Self> {
        Self::require(value >= lo && value <= hi, field, value, valid)
    }

    /// Checks that `value` is finite and in `(0, hi]`.
    pub(crate) fn check_positive(
        field: &'static str,
        value: f64,
        hi: f64,
        valid: &'static str,
    ) -> Result<(), Self> {
        Self::require(value > 0.0 && value <= hi, field, value, valid)
    }

    /// `Ok` if `value` is finite and `in_range`, else an [`SimError::InvalidConfig`].
    fn require(
        in_range: bool,
        field: &'static str,
        value: f64,
        valid: &'static str,
    ) -> Result<(), Self> {
        if value.is_finite() && in_range {
            Ok(())
        } else {
            Err(Self::InvalidConfig {
                field,
                value,
                valid,
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_field_time_and_quantity() {
        let e = SimError::InvalidConfig {
            field: "dt",
            value: -1.0,
            valid: "in [1e-6, 0.01] [s]",
        };
        assert_eq!(
            e.to_string(),
            "invalid configuration: dt = -1: must be in [1e-6, 0.01] [s]"
        );
        let e = SimError::NonFinite {
            t: 1.25,
            quantity: Quantity::Attitude,
        };
        assert_eq!(
            e.to_string(),
            "non-finite attitude at t = 1.25 s: the simulation diverged"
        );
        assert!(SimError::check("x", f64::NAN, 0.0, 1.0, "in [0, 1]").is_err());
        assert!(SimError::check("x", 0.0, 0.0, 1.0, "in [0, 1]").is_ok());
        assert!(SimError::check_positive("x", 0.0, 1.0, "in (0, 1]").is_err());
        assert!(SimError::check_positive("x", 1.0, 1.0, "in (0, 1]").is_ok());
    }
}
