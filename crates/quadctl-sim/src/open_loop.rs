//! The simulated plant from outside, open loop: [`OpenLoopPlant`] is built from a
//! [`SimConfig`] exactly as a run builds it (model, vehicle after mismatch, rotor lag, drag,
//! integrator and `dt`, timed events, wind with its gusts, sensor noise, each random stream
//! seeded as in the run) and advanced by [`OpenLoopPlant::step`] under a user's
//! [`PlantCommand`]. It is the closed loop's own plant code ([`crate::plant_rig`]), so fed the
//! commands a run applied it reproduces the run's states bit for bit.
//!
//! Its clock counts control periods: `step(x, u, dt)` with `dt = n T_c` holds `u` over `n`
//! control periods, each beginning as the run's ticks begin (gusts advance, events due then
//! act) and integrated with `T_c / dt_config` steps.
//!
//! ```
//! use quadctl_core::LawKind;
//! use quadctl_sim::{OpenLoopPlant, PlantCommand, Scenario, SimConfig};
//! let config = SimConfig::paper(Scenario::Step, LawKind::InverseOptimal);
//! let mut plant = OpenLoopPlant::new(&config)?;
//! let mut x = plant.start();
//! for _ in 0..100 {
//!     x = plant.step(&x, &PlantCommand::wrench(2.0 * 9.806, [0.0; 3]), 1e-3)?; // 2 g of thrust
//! }
//! let z = plant.observe(&x)?.position.z; // climbing at 1 g for 0.1 s: 0.5 g t^2
//! assert!((z - 0.5 * 9.806 * 0.01).abs() < 1e-9, "{z}");
//! # Ok::<(), quadctl_sim::SimError>(())
//! ```

use crate::config::{ModelKind, SimConfig, check_initial_state, nearest_multiple};
use crate::error::{Quantity, SimError};
use crate::events::EventedPlant;
use crate::integrator::{Euler, IntegratorKind, Rk4};
use crate::paper_model::{PaperModel, PaperState};
use crate::plant::Plant;
use crate::plant_command::PlantCommand;
use crate::plant_rig::Rig;
use crate::rigid_body::{RigidBody, RigidState};
use quadctl_core::mixer::Mixer;
use quadctl_core::{Command, State};

/// The full state of a plant model: what [`OpenLoopPlant::step`] takes and returns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlantState {
    /// The paper model's: position, velocity, Euler angles, Euler angle rates.
    Paper(PaperState),
    /// The rigid body's: position, velocity, Euler angles, body rates, rotor speeds.
    Rigid(RigidState),
}

impl PlantState {
    /// The model this state belongs to.
    pub fn model(&self) -> ModelKind {
        match self {
            Self::Paper(_) => ModelKind::Paper,
            Self::Rigid(_) => ModelKind::Rigid,
        }
    }
}

/// A plant model's own state type, inside [`PlantState`].
trait StateKind: Sized + Copy {
    fn get(x: &PlantState) -> Option<Self>;
    fn wrap(self) -> PlantState;
}

/// `StateKind` for the state `$state` in the variant `PlantState::$variant`.
macro_rules! state_kind {
    ($($state:ty => $variant:ident),+) => {$(
        impl StateKind for $state {
            fn get(x: &PlantState) -> Option<Self> {
                match x {
                    PlantState::$variant(s) => Some(*s),
                    _ => None,
                }
            }
            fn wrap(self) -> PlantState {
                PlantState::$variant(self)
            }
        }
    )+};
}
state_kind!(PaperState => Paper, RigidState => Rigid);

/// The eight plants a configuration can name (model x events or not x integrator, each the very
/// type the runner drives), one row each: the enum `AnyRig`, its constructor from the
/// configuration, and `with_rig!`, which runs `$body` with `$r` bound to the rig inside `$rig`,
/// whatever its type.
macro_rules! any_rig {
    ($($variant:ident: ($model:ident, $evented:literal, $integrator:ident) => $plant:ty, $state:ty;)+) => {
        #[derive(Debug, Clone)]
        enum AnyRig {
            $($variant(Rig<$evented, $plant, $integrator<$state>>),)+
        }

        impl AnyRig {
            /// The rig `config` describes (`config` validated).
            fn new(config: &SimConfig) -> Self {
                match (config.model, !config.events.is_empty(), config.integrator) {
                    $((ModelKind::$model, $evented, IntegratorKind::$integrator) => {
                        Self::$variant(Rig::new(config, $integrator::new()))
                    })+
                }
            }
        }

        macro_rules! with_rig {
            ($rig:expr, $r:ident => $body:expr) => {
                match $rig {
                    $(AnyRig::$variant($r) => $body,)+
                }
            };
        }
    };
}

any_rig! {
    PaperRk4: (Paper, false, Rk4) => PaperModel, PaperState;
    PaperEuler: (Paper, false, Euler) => PaperModel, PaperState;
    RigidRk4: (Rigid, false, Rk4) => RigidBody, RigidState;
    RigidEuler: (Rigid, false, Euler) => RigidBody, RigidState;
    EventedPaperRk4: (Paper, true, Rk4) => EventedPlant<PaperModel>, PaperState;
    EventedPaperEuler: (Paper, true, Euler) => EventedPlant<PaperModel>, PaperState;
    EventedRigidRk4: (Rigid, true, Rk4) => EventedPlant<RigidBody>, RigidState;
    EventedRigidEuler: (Rigid, true, Euler) => EventedPlant<RigidBody>, RigidState;
}

/// The simulated plant, open loop. See the [module](self) docs.
#[derive(Debug, Clone)]
pub struct OpenLoopPlant {
    rig: AnyRig,
    /// The controller's allocator (the design vehicle's), which completes a [`PlantCommand`].
    mixer: Mixer<f64>,
    model: ModelKind,
    control_period: f64,
    /// Ideal-attitude mode: the noise leaves the attitude and rates exact, as in a run.
    ideal_attitude: bool,
    /// The configuration's initial state.
    start: State<f64>,
    /// The next control tick to integrate.
    tick: usize,
    /// The number of ticks begun (gusts advanced, events applied): `tick` or `tick + 1`.
    begun: usize,
}

impl OpenLoopPlant {
    /// The plant of `config` (validated first: the same errors as [`crate::simulate`]) at
    /// `t = 0`. `config.law`, `attitude_pid` and the design's weights are not used; the design's
    /// vehicle is the controller's model (the allocator of [`PlantCommand::to_command`]), the
    /// plant's is that vehicle after `options.mismatch`.
    pub fn new(config: &SimConfig) -> Result<Self, SimError> {
        config.validate()?;
        let rig = AnyRig::new(config);
        Ok(Self {
            rig,
            mixer: Mixer::new(&config.design.vehicle),
            model: config.model,
            control_period: config.control_period,
            ideal_attitude: config.ideal_attitude,
            start: config.start()?,
            tick: 0,
            begun: 0,
        })
    }

    /// The plant model.
    pub fn model(&self) -> ModelKind {
        self.model
    }

    /// The control period `T_c` [s]: the unit of [`OpenLoopPlant::step`]'s `dt`.
    pub fn control_period(&self) -> f64 {
        self.control_period
    }

    /// The plant's clock [s]: `T_c` times the control periods stepped so far.
    pub fn time(&self) -> f64 {
        self.tick as f64 * self.control_period
    }

    /// The plant state of the configuration's initial state ([`SimConfig::start`]), as the run
    /// starts (the rigid body's rotors at hover speed).
    pub fn start(&self) -> PlantState {
        with_rig!(&self.rig, r => r.plant.initial_state(&self.start).wrap())
    }

    /// The plant state for the controller-view state `state` (checked by
    /// [`check_initial_state`]; the rigid body's rotors at hover speed).
    pub fn initial_state(&self, state: &State<f64>) -> Result<PlantState, SimError> {
        check_initial_state(state)?;
        Ok(with_rig!(&self.rig, r => r.plant.initial_state(state).wrap()))
    }

    /// The true state as a controller sees it (Euler angles and Euler angle rates).
    pub fn observe(&self, x: &PlantState) -> Result<State<f64>, SimError> {
        with_rig!(&self.rig, r => Ok(r.plant.observe(&own(x, self.model)?)))
    }

    /// The measured state: [`OpenLoopPlant::observe`] plus one draw of the configuration's
    /// sensor noise, from the run's noise stream (call it once per control period, before
    /// [`OpenLoopPlant::step`], as the run measures once per tick).
    pub fn measure(&mut self, x: &PlantState) -> Result<State<f64>, SimError> {
        let truth = self.observe(x)?;
        self.begin();
        let attitude_too = !self.ideal_attitude;
        Ok(with_rig!(&mut self.rig, r => r.measure(&truth, attitude_too)))
    }

    /// The rotor speeds [rad/s] at `x` under `command`: the rigid body's own, or (the paper
    /// model has no rotors) those the allocator gives for the command.
    pub fn rotor_speed(
        &self,
        x: &PlantState,
        command: &PlantCommand,
    ) -> Result<[f64; 4], SimError> {
        command.validate()?;
        let command = command.to_command(&self.mixer);
        with_rig!(&self.rig, r => {
            let input = r.input(&command);
            Ok(r.plant.rotor_speed(&own(x, self.model)?, &input).into())
        })
    }

    /// Holds `command` over `dt` [s] from the plant's clock and returns the state reached.
    ///
    /// `dt` must be a positive multiple of the control period (within a relative 1e-9). Each
    /// control period begins as a run's tick does (gusts advance, the events due act) and is
    /// integrated in `T_c / dt_config` steps. Errors: [`SimError::InvalidArgument`] naming
    /// `"dt"`, `"state.position"` (..., a non-finite component of `x`) or `"command.thrust"`
    /// (...); [`SimError::WrongStateKind`] for the other model's state;
    /// [`SimError::NonFinite`] if the state diverges (the clock then stands after the last full
    /// period).
    pub fn step(
        &mut self,
        x: &PlantState,
        command: &PlantCommand,
        dt: f64,
    ) -> Result<PlantState, SimError> {
        let periods = nearest_multiple(dt, self.control_period)
            .filter(|_| dt.is_finite() && dt > 0.0)
            .ok_or(SimError::InvalidArgument {
                name: "dt",
                value: dt,
                valid: "a positive multiple of control_period (within a relative 1e-9) [s]",
            })?;
        command.validate()?;
        let command = command.to_command(&self.mixer);
        let model = self.model;
        let mut state = with_rig!(&self.rig, r => {
            let s = own(x, model)?;
            r.plant.check_finite(&s).map_err(invalid_state)?;
            s.wrap()
        });
        for _ in 0..periods {
            state = self.period(&state, &command)?;
        }
        Ok(state)
    }

    /// Begins the current tick if it has not begun (the run's top of tick, without a sink).
    fn begin(&mut self) {
        if self.begun == self.tick {
            let k = self.tick;
            with_rig!(&mut self.rig, r => {
                let _ = r.begin_tick(k, |_| Ok::<(), core::convert::Infallible>(()));
            });
            self.begun += 1;
        }
    }

    /// One control period under `command`.
    fn period(&mut self, x: &PlantState, command: &Command<f64>) -> Result<PlantState, SimError> {
        self.begin();
        let t = self.time();
        let model = self.model;
        let next = with_rig!(&mut self.rig, r => {
            let mut s = own(x, model)?;
            let input = r.input(command);
            r.integrate(&mut s, &input, t)?;
            s.wrap()
        });
        self.tick += 1;
        Ok(next)
    }
}

/// The state inside `x` if it is the model's kind.
fn own<S: StateKind>(x: &PlantState, model: ModelKind) -> Result<S, SimError> {
    S::get(x).ok_or(SimError::WrongStateKind {
        expected: model.name(),
        got: x.model().name(),
    })
}

/// The error for a non-finite component of a state given to [`OpenLoopPlant::step`].
fn invalid_state(q: Quantity) -> SimError {
    SimError::InvalidArgument {
        name: match q {
            Quantity::Position => "state.position",
            Quantity::Velocity => "state.velocity",
            Quantity::Attitude => "state.attitude",
            Quantity::AngularRate => "state.angular_rate",
            Quantity::RotorSpeed => "state.rotor_speed",
        },
        value: f64::NAN,
        valid: "finite",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Scenario;
    use quadctl_core::LawKind;

    fn config(model: ModelKind) -> SimConfig {
        SimConfig {
            model,
            duration: 1.0,
            ..SimConfig::paper(Scenario::Step, LawKind::InverseOptimal)
        }
    }

    #[test]
    fn arguments_are_checked_and_named() {
        let mut plant = OpenLoopPlant::new(&config(ModelKind::Rigid)).unwrap();
        let x = plant.start();
        assert_eq!(x.model(), ModelKind::Rigid);
        let hover = PlantCommand::wrench(9.806, [0.0; 3]);
        let name = |e: SimError| match e {
            SimError::InvalidArgument { name, .. } => name,
            other => panic!("{other}"),
        };
        for dt in [0.0, -1e-3, 1.5e-3, f64::NAN, f64::INFINITY] {
            assert_eq!(name(plant.step(&x, &hover, dt).unwrap_err()), "dt");
        }
        let bad = PlantCommand::wrench(f64::NAN, [0.0; 3]);
        assert_eq!(
            name(plant.step(&x, &bad, 1e-3).unwrap_err()),
            "command.thrust"
        );
        let PlantState::Rigid(mut r) = x else {
            unreachable!()
        };
        r.rotor_speed[2] = f64::INFINITY;
        assert_eq!(
            name(plant.step(&PlantState::Rigid(r), &hover, 1e-3).unwrap_err()),
            "state.rotor_speed"
        );
        let paper = PlantState::Paper(PaperState::default());
        let e = plant.step(&paper, &hover, 1e-3).unwrap_err();
        assert!(
            matches!(
                e,
                SimError::WrongStateKind {
                    expected: "rigid",
                    got: "paper"
                }
            ),
            "{e}"
        );
        assert_eq!(plant.time(), 0.0, "no failed call advanced the clock");
        let three = plant.step(&x, &hover, 3e-3).unwrap();
        assert!((plant.time() - 3e-3).abs() < 1e-18);
        assert!(plant.observe(&three).unwrap().position.norm() < 1e-6);
        let e = plant
            .initial_state(&State::at_rest(nalgebra::Vector3::new(0.0, f64::NAN, 0.0)))
            .unwrap_err();
        assert!(e.to_string().contains("initial_state.position[1]"), "{e}");
    }
}
