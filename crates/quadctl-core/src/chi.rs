//! The error states `chi_z` (14) and `chi_p` (36), with the integrals of the position errors when
//! the design has integral action, and their Lyapunov values, shared by every position law so
//! that diagnostics are comparable.

use crate::design::Gains;
use crate::real::Real;
use crate::state::{Reference, State};
use nalgebra::{SVector, Vector2, Vector3, Vector4};

/// The paper's error states at one tick, and the position-error integrals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorState<T> {
    /// `chi_z = [x5 - z_d, x6 - zdot_d]` (14).
    pub chi_z: Vector2<T>,
    /// `chi_p = [P - P_d; V - V_d]` (36), ordered `[x, y, xdot, ydot]` errors.
    pub chi_p: Vector4<T>,
    /// `(int e_x, int e_y, int e_z)` [m s]: zero without integral action.
    pub integral: Vector3<T>,
}

impl<T: Real> ErrorState<T> {
    /// ```text
    /// chi_z = [ Z - z_d ; Zdot - zdot_d ]                       (14)
    /// chi_p = [ X - x_d ; Y - y_d ; Xdot - xdot_d ; Ydot - ydot_d ] (36)
    /// ```
    ///
    /// `integral` is the controller's `(int e_x, int e_y, int e_z)` (zero for the paper's law).
    #[inline]
    pub fn new(state: &State<T>, reference: &Reference<T>, integral: &Vector3<T>) -> Self {
        let e = state.position - reference.position;
        let ev = state.velocity - reference.velocity;
        Self {
            chi_z: Vector2::new(e.z, ev.z),
            chi_p: Vector4::new(e.x, e.y, ev.x, ev.y),
            integral: *integral,
        }
    }

    /// The augmented altitude state `[int e_z, e_z, de_z]`.
    #[inline]
    pub fn chi_z_augmented(&self) -> Vector3<T> {
        Vector3::new(self.integral.z, self.chi_z.x, self.chi_z.y)
    }

    /// The augmented horizontal state `[int e_x, int e_y, e_x, e_y, de_x, de_y]`.
    #[inline]
    pub fn chi_p_augmented(&self) -> SVector<T, 6> {
        let p = &self.chi_p;
        SVector::<T, 6>::from([self.integral.x, self.integral.y, p.x, p.y, p.z, p.w])
    }

    /// `(V_z, V_p) = (chi_z^T P_z chi_z, chi_p^T P_p chi_p)` over the (augmented) states, the
    /// Lyapunov functions of Theorems 1 and 2.
    #[inline]
    pub fn lyapunov(&self, gains: &Gains<T>) -> (T, T) {
        if !gains.integral {
            // The integral rows and columns are zero: the paper's 2x2 and 4x4 forms, at their
            // cost (this runs every tick).
            let pz = gains.p_z.fixed_view::<2, 2>(1, 1);
            let pp = gains.p_p.fixed_view::<4, 4>(2, 2);
            return (
                self.chi_z.dot(&(pz * self.chi_z)),
                self.chi_p.dot(&(pp * self.chi_p)),
            );
        }
        let z = self.chi_z_augmented();
        let p = self.chi_p_augmented();
        (z.dot(&(gains.p_z * z)), p.dot(&(gains.p_p * p)))
    }
}
