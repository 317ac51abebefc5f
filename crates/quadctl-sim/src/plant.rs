//! What every plant model shares: its parameters ([`PlantParams`]), its held input
//! ([`PlantInput`]), the [`Plant`] interface the runner drives, and the translational dynamics (5)
//! with the optional linear drag.

use crate::error::Quantity;
use crate::integrator::Dynamics;
use nalgebra::{Vector3, Vector4};
use quadctl_core::{Command, State, Vehicle, Wrench};

/// Default rotor (motor + propeller) time constant [s] of the rigid-body model.
///
/// The paper has no rotor dynamics (Section 4.1). The first-order rotor model
/// `tau dOmega/dt = Omega_cmd - Omega` is the standard one of Mahony, Kumar and Corke,
/// "Multirotor aerial vehicles: modeling, estimation, and control of quadrotor", IEEE Robotics &
/// Automation Magazine 19(3), 2012. The value, 5 ms, is RotorPy's motor response time `tau_m`
/// for the AscTec Hummingbird (`rotorpy/vehicles/hummingbird_params.py`), a vehicle of the same
/// class as the paper's (0.5 kg, `Ixx = 3.65e-3 kg m^2`); it is an assumption, not a
/// measurement of the paper's vehicle.
///
/// Why not slower: torque follows `Omega^2`, so for small deviations it lags the command with the
/// same time constant, and the Table 1 attitude loop on this vehicle becomes
///
/// ```text
/// Ixx tau s^3 + Ixx s^2 + Kd s + Kp = 0,   Ixx = 2.3e-3, Kd = 0.2, Kp = 3
/// ```
///
/// whose poles without lag are -19 and -68 rad/s. At 5 ms the lag pole (-200 rad/s) is three
/// times faster than the fastest of them and the Routh margin `Ixx Kd / (Ixx tau Kp) = 13` is
/// wide; at 20 ms (-50 rad/s, margin 3.3) the small-signal loop is still stable, but on the
/// circle from rest, where the attitude swings to 70-80 deg and the rotors saturate, the
/// inverse optimal and LQR cascades lose attitude control (measured; the PD baseline, which asks
/// for less, survives).
pub const DEFAULT_ROTOR_TIME_CONSTANT: f64 = 0.005;

/// Physical parameters of a plant. `Copy`; the runner builds them from the configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantParams {
    /// The true vehicle (after any parameter mismatch): mass, gravity, inertia, rotor inertia,
    /// mixer constants, rotor speed limit. Must pass [`Vehicle::validate`]. Default
    /// [`Vehicle::paper`].
    pub vehicle: Vehicle<f64>,
    /// Linear drag coefficients `c` per earth axis [N s/m], each finite and >= 0: the force is
    /// `-c (v - w)` componentwise, `w` the wind velocity. Default 0 (no drag).
    pub drag: Vector3<f64>,
    /// Rotor time constant `tau` [s], finite and > 0 (rigid-body model only). Default
    /// [`DEFAULT_ROTOR_TIME_CONSTANT`].
    pub rotor_time_constant: f64,
    /// Ideal-attitude mode (Assumption 3): the attitude dynamics are switched off, so the
    /// attitude imposed by the runner at each tick ([`Plant::impose_attitude`]) is held. Default
    /// false.
    pub freeze_attitude: bool,
}

impl PlantParams {
    /// The paper's vehicle, no drag, default rotor time constant, attitude dynamics on.
    pub fn paper() -> Self {
        Self {
            vehicle: Vehicle::paper(),
            drag: Vector3::zeros(),
            rotor_time_constant: DEFAULT_ROTOR_TIME_CONSTANT,
            freeze_attitude: false,
        }
    }
}

impl Default for PlantParams {
    fn default() -> Self {
        Self::paper()
    }
}

/// The input a plant holds over one control period (zero-order hold).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantInput {
    /// Commanded wrench: thrust `u1` [N], torques `(u2, u3, u4)` [N m]. The paper model applies
    /// it as commanded.
    pub wrench: Wrench<f64>,
    /// Commanded rotor speeds `Omega_i` [rad/s] from the mixer, each in `[0, Omega_max]`. The
    /// rigid-body model's rotors track them with first-order dynamics.
    pub rotor_speed_cmd: Vector4<f64>,
    /// Wind velocity in the earth frame [m/s]; acts only through the drag.
    pub wind: Vector3<f64>,
}

impl PlantInput {
    /// The input for `command` under `wind` [m/s].
    #[inline]
    pub fn from_command(command: &Command<f64>, wind: Vector3<f64>) -> Self {
        Self {
            wrench: command.wrench,
            rotor_speed_cmd: command.rotor_speed_sq.map(|w| w.max(0.0).sqrt()),
            wind,
        }
    }

    /// `wrench` and the rotor speeds `rotor_speed_cmd` [rad/s] in still air.
    pub fn still_air(wrench: Wrench<f64>, rotor_speed_cmd: Vector4<f64>) -> Self {
        Self {
            wrench,
            rotor_speed_cmd,
            wind: Vector3::zeros(),
        }
    }

    /// Hover: thrust `m g`, no torque, rotors at the hover speed, no wind.
    pub fn hover(vehicle: &Vehicle<f64>) -> Self {
        let wrench = Wrench {
            thrust: vehicle.hover_thrust(),
            torque: Vector3::zeros(),
        };
        Self::still_air(wrench, Vector4::repeat(hover_rotor_speed(vehicle)))
    }
}

/// The rotor speed that holds `vehicle` in hover, `sqrt(m g / (4 b))` [rad/s], within
/// `[Omega_min, Omega_max]`.
pub fn hover_rotor_speed(vehicle: &Vehicle<f64>) -> f64 {
    let frame = &vehicle.airframe;
    (vehicle.hover_thrust() / (4.0 * frame.thrust_factor))
        .sqrt()
        .clamp(frame.min_rotor_speed, frame.max_rotor_speed)
}

/// A plant model the runner can drive: a [`Dynamics`] over its own named state, plus the
/// conversions to and from the controller's view of the vehicle.
pub trait Plant: Dynamics<Input = PlantInput> {
    /// Short name for logs: `"paper"` or `"rigid"`.
    const NAME: &'static str;
    /// The plant's parameters.
    fn params(&self) -> &PlantParams;
    /// The plant state for the controller-view state `start` (rotors, if any, at hover speed).
    fn initial_state(&self, start: &State<f64>) -> Self::State;
    /// The true state as the controller sees it: earth-frame position and velocity, Euler angles
    /// and Euler angle rates.
    fn observe(&self, x: &Self::State) -> State<f64>;
    /// The actual rotor speeds [rad/s] at `x` under the held input `u`.
    fn rotor_speed(&self, x: &Self::State, u: &PlantInput) -> Vector4<f64>;
    /// Sets the attitude to `attitude` [rad] and the angular rates to zero (ideal-attitude mode).
    fn impose_attitude(&self, x: &mut Self::State, attitude: &Vector3<f64>);
    /// `Ok` if every component of `x` is finite, else the first non-finite quantity.
    fn check_finite(&self, x: &Self::State) -> Result<(), Quantity>;
}

/// Sines and cosines of the Euler angles, computed once per derivative evaluation.
#[derive(Debug, Clone, Copy)]
pub(crate) struct EulerTrig {
    pub(crate) s_phi: f64,
    pub(crate) c_phi: f64,
    pub(crate) s_theta: f64,
    pub(crate) c_theta: f64,
    pub(crate) s_psi: f64,
    pub(crate) c_psi: f64,
}

impl EulerTrig {
    #[inline]
    pub(crate) fn new(attitude: &Vector3<f64>) -> Self {
        let (s_phi, c_phi) = attitude.x.sin_cos();
        let (s_theta, c_theta) = attitude.y.sin_cos();
        let (s_psi, c_psi) = attitude.z.sin_cos();
        Self {
            s_phi,
            c_phi,
            s_theta,
            c_theta,
            s_psi,
            c_psi,
        }
    }

    /// The body z axis in the earth frame, `R e3`, the third column of (2):
    ///
    /// ```text
    /// R e3 = [ cos(phi) sin(theta) cos(psi) + sin(phi) sin(psi) ]
    ///        [ cos(phi) sin(theta) sin(psi) - sin(phi) cos(psi) ]
    ///        [ cos(phi) cos(theta)                              ]
    /// ```
    #[inline]
    pub(crate) fn body_z(&self) -> Vector3<f64> {
        let cs = self.c_phi * self.s_theta;
        Vector3::new(
            cs * self.c_psi + self.s_phi * self.s_psi,
            cs * self.s_psi - self.s_phi * self.c_psi,
            self.c_phi * self.c_theta,
        )
    }
}

/// The translational dynamics (5), plus linear drag when `drag` is non-zero:
///
/// ```text
/// [Xddot, Yddot, Zddot] = R e3 u1 / m - g e3 - (c / m) (v - w)
/// ```
///
/// (5) is the earth-frame form of the Newton-Euler equation (4): `m Vdot^B + w^B x m V^B = F^B`
/// rotated by `R`.
#[inline]
pub(crate) fn translational_acceleration(
    params: &PlantParams,
    trig: &EulerTrig,
    thrust: f64,
    velocity: &Vector3<f64>,
    wind: &Vector3<f64>,
) -> Vector3<f64> {
    let vehicle = &params.vehicle;
    let inv_m = 1.0 / vehicle.mass;
    let mut a = trig.body_z() * (thrust * inv_m);
    a.z -= vehicle.gravity;
    if params.drag != Vector3::zeros() {
        a -= params.drag.component_mul(&(velocity - wind)) * inv_m;
    }
    a
}

/// `Ok` if the position, velocity, attitude and angular `rate` are finite, else the first
/// non-finite quantity: the checks every model's [`Plant::check_finite`] begins with.
#[inline]
pub(crate) fn finite_motion(
    position: &Vector3<f64>,
    velocity: &Vector3<f64>,
    attitude: &Vector3<f64>,
    rate: &Vector3<f64>,
) -> Result<(), Quantity> {
    finite_or(position, Quantity::Position)?;
    finite_or(velocity, Quantity::Velocity)?;
    finite_or(attitude, Quantity::Attitude)?;
    finite_or(rate, Quantity::AngularRate)
}

/// `Ok` if every component of `v` is finite, else `Err(quantity)`.
#[inline]
pub(crate) fn finite_or<const N: usize>(
    v: &nalgebra::SVector<f64, N>,
    quantity: Quantity,
) -> Result<(), Quantity> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(quantity)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A handful of roundings of O(1) numbers.
    const TIGHT: f64 = 1e-14;

    #[test]
    fn body_z_is_third_column_of_rotation() {
        let att = Vector3::new(0.3, -0.4, 1.1);
        let z = EulerTrig::new(&att).body_z();
        // R = Rz(psi) Ry(theta) Rx(phi), built independently with nalgebra.
        let r = nalgebra::Rotation3::from_euler_angles(att.x, att.y, att.z);
        let want = r * Vector3::z();
        assert!((z - want).norm() < TIGHT, "{z} vs {want}");
        assert!((z.norm() - 1.0).abs() < TIGHT);
    }

    #[test]
    fn hover_balances_gravity_and_drag_uses_air_velocity() {
        let mut p = PlantParams::paper();
        let trig = EulerTrig::new(&Vector3::zeros());
        let a = translational_acceleration(
            &p,
            &trig,
            p.vehicle.hover_thrust(),
            &Vector3::zeros(),
            &Vector3::zeros(),
        );
        assert!(a.norm() < TIGHT, "{a}");
        p.drag = Vector3::new(0.5, 0.5, 0.2);
        let v = Vector3::new(1.0, 0.0, 0.0);
        let w = Vector3::new(3.0, 0.0, 0.0);
        let a = translational_acceleration(&p, &trig, p.vehicle.hover_thrust(), &v, &w);
        // -c (v - w) / m = -0.5 * (1 - 3) / 1 = +1 m/s^2 along x.
        assert!((a - Vector3::new(1.0, 0.0, 0.0)).norm() < TIGHT, "{a}");
    }

    #[test]
    fn hover_rotor_speed_gives_hover_thrust() {
        let v = Vehicle::paper();
        let omega = hover_rotor_speed(&v);
        assert!(
            (4.0 * v.airframe.thrust_factor * omega * omega - v.hover_thrust()).abs()
                < TIGHT * 10.0
        );
        let input = PlantInput::hover(&v);
        assert_eq!(input.rotor_speed_cmd, Vector4::repeat(omega));
    }
}
