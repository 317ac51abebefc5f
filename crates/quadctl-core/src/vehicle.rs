//! Physical parameters of the vehicle (paper Section 4.1) and the rotor/mixer constants the paper
//! leaves out.

use crate::error::DesignError;
use crate::real::Real;
use nalgebra::Vector3;

/// Physical parameters of a quadrotor. `Copy`, immutable once validated.
///
/// Defaults ([`Vehicle::paper`]) are the paper's Section 4.1 values. The paper does not give the
/// arm length `l`, thrust factor `b` or drag factor `d` of the mixer (52), nor a rotor speed
/// range; those defaults come from the OS4 quadrotor of Bouabdallah and Siegwart, "Full control of
/// a quadrotor", IROS 2007, Table I: `l = 0.23 m`, `b = 3.13e-5 N s^2`, `d = 7.5e-7 N m s^2`.
/// The rotor speed limit is chosen so that full thrust is about 4 m g (see [`Vehicle::paper`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vehicle<T> {
    /// Mass `m` [kg], finite and > 0.
    pub mass: T,
    /// Gravitational acceleration `g` [m/s^2], finite and > 0.
    pub gravity: T,
    /// Principal moments of inertia `(Ixx, Iyy, Izz)` [kg m^2], each finite and > 0.
    pub inertia: Vector3<T>,
    /// Rotor inertia `J` [kg m^2], finite and >= 0 (gyroscopic torque with `Omega_r` of (52)).
    pub rotor_inertia: T,
    /// Arm length `l` [m]: centre of mass to rotor axis, finite and > 0.
    pub arm_length: T,
    /// Thrust factor `b` [N s^2]: rotor thrust `b Omega^2`, finite and > 0.
    pub thrust_factor: T,
    /// Drag factor `d` [N m s^2]: rotor reaction torque `d Omega^2`, finite and > 0.
    pub drag_factor: T,
    /// Largest rotor speed `Omega_max` [rad/s], finite and > 0.
    pub max_rotor_speed: T,
}

impl<T: Real> Vehicle<T> {
    /// The paper's vehicle (Section 4.1): `m = 1.0 kg`, `g = 9.806 m/s^2`,
    /// `Ixx = Iyy = 2.3e-3`, `Izz = 5.09e-3`, `J = 6.5e-5 kg m^2`; mixer constants from
    /// Bouabdallah & Siegwart (2007) and `Omega_max = 560 rad/s` (4 b Omega_max^2 = 39.3 N, 4.0 m g).
    pub fn paper() -> Self {
        Self {
            mass: T::c(1.0),
            gravity: T::c(9.806),
            inertia: Vector3::new(T::c(2.3e-3), T::c(2.3e-3), T::c(5.09e-3)),
            rotor_inertia: T::c(6.5e-5),
            arm_length: T::c(0.23),
            thrust_factor: T::c(3.13e-5),
            drag_factor: T::c(7.5e-7),
            max_rotor_speed: T::c(560.0),
        }
    }

    /// Hover thrust `m g` [N].
    #[inline]
    pub fn hover_thrust(&self) -> T {
        self.mass * self.gravity
    }

    /// Checks every field's range; the error names the field and its range.
    pub fn validate(&self) -> Result<(), DesignError> {
        DesignError::positive("vehicle.mass", self.mass.to_f64(), "finite and > 0 [kg]")?;
        DesignError::positive(
            "vehicle.gravity",
            self.gravity.to_f64(),
            "finite and > 0 [m/s^2]",
        )?;
        let names = [
            "vehicle.inertia[0] (Ixx)",
            "vehicle.inertia[1] (Iyy)",
            "vehicle.inertia[2] (Izz)",
        ];
        for (i, name) in names.into_iter().enumerate() {
            DesignError::positive(name, self.inertia[i].to_f64(), "finite and > 0 [kg m^2]")?;
        }
        DesignError::within(
            "vehicle.rotor_inertia",
            self.rotor_inertia.to_f64(),
            0.0,
            f64::MAX,
            "finite and >= 0 [kg m^2]",
        )?;
        DesignError::positive(
            "vehicle.arm_length",
            self.arm_length.to_f64(),
            "finite and > 0 [m]",
        )?;
        DesignError::positive(
            "vehicle.thrust_factor",
            self.thrust_factor.to_f64(),
            "finite and > 0 [N s^2]",
        )?;
        DesignError::positive(
            "vehicle.drag_factor",
            self.drag_factor.to_f64(),
            "finite and > 0 [N m s^2]",
        )?;
        DesignError::positive(
            "vehicle.max_rotor_speed",
            self.max_rotor_speed.to_f64(),
            "finite and > 0 [rad/s]",
        )
    }
}

impl<T: Real> Default for Vehicle<T> {
    fn default() -> Self {
        Self::paper()
    }
}
