//! Issue 11: users' references and initial states flown on the rigid body with rotor limits, 5 ms
//! rotor lag and the vehicle's geometry (`SimConfig::for_vehicle`: integral action,
//! feed-forward): a waypoint mission of 12 waypoints (longer than a core list holds), a
//! figure-8 with its own parameters from a perturbed start, and a sampled helix. The bounds
//! are the measured values (printed) with a margin, so a regression shows.

use nalgebra::Vector3;
use quadctl_core::{LawKind, State, Vehicle, Waypoint};
use quadctl_sim::{
    FlightReference, ModelKind, NullSink, SampledTrajectory, Scenario, SimConfig, SimResult,
    WaypointList, simulate,
};

fn run(config: &SimConfig) -> SimResult {
    simulate(config, &mut NullSink).expect("the run finishes")
}

fn rigid() -> SimConfig {
    SimConfig::for_vehicle(Scenario::Step, LawKind::InverseOptimal, &Vehicle::paper()).unwrap()
}

/// Largest 3-D tracking error over the samples with `t >= t0` [m].
fn max_error_after(r: &SimResult, t0: f64) -> f64 {
    max_error_within(r, t0, f64::INFINITY)
}

/// Largest 3-D tracking error over the samples with `t0 <= t <= t1` [m].
fn max_error_within(r: &SimResult, t0: f64, t1: f64) -> f64 {
    let tr = &r.trace;
    (0..tr.len())
        .filter(|&k| tr.t[k] >= t0 && tr.t[k] <= t1)
        .map(|k| {
            let e = tr.error(k).unwrap();
            (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt()
        })
        .fold(0.0, f64::max)
}

/// A survey pattern: take off, three lanes 2 m long 1 m apart at 1.5 m, yaw turning with each
/// lane, land back over the start. 12 waypoints, 2.5 s apart.
fn survey() -> Vec<Waypoint<f64>> {
    let pi = core::f64::consts::PI;
    let w = |x, y, z, yaw, t| Waypoint::new(Vector3::new(x, y, z), yaw, t);
    vec![
        w(0.0, 0.0, 0.0, 0.0, 0.0),
        w(0.0, 0.0, 1.5, 0.0, 3.0),
        w(2.0, 0.0, 1.5, 0.0, 5.5),
        w(2.0, 1.0, 1.5, 0.5 * pi, 8.0),
        w(0.0, 1.0, 1.5, pi, 10.5),
        w(0.0, 2.0, 1.5, 0.5 * pi, 13.0),
        w(2.0, 2.0, 1.5, 0.0, 15.5),
        w(2.0, 3.0, 1.5, 0.5 * pi, 18.0),
        w(0.0, 3.0, 1.5, pi, 20.5),
        w(0.0, 1.5, 1.5, -0.5 * pi, 23.0),
        w(0.0, 0.0, 1.0, 0.0, 25.5),
        w(0.0, 0.0, 0.5, 0.0, 28.0),
    ]
}

#[test]
fn a_twelve_waypoint_survey_is_flown_on_the_rigid_body() {
    /// Measured 0.0103 m (largest 3-D error over the flight), 1.7e-5 m at the end.
    const MAX_ERROR: f64 = 0.015;
    const FINAL_ERROR: f64 = 1e-4;
    let list = WaypointList::new(&survey()).unwrap();
    let config = rigid().with_reference(FlightReference::Waypoints(list));
    assert_eq!(config.duration, 30.0); // the last waypoint at 28 s, then 2 s to settle
    assert_eq!(config.model, ModelKind::Rigid);
    let r = run(&config);
    let m = &r.metrics;
    eprintln!(
        "survey: max {:.4} m, final {:.2e} m, rmse {:.4} m, tilt {:.1} deg, rotors saturated {:.3} s",
        m.max_error,
        m.final_error,
        m.rmse_3d,
        m.max_tilt.to_degrees(),
        m.time_rotor_saturated
    );
    assert!(m.max_error < MAX_ERROR, "{m:?}");
    assert!(m.final_error < FINAL_ERROR, "{m:?}");
    // It reaches each waypoint on time, within the flight's error bound.
    for p in survey() {
        let k = (p.time / config.control_period).round() as usize;
        let at = Vector3::from(r.trace.position[k]);
        assert!(
            (at - p.position).norm() < MAX_ERROR,
            "at t = {}: {at}",
            p.time
        );
    }
}

#[test]
fn a_figure_eight_of_its_own_parameters_from_a_perturbed_start() {
    /// Measured after the first 3 s: 0.035 m (the start is 0.34 m off the reference; the largest
    /// error, 0.44 m, is in the first second).
    const MAX_ERROR_AFTER_3S: f64 = 0.05;
    let fig8 = FlightReference::lemniscate([0.5, -0.5, 1.5], 1.5, 10.0, 0.3).unwrap();
    let mut config = rigid().with_reference(fig8);
    assert_eq!(config.duration, 20.0); // two laps
    let start = State {
        velocity: Vector3::new(0.0, 0.3, -0.2),
        attitude: Vector3::new(0.1, -0.05, 0.0),
        attitude_rate: Vector3::new(0.0, 0.2, 0.0),
        ..State::at_rest(Vector3::new(0.3, -0.7, 1.3))
    };
    config.initial_state = Some(start);
    let r = run(&config);
    // The trace starts at the given state (the rigid body's rates go through body rates and
    // back, (3), so they agree to rounding).
    let tr = &r.trace;
    assert_eq!(tr.position[0], [0.3, -0.7, 1.3]);
    assert_eq!(tr.velocity[0], [0.0, 0.3, -0.2]);
    assert_eq!(tr.attitude[0], [0.1, -0.05, 0.0]);
    for (a, b) in tr.attitude_rate[0].iter().zip([0.0, 0.2, 0.0]) {
        assert!((a - b).abs() < 1e-15, "{a} vs {b}");
    }
    let late = max_error_after(&r, 3.0);
    eprintln!(
        "figure-8: error after 3 s {late:.4} m, initial {:.3} m, tilt {:.1} deg",
        r.metrics.max_error,
        r.metrics.max_tilt.to_degrees()
    );
    assert!(late < MAX_ERROR_AFTER_3S, "{late}");
    // Yaw follows the lemniscate's constant 0.3 rad.
    let yaw = tr.attitude[tr.len() - 1][2];
    assert!((yaw - 0.3).abs() < 1e-3, "{yaw}");
}

/// The helix ends at 20 s with its last sample in motion: the reference then holds that point
/// (the velocity steps to zero, see `quadctl_core::sampled`), and the vehicle overshoots it by
/// about 1 cm before settling. The bounds are over the helix itself.
#[test]
fn a_sampled_helix_is_flown() {
    /// Measured: 4.0e-3 m over [2, 20] s (the start from rest lags the moving reference), 1.6e-5 m
    /// over [10, 20] s.
    const MAX_ERROR_2_20: f64 = 6e-3;
    const MAX_ERROR_10_20: f64 = 5e-5;
    // Radius 1 m, 0.5 rad/s, climbing 0.1 m/s, sampled at 10 Hz for 20 s.
    let (r0, w, climb) = (1.0, 0.5, 0.1);
    let t: Vec<f64> = (0..=200).map(|i| 0.1 * i as f64).collect();
    let pos: Vec<[f64; 3]> = t
        .iter()
        .map(|&t| [r0 * (w * t).cos(), r0 * (w * t).sin(), 1.0 + climb * t])
        .collect();
    let vel: Vec<[f64; 3]> = t
        .iter()
        .map(|&t| [-r0 * w * (w * t).sin(), r0 * w * (w * t).cos(), climb])
        .collect();
    let acc: Vec<[f64; 3]> = t
        .iter()
        .map(|&t| {
            [
                -r0 * w * w * (w * t).cos(),
                -r0 * w * w * (w * t).sin(),
                0.0,
            ]
        })
        .collect();
    let yaw: Vec<f64> = t.iter().map(|&t| w * t).collect();
    let helix = SampledTrajectory::new(&t, &pos, &vel, &acc, &yaw).unwrap();
    let config = rigid().with_reference(FlightReference::Sampled(helix));
    assert_eq!(config.duration, 22.0);
    let r = run(&config);
    // Starts at rest at the first sample, facing its yaw.
    assert_eq!(r.trace.position[0], [1.0, 0.0, 1.0]);
    let (early, late) = (
        max_error_within(&r, 2.0, 20.0),
        max_error_within(&r, 10.0, 20.0),
    );
    eprintln!(
        "helix: error over [2, 20] s {early:.2e} m, over [10, 20] s {late:.2e} m, max {:.4} m",
        r.metrics.max_error
    );
    assert!(early < MAX_ERROR_2_20, "{early}");
    assert!(late < MAX_ERROR_10_20, "{late}");
}

/// A hover reference from a displaced, moving, tilted start: back within 1 cm, and the given
/// initial state is checked (errors name the field).
#[test]
fn hover_from_a_disturbed_state_and_bad_initial_states() {
    let hover = FlightReference::hover([0.0, 0.0, 1.0], 0.0).unwrap();
    let mut config = rigid().with_reference(hover);
    config.initial_state = Some(State::from_quaternion(
        Vector3::new(0.4, -0.3, 0.8),
        Vector3::new(0.5, 0.0, 0.0),
        // 0.2 rad about x.
        &nalgebra::Quaternion::new(0.1f64.cos(), 0.1f64.sin(), 0.0, 0.0),
        Vector3::zeros(),
    ));
    let r = run(&config);
    assert!((r.trace.attitude[0][0] - 0.2).abs() < 1e-15);
    assert!(r.metrics.final_error < 0.01, "{:?}", r.metrics);
    for (state, field) in [
        (
            State::at_rest(Vector3::new(f64::NAN, 0.0, 0.0)),
            "initial_state.position[0]",
        ),
        (
            State {
                attitude: Vector3::new(0.0, 1.6, 0.0),
                ..State::at_rest(Vector3::zeros())
            },
            "initial_state.attitude[1]",
        ),
        (
            State {
                velocity: Vector3::new(0.0, 0.0, 1e3),
                ..State::at_rest(Vector3::zeros())
            },
            "initial_state.velocity[2]",
        ),
    ] {
        let bad = SimConfig {
            initial_state: Some(state),
            ..config.clone()
        };
        let err = simulate(&bad, &mut NullSink).unwrap_err();
        assert!(err.to_string().contains(field), "{err}");
    }
    // A zero quaternion gives NaN angles, named too.
    let zero = State::from_quaternion(
        Vector3::zeros(),
        Vector3::zeros(),
        &nalgebra::Quaternion::new(0.0, 0.0, 0.0, 0.0),
        Vector3::zeros(),
    );
    let bad = SimConfig {
        initial_state: Some(zero),
        ..config
    };
    let err = simulate(&bad, &mut NullSink).unwrap_err();
    assert!(
        err.to_string().contains("initial_state.attitude[0]"),
        "{err}"
    );
}
