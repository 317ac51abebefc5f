//! References of the paper's simulations, evaluated at a time `t` without allocation: the step
//! to a setpoint (Figures 3-7) and the ascending circle (Figures 8-15).
//!
//! Each gives position, velocity, acceleration and yaw as a [`Reference`]. The paper's laws use
//! position and velocity; the acceleration is exact so that the (opt-in) feed-forward extension
//! and tests can use it.

use crate::error::DesignError;
use crate::real::Real;
use crate::state::Reference;
use nalgebra::Vector3;

/// A reference trajectory: the [`Reference`] to track at time `t` [s].
pub trait Trajectory<T: Real> {
    /// The reference at time `t` [s] (time since the trajectory's start). Never allocates; a
    /// validated trajectory gives a finite reference for every finite `t` of physical magnitude;
    /// a non-finite `t` is sampled as `t = 0`.
    fn sample(&self, t: T) -> Reference<T>;
}

/// Checks that each component of `v` is finite; the error names the component.
fn finite3<T: Real>(
    names: &[&'static str; 3],
    v: &Vector3<T>,
    valid: &'static str,
) -> Result<(), DesignError> {
    for (name, x) in names.iter().zip(v.iter()) {
        finite(name, *x, valid)?;
    }
    Ok(())
}

/// Checks that `x` is finite.
fn finite<T: Real>(name: &'static str, x: T, valid: &'static str) -> Result<(), DesignError> {
    DesignError::within(name, x.to_f64(), f64::MIN, f64::MAX, valid)
}

/// Hold a position and a yaw: zero velocity and acceleration at every `t`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setpoint<T> {
    /// Target position `(x_d, y_d, z_d)` [m], each finite.
    pub position: Vector3<T>,
    /// Target yaw `psi_d` [rad], finite.
    pub yaw: T,
}

impl<T: Real> Setpoint<T> {
    /// The target of Figures 3-7: `(1, 1, 1)` m, yaw 0 (from a start at rest at the origin).
    pub fn paper_step() -> Self {
        Self {
            position: Vector3::repeat(T::one()),
            yaw: T::zero(),
        }
    }

    /// Checks that position and yaw are finite; the error names the field.
    pub fn validate(&self) -> Result<(), DesignError> {
        finite3(
            &[
                "setpoint.position[0] (x)",
                "setpoint.position[1] (y)",
                "setpoint.position[2] (z)",
            ],
            &self.position,
            "finite [m]",
        )?;
        finite("setpoint.yaw", self.yaw, "finite [rad]")
    }
}

impl<T: Real> Trajectory<T> for Setpoint<T> {
    /// ```text
    /// P_d(t) = position,  V_d(t) = 0,  A_d(t) = 0,  psi_d(t) = yaw
    /// ```
    #[inline]
    fn sample(&self, _t: T) -> Reference<T> {
        Reference {
            position: self.position,
            velocity: Vector3::zeros(),
            acceleration: Vector3::zeros(),
            yaw: self.yaw,
        }
    }
}

/// A circle in the horizontal plane that climbs at a constant rate (a helix), Figures 8-15:
///
/// ```text
/// P_d(t) = (cx + r sin(w t),        cy + r cos(w t),       cz + c t)
/// V_d(t) = (r w cos(w t),          -r w sin(w t),          c)
/// A_d(t) = (-r w^2 sin(w t),       -r w^2 cos(w t),        0)
/// psi_d(t) = yaw
/// ```
///
/// At `t = 0` it is at `(cx, cy + r, cz)`, moving along `+x` for `w > 0` (clockwise seen from
/// above, z up). `|A_d| = r w^2` at every `t`.
///
/// ```
/// use quadctl_core::reference::{AscendingCircle, Trajectory};
/// let circle = AscendingCircle::<f64>::paper();
/// let r = circle.sample(0.0);
/// assert_eq!((r.position.x, r.position.y, r.position.z), (0.0, 1.0, 0.0));
/// assert!((circle.steady_tilt(9.806).to_degrees() - 38.64).abs() < 0.01);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AscendingCircle<T> {
    /// Centre `(cx, cy, cz)` at `t = 0` [m], each finite.
    pub center: Vector3<T>,
    /// Radius `r` [m], finite and >= 0 (0 is a vertical climb).
    pub radius: T,
    /// Angular rate `w` [rad/s], finite; its sign sets the direction of travel.
    pub angular_rate: T,
    /// Climb rate `c` [m/s], finite (negative descends).
    pub climb_rate: T,
    /// Constant reference yaw `psi_d` [rad], finite.
    pub yaw: T,
}

impl<T: Real> AscendingCircle<T> {
    /// The ascending circle of Figures 8-15, with the values the paper leaves out chosen here and
    /// only here.
    ///
    /// The paper states only that the run starts at `(0, 1, 0)` and that the reference attitude
    /// "changes continuously around 40 degrees" (Section 4.2, Figure 13). Chosen:
    ///
    /// - centre `(0, 0, 0)`, radius `r = 1 m`: the circle passes through the start `(0, 1, 0)`
    ///   at `t = 0`, so the run starts on the reference;
    /// - angular rate `w = 2.8 rad/s`: the centripetal acceleration `r w^2 = 7.84 m/s^2` needs a
    ///   steady tilt `atan(7.84 / 9.806) = 38.6 deg`, "around 40 degrees"
    ///   ([`AscendingCircle::steady_tilt`]); one lap takes `2 pi / w = 2.24 s`;
    /// - climb rate `c = 0.2 m/s`: a visible ascent (2 m in 10 s) that changes the tilt by a
    ///   negligible amount (no vertical acceleration);
    /// - yaw 0, as in the step scenario.
    pub fn paper() -> Self {
        Self {
            center: Vector3::zeros(),
            radius: T::one(),
            angular_rate: T::c(2.8),
            climb_rate: T::c(0.2),
            yaw: T::zero(),
        }
    }

    /// Checks every field: all finite, `radius >= 0`. The error names the field, e.g.
    /// `"circle.radius"`.
    pub fn validate(&self) -> Result<(), DesignError> {
        finite3(
            &[
                "circle.center[0] (x)",
                "circle.center[1] (y)",
                "circle.center[2] (z)",
            ],
            &self.center,
            "finite [m]",
        )?;
        DesignError::within(
            "circle.radius",
            self.radius.to_f64(),
            0.0,
            f64::MAX,
            "finite and >= 0 [m]",
        )?;
        finite("circle.angular_rate", self.angular_rate, "finite [rad/s]")?;
        finite("circle.climb_rate", self.climb_rate, "finite [m/s]")?;
        finite("circle.yaw", self.yaw, "finite [rad]")
    }

    /// The tilt [rad] that holds the circle in steady flight under `gravity` [m/s^2] (> 0): the
    /// angle of the specific force `(r w^2, g)` from the vertical.
    ///
    /// ```text
    /// tilt = atan(r w^2 / g)
    /// ```
    pub fn steady_tilt(&self, gravity: T) -> T {
        (self.radius * self.angular_rate * self.angular_rate).atan2(gravity)
    }
}

impl<T: Real> Trajectory<T> for AscendingCircle<T> {
    /// The helix of [`AscendingCircle`]; velocity and acceleration are the exact derivatives.
    #[inline]
    fn sample(&self, t: T) -> Reference<T> {
        let t = if t.is_finite() { t } else { T::zero() };
        let (r, w) = (self.radius, self.angular_rate);
        let (s, c) = (w * t).sin_cos();
        let rw = r * w;
        let rw2 = rw * w;
        Reference {
            position: Vector3::new(
                self.center.x + r * s,
                self.center.y + r * c,
                self.center.z + self.climb_rate * t,
            ),
            velocity: Vector3::new(rw * c, -rw * s, self.climb_rate),
            acceleration: Vector3::new(-rw2 * s, -rw2 * c, T::zero()),
            yaw: self.yaw,
        }
    }
}

/// A reference chosen at run time: a setpoint or an ascending circle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Path<T> {
    /// Hold a setpoint.
    Setpoint(Setpoint<T>),
    /// Fly an ascending circle.
    Circle(AscendingCircle<T>),
    /// Fly a figure-8 ([`crate::Lemniscate`]).
    Lemniscate(crate::Lemniscate<T>),
    /// Fly a waypoint mission of up to [`PATH_WAYPOINTS`] points ([`crate::Waypoints`]).
    Waypoints(crate::Waypoints<T, PATH_WAYPOINTS>),
}

/// Capacity of the waypoint missions a [`Path`] holds.
pub const PATH_WAYPOINTS: usize = 8;

impl<T: Real> Path<T> {
    /// Validates the inner trajectory.
    pub fn validate(&self) -> Result<(), DesignError> {
        match self {
            Self::Setpoint(s) => s.validate(),
            Self::Circle(c) => c.validate(),
            Self::Lemniscate(l) => l.validate(),
            // Checked when it was built (`Waypoints::new`).
            Self::Waypoints(_) => Ok(()),
        }
    }
}

impl<T: Real> From<Setpoint<T>> for Path<T> {
    fn from(s: Setpoint<T>) -> Self {
        Self::Setpoint(s)
    }
}

impl<T: Real> From<AscendingCircle<T>> for Path<T> {
    fn from(c: AscendingCircle<T>) -> Self {
        Self::Circle(c)
    }
}

impl<T: Real> Trajectory<T> for Path<T> {
    /// Samples the inner trajectory.
    #[inline]
    fn sample(&self, t: T) -> Reference<T> {
        match self {
            Self::Setpoint(s) => s.sample(t),
            Self::Circle(c) => c.sample(t),
            Self::Lemniscate(l) => l.sample(t),
            Self::Waypoints(w) => w.sample(t),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Tolerance of values computed directly (a few roundings of O(1) numbers).
    fn exact_tol<T: Real>() -> f64 {
        16.0 * T::EPS.to_f64()
    }

    /// Central difference `(f(t + h) - f(t - h)) / 2h` has truncation error `h^2 |f'''| / 6` and
    /// rounding error about `EPS |f| / h`. Step and tolerance per type, for `r = 1`, `w = 2.8`,
    /// `t <= 10`: `|x'''| <= r w^3 = 22`, `|v'''| <= r w^4 = 61.5`, `|P| <= 3`.
    fn fd_step_and_tol<T: Real>() -> (f64, f64) {
        let eps = T::EPS.to_f64();
        // h balances the two errors: h ~ (3 EPS / (61.5 / 6))^(1/3).
        let h = (3.0 * eps / (61.5 / 6.0)).cbrt();
        // Sampling t + h and t - h in T also rounds t itself: |w P'| EPS t / h.
        let bound = h * h * 61.5 / 6.0 + (3.0 + 2.8 * 10.0) * eps / h;
        (h, 4.0 * bound)
    }

    fn circle_starts_at_paper_start<T: Real>() {
        let c = AscendingCircle::<T>::paper();
        assert_eq!(c.validate(), Ok(()));
        let r = c.sample(T::zero());
        assert_eq!(r.position, Vector3::new(T::zero(), T::one(), T::zero()));
        assert_eq!(r.velocity, Vector3::new(T::c(2.8), T::zero(), T::c(0.2)));
        assert_eq!(r.yaw, T::zero());
    }

    fn circle_derivatives_match_finite_differences<T: Real>() {
        let c = AscendingCircle::<T>::paper();
        let (h, tol) = fd_step_and_tol::<T>();
        let mut worst = 0.0f64;
        for k in 0..=100 {
            let t = 0.1 * k as f64;
            let (plus, minus) = (c.sample(T::c(t + h)), c.sample(T::c(t - h)));
            let now = c.sample(T::c(t));
            // Divide by the step actually taken in T.
            let dt = T::c(t + h).to_f64() - T::c(t - h).to_f64();
            for i in 0..3 {
                let dp = (plus.position[i].to_f64() - minus.position[i].to_f64()) / dt;
                let dv = (plus.velocity[i].to_f64() - minus.velocity[i].to_f64()) / dt;
                worst = worst.max((dp - now.velocity[i].to_f64()).abs());
                worst = worst.max((dv - now.acceleration[i].to_f64()).abs());
            }
        }
        assert!(
            worst <= tol,
            "finite differences disagree by {worst} > {tol}"
        );
    }

    fn circle_acceleration_magnitude<T: Real>() {
        let c = AscendingCircle::<T>::paper();
        let want = 1.0 * 2.8 * 2.8;
        for k in 0..=50 {
            let a = c.sample(T::c(0.37 * k as f64)).acceleration.norm().to_f64();
            assert!(
                (a - want).abs() <= exact_tol::<T>() * want,
                "|a| = {a}, r w^2 = {want}"
            );
        }
        // Around 40 degrees: atan(7.84 / 9.806) = 38.64 deg.
        let tilt = c.steady_tilt(T::c(9.806)).to_f64().to_degrees();
        assert!((tilt - 38.64).abs() < 0.01, "steady tilt {tilt} deg");
    }

    fn circle_climbs_and_radius_holds<T: Real>() {
        let c = AscendingCircle::<T>::paper();
        let r = c.sample(T::c(5.0));
        let z = r.position.z.to_f64();
        assert!((z - 1.0).abs() <= exact_tol::<T>() * 5.0, "z(5) = {z}");
        let rho = r.position.xy().norm().to_f64();
        assert!((rho - 1.0).abs() <= exact_tol::<T>() * 5.0, "radius {rho}");
        // Non-finite t is sampled as t = 0.
        assert_eq!(c.sample(T::c(f64::NAN)), c.sample(T::zero()));
    }

    fn setpoint_is_still<T: Real>() {
        let s = Setpoint::<T>::paper_step();
        assert_eq!(s.validate(), Ok(()));
        for t in [0.0, 1.0, 123.4, f64::NAN] {
            let r = s.sample(T::c(t));
            assert_eq!(r.position, Vector3::repeat(T::one()));
            assert_eq!(r.velocity, Vector3::zeros());
            assert_eq!(r.acceleration, Vector3::zeros());
            assert_eq!(r.yaw, T::zero());
        }
    }

    fn path_dispatches<T: Real>() {
        let s = Setpoint::<T>::paper_step();
        let c = AscendingCircle::<T>::paper();
        let t = T::c(1.3);
        assert_eq!(Path::from(s).sample(t), s.sample(t));
        assert_eq!(Path::from(c).sample(t), c.sample(t));
        assert_eq!(Path::from(c).validate(), Ok(()));
        let mut bad = c;
        bad.climb_rate = T::c(f64::INFINITY);
        assert!(Path::Circle(bad).validate().is_err());
    }

    fn validate_names_the_field<T: Real>() {
        let name_of = |c: AscendingCircle<T>| match c.validate() {
            Err(DesignError::InvalidParameter { name, .. }) => name,
            other => panic!("{other:?}"),
        };
        // One bad field at a time, on the paper's circle.
        type Spoil<U> = fn(&mut AscendingCircle<U>);
        let bad: [(Spoil<T>, &str); 6] = [
            (|c| c.radius = T::c(-1.0), "circle.radius"),
            (|c| c.radius = T::c(f64::NAN), "circle.radius"),
            (
                |c| c.angular_rate = T::c(f64::INFINITY),
                "circle.angular_rate",
            ),
            (|c| c.center.y = T::c(f64::NAN), "circle.center[1] (y)"),
            (
                |c| c.climb_rate = T::c(f64::NEG_INFINITY),
                "circle.climb_rate",
            ),
            (|c| c.yaw = T::c(f64::NAN), "circle.yaw"),
        ];
        for (spoil, name) in bad {
            let mut c = AscendingCircle::<T>::paper();
            spoil(&mut c);
            assert_eq!(name_of(c), name);
        }
        let mut c = AscendingCircle::<T>::paper();
        c.radius = T::zero();
        assert_eq!(c.validate(), Ok(()));
        let mut s = Setpoint::<T>::paper_step();
        s.position.z = T::c(f64::NAN);
        assert!(matches!(
            s.validate(),
            Err(DesignError::InvalidParameter {
                name: "setpoint.position[2] (z)",
                ..
            })
        ));
    }

    crate::test_util::both!(
        circle_starts_at_paper_start,
        circle_derivatives_match_finite_differences,
        circle_acceleration_magnitude,
        circle_climbs_and_radius_holds,
        setpoint_is_still,
        path_dispatches,
        validate_names_the_field,
    );
}
