//! The float types the core is generic over.

use nalgebra::RealField;

/// A float the controller runs in: implemented for `f32` (Cortex-M4F) and `f64`.
pub trait Real: RealField + Copy {
    /// Converts an `f64` constant (parameters, tolerances) into this type.
    fn c(x: f64) -> Self;
    /// Converts into `f64` (diagnostics, tests).
    fn to_f64(self) -> f64;
    /// Machine epsilon of this type.
    const EPS: Self;
}

impl Real for f32 {
    #[inline(always)]
    fn c(x: f64) -> Self {
        x as f32
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self as f64
    }
    const EPS: Self = f32::EPSILON;
}

impl Real for f64 {
    #[inline(always)]
    fn c(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self
    }
    const EPS: Self = f64::EPSILON;
}
