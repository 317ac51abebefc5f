//! Limits and guards of the per-tick laws, and the bounds beyond which inputs count as absurd.

use crate::error::DesignError;
use crate::real::Real;
use crate::vehicle::Vehicle;

/// Limits the cascade enforces every tick. `Copy`; validated by [`Limits::validate`].
///
/// The defaults ([`Limits::paper`]) do not bind on the paper's scenarios, so the paper is
/// reproduced; tighten them for a real vehicle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits<T> {
    /// Largest reference roll and pitch `|phi_d|, |theta_d|` [rad], in `(0, pi/2)`.
    /// Default 80 deg (1.3963 rad).
    pub max_tilt: T,
    /// Assumption 2 guard: the smallest `cos(phi) cos(theta)` the laws divide by, in `(0, 1)`.
    /// Below it `T1` (13) is clamped and [`crate::Flags::TILT_GUARD`] is raised; at or below zero
    /// (the vehicle is past 90 deg) the thrust is also cut to `min_thrust`. Default `cos(85 deg)`.
    pub min_tilt_cosine: T,
    /// Smallest collective thrust `u1` [N], finite and >= 0. Default 0.
    pub min_thrust: T,
    /// Largest collective thrust `u1` [N], finite and > `min_thrust`. Default 39.3 N
    /// (`4 b Omega_max^2` of [`crate::Vehicle::paper`]).
    pub max_thrust: T,
    /// Positive floor on the vertical specific force `u1~` (30) [m/s^2] used to invert `T2`
    /// (34); the paper never states `u1~ > 0` but (34) is singular without it. Default 0.98
    /// (`0.1 g`).
    pub min_vertical_accel: T,
    /// Largest `|dt|` accepted by a tick [s], finite and > 0. Default 1 s.
    pub max_dt: T,
    /// Largest magnitude of any position (state and reference) component [m]. Default 1e4.
    pub max_position: T,
    /// Largest magnitude of any velocity or reference acceleration component [m/s], [m/s^2].
    /// Default 1e3.
    pub max_velocity: T,
    /// Largest magnitude of any angle (attitude, reference yaw) [rad]. Default 1e3.
    pub max_angle: T,
    /// Largest magnitude of any angle rate [rad/s]. Default 1e4.
    pub max_rate: T,
}

impl<T: Real> Limits<T> {
    /// Defaults that do not bind on the paper's scenarios (see each field).
    pub fn paper() -> Self {
        let vehicle = Vehicle::<T>::paper();
        Self {
            max_tilt: T::c(80f64.to_radians()),
            min_tilt_cosine: T::c(85f64.to_radians()).cos(),
            min_thrust: T::zero(),
            max_thrust: T::c(4.0)
                * vehicle.thrust_factor
                * vehicle.max_rotor_speed
                * vehicle.max_rotor_speed,
            min_vertical_accel: T::c(0.1) * vehicle.gravity,
            max_dt: T::one(),
            max_position: T::c(1e4),
            max_velocity: T::c(1e3),
            max_angle: T::c(1e3),
            max_rate: T::c(1e4),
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
