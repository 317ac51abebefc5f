//! Input screening for the tick: what counts as non-finite or absurd, and the safe command.

use crate::command::Flags;
use crate::limits::Limits;
use crate::real::Real;
use crate::state::{Reference, State};
use nalgebra::Vector3;

/// Screens one tick's inputs. Returns the flags that make the tick fall back to the safe
/// command: [`Flags::NON_FINITE_INPUT`] for any NaN/Inf, [`Flags::INPUT_OUT_OF_BOUNDS`] for any
/// magnitude beyond [`Limits`] (`max_position`, `max_velocity` (also bounds the reference
/// acceleration), `max_angle`, `max_rate`), [`Flags::BAD_DT`] for `dt` not in `(0, max_dt]`.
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
    if !(dt > T::zero() && dt <= limits.max_dt) {
        flags.insert(Flags::BAD_DT);
    }
    flags
}
