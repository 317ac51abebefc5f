//! The paper's simulation model (Section 4.1), the default plant: the position dynamics (5)
//! with the simplified attitude dynamics `phi'' = u2/Ixx`, `theta'' = u3/Iyy`, `psi'' = u4/Izz`
//! (no gyroscopic or centrifugal terms, no rotor dynamics: `u1..u4` act as commanded).

use crate::error::Quantity;
use crate::integrator::{Dynamics, impl_state_vector};
use crate::plant::{
    EulerTrig, Plant, PlantInput, PlantParams, finite_motion, translational_acceleration,
};
use nalgebra::{Vector3, Vector4};
use quadctl_core::State;

/// State of the paper model. Earth frame `E`, z up.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PaperState {
    /// Position `(X, Y, Z)` [m].
    pub position: Vector3<f64>,
    /// Velocity `(Xdot, Ydot, Zdot)` [m/s].
    pub velocity: Vector3<f64>,
    /// Euler angles `(phi, theta, psi)` [rad].
    pub attitude: Vector3<f64>,
    /// Euler angle rates `(phidot, thetadot, psidot)` [rad/s] (the model's rotational
    /// coordinates: it integrates the Euler angles directly).
    pub attitude_rate: Vector3<f64>,
}

impl_state_vector!(PaperState {
    position,
    velocity,
    attitude,
    attitude_rate
});

/// The paper's model. See the module documentation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperModel {
    params: PlantParams,
    /// `(1/Ixx, 1/Iyy, 1/Izz)` [1/(kg m^2)].
    inv_inertia: Vector3<f64>,
}

impl PaperModel {
    /// The model with parameters `params` (`params.vehicle` should pass `Vehicle::validate`).
    pub fn new(params: PlantParams) -> Self {
        Self {
            params,
            inv_inertia: params.vehicle.inertia.map(|i| 1.0 / i),
        }
    }
}

impl Dynamics for PaperModel {
    type State = PaperState;
    type Input = PlantInput;

    /// ```text
    /// P'     = V
    /// V'     = R e3 u1 / m - g e3 - (c / m)(V - w)         (5), drag optional
    /// Theta' = Thetadot
    /// Thetadot' = (u2 / Ixx, u3 / Iyy, u4 / Izz)          Section 4.1
    /// ```
    ///
    /// With [`PlantParams::freeze_attitude`] the last two are zero.
    #[inline]
    fn derivative(&self, _t: f64, x: &PaperState, u: &PlantInput) -> PaperState {
        let trig = EulerTrig::new(&x.attitude);
        let accel =
            translational_acceleration(&self.params, &trig, u.wrench.thrust, &x.velocity, &u.wind);
        let (attitude, attitude_rate) = if self.params.freeze_attitude {
            (Vector3::zeros(), Vector3::zeros())
        } else {
            (
                x.attitude_rate,
                u.wrench.torque.component_mul(&self.inv_inertia),
            )
        };
        PaperState {
            position: x.velocity,
            velocity: accel,
            attitude,
            attitude_rate,
        }
    }
}

impl Plant for PaperModel {
    const NAME: &'static str = "paper";

    fn params(&self) -> &PlantParams {
        &self.params
    }

    fn initial_state(&self, start: &State<f64>) -> PaperState {
        PaperState {
            position: start.position,
            velocity: start.velocity,
            attitude: start.attitude,
            attitude_rate: start.attitude_rate,
        }
    }

    #[inline]
    fn observe(&self, x: &PaperState) -> State<f64> {
        State {
            position: x.position,
            velocity: x.velocity,
            attitude: x.attitude,
            attitude_rate: x.attitude_rate,
        }
    }

    /// The model has no rotors: the speeds the mixer commands for the held wrench.
    #[inline]
    fn rotor_speed(&self, _x: &PaperState, u: &PlantInput) -> Vector4<f64> {
        u.rotor_speed_cmd
    }

    fn impose_attitude(&self, x: &mut PaperState, attitude: &Vector3<f64>) {
        x.attitude = *attitude;
        x.attitude_rate = Vector3::zeros();
    }

    #[inline]
    fn check_finite(&self, x: &PaperState) -> Result<(), Quantity> {
        finite_motion(&x.position, &x.velocity, &x.attitude, &x.attitude_rate)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrator::{Integrator, Rk4};
    use quadctl_core::{Vehicle, Wrench};

    /// RK4 is exact for polynomial solutions of degree <= 4; what remains is rounding, a few
    /// hundred ulps of O(1) numbers after a thousand steps.
    const ROUNDING: f64 = 1e-11;

    fn input(thrust: f64, torque: Vector3<f64>) -> PlantInput {
        PlantInput::still_air(Wrench { thrust, torque }, Vector4::zeros())
    }

    #[test]
    fn hover_is_an_equilibrium() {
        let m = PaperModel::new(PlantParams::paper());
        let x0 = PaperState {
            position: Vector3::new(1.0, 2.0, 3.0),
            ..Default::default()
        };
        let u = input(Vehicle::<f64>::paper().hover_thrust(), Vector3::zeros());
        let mut x = x0;
        let mut rk4 = Rk4::new();
        for k in 0..1000 {
            rk4.step(&m, k as f64 * 1e-3, &mut x, &u, 1e-3);
        }
        assert!((x.position - x0.position).norm() < ROUNDING);
        assert!(x.velocity.norm() < ROUNDING);
    }

    /// A constant roll torque from rest: `phi(t) = u2 t^2 / (2 Ixx)` (a quadratic, which RK4
    /// integrates exactly); a constant excess thrust at level attitude: `z(t) = a t^2 / 2`.
    #[test]
    fn constant_inputs_give_the_known_quadratics() {
        let m = PaperModel::new(PlantParams::paper());
        let v = Vehicle::<f64>::paper();
        let u2 = 1e-4;
        // Roll torque only: the attitude is exact; z keeps hover only while cos(phi) ~ 1.
        let u = input(v.hover_thrust() + 1.0, Vector3::new(u2, 0.0, 0.0));
        let mut x = PaperState::default();
        let mut rk4 = Rk4::new();
        let (dt, n) = (1e-3, 100);
        for k in 0..n {
            rk4.step(&m, k as f64 * dt, &mut x, &u, dt);
        }
        let t = n as f64 * dt;
        let phi = u2 * t * t / (2.0 * v.inertia.x);
        assert!(
            (x.attitude.x - phi).abs() < ROUNDING,
            "{} vs {phi}",
            x.attitude.x
        );
        assert!((x.attitude_rate.x - u2 * t / v.inertia.x).abs() < ROUNDING);
        // Thrust excess 1 N on 1 kg while phi <= 2.2e-3 rad: z = t^2/2 to within
        // (1 - cos phi) * 10.8 * t^2 / 2 < 3e-7.
        assert!(
            (x.position.z - t * t / 2.0).abs() < 3e-7,
            "{}",
            x.position.z
        );
        // The roll tilts the thrust towards -y (R e3 has -sin(phi) along y at psi = 0).
        assert!(x.position.y < 0.0);
    }

    #[test]
    fn frozen_attitude_ignores_torque() {
        let params = PlantParams {
            freeze_attitude: true,
            ..PlantParams::paper()
        };
        let m = PaperModel::new(params);
        let mut x = PaperState::default();
        m.impose_attitude(&mut x, &Vector3::new(0.1, 0.2, 0.0));
        let u = input(10.0, Vector3::new(1.0, 1.0, 1.0));
        let mut rk4 = Rk4::new();
        for k in 0..10 {
            rk4.step(&m, k as f64 * 1e-3, &mut x, &u, 1e-3);
        }
        assert_eq!(x.attitude, Vector3::new(0.1, 0.2, 0.0));
        assert_eq!(x.attitude_rate, Vector3::zeros());
    }

    #[test]
    fn non_finite_is_reported_by_quantity() {
        let m = PaperModel::new(PlantParams::paper());
        let mut x = PaperState::default();
        assert_eq!(m.check_finite(&x), Ok(()));
        x.attitude_rate.y = f64::INFINITY;
        assert_eq!(m.check_finite(&x), Err(Quantity::AngularRate));
        x.velocity.x = f64::NAN;
        assert_eq!(m.check_finite(&x), Err(Quantity::Velocity));
    }
}
