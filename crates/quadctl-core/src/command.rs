//! What the controller returns each tick: the command and its diagnostics.

pub use crate::flags::Flags;
pub use crate::position::PositionOutput;
use crate::real::Real;
use nalgebra::{Vector3, Vector4};

/// Collective thrust and body torques: `u1` [N] and `(u2, u3, u4)` [N m] of (6) and (52).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wrench<T> {
    /// Collective thrust `u1` [N].
    pub thrust: T,
    /// Roll, pitch and yaw torques `(u2, u3, u4)` [N m].
    pub torque: Vector3<T>,
}

impl<T: Real> Wrench<T> {
    /// Zero thrust and torque.
    pub fn zero() -> Self {
        Self {
            thrust: T::zero(),
            torque: Vector3::zeros(),
        }
    }
}

/// Everything a telemetry sink needs from one tick, so nothing is computed twice.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Diagnostics<T> {
    /// The position law's output (errors, Lyapunov values, reference angles, v1, u_p).
    pub position: PositionOutput<T>,
    /// Reference attitude `(phi_d, theta_d, psi_d)` [rad] after the tilt limit (the cascade's
    /// [`crate::guard::clamp_tilt`]); the law's own request is in `position`.
    pub attitude_ref: Vector3<T>,
    /// Attitude error `(e_phi, e_theta, e_psi)` [rad], yaw wrapped to `(-pi, pi]`.
    pub attitude_error: Vector3<T>,
    /// The wrench the rotors actually produce after rotor-speed limits.
    pub achieved: Wrench<T>,
    /// Commanded minus achieved wrench; zero when no rotor saturates.
    pub residual: Wrench<T>,
    /// Every guard and limit that acted this tick.
    pub flags: Flags,
}

/// One tick's command to the vehicle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command<T> {
    /// Commanded thrust `u1` [N] and torques `u2..u4` [N m], before the mixer's limits.
    pub wrench: Wrench<T>,
    /// Rotor speeds squared `Omega_i^2` [rad^2/s^2] from the mixer (52), within limits.
    pub rotor_speed_sq: Vector4<T>,
    /// Diagnostics for telemetry.
    pub diagnostics: Diagnostics<T>,
}
