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

/// Euler-angle rates from body rates with trigonometry, `T(phi, theta) omega` of (3) (a test
/// oracle for [`State::from_rotation`]).
#[cfg(test)]
pub(crate) fn euler_rates(phi: f64, theta: f64, w: &Vector3<f64>) -> Vector3<f64> {
    let (sf, cf) = phi.sin_cos();
    let (tt, ct) = (theta.tan(), theta.cos());
    Vector3::new(
        w.x + sf * tt * w.y + cf * tt * w.z,
        cf * w.y - sf * w.z,
        (sf * w.y + cf * w.z) / ct,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Quaternion, UnitQuaternion};

    /// (2) written out from the Euler angles.
    fn rotation(phi: f64, theta: f64, psi: f64) -> Matrix3<f64> {
        let (sf, cf) = phi.sin_cos();
        let (st, ct) = theta.sin_cos();
        let (sp, cp) = psi.sin_cos();
        #[rustfmt::skip]
        let r = Matrix3::new(
            cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * st * cf,
            sp * ct, cp * cf + sp * st * sf, -cp * sf + sp * st * cf,
            -st, sf * ct, cf * ct,
        );
        r
    }

    #[test]
    fn rotation_and_quaternion_give_the_euler_state() {
        let w = Vector3::new(0.3, -0.7, 1.1);
        for &(phi, theta, psi) in &[
            (0.1, -0.2, 0.3),
            (-1.2, 0.9, -2.8),
            (0.0, 0.0, 3.1),
            (1.4, -1.3, 0.5),
        ] {
            let r = rotation(phi, theta, psi);
            let s = State::from_rotation(Vector3::zeros(), Vector3::zeros(), &r, w);
            assert!(
                (s.attitude - Vector3::new(phi, theta, psi)).amax() < 1e-12,
                "{s:?}"
            );
            // (3) with trigonometry.
            let (sf, cf) = phi.sin_cos();
            let (tt, ct) = (theta.tan(), theta.cos());
            let rate = Vector3::new(
                w.x + sf * tt * w.y + cf * tt * w.z,
                cf * w.y - sf * w.z,
                (sf * w.y + cf * w.z) / ct,
            );
            assert!((s.attitude_rate - rate).amax() < 1e-12 * rate.amax().max(1.0));
            // nalgebra's quaternion of the same rotation, in both signs.
            let q = UnitQuaternion::from_rotation_matrix(
                &nalgebra::Rotation3::from_matrix_unchecked(r),
            );
            for sign in [1.0, -1.0] {
                let qs = q.into_inner() * sign * 3.0; // not normalised on purpose
                let s2 = State::from_quaternion(Vector3::zeros(), Vector3::zeros(), &qs, w);
                assert!((s2.attitude - s.attitude).amax() < 1e-12);
                assert!((s2.attitude_rate - s.attitude_rate).amax() < 1e-11 * rate.amax().max(1.0));
            }
        }
        let bad = State::from_quaternion(
            Vector3::zeros(),
            Vector3::zeros(),
            &Quaternion::new(0.0, 0.0, 0.0, 0.0),
            w,
        );
        assert!(!bad.attitude.iter().all(|a| a.is_finite()));
    }
}
