//! The error states `chi_z` (14) and `chi_p` (36) and their Lyapunov values, shared by every
//! position law so that diagnostics are comparable.

use crate::design::Gains;
use crate::real::Real;
use crate::state::{Reference, State};
use nalgebra::{Vector2, Vector4};

/// The paper's error states at one tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorState<T> {
    /// `chi_z = [x5 - z_d, x6 - zdot_d]` (14).
    pub chi_z: Vector2<T>,
    /// `chi_p = [P - P_d; V - V_d]` (36), ordered `[x, y, xdot, ydot]` errors.
    pub chi_p: Vector4<T>,
}

impl<T: Real> ErrorState<T> {
    /// ```text
    /// chi_z = [ Z - z_d ; Zdot - zdot_d ]                       (14)
    /// chi_p = [ X - x_d ; Y - y_d ; Xdot - xdot_d ; Ydot - ydot_d ] (36)
    /// ```
    #[inline]
    pub fn new(state: &State<T>, reference: &Reference<T>) -> Self {
        let e = state.position - reference.position;
        let ev = state.velocity - reference.velocity;
        Self {
            chi_z: Vector2::new(e.z, ev.z),
            chi_p: Vector4::new(e.x, e.y, ev.x, ev.y),
        }
    }

    /// `(V_z, V_p) = (chi_z^T P_z chi_z, chi_p^T P_p chi_p)`, the Lyapunov functions of
    /// Theorems 1 and 2.
    #[inline]
    pub fn lyapunov(&self, gains: &Gains<T>) -> (T, T) {
        (
            self.chi_z.dot(&(gains.p_z * self.chi_z)),
            self.chi_p.dot(&(gains.p_p * self.chi_p)),
        )
    }
}
