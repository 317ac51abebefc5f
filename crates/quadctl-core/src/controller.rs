//! The cascade of Figure 2: position law -> reference attitude -> attitude PID -> mixer (52),
//! one call per tick.

use crate::attitude::Measurement;
use crate::command::{Command, Diagnostics, Flags, PositionOutput, Wrench};
use crate::design::Design;
use crate::error::DesignError;
use crate::guard::{clamp_tilt, screen};
use crate::integral::{PositionIntegrator, WINDUP_FLAGS};
use crate::mixer::Mixer;
use crate::pid::{AttitudePid, AttitudePidConfig, AttitudeSpec};
use crate::position::{LawKind, PositionController, PositionLaw};
use crate::real::Real;
use crate::state::Reference;
use nalgebra::{Vector2, Vector3, Vector4};

/// The full controller: a position law `L` (the inverse optimal law by default), the attitude PID
/// of Section 4.1 and the mixer (52).
///
/// ```
/// use quadctl_core::{Controller, Flags, Reference, State};
/// use nalgebra::Vector3;
/// let mut ctl = Controller::<f64>::paper().unwrap();
/// let state = State::at_rest(Vector3::zeros());
/// let target = Reference::setpoint(Vector3::new(1.0, 1.0, 1.0));
/// let cmd = ctl.step(&state, &target, 1e-3);
/// assert!(cmd.wrench.thrust > 9.806); // climbing
/// assert!(!cmd.diagnostics.flags.contains(Flags::SAFE_COMMAND));
/// ```
#[derive(Debug, Clone, Copy)]
pub struct Controller<T, L = PositionController<T>> {
    law: L,
    pid: AttitudePid<T>,
    mixer: Mixer<T>,
    /// The position-error integrator (used only when the law has integral action).
    integrator: PositionIntegrator<T>,
    /// The previous tick saturated a rotor: hold the PID integrators (anti-windup).
    saturated: bool,
    /// The previous tick hit a limit ([`WINDUP_FLAGS`]): hold the position integrator.
    limited: bool,
}

impl<T: Real> Controller<T, PositionController<T>> {
    /// The paper's cascade: inverse optimal law (Table 1, `Q = I`), Table 1 PID.
    pub fn paper() -> Result<Self, DesignError> {
        Self::with_law(
            LawKind::InverseOptimal,
            &Design::paper(),
            AttitudePidConfig::paper(),
        )
    }

    /// The cascade for flying `vehicle`: [`Design::for_vehicle`] (integral action and
    /// feed-forward on, limits from the vehicle) and
    /// [`AttitudePidConfig::for_vehicle`] with the default [`AttitudeSpec`].
    ///
    /// ```
    /// use quadctl_core::{Controller, PositionLaw, Vehicle};
    /// let ctl = Controller::<f32>::for_vehicle(&Vehicle::hummingbird()).unwrap();
    /// assert!(ctl.law().limits().actuator.max_thrust < 0.81 * Vehicle::<f32>::hummingbird().airframe.max_thrust());
    /// ```
    pub fn for_vehicle(vehicle: &crate::Vehicle<T>) -> Result<Self, DesignError> {
        let design = Design::for_vehicle(vehicle)?;
        let attitude = AttitudePidConfig::for_vehicle(
            vehicle,
            design.limits.actuator.max_thrust,
            &AttitudeSpec::default(),
        )?;
        Self::with_law(LawKind::InverseOptimal, &design, attitude)
    }

    /// A cascade with the chosen position law designed from `design`.
    pub fn with_law(
        kind: LawKind,
        design: &Design<T>,
        attitude: AttitudePidConfig<T>,
    ) -> Result<Self, DesignError> {
        Self::new(PositionController::from_design(kind, design)?, attitude)
    }
}

impl<T: Real, L: PositionLaw<T>> Controller<T, L> {
    /// A cascade around any position law.
    pub fn new(law: L, attitude: AttitudePidConfig<T>) -> Result<Self, DesignError> {
        attitude.validate()?;
        let mixer = Mixer::new(law.vehicle());
        Ok(Self {
            law,
            pid: AttitudePid::new(attitude),
            mixer,
            integrator: PositionIntegrator::default(),
            saturated: false,
            limited: false,
        })
    }

    /// The position law.
    pub fn law(&self) -> &L {
        &self.law
    }

    /// The mixer.
    pub fn mixer(&self) -> &Mixer<T> {
        &self.mixer
    }

    /// The position-error integrals `(int e_x, int e_y, int e_z)` [m s] (zero without integral
    /// action).
    pub fn position_integral(&self) -> Vector3<T> {
        self.integrator.value()
    }

    /// Clears the PID integrators, the position integrals and their memory.
    pub fn reset(&mut self) {
        self.pid.reset();
        self.integrator.reset();
        self.saturated = false;
        self.limited = false;
    }

    /// One tick: cannot fail, never allocates, never returns NaN or Inf.
    ///
    /// `measurement` is a [`crate::State`] (Euler angles: the attitude's trigonometry is computed
    /// here) or an [`crate::EstimatedState`] (from a quaternion or rotation: the trigonometry
    /// comes with it, and the tick does no `sin`/`cos` on the attitude).
    ///
    /// Non-finite inputs, inputs beyond [`crate::Limits`] or `dt` outside `(0, max_dt]` give the
    /// safe command: hover thrust `m g` (within the thrust limits), zero torque, the PID state
    /// untouched, flagged [`Flags::SAFE_COMMAND`] plus the reason.
    pub fn step<M: Measurement<T>>(
        &mut self,
        measurement: &M,
        reference: &Reference<T>,
        dt: T,
    ) -> Command<T> {
        let limits = *self.law.limits();
        let state = measurement.state();
        let mut bad = screen(state, reference, dt, &limits);
        if M::TRIG_FROM_ANGLES && !bad.is_empty() {
            // The screen flags a non-finite angle itself, so the trigonometry of these angles
            // (finite wherever they are) could add no flag: skip it.
            return self.safe_command(bad | Flags::SAFE_COMMAND);
        }
        let trig = measurement.trig();
        if !trig.is_finite() {
            bad.insert(Flags::NON_FINITE_INPUT);
        }
        if !bad.is_empty() {
            return self.safe_command(bad | Flags::SAFE_COMMAND);
        }
        // Integral action: integrate P - P_d unless the previous tick hit a limit.
        let mut integral_held = false;
        if let Some(limit) = self.law.integral_limit() {
            let error = state.position - reference.position;
            integral_held = self.integrator.update(&error, dt, &limit, self.limited);
        }
        let out = self
            .law
            .evaluate(state, &trig, reference, &self.integrator.value());
        let mut flags = out.flags;
        if integral_held {
            flags.insert(Flags::POSITION_INTEGRAL_HELD);
        }
        let roll_ref = clamp_tilt(out.roll_ref, limits.actuator.max_tilt, &mut flags);
        let pitch_ref = clamp_tilt(out.pitch_ref, limits.actuator.max_tilt, &mut flags);
        let attitude_ref = Vector3::new(roll_ref, pitch_ref, reference.yaw);
        let pid = self.pid.update(
            &attitude_ref,
            &state.attitude,
            &state.attitude_rate,
            dt,
            self.saturated,
        );
        if pid.integrator_clamped {
            flags.insert(Flags::INTEGRATOR_CLAMPED);
        }
        let wrench = Wrench {
            thrust: out.thrust,
            torque: pid.torque,
        };
        self.finish(wrench, out, attitude_ref, pid.error, flags)
    }

    fn finish(
        &mut self,
        wrench: Wrench<T>,
        position: PositionOutput<T>,
        attitude_ref: Vector3<T>,
        attitude_error: Vector3<T>,
        mut flags: Flags,
    ) -> Command<T> {
        let mix = self.mixer.mix(&wrench);
        self.saturated = mix.saturated;
        if mix.saturated {
            flags.insert(Flags::ROTOR_SATURATED);
        }
        self.limited = flags.intersects(WINDUP_FLAGS);
        Command {
            wrench,
            rotor_speed_sq: mix.rotor_speed_sq,
            diagnostics: Diagnostics {
                position,
                attitude_ref,
                attitude_error,
                achieved: mix.achieved,
                residual: mix.residual,
                flags,
            },
        }
    }

    #[cold]
    fn safe_command(&mut self, flags: Flags) -> Command<T> {
        let limits = self.law.limits();
        let vehicle = self.law.vehicle();
        let thrust = vehicle
            .hover_thrust()
            .max(limits.actuator.min_thrust)
            .min(limits.actuator.max_thrust);
        let position = PositionOutput {
            thrust,
            roll_ref: T::zero(),
            pitch_ref: T::zero(),
            chi_z: Vector2::zeros(),
            chi_p: Vector4::zeros(),
            lyapunov_z: T::zero(),
            lyapunov_p: T::zero(),
            v1: T::zero(),
            u_p: Vector2::zeros(),
            gamma_alt: T::zero(),
            gamma_pos: T::zero(),
            integral: self.integrator.value(),
            flags,
        };
        let wrench = Wrench {
            thrust,
            torque: Vector3::zeros(),
        };
        let (saturated, limited) = (self.saturated, self.limited);
        let cmd = self.finish(wrench, position, Vector3::zeros(), Vector3::zeros(), flags);
        self.saturated = saturated;
        self.limited = limited;
        cmd
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::position::ioc::InverseOptimal;
    use crate::position::lqr::LqrPosition;
    use crate::state::State;

    const TOL: f64 = 1e-12;

    #[test]
    fn hover_at_the_setpoint_gives_m_g_and_zero_torque() {
        for kind in LawKind::ALL {
            let mut ctl =
                Controller::<f64>::with_law(kind, &Design::paper(), AttitudePidConfig::paper())
                    .unwrap();
            let p = nalgebra::Vector3::new(1.0, 1.0, 1.0);
            for _ in 0..10 {
                let cmd = ctl.step(&State::at_rest(p), &Reference::setpoint(p), 1e-3);
                assert!((cmd.wrench.thrust - 9.806).abs() < TOL, "{kind:?}");
                assert!(cmd.wrench.torque.amax() < TOL, "{kind:?}");
                let w = cmd.rotor_speed_sq;
                assert!((w.max() - w.min()).abs() < 1e-9 * w.max());
                assert!((4.0 * 3.13e-5 * w[0] - 9.806).abs() < 1e-9);
                assert!(cmd.diagnostics.flags.is_empty());
                assert!(cmd.diagnostics.residual.thrust.abs() < TOL);
            }
        }
    }

    #[test]
    fn bad_inputs_give_the_flagged_safe_command() {
        let mut ctl = Controller::<f32>::paper().unwrap();
        let ok = State::at_rest(nalgebra::Vector3::zeros());
        let target = Reference::setpoint(nalgebra::Vector3::new(1.0, 1.0, 1.0));
        let mut nan = ok;
        nan.velocity.y = f32::NAN;
        let mut huge = ok;
        huge.position.x = 1e30;
        let cases: [(State<f32>, f32, Flags); 4] = [
            (nan, 1e-3, Flags::NON_FINITE_INPUT),
            (huge, 1e-3, Flags::INPUT_OUT_OF_BOUNDS),
            (ok, 0.0, Flags::BAD_DT),
            (ok, f32::NAN, Flags::BAD_DT),
        ];
        for (state, dt, why) in cases {
            let cmd = ctl.step(&state, &target, dt);
            let f = cmd.diagnostics.flags;
            assert!(f.contains(Flags::SAFE_COMMAND | why), "{f:?}");
            assert_eq!(cmd.wrench.torque, nalgebra::Vector3::zeros());
            assert!((cmd.wrench.thrust - 9.806).abs() < 1e-5);
        }
        let mut bad_ref = target;
        bad_ref.yaw = f32::INFINITY;
        let cmd = ctl.step(&ok, &bad_ref, 1e-3);
        assert!(cmd.diagnostics.flags.contains(Flags::NON_FINITE_INPUT));
    }

    #[test]
    fn laws_swap_with_one_line() {
        let p = nalgebra::Vector3::new(0.5, 0.0, 0.0);
        let state = State::at_rest(nalgebra::Vector3::zeros());
        let mut ioc = Controller::new(
            InverseOptimal::<f64>::paper().unwrap(),
            AttitudePidConfig::paper(),
        )
        .unwrap();
        let mut lqr = Controller::new(
            LqrPosition::<f64>::paper().unwrap(),
            AttitudePidConfig::paper(),
        )
        .unwrap();
        let a = ioc.step(&state, &Reference::setpoint(p), 1e-3);
        let b = lqr.step(&state, &Reference::setpoint(p), 1e-3);
        // Both pitch forward (negative x error), by different amounts (exact vs small-angle inversion).
        assert!(a.diagnostics.attitude_ref.y > 0.0 && b.diagnostics.attitude_ref.y > 0.0);
        assert!((a.diagnostics.attitude_ref.y - b.diagnostics.attitude_ref.y).abs() > 1e-3);
    }

    /// At hover the LQR on the hover linearisation and the inverse optimal law have the same
    /// weights, so the same gain: K = [k_p; k_z] rearranged.
    #[test]
    fn lqr_gain_equals_the_inverse_optimal_gain_at_hover() {
        let lqr = LqrPosition::<f64>::paper().unwrap();
        let ioc = InverseOptimal::<f64>::paper().unwrap();
        let (kp, kz) = (
            ioc.gains().k_p.fixed_columns::<4>(2).into_owned(),
            ioc.gains().k_z.fixed_columns::<2>(1).into_owned(),
        );
        let k = lqr.gain();
        // rows x, y of K over [e_x, e_y, e_z, ev_x, ev_y, ev_z]
        let cols = [0usize, 1, 3, 4];
        for row in 0..2 {
            for (j, &c) in cols.iter().enumerate() {
                assert!(
                    (k[(row, c)] - kp[(row, j)]).abs() < 1e-9 * kp.amax(),
                    "K={k}"
                );
            }
        }
        assert!((k[(2, 2)] - kz[0]).abs() < 1e-9 * kz.amax());
        assert!((k[(2, 5)] - kz[1]).abs() < 1e-9 * kz.amax());
    }

    /// An estimator's quaternion (or rotation) and body rates give the Euler path's command, to
    /// 1e-12, for every law, through the state alone ([`State::from_quaternion`], trigonometry
    /// recomputed from the angles) and with the rotation's trigonometry
    /// ([`crate::EstimatedState`], no trigonometry on the attitude in the tick). Attitudes cover
    /// every yaw quadrant, yaw near +-pi and large tilts.
    #[test]
    fn quaternion_state_gives_the_euler_command() {
        use crate::attitude::EstimatedState;
        let body_rate = nalgebra::Vector3::new(0.4, -0.2, 0.9);
        let p = nalgebra::Vector3::new(0.1, -0.2, 0.3);
        let v = nalgebra::Vector3::new(0.5, 0.1, -0.2);
        let target = Reference::setpoint(nalgebra::Vector3::new(1.0, 1.0, 1.0));
        // The last five put each angle in every interval of the `atan2` reduction
        // (`|tan|` below tan(1/4), around 1/2, 1, 2 and beyond 4) and on the bounds.
        let attitudes: [(f64, f64, f64); 11] = [
            (0.2, -0.3, 1.1),
            (-0.4, 0.5, -2.0),
            (0.05, 0.02, core::f64::consts::PI - 1e-3),
            (0.1, -0.1, 1e-4 - core::f64::consts::PI),
            (0.9, -0.8, 2.5),
            (0.0, 0.0, 0.0),
            (0.25, -0.6245, 0.9463),
            (-0.5, 0.8, -1.2),
            (1.1, -1.35, 0.24),
            (-1.4, 0.26, -2.9),
            (0.0, 1.0, 1.3258),
        ];
        let close = |a: &Command<f64>, b: &Command<f64>, what: &dyn core::fmt::Debug| {
            assert!(
                (a.wrench.thrust - b.wrench.thrust).abs() < 1e-12,
                "{what:?}: {a:?} {b:?}"
            );
            assert!(
                (a.wrench.torque - b.wrench.torque).amax() < 1e-12,
                "{what:?}: {:?} {:?}",
                a.wrench,
                b.wrench
            );
            assert!(
                (a.rotor_speed_sq - b.rotor_speed_sq).amax() < 1e-12 * b.rotor_speed_sq.amax(),
                "{what:?}"
            );
            let (da, db) = (&a.diagnostics, &b.diagnostics);
            assert!(
                (da.attitude_ref - db.attitude_ref).amax() < 1e-12,
                "{what:?}"
            );
            assert!(
                (da.attitude_error - db.attitude_error).amax() < 1e-12,
                "{what:?}"
            );
            assert!(
                (da.position.u_p - db.position.u_p).amax() < 1e-12,
                "{what:?}"
            );
            assert_eq!(da.flags, db.flags, "{what:?}");
        };
        for (phi, theta, psi) in attitudes {
            let q = nalgebra::UnitQuaternion::from_euler_angles(phi, theta, psi);
            let r = q.to_rotation_matrix().into_inner();
            let euler = State {
                position: p,
                velocity: v,
                attitude: nalgebra::Vector3::new(phi, theta, psi),
                attitude_rate: crate::state::euler_rates(phi, theta, &body_rate),
            };
            let quat = State::from_quaternion(p, v, q.quaternion(), body_rate);
            // Not normalised, and of the other sign: the same rotation.
            let scaled = q.into_inner() * -2.5;
            let fast = EstimatedState::from_quaternion(p, v, &scaled, body_rate);
            let fast_r = EstimatedState::from_rotation(p, v, &r, body_rate);
            let designs = [
                (
                    LawKind::InverseOptimal,
                    Design::for_vehicle(&crate::Vehicle::paper()),
                ),
                (
                    LawKind::InverseOptimal,
                    Design::for_vehicle(&crate::Vehicle::hummingbird()),
                ),
                (LawKind::InverseOptimal, Ok(Design::paper())),
                (LawKind::Lqr, Ok(Design::paper())),
                (LawKind::LqrTilt, Ok(Design::paper())),
                (LawKind::Pd, Ok(Design::paper())),
            ];
            for (kind, design) in designs {
                let design = design.unwrap();
                let mut e =
                    Controller::<f64>::with_law(kind, &design, AttitudePidConfig::paper()).unwrap();
                let (mut a, mut b, mut c) = (e, e, e);
                for tick in 0..3 {
                    let ce = e.step(&euler, &target, 1e-3);
                    let what = |path: &'static str| (kind, path, (phi, theta, psi), tick);
                    close(
                        &a.step(&quat, &target, 1e-3),
                        &ce,
                        &what("State::from_quaternion"),
                    );
                    close(
                        &b.step(&fast, &target, 1e-3),
                        &ce,
                        &what("EstimatedState quaternion"),
                    );
                    close(
                        &c.step(&fast_r, &target, 1e-3),
                        &ce,
                        &what("EstimatedState rotation"),
                    );
                }
            }
        }
    }

    #[test]
    fn tilt_limit_holds() {
        let mut design = Design::<f64>::paper();
        design.limits.actuator.max_tilt = 0.2;
        let mut ctl =
            Controller::with_law(LawKind::InverseOptimal, &design, AttitudePidConfig::paper())
                .unwrap();
        let cmd = ctl.step(
            &State::at_rest(nalgebra::Vector3::zeros()),
            &Reference::setpoint(nalgebra::Vector3::new(10.0, -10.0, 0.0)),
            1e-3,
        );
        assert!(cmd.diagnostics.flags.contains(Flags::TILT_LIMIT));
        assert!(
            cmd.diagnostics.attitude_ref.x.abs() <= 0.2
                && cmd.diagnostics.attitude_ref.y.abs() <= 0.2
        );
    }
}
