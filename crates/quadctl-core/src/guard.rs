//! The guards below every law: input screening (what counts as non-finite or absurd), the
//! clamps of thrust and tilt, the Assumption 2 guard on the tilt cosine, and the last
//! finite-or-zero guard of the PID and the mixer. Each raises its [`Flags`] when it acts.

use crate::attitude::AttitudeTrig;
use crate::flags::Flags;
use crate::limits::Limits;
use crate::real::Real;
use crate::state::{Reference, State};

/// Screens one tick's inputs. Returns the flags that make the tick fall back to the safe
/// command: [`Flags::NON_FINITE_INPUT`] for any NaN/Inf in the state, the reference or `dt`,
/// [`Flags::INPUT_OUT_OF_BOUNDS`] for any magnitude beyond [`Limits::input`] (`max_position`,
/// `max_velocity`, `max_acceleration` (the reference acceleration), `max_angle`, `max_rate`),
/// [`Flags::BAD_DT`] for `dt` not in `(0, max_dt]`. A NaN or infinite `dt` raises both
/// `NON_FINITE_INPUT` and `BAD_DT`: it is a non-finite input and a `dt` outside the range.
/// Bounding magnitudes, not only finiteness, keeps every product of the laws finite in `f32`.
pub fn screen<T: Real>(
    state: &State<T>,
    reference: &Reference<T>,
    dt: T,
    limits: &Limits<T>,
) -> Flags {
    let groups = [
        (&state.position, limits.input.max_position),
        (&reference.position, limits.input.max_position),
        (&state.velocity, limits.input.max_velocity),
        (&reference.velocity, limits.input.max_velocity),
        (&reference.acceleration, limits.input.max_acceleration),
        (&state.attitude, limits.input.max_angle),
        (&state.attitude_rate, limits.input.max_rate),
    ];
    // Fast path: every magnitude within its bound, all bounds finite (a NaN fails the
    // comparison, and a finite bound rejects Inf; the bounds' sum is finite only if each is).
    // Only a tick that fails it pays for telling NaN/Inf from out-of-bounds.
    let bounds = limits.input.max_position
        + limits.input.max_velocity
        + limits.input.max_acceleration
        + limits.input.max_angle
        + limits.input.max_rate;
    let mut within = bounds.is_finite() & (reference.yaw.abs() <= limits.input.max_angle);
    for (v, bound) in groups {
        within &= (v.x.abs() <= bound) & (v.y.abs() <= bound) & (v.z.abs() <= bound);
    }
    let dt_ok = dt > T::zero() && dt <= limits.input.max_dt;
    if within && dt_ok {
        return Flags::NONE;
    }
    let mut flags = Flags::NONE;
    let mut check = |x: T, bound: T| {
        if !x.is_finite() {
            flags.insert(Flags::NON_FINITE_INPUT);
        } else if x.abs() > bound {
            flags.insert(Flags::INPUT_OUT_OF_BOUNDS);
        }
    };
    for (v, bound) in groups {
        for &x in v.iter() {
            check(x, bound);
        }
    }
    check(reference.yaw, limits.input.max_angle);
    if !dt.is_finite() {
        flags.insert(Flags::NON_FINITE_INPUT);
    }
    if !dt_ok {
        flags.insert(Flags::BAD_DT);
    }
    flags
}

/// `cos(phi) cos(theta)`, raw and clamped below by the Assumption 2 guard (flagged when it acted).
#[inline]
pub fn guarded_tilt_cosine<T: Real>(
    trig: &AttitudeTrig<T>,
    limits: &Limits<T>,
    flags: &mut Flags,
) -> (T, T) {
    let c = trig.tilt_cosine;
    if c < limits.guards.min_tilt_cosine {
        flags.insert(Flags::TILT_GUARD);
        (c, limits.guards.min_tilt_cosine)
    } else {
        (c, c)
    }
}

/// `x` limited to `[lo, hi]` (the upper bound checked first; a NaN passes), noting in
/// `limited` when it acted: the one clamp under the tilt and thrust limits and the mixer's
/// thrust and yaw shares.
#[inline]
pub fn limit_noted<T: Real>(x: T, lo: T, hi: T, limited: &mut bool) -> T {
    if x > hi {
        *limited = true;
        hi
    } else if x < lo {
        *limited = true;
        lo
    } else {
        x
    }
}

/// [`limit_noted`] that raises `flag` in `flags` when it acted.
#[inline]
fn limit_flagged<T: Real>(x: T, lo: T, hi: T, flag: Flags, flags: &mut Flags) -> T {
    let mut limited = false;
    let y = limit_noted(x, lo, hi, &mut limited);
    if limited {
        flags.insert(flag);
    }
    y
}

/// Clamps a reference angle to `[-max, max]`, flagging [`Flags::TILT_LIMIT`] when it acted.
#[inline]
pub fn clamp_tilt<T: Real>(angle: T, max: T, flags: &mut Flags) -> T {
    limit_flagged(angle, -max, max, Flags::TILT_LIMIT, flags)
}

/// Clamps the thrust to `[min_thrust, max_thrust]`, flagging [`Flags::THRUST_LIMIT`] when it
/// acted.
#[inline]
pub fn clamp_thrust<T: Real>(u1: T, limits: &Limits<T>, flags: &mut Flags) -> T {
    let a = &limits.actuator;
    limit_flagged(u1, a.min_thrust, a.max_thrust, Flags::THRUST_LIMIT, flags)
}

/// `x` if finite, else 0: the last guard that keeps an overflow from leaving a tick.
#[inline]
pub fn finite_or_zero<T: Real>(x: T) -> T {
    if x.is_finite() { x } else { T::zero() }
}

/// [`finite_or_zero`] that also notes in `replaced` when it acted.
#[inline]
pub fn finite_or_zero_noted<T: Real>(x: T, replaced: &mut bool) -> T {
    if x.is_finite() {
        x
    } else {
        *replaced = true;
        T::zero()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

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
        for dt in [0.0, -1e-3, 2.0 * limits.input.max_dt, f32::MAX] {
            assert_eq!(
                screen(&state, &reference, dt, &limits),
                Flags::BAD_DT,
                "dt = {dt}"
            );
        }
        for dt in [1e-3, limits.input.max_dt, f32::MIN_POSITIVE] {
            assert_eq!(screen(&state, &reference, dt, &limits), Flags::NONE);
        }
    }

    /// The value-by-value classification the fast path must agree with: NaN/Inf is a
    /// non-finite input, a finite magnitude beyond its bound is out of bounds.
    fn oracle(values: &[(f64, f64)], dt: f64, max_dt: f64) -> Flags {
        let mut flags = Flags::NONE;
        for &(x, bound) in values {
            if !x.is_finite() {
                flags.insert(Flags::NON_FINITE_INPUT);
            } else if x.abs() > bound {
                flags.insert(Flags::INPUT_OUT_OF_BOUNDS);
            }
        }
        if !dt.is_finite() {
            flags.insert(Flags::NON_FINITE_INPUT);
        }
        if !(dt > 0.0 && dt <= max_dt) {
            flags.insert(Flags::BAD_DT);
        }
        flags
    }

    /// Every one of the 22 screened values, set in turn to NaN, +-Inf, just beyond, at and
    /// within its bound, with the others fine: the screen gives the oracle's flags.
    #[test]
    fn every_input_is_screened_against_its_own_bound() {
        let l = Limits::<f64>::default();
        let bounds = [
            [l.input.max_position; 3],
            [l.input.max_position; 3],
            [l.input.max_velocity; 3],
            [l.input.max_velocity; 3],
            [l.input.max_acceleration; 3],
            [l.input.max_angle; 3],
            [l.input.max_rate; 3],
        ];
        for slot in 0..22 {
            let bound = if slot == 21 {
                l.input.max_angle
            } else {
                bounds[slot / 3][slot % 3]
            };
            for x in [
                f64::NAN,
                f64::INFINITY,
                f64::NEG_INFINITY,
                -bound * (1.0 + 1e-15),
                bound * 2.0,
                bound,
                -bound,
                0.5,
            ] {
                let mut values = [0.25; 22];
                values[slot] = x;
                let v = |i: usize| Vector3::new(values[i], values[i + 1], values[i + 2]);
                let state = State {
                    position: v(0),
                    velocity: v(6),
                    attitude: v(15),
                    attitude_rate: v(18),
                };
                let reference = Reference {
                    position: v(3),
                    velocity: v(9),
                    acceleration: v(12),
                    yaw: values[21],
                };
                let mut pairs = [(0.0, 0.0); 22];
                for (i, p) in pairs.iter_mut().enumerate() {
                    let b = if i == 21 {
                        l.input.max_angle
                    } else {
                        bounds[i / 3][i % 3]
                    };
                    *p = (values[i], b);
                }
                assert_eq!(
                    screen(&state, &reference, 1e-3, &l),
                    oracle(&pairs, 1e-3, l.input.max_dt),
                    "slot {slot} = {x}"
                );
            }
        }
        // A non-finite bound (unvalidated limits) still flags a non-finite input.
        let mut open = l;
        open.input.max_position = f64::INFINITY;
        let mut state = State::at_rest(Vector3::zeros());
        state.position.x = f64::INFINITY;
        let reference = Reference::setpoint(Vector3::zeros());
        assert_eq!(
            screen(&state, &reference, 1e-3, &open),
            Flags::NON_FINITE_INPUT
        );
    }
}
