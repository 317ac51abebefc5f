//! The invertibility guards: the floors that keep the laws' divisions away from zero.

use crate::bound::{Bound, Bounds};
use crate::error::DesignError;
use crate::real::Real;
use crate::vehicle::Vehicle;

/// The floors below which the laws would divide by (nearly) zero. Each raises its flag when it
/// acts ([`crate::guard`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Guards<T> {
    /// Assumption 2 guard: the smallest `cos(phi) cos(theta)` the laws divide by, in `(0, 1)`.
    /// Below it `T1` (13) is clamped and [`crate::Flags::TILT_GUARD`] is raised; at or below zero
    /// (the vehicle is past 90 deg) the thrust is also cut to the actuator limits' `min_thrust`.
    /// Default `cos(85 deg)`.
    pub min_tilt_cosine: T,
    /// Positive floor on the vertical specific force `u1~` (30) [m/s^2] used to invert `T2`
    /// (34); the paper never states `u1~ > 0` but (34) is singular without it. Default 0.98
    /// (`0.1 g`).
    pub min_vertical_accel: T,
}

impl<T: Real> Guards<T> {
    /// The valid ranges, in field order.
    pub const BOUNDS: Bounds<2> = [
        (
            crate::bound!("limits.guards.min_tilt_cosine", in ("0", "1") = (1e-6, 1.0 - 1e-6)),
            None,
        ),
        (
            crate::bound!("limits.guards.min_vertical_accel", > 0, "m/s^2"),
            None,
        ),
    ];

    /// The guards for `vehicle`: `cos(85 deg)` and `0.1 g` (the paper's vehicle gets the same
    /// rule).
    pub fn for_vehicle(vehicle: &Vehicle<T>) -> Self {
        Self {
            min_tilt_cosine: T::c(85f64.to_radians()).cos(),
            min_vertical_accel: T::c(0.1) * vehicle.gravity,
        }
    }

    /// Checks every field against [`Self::BOUNDS`]; the error names the field and its range.
    pub fn validate(&self) -> Result<(), DesignError> {
        let values = [self.min_tilt_cosine, self.min_vertical_accel].map(Real::to_f64);
        Bound::check_all(&Self::BOUNDS, values)
    }
}
