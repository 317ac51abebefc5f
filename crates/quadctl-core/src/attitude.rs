//! The attitude as the tick reads it: the ZYX Euler angles (for the attitude PID) and the three
//! trigonometric values the position laws need, `cos(phi) cos(theta)` and the yaw's sine and
//! cosine. From Euler angles they cost trigonometry; from an estimator's quaternion or rotation
//! matrix they are entries of the rotation (2), and the tick does no trigonometry on the
//! attitude at all.

use crate::real::Real;
use crate::state::State;
use nalgebra::{Matrix3, Quaternion, Vector3};

/// The attitude's trigonometry the position laws use: the tilt cosine of (13), (21) and the yaw's
/// sine and cosine of `T2` (34).
///
/// ```text
/// tilt_cosine = cos(phi) cos(theta) = R33     (2)
/// sin_yaw     = sin(psi)            = R21 / cos(theta)
/// cos_yaw     = cos(psi)            = R11 / cos(theta)
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeTrig<T> {
    /// `cos(phi) cos(theta)`, the (3,3) entry of the rotation (2), in `[-1, 1]`.
    pub tilt_cosine: T,
    /// `sin(psi)`.
    pub sin_yaw: T,
    /// `cos(psi)`.
    pub cos_yaw: T,
}

impl<T: Real> AttitudeTrig<T> {
    /// From ZYX Euler angles `(phi, theta, psi)` [rad], by trigonometry: the Euler-angle path's
    /// arithmetic (`cos(phi) * cos(theta)`, `sin_cos(psi)`), unchanged in `f64` since the
    /// paper's reproduction; in `f32` the sines and cosines stay in single precision
    /// ([`Real::tick_sin_cos`], within 2 ulp of libm's).
    #[inline]
    pub fn from_euler(attitude: &Vector3<T>) -> Self {
        let (sin_yaw, cos_yaw) = attitude.z.tick_sin_cos();
        Self {
            tilt_cosine: attitude.x.tick_cos() * attitude.y.tick_cos(),
            sin_yaw,
            cos_yaw,
        }
    }

    /// True if all three values are finite.
    #[inline]
    pub fn is_finite(&self) -> bool {
        self.tilt_cosine.is_finite() && self.sin_yaw.is_finite() && self.cos_yaw.is_finite()
    }
}

/// What the tick reads: the state (angles for the PID, rates, position, velocity) and the
/// attitude's trigonometry for the laws. A [`State`] computes the trigonometry from its Euler
/// angles; an [`EstimatedState`] carries it from the rotation.
pub trait Measurement<T: Real> {
    /// The state.
    fn state(&self) -> &State<T>;
    /// The attitude's trigonometry.
    fn trig(&self) -> AttitudeTrig<T>;
    /// True if [`Measurement::trig`] is computed from the state's angles, so that it is finite
    /// whenever they are: a tick whose state the input screen already rejected then need not
    /// compute it (a rejected angle can be huge, where `sin`/`cos` are at their slowest).
    const TRIG_FROM_ANGLES: bool = false;
}

impl<T: Real> Measurement<T> for State<T> {
    #[inline]
    fn state(&self) -> &State<T> {
        self
    }
    #[inline]
    fn trig(&self) -> AttitudeTrig<T> {
        AttitudeTrig::from_euler(&self.attitude)
    }
    const TRIG_FROM_ANGLES: bool = true;
}

/// An estimator's state: the [`State`] with its Euler angles and Euler-angle rates derived from a
/// rotation (or quaternion) and body rates, and the attitude's trigonometry read off the rotation,
/// so that a tick on it does no `sin`/`cos` on the attitude. Built only by its constructors, so the
/// two always describe the same attitude.
///
/// ```
/// use nalgebra::{Quaternion, Vector3};
/// use quadctl_core::{Controller, EstimatedState, Flags, Reference};
/// let mut ctl = Controller::<f64>::paper().unwrap();
/// let level = Quaternion::new(1.0, 0.0, 0.0, 0.0);
/// let s = EstimatedState::from_quaternion(Vector3::zeros(), Vector3::zeros(), &level, Vector3::zeros());
/// let cmd = ctl.step(&s, &Reference::setpoint(Vector3::new(1.0, 1.0, 1.0)), 1e-3);
/// assert!(!cmd.diagnostics.flags.contains(Flags::SAFE_COMMAND));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstimatedState<T> {
    state: State<T>,
    trig: AttitudeTrig<T>,
}

impl<T: Real> Measurement<T> for EstimatedState<T> {
    #[inline]
    fn state(&self) -> &State<T> {
        &self.state
    }
    #[inline]
    fn trig(&self) -> AttitudeTrig<T> {
        self.trig
    }
}

impl<T: Real> EstimatedState<T> {
    /// The state.
    pub fn state(&self) -> &State<T> {
        &self.state
    }

    /// The attitude's trigonometry, from the rotation.
    pub fn trig(&self) -> &AttitudeTrig<T> {
        &self.trig
    }

    /// From an estimator's rotation matrix `R` (body to earth, (2)) and body rates
    /// `omega^B = (p, q, r)` [rad/s].
    ///
    /// ZYX Euler angles from (2), Euler-angle rates from (3), the trigonometry from `R`:
    ///
    /// ```text
    /// cos(theta) = sqrt(R32^2 + R33^2)
    /// phi = atan2(R32, R33),  theta = atan2(-R31, cos(theta)),  psi = atan2(R21, R11)
    /// (phidot, thetadot, psidot) = T(phi, theta) omega^B                           (3)
    /// cos(phi) cos(theta) = R33,  sin(psi) = R21 / cos(theta),  cos(psi) = R11 / cos(theta)
    /// ```
    ///
    /// The three `atan2` are the crate's own ([`Real::tick_atan2`]: one division each, no libm
    /// call, within 1 ulp of libm's in `f64`), `pi` for `atan2(-0, x < 0)`. `sin(phi)`,
    /// `cos(phi)` and `tan(theta)` in `T` are `R32`, `R33` and `-R31` over `cos(theta)`, so `T`
    /// needs no trigonometry either. At `theta = +-pi/2` (gimbal lock) the rates are not finite,
    /// and the controller answers with its flagged safe command.
    pub fn from_rotation(
        position: Vector3<T>,
        velocity: Vector3<T>,
        rotation: &Matrix3<T>,
        body_rate: Vector3<T>,
    ) -> Self {
        let r = rotation;
        Self::from_entries(
            position,
            velocity,
            [r[(0, 0)], r[(1, 0)], r[(2, 0)], r[(2, 1)], r[(2, 2)]],
            T::one(),
            body_rate,
        )
    }

    /// From an estimator's attitude quaternion `q = w + x i + y j + z k` (body to earth, any
    /// non-zero finite norm) and body rates [rad/s]; see [`EstimatedState::from_rotation`].
    ///
    /// Only the five entries of `R` that the tick reads are formed, scaled by the squared norm
    /// `n = w^2 + x^2 + y^2 + z^2` (so no division forms them); the angles are ratios of
    /// entries and do not see the scale, and one division (besides `R33 = n R33 / n`) takes it
    /// out of the rest:
    ///
    /// ```text
    /// n R11 = w^2 + x^2 - y^2 - z^2   n R21 = 2 (x y + w z)   n R31 = 2 (x z - w y)
    /// n R32 = 2 (y z + w x)           n R33 = w^2 - x^2 - y^2 + z^2
    /// ```
    ///
    /// A quaternion whose squared norm lies outside `[1e-8, 1e8]` (components beyond about `1e4`
    /// or all below `1e-4`) is first scaled by its largest component, so that nothing over- or
    /// underflows, in `f32` too. A zero or non-finite quaternion gives a non-finite state, which
    /// the controller answers with its flagged safe command.
    pub fn from_quaternion(
        position: Vector3<T>,
        velocity: Vector3<T>,
        q: &Quaternion<T>,
        body_rate: Vector3<T>,
    ) -> Self {
        let (mut w, mut x, mut y, mut z) = (q.w, q.i, q.j, q.k);
        let mut n = w * w + x * x + y * y + z * z;
        if !(n >= T::c(1e-8) && n <= T::c(1e8)) {
            // Far from unit (or zero / NaN / Inf: the scale is then 0 or not finite and the
            // state comes out non-finite).
            let m = w.abs().max(x.abs()).max(y.abs()).max(z.abs());
            let inv = T::one() / m;
            (w, x, y, z) = (w * inv, x * inv, y * inv, z * inv);
            n = w * w + x * x + y * y + z * z;
        }
        let (ww, xx, yy, zz) = (w * w, x * x, y * y, z * z);
        let twice = |a: T| a + a;
        let entries = [
            (ww + xx) - (yy + zz),
            twice(x * y + w * z),
            twice(x * z - w * y),
            twice(y * z + w * x),
            (ww + zz) - (xx + yy),
        ];
        Self::from_entries(position, velocity, entries, n, body_rate)
    }

    /// The conversion from `n [R11, R21, R31, R32, R33]` and the scale `n > 0`.
    #[inline]
    fn from_entries(
        position: Vector3<T>,
        velocity: Vector3<T>,
        [r11, r21, r31, r32, r33]: [T; 5],
        n: T,
        body_rate: Vector3<T>,
    ) -> Self {
        // n cos(theta), then one division for all the ratios: d = 1 / (n^2 cos(theta)).
        let n_cos_theta = (r32 * r32 + r33 * r33).sqrt();
        let d = T::one() / (n * n_cos_theta);
        let inv = n * d; // 1 / (n cos(theta))
        let sec_theta = n * inv;
        // sin(phi) = R32 / cos(theta), cos(phi) = R33 / cos(theta), tan(theta) = -R31 / cos(theta).
        let (s_phi, c_phi, t_theta) = (r32 * inv, r33 * inv, -r31 * inv);
        let attitude = Vector3::new(
            r32.tick_atan2(r33),
            (-r31).tick_atan2(n_cos_theta),
            r21.tick_atan2(r11),
        );
        let w = body_rate;
        let attitude_rate = Vector3::new(
            w.x + (s_phi * w.y + c_phi * w.z) * t_theta,
            c_phi * w.y - s_phi * w.z,
            (s_phi * w.y + c_phi * w.z) * sec_theta,
        );
        Self {
            state: State {
                position,
                velocity,
                attitude,
                attitude_rate,
            },
            trig: AttitudeTrig {
                // Off the square root's path; exact for a rotation (n = 1).
                tilt_cosine: r33 / n,
                sin_yaw: r21 * inv,
                cos_yaw: r11 * inv,
            },
        }
    }
}

/// The estimator constructors of [`State`] (here, beside the conversion they use).
impl<T: Real> State<T> {
    /// The state from an estimator's rotation matrix `R` (body to earth, (2)) and body rates
    /// `omega^B = (p, q, r)` [rad/s]: the state part of [`EstimatedState::from_rotation`], which
    /// also keeps the attitude's trigonometry for the tick (use it where speed matters).
    pub fn from_rotation(
        position: Vector3<T>,
        velocity: Vector3<T>,
        rotation: &Matrix3<T>,
        body_rate: Vector3<T>,
    ) -> Self {
        *EstimatedState::from_rotation(position, velocity, rotation, body_rate).state()
    }

    /// The state from an estimator's attitude quaternion `q = w + x i + y j + z k` (body to
    /// earth; any non-zero finite norm) and body rates [rad/s]: the state part of
    /// [`EstimatedState::from_quaternion`]. A zero or non-finite quaternion gives a non-finite
    /// state, which the controller answers with its flagged safe command.
    pub fn from_quaternion(
        position: Vector3<T>,
        velocity: Vector3<T>,
        q: &Quaternion<T>,
        body_rate: Vector3<T>,
    ) -> Self {
        *EstimatedState::from_quaternion(position, velocity, q, body_rate).state()
    }
}

impl<T: Real> From<State<T>> for EstimatedState<T> {
    /// A state given by Euler angles, with its trigonometry computed from them.
    fn from(state: State<T>) -> Self {
        Self {
            trig: AttitudeTrig::from_euler(&state.attitude),
            state,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::UnitQuaternion;

    /// The rotation's trigonometry equals the Euler angles' to round-off, through both
    /// constructors, for quaternions of any sign and scale.
    #[test]
    fn rotation_trig_equals_euler_trig() {
        let w = Vector3::new(0.3, -0.7, 1.1);
        let cases: [(f64, f64, f64); 6] = [
            (0.1, -0.2, 0.3),
            (-1.2, 0.9, -2.8),
            (0.0, 0.0, 3.1),
            (1.4, -1.3, 0.5),
            (2.5, 0.4, -1.7),
            (-0.3, 1.5, 1.6),
        ];
        for (phi, theta, psi) in cases {
            let q = UnitQuaternion::from_euler_angles(phi, theta, psi);
            let euler = AttitudeTrig::from_euler(&Vector3::new(phi, theta, psi));
            for scale in [1.0, -3.0, 1e-200, 1e200, -1e300] {
                let s = EstimatedState::from_quaternion(
                    Vector3::zeros(),
                    Vector3::zeros(),
                    &(q.into_inner() * scale),
                    w,
                );
                let t = s.trig();
                let d = (t.tilt_cosine - euler.tilt_cosine)
                    .abs()
                    .max((t.sin_yaw - euler.sin_yaw).abs())
                    .max((t.cos_yaw - euler.cos_yaw).abs());
                assert!(
                    d < 1e-14 / theta.cos(),
                    "{phi} {theta} {psi} x{scale}: {t:?}"
                );
                let a = s.state().attitude;
                assert!(
                    (a - Vector3::new(phi, theta, psi)).amax() < 1e-14 / theta.cos(),
                    "{a}"
                );
            }
            let r = q.to_rotation_matrix().into_inner();
            let s = EstimatedState::from_rotation(Vector3::zeros(), Vector3::zeros(), &r, w);
            assert!((s.trig().tilt_cosine - euler.tilt_cosine).abs() < 1e-15);
        }
        for bad in [
            Quaternion::new(0.0, 0.0, 0.0, 0.0),
            Quaternion::new(f64::NAN, 0.0, 0.0, 1.0),
            Quaternion::new(f64::INFINITY, 0.0, 0.0, 0.0),
        ] {
            let s = EstimatedState::from_quaternion(Vector3::zeros(), Vector3::zeros(), &bad, w);
            assert!(!s.state().attitude.iter().all(|a| a.is_finite()), "{bad:?}");
        }
    }

    /// In `f32` too, a quaternion of any scale (rescaled beyond `[1e-8, 1e8]` in squared norm)
    /// gives the Euler angles and trigonometry to single-precision round-off.
    #[test]
    fn f32_quaternions_of_any_scale() {
        let (phi, theta, psi) = (0.7f64, -1.1, 2.6);
        let q = UnitQuaternion::from_euler_angles(phi, theta, psi).into_inner();
        let euler = AttitudeTrig::from_euler(&Vector3::new(phi, theta, psi));
        for scale in [1.0f32, -1e-3, 1e-4, 1e-21, 1e4, -1e19] {
            let q32 = Quaternion::new(q.w as f32, q.i as f32, q.j as f32, q.k as f32) * scale;
            let s = EstimatedState::from_quaternion(
                Vector3::zeros(),
                Vector3::zeros(),
                &q32,
                Vector3::zeros(),
            );
            let a = s.state().attitude;
            let t = s.trig();
            let err = (f64::from(a.x) - phi)
                .abs()
                .max((f64::from(a.y) - theta).abs())
                .max((f64::from(a.z) - psi).abs())
                .max((f64::from(t.tilt_cosine) - euler.tilt_cosine).abs())
                .max((f64::from(t.sin_yaw) - euler.sin_yaw).abs())
                .max((f64::from(t.cos_yaw) - euler.cos_yaw).abs());
            assert!(err < 2e-6, "x{scale}: {a:?} {t:?}");
        }
    }

    /// A state converted from Euler angles carries exactly the Euler path's trigonometry.
    #[test]
    fn from_state_is_the_euler_path() {
        let s = State {
            position: Vector3::zeros(),
            velocity: Vector3::zeros(),
            attitude: Vector3::new(0.3f32, -0.2, 2.0),
            attitude_rate: Vector3::zeros(),
        };
        let e = EstimatedState::from(s);
        assert_eq!(e.trig(), &Measurement::trig(&s));
        assert_eq!(e.state(), &s);
    }
}
