//! What the controller returns each tick: the command and its diagnostics.

use crate::real::Real;
use nalgebra::{Vector2, Vector3, Vector4};

/// Guards and limits that acted during one tick. A small bit set; `Flags::NONE` is a clean tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub struct Flags(pub u32);

impl Flags {
    /// Nothing acted.
    pub const NONE: Self = Self(0);
    /// An input (state, reference or dt) was NaN or infinite: the safe command was returned.
    /// A non-finite `dt` also raises [`Flags::BAD_DT`].
    pub const NON_FINITE_INPUT: Self = Self(1 << 0);
    /// An input exceeded the documented magnitude bounds ([`crate::Limits`]): safe command returned.
    pub const INPUT_OUT_OF_BOUNDS: Self = Self(1 << 1);
    /// `dt` was not in `(0, max_dt]` (NaN and infinities included, which also raise
    /// [`Flags::NON_FINITE_INPUT`]): safe command returned.
    pub const BAD_DT: Self = Self(1 << 2);
    /// Assumption 2 guard: `cos(phi) cos(theta)` was below the guard and was clamped, so that
    /// `T1` (13) stays invertible.
    pub const TILT_GUARD: Self = Self(1 << 3);
    /// `u1~` (30) was below its positive floor and was clamped, so that `T2` (34) stays invertible.
    pub const THRUST_GUARD: Self = Self(1 << 4);
    /// The reference roll/pitch was clamped to the configured tilt limit.
    pub const TILT_LIMIT: Self = Self(1 << 5);
    /// The thrust `u1` was clamped to the configured thrust range.
    pub const THRUST_LIMIT: Self = Self(1 << 6);
    /// A rotor speed hit its limit in the mixer: the achieved wrench differs from the command.
    pub const ROTOR_SATURATED: Self = Self(1 << 7);
    /// An attitude PID integrator was clamped (anti-windup).
    pub const INTEGRATOR_CLAMPED: Self = Self(1 << 8);
    /// The safe command was returned instead of the law's output.
    pub const SAFE_COMMAND: Self = Self(1 << 9);
    /// The position-error integrator (integral action) held its value because the previous
    /// tick hit a limit, or sat at its bound (anti-windup).
    pub const POSITION_INTEGRAL_HELD: Self = Self(1 << 10);

    /// Every flag with its telemetry name (the constant's name in snake case), in bit order: the
    /// one table the MCAP telemetry and the Python bindings name flags from.
    pub const NAMED: [(&'static str, Self); 11] = [
        ("non_finite_input", Self::NON_FINITE_INPUT),
        ("input_out_of_bounds", Self::INPUT_OUT_OF_BOUNDS),
        ("bad_dt", Self::BAD_DT),
        ("tilt_guard", Self::TILT_GUARD),
        ("thrust_guard", Self::THRUST_GUARD),
        ("tilt_limit", Self::TILT_LIMIT),
        ("thrust_limit", Self::THRUST_LIMIT),
        ("rotor_saturated", Self::ROTOR_SATURATED),
        ("integrator_clamped", Self::INTEGRATOR_CLAMPED),
        ("safe_command", Self::SAFE_COMMAND),
        ("position_integral_held", Self::POSITION_INTEGRAL_HELD),
    ];

    /// True if every bit of `other` is set.
    #[inline]
    pub const fn contains(self, other: Self) -> bool {
        self.0 & other.0 == other.0
    }
    /// True if any bit of `other` is set.
    #[inline]
    pub const fn intersects(self, other: Self) -> bool {
        self.0 & other.0 != 0
    }
    /// Sets the bits of `other`.
    #[inline]
    pub fn insert(&mut self, other: Self) {
        self.0 |= other.0;
    }
    /// True if no bit is set.
    #[inline]
    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }
}

impl core::ops::BitOr for Flags {
    type Output = Self;
    fn bitor(self, rhs: Self) -> Self {
        Self(self.0 | rhs.0)
    }
}

impl core::ops::BitOrAssign for Flags {
    fn bitor_assign(&mut self, rhs: Self) {
        self.0 |= rhs.0;
    }
}

/// Collective thrust and body torques: `u1` [N] and `(u2, u3, u4)` [N m] of (6) and (52).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wrench<T> {
    /// Collective thrust `u1` [N].
    pub thrust: T,
    /// Roll, pitch and yaw torques `(u2, u3, u4)` [N m].
    pub torque: Vector3<T>,
}

impl<T: Real> Wrench<T> {
    /// Zero thrust and torque.
    pub fn zero() -> Self {
        Self {
            thrust: T::zero(),
            torque: Vector3::zeros(),
        }
    }
}

/// The outer (position) loop's output: what any position law hands the attitude loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionOutput<T> {
    /// Collective thrust `u1` [N], (21) for the inverse optimal law.
    pub thrust: T,
    /// Reference roll `phi_d` [rad], (44).
    pub roll_ref: T,
    /// Reference pitch `theta_d` [rad], (43).
    pub pitch_ref: T,
    /// Altitude error state `chi_z = [z - z_d, zdot - zdot_d]` (14).
    pub chi_z: Vector2<T>,
    /// Horizontal error state `chi_p = [P - P_d; V - V_d]` (36).
    pub chi_p: Vector4<T>,
    /// `V_z = chi_z^T P_z chi_z` (Theorem 1).
    pub lyapunov_z: T,
    /// `V_p = chi_p^T P_p chi_p` (Theorem 2).
    pub lyapunov_p: T,
    /// Pseudo altitude input `v1` [N] (17).
    pub v1: T,
    /// Position input `u_p = [u11, u22]` (39), (42).
    pub u_p: Vector2<T>,
    /// `gamma_alt = T1^2 gamma_z` (19), the running weight of the altitude cost.
    pub gamma_alt: T,
    /// `u1~^2 gamma_p`, the scalar of `Gamma_p = gamma_p u1~^2 I` (41).
    pub gamma_pos: T,
    /// `(int e_x, int e_y, int e_z)` [m s] the law used (zero without integral action).
    pub integral: Vector3<T>,
    /// Guards that acted in the law.
    pub flags: Flags,
}

/// Everything a telemetry sink needs from one tick, so nothing is computed twice.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Diagnostics<T> {
    /// The position law's output (errors, Lyapunov values, reference angles, v1, u_p).
    pub position: PositionOutput<T>,
    /// Reference attitude `(phi_d, theta_d, psi_d)` [rad] after the tilt limit.
    pub attitude_ref: Vector3<T>,
    /// Attitude error `(e_phi, e_theta, e_psi)` [rad], yaw wrapped to `(-pi, pi]`.
    pub attitude_error: Vector3<T>,
    /// The wrench the rotors actually produce after rotor-speed limits.
    pub achieved: Wrench<T>,
    /// Commanded minus achieved wrench; zero when no rotor saturates.
    pub residual: Wrench<T>,
    /// Every guard and limit that acted this tick.
    pub flags: Flags,
}

/// One tick's command to the vehicle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command<T> {
    /// Commanded thrust `u1` [N] and torques `u2..u4` [N m], before the mixer's limits.
    pub wrench: Wrench<T>,
    /// Rotor speeds squared `Omega_i^2` [rad^2/s^2] from the mixer (52), within limits.
    pub rotor_speed_sq: Vector4<T>,
    /// Diagnostics for telemetry.
    pub diagnostics: Diagnostics<T>,
}
