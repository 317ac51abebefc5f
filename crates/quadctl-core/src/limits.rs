//! Limits and guards of the per-tick laws, and the bounds beyond which inputs count as absurd.

use crate::error::DesignError;
use crate::real::Real;
use crate::vehicle::Vehicle;

/// Limits the cascade enforces every tick. `Copy`; validated by [`Limits::validate`].
///
/// The paper states no limits. The defaults ([`Limits::paper`]) bind briefly on its scenarios:
/// the tilt limit on the circle's start from rest (about 0.1 s for the inverse optimal law,
/// longer for LQR and PD) and the thrust limit on the step's first ticks; the time any limit
/// acted is reported (`Metrics::time_saturated` in the simulator, "limited [s]" in the CLI's
/// table). [`Limits::for_vehicle`] derives them from a vehicle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits<T> {
    /// Largest reference roll and pitch `|phi_d|, |theta_d|` [rad], in `(0, pi/2)`.
    /// Default 80 deg (1.3963 rad); applied by the cascade ([`crate::Controller`]).
    pub max_tilt: T,
    /// Assumption 2 guard: the smallest `cos(phi) cos(theta)` the laws divide by, in `(0, 1)`.
    /// Below it `T1` (13) is clamped and [`crate::Flags::TILT_GUARD`] is raised; at or below zero
    /// (the vehicle is past 90 deg) the thrust is also cut to `min_thrust`. Default `cos(85 deg)`.
    pub min_tilt_cosine: T,
    /// Smallest collective thrust `u1` [N], finite and >= 0. Default 0.
    pub min_thrust: T,
    /// Largest collective thrust `u1` [N], finite and > `min_thrust`. Default 31.4 N
    /// ([`THRUST_HEADROOM`] of `4 b Omega_max^2 = 39.3 N` of [`crate::Vehicle::paper`]).
    pub max_thrust: T,
    /// Positive floor on the vertical specific force `u1~` (30) [m/s^2] used to invert `T2`
    /// (34); the paper never states `u1~ > 0` but (34) is singular without it. Default 0.98
    /// (`0.1 g`).
    pub min_vertical_accel: T,
    /// Largest `|dt|` accepted by a tick [s], finite and > 0. Default 1 s.
    pub max_dt: T,
    /// Largest magnitude of any position (state and reference) component [m]. Default 1e4.
    pub max_position: T,
    /// Largest magnitude of any velocity component (state and reference) [m/s]. Default 1e3.
    pub max_velocity: T,
    /// Largest magnitude of any reference acceleration component [m/s^2]. Default 1e3 (the
    /// bound `max_velocity` gave it before it had its own).
    pub max_acceleration: T,
    /// Largest magnitude of any angle (attitude, reference yaw) [rad]. Default 1e3.
    pub max_angle: T,
    /// Largest magnitude of any angle rate [rad/s]. Default 1e4.
    pub max_rate: T,
}

/// Share of the rotors' full collective thrust `4 b Omega_max^2` the position laws may command by
/// default. The rest is headroom for the attitude loop: at the limit each rotor still has
/// `1 - THRUST_HEADROOM` of its range above it for roll and pitch torque (the allocator lowers
/// thrust to give roll/pitch priority, but a law that asks for the full capacity keeps asking,
/// and the vehicle then flies at the edge of its authority). PX4 keeps a similar margin through
/// `MPC_THR_MAX` and its allocator.
pub const THRUST_HEADROOM: f64 = 0.8;

/// Largest default tilt limit of a vehicle-derived design [rad] (60 deg).
pub const MAX_DERIVED_TILT: f64 = core::f64::consts::FRAC_PI_3;

impl<T: Real> Limits<T> {
    /// The defaults for the paper's vehicle: tilt 80 deg, thrust in `[0, 0.8 * 39.3 N]`
    /// ([`THRUST_HEADROOM`] below the rotors' capacity), guards `cos(85 deg)` and `0.1 g`,
    /// input bounds 1e4 m, 1e3 m/s, 1e3 m/s^2, 1e3 rad, 1e4 rad/s. The paper states no limits; these do not
    /// change its results beyond the first tenths of a second of the step, whose first ticks ask
    /// for more than the rotors have (47.6 N; see `tests/paper_claims.rs`).
    pub fn paper() -> Self {
        let vehicle = Vehicle::<T>::paper();
        Self {
            max_tilt: T::c(80f64.to_radians()),
            min_tilt_cosine: T::c(85f64.to_radians()).cos(),
            min_thrust: T::zero(),
            max_thrust: T::c(THRUST_HEADROOM) * vehicle.airframe.max_thrust(),
            min_vertical_accel: T::c(0.1) * vehicle.gravity,
            max_dt: T::one(),
            max_position: T::c(1e4),
            max_velocity: T::c(1e3),
            max_acceleration: T::c(1e3),
            max_angle: T::c(1e3),
            max_rate: T::c(1e4),
        }
    }

    /// Limits derived from `vehicle`:
    ///
    /// ```text
    /// max_thrust = THRUST_HEADROOM * 4 b Omega_max^2        min_thrust = 4 b Omega_min^2
    /// max_tilt   = min(acos(m g / max_thrust), 60 deg)      (altitude held at full tilt)
    /// min_vertical_accel = 0.1 g
    /// ```
    ///
    /// Guards and input bounds as [`Limits::paper`]. The vehicle should pass
    /// [`Vehicle::validate`]; a vehicle whose usable thrust does not exceed its weight gets a
    /// tilt limit of 0, which [`Limits::validate`] rejects (the design reports it with the
    /// quantities, see [`crate::Design::for_vehicle`]).
    pub fn for_vehicle(vehicle: &Vehicle<T>) -> Self {
        let max_thrust = T::c(THRUST_HEADROOM) * vehicle.airframe.max_thrust();
        let ratio = vehicle.hover_thrust() / max_thrust;
        let tilt = if ratio < T::one() {
            ratio.acos().min(T::c(MAX_DERIVED_TILT))
        } else {
            T::zero()
        };
        Self {
            max_tilt: tilt,
            min_thrust: vehicle.airframe.min_thrust(),
            max_thrust,
            min_vertical_accel: T::c(0.1) * vehicle.gravity,
            ..Self::paper()
        }
    }

    /// Checks every field's range; the error names the field and its range.
    pub fn validate(&self) -> Result<(), DesignError> {
        let half_pi = core::f64::consts::FRAC_PI_2;
        DesignError::within(
            "limits.max_tilt",
            self.max_tilt.to_f64(),
            f64::MIN_POSITIVE,
            half_pi - 1e-6,
            "in (0, pi/2) [rad]",
        )?;
        DesignError::within(
            "limits.min_tilt_cosine",
            self.min_tilt_cosine.to_f64(),
            1e-6,
            1.0 - 1e-6,
            "in (0, 1)",
        )?;
        DesignError::within(
            "limits.min_thrust",
            self.min_thrust.to_f64(),
            0.0,
            f64::MAX,
            "finite and >= 0 [N]",
        )?;
        let min = self.min_thrust.to_f64();
        if !(self.max_thrust.to_f64() > min && self.max_thrust.to_f64().is_finite()) {
            return Err(DesignError::InvalidParameter {
                name: "limits.max_thrust",
                value: self.max_thrust.to_f64(),
                valid: "finite and > limits.min_thrust [N]",
            });
        }
        DesignError::positive(
            "limits.min_vertical_accel",
            self.min_vertical_accel.to_f64(),
            "finite and > 0 [m/s^2]",
        )?;
        DesignError::positive("limits.max_dt", self.max_dt.to_f64(), "finite and > 0 [s]")?;
        DesignError::positive(
            "limits.max_position",
            self.max_position.to_f64(),
            "finite and > 0 [m]",
        )?;
        DesignError::positive(
            "limits.max_velocity",
            self.max_velocity.to_f64(),
            "finite and > 0 [m/s]",
        )?;
        DesignError::positive(
            "limits.max_acceleration",
            self.max_acceleration.to_f64(),
            "finite and > 0 [m/s^2]",
        )?;
        DesignError::positive(
            "limits.max_angle",
            self.max_angle.to_f64(),
            "finite and > 0 [rad]",
        )?;
        DesignError::positive(
            "limits.max_rate",
            self.max_rate.to_f64(),
            "finite and > 0 [rad/s]",
        )
    }
}

impl<T: Real> Default for Limits<T> {
    fn default() -> Self {
        Self::paper()
    }
}
