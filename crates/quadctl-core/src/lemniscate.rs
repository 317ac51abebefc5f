//! A figure-8 in the horizontal plane at constant height: the lemniscate of Gerono, stretched.
//!
//! With `w = 2 pi / period`, half-length `a` (along x) and half-width `b` (along y):
//!
//! ```text
//! P_d(t) = (cx + a sin(w t),          cy + b sin(2 w t),           cz)
//! V_d(t) = (a w cos(w t),             2 b w cos(2 w t),            0)
//! A_d(t) = (-a w^2 sin(w t),         -4 b w^2 sin(2 w t),          0)
//! psi_d(t) = yaw
//! ```
//!
//! With `b = a / 2` this is Gerono's lemniscate `x^4 = a^2 (x^2 - y^2)` (about the centre):
//! `x = a sin u`, `y = a sin u cos u` gives `x^4 = a^4 sin^4 u = a^2 (x^2 - y^2)`. Other `b`
//! scale it along y. It starts at the centre at `t = 0`, heading to `+x, +y` with speed
//! `w sqrt(a^2 + 4 b^2)`, crosses the centre again at `t = period / 2` heading to `-x, +y`,
//! and closes after one `period`. The velocity and acceleration are the exact derivatives; the
//! acceleration is largest near the lobes' tips (`|A_d| <= w^2 sqrt(a^2 + 16 b^2)`).
//!
//! The yaw policy is a constant yaw (the vehicle does not turn along the curve).

use crate::error::DesignError;
use crate::real::Real;
use crate::reference::Trajectory;
use crate::state::Reference;
use nalgebra::Vector3;

/// A figure-8 (see the [module](self) docs).
///
/// ```
/// use nalgebra::Vector3;
/// use quadctl_core::lemniscate::Lemniscate;
/// use quadctl_core::reference::Trajectory;
/// let fig8 = Lemniscate::<f64>::gerono(Vector3::new(0.0, 0.0, 1.0), 2.0, 8.0, 0.0);
/// assert_eq!(fig8.validate(), Ok(()));
/// let tip = fig8.sample(2.0); // a quarter period: the +x tip
/// assert!((tip.position.x - 2.0).abs() < 1e-12 && tip.position.y.abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lemniscate<T> {
    /// Centre `(cx, cy, cz)` [m], each finite; `cz` is the flight height.
    pub center: Vector3<T>,
    /// Half-length `a` [m] along x, finite and >= 0.
    pub half_length: T,
    /// Half-width `b` [m] along y, finite and >= 0 (`a / 2` for Gerono's lemniscate).
    pub half_width: T,
    /// Period [s] of one full figure-8, finite and > 0.
    pub period: T,
    /// Constant reference yaw `psi_d` [rad], finite.
    pub yaw: T,
}

impl<T: Real> Lemniscate<T> {
    /// Gerono's lemniscate of half-length `size` [m] (so half-width `size / 2`) about `center`
    /// [m] (its z the height), one lap in `period` [s], at constant `yaw` [rad]. Not validated:
    /// call [`Lemniscate::validate`].
    pub fn gerono(center: Vector3<T>, size: T, period: T, yaw: T) -> Self {
        Self {
            center,
            half_length: size,
            half_width: size * T::c(0.5),
            period,
            yaw,
        }
    }

    /// A gentle figure-8 to try: Gerono's lemniscate about `(0, 0, 1)` m, half-length 1 m, one lap
    /// in 8 s, yaw 0. Speed at the centre `w sqrt(2) = 1.11 m/s`; `|A_d| <= w^2 sqrt(5) = 1.38
    /// m/s^2` (tilt under 8.1 deg at g = 9.806).
    pub fn figure_eight() -> Self {
        Self::gerono(
            Vector3::new(T::zero(), T::zero(), T::one()),
            T::one(),
            T::c(8.0),
            T::zero(),
        )
    }

    /// The angular rate `w = 2 pi / period` [rad/s].
    pub fn angular_rate(&self) -> T {
        T::two_pi() / self.period
    }

    /// Checks every field: all finite, `half_length >= 0`, `half_width >= 0`, `period > 0` (and
    /// `2 pi / period` finite). The error names the field, e.g. `"lemniscate.period"`.
    pub fn validate(&self) -> Result<(), DesignError> {
        let names = [
            "lemniscate.center[0] (x)",
            "lemniscate.center[1] (y)",
            "lemniscate.center[2] (z)",
        ];
        for (name, x) in names.iter().zip(self.center.iter()) {
            DesignError::within(name, x.to_f64(), f64::MIN, f64::MAX, "finite [m]")?;
        }
        let (a, b) = (self.half_length.to_f64(), self.half_width.to_f64());
        DesignError::within(
            "lemniscate.half_length",
            a,
            0.0,
            f64::MAX,
            "finite and >= 0 [m]",
        )?;
        DesignError::within(
            "lemniscate.half_width",
            b,
            0.0,
            f64::MAX,
            "finite and >= 0 [m]",
        )?;
        let period = self.period.to_f64();
        const PERIOD: &str = "finite and > 0, with 2 pi / period finite [s]";
        DesignError::positive("lemniscate.period", period, PERIOD)?;
        if !(self.period > T::zero() && self.angular_rate().is_finite()) {
            return Err(DesignError::InvalidParameter {
                name: "lemniscate.period",
                value: period,
                valid: PERIOD,
            });
        }
        DesignError::within(
            "lemniscate.yaw",
            self.yaw.to_f64(),
            f64::MIN,
            f64::MAX,
            "finite [rad]",
        )
    }
}

impl<T: Real> Trajectory<T> for Lemniscate<T> {
    /// The figure-8 of [`Lemniscate`]; velocity and acceleration are the exact derivatives.
    #[inline]
    fn sample(&self, t: T) -> Reference<T> {
        let t = if t.is_finite() { t } else { T::zero() };
        let w = self.angular_rate();
        let (a, b) = (self.half_length, self.half_width);
        let (s1, c1) = (w * t).sin_cos();
        // Double angle from the single one: one sin_cos per sample.
        let two = T::c(2.0);
        let (s2, c2) = (two * s1 * c1, c1 * c1 - s1 * s1);
        let w2 = w * w;
        Reference {
            position: Vector3::new(
                self.center.x + a * s1,
                self.center.y + b * s2,
                self.center.z,
            ),
            velocity: Vector3::new(a * w * c1, two * b * w * c2, T::zero()),
            acceleration: Vector3::new(-a * w2 * s1, -T::c(4.0) * b * w2 * s2, T::zero()),
            yaw: self.yaw,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Tolerance of values computed directly, relative to the magnitude (the phase `w t` is
    /// rounded once, `sin_cos` adds about an ulp, the double angle two more).
    fn tol<T: Real>(scale: f64) -> f64 {
        16.0 * T::EPS.to_f64() * scale.max(1.0)
    }

    fn close<T: Real>(got: &Vector3<T>, want: [f64; 3], scale: f64, what: &str) {
        for i in 0..3 {
            let g = got[i].to_f64();
            assert!(
                (g - want[i]).abs() <= tol::<T>(scale),
                "{what}[{i}] = {g}, want {}",
                want[i]
            );
        }
    }

    /// Closed form at the phases `w t = 0, pi/4, pi/2, pi, 3 pi/2`.
    fn known_phases<T: Real>() {
        let (a, b, period) = (2.0, 0.75, 8.0);
        let c = [0.5, -1.0, 1.5];
        let fig = Lemniscate::<T> {
            center: Vector3::new(T::c(c[0]), T::c(c[1]), T::c(c[2])),
            half_length: T::c(a),
            half_width: T::c(b),
            period: T::c(period),
            yaw: T::c(0.3),
        };
        assert_eq!(fig.validate(), Ok(()));
        let w = core::f64::consts::TAU / period;
        let r2 = core::f64::consts::FRAC_1_SQRT_2;
        // (t, position offset, velocity, acceleration)
        let cases = [
            (0.0, [0.0, 0.0], [a * w, 2.0 * b * w], [0.0, 0.0]),
            (
                1.0,
                [a * r2, b],
                [a * w * r2, 0.0],
                [-a * w * w * r2, -4.0 * b * w * w],
            ),
            (2.0, [a, 0.0], [0.0, -2.0 * b * w], [-a * w * w, 0.0]),
            (4.0, [0.0, 0.0], [-a * w, 2.0 * b * w], [0.0, 0.0]),
            (6.0, [-a, 0.0], [0.0, -2.0 * b * w], [a * w * w, 0.0]),
            (8.0, [0.0, 0.0], [a * w, 2.0 * b * w], [0.0, 0.0]),
        ];
        for (t, p, v, acc) in cases {
            let r = fig.sample(T::c(t));
            // The phase carries the rounding of w t: |P'| EPS w t, |V'| EPS w t, ...
            let scale = 4.0 * (1.0 + w * t);
            close(
                &r.position,
                [c[0] + p[0], c[1] + p[1], c[2]],
                scale,
                "position",
            );
            close(&r.velocity, [v[0], v[1], 0.0], scale * w, "velocity");
            close(
                &r.acceleration,
                [acc[0], acc[1], 0.0],
                scale * w * w * 4.0,
                "acceleration",
            );
            assert_eq!(r.yaw, T::c(0.3));
        }
        assert_eq!(fig.sample(T::c(f64::NAN)), fig.sample(T::zero()));
        assert_eq!(fig.sample(T::c(f64::INFINITY)), fig.sample(T::zero()));
    }

    /// Gerono's implicit equation `x^4 = a^2 (x^2 - y^2)` about the centre at 100 phases.
    fn gerono_implicit_equation<T: Real>() {
        let fig = Lemniscate::<T>::figure_eight();
        assert_eq!(fig.validate(), Ok(()));
        for k in 0..100 {
            let r = fig.sample(T::c(0.0813 * k as f64));
            let x = r.position.x.to_f64();
            let y = r.position.y.to_f64();
            let residual = x.powi(4) - (x * x - y * y);
            // Each coordinate is off by about 8 EPS (1 + w t) (phase rounding plus a few ulps),
            // w t <= 6.4 here, and |grad residual| = |(4 x^3 - 2 x, 2 y)| <= 7 on the curve.
            let bound = 7.0 * 8.0 * (1.0 + 6.4) * T::EPS.to_f64();
            assert!(residual.abs() <= bound, "k = {k}: {residual} > {bound}");
            assert_eq!(r.position.z, T::one());
        }
    }

    fn validate_names_the_field<T: Real>() {
        let name_of = |f: Lemniscate<T>| match f.validate() {
            Err(DesignError::InvalidParameter { name, .. }) => name,
            other => panic!("{other:?}"),
        };
        let ok = Lemniscate::<T>::figure_eight();
        let mut f = ok;
        f.period = T::zero();
        assert_eq!(name_of(f), "lemniscate.period");
        f.period = T::c(-1.0);
        assert_eq!(name_of(f), "lemniscate.period");
        // Positive (subnormal) but 2 pi / period overflows T.
        f.period = T::c(0.5) / T::max_value().unwrap_or(T::one());
        assert_eq!(name_of(f), "lemniscate.period");
        let mut f = ok;
        f.half_length = T::c(-0.1);
        assert_eq!(name_of(f), "lemniscate.half_length");
        let mut f = ok;
        f.half_width = T::c(f64::NAN);
        assert_eq!(name_of(f), "lemniscate.half_width");
        let mut f = ok;
        f.center.z = T::c(f64::INFINITY);
        assert_eq!(name_of(f), "lemniscate.center[2] (z)");
        let mut f = ok;
        f.yaw = T::c(f64::NAN);
        assert_eq!(name_of(f), "lemniscate.yaw");
        // Zero size is a hover at the centre.
        let mut f = ok;
        f.half_length = T::zero();
        f.half_width = T::zero();
        assert_eq!(f.validate(), Ok(()));
        assert_eq!(f.sample(T::c(3.0)).position, f.center);
    }

    crate::test_util::both!(
        known_phases,
        gerono_implicit_equation,
        validate_names_the_field
    );
}
