//! Airframe geometry: where the four rotors sit, which way they spin, what they produce, and the
//! allocation matrix between rotor speeds squared and the wrench `(u1, u2, u3, u4)` that follows.
//!
//! Body frame `B` of Section 2: `x` forward, `y` left, `z` up (the thrust axis). A rotor at
//! `(x_i, y_i)` with speed `Omega_i` (`W_i = Omega_i^2`) produces the thrust `b W_i` along `z_B`,
//! the torque `r_i x f_i = (b y_i W_i, -b x_i W_i, 0)` and the reaction torque `s_i d W_i` about
//! `z_B`, where `s_i = +1` for a rotor spinning clockwise seen from above (its drag turns the body
//! counter-clockwise) and `-1` otherwise:
//!
//! ```text
//! [u1]   [  b       b       b       b    ] [W1]
//! [u2] = [ b y1    b y2    b y3    b y4  ] [W2]          E, the allocation matrix
//! [u3]   [-b x1   -b x2   -b x3   -b x4  ] [W3]
//! [u4]   [ d s1    d s2    d s3    d s4  ] [W4]
//! ```
//!
//! The paper's (52) is the `+` frame [`Airframe::plus`]: rotor 1 at `+y`, 2 at `-x`, 3 at `-y`,
//! 4 at `+x`, rotors 1 and 3 clockwise, so that `u2 = l b (W1 - W3)`, `u3 = l b (W2 - W4)` and
//! `u4 = d (W1 + W3 - W2 - W4)`.

use crate::bound::{Bound, Bounds};
use crate::error::DesignError;
use crate::real::Real;
use nalgebra::{Matrix4, Vector2};

/// Which way a rotor spins, seen from above (from `+z_B`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Spin {
    /// Clockwise seen from above: the reaction torque on the body is `+d W` about `z_B`
    /// (rotors 1 and 3 of (52)).
    Clockwise,
    /// Counter-clockwise seen from above: reaction torque `-d W` about `z_B` (rotors 2 and 4).
    CounterClockwise,
}

impl Spin {
    /// `s_i`: `+1` for clockwise, `-1` for counter-clockwise.
    #[inline]
    pub fn sign<T: Real>(self) -> T {
        match self {
            Self::Clockwise => T::one(),
            Self::CounterClockwise => -T::one(),
        }
    }
}

/// One rotor: its place in the body frame and its spin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rotor<T> {
    /// Rotor axis position `(x_i, y_i)` in the body frame [m], relative to the centre of mass.
    pub position: Vector2<T>,
    /// Spin direction.
    pub spin: Spin,
}

/// The four rotors of a quadrotor and their coefficients. `Copy`; check with
/// [`Airframe::validate`].
///
/// Presets: [`Airframe::plus`] (the paper's (52)) and [`Airframe::x`]. Any other layout is
/// accepted if its centroid is the centre of mass and its spins are balanced (see
/// [`Airframe::validate`]); this is what every symmetric `+`, `x` and `H` frame satisfies, and it
/// lets the allocator ([`crate::mixer`]) give up yaw and thrust exactly, in closed form.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Airframe<T> {
    /// The rotors, numbered 1..4 as the entries of `rotor_speed_sq`.
    pub rotors: [Rotor<T>; 4],
    /// Thrust factor `b` [N s^2]: rotor thrust `b Omega^2`, finite and > 0 (same for all rotors).
    pub thrust_factor: T,
    /// Drag factor `d` [N m s^2]: reaction torque `d Omega^2`, finite and > 0.
    pub drag_factor: T,
    /// Smallest rotor speed `Omega_min` [rad/s] while armed, finite, in `[0, max_rotor_speed)`.
    pub min_rotor_speed: T,
    /// Largest rotor speed `Omega_max` [rad/s], finite and > 0.
    pub max_rotor_speed: T,
}

impl<T: Real> Airframe<T> {
    /// The `+` frame of (52) with arm length `arm` [m]: rotor 1 at `(0, l)`, 2 at `(-l, 0)`,
    /// 3 at `(0, -l)`, 4 at `(l, 0)`; 1 and 3 clockwise.
    pub fn plus(arm: T, thrust_factor: T, drag_factor: T, min_speed: T, max_speed: T) -> Self {
        let z = T::zero();
        let positions = [(z, arm), (-arm, z), (z, -arm), (arm, z)];
        Self::alternating(positions, thrust_factor, drag_factor, min_speed, max_speed)
    }

    /// The `x` frame with arm length `arm` [m] (centre to rotor axis): the `+` frame turned by
    /// 45 deg, rotor 1 front-left `(a, a)`, 2 rear-left `(-a, a)`, 3 rear-right `(-a, -a)`, 4
    /// front-right `(a, -a)`, `a = l / sqrt 2`; 1 and 3 clockwise. Numbering goes
    /// counter-clockwise seen from above, as in (52).
    pub fn x(arm: T, thrust_factor: T, drag_factor: T, min_speed: T, max_speed: T) -> Self {
        let a = arm * T::c(core::f64::consts::FRAC_1_SQRT_2);
        let positions = [(a, a), (-a, a), (-a, -a), (a, -a)];
        Self::alternating(positions, thrust_factor, drag_factor, min_speed, max_speed)
    }

    /// Four rotors at `positions` `(x_i, y_i)`, spinning clockwise, counter-clockwise,
    /// clockwise, counter-clockwise (the pattern of (52)).
    fn alternating(
        positions: [(T, T); 4],
        thrust_factor: T,
        drag_factor: T,
        min_rotor_speed: T,
        max_rotor_speed: T,
    ) -> Self {
        let spins = [Spin::Clockwise, Spin::CounterClockwise];
        let rotor = |i: usize| Rotor {
            position: Vector2::new(positions[i].0, positions[i].1),
            spin: spins[i % 2],
        };
        Self {
            rotors: core::array::from_fn(rotor),
            thrust_factor,
            drag_factor,
            min_rotor_speed,
            max_rotor_speed,
        }
    }

    /// The allocation matrix `E` (see the module documentation): `(u1, u2, u3, u4) = E W`.
    pub fn allocation(&self) -> Matrix4<T> {
        let b = self.thrust_factor;
        let d = self.drag_factor;
        let mut e = Matrix4::zeros();
        for (i, rotor) in self.rotors.iter().enumerate() {
            e[(0, i)] = b;
            e[(1, i)] = b * rotor.position.y;
            e[(2, i)] = -b * rotor.position.x;
            e[(3, i)] = d * rotor.spin.sign::<T>();
        }
        e
    }

    /// `Omega_r = sum_i s_i Omega_i` [rad/s], the rotors' net speed about `-z_B` that drives the
    /// gyroscopic torque; for (52) `Omega_1 + Omega_3 - Omega_2 - Omega_4`.
    #[inline]
    pub fn residual_speed(&self, rotor_speed: &nalgebra::Vector4<T>) -> T {
        let mut sum = T::zero();
        for (rotor, w) in self.rotors.iter().zip(rotor_speed.iter()) {
            sum += rotor.spin.sign::<T>() * *w;
        }
        sum
    }

    /// Largest collective thrust `4 b Omega_max^2` [N].
    #[inline]
    pub fn max_thrust(&self) -> T {
        T::c(4.0) * self.thrust_factor * self.max_rotor_speed * self.max_rotor_speed
    }

    /// Smallest collective thrust `4 b Omega_min^2` [N].
    #[inline]
    pub fn min_thrust(&self) -> T {
        T::c(4.0) * self.thrust_factor * self.min_rotor_speed * self.min_rotor_speed
    }

    /// The largest distance of a rotor axis from the centre of mass [m] (for drawing).
    pub fn span(&self) -> T {
        let mut r = T::zero();
        for rotor in &self.rotors {
            r = r.max(rotor.position.norm());
        }
        r
    }

    /// Roll and pitch torque authority at collective thrust `thrust` [N] with zero yaw: the
    /// largest `|u2|` and the largest `|u3|` (each alone) the rotors can add while the thrust is
    /// held [N m]. Used by the vehicle-derived design to check that the attitude loop fits.
    pub fn tilt_torque_authority(&self, thrust: T) -> (T, T) {
        let b = self.thrust_factor;
        let wmin = self.min_rotor_speed * self.min_rotor_speed;
        let wmax = self.max_rotor_speed * self.max_rotor_speed;
        let h = thrust / (T::c(4.0) * b);
        // Room per rotor for a symmetric +-delta about h: min(h - wmin, wmax - h) >= 0.
        let room = (h - wmin).min(wmax - h).max(T::zero());
        // A roll torque moves rotor i by delta_i proportional to y_i (minimum-norm direction that
        // keeps thrust, pitch and yaw for a valid frame): u2 = b sum y_i delta_i with
        // |delta_i| <= room, the largest |y_i| taking the full room.
        let (mut ymax, mut xmax, mut sy, mut sx) = (T::zero(), T::zero(), T::zero(), T::zero());
        for rotor in &self.rotors {
            let (x, y) = (rotor.position.x, rotor.position.y);
            ymax = ymax.max(y.abs());
            xmax = xmax.max(x.abs());
            sy += y * y;
            sx += x * x;
        }
        let roll = if ymax > T::zero() {
            b * room * sy / ymax
        } else {
            T::zero()
        };
        let pitch = if xmax > T::zero() {
            b * room * sx / xmax
        } else {
            T::zero()
        };
        (roll, pitch)
    }

    /// Yaw torque authority at collective thrust `thrust` [N]: the largest `|u4|` the rotors can
    /// add while the thrust is held, `4 d min(h - Wmin, Wmax - h)` with `h = thrust / (4 b)`
    /// [N m].
    pub fn yaw_torque_authority(&self, thrust: T) -> T {
        let wmin = self.min_rotor_speed * self.min_rotor_speed;
        let wmax = self.max_rotor_speed * self.max_rotor_speed;
        let h = thrust / (T::c(4.0) * self.thrust_factor);
        T::c(4.0) * self.drag_factor * (h - wmin).min(wmax - h).max(T::zero())
    }

    /// The valid ranges of the coefficients and speeds, in the order checked.
    pub const BOUNDS: Bounds<4> = [
        (crate::bound!("airframe.thrust_factor", > 0, "N s^2"), None),
        (crate::bound!("airframe.drag_factor", > 0, "N m s^2"), None),
        (
            crate::bound!("airframe.max_rotor_speed", > 0, "rad/s"),
            None,
        ),
        (
            crate::bound!(
                "airframe.min_rotor_speed",
                0.."airframe.max_rotor_speed",
                "rad/s"
            ),
            Some(2),
        ),
    ];

    /// Checks every field: the ranges of [`Self::BOUNDS`], then the layout, which must be one the
    /// closed-form allocator handles exactly:
    ///
    /// ```text
    /// sum x_i = sum y_i = 0              centroid at the centre of mass
    /// sum s_i x_i = sum s_i y_i = 0      spins balanced (two each way, sum s_i = 0)
    /// ```
    ///
    /// so that collective thrust and yaw each move all four rotors by the same amount
    /// (`W_i = u1 / (4 b)` and `W_i = s_i u4 / (4 d)`), and `E` must be invertible (roll and
    /// pitch reachable). The error names the field and the condition.
    pub fn validate(&self) -> Result<(), DesignError> {
        let values = [
            self.thrust_factor,
            self.drag_factor,
            self.max_rotor_speed,
            self.min_rotor_speed,
        ];
        Bound::check_all(&Self::BOUNDS, values.map(Real::to_f64))?;
        let mut span = 0.0f64;
        let (mut sx, mut sy, mut ssx, mut ssy, mut ss) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for rotor in &self.rotors {
            let (x, y) = (rotor.position.x.to_f64(), rotor.position.y.to_f64());
            if !(x.is_finite() && y.is_finite()) {
                return Err(DesignError::InvalidParameter {
                    name: "airframe.rotors[i].position",
                    value: if x.is_finite() { y } else { x },
                    valid: "finite [m]",
                });
            }
            let s = rotor.spin.sign::<f64>();
            span = span.max(x.abs()).max(y.abs());
            sx += x;
            sy += y;
            ssx += s * x;
            ssy += s * y;
            ss += s;
        }
        if ss != 0.0 {
            return Err(DesignError::InvalidParameter {
                name: "airframe.rotors[i].spin",
                value: ss,
                valid: "two rotors clockwise and two counter-clockwise (sum of s_i = 0)",
            });
        }
        // Relative to the frame's size; rounding of presets is far below this.
        let tol = 1e-6 * span;
        for (value, name, valid) in [
            (
                sx,
                "airframe.rotors[i].position (sum x_i)",
                "sum x_i = 0 (centroid at the centre of mass)",
            ),
            (
                sy,
                "airframe.rotors[i].position (sum y_i)",
                "sum y_i = 0 (centroid at the centre of mass)",
            ),
            (
                ssx,
                "airframe.rotors[i].position (sum s_i x_i)",
                "sum s_i x_i = 0 (spins balanced)",
            ),
            (
                ssy,
                "airframe.rotors[i].position (sum s_i y_i)",
                "sum s_i y_i = 0 (spins balanced)",
            ),
        ] {
            if value.abs() > tol {
                return Err(DesignError::InvalidParameter { name, value, valid });
            }
        }
        // Roll and pitch reachable: the position matrix [x_i; y_i] has rank 2 on the rotors,
        // i.e. sum y^2 sum x^2 - (sum x y)^2 > 0 relative to span^4.
        let (mut xx, mut yy, mut xy) = (0.0, 0.0, 0.0);
        for rotor in &self.rotors {
            let (x, y) = (rotor.position.x.to_f64(), rotor.position.y.to_f64());
            xx += x * x;
            yy += y * y;
            xy += x * y;
        }
        let det = xx * yy - xy * xy;
        if !(span > 0.0 && det > 1e-6 * (span * span) * (span * span)) {
            return Err(DesignError::InvalidParameter {
                name: "airframe.rotors[i].position",
                value: det,
                valid: "rotors not all on one line (roll and pitch torques reachable)",
            });
        }
        // The spin pattern must not be aligned with the geometry (else yaw and a tilt torque
        // coincide and E is singular): checked by inverting E.
        if self.allocation().try_inverse().is_none() {
            return Err(DesignError::InvalidParameter {
                name: "airframe.rotors[i].spin",
                value: 0.0,
                valid: "a layout whose allocation matrix E is invertible",
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plus_is_equation_52() {
        let (l, b, d) = (0.23, 3.13e-5, 7.5e-7);
        let e = Airframe::<f64>::plus(l, b, d, 0.0, 560.0).allocation();
        #[rustfmt::skip]
        let want = Matrix4::new(
            b,      b,      b,      b,
            l * b,  0.0,    -l * b, 0.0,
            0.0,    l * b,  0.0,    -l * b,
            d,      -d,     d,      -d,
        );
        assert!((e - want).amax() < 1e-18, "{e}");
    }

    #[test]
    fn x_frame_signs() {
        let (l, b, d) = (0.17, 6e-6, 1e-7);
        let f = Airframe::<f64>::x(l, b, d, 0.0, 1500.0);
        f.validate().unwrap();
        let e = f.allocation();
        let a = l / 2f64.sqrt();
        // Front-left rotor 1: rolls right-side-down? +y position -> positive roll torque.
        assert!((e[(1, 0)] - b * a).abs() < 1e-18 && (e[(2, 0)] + b * a).abs() < 1e-18);
        // Rear-right rotor 3: negative roll, positive pitch torque.
        assert!((e[(1, 2)] + b * a).abs() < 1e-18 && (e[(2, 2)] - b * a).abs() < 1e-18);
        assert_eq!(e[(3, 0)], d);
        assert_eq!(e[(3, 1)], -d);
    }

    #[test]
    fn invalid_layouts_are_named() {
        let mut f = Airframe::<f64>::plus(0.2, 1e-5, 1e-7, 0.0, 500.0);
        f.rotors[1].spin = Spin::Clockwise;
        assert!(matches!(
            f.validate(),
            Err(DesignError::InvalidParameter {
                name: "airframe.rotors[i].spin",
                ..
            })
        ));
        let mut f = Airframe::<f64>::plus(0.2, 1e-5, 1e-7, 0.0, 500.0);
        f.rotors[0].position.y = 0.3;
        assert!(matches!(
            f.validate(),
            Err(DesignError::InvalidParameter {
                name: "airframe.rotors[i].position (sum y_i)",
                ..
            })
        ));
        let mut f = Airframe::<f64>::plus(0.2, 1e-5, 1e-7, 0.0, 500.0);
        f.min_rotor_speed = 500.0;
        assert!(f.validate().is_err());
        // Spins aligned with the geometry: adjacent rotors the same way.
        let mut f = Airframe::<f64>::plus(0.2, 1e-5, 1e-7, 0.0, 500.0);
        f.rotors[0].spin = Spin::Clockwise;
        f.rotors[1].spin = Spin::Clockwise;
        f.rotors[2].spin = Spin::CounterClockwise;
        f.rotors[3].spin = Spin::CounterClockwise;
        assert!(f.validate().is_err());
    }

    #[test]
    fn residual_speed_of_52() {
        let f = Airframe::<f64>::plus(0.23, 3.13e-5, 7.5e-7, 0.0, 560.0);
        let w = nalgebra::Vector4::new(300.0, 280.0, 310.0, 250.0);
        assert_eq!(f.residual_speed(&w), 300.0 - 280.0 + 310.0 - 250.0);
    }
}
