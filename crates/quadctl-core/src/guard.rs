//! Input screening for the tick: what counts as non-finite or absurd, and the safe command.

use crate::command::Flags;
use crate::limits::Limits;
use crate::real::Real;
use crate::state::{Reference, State};
use nalgebra::Vector3;

/// Screens one tick's inputs. Returns the flags that make the tick fall back to the safe
/// command: [`Flags::NON_FINITE_INPUT`] for any NaN/Inf in the state, the reference or `dt`,
/// [`Flags::INPUT_OUT_OF_BOUNDS`] for any magnitude beyond [`Limits`] (`max_position`,
/// `max_velocity` (also bounds the reference acceleration), `max_angle`, `max_rate`),
/// [`Flags::BAD_DT`] for `dt` not in `(0, max_dt]`. A NaN or infinite `dt` raises both
/// `NON_FINITE_INPUT` and `BAD_DT`: it is a non-finite input and a `dt` outside the range.
/// Bounding magnitudes, not only finiteness, keeps every product of the laws finite in `f32`.
pub fn screen<T: Real>(
    state: &State<T>,
    reference: &Reference<T>,
    dt: T,
    limits: &Limits<T>,
) -> Flags {
    let mut flags = Flags::NONE;
    let mut check = |v: &Vector3<T>, bound: T| {
        for &x in v.iter() {
            if !x.is_finite() {
                flags.insert(Flags::NON_FINITE_INPUT);
            } else if x.abs() > bound {
                flags.insert(Flags::INPUT_OUT_OF_BOUNDS);
            }
        }
    };
    check(&state.position, limits.max_position);
    check(&reference.position, limits.max_position);
    check(&state.velocity, limits.max_velocity);
    check(&reference.velocity, limits.max_velocity);
    check(&reference.acceleration, limits.max_velocity);
    check(&state.attitude, limits.max_angle);
    check(
        &Vector3::new(reference.yaw, T::zero(), T::zero()),
        limits.max_angle,
    );
    check(&state.attitude_rate, limits.max_rate);
    if !dt.is_finite() {
        flags.insert(Flags::NON_FINITE_INPUT);
    }
    if !(dt > T::zero() && dt <= limits.max_dt) {
        flags.insert(Flags::BAD_DT);
    }
    flags
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `dt` is screened like every other input: NaN and +-Inf are non-finite inputs and bad
    /// periods at once; finite periods out of `(0, max_dt]` are only bad periods.
    #[test]
    fn dt_flags_agree_with_their_docs() {
        let limits = Limits::<f32>::default();
        let state = State::at_rest(Vector3::zeros());
        let reference = Reference::setpoint(Vector3::new(1.0, 1.0, 1.0));
        let both = Flags::NON_FINITE_INPUT | Flags::BAD_DT;
        for dt in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
            assert_eq!(screen(&state, &reference, dt, &limits), both, "dt = {dt}");
        }
        for dt in [0.0, -1e-3, 2.0 * limits.max_dt, f32::MAX] {
            assert_eq!(
                screen(&state, &reference, dt, &limits),
                Flags::BAD_DT,
                "dt = {dt}"
            );
        }
        for dt in [1e-3, limits.max_dt, f32::MIN_POSITIVE] {
            assert_eq!(screen(&state, &reference, dt, &limits), Flags::NONE);
        }
    }
}
