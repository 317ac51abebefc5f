//! What the vehicle can do: the range of collective thrust and the tilt the cascade commands.

use crate::bound::{Bound, Bounds};
use crate::error::DesignError;
use crate::real::Real;
use crate::vehicle::Vehicle;

/// Share of the rotors' full collective thrust `4 b Omega_max^2` the position laws may command by
/// default. The rest is headroom for the attitude loop: at the limit each rotor still has
/// `1 - THRUST_HEADROOM` of its range above it for roll and pitch torque (the allocator lowers
/// thrust to give roll/pitch priority, but a law that asks for the full capacity keeps asking,
/// and the vehicle then flies at the edge of its authority). PX4 keeps a similar margin through
/// `MPC_THR_MAX` and its allocator.
pub const THRUST_HEADROOM: f64 = 0.8;

/// Largest default tilt limit of a vehicle-derived design [rad] (60 deg).
pub const MAX_DERIVED_TILT: f64 = core::f64::consts::FRAC_PI_3;

/// The actuator limits the cascade enforces every tick: the collective thrust range of the
/// position laws and the largest reference tilt. The rotor speed range itself belongs to the
/// [`crate::Airframe`] (the mixer enforces it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorLimits<T> {
    /// Largest reference roll and pitch `|phi_d|, |theta_d|` [rad], in `(0, pi/2)`.
    /// Default 80 deg (1.3963 rad); applied by the cascade ([`crate::Controller`]).
    pub max_tilt: T,
    /// Smallest collective thrust `u1` [N], finite and >= 0. Default 0.
    pub min_thrust: T,
    /// Largest collective thrust `u1` [N], finite and > `min_thrust`. Default 31.4 N
    /// ([`THRUST_HEADROOM`] of `4 b Omega_max^2 = 39.3 N` of [`crate::Vehicle::paper`]).
    pub max_thrust: T,
}

impl<T: Real> ActuatorLimits<T> {
    /// The valid ranges, in field order.
    pub const BOUNDS: Bounds<3> = [
        (
            crate::bound!("limits.actuator.max_tilt", in ("0", "pi/2")
                = (0.0, core::f64::consts::FRAC_PI_2 - 1e-6), "rad"),
            None,
        ),
        (crate::bound!("limits.actuator.min_thrust", >= 0, "N"), None),
        (
            crate::bound!("limits.actuator.max_thrust", > "limits.actuator.min_thrust", "N"),
            Some(1),
        ),
    ];

    /// The paper's vehicle: tilt 80 deg, thrust in `[0, 0.8 * 39.3 N]` ([`THRUST_HEADROOM`]
    /// below the rotors' capacity).
    pub fn paper() -> Self {
        Self {
            max_tilt: T::c(80f64.to_radians()),
            min_thrust: T::zero(),
            max_thrust: Self::headroom_thrust(&Vehicle::paper()),
        }
    }

    /// Limits derived from `vehicle`:
    ///
    /// ```text
    /// max_thrust = THRUST_HEADROOM * 4 b Omega_max^2        min_thrust = 4 b Omega_min^2
    /// max_tilt   = min(acos(m g / max_thrust), 60 deg)      (altitude held at full tilt)
    /// ```
    ///
    /// A vehicle whose usable thrust does not exceed its weight gets a tilt limit of 0, which
    /// [`ActuatorLimits::validate`] rejects.
    pub fn for_vehicle(vehicle: &Vehicle<T>) -> Self {
        let max_thrust = Self::headroom_thrust(vehicle);
        let ratio = vehicle.hover_thrust() / max_thrust;
        let max_tilt = if ratio < T::one() {
            ratio.acos().min(T::c(MAX_DERIVED_TILT))
        } else {
            T::zero()
        };
        Self {
            max_tilt,
            min_thrust: vehicle.airframe.min_thrust(),
            max_thrust,
        }
    }

    /// [`THRUST_HEADROOM`] of the rotors' full collective thrust.
    fn headroom_thrust(vehicle: &Vehicle<T>) -> T {
        T::c(THRUST_HEADROOM) * vehicle.airframe.max_thrust()
    }

    /// Checks every field against [`Self::BOUNDS`]; the error names the field and its range.
    pub fn validate(&self) -> Result<(), DesignError> {
        let values = [self.max_tilt, self.min_thrust, self.max_thrust].map(Real::to_f64);
        Bound::check_all(&Self::BOUNDS, values)
    }
}
