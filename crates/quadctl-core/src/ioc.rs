//! The inverse optimal position law of the paper, Section 3: altitude (11)-(21), position
//! (30)-(41) with the `T2` inverse, and the reference roll and pitch (43)-(44).

use crate::chi::ErrorState;
use crate::command::{Flags, PositionOutput};
use crate::design::Gains;
use crate::position::PositionLaw;
use crate::real::Real;
use crate::state::{Reference, State};
use crate::vehicle::Vehicle;
use crate::limits::Limits;
use nalgebra::Vector2;

/// The inverse optimal position controller (Theorems 1 and 2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InverseOptimal<T> {
    gains: Gains<T>,
}

impl<T: Real> InverseOptimal<T> {
    /// Wraps designed gains.
    pub fn new(gains: Gains<T>) -> Self {
        Self { gains }
    }

    /// The paper's controller (Table 1, `Q = I`).
    pub fn paper() -> Result<Self, crate::DesignError> {
        Gains::paper().map(Self::new)
    }

    /// The gains this law runs with.
    pub fn gains(&self) -> &Gains<T> {
        &self.gains
    }
}

/// `T2^-1 a` for `T2 = u1~ M(psi)`, `M = [cos psi, sin psi; sin psi, -cos psi]` (34).
///
/// `M` is symmetric and orthogonal (`M M = I`), so `T2^-1 = M / u1~`: no matrix inversion.
///
/// ```text
/// T2^-1 = (1/u1~) [cos psi  sin psi ]
///                 [sin psi  -cos psi]
/// ```
#[inline]
pub fn t2_inverse_apply<T: Real>(u1_tilde: T, sin_psi: T, cos_psi: T, a: &Vector2<T>) -> Vector2<T> {
    let inv = T::one() / u1_tilde;
    Vector2::new(
        (cos_psi * a.x + sin_psi * a.y) * inv,
        (sin_psi * a.x - cos_psi * a.y) * inv,
    )
}

/// `T2 u` for `T2 = u1~ M(psi)` (34); the inverse of [`t2_inverse_apply`].
#[inline]
pub fn t2_apply<T: Real>(u1_tilde: T, sin_psi: T, cos_psi: T, u: &Vector2<T>) -> Vector2<T> {
    Vector2::new(
        (cos_psi * u.x + sin_psi * u.y) * u1_tilde,
        (sin_psi * u.x - cos_psi * u.y) * u1_tilde,
    )
}

/// Reference pitch and roll from the position input `u_p = [u11, u22]` (43), (44):
///
/// ```text
/// theta_d = atan(u11)                                              (43)
/// phi_d   = atan(u22 / sec(theta_d)) = atan(u22 cos(theta_d))      (44)
/// cos(atan x) = 1 / sqrt(1 + x^2)
/// ```
///
/// Returns `(phi_d, theta_d)` = (roll, pitch), Section 2's names (Section 3.2 swaps them).
#[inline]
pub fn reference_angles<T: Real>(u_p: &Vector2<T>) -> (T, T) {
    let theta_d = u_p.x.atan();
    let cos_theta_d = T::one() / (T::one() + u_p.x * u_p.x).sqrt();
    let phi_d = (u_p.y * cos_theta_d).atan();
    (phi_d, theta_d)
}

/// `cos(phi) cos(theta)` clamped below by the Assumption 2 guard; flags when it acted.
#[inline]
pub(crate) fn guarded_tilt_cosine<T: Real>(state: &State<T>, limits: &Limits<T>, flags: &mut Flags) -> T {
    let c = state.attitude.x.cos() * state.attitude.y.cos();
    if c < limits.min_tilt_cosine {
        flags.insert(Flags::TILT_GUARD);
        limits.min_tilt_cosine
    } else {
        c
    }
}

/// Clamps a reference angle to `[-max, max]`, flagging [`Flags::TILT_LIMIT`] when it acted.
#[inline]
pub(crate) fn clamp_tilt<T: Real>(angle: T, max: T, flags: &mut Flags) -> T {
    if angle > max {
        flags.insert(Flags::TILT_LIMIT);
        max
    } else if angle < -max {
        flags.insert(Flags::TILT_LIMIT);
        -max
    } else {
        angle
    }
}

/// Clamps the thrust to `[min_thrust, max_thrust]`, flagging when it acted.
#[inline]
pub(crate) fn clamp_thrust<T: Real>(u1: T, limits: &Limits<T>, flags: &mut Flags) -> T {
    if u1 > limits.max_thrust {
        flags.insert(Flags::THRUST_LIMIT);
        limits.max_thrust
    } else if u1 < limits.min_thrust {
        flags.insert(Flags::THRUST_LIMIT);
        limits.min_thrust
    } else {
        u1
    }
}

impl<T: Real> PositionLaw<T> for InverseOptimal<T> {
    /// One evaluation of the law.
    ///
    /// ```text
    /// T1        = cos(phi) cos(theta) / m                                  (13)
    /// gamma_alt = T1^2 gamma_z                                             (19)
    /// v1        = -gamma_alt^-1 B_z^T P_z chi_z = -(k_z chi_z) / T1        (17), (18)
    /// u1        = v1 + g m / (cos(phi) cos(theta))                         (21)
    /// u1~       = T1 u1                                                    (30)
    /// Gamma_p   = gamma_p u1~^2 I                                          (41)
    /// u_p       = -Gamma_p^-1 B_p^T P_p chi_p = T2^-1 (-k_p chi_p)         (39), (40)
    /// ```
    ///
    /// with `k_z = B_z0^T P_z / gamma_z` and `k_p = B_p0^T P_p / gamma_p` precomputed by the design
    /// (`B_z = B_z0 T1`, `B_p = B_p0 T2`, Lemma 1). With acceleration feed-forward on (extension),
    /// `m zddot_d / (cos(phi) cos(theta))` is added to `u1` and the reference horizontal
    /// acceleration to the commanded one before the `T2` inverse.
    ///
    /// Guards: `cos(phi) cos(theta)` is kept >= `limits.min_tilt_cosine` (Assumption 2, `T1`
    /// invertible); past 90 deg of tilt the thrust is cut to `min_thrust`; `u1` is clamped to the
    /// thrust range; `u1~` is kept >= `limits.min_vertical_accel` (`T2` invertible).
    fn update(&self, state: &State<T>, reference: &Reference<T>) -> PositionOutput<T> {
        let g = &self.gains;
        let vehicle = &g.vehicle;
        let mut flags = Flags::NONE;
        let err = ErrorState::new(state, reference);
        let (lyapunov_z, lyapunov_p) = err.lyapunov(g);

        // Altitude (11)-(21).
        let c = guarded_tilt_cosine(state, &g.limits, &mut flags);
        let t1 = c / vehicle.mass;
        let v1 = -(g.k_z * err.chi_z)[0] / t1;
        let mut gravity = vehicle.gravity;
        if g.acceleration_feedforward {
            gravity += reference.acceleration.z;
        }
        let u1_law = v1 + gravity * vehicle.mass / c;
        let inverted = state.attitude.x.cos() * state.attitude.y.cos() <= T::zero();
        let u1 = if inverted { g.limits.min_thrust } else { clamp_thrust(u1_law, &g.limits, &mut flags) };

        // Position (30)-(41).
        let mut u1_tilde = t1 * u1;
        if u1_tilde < g.limits.min_vertical_accel {
            flags.insert(Flags::THRUST_GUARD);
            u1_tilde = g.limits.min_vertical_accel;
        }
        let mut accel = -(g.k_p * err.chi_p);
        if g.acceleration_feedforward {
            accel.x += reference.acceleration.x;
            accel.y += reference.acceleration.y;
        }
        let (sin_psi, cos_psi) = state.attitude.z.sin_cos();
        let u_p = t2_inverse_apply(u1_tilde, sin_psi, cos_psi, &accel);
        let (roll_ref, pitch_ref) = reference_angles(&u_p);

        PositionOutput {
            thrust: u1,
            roll_ref,
            pitch_ref,
            chi_z: err.chi_z,
            chi_p: err.chi_p,
            lyapunov_z,
            lyapunov_p,
            v1,
            u_p,
            gamma_alt: t1 * t1 * g.gamma_z,
            gamma_pos: g.gamma_p * u1_tilde * u1_tilde,
            flags,
        }
    }

    fn vehicle(&self) -> &Vehicle<T> {
        &self.gains.vehicle
    }

    fn limits(&self) -> &Limits<T> {
        &self.gains.limits
    }
}
