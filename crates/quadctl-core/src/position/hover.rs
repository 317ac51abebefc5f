//! The hover linearisation shared by the LQR and PD baselines: a commanded acceleration is turned
//! into thrust and reference angles with small-angle formulas, without the inverse optimal law's
//! exact inversion (`1/(cos phi cos theta)`, `T2^-1`, `atan`).

use super::law::PositionOutput;
use crate::attitude::AttitudeTrig;
use crate::chi::ErrorState;
use crate::design::{Design, Gains};
use crate::flags::Flags;
use crate::guard::{clamp_thrust, clamp_tilt, guarded_tilt_cosine};
use crate::real::Real;
use nalgebra::{Vector2, Vector3};

/// Linearised (5) about hover with yaw `psi`:
///
/// ```text
/// [xddot; yddot] = g M(psi) [theta; phi],  M = [cos psi, sin psi; sin psi, -cos psi]
/// zddot          = (u1 - m g) / m
/// => theta_d = (cos psi a_x + sin psi a_y) / g,  phi_d = (sin psi a_x - cos psi a_y) / g,
///    u1 = m (g + a_z)
/// ```
///
/// `accel` is the commanded acceleration (already including any feed-forward). Fills the
/// diagnostics a position law returns, with the Lyapunov values of the inverse optimal design
/// `gains` so that the three laws' `V` are comparable; `v1` is reported as `u1 - m g` and `u_p` as
/// `(tan theta_d, sec theta_d tan phi_d)` of (42).
///
/// With `tilt_compensation` the thrust is divided by the guarded `cos(phi) cos(theta)`, as the
/// inverse optimal law's (21) does (cut to `min_thrust` past 90 deg of tilt), so the vertical
/// acceleration survives a tilt; without it the thrust is the hover linearisation's.
pub(crate) fn hover_output<T: Real>(
    design: &Design<T>,
    gains: &Gains<T>,
    err: &ErrorState<T>,
    trig: &AttitudeTrig<T>,
    accel: Vector3<T>,
    tilt_compensation: bool,
) -> PositionOutput<T> {
    let vehicle = &design.vehicle;
    let mut flags = Flags::NONE;
    let (sin_psi, cos_psi) = (trig.sin_yaw, trig.cos_yaw);
    let inv_g = T::one() / vehicle.gravity;
    // The angles the law asks for; the cascade applies the tilt limit to them.
    let pitch_ref = (cos_psi * accel.x + sin_psi * accel.y) * inv_g;
    let roll_ref = (sin_psi * accel.x - cos_psi * accel.y) * inv_g;
    let mut thrust = vehicle.mass * (vehicle.gravity + accel.z);
    if tilt_compensation {
        let (raw, c) = guarded_tilt_cosine(trig, &design.limits, &mut flags);
        thrust = if raw <= T::zero() {
            design.limits.actuator.min_thrust
        } else {
            thrust / c
        };
    }
    let thrust = clamp_thrust(thrust, &design.limits, &mut flags);
    // u_p of (42) at the angles the cascade will command: within the tilt limit (the clamp
    // here only evaluates the diagnostic; its flag is the cascade's), |angle| <= max_tilt <
    // pi/2, so tan and sec are finite.
    let max = design.limits.actuator.max_tilt;
    let mut evaluated_only = Flags::NONE;
    let pitch = clamp_tilt(pitch_ref, max, &mut evaluated_only);
    let roll = clamp_tilt(roll_ref, max, &mut evaluated_only);
    let u_p = Vector2::new(pitch.tan(), roll.tan() / pitch.cos());
    let c = vehicle.mass.recip();
    PositionOutput {
        thrust,
        roll_ref,
        pitch_ref,
        v1: thrust - vehicle.hover_thrust(),
        u_p,
        gamma_alt: c * c * gains.gamma_z,
        gamma_pos: gains.gamma_p * vehicle.gravity * vehicle.gravity,
        flags,
        ..PositionOutput::with_errors(err, gains)
    }
}

/// The [`PositionLaw`](super::PositionLaw) of a baseline on the hover linearisation: `$law<T>`
/// has the fields `design: Design<T>` and `gains: Gains<T>` and the inherent methods
/// `feedback(&self, err: &ErrorState<T>) -> Vector3<T>` (the commanded acceleration before
/// feed-forward) and `is_tilt_compensated(&self) -> bool`. The error state, the feed-forward and
/// [`hover_output`] are the same for every such law, so they are written once, here.
macro_rules! impl_hover_law {
    ($law:ident) => {
        impl<T: $crate::real::Real> $crate::position::PositionLaw<T> for $law<T> {
            /// The baselines have no integral action (as in the paper's comparison): `_integral`
            /// is ignored.
            fn evaluate(
                &self,
                state: &$crate::state::State<T>,
                trig: &$crate::attitude::AttitudeTrig<T>,
                reference: &$crate::state::Reference<T>,
                _integral: &nalgebra::Vector3<T>,
            ) -> $crate::position::PositionOutput<T> {
                let err =
                    $crate::chi::ErrorState::new(state, reference, &nalgebra::Vector3::zeros());
                let accel = self.feedback(&err)
                    + $crate::position::law::feedforward(
                        self.design.acceleration_feedforward,
                        reference,
                    )
                    .unwrap_or_else(nalgebra::Vector3::zeros);
                $crate::position::hover::hover_output(
                    &self.design,
                    &self.gains,
                    &err,
                    trig,
                    accel,
                    self.is_tilt_compensated(),
                )
            }
            fn vehicle(&self) -> &$crate::vehicle::Vehicle<T> {
                &self.design.vehicle
            }
            fn limits(&self) -> &$crate::limits::Limits<T> {
                &self.design.limits
            }
        }
    };
}
pub(crate) use impl_hover_law;
