//! A sequence of waypoints joined by rest-to-rest minimum-jerk segments.
//!
//! Between waypoints `k` and `k + 1`, reached at times `t_k < t_{k+1}`, with
//! `h = t_{k+1} - t_k`, `tau = (t - t_k) / h` and `dP = P_{k+1} - P_k`:
//!
//! ```text
//! P_d(t) = P_k + dP s(tau)              s(tau)   = 10 tau^3 - 15 tau^4 + 6 tau^5
//! V_d(t) = dP s'(tau) / h               s'(tau)  = 30 tau^2 (1 - tau)^2
//! A_d(t) = dP s''(tau) / h^2            s''(tau) = 60 tau (1 - tau) (1 - 2 tau)
//! psi_d(t) = psi~_k + (psi~_{k+1} - psi~_k) s(tau)
//! ```
//!
//! `s` is the minimum-jerk profile (Flash and Hogan 1985; see [`crate::quintic`]): it minimises
//! the integral of the squared jerk among all motions from rest to rest, so the vehicle stops at
//! every waypoint (zero velocity and acceleration there) and position, velocity and acceleration
//! are continuous across every waypoint. Peak speed `1.875 |dP| / h` at `tau = 1/2`; peak
//! acceleration `(10 / sqrt 3) |dP| / h^2 = 5.77 |dP| / h^2` at `tau = 1/2 -+ 1/(2 sqrt 3)`.
//!
//! Yaw turns the shortest way: the unwrapped yaws are `psi~_0 = psi_0`,
//! `psi~_{k+1} = psi~_k + wrap(psi_{k+1} - psi~_k)` with `wrap` to `(-pi, pi]` (a half turn goes
//! counter-clockwise, `+pi`). So the reference yaw is continuous and equals the given yaw at each
//! waypoint up to a multiple of `2 pi`, which the attitude error (wrapped to `(-pi, pi]`) does not
//! see.
//!
//! Before `t_0` the first waypoint is held, after the last time the last one (zero velocity and
//! acceleration). The list has a fixed capacity `N` (no heap): `Waypoints<T, N>` holds `1..=N`
//! waypoints.

use crate::pid::wrap_angle;
use crate::quintic::{locate, min_jerk};
use crate::real::Real;
use crate::reference::Trajectory;
use crate::state::Reference;
use crate::trajectory_error::TrajectoryError;
use nalgebra::Vector3;

/// One waypoint: where to be, facing where, and when.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Waypoint<T> {
    /// Position `(x, y, z)` [m], each finite.
    pub position: Vector3<T>,
    /// Yaw [rad], finite (any value; the path turns the shortest way to it).
    pub yaw: T,
    /// Arrival time [s] since the trajectory's start, finite and strictly greater than the
    /// previous waypoint's.
    pub time: T,
}

impl<T: Real> Waypoint<T> {
    /// A waypoint at `position` [m] with `yaw` [rad], reached at `time` [s].
    pub fn new(position: Vector3<T>, yaw: T, time: T) -> Self {
        Self {
            position,
            yaw,
            time,
        }
    }
}

/// Up to `N` waypoints joined by minimum-jerk segments (see the [module](self) docs). Built only
/// by [`Waypoints::new`], which validates, so every value is a valid trajectory.
///
/// ```
/// use nalgebra::Vector3;
/// use quadctl_core::reference::Trajectory;
/// use quadctl_core::waypoints::{Waypoint, Waypoints};
/// let path = Waypoints::<f64, 4>::new(&[
///     Waypoint::new(Vector3::new(0.0, 0.0, 1.0), 0.0, 0.0),
///     Waypoint::new(Vector3::new(2.0, 0.0, 1.0), 0.0, 4.0),
/// ])
/// .unwrap();
/// let mid = path.sample(2.0);
/// assert_eq!(mid.position.x, 1.0); // s(1/2) = 1/2
/// assert_eq!(mid.velocity.x, 1.875 * 2.0 / 4.0); // peak speed 1.875 |dP| / h
/// assert_eq!(path.sample(9.0).position.x, 2.0); // holds the last waypoint
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Waypoints<T, const N: usize> {
    /// The waypoints as given; entries `len..N` repeat the last one.
    points: [Waypoint<T>; N],
    /// The unwrapped yaws `psi~_k`.
    unwrapped_yaw: [T; N],
    /// How many entries of `points` are used, `1..=N`.
    len: usize,
}

impl<T: Real, const N: usize> Waypoints<T, N> {
    /// Validates `points` and copies them into the fixed-capacity list.
    ///
    /// Errors, each naming the argument (and the index of the entry):
    /// - [`TrajectoryError::TooShort`] `"waypoints"` if `points` is empty;
    /// - [`TrajectoryError::TooLong`] `"waypoints"` if it holds more than `N`;
    /// - [`TrajectoryError::InvalidEntry`] `"waypoints.position (x|y|z)"`, `"waypoints.yaw"` if
    ///   not finite;
    /// - [`TrajectoryError::InvalidEntry`] `"waypoints.time"` at index `k` if `t_k` is not finite,
    ///   or not strictly greater than `t_{k-1}` in `T`, or so close to it that the segment's
    ///   velocity or acceleration overflows.
    pub fn new(points: &[Waypoint<T>]) -> Result<Self, TrajectoryError> {
        let Some(&first) = points.first() else {
            return Err(TrajectoryError::TooShort {
                name: "waypoints",
                len: 0,
                min: 1,
            });
        };
        if points.len() > N {
            return Err(TrajectoryError::TooLong {
                name: "waypoints",
                len: points.len(),
                capacity: N,
            });
        }
        const TIME: &str = "finite, > the previous time and far enough from it that the segment's \
                            acceleration is finite [s]";
        let mut out = Self {
            points: [first; N],
            unwrapped_yaw: [first.yaw; N],
            len: points.len(),
        };
        let mut previous: Option<(Waypoint<T>, T)> = None;
        for (k, ((p, slot), yaw_slot)) in points
            .iter()
            .zip(out.points.iter_mut())
            .zip(out.unwrapped_yaw.iter_mut())
            .enumerate()
        {
            TrajectoryError::finite3(
                &[
                    "waypoints.position (x)",
                    "waypoints.position (y)",
                    "waypoints.position (z)",
                ],
                k,
                [p.position.x, p.position.y, p.position.z].map(T::to_f64),
                "finite [m]",
            )?;
            TrajectoryError::finite("waypoints.yaw", k, p.yaw.to_f64(), "finite [rad]")?;
            TrajectoryError::finite("waypoints.time", k, p.time.to_f64(), TIME)?;
            let yaw = match previous {
                None => p.yaw,
                Some((q, q_yaw)) => {
                    let h = p.time - q.time;
                    let dp = p.position - q.position;
                    let dpsi = wrap_angle(p.yaw - q_yaw);
                    // Peak |A| = 5.77 |dP| / h^2: check the largest factor in T.
                    let a = (dp.amax().max(dpsi.abs()) * T::c(6.0)) / h / h;
                    if !(h > T::zero() && a.is_finite()) {
                        return Err(TrajectoryError::InvalidEntry {
                            name: "waypoints.time",
                            index: k,
                            value: p.time.to_f64(),
                            valid: TIME,
                        });
                    }
                    q_yaw + dpsi
                }
            };
            if !yaw.is_finite() {
                // The unwrapped yaw grows by at most pi per waypoint: only absurd inputs get here.
                return Err(TrajectoryError::InvalidEntry {
                    name: "waypoints.yaw",
                    index: k,
                    value: p.yaw.to_f64(),
                    valid: "finite, with a finite accumulated turn [rad]",
                });
            }
            *slot = *p;
            *yaw_slot = yaw;
            previous = Some((*p, yaw));
        }
        // Pad with the last waypoint, so unused entries are harmless.
        let (last, last_yaw) = previous.unwrap_or((first, first.yaw));
        for (slot, yaw_slot) in out
            .points
            .iter_mut()
            .zip(out.unwrapped_yaw.iter_mut())
            .skip(points.len())
        {
            *slot = last;
            *yaw_slot = last_yaw;
        }
        Ok(out)
    }

    /// The waypoints as given (`1..=N` of them).
    pub fn points(&self) -> &[Waypoint<T>] {
        self.points.get(..self.len).unwrap_or(&self.points)
    }

    /// The unwrapped yaw `psi~_k` [rad] the path reaches at each waypoint (equal to the given yaw
    /// up to a multiple of `2 pi`).
    pub fn unwrapped_yaws(&self) -> &[T] {
        self.unwrapped_yaw
            .get(..self.len)
            .unwrap_or(&self.unwrapped_yaw)
    }

    /// Holds waypoint `k` (clamped to the list): its position and unwrapped yaw, at rest.
    fn hold(&self, k: usize) -> Reference<T> {
        let k = k.min(self.len.saturating_sub(1));
        match (self.points.get(k), self.unwrapped_yaw.get(k)) {
            (Some(p), Some(&yaw)) => Reference {
                position: p.position,
                velocity: Vector3::zeros(),
                acceleration: Vector3::zeros(),
                yaw,
            },
            // Unreachable for N >= 1 (new() rejects N = 0 by TooLong); a safe value anyway.
            _ => Reference::setpoint(Vector3::zeros()),
        }
    }
}

impl<T: Real, const N: usize> Trajectory<T> for Waypoints<T, N> {
    /// The minimum-jerk segment that contains `t`, or a hold before the first and after the last
    /// waypoint (see the [module](self) docs). `O(log N)`.
    fn sample(&self, t: T) -> Reference<T> {
        let t = if t.is_finite() { t } else { T::zero() };
        let last = self.len.saturating_sub(1);
        let time = |i: usize| self.points.get(i).map_or(T::zero(), |p| p.time);
        if last == 0 || t <= time(0) {
            return self.hold(0);
        }
        if t >= time(last) {
            return self.hold(last);
        }
        let (k, tau, h) = locate(self.len, time, t);
        let (Some(p0), Some(p1), Some(&y0), Some(&y1)) = (
            self.points.get(k),
            self.points.get(k + 1),
            self.unwrapped_yaw.get(k),
            self.unwrapped_yaw.get(k + 1),
        ) else {
            return self.hold(k);
        };
        let s = min_jerk(tau);
        let dp = p1.position - p0.position;
        Reference {
            position: p0.position + dp * s.value,
            velocity: dp * (s.d1 / h),
            acceleration: dp * (s.d2 / (h * h)),
            yaw: y0 + (y1 - y0) * s.value,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wp<T: Real>(x: f64, y: f64, z: f64, yaw: f64, time: f64) -> Waypoint<T> {
        Waypoint::new(
            Vector3::new(T::c(x), T::c(y), T::c(z)),
            T::c(yaw),
            T::c(time),
        )
    }

    fn square<T: Real>() -> [Waypoint<T>; 5] {
        [
            wp(0.0, 0.0, 1.0, 0.0, 1.0),
            wp(1.0, 0.0, 1.0, 3.0, 3.0),
            wp(1.0, 1.0, 1.5, -3.0, 4.5),
            wp(0.0, 1.0, 1.0, 1.0, 7.0),
            wp(0.0, 0.0, 1.0, 0.0, 9.0),
        ]
    }

    /// Tolerance of values computed directly (a few roundings of O(1) numbers).
    fn exact_tol<T: Real>() -> f64 {
        16.0 * T::EPS.to_f64()
    }

    fn waypoints_are_reached_at_rest<T: Real>() {
        let pts = square::<T>();
        let path = Waypoints::<T, 8>::new(&pts).unwrap();
        assert_eq!(path.points(), &pts[..]);
        for (p, &yaw) in pts.iter().zip(path.unwrapped_yaws()) {
            let r = path.sample(p.time);
            assert_eq!(r.position, p.position, "at t = {:?}", p.time);
            assert_eq!(r.velocity, Vector3::zeros());
            assert_eq!(r.acceleration, Vector3::zeros());
            assert_eq!(r.yaw, yaw);
            // The unwrapped yaw is the given one up to whole turns.
            let turns = (yaw.to_f64() - p.yaw.to_f64()) / core::f64::consts::TAU;
            assert!((turns - turns.round()).abs() < exact_tol::<T>(), "{turns}");
        }
        // 0 -> 3 turns +3; 3 -> -3 the short way (+0.283, not -6); then -2.283 to 1 and -1 to 0.
        let tau = core::f64::consts::TAU;
        let want = [0.0, 3.0, tau - 3.0, 1.0, 0.0];
        for (y, w) in path.unwrapped_yaws().iter().zip(want) {
            assert!(
                (y.to_f64() - w).abs() < exact_tol::<T>() * 8.0,
                "{y:?} vs {w}"
            );
        }
    }

    fn holds_before_and_after<T: Real>() {
        let pts = square::<T>();
        let path = Waypoints::<T, 5>::new(&pts).unwrap();
        for t in [-5.0, 0.0, 0.999, f64::NAN, f64::NEG_INFINITY] {
            let r = path.sample(T::c(t));
            assert_eq!(r.position, pts[0].position, "t = {t}");
            assert_eq!(
                (r.velocity, r.acceleration),
                (Vector3::zeros(), Vector3::zeros())
            );
            assert_eq!(r.yaw, pts[0].yaw);
        }
        assert_eq!(path.sample(T::c(f64::NAN)), path.sample(T::zero()));
        for t in [9.0, 9.001, 1e6] {
            let r = path.sample(T::c(t));
            assert_eq!(r.position, pts[4].position, "t = {t}");
            assert_eq!(
                (r.velocity, r.acceleration),
                (Vector3::zeros(), Vector3::zeros())
            );
            assert_eq!(r.yaw, path.unwrapped_yaws()[4]);
        }
        // A single waypoint is a setpoint.
        let one = Waypoints::<T, 1>::new(&pts[2..3]).unwrap();
        for t in [-1.0, 4.5, 100.0] {
            let r = one.sample(T::c(t));
            assert_eq!((r.position, r.yaw), (pts[2].position, pts[2].yaw));
            assert_eq!(r.velocity, Vector3::zeros());
        }
    }

    /// At each segment's midpoint: `s = 1/2`, `s' = 15/8`, `s'' = 0`; at `tau = 1/4`:
    /// `s = 0.103515625`, `s' = 135/128`, `s'' = 45/8`.
    fn segment_closed_form<T: Real>() {
        let pts = [
            wp::<T>(0.0, 0.0, 0.0, 0.0, 0.0),
            wp(2.0, -1.0, 4.0, 1.0, 2.0),
        ];
        let path = Waypoints::<T, 2>::new(&pts).unwrap();
        let check = |got: T, want: f64| {
            let tol = exact_tol::<T>() * want.abs().max(1.0);
            assert!((got.to_f64() - want).abs() <= tol, "{got:?} vs {want}");
        };
        let dp = [2.0, -1.0, 4.0];
        for (t, s, ds, dds) in [
            (1.0, 0.5, 15.0 / 8.0, 0.0),
            (0.5, 0.103515625, 135.0 / 128.0, 45.0 / 8.0),
        ] {
            let r = path.sample(T::c(t));
            for (i, dp) in dp.iter().enumerate() {
                check(r.position[i], dp * s);
                check(r.velocity[i], dp * ds / 2.0);
                check(r.acceleration[i], dp * dds / 4.0);
            }
            check(r.yaw, s);
        }
    }

    fn validation_names_the_argument_and_index<T: Real>() {
        assert_eq!(
            Waypoints::<T, 4>::new(&[]),
            Err(TrajectoryError::TooShort {
                name: "waypoints",
                len: 0,
                min: 1
            })
        );
        let pts = square::<T>();
        assert!(matches!(
            Waypoints::<T, 4>::new(&pts),
            Err(TrajectoryError::TooLong {
                name: "waypoints",
                len: 5,
                capacity: 4
            })
        ));
        assert!(matches!(
            Waypoints::<T, 0>::new(&pts[..1]),
            Err(TrajectoryError::TooLong { capacity: 0, .. })
        ));
        let entry = |pts: &[Waypoint<T>]| match Waypoints::<T, 8>::new(pts) {
            Err(TrajectoryError::InvalidEntry { name, index, .. }) => (name, index),
            other => panic!("{other:?}"),
        };
        let mut bad = pts;
        bad[2].time = bad[1].time;
        assert_eq!(entry(&bad), ("waypoints.time", 2));
        bad[2].time = T::c(2.0);
        assert_eq!(entry(&bad), ("waypoints.time", 2));
        let mut bad = pts;
        bad[3].time = T::c(f64::NAN);
        assert_eq!(entry(&bad), ("waypoints.time", 3));
        let mut bad = pts;
        bad[1].position.y = T::c(f64::INFINITY);
        assert_eq!(entry(&bad), ("waypoints.position (y)", 1));
        let mut bad = pts;
        bad[4].yaw = T::c(f64::NAN);
        assert_eq!(entry(&bad), ("waypoints.yaw", 4));
        // A gap so short that the acceleration overflows T.
        let mut bad = pts;
        bad[1].time = bad[0].time + T::EPS;
        bad[1].position.x = T::max_value().unwrap_or(T::one()) / T::c(4.0);
        assert_eq!(entry(&bad), ("waypoints.time", 1));
    }

    crate::test_util::both!(
        waypoints_are_reached_at_rest,
        holds_before_and_after,
        segment_closed_form,
        validation_names_the_argument_and_index,
    );
}
