//! The allocator: rotor speeds squared `W_i = Omega_i^2` <-> the wrench `(u1, u2, u3, u4)`, both
//! ways, for any [`Airframe`]; for the paper's `+` frame this is (52):
//!
//! ```text
//! u1 = b (W1 + W2 + W3 + W4)
//! u2 = l b (W1 - W3)
//! u3 = l b (W2 - W4)                          Wi = Omega_i^2 in [Omega_min^2, Omega_max^2]
//! u4 = d (W1 + W3 - W2 - W4)
//! Omega_r = Omega_1 + Omega_3 - Omega_2 - Omega_4
//! ```
//!
//! Rotor order of (52) ([`Airframe::plus`]): rotor 1 at `+y`, 2 at `-x`, 3 at `-y`, 4 at `+x`
//! (body `x` forward, `y` left); 1 and 3 spin clockwise seen from above, 2 and 4
//! counter-clockwise. All quantities are in SI units: `b` [N s^2], `d` [N m s^2], `l` [m],
//! `Wi` [rad^2/s^2].

use crate::airframe::Airframe;
use crate::command::Wrench;
use crate::error::DesignError;
use crate::guard::{finite_or_zero_noted, limit_noted};
use crate::real::Real;
use crate::vehicle::Vehicle;
use nalgebra::{Matrix4, Vector3, Vector4};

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
    /// `[Omega_min^2, Omega_max^2]`.
    pub rotor_speed_sq: Vector4<T>,
    /// The wrench the rotors produce: exactly [`Mixer::wrench`] of `rotor_speed_sq`.
    pub achieved: Wrench<T>,
    /// Command minus achieved (the command with non-finite components replaced by 0).
    /// Zero up to rounding when nothing saturates.
    pub residual: Wrench<T>,
    /// True if a limit acted: the command was not feasible (roll/pitch scaled, thrust or yaw
    /// moved), or a non-finite command component was replaced by 0.
    pub saturated: bool,
}

impl<T: Real> MixOutput<T> {
    /// Rotor speeds `Omega_i = sqrt(W_i)` [rad/s], each in `[Omega_min, Omega_max]`.
    pub fn rotor_speed(&self) -> Vector4<T> {
        self.rotor_speed_sq.map(|w| w.sqrt())
    }
}

/// The allocator of one airframe: `Copy`, precomputed constants, no matrix inversion per tick.
///
/// # Inverse and desaturation policy of [`Mixer::mix`]
///
/// For a valid [`Airframe`] (centroid at the centre of mass, spins balanced) the exact inverse
/// of `E` splits into a thrust share, a yaw share and a roll/pitch part:
///
/// ```text
/// W_i = h + s_i c + r_i,   h = u1 / (4 b),   c = u4 / (4 d),   r_i = (E^-1)_i1 u2 + (E^-1)_i2 u3
/// ```
///
/// (for (52): `r = (A/2, B/2, -A/2, -B/2)`, `A = u2 / (l b)`, `B = u3 / (l b)`). For such a
/// frame each spin pair's `r` sums to zero (`r` moves neither thrust nor yaw), so each pair has
/// a half-spread, `a = |r_P|` and `b = |r_M|`.
///
/// When some `W_i` would leave `[Wmin, Wmax]` the wrench is allocated by priority, **roll/pitch
/// first, then thrust, then yaw**, lexicographically (a higher priority is never given up to
/// serve a lower one), with one rule on top: **thrust is never raised above the command** to
/// make room for torque. This keeps the vehicle upright: the tilt torque is what the attitude
/// loop needs to keep the thrust pointing where the position law wants it, so at the top end
/// collective thrust gives way to it; yaw only turns the vehicle about its thrust axis, which
/// the position law absorbs (it uses the measured yaw in `T2` (34)). At the bottom end, raising
/// thrust would make the vehicle climb on its own, so there roll/pitch are scaled instead. This
/// is the choice of PX4's control allocator with air mode off
/// (`ControlAllocationSequentialDesaturation`: roll/pitch kept, yaw given up first, thrust only
/// lowered); here the order is solved exactly in closed form, not by successive heuristics.
///
/// 1. Roll/pitch: `r` is scaled by one common factor `k in [0, 1]` (the direction of the tilt
///    torque is kept) to the largest `k` for which some thrust `h <= max(h_cmd, Wmin)` and yaw
///    make all four `W_i` feasible:
///
///    ```text
///    2 k a <= Wmax - Wmin,   2 k b <= Wmax - Wmin,   k (a + b) <= 2 (max(h_cmd, Wmin) - Wmin)
///    ```
///
///    (`k = 1`, no scaling, whenever roll and pitch are feasible at the commanded thrust or
///    below it.)
/// 2. Thrust: `h` is clamped to the interval that keeps `k r` feasible for some yaw,
///
///    ```text
///    (lo_P + lo_M) / 2 <= h <= (hi_P + hi_M) / 2,   lo_P = Wmin - min_P k r,  hi_P = Wmax - max_P k r
///    ```
///
///    which by step 1 only ever lowers it (at the top end), or lifts a command below `Wmin`.
/// 3. Yaw: `c` is clamped to the interval that keeps all four `W_i` feasible,
///    `max(lo_P - h, h - hi_M) <= c <= min(hi_P - h, h - lo_M)`: yaw is the first to give way.
/// 4. Each `Wi` is clipped to `[Wmin, Wmax]` (this only absorbs rounding), and `achieved` is
///    recomputed from the clipped `Wi`, so `achieved == wrench(rotor_speed_sq)` exactly.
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
/// assert!((4.0 * vehicle.airframe.thrust_factor * out.rotor_speed_sq.x - 9.806).abs() < 1e-12);
/// // A yaw torque beyond the rotors' reach is reduced; thrust and roll are kept.
/// let out = mixer.mix(&Wrench { thrust: 9.806, torque: Vector3::new(0.3, 0.0, 1.0) });
/// assert!(out.saturated && out.achieved.torque.z < 1.0);
/// assert!((out.achieved.torque.x - 0.3).abs() < 1e-9);
/// // At full thrust a roll torque is still delivered: thrust gives way, roll does not.
/// let out = mixer.mix(&Wrench { thrust: 39.3, torque: Vector3::new(0.5, 0.0, 0.0) });
/// assert!((out.achieved.torque.x - 0.5).abs() < 1e-9 && out.achieved.thrust < 39.3);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mixer<T> {
    /// The allocation matrix `E`: wrench = `E W`.
    allocation: Matrix4<T>,
    /// Thrust factor `b` [N s^2].
    thrust_factor: T,
    /// `1 / b`.
    inv_thrust_factor: T,
    /// `1 / d`.
    inv_drag_factor: T,
    /// Column 2 of `E^-1`: `W` per unit roll torque [rad^2/s^2 / (N m)].
    roll_column: Vector4<T>,
    /// Column 3 of `E^-1`: `W` per unit pitch torque.
    pitch_column: Vector4<T>,
    /// The clockwise pair `P` (indices of the rotors with `s_i = +1`).
    clockwise: [usize; 2],
    /// The counter-clockwise pair `M`.
    counter_clockwise: [usize; 2],
    /// `Wmin = Omega_min^2` [rad^2/s^2].
    min_rotor_speed_sq: T,
    /// `Wmax = Omega_max^2` [rad^2/s^2].
    max_rotor_speed_sq: T,
}

impl<T: Real> Mixer<T> {
    /// The allocator of `vehicle`'s airframe.
    ///
    /// `vehicle` should pass [`Vehicle::validate`] (see [`Mixer::try_new`]); otherwise the outputs
    /// are meaningless, though `rotor_speed_sq` still stays in range.
    pub fn new(vehicle: &Vehicle<T>) -> Self {
        Self::for_airframe(&vehicle.airframe)
    }

    /// The allocator of `airframe` (which should pass [`Airframe::validate`]).
    pub fn for_airframe(airframe: &Airframe<T>) -> Self {
        let allocation = airframe.allocation();
        let inverse = allocation.try_inverse().unwrap_or_else(Matrix4::zeros);
        let mut clockwise = [0usize; 2];
        let mut counter_clockwise = [1usize, 3];
        let (mut np, mut nm) = (0usize, 0usize);
        for (i, rotor) in airframe.rotors.iter().enumerate() {
            if rotor.spin.sign::<T>() > T::zero() {
                if np < 2 {
                    clockwise[np] = i;
                }
                np += 1;
            } else {
                if nm < 2 {
                    counter_clockwise[nm] = i;
                }
                nm += 1;
            }
        }
        if np != 2 {
            // Not a valid airframe (validate rejects it); keep the indices in range.
            clockwise = [0, 2];
            counter_clockwise = [1, 3];
        }
        let b = airframe.thrust_factor;
        Self {
            allocation,
            thrust_factor: b,
            inv_thrust_factor: T::one() / b,
            inv_drag_factor: T::one() / airframe.drag_factor,
            roll_column: inverse.column(1).into_owned(),
            pitch_column: inverse.column(2).into_owned(),
            clockwise,
            counter_clockwise,
            min_rotor_speed_sq: airframe.min_rotor_speed * airframe.min_rotor_speed,
            max_rotor_speed_sq: airframe.max_rotor_speed * airframe.max_rotor_speed,
        }
    }

    /// Validates `vehicle`, then [`Mixer::new`].
    pub fn try_new(vehicle: &Vehicle<T>) -> Result<Self, DesignError> {
        vehicle.validate()?;
        Ok(Self::new(vehicle))
    }

    /// The allocation matrix `E` (wrench = `E W`).
    #[inline]
    pub fn allocation(&self) -> &Matrix4<T> {
        &self.allocation
    }

    /// Smallest rotor speed squared `Wmin = Omega_min^2` [rad^2/s^2].
    #[inline]
    pub fn min_rotor_speed_sq(&self) -> T {
        self.min_rotor_speed_sq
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

    /// Forward: the wrench `E W` of the rotor speeds squared `(W1, W2, W3, W4)` [rad^2/s^2];
    /// (52) for the `+` frame.
    #[inline]
    pub fn wrench(&self, rotor_speed_sq: &Vector4<T>) -> Wrench<T> {
        let u = self.allocation * rotor_speed_sq;
        Wrench {
            thrust: u.x,
            torque: Vector3::new(u.y, u.z, u.w),
        }
    }

    /// Inverse with rotor-speed limits: see the policy on [`Mixer`]. Never panics; the output
    /// is always finite, `Wi in [Wmin, Wmax]`, `achieved = wrench(rotor_speed_sq)`,
    /// `residual = command - achieved`.
    pub fn mix(&self, command: &Wrench<T>) -> MixOutput<T> {
        let half = T::c(0.5);
        let quarter = T::c(0.25);
        let (wmin, wmax) = (self.min_rotor_speed_sq, self.max_rotor_speed_sq);
        let room = wmax - wmin;

        let mut saturated = false;
        let u1 = finite_or_zero_noted(command.thrust, &mut saturated);
        let u2 = finite_or_zero_noted(command.torque.x, &mut saturated);
        let u3 = finite_or_zero_noted(command.torque.y, &mut saturated);
        let u4 = finite_or_zero_noted(command.torque.z, &mut saturated);

        // Thrust share h = u1 / (4 b) and the highest thrust share roll/pitch may use.
        let h_cmd = u1 * self.inv_thrust_factor * quarter;
        let h_up = if h_cmd > wmin { h_cmd } else { wmin };

        // 1. Roll/pitch: r = E^-1 [0, u2, u3, 0], scaled by k (step 1 of the policy).
        let [p0, p1] = self.clockwise;
        let [m0, m1] = self.counter_clockwise;
        let raw = self.roll_column * u2 + self.pitch_column * u3;
        let (dir, k_cmd) = if raw.iter().all(|x| x.is_finite()) {
            (raw, T::one())
        } else {
            // u / (l b) overflowed: work on the direction, normalised by the (finite) peak.
            let peak = u2.abs().max(u3.abs()); // > 0 here
            (
                self.roll_column * (u2 / peak) + self.pitch_column * (u3 / peak),
                peak,
            )
        };
        let a = (dir[p0] - dir[p1]).abs() * half;
        let b = (dir[m0] - dir[m1]).abs() * half;
        let mut k = k_cmd;
        if (a + a) * k > room {
            k = room / (a + a);
        }
        if (b + b) * k > room {
            k = room / (b + b);
        }
        let bottom = (h_up - wmin) * T::c(2.0);
        if (a + b) * k > bottom {
            k = bottom / (a + b);
        }
        if k < k_cmd {
            saturated = true;
        }
        let r = if k == T::one() { dir } else { dir * k };
        let lo_p = wmin - r[p0].min(r[p1]);
        let hi_p = wmax - r[p0].max(r[p1]);
        let lo_m = wmin - r[m0].min(r[m1]);
        let hi_m = wmax - r[m0].max(r[m1]);

        // 2. Thrust share h, within what the tilt torque leaves.
        let h_lo = (lo_p + lo_m) * half;
        let h_hi = (hi_p + hi_m) * half;
        let h = limit_noted(h_cmd, h_lo, h_hi, &mut saturated);

        // 3. Yaw share c = u4 / (4 d), within what thrust and tilt leave.
        let c_cmd = u4 * self.inv_drag_factor * quarter;
        let c_lo = (lo_p - h).max(h - hi_m);
        let c_hi = (hi_p - h).min(h - lo_m);
        let c = limit_noted(c_cmd, c_lo, c_hi, &mut saturated);

        // 4. W_i = h + s_i c + r_i, clipped against rounding.
        let mut rotor_speed_sq = Vector4::zeros();
        for i in self.clockwise {
            rotor_speed_sq[i] = clip(h + c + r[i], wmin, wmax);
        }
        for i in self.counter_clockwise {
            rotor_speed_sq[i] = clip(h - c + r[i], wmin, wmax);
        }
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
    use crate::test_rng::Lcg;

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
        let thrust = 4.0 * v.airframe.thrust_factor.to_f64() * w.x.to_f64();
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
        let lmg = v.airframe.span().to_f64() * mg.to_f64();
        assert!(
            (ax.abs() + ay.abs() - lmg).abs() <= 2.0 * tol,
            "{ax} + {ay} vs l m g = {lmg}"
        );
    }

    fn thrust_gives_way_at_the_top_and_is_never_raised<T: Real>() {
        let (_, m) = paper::<T>();
        let tol = wrench_tol(&m);
        // Above capacity with a roll torque: roll kept, thrust lowered just enough.
        let cmd = Wrench {
            thrust: T::c(100.0),
            torque: Vector3::new(T::c(0.1), T::zero(), T::zero()),
        };
        let out = m.mix(&cmd);
        assert_valid(&m, &cmd, &out);
        assert!(out.saturated);
        assert!(
            (out.achieved.torque.x.to_f64() - 0.1).abs() <= tol,
            "{out:?}"
        );
        // Roll 0.1 N m moves W1 - W3 by 0.1 / (l b); with W1 at Wmax the thrust is
        // b (4 Wmax - 0.1 / (l b)) = max_thrust - 0.1 / l.
        let want = m.max_thrust().to_f64() - 0.1 / 0.23;
        assert!(
            (out.achieved.thrust.to_f64() - want).abs() <= tol,
            "{out:?}"
        );
        // Below zero thrust: rotors at Wmin = 0, no torque possible, thrust not raised further.
        let cmd = Wrench {
            thrust: T::c(-5.0),
            torque: Vector3::new(T::c(0.1), T::zero(), T::zero()),
        };
        let out = m.mix(&cmd);
        assert_valid(&m, &cmd, &out);
        assert!(out.saturated);
        assert_eq!(out.rotor_speed_sq, Vector4::zeros());
        // Low thrust with a large roll: roll scaled, thrust kept (never raised).
        let cmd = Wrench {
            thrust: T::c(2.0),
            torque: Vector3::new(T::c(1.0), T::zero(), T::zero()),
        };
        let out = m.mix(&cmd);
        assert!(out.saturated);
        assert!((out.achieved.thrust.to_f64() - 2.0).abs() <= tol, "{out:?}");
        assert!(out.achieved.torque.x.to_f64() < 1.0 - 10.0 * tol);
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
        let lmg = (v.airframe.span() * mg).to_f64();
        assert!(
            (out.achieved.torque.x.to_f64() - lmg).abs() <= 2.0 * tol,
            "{out:?}"
        );
        // All-NaN gives rotors off.
        assert_eq!(m.mix(&cases[0]).rotor_speed_sq, Vector4::zeros());
    }

    fn residual_speed<T: Real>() {
        let (v, m) = paper::<T>();
        let omega = Vector4::new(T::c(300.0), T::c(280.0), T::c(310.0), T::c(250.0));
        assert_eq!(
            v.airframe.residual_speed(&omega),
            T::c(300.0) - T::c(280.0) + T::c(310.0) - T::c(250.0)
        );
        assert_eq!(
            v.airframe.residual_speed(&Vector4::repeat(T::c(280.0))),
            T::zero()
        );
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
        v.airframe.drag_factor = T::zero();
        assert!(matches!(
            Mixer::try_new(&v),
            Err(DesignError::InvalidParameter {
                name: "airframe.drag_factor",
                ..
            })
        ));
    }

    /// The `+` frame is (52): for feasible wrenches the allocator returns the exact inverse of
    /// (52) written out by hand (the mixer of earlier releases), to a few ulps of `Wmax`.
    fn plus_frame_matches_equation_52_when_feasible<T: Real>() {
        let (v, m) = paper::<T>();
        let (b, l, d) = (
            v.airframe.thrust_factor,
            v.airframe.span(),
            v.airframe.drag_factor,
        );
        let mut rng = Lcg(11);
        let mut checked = 0;
        for _ in 0..4000 {
            let cmd = Wrench {
                thrust: T::c(5.0 + 30.0 * rng.next()),
                torque: Vector3::new(
                    T::c(2.0 * rng.next() - 1.0),
                    T::c(2.0 * rng.next() - 1.0),
                    T::c(0.4 * rng.next() - 0.2),
                ),
            };
            let h = cmd.thrust / b * T::c(0.25);
            let c = cmd.torque.z / d * T::c(0.25);
            let a2 = cmd.torque.x / (l * b) * T::c(0.5);
            let b2 = cmd.torque.y / (l * b) * T::c(0.5);
            let want = Vector4::new(h + c + a2, h - c + b2, h + c - a2, h - c - b2);
            let wmax = m.max_rotor_speed_sq();
            if want.iter().any(|w| *w < T::zero() || *w > wmax) {
                continue;
            }
            checked += 1;
            let out = m.mix(&cmd);
            assert!(!out.saturated, "{cmd:?}");
            for (got, want) in out.rotor_speed_sq.iter().zip(want.iter()) {
                assert!(
                    (got.to_f64() - want.to_f64()).abs() <= w_tol(&m),
                    "{cmd:?}: {got} vs {want}"
                );
            }
        }
        assert!(checked > 1000, "only {checked} feasible samples");
    }

    crate::test_util::both!(
        round_trip,
        hover,
        yaw_dropped_before_roll_pitch,
        roll_pitch_scaled_with_direction,
        thrust_gives_way_at_the_top_and_is_never_raised,
        plus_frame_matches_equation_52_when_feasible,
        non_finite_and_huge,
        residual_speed,
        try_new_validates,
    );
}
