//! Limits of the per-tick laws in three kinds: what the actuators can do ([`ActuatorLimits`]),
//! the floors that keep the laws invertible ([`Guards`]) and the bounds beyond which inputs count
//! as absurd ([`InputBounds`]).

mod actuator;
mod guards;
mod input;

pub use actuator::{ActuatorLimits, MAX_DERIVED_TILT, THRUST_HEADROOM};
pub use guards::Guards;
pub use input::InputBounds;

use crate::error::DesignError;
use crate::real::Real;
use crate::vehicle::Vehicle;

/// Limits the cascade enforces every tick. `Copy`; validated by [`Limits::validate`].
///
/// The paper states no limits. The defaults ([`Limits::paper`]) bind briefly on its scenarios:
/// the tilt limit on the circle's start from rest (about 0.1 s for the inverse optimal law,
/// longer for LQR and PD) and the thrust limit on the step's first ticks; the time any limit
/// acted is reported (`Metrics::time_saturated` in the simulator, "limited [s]" in the CLI's
/// table). [`Limits::for_vehicle`] derives them from a vehicle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits<T> {
    /// What the vehicle can do: the thrust range of the position laws and the reference tilt
    /// limit ([`crate::Flags::THRUST_LIMIT`], [`crate::Flags::TILT_LIMIT`] when they act).
    pub actuator: ActuatorLimits<T>,
    /// The floors on `cos(phi) cos(theta)` and `u1~` that keep `T1` (13) and `T2` (34)
    /// invertible ([`crate::Flags::TILT_GUARD`], [`crate::Flags::THRUST_GUARD`]).
    pub guards: Guards<T>,
    /// The input screen's magnitude bounds, beyond which a tick returns the safe command
    /// ([`crate::Flags::INPUT_OUT_OF_BOUNDS`], [`crate::Flags::BAD_DT`]).
    pub input: InputBounds<T>,
}

impl<T: Real> Limits<T> {
    /// The defaults for the paper's vehicle: tilt 80 deg, thrust in `[0, 0.8 * 39.3 N]`
    /// ([`THRUST_HEADROOM`] below the rotors' capacity), guards `cos(85 deg)` and `0.1 g`,
    /// input bounds 1e4 m, 1e3 m/s, 1e3 m/s^2, 1e3 rad, 1e4 rad/s. The paper states no limits;
    /// these do not change its results beyond the first tenths of a second of the step, whose
    /// first ticks ask for more than the rotors have (47.6 N; see `tests/paper_claims.rs`).
    ///
    /// These are [`Limits::for_vehicle`] of [`Vehicle::paper`] but for the tilt limit, which is
    /// 80 deg instead of the derived 60 deg ([`ActuatorLimits::paper`]).
    pub fn paper() -> Self {
        Self {
            actuator: ActuatorLimits::paper(),
            ..Self::for_vehicle(&Vehicle::paper())
        }
    }

    /// Limits derived from `vehicle`: [`ActuatorLimits::for_vehicle`] and
    /// [`Guards::for_vehicle`], input bounds as [`Limits::paper`]. The vehicle should pass
    /// [`Vehicle::validate`]; a vehicle whose usable thrust does not exceed its weight gets a
    /// tilt limit of 0, which [`Limits::validate`] rejects (the design reports it with the
    /// quantities, see [`crate::Design::for_vehicle`]).
    pub fn for_vehicle(vehicle: &Vehicle<T>) -> Self {
        Self {
            actuator: ActuatorLimits::for_vehicle(vehicle),
            guards: Guards::for_vehicle(vehicle),
            input: InputBounds::paper(),
        }
    }

    /// Checks every field's range; the error names the field and its range.
    pub fn validate(&self) -> Result<(), DesignError> {
        self.actuator.validate()?;
        self.guards.validate()?;
        self.input.validate()
    }
}

impl<T: Real> Default for Limits<T> {
    fn default() -> Self {
        Self::paper()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The split kept every default: the values of the flat struct before it, bit for bit.
    #[test]
    fn defaults_are_the_flat_limits_values() {
        let l = Limits::<f64>::paper();
        let v = Vehicle::<f64>::paper();
        assert_eq!(l.actuator.max_tilt, 80f64.to_radians());
        assert_eq!(l.actuator.min_thrust, 0.0);
        assert_eq!(l.actuator.max_thrust, 0.8 * v.airframe.max_thrust());
        assert_eq!(l.guards.min_tilt_cosine, 85f64.to_radians().cos());
        assert_eq!(l.guards.min_vertical_accel, 0.1 * 9.806);
        let i = l.input;
        assert_eq!(
            [i.max_dt, i.max_position, i.max_velocity, i.max_acceleration],
            [1.0, 1e4, 1e3, 1e3]
        );
        assert_eq!([i.max_angle, i.max_rate], [1e3, 1e4]);
        assert_eq!(Limits::for_vehicle(&v).guards, l.guards);
        assert_eq!(Limits::for_vehicle(&v).input, l.input);
        assert!(l.validate().is_ok());
    }

    /// Every field of every kind is checked, under its own name and with its own range words.
    #[test]
    fn each_field_is_rejected_under_its_name() {
        fn fields(l: &mut Limits<f64>) -> [&mut f64; 11] {
            let (a, g, i) = (&mut l.actuator, &mut l.guards, &mut l.input);
            [
                &mut a.max_tilt,
                &mut a.min_thrust,
                &mut a.max_thrust,
                &mut g.min_tilt_cosine,
                &mut g.min_vertical_accel,
                &mut i.max_dt,
                &mut i.max_position,
                &mut i.max_velocity,
                &mut i.max_acceleration,
                &mut i.max_angle,
                &mut i.max_rate,
            ]
        }
        // In the order of `fields`: a bad value and the whole message.
        #[rustfmt::skip]
        let cases = [
            (2.0, "actuator.max_tilt = 2: must be in (0, pi/2) [rad]"),
            (-1.0, "actuator.min_thrust = -1: must be finite and >= 0 [N]"),
            (0.0, "actuator.max_thrust = 0: must be finite and > limits.actuator.min_thrust [N]"),
            (1.0, "guards.min_tilt_cosine = 1: must be in (0, 1)"),
            (f64::NAN, "guards.min_vertical_accel = NaN: must be finite and > 0 [m/s^2]"),
            (0.0, "input.max_dt = 0: must be finite and > 0 [s]"),
            (-1.0, "input.max_position = -1: must be finite and > 0 [m]"),
            (0.0, "input.max_velocity = 0: must be finite and > 0 [m/s]"),
            (f64::INFINITY, "input.max_acceleration = inf: must be finite and > 0 [m/s^2]"),
            (0.0, "input.max_angle = 0: must be finite and > 0 [rad]"),
            (0.0, "input.max_rate = 0: must be finite and > 0 [rad/s]"),
        ];
        let mut buf = [0u8; 128];
        for (i, (bad, want)) in cases.into_iter().enumerate() {
            let mut l = Limits::<f64>::paper();
            *fields(&mut l)[i] = bad;
            let err = l.validate().unwrap_err();
            let msg = crate::test_util::fmt(&mut buf, &err);
            assert_eq!(msg.strip_prefix("limits."), Some(want), "{msg}");
        }
    }
}
