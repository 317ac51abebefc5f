//! The position-error integrator of the integral-augmented design ([`crate::design::IntegralAction`]),
//! with its anti-windup.
//!
//! ```text
//! I_k = clamp(I_{k-1} + (e_{k-1} + e_k) / 2 dt, -I_max, I_max)    e = P - P_d, trapezoidal rule
//! ```
//!
//! held (not integrated) on a tick that follows one where a limit acted: the thrust or tilt
//! limit, an Assumption 2 guard, or rotor saturation. Conditional integration is the simplest
//! anti-windup that keeps the state where it was when the loop last worked linearly; the bound
//! `I_max` (from the largest acceleration the integral may command) keeps it finite in any case.

use crate::flags::Flags;
use crate::real::Real;
use nalgebra::Vector3;

/// The flags of a tick after which the integrator holds.
pub const WINDUP_FLAGS: Flags = Flags(
    Flags::THRUST_LIMIT.0
        | Flags::TILT_LIMIT.0
        | Flags::TILT_GUARD.0
        | Flags::THRUST_GUARD.0
        | Flags::ROTOR_SATURATED.0,
);

/// The integrals `(int e_x, int e_y, int e_z)` [m s] and the previous error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionIntegrator<T> {
    value: Vector3<T>,
    previous: Vector3<T>,
    has_previous: bool,
}

impl<T: Real> Default for PositionIntegrator<T> {
    fn default() -> Self {
        Self {
            value: Vector3::zeros(),
            previous: Vector3::zeros(),
            has_previous: false,
        }
    }
}

impl<T: Real> PositionIntegrator<T> {
    /// The integrals `(int e_x, int e_y, int e_z)` [m s].
    #[inline]
    pub fn value(&self) -> Vector3<T> {
        self.value
    }

    /// Clears the integrals and the error memory.
    pub fn reset(&mut self) {
        *self = Self::default();
    }

    /// One tick: integrates `error` = `P - P_d` [m] over `dt` [s] (trapezoidal) unless `hold`,
    /// then clamps each component to `[-limit, limit]`. Returns true when it held or clamped.
    /// The caller guarantees finite inputs and `dt > 0` (the cascade screens them).
    #[inline]
    pub fn update(&mut self, error: &Vector3<T>, dt: T, limit: &Vector3<T>, hold: bool) -> bool {
        let mut limited = hold;
        if !hold && self.has_previous {
            let half_dt = dt * T::c(0.5);
            for i in 0..3 {
                let v = self.value[i] + (self.previous[i] + error[i]) * half_dt;
                self.value[i] = if v > limit[i] {
                    limited = true;
                    limit[i]
                } else if v < -limit[i] {
                    limited = true;
                    -limit[i]
                } else {
                    v
                };
            }
        }
        self.previous = *error;
        self.has_previous = true;
        limited
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trapezoid_integrates_a_ramp_exactly_and_holds_and_clamps() {
        let mut i = PositionIntegrator::<f64>::default();
        let limit = Vector3::repeat(10.0);
        // e(t) = t on every axis, dt = 0.1: int_0^1 t dt = 0.5, exact for the trapezoid rule.
        for k in 0..=10 {
            let e = Vector3::repeat(k as f64 * 0.1);
            assert!(!i.update(&e, 0.1, &limit, false));
        }
        assert!((i.value() - Vector3::repeat(0.5)).amax() < 1e-14);
        // Held: unchanged.
        assert!(i.update(&Vector3::repeat(5.0), 0.1, &limit, true));
        assert!((i.value() - Vector3::repeat(0.5)).amax() < 1e-14);
        // Clamped at the bound.
        for _ in 0..100 {
            i.update(&Vector3::new(50.0, -50.0, 0.0), 0.1, &limit, false);
        }
        assert_eq!(i.value().x, 10.0);
        assert_eq!(i.value().y, -10.0);
        i.reset();
        assert_eq!(i.value(), Vector3::zeros());
    }
}
