//! The input bounds: the magnitudes the input screen accepts before a tick falls back to the
//! safe command.

use crate::bound::{Bound, Bounds};
use crate::error::DesignError;
use crate::real::Real;

/// The largest magnitudes of a tick's inputs ([`crate::guard::screen`]); beyond them the input
/// counts as absurd and the tick returns the safe command with
/// [`crate::Flags::INPUT_OUT_OF_BOUNDS`] (or [`crate::Flags::BAD_DT`] for `dt`). Bounding
/// magnitudes, not only finiteness, keeps every product of the laws finite in `f32`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InputBounds<T> {
    /// Largest `|dt|` accepted by a tick [s], finite and > 0. Default 1 s.
    pub max_dt: T,
    /// Largest magnitude of any position (state and reference) component [m]. Default 1e4.
    pub max_position: T,
    /// Largest magnitude of any velocity component (state and reference) [m/s]. Default 1e3.
    pub max_velocity: T,
    /// Largest magnitude of any reference acceleration component [m/s^2]. Default 1e3.
    pub max_acceleration: T,
    /// Largest magnitude of any angle (attitude, reference yaw) [rad]. Default 1e3.
    pub max_angle: T,
    /// Largest magnitude of any angle rate [rad/s]. Default 1e4.
    pub max_rate: T,
}

impl<T: Real> InputBounds<T> {
    /// The valid ranges, in field order.
    pub const BOUNDS: Bounds<6> = [
        (crate::bound!("limits.input.max_dt", > 0, "s"), None),
        (crate::bound!("limits.input.max_position", > 0, "m"), None),
        (crate::bound!("limits.input.max_velocity", > 0, "m/s"), None),
        (
            crate::bound!("limits.input.max_acceleration", > 0, "m/s^2"),
            None,
        ),
        (crate::bound!("limits.input.max_angle", > 0, "rad"), None),
        (crate::bound!("limits.input.max_rate", > 0, "rad/s"), None),
    ];

    /// The defaults: 1 s, 1e4 m, 1e3 m/s, 1e3 m/s^2, 1e3 rad, 1e4 rad/s (far beyond any flight,
    /// small enough that the laws' products stay finite in `f32`).
    pub fn paper() -> Self {
        Self {
            max_dt: T::one(),
            max_position: T::c(1e4),
            max_velocity: T::c(1e3),
            max_acceleration: T::c(1e3),
            max_angle: T::c(1e3),
            max_rate: T::c(1e4),
        }
    }

    /// Checks every field against [`Self::BOUNDS`]; the error names the field and its range.
    pub fn validate(&self) -> Result<(), DesignError> {
        let values = [
            self.max_dt,
            self.max_position,
            self.max_velocity,
            self.max_acceleration,
            self.max_angle,
            self.max_rate,
        ];
        Bound::check_all(&Self::BOUNDS, values.map(Real::to_f64))
    }
}

impl<T: Real> Default for InputBounds<T> {
    fn default() -> Self {
        Self::paper()
    }
}
