//! The interface every position (outer-loop) law implements, its output, and the one place
//! where the reference acceleration is fed forward.

use crate::attitude::AttitudeTrig;
use crate::chi::ErrorState;
use crate::design::Gains;
use crate::flags::Flags;
use crate::limits::Limits;
use crate::real::Real;
use crate::state::{Reference, State};
use crate::vehicle::Vehicle;
use nalgebra::{Vector2, Vector3, Vector4};

/// An outer-loop law: from the measured state and the reference to thrust and reference
/// roll/pitch. It cannot fail; guards raise flags in the output instead.
pub trait PositionLaw<T: Real> {
    /// One evaluation. Inputs are finite and within [`Limits`] (the cascade guarantees it).
    /// `trig` is the attitude's trigonometry (`cos(phi) cos(theta)`, `sin/cos(psi)`), consistent
    /// with `state.attitude`: computed from the Euler angles ([`AttitudeTrig::from_euler`]) or
    /// read off an estimator's rotation ([`crate::EstimatedState`]). `integral` is
    /// `(int e_x, int e_y, int e_z)` [m s] from the cascade's integrator; laws without integral
    /// action ignore it.
    fn evaluate(
        &self,
        state: &State<T>,
        trig: &AttitudeTrig<T>,
        reference: &Reference<T>,
        integral: &Vector3<T>,
    ) -> PositionOutput<T>;
    /// [`PositionLaw::evaluate`] with the trigonometry computed from `state`'s Euler angles.
    #[inline]
    fn update(
        &self,
        state: &State<T>,
        reference: &Reference<T>,
        integral: &Vector3<T>,
    ) -> PositionOutput<T> {
        self.evaluate(
            state,
            &AttitudeTrig::from_euler(&state.attitude),
            reference,
            integral,
        )
    }
    /// Bounds on `|int e|` per axis [m s] if the law has integral action, else `None` (the
    /// cascade then does not integrate).
    fn integral_limit(&self) -> Option<Vector3<T>> {
        None
    }
    /// The vehicle the law was designed for.
    fn vehicle(&self) -> &Vehicle<T>;
    /// The limits the law enforces.
    fn limits(&self) -> &Limits<T>;
}

/// The outer (position) loop's output: what any position law hands the attitude loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionOutput<T> {
    /// Collective thrust `u1` [N], (21) for the inverse optimal law.
    pub thrust: T,
    /// Reference roll `phi_d` [rad], (44): the law's request, before the cascade's tilt limit
    /// (for every law; the limited angle is [`crate::Diagnostics::attitude_ref`]).
    pub roll_ref: T,
    /// Reference pitch `theta_d` [rad], (43), before the tilt limit like `roll_ref`.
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

impl<T: Real> PositionOutput<T> {
    /// What every law reports the same way: the error states of `err` and their Lyapunov values
    /// under `gains` (Theorems 1 and 2, so that the laws' `V` are comparable); the rest zero, no
    /// flags, for the law to fill in.
    #[inline(always)]
    pub(crate) fn with_errors(err: &ErrorState<T>, gains: &Gains<T>) -> Self {
        let (lyapunov_z, lyapunov_p) = err.lyapunov(gains);
        Self {
            thrust: T::zero(),
            roll_ref: T::zero(),
            pitch_ref: T::zero(),
            chi_z: err.chi_z,
            chi_p: err.chi_p,
            lyapunov_z,
            lyapunov_p,
            v1: T::zero(),
            u_p: Vector2::zeros(),
            gamma_alt: T::zero(),
            gamma_pos: T::zero(),
            integral: Vector3::zeros(),
            flags: Flags::NONE,
        }
    }
}

/// The reference acceleration to feed forward (extension; the design's
/// `acceleration_feedforward`), or `None` when the design has it off: the one place that decides
/// it for every law. The inverse optimal law adds it to `u1` (vertical, over the tilt cosine) and
/// to the commanded horizontal acceleration; the hover laws to their commanded acceleration.
#[inline]
pub(crate) fn feedforward<T: Real>(enabled: bool, reference: &Reference<T>) -> Option<Vector3<T>> {
    enabled.then_some(reference.acceleration)
}
