//! The closed loop: the controller ticks at its own rate, its command is held while the plant
//! is integrated, every tick goes to the trace and to the injected sink.
//!
//! ```text
//! for k = 0..=N:                       t_k = k T_c
//!     r_k  = reference(t_k)
//!     y_k  = observe(x(t_k)) + noise   (measured state)
//!     u_k  = controller.step(y_k, r_k, T_c)
//!     record(t_k, x(t_k), y_k, r_k, u_k)
//!     x(t_k+1) = T_c / dt integrator steps of dt under the held u_k (and the held wind)
//! ```
//!
//! Timed events ([`crate::events`]) act at the top of the first tick at or after their time,
//! before `observe`: the plant ([`crate::events::EventedPlant`]) is rebuilt from the changed
//! parameters and effects (mass, inertia, thrust factor, external force; the state carries
//! over) and the mean wind is set. A run without events drives the bare plant model, built
//! once, and pays one comparison per tick.
//!
//! # Ideal-attitude mode (Assumption 3)
//!
//! The inverse optimal law computes `u1` from the *current* attitude (21), and the reference
//! attitude from `u1~ = T1 u1` (30), (43)-(44). Setting the attitude to the reference after the
//! tick would leave `u1` computed for the old attitude, so the z dynamics would not see
//! `zddot = T1 v1` and the theorems' closed loop would not be simulated. The tick is therefore
//! iterated to a fixed point:
//!
//! ```text
//! Theta^0 = attitude held from the previous tick
//! u^j = controller.step(y with attitude Theta^j and zero rates)   (controller state restored)
//! Theta^{j+1} = reference attitude of u^j;  stop when |Theta^{j+1} - Theta^j|_inf <= 1e-12
//! ```
//!
//! and the plant's attitude is set to the last `Theta^j`, the attitude the accepted command was
//! computed with, and held over the tick (attitude dynamics off). Without active limits the
//! fixed point is reached at `j = 1`: `u1~ = g - (B_z0^T P_z chi_z) / gamma_z` does not depend
//! on the attitude, so the second evaluation reproduces the first reference up to rounding. With
//! a thrust or tilt limit acting the map may need more iterations (at most
//! [`FIXED_POINT_MAX_ITERATIONS`]); the plant still sees exactly the attitude `u1` was computed
//! with, so `zddot = T1 v1` holds and only the realised `u_p` can differ from the commanded one
//! by the remaining `1e-12`-level change.

//!
//! # Controllers in the loop
//!
//! [`simulate`] runs the built-in controller the configuration names, [`run_controller`] any
//! [`Controller`] (for example with a custom position law), and [`simulate_external`] a foreign
//! controller object ([`ExternalController`], e.g. one written in Python) whose commands are
//! [`PlantCommand`]s. All three drive the same loop, generic over the controller (no dynamic
//! dispatch on the built-in path), and the same plant ([`crate::plant_rig`]), which
//! [`crate::OpenLoopPlant`] also drives.

use crate::config::{ModelKind, SimConfig};
use crate::error::SimError;
use crate::events::{self, AppliedEvent, EventedPlant};
use crate::flight_reference::ActiveReference;
use crate::integrator::{Euler, Integrator, IntegratorKind, Rk4};
use crate::metrics::Metrics;
use crate::paper_model::PaperModel;
use crate::plant::PlantParams;
use crate::plant_command::PlantCommand;
use crate::plant_rig::{BuildPlant, Rig};
use crate::rigid_body::RigidBody;
use crate::sink::{NullSink, RunInfo, Sink, TickRecord};
use crate::trace::Trace;
use core::convert::Infallible;
use core::fmt;
use nalgebra::Vector3;
use quadctl_core::mixer::Mixer;
use quadctl_core::reference::Trajectory;
use quadctl_core::{
    Command, Controller, LawKind, PdPosition, PositionController, PositionLaw, Reference, State,
};
use rayon::prelude::*;

/// Largest number of evaluations of the ideal-attitude fixed point per tick.
pub const FIXED_POINT_MAX_ITERATIONS: usize = 16;
/// Convergence threshold of the ideal-attitude fixed point [rad] (max-norm of the change).
pub const FIXED_POINT_TOL: f64 = 1e-12;
/// Spacing of the reference path handed to the sink for drawing [s].
const PATH_SAMPLE_PERIOD: f64 = 0.02;
/// Largest number of points of the reference path handed to the sink.
const PATH_MAX_POINTS: usize = 2000;
/// The controller name [`simulate_external`] hands the sink.
pub const EXTERNAL_CONTROLLER_NAME: &str = "external";

/// What a run returns.
#[derive(Debug, Clone, PartialEq)]
pub struct SimResult {
    /// The configuration that was run.
    pub config: SimConfig,
    /// One sample per control tick. The first sample is the initial state.
    pub trace: Trace,
    /// Figures of merit computed from the trace.
    pub metrics: Metrics,
    /// The timed events as they were applied, in order ([`events::schedule`]).
    pub events: Vec<AppliedEvent>,
}

/// Runs `config` (validated first) with the controller it describes and hands every tick to
/// `sink`.
///
/// `sink.begin` is called once before the first tick and `sink.finish` exactly once on every
/// exit path (normal end, a non-finite state, a sink error), so that everything written so far
/// reaches its file. Errors: [`SimError::InvalidConfig`] / [`SimError::Design`] before anything
/// runs (the sink is then not touched), [`SimError::NonFinite`] if the plant diverges,
/// [`SimError::Log`] if the sink fails.
///
/// ```
/// use quadctl_core::LawKind;
/// use quadctl_sim::{NullSink, Scenario, SimConfig, simulate};
/// let config = SimConfig { duration: 1.0, ..SimConfig::paper(Scenario::Step, LawKind::InverseOptimal) };
/// let run = simulate(&config, &mut NullSink).unwrap();
/// assert_eq!(run.trace.len(), 1001);
/// assert!(run.metrics.final_error < 1.0);
/// ```
pub fn simulate<S: Sink + ?Sized>(config: &SimConfig, sink: &mut S) -> Result<SimResult, SimError> {
    config.validate()?;
    let mut attitude_pid = config.attitude_pid;
    if config.ideal_attitude {
        // The attitude is imposed (Assumption 3), so the PID's torque never acts; a derivative
        // on the error would still difference the jumping reference attitude and flag the rotor
        // saturation of torques that are never applied.
        attitude_pid.derivative = quadctl_core::pid::DerivativePolicy::OnMeasurement;
    }
    let law = match config.law {
        LawKind::Pd => PositionController::Pd(PdPosition::new(&config.design, config.pd)?),
        kind => PositionController::from_design(kind, &config.design)?,
    };
    let controller = Controller::new(law, attitude_pid)?;
    let trace = run_controller(config, controller, sink)?;
    Ok(result(config, trace))
}

/// The result of `config`'s run with `trace`.
fn result(config: &SimConfig, trace: Trace) -> SimResult {
    let metrics = Metrics::from_trace(&trace, &config.design.q_z, &config.design.q_p);
    SimResult {
        config: config.clone(),
        trace,
        metrics,
        events: events::schedule(config),
    }
}

/// Runs `config` with the three position laws (inverse optimal, LQR, PD, in
/// [`LawKind::ALL`] order), in parallel, without a sink: the comparison of Figures 11-15 when
/// `config.scenario` is [`crate::Scenario::Circle`]. `config.law` is ignored.
pub fn compare(config: &SimConfig) -> Result<Vec<SimResult>, SimError> {
    LawKind::ALL
        .par_iter()
        .map(|&law| {
            simulate(
                &SimConfig {
                    law,
                    ..config.clone()
                },
                &mut NullSink,
            )
        })
        .collect()
}

/// The plant parameters `config` describes: the design's vehicle with the mismatch applied,
/// the drag, the rotor time constant, and the attitude frozen in ideal-attitude mode.
/// ([`SimConfig::plant_params`]).
pub fn plant_params(config: &SimConfig) -> PlantParams {
    config.plant_params()
}

/// Runs `config`'s reference, initial state, plant and numerics with any controller (for
/// example a custom position law). `config` must have passed [`SimConfig::validate`];
/// `config.law`, `design` and `attitude_pid` are not used (the controller is given). Returns
/// the trace; see [`simulate`] for the sink protocol and the errors.
pub fn run_controller<L, S>(
    config: &SimConfig,
    mut controller: Controller<f64, L>,
    sink: &mut S,
) -> Result<Trace, SimError>
where
    L: PositionLaw<f64> + Copy,
    S: Sink + ?Sized,
{
    let mut tick = builtin_tick(&mut controller, config);
    with_model(config, &mut tick, config.law.name(), sink).map_err(|e| match e {
        LoopError::Sim(e) => e,
        LoopError::Controller { error, .. } => match error {},
    })
}

/// The built-in controller's tick at `config`'s control period: the plain step, or in
/// ideal-attitude mode the fixed point of the [module](self) docs.
fn builtin_tick<'c, L: PositionLaw<f64> + Copy>(
    controller: &'c mut Controller<f64, L>,
    config: &SimConfig,
) -> impl Tick<Infallible> + 'c {
    let (ideal, tc) = (config.ideal_attitude, config.control_period);
    move |measured: &mut State<f64>, reference: &Reference<f64>| {
        Ok(if ideal {
            ideal_attitude_tick(controller, measured, reference, tc)
        } else {
            controller.step(measured, reference, tc)
        })
    }
}

/// A controller object from outside the crate (a Python object, another library's law) that the
/// simulator's loop calls at every control tick, in place of the built-in controller.
///
/// `step` gets the measured state (with the configuration's sensor noise), the reference at the
/// tick's time and the control period [s], and returns the command held over the tick
/// ([`PlantCommand`]: rotor speeds squared or a wrench). An error stops the run (the sink is
/// finished) and comes back as [`ControllerRunError::Controller`] with the tick's time.
pub trait ExternalController {
    /// What `step` can fail with (for a Python object, its exception).
    type Error;
    /// The command for this tick.
    fn step(
        &mut self,
        state: &State<f64>,
        reference: &Reference<f64>,
        dt: f64,
    ) -> Result<PlantCommand, Self::Error>;
}

/// Why [`simulate_external`] failed: the simulator, or the foreign controller.
#[derive(Debug)]
pub enum ControllerRunError<E> {
    /// The configuration, the plant, the sink, or a command outside its range
    /// ([`SimError::InvalidArgument`] naming `"command.thrust"`, ...).
    Sim(SimError),
    /// The controller's `step` failed at the tick at time `t` [s].
    Controller {
        /// Time of the tick [s].
        t: f64,
        /// The controller's error.
        error: E,
    },
}

impl<E: fmt::Display> fmt::Display for ControllerRunError<E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Sim(e) => e.fmt(f),
            Self::Controller { t, error } => write!(f, "controller at t = {t} s: {error}"),
        }
    }
}

impl<E: fmt::Debug + fmt::Display> std::error::Error for ControllerRunError<E> {}

impl<E> From<SimError> for ControllerRunError<E> {
    fn from(e: SimError) -> Self {
        Self::Sim(e)
    }
}

/// Runs `config` (validated first) with the foreign `controller` in the loop in place of the
/// built-in one: the same reference, initial state, plant, events, wind, noise and sink
/// protocol as [`simulate`]. The commands are completed with the design vehicle's allocator
/// ([`PlantCommand::to_command`]); the trace's controller diagnostics (errors `chi`, Lyapunov
/// values, reference attitude) are zero, since no built-in law computed them.
///
/// Errors: as [`simulate`], plus [`SimError::InvalidConfig`] `"ideal_attitude"` (the fixed
/// point of ideal-attitude mode re-evaluates the controller, which a foreign object cannot be
/// rewound for), a command outside its range, and the controller's own error.
///
/// ```
/// use quadctl_core::{LawKind, Reference, State};
/// use quadctl_sim::{ExternalController, NullSink, PlantCommand, Scenario, SimConfig, simulate_external};
/// /// Hover thrust and no torque: the vehicle stays where it starts.
/// struct Hover;
/// impl ExternalController for Hover {
///     type Error = std::convert::Infallible;
///     fn step(&mut self, _: &State<f64>, _: &Reference<f64>, _: f64) -> Result<PlantCommand, Self::Error> {
///         Ok(PlantCommand::wrench(9.806, [0.0; 3]))
///     }
/// }
/// let config = SimConfig { duration: 1.0, ..SimConfig::paper(Scenario::Step, LawKind::InverseOptimal) };
/// let run = simulate_external(&config, &mut Hover, &mut NullSink).unwrap();
/// assert!(run.trace.position.iter().all(|p| p[2].abs() < 1e-12));
/// ```
pub fn simulate_external<C, S>(
    config: &SimConfig,
    controller: &mut C,
    sink: &mut S,
) -> Result<SimResult, ControllerRunError<C::Error>>
where
    C: ExternalController + ?Sized,
    S: Sink + ?Sized,
{
    config.validate()?;
    if config.ideal_attitude {
        return Err(SimError::InvalidConfig {
            field: "ideal_attitude",
            value: 1.0,
            valid: "false with an external controller",
        }
        .into());
    }
    let (mixer, tc) = (Mixer::new(&config.design.vehicle), config.control_period);
    let mut tick = |measured: &mut State<f64>,
                    reference: &Reference<f64>|
     -> Result<Command<f64>, TickError<C::Error>> {
        let command = controller
            .step(measured, reference, tc)
            .map_err(TickError::Controller)?;
        command.validate().map_err(TickError::Sim)?;
        Ok(command.to_command(&mixer))
    };
    let trace =
        with_model(config, &mut tick, EXTERNAL_CONTROLLER_NAME, sink).map_err(|e| match e {
            LoopError::Sim(e) => ControllerRunError::Sim(e),
            LoopError::Controller { t, error } => ControllerRunError::Controller { t, error },
        })?;
    Ok(result(config, trace))
}

/// What the loop calls at each tick: the command for the measured state and the reference at
/// the tick's time. [`run_controller`] passes the built-in controller (which cannot fail; in
/// ideal-attitude mode it runs the fixed point of the [module](self) docs and leaves the
/// attitude the command was computed with in the measured state), [`simulate_external`] the
/// foreign one with the allocator that completes its commands.
trait Tick<E>: FnMut(&mut State<f64>, &Reference<f64>) -> Result<Command<f64>, TickError<E>> {}

impl<E, F> Tick<E> for F where
    F: FnMut(&mut State<f64>, &Reference<f64>) -> Result<Command<f64>, TickError<E>>
{
}

/// Why one tick failed.
enum TickError<E> {
    /// The controller failed.
    Controller(E),
    /// Its command was out of range.
    Sim(SimError),
}

/// Why the loop stopped early.
enum LoopError<E> {
    Sim(SimError),
    Controller { t: f64, error: E },
}

impl<E> From<SimError> for LoopError<E> {
    fn from(e: SimError) -> Self {
        Self::Sim(e)
    }
}

/// [`with_integrator`] for the plant `config` names: the bare model without events, the
/// evented one with.
fn with_model<E, C: Tick<E>, S: Sink + ?Sized>(
    config: &SimConfig,
    tick: &mut C,
    name: &str,
    sink: &mut S,
) -> Result<Trace, LoopError<E>> {
    let (c, s) = (tick, sink);
    match (config.model, config.events.is_empty()) {
        (ModelKind::Paper, true) => {
            with_integrator::<false, PaperModel, _, _, _>(config, c, name, s)
        }
        (ModelKind::Rigid, true) => {
            with_integrator::<false, RigidBody, _, _, _>(config, c, name, s)
        }
        (ModelKind::Paper, false) => {
            with_integrator::<true, EventedPlant<PaperModel>, _, _, _>(config, c, name, s)
        }
        (ModelKind::Rigid, false) => {
            with_integrator::<true, EventedPlant<RigidBody>, _, _, _>(config, c, name, s)
        }
    }
}

/// [`closed_loop`] with the integrator `config` names, inside the sink protocol
/// ([`with_sink`]); a reference or initial state that cannot be built fails before the sink
/// is touched.
fn with_integrator<const EVENTS: bool, P: BuildPlant, E, C: Tick<E>, S: Sink + ?Sized>(
    config: &SimConfig,
    tick: &mut C,
    name: &str,
    sink: &mut S,
) -> Result<Trace, LoopError<E>> {
    let path = config.reference.active(config.scenario)?;
    let start = config.start()?;
    with_sink(sink, |sink| match config.integrator {
        IntegratorKind::Rk4 => {
            let rig = Rig::<EVENTS, P, _>::new(config, Rk4::new());
            closed_loop(config, &path, &start, tick, name, rig, sink)
        }
        IntegratorKind::Euler => {
            let rig = Rig::<EVENTS, P, _>::new(config, Euler::new());
            closed_loop(config, &path, &start, tick, name, rig, sink)
        }
    })
}

/// The reference path to draw: the setpoint, or the trajectory sampled every 20 ms (at most
/// 2000 points) over `[0, duration]`.
fn reference_path(path: &ActiveReference<'_>, duration: f64) -> Vec<Vector3<f64>> {
    if path.is_setpoint() {
        return vec![path.sample(0.0).position];
    }
    let points = ((duration / PATH_SAMPLE_PERIOD).ceil() as usize + 1).clamp(2, PATH_MAX_POINTS);
    let step = duration / (points - 1) as f64;
    (0..points)
        .map(|i| path.sample(i as f64 * step).position)
        .collect()
}

/// The sink protocol around a run that begins the sink: `run`, then `finish` exactly once
/// whatever `run` returned (a failed `begin` included), so that everything written so far
/// reaches its file. The first error wins.
fn with_sink<S: Sink + ?Sized, T, E>(
    sink: &mut S,
    run: impl FnOnce(&mut S) -> Result<T, LoopError<E>>,
) -> Result<T, LoopError<E>> {
    let result = run(sink);
    let finished = sink.finish();
    match (result, finished) {
        (Ok(value), Ok(())) => Ok(value),
        (Ok(_), Err(e)) => Err(SimError::from(e).into()),
        (Err(e), _) => Err(e),
    }
}

/// The loop itself: `begin` with the run's description, then one tick after the other (the
/// caller finishes the sink, [`with_sink`]). Allocates only the reference path handed to the
/// sink, the trace and the event schedule, once.
fn closed_loop<const EVENTS: bool, P, I, E, C, S>(
    config: &SimConfig,
    path: &ActiveReference<'_>,
    start: &State<f64>,
    tick: &mut C,
    controller_name: &str,
    mut rig: Rig<EVENTS, P, I>,
    sink: &mut S,
) -> Result<Trace, LoopError<E>>
where
    P: BuildPlant,
    I: Integrator<P::State>,
    C: Tick<E>,
    S: Sink + ?Sized,
{
    let n = config.ticks();
    let tc = config.control_period;
    let ideal = config.ideal_attitude;
    let points = reference_path(path, n as f64 * tc);
    sink.begin(&RunInfo {
        scenario: config.reference.name(config.scenario),
        controller: controller_name,
        model: P::NAME,
        dt: rig.h,
        control_period: tc,
        reference_path: &points,
        initial_state: *start,
        vehicle: rig.plant.params().vehicle,
    })
    .map_err(SimError::from)?;
    let mut x = rig.plant.initial_state(start);
    let mut trace = Trace::with_capacity(n + 1);

    for k in 0..=n {
        let t = k as f64 * tc;
        let reference = path.sample(t);
        rig.begin_tick(k, |event| sink.event(event))
            .map_err(SimError::from)?;
        let truth = rig.plant.observe(&x);
        let mut measured = rig.measure(&truth, !ideal);
        let command = tick(&mut measured, &reference).map_err(|e| match e {
            TickError::Controller(error) => LoopError::Controller { t, error },
            TickError::Sim(e) => LoopError::Sim(e),
        })?;
        let state = if ideal {
            // Assumption 3: the plant flies the attitude the command was computed with.
            rig.plant.impose_attitude(&mut x, &measured.attitude);
            rig.plant.observe(&x)
        } else {
            truth
        };
        let input = rig.input(&command);
        let rotor_speed = rig.plant.rotor_speed(&x, &input);
        trace.push(t, &state, &reference, &command, &rotor_speed);
        sink.record(&TickRecord {
            t,
            state: &state,
            measured: &measured,
            reference: &reference,
            command: &command,
            rotor_speed: &rotor_speed,
        })
        .map_err(SimError::from)?;
        if k == n {
            break;
        }
        rig.integrate(&mut x, &input, t)?;
    }
    Ok(trace)
}

/// One ideal-attitude tick: the fixed point of the module documentation. Leaves in `measured`
/// (its rates zeroed) the attitude the returned command was computed with, which the loop
/// imposes on the plant.
fn ideal_attitude_tick<L: PositionLaw<f64> + Copy>(
    controller: &mut Controller<f64, L>,
    measured: &mut State<f64>,
    reference: &Reference<f64>,
    tc: f64,
) -> Command<f64> {
    let saved = *controller;
    measured.attitude_rate = Vector3::zeros();
    let mut command = controller.step(measured, reference, tc);
    for _ in 1..FIXED_POINT_MAX_ITERATIONS {
        let next = command.diagnostics.attitude_ref;
        if (next - measured.attitude).amax() <= FIXED_POINT_TOL {
            break;
        }
        measured.attitude = next;
        *controller = saved;
        command = controller.step(measured, reference, tc);
    }
    command
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Scenario;
    use crate::error::Quantity;
    use crate::plant::{Plant, PlantInput};
    use crate::sink::LogError;

    /// Counts the sink calls; optionally fails `record` at a given tick.
    #[derive(Default)]
    struct Probe {
        begun: usize,
        records: usize,
        finished: usize,
        fail_at: Option<usize>,
        last_t: f64,
    }

    impl Sink for Probe {
        fn begin(&mut self, info: &RunInfo<'_>) -> Result<(), LogError> {
            assert_eq!(info.model, "paper");
            self.begun += 1;
            Ok(())
        }
        fn record(&mut self, rec: &TickRecord<'_>) -> Result<(), LogError> {
            if self.fail_at == Some(self.records) {
                return Err(LogError::NotStarted);
            }
            self.records += 1;
            self.last_t = rec.t;
            Ok(())
        }
        fn finish(&mut self) -> Result<(), LogError> {
            self.finished += 1;
            Ok(())
        }
    }

    fn short(scenario: Scenario) -> SimConfig {
        SimConfig {
            duration: 0.5,
            ..SimConfig::paper(scenario, LawKind::InverseOptimal)
        }
    }

    #[test]
    fn sink_sees_every_tick_and_one_finish() {
        let mut probe = Probe::default();
        let run = simulate(&short(Scenario::Step), &mut probe).unwrap();
        assert_eq!((probe.begun, probe.records, probe.finished), (1, 501, 1));
        assert_eq!(run.trace.len(), 501);
        assert!((probe.last_t - 0.5).abs() < 1e-12);
        assert_eq!(run.trace.t[500], probe.last_t);
    }

    #[test]
    fn sink_error_stops_the_run_and_still_finishes() {
        let mut probe = Probe {
            fail_at: Some(10),
            ..Probe::default()
        };
        let err = simulate(&short(Scenario::Step), &mut probe).unwrap_err();
        assert!(matches!(err, SimError::Log(LogError::NotStarted)), "{err}");
        assert_eq!((probe.records, probe.finished), (10, 1));
    }

    #[test]
    fn invalid_config_touches_no_sink() {
        let mut probe = Probe::default();
        let err = simulate(
            &SimConfig {
                dt: -1.0,
                ..short(Scenario::Step)
            },
            &mut probe,
        )
        .unwrap_err();
        assert!(matches!(err, SimError::InvalidConfig { field: "dt", .. }));
        assert_eq!((probe.begun, probe.finished), (0, 0));
    }

    /// A plant whose altitude obeys `z' = z^2` from `z(0) = 2`: `z = 2 / (1 - 2 t)` blows up
    /// at `t = 0.5 s` (RK4 follows it to within a step, then overflows).
    struct Blowup(PlantParams);

    impl crate::integrator::Dynamics for Blowup {
        type State = crate::paper_model::PaperState;
        type Input = PlantInput;
        fn derivative(&self, _t: f64, x: &Self::State, _u: &PlantInput) -> Self::State {
            Self::State {
                position: Vector3::new(0.0, 0.0, x.position.z * x.position.z),
                ..Default::default()
            }
        }
    }

    impl BuildPlant for Blowup {
        fn build(initial: &PlantParams, _: &crate::events::EventEffects) -> Self {
            Self(*initial)
        }
    }

    impl Plant for Blowup {
        const NAME: &'static str = "paper";
        fn params(&self) -> &PlantParams {
            &self.0
        }
        fn initial_state(&self, _start: &State<f64>) -> Self::State {
            Self::State {
                position: Vector3::new(0.0, 0.0, 2.0),
                ..Default::default()
            }
        }
        fn observe(&self, x: &Self::State) -> State<f64> {
            // Keep the controller's inputs in bounds so that it keeps running normally.
            State::at_rest(Vector3::new(0.0, 0.0, x.position.z.min(1.0)))
        }
        fn rotor_speed(&self, _x: &Self::State, u: &PlantInput) -> nalgebra::Vector4<f64> {
            u.rotor_speed_cmd
        }
        fn impose_attitude(&self, _x: &mut Self::State, _attitude: &Vector3<f64>) {}
        fn check_finite(&self, x: &Self::State) -> Result<(), Quantity> {
            crate::plant::finite_or(&x.position, Quantity::Position)
        }
    }

    #[test]
    fn divergence_is_reported_with_time_and_quantity_after_finish() {
        let config = SimConfig {
            duration: 2.0,
            ..short(Scenario::Step)
        };
        let mut controller = Controller::paper().unwrap();
        let mut tick = builtin_tick(&mut controller, &config);
        let mut probe = Probe::default();
        let (path, start) = (
            config.reference.active(config.scenario).unwrap(),
            config.start().unwrap(),
        );
        let rig = Rig::<false, Blowup, _>::new(&config, Rk4::new());
        let run = with_sink(&mut probe, |sink| {
            closed_loop(&config, &path, &start, &mut tick, "ioc", rig, sink)
        });
        let Err(LoopError::Sim(err)) = run else {
            panic!("expected an error");
        };
        match err {
            SimError::NonFinite { t, quantity } => {
                // The exact blow-up is at 0.5 s; RK4 at 1 ms overflows within a few steps of it.
                assert!((0.49..0.52).contains(&t), "t = {t}");
                assert_eq!(quantity, Quantity::Position);
            }
            other => panic!("expected NonFinite, got {other}"),
        }
        assert_eq!(probe.finished, 1);
        assert_eq!(probe.records, (probe.last_t / 1e-3).round() as usize + 1);
    }

    /// With a dt four times smaller than the control period the command is held over four
    /// steps: the trace still has one sample per control tick, and it agrees with the 1 ms run
    /// to RK4's accuracy (both integrate the same piecewise-constant inputs).
    #[test]
    fn substeps_hold_the_command() {
        const AGREEMENT: f64 = 1e-9;
        let a = simulate(&short(Scenario::Step), &mut NullSink).unwrap();
        let b = simulate(
            &SimConfig {
                dt: 2.5e-4,
                ..short(Scenario::Step)
            },
            &mut NullSink,
        )
        .unwrap();
        assert_eq!(a.trace.len(), b.trace.len());
        let (pa, pb) = (a.trace.position[500], b.trace.position[500]);
        for i in 0..3 {
            assert!((pa[i] - pb[i]).abs() < AGREEMENT, "{pa:?} vs {pb:?}");
        }
    }

    /// Without active limits the fixed point converges at every tick: the held attitude is the
    /// reference attitude of the accepted command. The step needs 47.6 N at t = 0 under ideal
    /// attitude (70.8 deg of tilt at once), above the default 39.3 N thrust limit and the
    /// mixer's `4 b Omega_max^2`, so both are raised here.
    #[test]
    fn ideal_attitude_holds_the_reference_attitude() {
        let config = short(Scenario::Step).unconstrained();
        let run = simulate(&config, &mut NullSink).unwrap();
        let tr = &run.trace;
        for k in 0..tr.len() {
            assert_eq!(tr.flags[k], 0, "tick {k}");
            for i in 0..3 {
                assert!(
                    (tr.attitude[k][i] - tr.attitude_ref[k][i]).abs() <= FIXED_POINT_TOL,
                    "tick {k}"
                );
            }
            assert_eq!(tr.attitude_rate[k], [0.0; 3]);
        }
        // The first tick tilts by acos(cos(phi) cos(theta)) = 70.8 deg at once (see above).
        assert!(
            (run.metrics.max_tilt.to_degrees() - 70.8).abs() < 0.1,
            "{}",
            run.metrics.max_tilt.to_degrees()
        );
    }

    #[test]
    fn reference_path_for_the_sink() {
        let path = |s: Scenario| ActiveReference::Path(s.path());
        let p = reference_path(&path(Scenario::Step), 10.0);
        assert_eq!(p, vec![Vector3::new(1.0, 1.0, 1.0)]);
        let c = reference_path(&path(Scenario::Circle), 20.0);
        assert_eq!(c.len(), 1001);
        assert_eq!(c[0], Vector3::new(0.0, 1.0, 0.0));
        let c = reference_path(&path(Scenario::Circle), 3600.0);
        assert_eq!(c.len(), PATH_MAX_POINTS);
    }
}
