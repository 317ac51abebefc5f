//! Error types of the offline design step. The per-tick laws never fail: they flag instead
//! (see [`crate::Flags`]).

use core::fmt;

/// Why the continuous algebraic Riccati equation (CARE)
/// `A^T P + P A - P B R^-1 B^T P + Q = 0` has no stabilizing solution the solver can return.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RiccatiError {
    /// An entry of `A`, `B`, `Q` or `R` is NaN or infinite.
    NonFinite,
    /// `Q` is not symmetric.
    QNotSymmetric,
    /// `Q` is not positive semidefinite.
    QNotPositiveSemidefinite,
    /// `R` is not symmetric positive definite.
    RNotPositiveDefinite,
    /// `(A, B)` is not stabilizable: some mode in the closed right half-plane cannot be moved
    /// by the input. Returned only when shown by a PBH test (the part of `A` the input cannot
    /// reach has an eigenvalue there, within rounding).
    Unstabilizable,
    /// `(A, Q)` is not detectable: some mode in the closed right half-plane is invisible in the
    /// cost. Returned only when shown by a PBH test, as for [`Self::Unstabilizable`].
    Undetectable,
    /// The iteration found no solution that passes the residual tests although the problem
    /// is stabilizable and detectable: the problem is beyond the method's reach (closed-loop
    /// eigenvalues spread too far apart for one Cayley shift, a solution too ill-conditioned
    /// for the float type).
    NoConvergence,
    /// The iteration converged, but the closed loop `A - B K` could not be certified Hurwitz,
    /// or `P` or `K` is not representable in the float type (an entry overflows, or the
    /// largest one falls below the normal range).
    NotStabilizing,
}

impl fmt::Display for RiccatiError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = match self {
            Self::NonFinite => "an entry of A, B, Q or R is NaN or infinite",
            Self::QNotSymmetric => "Q must be symmetric",
            Self::QNotPositiveSemidefinite => "Q must be positive semidefinite",
            Self::RNotPositiveDefinite => "R must be symmetric positive definite",
            Self::Unstabilizable => "(A, B) is not stabilizable",
            Self::Undetectable => "(A, Q) is not detectable",
            Self::NoConvergence => "the Riccati iteration did not converge",
            Self::NotStabilizing => "the Riccati solution does not stabilize A - B K",
        };
        f.write_str(s)
    }
}

impl core::error::Error for RiccatiError {}

/// Why a controller design was rejected.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DesignError {
    /// A parameter is outside its valid range.
    InvalidParameter {
        /// The parameter's name as it is spelled in the API, e.g. `"vehicle.mass"`.
        name: &'static str,
        /// The value that was given (NaN is reported as NaN).
        value: f64,
        /// The valid range, in words, e.g. `"finite and > 0 [kg]"`.
        valid: &'static str,
    },
    /// A weight matrix is not what the design needs.
    InvalidWeight {
        /// The weight's name, e.g. `"q_z"`.
        name: &'static str,
        /// What it must be, e.g. `"finite, symmetric and positive definite"`.
        valid: &'static str,
    },
    /// The vehicle cannot fly the design: a derived quantity misses its bound.
    Infeasible {
        /// The quantity, with its definition and unit, e.g. `"hover thrust m g [N]"`.
        quantity: &'static str,
        /// Its value for this vehicle.
        value: f64,
        /// The bound it must meet.
        bound: f64,
        /// How it must compare with the bound: `"<"`, `"<="` or `">="`.
        relation: &'static str,
    },
    /// A Riccati equation of the design has no stabilizing solution.
    Riccati {
        /// Which equation, e.g. `"P_z (20)"`.
        equation: &'static str,
        /// Why.
        error: RiccatiError,
    },
}

impl fmt::Display for DesignError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::InvalidParameter { name, value, valid } => {
                write!(f, "{name} = {value}: must be {valid}")
            }
            Self::InvalidWeight { name, valid } => write!(f, "{name} must be {valid}"),
            Self::Infeasible {
                quantity,
                value,
                bound,
                relation,
            } => write!(
                f,
                "the vehicle cannot fly this design: {quantity} = {value}, must be {relation} {bound}"
            ),
            Self::Riccati { equation, error } => write!(f, "Riccati equation {equation}: {error}"),
        }
    }
}

impl core::error::Error for DesignError {}

impl DesignError {
    /// Checks that `value` is finite and strictly positive.
    pub fn positive(name: &'static str, value: f64, valid: &'static str) -> Result<(), Self> {
        if value.is_finite() && value > 0.0 {
            Ok(())
        } else {
            Err(Self::InvalidParameter { name, value, valid })
        }
    }

    /// Checks that `value` is finite and within `[lo, hi]`.
    pub fn within(
        name: &'static str,
        value: f64,
        lo: f64,
        hi: f64,
        valid: &'static str,
    ) -> Result<(), Self> {
        if value.is_finite() && value >= lo && value <= hi {
            Ok(())
        } else {
            Err(Self::InvalidParameter { name, value, valid })
        }
    }
}
