//! The mixer: equation (52) between the rotor speeds and the wrench `(u1, u2, u3, u4)`, both ways.
//!
//! ```text
//! u1 = b (W1 + W2 + W3 + W4)
//! u2 = l b (W1 - W3)
//! u3 = l b (W2 - W4)                          Wi = Omega_i^2 in [0, Omega_max^2]
//! u4 = d (W1 + W3 - W2 - W4)
//! Omega_r = Omega_1 + Omega_3 - Omega_2 - Omega_4
//! ```
//!
//! Rotors 1 and 3 lie on the body x axis (roll), 2 and 4 on the y axis (pitch); 1 and 3 spin one
//! way, 2 and 4 the other (yaw). All quantities are in SI units: `b` [N s^2], `d` [N m s^2],
//! `l` [m], `Wi` [rad^2/s^2].

use crate::command::Wrench;
use crate::error::DesignError;
use crate::real::Real;
use crate::vehicle::Vehicle;
use nalgebra::{Vector3, Vector4};

/// The rotor residual speed of (52) [rad/s], which drives the gyroscopic torque `J Omega_r` of
/// the rigid-body model:
///
/// ```text
/// Omega_r = Omega_1 + Omega_3 - Omega_2 - Omega_4
/// ```
///
/// `rotor_speed` is `(Omega_1, Omega_2, Omega_3, Omega_4)` [rad/s] (not squared).
#[inline]
pub fn rotor_residual_speed<T: Real>(rotor_speed: &Vector4<T>) -> T {
    rotor_speed.x + rotor_speed.z - rotor_speed.y - rotor_speed.w
}

/// `x` if finite, else 0 (and a flag).
#[inline]
fn finite_or_zero<T: Real>(x: T, replaced: &mut bool) -> T {
    if x.is_finite() {
        x
    } else {
        *replaced = true;
        T::zero()
    }
}

/// `x` clamped to `[lo, hi]`; NaN maps to `lo`.
#[inline]
fn clip<T: Real>(x: T, lo: T, hi: T) -> T {
    if x > hi {
        hi
    } else if x >= lo {
        x
    } else {
        lo
    }
}

/// What [`Mixer::mix`] returns: rotor speeds within limits and what they actually produce.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MixOutput<T> {
    /// Rotor speeds squared `(W1, W2, W3, W4) = Omega_i^2` [rad^2/s^2], each finite and in
    /// `[0, Omega_max^2]`.
    pub rotor_speed_sq: Vector4<T>,
    /// The wrench the rotors produce: exactly [`Mixer::wrench`] of `rotor_speed_sq`.
    pub achieved: Wrench<T>,
    /// Command minus achieved (the command with non-finite components replaced by 0).
    /// Zero up to rounding when nothing saturates.
    pub residual: Wrench<T>,
    /// True if a limit acted: the thrust was clamped, the yaw torque moved, the roll/pitch torque
    /// scaled, or a non-finite command component was replaced by 0.
    pub saturated: bool,
}

impl<T: Real> MixOutput<T> {
    /// Rotor speeds `Omega_i = sqrt(W_i)` [rad/s], each in `[0, Omega_max]`.
    pub fn rotor_speed(&self) -> Vector4<T> {
        self.rotor_speed_sq.map(|w| w.sqrt())
    }
}

/// The mixer of (52) for one vehicle: `Copy`, precomputed constants, no matrix inversion per tick.
///
/// # Inverse and saturation policy of [`Mixer::mix`]
///
/// With `S = u1 / b`, `A = u2 / (l b)`, `B = u3 / (l b)`, `C = u4 / d`, `h = S / 4`, `c = C / 4`,
/// the exact inverse of (52) is
///
/// ```text
/// W1 = h + c + A/2     W3 = h + c - A/2
/// W2 = h - c + B/2     W4 = h - c - B/2
/// ```
///
/// When some `Wi` would leave `[0, Wmax]` the wrench is allocated by priority, thrust first,
/// then roll/pitch, then yaw (lexicographically: a higher priority is never given up to serve a
/// lower one). Why this order: thrust and tilt set the acceleration the position loop relies
/// on, while a yaw error only turns the vehicle about its thrust axis, which the position law
/// absorbs (it uses the measured yaw in `T2` (34)); and yaw has the least authority anyway
/// (at hover, for [`Vehicle::paper`]: roll/pitch up to 1.13 N m, yaw up to 0.235 N m).
///
/// 1. Thrust: `S` is clamped to `[0, 4 Wmax]`. The position loop's altitude and tilt depend on
///    `u1`, so it is never traded for torque. With `S = 0` or `S = 4 Wmax` no torque is possible.
/// 2. Roll/pitch: `(A, B)` is scaled by one common factor `k in [0, 1]`, preserving the direction
///    of the tilt torque, to the largest `k` for which *some* yaw makes all four `Wi` feasible:
///
///    ```text
///    k |A| <= Wmax,  k |B| <= Wmax,  k (|A| + |B|) <= 4 min(h, Wmax - h)
///    ```
///
///    (`k = 1`, no scaling, whenever roll and pitch are feasible together with the thrust.)
/// 3. Yaw: `c` is clamped to the interval that keeps all four `Wi` feasible,
///
///    ```text
///    max(k|A|/2 - h, h + k|B|/2 - Wmax) <= c <= min(Wmax - h - k|A|/2, h - k|B|/2)
///    ```
///
///    i.e. the feasible yaw torque closest to the command: yaw is the first to give way. When
///    roll/pitch are at the edge of feasibility (low or high thrust), the one feasible yaw may be
///    non-zero even when zero yaw was commanded: that buys roll/pitch authority with yaw, which
///    has the lowest priority.
/// 4. Each `Wi` is clipped to `[0, Wmax]` (this only absorbs rounding), and `achieved` is
///    recomputed from the clipped `Wi` with (52), so `achieved == wrench(rotor_speed_sq)` exactly.
///
/// A non-finite command component (NaN, +-Inf) is a broken upstream, not a magnitude: it is
/// replaced by 0 (no thrust, or no torque about that axis), `saturated` is set and the residual
/// of that component is reported against 0. Huge finite components saturate as above.
///
/// ```
/// use nalgebra::Vector3;
/// use quadctl_core::{Vehicle, Wrench, mixer::Mixer};
/// let vehicle = Vehicle::<f64>::paper();
/// let mixer = Mixer::try_new(&vehicle).unwrap();
/// // Hover: four equal rotor speeds with 4 b W = m g.
/// let out = mixer.mix(&Wrench { thrust: vehicle.hover_thrust(), torque: Vector3::zeros() });
/// assert!(!out.saturated);
/// assert!((4.0 * vehicle.thrust_factor * out.rotor_speed_sq.x - 9.806).abs() < 1e-12);
/// // A yaw torque beyond the rotors' reach is reduced; thrust and roll are kept.
/// let out = mixer.mix(&Wrench { thrust: 9.806, torque: Vector3::new(0.3, 0.0, 1.0) });
/// assert!(out.saturated && out.achieved.torque.z < 1.0);
/// assert!((out.achieved.torque.x - 0.3).abs() < 1e-9);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mixer<T> {
    /// Thrust factor `b` [N s^2].
    thrust_factor: T,
    /// `l b` [N m s^2].
    arm_thrust: T,
    /// Drag factor `d` [N m s^2].
    drag_factor: T,
    /// `1 / b`.
    inv_thrust_factor: T,
    /// `1 / (l b)`.
    inv_arm_thrust: T,
    /// `1 / d`.
    inv_drag_factor: T,
    /// `Wmax = Omega_max^2` [rad^2/s^2].
    max_rotor_speed_sq: T,
}

impl<T: Real> Mixer<T> {
    /// The mixer of `vehicle` (`l`, `b`, `d`, `Omega_max`), with `Wi in [0, Omega_max^2]`.
    ///
    /// `vehicle` should pass [`Vehicle::validate`] (see [`Mixer::try_new`]); otherwise the outputs
    /// are meaningless, though `rotor_speed_sq` still stays in range.
    pub fn new(vehicle: &Vehicle<T>) -> Self {
        let b = vehicle.thrust_factor;
        let lb = vehicle.arm_length * b;
        let d = vehicle.drag_factor;
        Self {
            thrust_factor: b,
            arm_thrust: lb,
            drag_factor: d,
            inv_thrust_factor: T::one() / b,
            inv_arm_thrust: T::one() / lb,
            inv_drag_factor: T::one() / d,
            max_rotor_speed_sq: vehicle.max_rotor_speed * vehicle.max_rotor_speed,
        }
    }

    /// Validates `vehicle`, then [`Mixer::new`].
    pub fn try_new(vehicle: &Vehicle<T>) -> Result<Self, DesignError> {
        vehicle.validate()?;
        Ok(Self::new(vehicle))
    }

    /// Largest rotor speed squared `Wmax = Omega_max^2` [rad^2/s^2].
    #[inline]
    pub fn max_rotor_speed_sq(&self) -> T {
        self.max_rotor_speed_sq
    }

    /// Largest collective thrust `4 b Wmax` [N].
    #[inline]
    pub fn max_thrust(&self) -> T {
        T::c(4.0) * self.thrust_factor * self.max_rotor_speed_sq
    }

    /// Forward (52): the wrench of the rotor speeds squared `(W1, W2, W3, W4)` [rad^2/s^2].
    ///
    /// ```text
    /// u1 = b (W1 + W2 + W3 + W4),  u2 = l b (W1 - W3),  u3 = l b (W2 - W4),
    /// u4 = d (W1 + W3 - W2 - W4)
    /// ```
    #[inline]
    pub fn wrench(&self, rotor_speed_sq: &Vector4<T>) -> Wrench<T> {
        let (w1, w2, w3, w4) = (
            rotor_speed_sq.x,
            rotor_speed_sq.y,
            rotor_speed_sq.z,
            rotor_speed_sq.w,
        );
        Wrench {
            thrust: self.thrust_factor * (w1 + w2 + w3 + w4),
            torque: Vector3::new(
                self.arm_thrust * (w1 - w3),
                self.arm_thrust * (w2 - w4),
                self.drag_factor * ((w1 + w3) - (w2 + w4)),
            ),
        }
    }

    /// Inverse (52) with rotor-speed limits: see the policy on [`Mixer`]. Never panics; the output
    /// is always finite, `Wi in [0, Wmax]`, `achieved = wrench(rotor_speed_sq)`,
    /// `residual = command - achieved`.
    pub fn mix(&self, command: &Wrench<T>) -> MixOutput<T> {
        let zero = T::zero();
        let half = T::c(0.5);
        let quarter = T::c(0.25);
        let four = T::c(4.0);
        let wmax = self.max_rotor_speed_sq;

        let mut saturated = false;
        let u1 = finite_or_zero(command.thrust, &mut saturated);
        let u2 = finite_or_zero(command.torque.x, &mut saturated);
        let u3 = finite_or_zero(command.torque.y, &mut saturated);
        let u4 = finite_or_zero(command.torque.z, &mut saturated);

        // 1. Thrust: S = u1 / b in [0, 4 Wmax] (u1 / b may overflow to +-Inf: clamped too).
        let s_cmd = u1 * self.inv_thrust_factor;
        let s_max = four * wmax;
        let s = if s_cmd > s_max {
            saturated = true;
            s_max
        } else if s_cmd < zero {
            saturated = true;
            zero
        } else {
            s_cmd
        };
        let h = s * quarter;
        let margin = if h < wmax - h { h } else { wmax - h };

        // 2. Roll/pitch: A = W1 - W3, B = W2 - W4, one common scale.
        let mut a = u2 * self.inv_arm_thrust;
        let mut b = u3 * self.inv_arm_thrust;
        let peak = if a.abs() > b.abs() { a.abs() } else { b.abs() };
        if peak > wmax {
            // k |A| <= Wmax, k |B| <= Wmax. Scale from the (finite) command so that an overflow
            // of u / (l b) to Inf cannot produce Inf * 0.
            saturated = true;
            let m = if u2.abs() > u3.abs() {
                u2.abs()
            } else {
                u3.abs()
            }; // > 0 here
            a = wmax * (u2 / m);
            b = wmax * (u3 / m);
        }
        let spread = a.abs() + b.abs();
        let room = four * margin;
        if spread > room {
            // k (|A| + |B|) <= 4 min(h, Wmax - h); spread > room >= 0.
            saturated = true;
            let k = room / spread;
            a *= k;
            b *= k;
        }

        // 3. Yaw: c = C / 4 clamped to the feasible interval.
        let half_a = a.abs() * half;
        let half_b = b.abs() * half;
        let lo = (half_a - h).max(h + half_b - wmax);
        let hi = (wmax - h - half_a).min(h - half_b);
        let c_cmd = u4 * self.inv_drag_factor * quarter;
        let c = if c_cmd > hi {
            saturated = true;
            hi
        } else if c_cmd < lo {
            saturated = true;
            lo
        } else {
            c_cmd
        };

        // 4. Exact inverse, clipped against rounding.
        let a2 = a * half;
        let b2 = b * half;
        let rotor_speed_sq = Vector4::new(
            clip(h + c + a2, zero, wmax),
            clip(h - c + b2, zero, wmax),
            clip(h + c - a2, zero, wmax),
            clip(h - c - b2, zero, wmax),
        );
        let achieved = self.wrench(&rotor_speed_sq);
        let residual = Wrench {
            thrust: u1 - achieved.thrust,
            torque: Vector3::new(u2, u3, u4) - achieved.torque,
        };
        MixOutput {
            rotor_speed_sq,
            achieved,
            residual,
            saturated,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Absolute tolerance on `Wi` [rad^2/s^2] after a round trip: the inverse adds three terms of
    /// size up to `Wmax`, each carrying a few roundings, so `8 EPS Wmax` bounds it (measured:
    /// about `2 EPS Wmax` in both f32 and f64).
    fn w_tol<T: Real>(m: &Mixer<T>) -> f64 {
        8.0 * T::EPS.to_f64() * m.max_rotor_speed_sq().to_f64()
    }

    /// Absolute tolerance on a wrench component [N] or [N m]: `w_tol` times the largest
    /// coefficient of (52), `4 b` (`2 l b` and `4 d` are smaller for the paper's vehicle).
    fn wrench_tol<T: Real>(m: &Mixer<T>) -> f64 {
        4.0 * m.thrust_factor.to_f64() * w_tol(m)
    }

    fn paper<T: Real>() -> (Vehicle<T>, Mixer<T>) {
        let v = Vehicle::<T>::paper();
        (v, Mixer::new(&v))
    }

    /// Deterministic uniform numbers in [0, 1) (64-bit LCG, Knuth's constants).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    fn assert_valid<T: Real>(m: &Mixer<T>, cmd: &Wrench<T>, out: &MixOutput<T>) {
        let wmax = m.max_rotor_speed_sq();
        for w in out.rotor_speed_sq.iter() {
            assert!(
                w.is_finite() && *w >= T::zero() && *w <= wmax,
                "W out of range: {out:?}"
            );
        }
        assert_eq!(out.achieved, m.wrench(&out.rotor_speed_sq));
        let fin = |x: T| if x.is_finite() { x } else { T::zero() };
        assert_eq!(out.residual.thrust, fin(cmd.thrust) - out.achieved.thrust);
        assert_eq!(
            out.residual.torque,
            cmd.torque.map(fin) - out.achieved.torque
        );
        assert!(out.residual.thrust.is_finite());
        assert!(out.residual.torque.iter().all(|x| x.is_finite()));
    }

    fn round_trip<T: Real>() {
        let (_, m) = paper::<T>();
        let wmax = m.max_rotor_speed_sq().to_f64();
        let mut rng = Lcg(7);
        let mut samples: [[f64; 4]; 8] = [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [1.0, 0.0, 1.0, 0.0],
            [0.0, 1.0, 0.0, 1.0],
            [1.0, 1.0, 1.0, 1.0],
            [0.0, 0.0, 0.0, 0.0],
            [0.5, 0.25, 0.5, 0.25],
            [1.0, 1.0, 0.0, 0.0],
        ];
        let check = |w: [f64; 4]| {
            let ws = Vector4::new(
                T::c(w[0] * wmax),
                T::c(w[1] * wmax),
                T::c(w[2] * wmax),
                T::c(w[3] * wmax),
            );
            let cmd = m.wrench(&ws);
            let out = m.mix(&cmd);
            assert_valid(&m, &cmd, &out);
            for (got, want) in out.rotor_speed_sq.iter().zip(ws.iter()) {
                let err = (got.to_f64() - want.to_f64()).abs();
                assert!(
                    err <= w_tol(&m),
                    "W = {ws:?}: got {:?}, err {err}",
                    out.rotor_speed_sq
                );
            }
        };
        for w in samples.iter_mut() {
            check(*w);
        }
        for _ in 0..2000 {
            check([rng.next(), rng.next(), rng.next(), rng.next()]);
        }
    }

    fn hover<T: Real>() {
        let (v, m) = paper::<T>();
        let out = m.mix(&Wrench {
            thrust: v.hover_thrust(),
            torque: Vector3::zeros(),
        });
        let w = out.rotor_speed_sq;
        assert!(!out.saturated);
        assert!(
            w.x == w.y && w.y == w.z && w.z == w.w,
            "unequal hover speeds {w:?}"
        );
        let thrust = 4.0 * v.thrust_factor.to_f64() * w.x.to_f64();
        let mg = v.hover_thrust().to_f64();
        assert!(
            (thrust - mg).abs() <= 8.0 * T::EPS.to_f64() * mg,
            "4 b W = {thrust}, m g = {mg}"
        );
        // W_h = m g / (4 b) = 78 323 rad^2/s^2, Omega_h = 279.9 rad/s.
        let wh = 9.806 / (4.0 * 3.13e-5);
        assert!((w.x.to_f64() - wh).abs() <= 8.0 * T::EPS.to_f64() * wh);
        assert_eq!(out.achieved.torque, Vector3::zeros());
    }

    fn yaw_dropped_before_roll_pitch<T: Real>() {
        let (v, m) = paper::<T>();
        let mg = v.hover_thrust();
        // Roll/pitch well inside the authority at hover (1.13 N m), yaw far beyond (0.235 N m).
        let cmd = Wrench {
            thrust: mg,
            torque: Vector3::new(T::c(0.3), T::c(-0.2), T::c(1.0)),
        };
        let out = m.mix(&cmd);
        assert_valid(&m, &cmd, &out);
        assert!(out.saturated);
        let tol = wrench_tol(&m);
        let close = |a: T, b: T| (a.to_f64() - b.to_f64()).abs() <= tol;
        assert!(close(out.achieved.thrust, mg), "thrust kept: {out:?}");
        assert!(
            close(out.achieved.torque.x, cmd.torque.x),
            "roll kept: {out:?}"
        );
        assert!(
            close(out.achieved.torque.y, cmd.torque.y),
            "pitch kept: {out:?}"
        );
        let yaw = out.achieved.torque.z.to_f64();
        assert!(yaw > 0.0 && yaw < 1.0, "yaw reduced, same sign: {yaw}");
        // Yaw is as large as the limits allow: some rotor sits on a bound.
        let wmax = m.max_rotor_speed_sq().to_f64();
        let on_bound = out
            .rotor_speed_sq
            .iter()
            .any(|w| w.to_f64() <= w_tol(&m) || w.to_f64() >= wmax - w_tol(&m));
        assert!(on_bound, "yaw not maximal: {out:?}");
    }

    fn roll_pitch_scaled_with_direction<T: Real>() {
        let (v, m) = paper::<T>();
        let mg = v.hover_thrust();
        let cmd = Wrench {
            thrust: mg,
            torque: Vector3::new(T::c(3.0), T::c(-1.5), T::zero()),
        };
        let out = m.mix(&cmd);
        assert_valid(&m, &cmd, &out);
        assert!(out.saturated);
        let tol = wrench_tol(&m);
        let (ax, ay) = (
            out.achieved.torque.x.to_f64(),
            out.achieved.torque.y.to_f64(),
        );
        assert!((out.achieved.thrust.to_f64() - mg.to_f64()).abs() <= tol);
        assert!(ax > 0.0 && ax < 3.0, "roll scaled: {out:?}");
        // Direction: ay = -ax / 2 up to the torque tolerance on each.
        assert!(
            (ay + 0.5 * ax).abs() <= 1.5 * tol,
            "direction kept: {ax}, {ay}"
        );
        // Theory: k (|A| + |B|) = 4 h  ->  |u2| + |u3| = 4 l b h = l m g at hover.
        let lmg = v.arm_length.to_f64() * mg.to_f64();
        assert!(
            (ax.abs() + ay.abs() - lmg).abs() <= 2.0 * tol,
            "{ax} + {ay} vs l m g = {lmg}"
        );
    }

    fn thrust_clamped<T: Real>() {
        let (_, m) = paper::<T>();
        for (thrust, want) in [(100.0, m.max_thrust().to_f64()), (-5.0, 0.0)] {
            let cmd = Wrench {
                thrust: T::c(thrust),
                torque: Vector3::new(T::c(0.1), T::zero(), T::zero()),
            };
            let out = m.mix(&cmd);
            assert_valid(&m, &cmd, &out);
            assert!(out.saturated);
            let got = out.achieved.thrust.to_f64();
            let tol = wrench_tol(&m);
            assert!((got - want).abs() <= tol, "{thrust}: {got}");
            // At the thrust bounds there is no torque authority.
            assert!(
                out.achieved.torque.iter().all(|t| t.to_f64().abs() <= tol),
                "{out:?}"
            );
        }
    }

    fn non_finite_and_huge<T: Real>() {
        let (v, m) = paper::<T>();
        let big = T::max_value().unwrap_or(T::c(1e30));
        let (nan, inf) = (T::c(f64::NAN), T::c(f64::INFINITY));
        let mg = v.hover_thrust();
        let cases = [
            Wrench {
                thrust: nan,
                torque: Vector3::new(nan, nan, nan),
            },
            Wrench {
                thrust: inf,
                torque: Vector3::new(-inf, inf, nan),
            },
            Wrench {
                thrust: mg,
                torque: Vector3::new(nan, T::c(0.1), inf),
            },
            Wrench {
                thrust: big,
                torque: Vector3::new(big, -big, big),
            },
            Wrench {
                thrust: -big,
                torque: Vector3::new(-big, big, -big),
            },
            Wrench {
                thrust: mg,
                torque: Vector3::new(big, T::c(1.0), -big),
            },
            Wrench {
                thrust: mg,
                torque: Vector3::new(T::c(1e-30), T::c(-1e-30), T::c(1e30)),
            },
        ];
        for cmd in cases {
            let out = m.mix(&cmd);
            assert_valid(&m, &cmd, &out);
            assert!(out.saturated, "{cmd:?}");
        }
        // NaN roll is treated as zero: thrust and pitch are kept.
        let out = m.mix(&cases[2]);
        let tol = wrench_tol(&m);
        assert!((out.achieved.thrust.to_f64() - mg.to_f64()).abs() <= tol);
        assert!(out.achieved.torque.x.to_f64().abs() <= tol);
        assert!((out.achieved.torque.y.to_f64() - 0.1).abs() <= tol);
        // Huge roll with pitch 1: direction ~ pure roll, roll at its authority l m g.
        let out = m.mix(&cases[5]);
        let lmg = (v.arm_length * mg).to_f64();
        assert!(
            (out.achieved.torque.x.to_f64() - lmg).abs() <= 2.0 * tol,
            "{out:?}"
        );
        // All-NaN gives rotors off.
        assert_eq!(m.mix(&cases[0]).rotor_speed_sq, Vector4::zeros());
    }

    fn residual_speed<T: Real>() {
        let omega = Vector4::new(T::c(300.0), T::c(280.0), T::c(310.0), T::c(250.0));
        assert_eq!(
            rotor_residual_speed(&omega),
            T::c(300.0 + 310.0 - 280.0 - 250.0)
        );
        assert_eq!(
            rotor_residual_speed(&Vector4::repeat(T::c(280.0))),
            T::zero()
        );
        let (v, m) = paper::<T>();
        let out = m.mix(&Wrench {
            thrust: v.hover_thrust(),
            torque: Vector3::zeros(),
        });
        let speed = out.rotor_speed();
        assert!(
            (speed.x * speed.x - out.rotor_speed_sq.x).abs().to_f64()
                <= 4.0 * T::EPS.to_f64() * 8e4
        );
    }

    fn try_new_validates<T: Real>() {
        let mut v = Vehicle::<T>::paper();
        assert!(Mixer::try_new(&v).is_ok());
        v.drag_factor = T::zero();
        assert!(matches!(
            Mixer::try_new(&v),
            Err(DesignError::InvalidParameter {
                name: "vehicle.drag_factor",
                ..
            })
        ));
    }

    macro_rules! both {
        ($($name:ident),* $(,)?) => {
            mod f32_tests { $(#[test] fn $name() { super::$name::<f32>() })* }
            mod f64_tests { $(#[test] fn $name() { super::$name::<f64>() })* }
        };
    }

    both!(
        round_trip,
        hover,
        yaw_dropped_before_roll_pitch,
        roll_pitch_scaled_with_direction,
        thrust_clamped,
        non_finite_and_huge,
        residual_speed,
        try_new_validates,
    );
}
