//! Physical parameters of the vehicle (paper Section 4.1) and the rotor/mixer constants the paper
//! leaves out.

use crate::airframe::Airframe;
use crate::bound::{Bound, Bounds};
use crate::error::DesignError;
use crate::real::Real;
use nalgebra::Vector3;

/// Physical parameters of a quadrotor. `Copy`, immutable once validated.
///
/// Presets, each with its source: [`Vehicle::paper`] (the paper's Section 4.1, `+` frame),
/// [`Vehicle::crazyflie`] (about 30 g, `x`), [`Vehicle::hummingbird`] (0.5 kg research `x`) and
/// [`Vehicle::x500`] (2 kg `x`). The paper does not give the arm length `l`, thrust factor `b` or
/// drag factor `d` of the mixer (52), nor a rotor speed range; those defaults come from the OS4
/// quadrotor of Bouabdallah and Siegwart, "Full control of a quadrotor", IROS 2007, Table I:
/// `l = 0.23 m`, `b = 3.13e-5 N s^2`, `d = 7.5e-7 N m s^2`. The rotor speed limit is chosen so
/// that full thrust is about 4 m g (see [`Vehicle::paper`]).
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
    /// Rotor layout, thrust and drag factors and rotor speed range.
    pub airframe: Airframe<T>,
}

impl<T: Real> Vehicle<T> {
    /// The paper's vehicle (Section 4.1): `m = 1.0 kg`, `g = 9.806 m/s^2`,
    /// `Ixx = Iyy = 2.3e-3`, `Izz = 5.09e-3`, `J = 6.5e-5 kg m^2`; the `+` frame of (52) with the
    /// constants of Bouabdallah & Siegwart (2007), `Omega` in `[0, 560] rad/s`
    /// (4 b Omega_max^2 = 39.3 N, 4.0 m g).
    pub fn paper() -> Self {
        Self {
            mass: T::c(1.0),
            gravity: T::c(9.806),
            inertia: Vector3::new(T::c(2.3e-3), T::c(2.3e-3), T::c(5.09e-3)),
            rotor_inertia: T::c(6.5e-5),
            airframe: Airframe::plus(
                T::c(0.23),
                T::c(3.13e-5),
                T::c(7.5e-7),
                T::zero(),
                T::c(560.0),
            ),
        }
    }

    /// A Crazyflie 2.x (Bitcraze), about 30 g, `x` frame: `m = 0.03 kg`,
    /// `I = (1.43e-5, 1.43e-5, 2.89e-5) kg m^2`, arm 0.043 m, `b = 2.3e-8 N s^2`,
    /// `d = 7.8e-10 N m s^2`, `Omega` in `[0, 2500] rad/s` (full thrust 0.575 N, 1.95 m g).
    ///
    /// Source: RotorPy's `rotorpy/vehicles/crazyflie_params.py` (Folk et al., citing Forster,
    /// "System identification of the Crazyflie 2.0 nano quadrocopter", ETH 2015, and Bitcraze's
    /// thrust measurements). The rotor inertia is not given there; `J = 0` (no gyroscopic term).
    pub fn crazyflie() -> Self {
        Self::x_preset(
            0.03,
            [1.43e-5, 1.43e-5, 2.89e-5],
            0.043,
            2.3e-8,
            7.8e-10,
            2500.0,
        )
    }

    /// The AscTec Hummingbird, a 0.5 kg research quadrotor, as an `x` frame: `m = 0.5 kg`,
    /// `I = (3.65e-3, 3.68e-3, 7.03e-3) kg m^2`, arm 0.17 m, `b = 5.57e-6 N s^2`,
    /// `d = 1.36e-7 N m s^2`, `Omega` in `[0, 1500] rad/s` (full thrust 50.1 N).
    ///
    /// Source: RotorPy's `rotorpy/vehicles/hummingbird_params.py`. `J = 0` (not given).
    pub fn hummingbird() -> Self {
        Self::x_preset(
            0.5,
            [3.65e-3, 3.68e-3, 7.03e-3],
            0.17,
            5.57e-6,
            1.36e-7,
            1500.0,
        )
    }

    /// The Holybro X500 of PX4's Gazebo simulation, a 2 kg `x` frame: `m = 2.0 kg`,
    /// `I = (0.0217, 0.0217, 0.04) kg m^2`, rotors at `(+-0.174, +-0.174) m` (arm 0.246 m),
    /// `b = 8.54858e-6 N s^2`, `d = 0.016 b = 1.368e-7 N m s^2`, `Omega` in `[0, 1000] rad/s`
    /// (full thrust 34.2 N, 1.74 m g: the least margin of the presets).
    ///
    /// Source: PX4-Autopilot `Tools/simulation/gz/models/x500_base/model.sdf` (mass, inertia,
    /// rotor joints) and `x500/model.sdf` (`motorConstant`, `momentConstant`, `maxRotVelocity`).
    /// `J = 0` (not given).
    pub fn x500() -> Self {
        let (arm, b) = (0.174 * core::f64::consts::SQRT_2, 8.54858e-6);
        let inertia = [0.021_666_666_666_666_67, 0.021_666_666_666_666_67, 0.04];
        Self::x_preset(2.0, inertia, arm, b, 0.016 * b, 1000.0)
    }

    /// The form of the `x`-frame presets: mass [kg], principal inertia [kg m^2], arm [m],
    /// thrust factor `b` [N s^2], drag factor `d` [N m s^2] and `Omega_max` [rad/s] as their
    /// sources give them, on `g = 9.81 m/s^2`, with rotors that may stop (`Omega_min = 0`) and
    /// no gyroscopic term (`J = 0`: none of the sources gives it).
    fn x_preset(
        mass: f64,
        inertia: [f64; 3],
        arm: f64,
        thrust_factor: f64,
        drag_factor: f64,
        max_rotor_speed: f64,
    ) -> Self {
        let [ixx, iyy, izz] = inertia.map(T::c);
        Self {
            mass: T::c(mass),
            gravity: T::c(9.81),
            inertia: Vector3::new(ixx, iyy, izz),
            rotor_inertia: T::zero(),
            airframe: Airframe::x(
                T::c(arm),
                T::c(thrust_factor),
                T::c(drag_factor),
                T::zero(),
                T::c(max_rotor_speed),
            ),
        }
    }

    /// A preset by name: `"paper"`, `"crazyflie"`, `"hummingbird"` or `"x500"`.
    pub fn preset(name: &str) -> Option<Self> {
        match name {
            "paper" => Some(Self::paper()),
            "crazyflie" => Some(Self::crazyflie()),
            "hummingbird" => Some(Self::hummingbird()),
            "x500" => Some(Self::x500()),
            _ => None,
        }
    }

    /// The names [`Vehicle::preset`] accepts.
    pub const PRESETS: [&'static str; 4] = ["paper", "crazyflie", "hummingbird", "x500"];

    /// Hover thrust `m g` [N].
    #[inline]
    pub fn hover_thrust(&self) -> T {
        self.mass * self.gravity
    }

    /// The valid ranges of the scalar fields, in order (`mass`, `gravity`, `inertia[0..3]`,
    /// `rotor_inertia`).
    pub const BOUNDS: Bounds<6> = [
        (crate::bound!("vehicle.mass", > 0, "kg"), None),
        (crate::bound!("vehicle.gravity", > 0, "m/s^2"), None),
        (
            crate::bound!("vehicle.inertia[0] (Ixx)", > 0, "kg m^2"),
            None,
        ),
        (
            crate::bound!("vehicle.inertia[1] (Iyy)", > 0, "kg m^2"),
            None,
        ),
        (
            crate::bound!("vehicle.inertia[2] (Izz)", > 0, "kg m^2"),
            None,
        ),
        (crate::bound!("vehicle.rotor_inertia", >= 0, "kg m^2"), None),
    ];

    /// Checks every field against [`Self::BOUNDS`], then the airframe; the error names the field
    /// and its range.
    pub fn validate(&self) -> Result<(), DesignError> {
        let [ixx, iyy, izz] = self.inertia.into();
        let values = [self.mass, self.gravity, ixx, iyy, izz, self.rotor_inertia];
        Bound::check_all(&Self::BOUNDS, values.map(Real::to_f64))?;
        self.airframe.validate()
    }
}

impl<T: Real> Default for Vehicle<T> {
    fn default() -> Self {
        Self::paper()
    }
}
