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

use crate::config::{ModelKind, SimConfig};
use crate::disturbance::WindProcess;
use crate::error::SimError;
use crate::events::{self, AppliedEvent, EventEffects, EventedPlant};
use crate::integrator::{Euler, Integrator, IntegratorKind, Rk4};
use crate::metrics::Metrics;
use crate::paper_model::PaperModel;
use crate::plant::{Plant, PlantInput, PlantParams};
use crate::rigid_body::RigidBody;
use crate::rng::Rng;
use crate::sink::{NullSink, RunInfo, Sink, TickRecord};
use crate::trace::Trace;
use nalgebra::Vector3;
use quadctl_core::reference::{Path, Trajectory};
use quadctl_core::{
    Command, Controller, LawKind, PdPosition, PositionController, PositionLaw, Reference, State,
};
use rayon::prelude::*;

/// Stream id of the wind gusts in [`Rng::new`].
const STREAM_WIND: u64 = 1;
/// Stream id of the sensor noise in [`Rng::new`].
const STREAM_NOISE: u64 = 2;
/// Largest number of evaluations of the ideal-attitude fixed point per tick.
pub const FIXED_POINT_MAX_ITERATIONS: usize = 16;
/// Convergence threshold of the ideal-attitude fixed point [rad] (max-norm of the change).
pub const FIXED_POINT_TOL: f64 = 1e-12;
/// Spacing of the reference path handed to the sink for drawing [s].
const PATH_SAMPLE_PERIOD: f64 = 0.02;
/// Largest number of points of the reference path handed to the sink.
const PATH_MAX_POINTS: usize = 2000;

/// What a run returns.
#[derive(Debug, Clone, PartialEq)]
pub struct SimResult {
    /// The configuration that was run.
    pub config: SimConfig,
    /// One sample per control tick.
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
    let metrics = Metrics::from_trace(&trace, &config.design.q_z, &config.design.q_p);
    Ok(SimResult {
        config: *config,
        trace,
        metrics,
        events: events::schedule(config),
    })
}

/// Runs `config` with the three position laws (inverse optimal, LQR, PD, in
/// [`LawKind::ALL`] order), in parallel, without a sink: the comparison of Figures 11-15 when
/// `config.scenario` is [`crate::Scenario::Circle`]. `config.law` is ignored.
pub fn compare(config: &SimConfig) -> Result<Vec<SimResult>, SimError> {
    LawKind::ALL
        .par_iter()
        .map(|&law| simulate(&SimConfig { law, ..*config }, &mut NullSink))
        .collect()
}

/// The plant parameters `config` describes: the design's vehicle with the mismatch applied,
/// the drag, the rotor time constant, and the attitude frozen in ideal-attitude mode.
pub fn plant_params(config: &SimConfig) -> PlantParams {
    PlantParams {
        vehicle: config.options.mismatch.apply(&config.design.vehicle),
        drag: Vector3::from(config.options.drag),
        rotor_time_constant: config.rotor_time_constant,
        freeze_attitude: config.ideal_attitude,
    }
}

/// Runs `config`'s scenario, plant and numerics with any controller (for example a custom
/// position law). `config` must have passed [`SimConfig::validate`]; `config.law`, `design` and
/// `attitude_pid` are not used (the controller is given). Returns the trace; see [`simulate`]
/// for the sink protocol and the errors.
pub fn run_controller<L, S>(
    config: &SimConfig,
    controller: Controller<f64, L>,
    sink: &mut S,
) -> Result<Trace, SimError>
where
    L: PositionLaw<f64> + Copy,
    S: Sink + ?Sized,
{
    let initial = plant_params(config);
    // The plant after the effects `fx` of the events so far: the bare model when there are none.
    let paper = |fx: &EventEffects| PaperModel::new(fx.plant_params(&initial));
    let rigid = |fx: &EventEffects| RigidBody::new(fx.plant_params(&initial));
    let evented_paper = |fx: &EventEffects| EventedPlant::new(paper(fx), fx);
    let evented_rigid = |fx: &EventEffects| EventedPlant::new(rigid(fx), fx);
    let (c, s) = (controller, sink);
    match (config.model, config.events.is_empty()) {
        (ModelKind::Paper, true) => with_integrator::<false, _, _, _, _>(config, c, paper, s),
        (ModelKind::Rigid, true) => with_integrator::<false, _, _, _, _>(config, c, rigid, s),
        (ModelKind::Paper, false) => {
            with_integrator::<true, _, _, _, _>(config, c, evented_paper, s)
        }
        (ModelKind::Rigid, false) => {
            with_integrator::<true, _, _, _, _>(config, c, evented_rigid, s)
        }
    }
}

/// [`run_loop`] with the integrator `config` names.
fn with_integrator<const EVENTS: bool, P, F, L, S>(
    config: &SimConfig,
    controller: Controller<f64, L>,
    make_plant: F,
    sink: &mut S,
) -> Result<Trace, SimError>
where
    P: Plant,
    F: Fn(&EventEffects) -> P,
    L: PositionLaw<f64> + Copy,
    S: Sink + ?Sized,
{
    match config.integrator {
        IntegratorKind::Rk4 => {
            run_loop::<EVENTS, _, _, _, _, _>(config, controller, make_plant, Rk4::new(), sink)
        }
        IntegratorKind::Euler => {
            run_loop::<EVENTS, _, _, _, _, _>(config, controller, make_plant, Euler::new(), sink)
        }
    }
}

/// The reference path to draw: the setpoint, or the trajectory sampled every 20 ms (at most
/// 2000 points) over `[0, duration]`.
fn reference_path(path: &Path<f64>, duration: f64) -> Vec<Vector3<f64>> {
    match path {
        Path::Setpoint(s) => vec![s.position],
        Path::Circle(_) | Path::Lemniscate(_) | Path::Waypoints(_) => {
            let points =
                ((duration / PATH_SAMPLE_PERIOD).ceil() as usize + 1).clamp(2, PATH_MAX_POINTS);
            let step = duration / (points - 1) as f64;
            (0..points)
                .map(|i| path.sample(i as f64 * step).position)
                .collect()
        }
    }
}

/// The sink protocol around the loop: `begin`, the loop, `finish` exactly once. `make_plant`
/// builds the plant under the events' effects so far (at the start and after each event);
/// `EVENTS` false (no events configured) compiles the event handling out, so that the plant is
/// never reassigned and the loop is the one without events.
fn run_loop<const EVENTS: bool, P, F, I, L, S>(
    config: &SimConfig,
    controller: Controller<f64, L>,
    make_plant: F,
    integrator: I,
    sink: &mut S,
) -> Result<Trace, SimError>
where
    P: Plant,
    F: Fn(&EventEffects) -> P,
    I: Integrator<P::State>,
    L: PositionLaw<f64> + Copy,
    S: Sink + ?Sized,
{
    let path = config.scenario.path();
    let n = config.ticks();
    let points = reference_path(&path, n as f64 * config.control_period);
    let info = RunInfo {
        scenario: config.scenario.name(),
        controller: config.law.name(),
        model: P::NAME,
        dt: config.control_period / config.substeps() as f64,
        control_period: config.control_period,
        reference_path: &points,
    };
    let result = match sink.begin(&info) {
        Ok(()) => closed_loop::<EVENTS, P, F, I, L, S>(
            config, &path, controller, make_plant, integrator, sink,
        ),
        Err(e) => Err(e.into()),
    };
    let finished = sink.finish();
    match (result, finished) {
        (Ok(trace), Ok(())) => Ok(trace),
        (Ok(_), Err(e)) => Err(e.into()),
        (Err(e), _) => Err(e),
    }
}

/// The loop itself (no `begin`/`finish`). Allocates only the trace and the event schedule,
/// once.
fn closed_loop<const EVENTS: bool, P, F, I, L, S>(
    config: &SimConfig,
    path: &Path<f64>,
    mut controller: Controller<f64, L>,
    make_plant: F,
    mut integrator: I,
    sink: &mut S,
) -> Result<Trace, SimError>
where
    P: Plant,
    F: Fn(&EventEffects) -> P,
    I: Integrator<P::State>,
    L: PositionLaw<f64> + Copy,
    S: Sink + ?Sized,
{
    let n = config.ticks();
    let substeps = config.substeps();
    let tc = config.control_period;
    let h = tc / substeps as f64;
    let noise = config.options.noise;
    let noisy = noise.is_active();
    let ideal = config.ideal_attitude;

    let mut plant = make_plant(&EventEffects::initial(config.options.wind.mean));
    let schedule = events::schedule(config);
    // Index of the next event to apply and its tick (`usize::MAX`: none left).
    let mut next_event = 0;
    let tick_of = |i: usize| {
        schedule
            .get(i)
            .map_or(usize::MAX, |e: &AppliedEvent| e.tick)
    };
    let mut event_tick = tick_of(0);
    let mut x = plant.initial_state(&config.scenario.start());
    let mut wind = WindProcess::new(&config.options.wind, tc, Rng::new(config.seed, STREAM_WIND));
    let mut noise_rng = Rng::new(config.seed, STREAM_NOISE);
    let mut trace = Trace::with_capacity(n + 1);

    for k in 0..=n {
        let t = k as f64 * tc;
        let reference = path.sample(t);
        if k > 0 {
            wind.advance();
        }
        if EVENTS && k == event_tick {
            while let Some(event) = schedule.get(next_event).filter(|e| e.tick == k) {
                plant = make_plant(&event.effects);
                wind.set_mean(event.effects.wind_mean);
                sink.event(event)?;
                next_event += 1;
            }
            event_tick = tick_of(next_event);
        }
        let truth = plant.observe(&x);
        let mut measured = truth;
        if noisy {
            noise.corrupt(&mut measured, &mut noise_rng, !ideal);
        }
        let (command, state) = if ideal {
            let command = ideal_attitude_tick(
                &mut controller,
                &plant,
                &mut x,
                &mut measured,
                &reference,
                tc,
            );
            (command, plant.observe(&x))
        } else {
            (controller.step(&measured, &reference, tc), truth)
        };
        let input = PlantInput::from_command(&command, wind.velocity());
        let rotor_speed = plant.rotor_speed(&x, &input);
        trace.push(t, &state, &reference, &command, &rotor_speed);
        sink.record(&TickRecord {
            t,
            state: &state,
            measured: &measured,
            reference: &reference,
            command: &command,
            rotor_speed: &rotor_speed,
        })?;
        if k == n {
            break;
        }
        for s in 0..substeps {
            integrator.step(&plant, t + s as f64 * h, &mut x, &input, h);
            if let Err(quantity) = plant.check_finite(&x) {
                return Err(SimError::NonFinite {
                    t: t + (s + 1) as f64 * h,
                    quantity,
                });
            }
        }
    }
    Ok(trace)
}

/// One ideal-attitude tick: the fixed point of the module documentation. Sets the plant's
/// attitude (and `measured`'s) to the attitude the returned command was computed with.
fn ideal_attitude_tick<P, L>(
    controller: &mut Controller<f64, L>,
    plant: &P,
    x: &mut P::State,
    measured: &mut State<f64>,
    reference: &Reference<f64>,
    tc: f64,
) -> Command<f64>
where
    P: Plant,
    L: PositionLaw<f64> + Copy,
{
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
    plant.impose_attitude(x, &measured.attitude);
    command
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Scenario;
    use crate::error::Quantity;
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
    struct Blowup;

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

    impl Plant for Blowup {
        const NAME: &'static str = "paper";
        fn params(&self) -> &PlantParams {
            unreachable!("not used by the loop")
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
        let controller = Controller::paper().unwrap();
        let mut probe = Probe::default();
        let err = run_loop::<false, _, _, _, _, _>(
            &config,
            controller,
            |_| Blowup,
            Rk4::new(),
            &mut probe,
        )
        .unwrap_err();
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
        let mut config = SimConfig {
            ideal_attitude: true,
            ..short(Scenario::Step)
        };
        config.design.limits.max_thrust = 100.0;
        config.design.vehicle.airframe.max_rotor_speed = 1000.0;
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
        let p = reference_path(&Scenario::Step.path(), 10.0);
        assert_eq!(p, vec![Vector3::new(1.0, 1.0, 1.0)]);
        let c = reference_path(&Scenario::Circle.path(), 20.0);
        assert_eq!(c.len(), 1001);
        assert_eq!(c[0], Vector3::new(0.0, 1.0, 0.0));
        let c = reference_path(&Scenario::Circle.path(), 3600.0);
        assert_eq!(c.len(), PATH_MAX_POINTS);
    }
}
