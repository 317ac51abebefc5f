//! A trajectory given as samples (a planner's output, a recorded flight), borrowed, not copied.
//!
//! Between samples `k` and `k + 1` (times `t_k < t_{k+1}`, `h = t_{k+1} - t_k`,
//! `tau = (t - t_k) / h`) each axis is the quintic Hermite interpolant that matches the given
//! position, velocity and acceleration at both samples (see [`crate::quintic`]):
//!
//! ```text
//! P_d(t) = P_k + H5 (P_{k+1} - P_k) + h (H1 V_k + H4 V_{k+1}) + h^2 (H2 A_k + H3 A_{k+1})
//! V_d(t) = dP_d/dt,   A_d(t) = d^2P_d/dt^2      (the basis functions' derivatives / h, / h^2)
//! psi_d(t) = psi_k + wrap(psi_{k+1} - psi_k) tau
//! ```
//!
//! Why quintic Hermite rather than linear or cubic interpolation: it is the lowest degree that
//! uses all three given quantities, so the reference velocity is exactly the derivative of the
//! reference position and the acceleration exactly that of the velocity, all three pass through
//! the samples and are continuous across them; linear interpolation of each array separately
//! would make velocity disagree with position, and a cubic Hermite would leave the acceleration
//! discontinuous. For samples of a smooth trajectory the interpolation error is `O(h^6)`.
//!
//! Yaw is interpolated linearly, the shortest way (`wrap` to `(-pi, pi]`). It equals the given
//! yaw at every sample, so yaw given unwrapped stays continuous, and yaw given wrapped jumps by
//! `2 pi` only at samples, which the attitude error (wrapped to `(-pi, pi]`) does not see.
//!
//! Before the first sample its position and yaw are held, after the last sample the last ones,
//! with zero velocity and acceleration (so the velocity steps there unless the end samples are
//! at rest). A single sample gives that hold at every `t`, with the sample's own velocity and
//! acceleration at exactly its time.

use crate::pid::wrap_angle;
use crate::quintic::{acceleration_basis, locate, min_jerk, velocity_basis};
use crate::real::Real;
use crate::reference::Trajectory;
use crate::state::Reference;
use crate::trajectory_error::TrajectoryError;
use nalgebra::Vector3;

/// A sampled trajectory over borrowed arrays (see the [module](self) docs). Built only by
/// [`Sampled::new`], which validates, so every value is a valid trajectory.
///
/// ```
/// use quadctl_core::reference::Trajectory;
/// use quadctl_core::sampled::Sampled;
/// let t = [0.0, 1.0];
/// let position = [[0.0, 0.0, 1.0], [1.0, 0.0, 1.0]];
/// let rest = [[0.0; 3]; 2];
/// let yaw = [0.0, 0.5];
/// let s = Sampled::new(&t, &position, &rest, &rest, &yaw).unwrap();
/// let mid = s.sample(0.5);
/// assert_eq!((mid.position.x, mid.velocity.x, mid.yaw), (0.5, 1.875, 0.25));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sampled<'a, T> {
    t: &'a [T],
    position: &'a [[T; 3]],
    velocity: &'a [[T; 3]],
    acceleration: &'a [[T; 3]],
    yaw: &'a [T],
}

impl<'a, T: Real> Sampled<'a, T> {
    /// Validates and borrows the samples: times `t` [s], positions [m], velocities [m/s],
    /// accelerations [m/s^2] (each `[x, y, z]`) and yaws [rad].
    ///
    /// Errors, each naming the argument (and the index of the entry):
    /// - [`TrajectoryError::TooShort`] `"sampled.t"` if there is no sample;
    /// - [`TrajectoryError::LengthMismatch`] `"sampled.position"`, `"sampled.velocity"`,
    ///   `"sampled.acceleration"` or `"sampled.yaw"` if not as long as `t`;
    /// - [`TrajectoryError::InvalidEntry`] `"sampled.t"` at index `k` if `t_k` is not finite or
    ///   not strictly greater than `t_{k-1}` in `T`;
    /// - [`TrajectoryError::InvalidEntry`] `"sampled.position (x|y|z)"` (and the same for
    ///   velocity and acceleration) or `"sampled.yaw"` if not finite.
    pub fn new(
        t: &'a [T],
        position: &'a [[T; 3]],
        velocity: &'a [[T; 3]],
        acceleration: &'a [[T; 3]],
        yaw: &'a [T],
    ) -> Result<Self, TrajectoryError> {
        let n = t.len();
        if n == 0 {
            return Err(TrajectoryError::TooShort {
                name: "sampled.t",
                len: 0,
                min: 1,
            });
        }
        for (name, len) in [
            ("sampled.position", position.len()),
            ("sampled.velocity", velocity.len()),
            ("sampled.acceleration", acceleration.len()),
            ("sampled.yaw", yaw.len()),
        ] {
            if len != n {
                return Err(TrajectoryError::LengthMismatch {
                    name,
                    len,
                    reference: "sampled.t",
                    expected: n,
                });
            }
        }
        const TIME: &str = "finite and > the previous time [s]";
        let mut previous: Option<T> = None;
        for (k, &tk) in t.iter().enumerate() {
            let increasing = previous.is_none_or(|p| tk > p);
            if !(tk.is_finite() && increasing) {
                return Err(TrajectoryError::InvalidEntry {
                    name: "sampled.t",
                    index: k,
                    value: tk.to_f64(),
                    valid: TIME,
                });
            }
            previous = Some(tk);
        }
        let xyz = |x, y, z| [x, y, z];
        for (names, array, valid) in [
            (
                xyz(
                    "sampled.position (x)",
                    "sampled.position (y)",
                    "sampled.position (z)",
                ),
                position,
                "finite [m]",
            ),
            (
                xyz(
                    "sampled.velocity (x)",
                    "sampled.velocity (y)",
                    "sampled.velocity (z)",
                ),
                velocity,
                "finite [m/s]",
            ),
            (
                xyz(
                    "sampled.acceleration (x)",
                    "sampled.acceleration (y)",
                    "sampled.acceleration (z)",
                ),
                acceleration,
                "finite [m/s^2]",
            ),
        ] {
            for (k, v) in array.iter().enumerate() {
                TrajectoryError::finite3(&names, k, v.map(T::to_f64), valid)?;
            }
        }
        for (k, y) in yaw.iter().enumerate() {
            TrajectoryError::finite("sampled.yaw", k, y.to_f64(), "finite [rad]")?;
        }
        Ok(Self {
            t,
            position,
            velocity,
            acceleration,
            yaw,
        })
    }

    /// The number of samples (at least 1).
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Always `false`: a validated trajectory has at least one sample.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The sample times [s].
    pub fn times(&self) -> &'a [T] {
        self.t
    }

    /// Holds sample `k`'s position and yaw, at rest.
    fn hold(&self, k: usize) -> Reference<T> {
        Reference {
            position: self
                .position
                .get(k)
                .map_or(Vector3::zeros(), |p| Vector3::from(*p)),
            velocity: Vector3::zeros(),
            acceleration: Vector3::zeros(),
            yaw: self.yaw.get(k).copied().unwrap_or(T::zero()),
        }
    }
}

/// Entry `k` of `a` as a vector (zero if out of range, which validation rules out).
#[inline]
fn at<T: Real>(a: &[[T; 3]], k: usize) -> Vector3<T> {
    a.get(k).map_or(Vector3::zeros(), |v| Vector3::from(*v))
}

impl<T: Real> Trajectory<T> for Sampled<'_, T> {
    /// The quintic Hermite interpolant on the segment that contains `t`, or a hold before the
    /// first and after the last sample (see the [module](self) docs). `O(log n)`.
    fn sample(&self, t: T) -> Reference<T> {
        let t = if t.is_finite() { t } else { T::zero() };
        let n = self.t.len();
        let time = |i: usize| self.t.get(i).copied().unwrap_or(T::zero());
        let last = n.saturating_sub(1);
        if t < time(0) {
            return self.hold(0);
        }
        if t > time(last) {
            return self.hold(last);
        }
        if n == 1 {
            // t is the sample's time.
            return Reference {
                velocity: at(self.velocity, 0),
                acceleration: at(self.acceleration, 0),
                ..self.hold(0)
            };
        }
        let (k, tau, h) = locate(n, time, t);
        let (p0, p1) = (at(self.position, k), at(self.position, k + 1));
        let (v0, v1) = (at(self.velocity, k), at(self.velocity, k + 1));
        let (a0, a1) = (at(self.acceleration, k), at(self.acceleration, k + 1));
        let h5 = min_jerk(tau);
        let (h1, h4) = velocity_basis(tau);
        let (h2, h3) = acceleration_basis(tau);
        let dp = p1 - p0;
        let hh = h * h;
        let position = p0
            + dp * h5.value
            + (v0 * h1.value + v1 * h4.value) * h
            + (a0 * h2.value + a1 * h3.value) * hh;
        let velocity = dp * (h5.d1 / h) + v0 * h1.d1 + v1 * h4.d1 + (a0 * h2.d1 + a1 * h3.d1) * h;
        let acceleration =
            dp * (h5.d2 / hh) + (v0 * h1.d2 + v1 * h4.d2) / h + a0 * h2.d2 + a1 * h3.d2;
        let (y0, y1) = (
            self.yaw.get(k).copied().unwrap_or(T::zero()),
            self.yaw.get(k + 1).copied().unwrap_or(T::zero()),
        );
        Reference {
            position,
            velocity,
            acceleration,
            yaw: y0 + wrap_angle(y1 - y0) * tau,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn validation_names_the_argument_and_index<T: Real>() {
        let t = [T::c(0.0), T::c(1.0), T::c(2.0)];
        let p = [[T::one(); 3]; 3];
        let y = [T::zero(); 3];
        assert!(Sampled::new(&t, &p, &p, &p, &y).is_ok());
        assert_eq!(
            Sampled::<T>::new(&[], &[], &[], &[], &[]),
            Err(TrajectoryError::TooShort {
                name: "sampled.t",
                len: 0,
                min: 1
            })
        );
        assert_eq!(
            Sampled::new(&t, &p, &p[..2], &p, &y),
            Err(TrajectoryError::LengthMismatch {
                name: "sampled.velocity",
                len: 2,
                reference: "sampled.t",
                expected: 3
            })
        );
        assert!(matches!(
            Sampled::new(&t, &p, &p, &p, &y[..1]),
            Err(TrajectoryError::LengthMismatch {
                name: "sampled.yaw",
                ..
            })
        ));
        let entry = |t: &[T], p: &[[T; 3]], v: &[[T; 3]], a: &[[T; 3]], y: &[T]| match Sampled::new(
            t, p, v, a, y,
        ) {
            Err(TrajectoryError::InvalidEntry { name, index, .. }) => (name, index),
            other => panic!("{other:?}"),
        };
        let mut bt = t;
        bt[2] = bt[1];
        assert_eq!(entry(&bt, &p, &p, &p, &y), ("sampled.t", 2));
        bt[2] = T::c(0.5);
        assert_eq!(entry(&bt, &p, &p, &p, &y), ("sampled.t", 2));
        let mut bt = t;
        bt[0] = T::c(f64::NEG_INFINITY);
        assert_eq!(entry(&bt, &p, &p, &p, &y), ("sampled.t", 0));
        let mut bp = p;
        bp[1][2] = T::c(f64::NAN);
        assert_eq!(entry(&t, &bp, &p, &p, &y), ("sampled.position (z)", 1));
        assert_eq!(entry(&t, &p, &bp, &p, &y), ("sampled.velocity (z)", 1));
        assert_eq!(entry(&t, &p, &p, &bp, &y), ("sampled.acceleration (z)", 1));
        let mut by = y;
        by[2] = T::c(f64::INFINITY);
        assert_eq!(entry(&t, &p, &p, &p, &by), ("sampled.yaw", 2));
    }

    /// The interpolant passes through every sample exactly (tau = 0 at the sample's own
    /// segment), holds outside, and NaN t is t = 0.
    fn passes_through_samples_and_holds<T: Real>() {
        let t = [T::c(-1.0), T::c(0.5), T::c(2.0), T::c(2.25)];
        let p = [
            [1.0, 2.0, 3.0],
            [0.5, -1.0, 2.0],
            [0.0, 0.0, 1.0],
            [4.0, 1.0, 0.0],
        ]
        .map(|v| v.map(T::c));
        let v = [
            [0.1, 0.0, -0.2],
            [1.0, 2.0, 0.0],
            [-1.0, 0.5, 0.3],
            [0.0, 1.0, 2.0],
        ]
        .map(|v| v.map(T::c));
        let a = [
            [0.0, 1.0, 0.0],
            [2.0, -1.0, 0.5],
            [0.0, 0.0, -3.0],
            [1.0, 1.0, 1.0],
        ]
        .map(|v| v.map(T::c));
        let y = [0.0, 3.0, -3.0, 1.0].map(T::c);
        let s = Sampled::new(&t, &p, &v, &a, &y).unwrap();
        assert_eq!((s.len(), s.is_empty(), s.times()), (4, false, &t[..]));
        for k in 0..3 {
            let r = s.sample(t[k]);
            assert_eq!(r.position, Vector3::from(p[k]), "sample {k}");
            assert_eq!(r.velocity, Vector3::from(v[k]), "sample {k}");
            assert_eq!(r.acceleration, Vector3::from(a[k]), "sample {k}");
            assert_eq!(r.yaw, y[k]);
        }
        // The last sample is reached from the left (tau = 1): equal to rounding.
        let r = s.sample(t[3]);
        let tol = 64.0 * T::EPS.to_f64() * 16.0;
        for i in 0..3 {
            assert!((r.position[i] - p[3][i]).abs().to_f64() <= tol, "{r:?}");
            assert!(
                (r.velocity[i] - v[3][i]).abs().to_f64() <= tol * 4.0,
                "{r:?}"
            );
            assert!(
                (r.acceleration[i] - a[3][i]).abs().to_f64() <= tol * 16.0,
                "{r:?}"
            );
        }
        // -3 -> 1 turns the short way: +4 - 2 pi.
        let want = -3.0 + (4.0 - core::f64::consts::TAU);
        assert!((r.yaw.to_f64() - want).abs() <= tol, "{:?}", r.yaw);
        // 0 -> 3 midway 1.5; 3 -> -3 midway turns through pi, not through 0.
        let mid = |k: usize| s.sample((t[k] + t[k + 1]) * T::c(0.5)).yaw.to_f64();
        assert!((mid(0) - 1.5).abs() <= tol);
        assert!((mid(1) - core::f64::consts::PI).abs() <= tol);
        for tt in [-5.0, -1.0001] {
            let r = s.sample(T::c(tt));
            assert_eq!((r.position, r.yaw), (Vector3::from(p[0]), y[0]));
            assert_eq!(
                (r.velocity, r.acceleration),
                (Vector3::zeros(), Vector3::zeros())
            );
        }
        for tt in [2.2501, 1e6] {
            let r = s.sample(T::c(tt));
            assert_eq!((r.position, r.yaw), (Vector3::from(p[3]), y[3]));
            assert_eq!(
                (r.velocity, r.acceleration),
                (Vector3::zeros(), Vector3::zeros())
            );
        }
        assert_eq!(s.sample(T::c(f64::NAN)), s.sample(T::zero()));
        // One sample: the hold, with its own velocity and acceleration at its time.
        let one = Sampled::new(&t[1..2], &p[1..2], &v[1..2], &a[1..2], &y[1..2]).unwrap();
        let r = one.sample(t[1]);
        assert_eq!(
            (r.position, r.velocity, r.acceleration),
            (
                Vector3::from(p[1]),
                Vector3::from(v[1]),
                Vector3::from(a[1])
            )
        );
        assert_eq!(one.sample(T::c(7.0)), one.hold(0));
        assert_eq!(one.sample(T::c(-7.0)), one.hold(0));
    }

    /// A quintic polynomial is reproduced exactly (to rounding): its samples at any knots
    /// determine the Hermite interpolant, which is the polynomial itself.
    fn reproduces_a_quintic<T: Real>() {
        // q(t) = 1 - t + 0.5 t^2 + 0.25 t^3 - 0.1 t^4 + 0.02 t^5 on every axis (scaled).
        let c = [1.0, -1.0, 0.5, 0.25, -0.1, 0.02];
        let q = |t: f64, d: usize| -> f64 {
            let mut sum = 0.0;
            for (i, ci) in c.iter().enumerate().skip(d) {
                let fall: f64 = (0..d).map(|j| (i - j) as f64).product();
                sum += ci * fall * t.powi((i - d) as i32);
            }
            sum
        };
        let knots = [0.0, 0.7, 1.5, 3.0];
        let t = knots.map(T::c);
        let at = |d: usize, scale: [f64; 3]| knots.map(|tk| scale.map(|s| T::c(s * q(tk, d))));
        let sc = [1.0, -2.0, 0.5];
        let (p, v, a) = (at(0, sc), at(1, sc), at(2, sc));
        let y = [T::zero(); 4];
        let s = Sampled::new(&t, &p, &v, &a, &y).unwrap();
        // |q| <= 3, |q'| <= 3, |q''| <= 3 on [0, 3]: a few hundred roundings of O(3) numbers
        // after division by h^2 >= 0.49.
        let tol = 2000.0 * T::EPS.to_f64();
        for k in 0..=60 {
            let tt = 0.05 * k as f64;
            let r = s.sample(T::c(tt));
            let tt = T::c(tt).to_f64();
            for (i, sc) in sc.iter().enumerate() {
                assert!(
                    (r.position[i].to_f64() - sc * q(tt, 0)).abs() <= tol,
                    "p t = {tt}"
                );
                assert!(
                    (r.velocity[i].to_f64() - sc * q(tt, 1)).abs() <= tol,
                    "v t = {tt}"
                );
                assert!(
                    (r.acceleration[i].to_f64() - sc * q(tt, 2)).abs() <= tol,
                    "a t = {tt}"
                );
            }
        }
    }

    crate::test_util::both!(
        validation_names_the_argument_and_index,
        passes_through_samples_and_holds,
        reproduces_a_quintic,
    );
}
