//! Flight where reality bites: the rigid body with rotor limits, 5 ms rotor lag and the vehicle's
//! geometry, for every vehicle preset, a mass sweep with and without integral action, and the
//! paper's circle on a heavier or lighter plant. Prints the tables quoted in the README.

use nalgebra::{Vector3, Vector4};
use quadctl_core::reference::Trajectory;
use quadctl_core::{Controller, LawKind, Vehicle};
use quadctl_sim::integrator::Integrator;
use quadctl_sim::{
    ModelKind, NullSink, Plant, PlantInput, PlantParams, RigidBody, Rk4, Scenario, SensorNoise,
    SimConfig, SimResult, simulate,
};

/// The step must end within this of (1, 1, 1) [m] (issue acceptance: 1 cm).
const STEP_FINAL_TOL: f64 = 0.01;
/// "Lost control": an error above this [m] at any time (the Monte Carlo's default threshold).
const LOST_CONTROL: f64 = 5.0;

fn run(config: &SimConfig) -> SimResult {
    simulate(config, &mut NullSink).expect("the run finishes")
}

fn max_error_after(r: &SimResult, t0: f64) -> f64 {
    let tr = &r.trace;
    (0..tr.len())
        .filter(|&k| tr.t[k] >= t0)
        .map(|k| {
            let e = tr.error(k).unwrap();
            (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt()
        })
        .fold(0.0, f64::max)
}

/// Every preset, `Design::for_vehicle`, rigid body, f64: the step ends within 1 cm, the circle
/// stays bounded (no loss of control); RMSE printed.
#[test]
fn every_preset_flies_the_step_and_the_circle_f64() {
    for name in Vehicle::<f64>::PRESETS {
        let vehicle = Vehicle::preset(name).unwrap();
        let step = run(
            &SimConfig::for_vehicle(Scenario::Step, LawKind::InverseOptimal, &vehicle).unwrap(),
        );
        let circle =
            run(
                &SimConfig::for_vehicle(Scenario::Circle, LawKind::InverseOptimal, &vehicle)
                    .unwrap(),
            );
        assert_eq!(step.config.model, ModelKind::Rigid);
        eprintln!(
            "| {name} | f64 | {:.2e} | {:.3} | {:.3} | {:.3} | {:.1} |",
            step.metrics.final_error,
            step.metrics.max_error,
            circle.metrics.rmse_3d,
            circle.metrics.max_error,
            circle.metrics.max_tilt.to_degrees(),
        );
        assert!(
            step.metrics.final_error < STEP_FINAL_TOL,
            "{name}: {:?}",
            step.metrics
        );
        assert!(step.metrics.max_error < LOST_CONTROL && step.metrics.max_tilt < 1.5);
        assert!(
            circle.metrics.max_error < LOST_CONTROL,
            "{name}: {:?}",
            circle.metrics
        );
        assert!(circle.metrics.max_tilt < core::f64::consts::FRAC_PI_2);
    }
}

/// The same flights with the f32 controller (the firmware's float) in the loop of the f64 rigid
/// body: the step ends within 1 cm and the circle stays bounded.
#[test]
fn every_preset_flies_the_step_and_the_circle_f32() {
    for name in Vehicle::<f64>::PRESETS {
        for scenario in [Scenario::Step, Scenario::Circle] {
            let config = SimConfig::for_vehicle(
                scenario,
                LawKind::InverseOptimal,
                &Vehicle::preset(name).unwrap(),
            )
            .unwrap();
            let (final_error, max_error) = fly_f32(&config, name);
            eprintln!(
                "| {name} | f32 | {} | final {final_error:.2e} | max {max_error:.3} |",
                scenario.name()
            );
            if scenario == Scenario::Step {
                assert!(
                    final_error < STEP_FINAL_TOL,
                    "{name} f32 step: {final_error}"
                );
            }
            assert!(
                max_error < LOST_CONTROL,
                "{name} f32 {}: {max_error}",
                scenario.name()
            );
        }
    }
}

/// A closed loop of the f64 rigid body around `Controller<f32>` (1 kHz, RK4 at 1 ms).
fn fly_f32(config: &SimConfig, name: &str) -> (f64, f64) {
    let vehicle32 = Vehicle::<f32>::preset(name).unwrap();
    let mut ctl = Controller::<f32>::for_vehicle(&vehicle32).unwrap();
    let plant = RigidBody::new(PlantParams {
        vehicle: config.design.vehicle,
        rotor_time_constant: config.rotor_time_constant,
        ..PlantParams::paper()
    });
    let mut x = plant.initial_state(&config.scenario.start());
    let mut rk4 = Rk4::new();
    let path = config.scenario.path();
    let dt = config.dt;
    let (mut max_error, mut final_error) = (0.0f64, 0.0f64);
    for k in 0..=config.ticks() {
        let t = k as f64 * dt;
        let s = plant.observe(&x);
        let r = path.sample(t);
        let c = |v: Vector3<f64>| v.map(|a| a as f32);
        let state = quadctl_core::State {
            position: c(s.position),
            velocity: c(s.velocity),
            attitude: c(s.attitude),
            attitude_rate: c(s.attitude_rate),
        };
        let reference = quadctl_core::Reference {
            position: c(r.position),
            velocity: c(r.velocity),
            acceleration: c(r.acceleration),
            yaw: r.yaw as f32,
        };
        let cmd = ctl.step(&state, &reference, dt as f32);
        final_error = (s.position - r.position).norm();
        max_error = max_error.max(final_error);
        let w: Vector4<f64> = cmd.rotor_speed_sq.map(|w| (w as f64).max(0.0).sqrt());
        let input = PlantInput {
            rotor_speed_cmd: w,
            ..PlantInput::hover(&config.design.vehicle)
        };
        rk4.step(&plant, t, &mut x, &input, dt);
    }
    (final_error, max_error)
}

/// Issue acceptance: the plant's mass 0.7 to 1.3 times the model's, in 5 % steps, rigid body,
/// the vehicle-derived design of the paper's vehicle (integral action on): the altitude and
/// horizontal error stays below 1 mm over t in [10, 20] s. Negative control: without integral
/// action the steady error at +-30 % is about 0.51 m (-1.70 m per unit of mass error).
#[test]
fn integral_action_removes_the_steady_error_of_a_mass_error() {
    const STEADY_TOL: f64 = 1e-3;
    let base = SimConfig {
        duration: 20.0,
        ..SimConfig::for_vehicle(Scenario::Step, LawKind::InverseOptimal, &Vehicle::paper())
            .unwrap()
    };
    for i in 0..=12 {
        let scale = 0.7 + 0.05 * i as f64;
        let mut c = base.clone();
        c.options.mismatch.mass_scale = scale;
        let on = max_error_after(&run(&c), 10.0);
        c.design.integral.enabled = false;
        let off = max_error_after(&run(&c), 10.0);
        eprintln!("| {scale:.2} | {on:.2e} | {off:.3} |");
        assert!(
            on < STEADY_TOL,
            "mass x{scale}: {on} m with integral action"
        );
        if (scale - 1.0).abs() > 0.29 {
            assert!(
                (off - 1.70 * (scale - 1.0).abs()).abs() < 0.02,
                "mass x{scale}: {off} m without"
            );
        }
    }
}

/// Issue acceptance: `quadctl simulate --scenario circle --model rigid --mass-scale M` (the
/// paper's design, unchanged) keeps control for M in [0.7, 1.3]: max error <= 1 m. Before the
/// attitude-first allocator and the thrust headroom it reached 549 m at M = 1.04.
#[test]
fn the_papers_circle_keeps_control_on_a_heavier_or_lighter_rigid_body() {
    for i in 0..=12 {
        let scale = 0.7 + 0.05 * i as f64;
        let mut c = SimConfig::paper(Scenario::Circle, LawKind::InverseOptimal);
        c.model = ModelKind::Rigid;
        c.options.mismatch.mass_scale = scale;
        let m = run(&c).metrics;
        eprintln!("| {scale:.2} | {:.3} | {:.3} |", m.max_error, m.rmse_3d);
        assert!(m.max_error <= 1.0, "mass x{scale}: {:?}", m);
    }
}

/// Issue acceptance: at hover (the step, settled by 10 s), a 20 % mass step and a 15 % drop of
/// the thrust coefficient are rejected to < 1 cm within 5 s by the vehicle-derived design
/// (integral action on), on the rigid body. Negative control: without integral action both
/// leave a steady error of centimetres to decimetres.
#[test]
fn payload_and_battery_sag_are_rejected_within_5_s() {
    use quadctl_sim::{Event, Events};
    const REJECTED: f64 = 0.01;
    for (what, event) in [
        ("mass x1.2", Event::mass_step(10.0, 1.2)),
        ("thrust factor x0.85", Event::thrust_factor_step(10.0, 0.85)),
    ] {
        let mut c = SimConfig {
            duration: 16.0,
            ..SimConfig::for_vehicle(Scenario::Step, LawKind::InverseOptimal, &Vehicle::paper())
                .unwrap()
        };
        c.events = Events::new(&[event]).unwrap();
        let on = run(&c);
        let (peak, after) = (max_error_after(&on, 10.0), max_error_after(&on, 15.0));
        c.design.integral.enabled = false;
        let off = max_error_after(&run(&c), 15.0);
        eprintln!(
            "| {what} | peak {peak:.3} m | after 5 s {after:.2e} m | without integral {off:.3} m |"
        );
        assert!(peak > 0.05, "{what}: the event should disturb ({peak} m)");
        assert!(after < REJECTED, "{what}: {after} m 5 s after the event");
        assert!(
            off > 5.0 * REJECTED,
            "{what}: without integral action {off} m"
        );
    }
}

/// Issue acceptance, the Monte Carlo of the robustness issue: 500 runs on the rigid body, 5 ms
/// rotor lag, drag 0.25 N s/m, mean wind U[0, 4) m/s with gusts of std 1 m/s, sensor noise
/// (position 5 mm, velocity 5 cm/s, attitude 5 mrad, rates 50 mrad/s), mass and inertia
/// U[0.7, 1.3], the vehicle-derived design of the paper's vehicle. Step: >= 99 % within 0.1 m
/// over the last second; circle: no loss of control and >= 95 % within 0.3 m.
#[test]
fn monte_carlo_of_the_vehicle_derived_design() {
    use quadctl_sim::{McConfig, monte_carlo};
    for scenario in [Scenario::Step, Scenario::Circle] {
        let mut base =
            SimConfig::for_vehicle(scenario, LawKind::InverseOptimal, &Vehicle::paper()).unwrap();
        base.options.drag = [0.25; 3];
        base.options.wind.gust_std = 1.0;
        base.options.noise = SensorNoise::new(0.005, 0.05, 0.005, 0.05);
        let mut mc = McConfig::new(base);
        mc.runs = 500;
        mc.seed = 1;
        mc.mass_spread = 0.3;
        mc.inertia_spread = 0.3;
        mc.wind_speed_max = 4.0;
        let s = monte_carlo(&mc).unwrap();
        let (w01, w03) = (s.within[0].share, s.within[1].share);
        eprintln!(
            "| {} | {} runs | lost control {} | NaN {} | within 0.1 m {:.1} % | within 0.3 m {:.1} % |",
            scenario.name(),
            s.runs,
            s.lost_control,
            s.diverged,
            100.0 * w01,
            100.0 * w03
        );
        assert_eq!((s.lost_control, s.diverged), (0, 0), "{}", scenario.name());
        if scenario == Scenario::Step {
            assert!(w01 >= 0.99, "step within 0.1 m: {w01}");
        } else {
            assert!(w03 >= 0.95, "circle within 0.3 m: {w03}");
        }
    }
}

/// Beyond the paper's references: a figure-8 and a waypoint mission (minimum-jerk segments)
/// flown on the rigid body with the vehicle-derived design of the paper's vehicle.
#[test]
fn the_figure8_and_the_waypoint_mission_are_flown() {
    for (scenario, rmse_bound) in [(Scenario::Figure8, 0.05), (Scenario::Mission, 0.01)] {
        let r = run(
            &SimConfig::for_vehicle(scenario, LawKind::InverseOptimal, &Vehicle::paper()).unwrap(),
        );
        let m = &r.metrics;
        eprintln!(
            "| {} | RMSE {:.4} m | max {:.4} m | final {:.2e} m | max tilt {:.1} deg |",
            scenario.name(),
            m.rmse_3d,
            m.max_error,
            m.final_error,
            m.max_tilt.to_degrees()
        );
        assert!(m.rmse_3d < rmse_bound, "{}: {:?}", scenario.name(), m);
        assert!(m.max_error < 10.0 * rmse_bound);
    }
}
