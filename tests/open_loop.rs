//! The plant from outside: `OpenLoopPlant` fed the commands a closed-loop run applied reproduces
//! that run's states bit for bit (issue 11's acceptance), and a foreign controller in the loop
//! (`simulate_external`) that answers what the built-in controller answers reproduces the
//! built-in run bit for bit.

mod common;

use quadctl_core::{Command, Controller, LawKind, Reference, State};
use quadctl_sim::{
    ExternalController, IntegratorKind, LogError, ModelKind, NullSink, OpenLoopPlant, PlantCommand,
    PlantState, RunInfo, Scenario, SensorNoise, SimConfig, Sink, TickRecord, simulate,
    simulate_external,
};

/// Keeps every tick's command and measured state.
#[derive(Default)]
struct Recorder {
    commands: Vec<Command<f64>>,
    measured: Vec<State<f64>>,
}

impl Sink for Recorder {
    fn begin(&mut self, _: &RunInfo<'_>) -> Result<(), LogError> {
        Ok(())
    }
    fn record(&mut self, rec: &TickRecord<'_>) -> Result<(), LogError> {
        self.commands.push(*rec.command);
        self.measured.push(*rec.measured);
        Ok(())
    }
    fn finish(&mut self) -> Result<(), LogError> {
        Ok(())
    }
}

/// A run with everything that makes the plant change over time: gusts, drag, noise, mismatch,
/// three events, substeps (dt = T_c / 4), the circle from a perturbed initial state.
fn busy(model: ModelKind, integrator: IntegratorKind, events: bool) -> SimConfig {
    let mut c = SimConfig {
        model,
        integrator,
        duration: 1.5,
        dt: 2.5e-4,
        control_period: 1e-3,
        seed: 11,
        ..SimConfig::paper(Scenario::Circle, LawKind::InverseOptimal)
    };
    c.initial_state = Some(State {
        velocity: nalgebra::Vector3::new(0.3, -0.2, 0.1),
        attitude: nalgebra::Vector3::new(0.05, -0.04, 0.2),
        attitude_rate: nalgebra::Vector3::new(0.1, 0.0, -0.1),
        ..State::at_rest(nalgebra::Vector3::new(0.1, 0.9, 0.0))
    });
    common::gusty(&mut c);
    c.options.noise = SensorNoise::new(0.005, 0.0, 0.002, 0.0);
    c.options.mismatch.mass_scale = 1.1;
    c.options.mismatch.thrust_factor_scale = 0.95;
    if events {
        c.events = common::one_of_each([0.3, 0.7, 1.0, 1.2], [0.0, 2.0, 0.0]);
    }
    c
}

/// The half of the command the model reads: the wrench (paper), the rotor speeds (rigid).
fn replayed(model: ModelKind, c: &Command<f64>) -> PlantCommand {
    match model {
        ModelKind::Paper => PlantCommand::Wrench(c.wrench),
        ModelKind::Rigid => PlantCommand::RotorSpeedSquared(c.rotor_speed_sq.into()),
    }
}

#[test]
fn open_loop_replay_matches_the_closed_loop_bit_for_bit() {
    for model in [ModelKind::Paper, ModelKind::Rigid] {
        for integrator in [IntegratorKind::Rk4, IntegratorKind::Euler] {
            for events in [false, true] {
                let config = busy(model, integrator, events);
                let mut rec = Recorder::default();
                let run = simulate(&config, &mut rec).unwrap();
                let tr = &run.trace;
                let mut plant = OpenLoopPlant::new(&config).unwrap();
                let mut x = plant.start();
                let what = format!("{model:?} {integrator:?} events {events}");
                for k in 0..tr.len() {
                    let truth = plant.observe(&x).unwrap();
                    let want = State {
                        position: tr.position[k].into(),
                        velocity: tr.velocity[k].into(),
                        attitude: tr.attitude[k].into(),
                        attitude_rate: tr.attitude_rate[k].into(),
                    };
                    assert_eq!(
                        common::state_bits(&truth),
                        common::state_bits(&want),
                        "{what}: tick {k}"
                    );
                    // The same noise draw as the run's measurement.
                    let measured = plant.measure(&x).unwrap();
                    assert_eq!(
                        common::state_bits(&measured),
                        common::state_bits(&rec.measured[k]),
                        "{what}: tick {k}"
                    );
                    if let PlantState::Rigid(r) = x {
                        let rotors: [f64; 4] = r.rotor_speed.into();
                        assert_eq!(
                            rotors.map(f64::to_bits),
                            tr.rotor_speed[k].map(f64::to_bits)
                        );
                    }
                    if k + 1 < tr.len() {
                        let u = replayed(model, &rec.commands[k]);
                        x = plant.step(&x, &u, config.control_period).unwrap();
                    }
                }
                assert_eq!(plant.time(), tr.t[tr.len() - 1], "{what}");
            }
        }
    }
}

/// Stepping two control periods at once is stepping one twice.
#[test]
fn a_long_step_is_consecutive_periods() {
    let config = busy(ModelKind::Rigid, IntegratorKind::Rk4, true);
    let u = PlantCommand::wrench(11.0, [1e-4, -2e-4, 0.0]);
    let mut a = OpenLoopPlant::new(&config).unwrap();
    let mut b = OpenLoopPlant::new(&config).unwrap();
    let mut xa = a.start();
    let mut xb = b.start();
    for _ in 0..400 {
        xa = a.step(&xa, &u, 2e-3).unwrap();
        xb = b.step(&xb, &u, 1e-3).unwrap();
        xb = b.step(&xb, &u, 1e-3).unwrap();
    }
    assert_eq!(xa, xb);
    assert_eq!(a.time(), b.time());
}

/// A foreign controller that is the built-in one, answering with the half of the command the
/// model reads.
struct Wrapped {
    inner: Controller<f64, quadctl_core::PositionController<f64>>,
    model: ModelKind,
    calls: usize,
}

impl ExternalController for Wrapped {
    type Error = std::convert::Infallible;
    fn step(
        &mut self,
        state: &State<f64>,
        reference: &Reference<f64>,
        dt: f64,
    ) -> Result<PlantCommand, Self::Error> {
        self.calls += 1;
        Ok(replayed(self.model, &self.inner.step(state, reference, dt)))
    }
}

#[test]
fn a_foreign_controller_runs_the_same_loop() {
    for model in [ModelKind::Paper, ModelKind::Rigid] {
        let config = busy(model, IntegratorKind::Rk4, true);
        let builtin = simulate(&config, &mut NullSink).unwrap();
        let inner = Controller::with_law(config.law, &config.design, config.attitude_pid).unwrap();
        let mut ours = Wrapped {
            inner,
            model,
            calls: 0,
        };
        let run = simulate_external(&config, &mut ours, &mut NullSink).unwrap();
        assert_eq!(ours.calls, builtin.trace.len());
        let (a, b) = (&builtin.trace, &run.trace);
        assert_eq!(a.t, b.t);
        for k in 0..a.len() {
            for (x, y) in [
                (a.position[k], b.position[k]),
                (a.velocity[k], b.velocity[k]),
                (a.attitude[k], b.attitude[k]),
                (a.attitude_rate[k], b.attitude_rate[k]),
            ] {
                assert_eq!(
                    x.map(f64::to_bits),
                    y.map(f64::to_bits),
                    "{model:?} tick {k}"
                );
            }
        }
        assert_eq!(builtin.metrics.rmse_3d, run.metrics.rmse_3d);
    }
}

/// A foreign controller that answers its `n`-th call (from 1) with `answer(n)`, whatever the
/// state.
struct Scripted<F>(usize, F);

impl<F: FnMut(usize) -> Result<PlantCommand, String>> ExternalController for Scripted<F> {
    type Error = String;
    fn step(&mut self, _: &State<f64>, _: &Reference<f64>, _: f64) -> Result<PlantCommand, String> {
        self.0 += 1;
        (self.1)(self.0)
    }
}

/// A controller that fails at its 100th call: the run stops there with the tick's time, and the
/// error is the controller's own.
#[test]
fn a_foreign_controller_error_stops_the_run() {
    let mut fails = Scripted(0, |n| {
        if n > 100 {
            Err("ZeroDivisionError".into())
        } else {
            Ok(PlantCommand::wrench(9.806, [0.0; 3]))
        }
    });
    let config = SimConfig::paper(Scenario::Step, LawKind::InverseOptimal);
    let err = simulate_external(&config, &mut fails, &mut NullSink).unwrap_err();
    match &err {
        quadctl_sim::ControllerRunError::Controller { t, error } => {
            assert_eq!((*t, error.as_str()), (0.1, "ZeroDivisionError"));
        }
        other => panic!("{other}"),
    }
    assert_eq!(
        err.to_string(),
        "controller at t = 0.1 s: ZeroDivisionError"
    );

    // Answers NaN thrust: a typed error naming the command's component.
    let nan = || Scripted(0, |_| Ok(PlantCommand::wrench(f64::NAN, [0.0; 3])));
    let err = simulate_external(&config, &mut nan(), &mut NullSink).unwrap_err();
    assert!(
        err.to_string()
            .contains("command.thrust = NaN: must be finite"),
        "{err}"
    );
    let ideal = SimConfig {
        ideal_attitude: true,
        ..config
    };
    let err = simulate_external(&ideal, &mut nan(), &mut NullSink).unwrap_err();
    assert!(err.to_string().contains("ideal_attitude"), "{err}");
}
