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
    /// `(sin x, cos x)` as the tick computes them: in `f64` through `libm` (nalgebra's
    /// `ComplexField`), in `f32` in single precision only ([`crate::trig::sin_cos_f32`]: libm's
    /// `f32` kernels work in `f64`, which the Cortex-M4F does in software).
    fn tick_sin_cos(self) -> (Self, Self);
    /// `cos x` as the tick computes it (see [`Real::tick_sin_cos`]).
    fn tick_cos(self) -> Self;
    /// `atan2(self, x)` in `(-pi, pi]`, as [`crate::EstimatedState`] computes its angles: the
    /// crate's own reduction and polynomial ([`crate::trig::atan2_f64`],
    /// [`crate::trig::atan2_f32`]): within 1 ulp of libm's in `f64`, within 2 ulp of the true
    /// value in `f32`, computed in single precision.
    fn tick_atan2(self, x: Self) -> Self;
    /// `atan x` as the tick computes the reference angles (43), (44): the crate's own
    /// ([`crate::trig::atan_f64`], [`crate::trig::atan_f32`]), within 1 ulp of libm's in `f64`,
    /// within 2 ulp of the true value in `f32`; no libm call (glibc's saves and restores the
    /// floating-point control register on every call).
    fn tick_atan(self) -> Self;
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
    #[inline(always)]
    fn tick_sin_cos(self) -> (Self, Self) {
        crate::trig::sin_cos_f32(self)
    }
    #[inline(always)]
    fn tick_cos(self) -> Self {
        crate::trig::sin_cos_f32(self).1
    }
    #[inline(always)]
    fn tick_atan2(self, x: Self) -> Self {
        crate::trig::atan2_f32(self, x)
    }
    #[inline(always)]
    fn tick_atan(self) -> Self {
        crate::trig::atan_f32(self)
    }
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
    #[inline(always)]
    fn tick_sin_cos(self) -> (Self, Self) {
        nalgebra::ComplexField::sin_cos(self)
    }
    #[inline(always)]
    fn tick_cos(self) -> Self {
        nalgebra::ComplexField::cos(self)
    }
    #[inline(always)]
    fn tick_atan2(self, x: Self) -> Self {
        crate::trig::atan2_f64(self, x)
    }
    #[inline(always)]
    fn tick_atan(self) -> Self {
        crate::trig::atan_f64(self)
    }
}
