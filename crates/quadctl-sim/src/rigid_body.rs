//! The rigid-body model: Newton-Euler (4) written in the earth frame, Euler's equations with the
//! gyroscopic terms, the kinematics (1)-(3), and first-order rotor dynamics driven through the
//! mixer (52).
//!
//! ```text
//! P'     = V
//! V'     = R(Theta) e3 u1 / m - g e3 - (c / m)(V - w)                      (4) in E, i.e. (5)
//! Theta' = T(Theta) omega                                                 (1), (3)
//! I omega' = tau - omega x (I omega) + J Omega_r (omega x e3)            Euler + rotor gyro
//! tau_m Omega_i' = clamp(Omega_cmd,i, 0, Omega_max) - Omega_i            rotor lag
//! (u1, tau) = (52) of Omega_i^2,   Omega_r = Omega_1 + Omega_3 - Omega_2 - Omega_4
//! ```
//!
//! Sign of the gyroscopic term: (52) gives rotors 1 and 3 a positive yaw reaction torque
//! `+d Omega^2`, so they spin about `-z_B` (the reaction on the body opposes the spin), and the
//! rotors' angular momentum relative to the body is `h_r = -J Omega_r e3`. Euler's equation of
//! the body with spinning rotors, `I omega' + omega x (I omega + h_r) = tau` (rotor
//! accelerations neglected, as usual), gives `-omega x h_r = J Omega_r (omega x e3) =
//! J Omega_r (q, -p, 0)`. This matches the roll/pitch terms of Bouabdallah and Siegwart (2007)
//! for their opposite definition of `Omega_r`.

use crate::error::Quantity;
use crate::integrator::{Dynamics, impl_state_vector};
use crate::plant::{
    EulerTrig, Plant, PlantInput, PlantParams, finite_motion, finite_or, hover_rotor_speed,
    translational_acceleration,
};
use nalgebra::{Matrix3, Vector3, Vector4};
use quadctl_core::State;
use quadctl_core::mixer::Mixer;

/// State of the rigid-body model.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RigidState {
    /// Position `(X, Y, Z)` of the centre of mass in the earth frame [m].
    pub position: Vector3<f64>,
    /// Velocity in the earth frame [m/s] (`R V^B`, (1)).
    pub velocity: Vector3<f64>,
    /// Euler angles `(phi, theta, psi)` [rad], ZYX as in (2).
    pub attitude: Vector3<f64>,
    /// Body angular velocity `omega^B = (p, q, r)` [rad/s].
    pub body_rate: Vector3<f64>,
    /// Rotor speeds `(Omega_1, .., Omega_4)` [rad/s], in `[0, Omega_max]`.
    pub rotor_speed: Vector4<f64>,
}

impl_state_vector!(RigidState {
    position,
    velocity,
    attitude,
    body_rate,
    rotor_speed
});

/// The angle-rates matrix `T` of (3): `Theta' = T omega^B`.
///
/// ```text
///     [ 1  sin(phi) tan(theta)   cos(phi) tan(theta) ]
/// T = [ 0  cos(phi)              -sin(phi)           ]
///     [ 0  sin(phi) / cos(theta) cos(phi) / cos(theta) ]
/// ```
///
/// Singular at `theta = +-pi/2` (gimbal lock); the result is then non-finite, which the runner
/// reports as a diverged attitude.
#[rustfmt::skip]
pub fn euler_rate_matrix(attitude: &Vector3<f64>) -> Matrix3<f64> {
    let (s_phi, c_phi) = attitude.x.sin_cos();
    let (s_theta, c_theta) = attitude.y.sin_cos();
    let t_theta = s_theta / c_theta;
    Matrix3::new(
        1.0, s_phi * t_theta, c_phi * t_theta,
        0.0, c_phi,           -s_phi,
        0.0, s_phi / c_theta, c_phi / c_theta,
    )
}

/// The rigid-body model. See the module documentation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidBody {
    params: PlantParams,
    /// (52) with the true vehicle's `l`, `b`, `d`.
    mixer: Mixer<f64>,
    inv_inertia: Vector3<f64>,
    inv_tau: f64,
}

impl RigidBody {
    /// The model with parameters `params` (`params.vehicle` should pass `Vehicle::validate` and
    /// `params.rotor_time_constant` be > 0).
    pub fn new(params: PlantParams) -> Self {
        Self {
            params,
            mixer: Mixer::new(&params.vehicle),
            inv_inertia: params.vehicle.inertia.map(|i| 1.0 / i),
            inv_tau: 1.0 / params.rotor_time_constant,
        }
    }
}

impl Dynamics for RigidBody {
    type State = RigidState;
    type Input = PlantInput;

    /// See the module documentation for the equations.
    #[inline]
    fn derivative(&self, _t: f64, x: &RigidState, u: &PlantInput) -> RigidState {
        let vehicle = &self.params.vehicle;
        let w_sq = x.rotor_speed.component_mul(&x.rotor_speed);
        let wrench = self.mixer.wrench(&w_sq);
        let trig = EulerTrig::new(&x.attitude);
        let accel =
            translational_acceleration(&self.params, &trig, wrench.thrust, &x.velocity, &u.wind);

        let frame = &vehicle.airframe;
        let (omega_min, omega_max) = (frame.min_rotor_speed, frame.max_rotor_speed);
        let target = u.rotor_speed_cmd.map(|w| w.clamp(omega_min, omega_max));
        let rotor_accel = (target - x.rotor_speed) * self.inv_tau;

        let (attitude, body_accel) = if self.params.freeze_attitude {
            (Vector3::zeros(), Vector3::zeros())
        } else {
            let w = &x.body_rate;
            let i = &vehicle.inertia;
            let i_omega = i.component_mul(w);
            let omega_r = frame.residual_speed(&x.rotor_speed);
            let gyro = Vector3::new(w.y, -w.x, 0.0) * (vehicle.rotor_inertia * omega_r);
            let torque = wrench.torque - w.cross(&i_omega) + gyro;
            (
                euler_rate_matrix(&x.attitude) * w,
                torque.component_mul(&self.inv_inertia),
            )
        };
        RigidState {
            position: x.velocity,
            velocity: accel,
            attitude,
            body_rate: body_accel,
            rotor_speed: rotor_accel,
        }
    }
}

impl Plant for RigidBody {
    const NAME: &'static str = "rigid";

    fn params(&self) -> &PlantParams {
        &self.params
    }

    /// Body rates from the Euler angle rates, `omega = T^-1 Theta'`; rotors at hover speed.
    fn initial_state(&self, start: &State<f64>) -> RigidState {
        let t = euler_rate_matrix(&start.attitude);
        let body_rate = t
            .try_inverse()
            .map_or(Vector3::zeros(), |ti| ti * start.attitude_rate);
        RigidState {
            position: start.position,
            velocity: start.velocity,
            attitude: start.attitude,
            body_rate,
            rotor_speed: Vector4::repeat(hover_rotor_speed(&self.params.vehicle)),
        }
    }

    /// Euler angle rates from body rates with `T` (3).
    #[inline]
    fn observe(&self, x: &RigidState) -> State<f64> {
        State {
            position: x.position,
            velocity: x.velocity,
            attitude: x.attitude,
            attitude_rate: euler_rate_matrix(&x.attitude) * x.body_rate,
        }
    }

    #[inline]
    fn rotor_speed(&self, x: &RigidState, _u: &PlantInput) -> Vector4<f64> {
        x.rotor_speed
    }

    fn impose_attitude(&self, x: &mut RigidState, attitude: &Vector3<f64>) {
        x.attitude = *attitude;
        x.body_rate = Vector3::zeros();
    }

    #[inline]
    fn check_finite(&self, x: &RigidState) -> Result<(), Quantity> {
        finite_motion(&x.position, &x.velocity, &x.attitude, &x.body_rate)?;
        finite_or(&x.rotor_speed, Quantity::RotorSpeed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrator::{Integrator, Rk4};
    use quadctl_core::{Vehicle, Wrench};

    /// Rounding of O(1)..O(100) numbers over up to a few thousand RK4 steps.
    const ROUNDING: f64 = 1e-9;

    fn input_speeds(speeds: Vector4<f64>) -> PlantInput {
        PlantInput::still_air(Wrench::zero(), speeds)
    }

    fn run(model: &RigidBody, x: &mut RigidState, u: &PlantInput, dt: f64, n: usize) {
        let mut rk4 = Rk4::new();
        for k in 0..n {
            rk4.step(model, k as f64 * dt, x, u, dt);
        }
    }

    /// The paper's vehicle with `J = 0` (no gyroscopic rotor term): a free rigid body.
    fn without_rotor_inertia() -> (PlantParams, RigidBody) {
        let params = PlantParams {
            vehicle: Vehicle {
                rotor_inertia: 0.0,
                ..Vehicle::paper()
            },
            ..PlantParams::paper()
        };
        (params, RigidBody::new(params))
    }

    #[test]
    fn euler_rate_matrix_maps_body_rates() {
        // At level attitude T = I; at roll phi a body yaw rate r gives thetadot = -sin(phi) r.
        let t0 = euler_rate_matrix(&Vector3::zeros());
        assert!((t0 - Matrix3::identity()).norm() < 1e-15);
        let phi = 0.3;
        let t = euler_rate_matrix(&Vector3::new(phi, 0.0, 0.0));
        let rates = t * Vector3::new(0.0, 0.0, 2.0);
        assert!((rates - Vector3::new(0.0, -2.0 * phi.sin(), 2.0 * phi.cos())).norm() < 1e-15);
    }

    /// Euler angle rates from `T` agree with a finite difference of the attitude along a
    /// tumbling motion (no torque: a free rigid body).
    #[test]
    fn kinematics_agree_with_attitude_finite_difference() {
        // Central difference over 2h = 2e-5 s: O(h^2 |Theta'''|) ~ 1e-10 * 1e3 plus rounding
        // eps / h ~ 1e-11.
        const FD_TOL: f64 = 1e-6;
        let (_, model) = without_rotor_inertia();
        let mut x = RigidState {
            attitude: Vector3::new(0.2, -0.3, 0.5),
            body_rate: Vector3::new(1.0, -2.0, 0.5),
            ..Default::default()
        };
        let u = input_speeds(Vector4::zeros());
        run(&model, &mut x, &u, 1e-4, 100);
        let h = 1e-5;
        let (mut a, mut b) = (x, x);
        let mut rk4 = Rk4::new();
        rk4.step(&model, 0.0, &mut a, &u, h);
        // Backward in time: a step of -h.
        rk4.step(&model, 0.0, &mut b, &u, -h);
        let fd = (a.attitude - b.attitude) / (2.0 * h);
        let rates = model.observe(&x).attitude_rate;
        assert!((fd - rates).norm() < FD_TOL, "{fd} vs {rates}");
    }

    /// A torque-free body with `J = 0` keeps its rotational kinetic energy `w^T I w / 2` and
    /// the norm of its angular momentum `|I w|` (Euler's equations are exact invariants of
    /// these; RK4 at h = 1e-4 drifts by O(h^4) per unit time).
    #[test]
    fn torque_free_body_conserves_energy_and_momentum() {
        const DRIFT: f64 = 1e-9;
        let (params, model) = without_rotor_inertia();
        let i = params.vehicle.inertia;
        let mut x = RigidState {
            body_rate: Vector3::new(3.0, 0.1, 2.0),
            ..Default::default()
        };
        let e0 = x.body_rate.dot(&i.component_mul(&x.body_rate));
        let h0 = i.component_mul(&x.body_rate).norm();
        run(
            &model,
            &mut x,
            &input_speeds(Vector4::zeros()),
            1e-4,
            10_000,
        );
        let e1 = x.body_rate.dot(&i.component_mul(&x.body_rate));
        let h1 = i.component_mul(&x.body_rate).norm();
        assert!(((e1 - e0) / e0).abs() < DRIFT, "energy {e0} -> {e1}");
        assert!(((h1 - h0) / h0).abs() < DRIFT, "momentum {h0} -> {h1}");
    }

    /// Rotors follow `tau Omega' = Omega_cmd - Omega`: after one time constant from rest the
    /// speed is `(1 - e^-1)` of the (clamped) command.
    #[test]
    fn rotor_lag_and_clamp() {
        // RK4 with h/tau = 0.005 on a linear ODE: relative error ~ (h/tau)^4 / 120 * 200 steps.
        const LAG_TOL: f64 = 1e-9;
        let params = PlantParams {
            freeze_attitude: true,
            ..PlantParams::paper()
        };
        let model = RigidBody::new(params);
        let tau = params.rotor_time_constant;
        let omax = params.vehicle.airframe.max_rotor_speed;
        let mut x = RigidState::default();
        let cmd = Vector4::new(100.0, 200.0, 2.0 * omax, -50.0);
        let dt = 1e-4;
        run(
            &model,
            &mut x,
            &input_speeds(cmd),
            dt,
            (tau / dt).round() as usize,
        );
        let k = 1.0 - (-1.0f64).exp();
        let want = Vector4::new(100.0 * k, 200.0 * k, omax * k, 0.0);
        assert!(
            (x.rotor_speed - want).norm() < LAG_TOL * omax,
            "{} vs {want}",
            x.rotor_speed
        );
    }

    /// Hover rotor speeds hold the vehicle: no drift over 2 s.
    #[test]
    fn hover_is_an_equilibrium() {
        let model = RigidBody::new(PlantParams::paper());
        let mut x = model.initial_state(&State::at_rest(Vector3::new(0.0, 0.0, 1.0)));
        let u = PlantInput::hover(&model.params().vehicle);
        run(&model, &mut x, &u, 1e-3, 2000);
        assert!((x.position - Vector3::new(0.0, 0.0, 1.0)).norm() < ROUNDING);
        assert!(x.body_rate.norm() < ROUNDING && x.attitude.norm() < ROUNDING);
    }

    /// The gyroscopic term: with `Omega_r != 0` and a pure roll rate `p`, the pitch acceleration
    /// is `-J Omega_r p / Iyy` (and nothing else acts: no torque, `Ixx = Iyy`).
    #[test]
    fn gyroscopic_torque_sign_and_size() {
        let params = PlantParams::paper();
        let model = RigidBody::new(params);
        let v = params.vehicle;
        // Rotors 1 and 3 faster: Omega_r = 2 * 20 = 40 rad/s. Keep them there (command = state)
        // and keep the yaw torque out of the check by looking only at q'.
        let speeds = Vector4::new(300.0, 280.0, 300.0, 280.0);
        let x = RigidState {
            body_rate: Vector3::new(1.5, 0.0, 0.0),
            rotor_speed: speeds,
            ..Default::default()
        };
        let d = model.derivative(0.0, &x, &input_speeds(speeds));
        let want = -v.rotor_inertia * 40.0 * 1.5 / v.inertia.y;
        assert!(
            (d.body_rate.y - want).abs() < 1e-12,
            "{} vs {want}",
            d.body_rate.y
        );
        assert!(d.body_rate.x.abs() < 1e-12);
        assert_eq!(d.rotor_speed, Vector4::zeros());
    }
}
