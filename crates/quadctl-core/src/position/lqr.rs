//! Baseline 1 of the paper's comparison (Figures 11-15): LQR on the hover linearisation.
//!
//! The paper describes it in one sentence ("LQR control that is a typical optimal control").
//! Choice made here: the translational dynamics linearised about hover are three double
//! integrators in the commanded acceleration `a`, and the LQR minimises
//!
//! ```text
//! J = int ( x^T Q x + a^T R a ) dt,  x = [e_x, e_y, e_z, ev_x, ev_y, ev_z]
//! Q = Q_p and Q_z of the inverse optimal design, interleaved;  R = diag(gamma_p, gamma_p, gamma_z)
//! ```
//!
//! These are exactly the inverse optimal costs (10), (25), (48) evaluated at hover (`u1~ = g`,
//! `T1 = 1/m`), so at hover both laws command the same acceleration; they differ only in how the
//! acceleration becomes thrust and attitude: LQR uses the small-angle map of `position::hover`,
//! the inverse optimal law the exact inversion. The 6x3 CARE is solved by the same solver.

use super::hover::impl_hover_law;
use crate::chi::ErrorState;
use crate::design::{Design, Gains};
use crate::error::DesignError;
use crate::real::Real;
use crate::riccati::lqr;
use nalgebra::{Matrix3, SMatrix, Vector3, Vector6};

/// Index of `chi_p`'s entries `[e_x, e_y, ev_x, ev_y]` and `chi_z`'s `[e_z, ev_z]` in the LQR
/// state `[e_x, e_y, e_z, ev_x, ev_y, ev_z]`.
const P_INDEX: [usize; 4] = [0, 1, 3, 4];
const Z_INDEX: [usize; 2] = [2, 5];

/// LQR position law on the hover linearisation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LqrPosition<T> {
    design: Design<T>,
    gains: Gains<T>,
    /// LQR gain `K` (3x6): `a = -K x`.
    k: SMatrix<T, 3, 6>,
    /// Divide the thrust by `cos(phi) cos(theta)` (not in the paper's comparison; see
    /// [`LqrPosition::tilt_compensated`]).
    tilt_compensation: bool,
}

impl<T: Real> LqrPosition<T> {
    /// Designs the LQR from the same weights as the inverse optimal `design` (whose gains give
    /// the comparable Lyapunov diagnostics; built once here).
    pub fn new(design: &Design<T>) -> Result<Self, DesignError> {
        Self::from_parts(design, design.build()?)
    }

    /// The LQR for `design`, whose inverse optimal `gains` are already built (no second solve).
    #[allow(non_snake_case)]
    pub fn from_parts(design: &Design<T>, gains: Gains<T>) -> Result<Self, DesignError> {
        let mut A = SMatrix::<T, 6, 6>::zeros();
        let mut B = SMatrix::<T, 6, 3>::zeros();
        for i in 0..3 {
            A[(i, i + 3)] = T::one();
            B[(i + 3, i)] = T::one();
        }
        let mut Q = SMatrix::<T, 6, 6>::zeros();
        for (i, &a) in P_INDEX.iter().enumerate() {
            for (j, &b) in P_INDEX.iter().enumerate() {
                Q[(a, b)] = design.q_p[(i, j)];
            }
        }
        for (i, &a) in Z_INDEX.iter().enumerate() {
            for (j, &b) in Z_INDEX.iter().enumerate() {
                Q[(a, b)] = design.q_z[(i, j)];
            }
        }
        let R = Matrix3::from_diagonal(&nalgebra::Vector3::new(
            design.gamma_p,
            design.gamma_p,
            design.gamma_z,
        ));
        let k = lqr(&A, &B, &Q, &R)
            .map_err(|error| DesignError::Riccati {
                equation: "LQR hover (6x3)",
                error,
            })?
            .k;
        Ok(Self {
            design: *design,
            gains,
            k,
            tilt_compensation: false,
        })
    }

    /// The same LQR with its thrust divided by `cos(phi) cos(theta)`, the one ingredient of the
    /// inverse optimal law's (21) the hover linearisation lacks. Not one of the paper's laws: it
    /// shows how much of the inverse optimal law's advantage on the circle (Figures 11-15) comes
    /// from that compensation, which keeps the lift of a tilted vehicle.
    pub fn tilt_compensated(design: &Design<T>) -> Result<Self, DesignError> {
        Ok(Self::new(design)?.with_tilt_compensation())
    }

    /// This LQR with its thrust tilt-compensated (see [`LqrPosition::tilt_compensated`]).
    pub fn with_tilt_compensation(self) -> Self {
        Self {
            tilt_compensation: true,
            ..self
        }
    }

    /// Whether the thrust is tilt-compensated.
    pub fn is_tilt_compensated(&self) -> bool {
        self.tilt_compensation
    }

    /// The paper's weights.
    pub fn paper() -> Result<Self, DesignError> {
        Self::new(&Design::paper())
    }

    /// The LQR gain `K` (3x6) over `[e_x, e_y, e_z, ev_x, ev_y, ev_z]`.
    pub fn gain(&self) -> &SMatrix<T, 3, 6> {
        &self.k
    }

    /// The commanded acceleration `a = -K x` (before feed-forward) with the LQR state
    /// `x = [e_x, e_y, e_z, ev_x, ev_y, ev_z]`.
    fn feedback(&self, err: &ErrorState<T>) -> Vector3<T> {
        let x = Vector6::new(
            err.chi_p[0],
            err.chi_p[1],
            err.chi_z[0],
            err.chi_p[2],
            err.chi_p[3],
            err.chi_z[1],
        );
        -(self.k * x)
    }
}

impl_hover_law!(LqrPosition);
