//! What the controller reads each tick: the measured state and the reference.

use crate::real::Real;
use nalgebra::Vector3;

/// Measured (or estimated) vehicle state, Assumption 1. Earth frame `E` of Section 2, z up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State<T> {
    /// Position `Gamma^E = (X, Y, Z)` [m].
    pub position: Vector3<T>,
    /// Velocity `(Xdot, Ydot, Zdot)` in the earth frame [m/s].
    pub velocity: Vector3<T>,
    /// Euler angles `(phi, theta, psi)` = (roll, pitch, yaw) [rad], Section 2's names.
    pub attitude: Vector3<T>,
    /// Euler angle rates `(phidot, thetadot, psidot)` [rad/s] (not body rates: `T omega^B`, (3)).
    pub attitude_rate: Vector3<T>,
}

impl<T: Real> State<T> {
    /// At rest, level, at `position`.
    pub fn at_rest(position: Vector3<T>) -> Self {
        Self {
            position,
            velocity: Vector3::zeros(),
            attitude: Vector3::zeros(),
            attitude_rate: Vector3::zeros(),
        }
    }
}

/// The reference the controller tracks at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference<T> {
    /// Reference position `(x_d, y_d, z_d)` [m].
    pub position: Vector3<T>,
    /// Reference velocity `(xdot_d, ydot_d, zdot_d)` [m/s], used by `chi_z` (14) and `chi_p` (36).
    pub velocity: Vector3<T>,
    /// Reference acceleration [m/s^2]. The paper's laws ignore it; it is used only when
    /// acceleration feed-forward is switched on (an extension, off by default).
    pub acceleration: Vector3<T>,
    /// Reference yaw `psi_d` [rad].
    pub yaw: T,
}

impl<T: Real> Reference<T> {
    /// Hold `position` with yaw 0 and no motion.
    pub fn setpoint(position: Vector3<T>) -> Self {
        Self {
            position,
            velocity: Vector3::zeros(),
            acceleration: Vector3::zeros(),
            yaw: T::zero(),
        }
    }
}
