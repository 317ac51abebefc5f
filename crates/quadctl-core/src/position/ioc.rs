//! The inverse optimal position law of the paper, Section 3: altitude (11)-(21), position
//! (30)-(41) with the `T2` inverse, and the reference roll and pitch (43)-(44).

use super::law::{PositionLaw, PositionOutput, feedforward};
use crate::attitude::AttitudeTrig;
use crate::chi::ErrorState;
use crate::design::{Design, Gains};
use crate::flags::Flags;
use crate::guard::{clamp_thrust, guarded_tilt_cosine};
use crate::limits::Limits;
use crate::real::Real;
use crate::state::{Reference, State};
use crate::vehicle::Vehicle;
use nalgebra::{Vector2, Vector3};

/// The inverse optimal position controller (Theorems 1 and 2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InverseOptimal<T> {
    design: Design<T>,
    gains: Gains<T>,
}

impl<T: Real> InverseOptimal<T> {
    /// Designs the law: [`Design::build`], once.
    pub fn new(design: &Design<T>) -> Result<Self, crate::DesignError> {
        Ok(Self::from_parts(design, design.build()?))
    }

    /// Wraps `gains` already built from `design` (no second solve).
    pub fn from_parts(design: &Design<T>, gains: Gains<T>) -> Self {
        Self {
            design: *design,
            gains,
        }
    }

    /// The design (vehicle, limits, weights, switches).
    pub fn design(&self) -> &Design<T> {
        &self.design
    }

    /// The paper's controller (Table 1, `Q = I`).
    pub fn paper() -> Result<Self, crate::DesignError> {
        Self::new(&Design::paper())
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
pub fn t2_inverse_apply<T: Real>(
    u1_tilde: T,
    sin_psi: T,
    cos_psi: T,
    a: &Vector2<T>,
) -> Vector2<T> {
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
/// Returns `(phi_d, theta_d)` = (roll, pitch), Section 2's names (Section 3.2 swaps them). The
/// two `atan` are the crate's own ([`Real::tick_atan`]: within 1 ulp of libm's in `f64`).
#[inline]
pub fn reference_angles<T: Real>(u_p: &Vector2<T>) -> (T, T) {
    let theta_d = u_p.x.tick_atan();
    let cos_theta_d = T::one() / (T::one() + u_p.x * u_p.x).sqrt();
    let phi_d = (u_p.y * cos_theta_d).tick_atan();
    (phi_d, theta_d)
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
    /// Guards: `cos(phi) cos(theta)` is kept >= `limits.guards.min_tilt_cosine` (Assumption 2, `T1`
    /// invertible); past 90 deg of tilt the thrust is cut to `min_thrust`; `u1` is clamped to the
    /// thrust range; `u1~` is kept >= `limits.guards.min_vertical_accel` (`T2` invertible).
    fn evaluate(
        &self,
        state: &State<T>,
        trig: &AttitudeTrig<T>,
        reference: &Reference<T>,
        integral: &Vector3<T>,
    ) -> PositionOutput<T> {
        let g = &self.gains;
        let d = &self.design;
        let vehicle = &d.vehicle;
        let mut flags = Flags::NONE;
        let err = ErrorState::new(state, reference, integral);

        // Altitude (11)-(21).
        let (raw_c, c) = guarded_tilt_cosine(trig, &d.limits, &mut flags);
        let t1 = c / vehicle.mass;
        // Without integral action the integral columns of the gains are zero: use the paper's
        // 1x2 and 2x4 gains directly (the paper's arithmetic, and fewer operations per tick).
        let (kz_chi, kp_chi) = if g.integral {
            (
                (g.k_z * err.chi_z_augmented())[0],
                g.k_p * err.chi_p_augmented(),
            )
        } else {
            (
                (g.k_z.fixed_columns::<2>(1) * err.chi_z)[0],
                g.k_p.fixed_columns::<4>(2) * err.chi_p,
            )
        };
        let v1 = -kz_chi / t1;
        let feedforward = feedforward(d.acceleration_feedforward, reference);
        let mut gravity = vehicle.gravity;
        if let Some(a) = feedforward {
            gravity += a.z;
        }
        let u1_law = v1 + gravity * vehicle.mass / c;
        let u1 = if raw_c <= T::zero() {
            d.limits.actuator.min_thrust
        } else {
            clamp_thrust(u1_law, &d.limits, &mut flags)
        };

        // Position (30)-(41).
        let mut accel = -kp_chi;
        if let Some(a) = feedforward {
            accel.x += a.x;
            accel.y += a.y;
        }
        let mut u1_tilde = t1 * u1;
        if u1_law > d.limits.actuator.max_thrust && raw_c > T::zero() {
            // Thrust limit (not in the paper): altitude first. Keep the vertical specific force
            // the altitude law asked for, up to what the limit allows, and shorten the
            // horizontal acceleration to the rest of the thrust vector, so that the reference
            // tilt is one the limited thrust can hold: m |(a_h, u1~)| <= max_thrust. Using
            // `T1 u1` of the clamped thrust instead would tilt the vehicle further the harder
            // the limit binds, and it would sink.
            let total = d.limits.actuator.max_thrust / vehicle.mass;
            let vertical = (t1 * u1_law).min(total);
            let room = (total * total - vertical * vertical).max(T::zero()).sqrt();
            let norm = accel.norm();
            if norm > room {
                accel *= room / norm;
            }
            u1_tilde = vertical;
        }
        if u1_tilde < d.limits.guards.min_vertical_accel {
            flags.insert(Flags::THRUST_GUARD);
            u1_tilde = d.limits.guards.min_vertical_accel;
        }
        let u_p = t2_inverse_apply(u1_tilde, trig.sin_yaw, trig.cos_yaw, &accel);
        let (roll_ref, pitch_ref) = reference_angles(&u_p);

        PositionOutput {
            thrust: u1,
            roll_ref,
            pitch_ref,
            v1,
            u_p,
            gamma_alt: t1 * t1 * g.gamma_z,
            gamma_pos: g.gamma_p * u1_tilde * u1_tilde,
            integral: err.integral,
            flags,
            ..PositionOutput::with_errors(&err, g)
        }
    }

    fn vehicle(&self) -> &Vehicle<T> {
        &self.design.vehicle
    }

    fn integral_limit(&self) -> Option<Vector3<T>> {
        self.gains.integral.then_some(self.gains.integral_limit)
    }

    fn limits(&self) -> &Limits<T> {
        &self.design.limits
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::Design;
    use nalgebra::Vector3;

    /// Round-off allowance for a handful of f64 operations.
    const TOL_F64: f64 = 1e-12;

    #[test]
    fn t2_times_its_inverse_is_identity() {
        for &psi in &[0.0, 0.3, -1.2, 2.9, core::f64::consts::PI] {
            for &u1t in &[0.98, 9.806, 25.0] {
                let (s, c) = f64::sin_cos(psi);
                for a in [
                    Vector2::new(1.0, 0.0),
                    Vector2::new(0.0, 1.0),
                    Vector2::new(-3.0, 7.5),
                ] {
                    let back = t2_apply(u1t, s, c, &t2_inverse_apply(u1t, s, c, &a));
                    assert!(
                        (back - a).amax() < TOL_F64 * 10.0,
                        "psi={psi} u1~={u1t}: {back} != {a}"
                    );
                    let fwd = t2_inverse_apply(u1t, s, c, &t2_apply(u1t, s, c, &a));
                    assert!((fwd - a).amax() < TOL_F64 * 10.0);
                }
            }
        }
    }

    /// Lemma 1: T2 Gamma_p^-1 T2^T = gamma_p^-1 I.
    #[test]
    fn lemma_1_holds() {
        let gamma_p = 0.001;
        for &psi in &[0.0, 0.7, -2.0] {
            for &u1t in &[1.0, 9.806, 30.0] {
                let (s, c) = f64::sin_cos(psi);
                let t2 = nalgebra::Matrix2::new(c, s, s, -c) * u1t;
                let lhs = t2 * (t2.transpose() / (gamma_p * u1t * u1t));
                let rhs = nalgebra::Matrix2::identity() / gamma_p;
                assert!((lhs - rhs).amax() < TOL_F64 * rhs.amax());
            }
        }
    }

    /// Under Assumption 3 (attitude = reference), the angles (43)-(44) put into u_x, u_y of (33)
    /// give back the commanded horizontal acceleration: (u1/m) [u_x, u_y] = a.
    #[test]
    fn reference_angles_round_trip_through_33() {
        let m = 1.3;
        for &psi in &[0.0, 0.4, -1.0, 3.0] {
            for a in [
                Vector2::new(2.0, -1.0),
                Vector2::new(-15.0, 8.0),
                Vector2::new(0.0, 0.0),
            ] {
                let u1_tilde = 11.0; // vertical specific force, (30)
                let (s, c) = f64::sin_cos(psi);
                let u_p = t2_inverse_apply(u1_tilde, s, c, &a);
                let (phi, theta) = reference_angles(&u_p);
                let u1 = u1_tilde * m / (phi.cos() * theta.cos());
                let ux = phi.cos() * theta.sin() * psi.cos() + phi.sin() * psi.sin();
                let uy = phi.cos() * theta.sin() * psi.sin() - phi.sin() * psi.cos();
                let got = Vector2::new(ux, uy) * (u1 / m);
                assert!((got - a).amax() < 1e-10, "psi={psi}: {got} != {a}");
                // and the vertical specific force is the one the law assumed
                assert!((phi.cos() * theta.cos() * u1 / m - u1_tilde).abs() < 1e-10);
            }
        }
    }

    #[test]
    fn hover_at_setpoint_is_m_g() {
        let law = InverseOptimal::<f64>::paper().unwrap();
        let target = Vector3::new(1.0, -2.0, 3.0);
        let out = law.update(
            &State::at_rest(target),
            &Reference::setpoint(target),
            &Vector3::zeros(),
        );
        assert!((out.thrust - 9.806).abs() < TOL_F64);
        assert_eq!((out.roll_ref, out.pitch_ref), (0.0, 0.0));
        assert_eq!((out.lyapunov_z, out.lyapunov_p), (0.0, 0.0));
        assert!(out.flags.is_empty());
    }

    /// (21): u1 = v1 + g m / (cos phi cos theta), and v1 = -gamma_alt^-1 B_z^T P_z chi_z (17)-(19)
    /// written out with the matrices, not the precomputed gain.
    #[test]
    fn altitude_law_matches_equations_17_to_21() {
        let law = InverseOptimal::<f64>::paper().unwrap();
        let g = law.gains();
        let mut state = State::at_rest(Vector3::new(0.0, 0.0, 0.2));
        state.velocity.z = -0.1;
        state.attitude = Vector3::new(0.1, -0.2, 0.3);
        let out = law.update(
            &state,
            &Reference::setpoint(Vector3::new(0.0, 0.0, 1.0)),
            &Vector3::zeros(),
        );
        let (phi, theta) = (0.1f64, -0.2f64);
        let t1 = phi.cos() * theta.cos() / 1.0;
        let gamma_alt = t1 * t1 * 0.03;
        let chi = Vector2::new(-0.8, -0.1);
        let b_z = Vector2::new(0.0, t1);
        let p_z = g.p_z.fixed_view::<2, 2>(1, 1);
        let v1 = -(b_z.transpose() * p_z * chi)[0] / gamma_alt;
        assert!((out.v1 - v1).abs() < TOL_F64 * 100.0);
        assert!((out.thrust - (v1 + 9.806 / (phi.cos() * theta.cos()))).abs() < TOL_F64 * 100.0);
        assert!((out.gamma_alt - gamma_alt).abs() < TOL_F64);
    }

    /// (39)-(41) with the matrices: u_p = -Gamma_p^-1 B_p^T P_p chi_p, B_p = [0; T2].
    #[test]
    fn position_law_matches_equations_39_to_41() {
        let law = InverseOptimal::<f64>::paper().unwrap();
        let g = law.gains();
        let mut state = State::at_rest(Vector3::new(0.3, -0.4, 1.0));
        state.velocity = Vector3::new(0.1, 0.2, 0.0);
        state.attitude = Vector3::new(0.05, 0.1, 0.7);
        let out = law.update(
            &state,
            &Reference::setpoint(Vector3::new(0.0, 0.0, 1.0)),
            &Vector3::zeros(),
        );
        let psi = 0.7f64;
        let u1_tilde = (0.05f64).cos() * (0.1f64).cos() * out.thrust;
        let t2 = nalgebra::Matrix2::new(psi.cos(), psi.sin(), psi.sin(), -psi.cos()) * u1_tilde;
        let mut b_p = nalgebra::SMatrix::<f64, 4, 2>::zeros();
        b_p.fixed_view_mut::<2, 2>(2, 0).copy_from(&t2);
        let gamma = 0.001 * u1_tilde * u1_tilde;
        let chi = nalgebra::Vector4::new(0.3, -0.4, 0.1, 0.2);
        let p_p = g.p_p.fixed_view::<4, 4>(2, 2);
        let u_p = -(b_p.transpose() * p_p * chi) / gamma;
        assert!(
            (out.u_p - u_p).amax() < 1e-9 * u_p.amax(),
            "{} vs {}",
            out.u_p,
            u_p
        );
    }

    #[test]
    fn guards_keep_t1_and_t2_invertible() {
        let law = InverseOptimal::<f32>::paper().unwrap();
        let mut state = State::at_rest(Vector3::zeros());
        state.attitude = Vector3::new(1.56, 0.0, 0.0); // 89.4 deg of roll
        let out = law.update(
            &state,
            &Reference::setpoint(Vector3::new(0.0, 0.0, 1.0)),
            &Vector3::zeros(),
        );
        assert!(out.flags.contains(Flags::TILT_GUARD));
        assert!(out.thrust.is_finite() && out.u_p.iter().all(|x| x.is_finite()));
        // Far above the target with zero thrust demand: u1~ floors.
        let high = State::at_rest(Vector3::new(0.0, 0.0, 500.0));
        let out = law.update(
            &high,
            &Reference::setpoint(Vector3::new(1.0, 0.0, 0.0)),
            &Vector3::zeros(),
        );
        assert!(
            out.flags
                .contains(Flags::THRUST_GUARD | Flags::THRUST_LIMIT)
        );
        assert_eq!(out.thrust, 0.0);
        assert!(out.roll_ref.is_finite() && out.pitch_ref.is_finite());
        // Upside down: thrust cut.
        state.attitude = Vector3::new(3.0, 0.0, 0.0);
        let out = law.update(
            &state,
            &Reference::setpoint(Vector3::new(0.0, 0.0, 1.0)),
            &Vector3::zeros(),
        );
        assert_eq!(out.thrust, 0.0);
    }

    #[test]
    fn feedforward_is_off_by_default_and_adds_the_reference_acceleration() {
        let mut reference = Reference::setpoint(Vector3::zeros());
        reference.acceleration = Vector3::new(1.0, -2.0, 0.5);
        let state = State::at_rest(Vector3::zeros());
        let off =
            InverseOptimal::<f64>::paper()
                .unwrap()
                .update(&state, &reference, &Vector3::zeros());
        assert!((off.thrust - 9.806).abs() < TOL_F64);
        let mut design = Design::paper();
        design.acceleration_feedforward = true;
        let on =
            InverseOptimal::new(&design)
                .unwrap()
                .update(&state, &reference, &Vector3::zeros());
        assert!((on.thrust - 1.0 * (9.806 + 0.5)).abs() < TOL_F64 * 10.0);
        let u1_tilde = on.thrust; // level: T1 = 1/m = 1
        let a = t2_apply(u1_tilde, 0.0, 1.0, &on.u_p);
        assert!((a - Vector2::new(1.0, -2.0)).amax() < 1e-10);
    }
}
