//! Properties of the tick over arbitrary inputs, NaN, Inf and huge values included: no panic,
//! finite outputs, limits held. 10,000 cases per property (run the suite in release).

use nalgebra::{Matrix3, Quaternion, Vector3};
use proptest::prelude::*;
use quadctl_core::{
    Command, Controller, Design, EstimatedState, Flags, LawKind, Measurement, PositionLaw, Real,
    Reference, State, Vehicle, pid::AttitudePidConfig,
};

/// Any f64 at all, weighted towards the troublesome ones.
fn any_value() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -10.0..10.0f64,
        2 => -1e4..1e4f64,
        1 => proptest::num::f64::ANY,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(1e300),
        1 => Just(-3.4e38),
    ]
}

fn vec3() -> impl Strategy<Value = Vector3<f64>> {
    (any_value(), any_value(), any_value()).prop_map(|(a, b, c)| Vector3::new(a, b, c))
}

fn state() -> impl Strategy<Value = State<f64>> {
    (vec3(), vec3(), vec3(), vec3()).prop_map(|(position, velocity, attitude, attitude_rate)| {
        State {
            position,
            velocity,
            attitude,
            attitude_rate,
        }
    })
}

fn reference() -> impl Strategy<Value = Reference<f64>> {
    (vec3(), vec3(), vec3(), any_value()).prop_map(|(position, velocity, acceleration, yaw)| {
        Reference {
            position,
            velocity,
            acceleration,
            yaw,
        }
    })
}

fn dt() -> impl Strategy<Value = f64> {
    prop_oneof![4 => 1e-5..0.05f64, 1 => any_value()]
}

fn cast<T: Real>(v: &Vector3<f64>) -> Vector3<T> {
    v.map(|x| T::c(x))
}

/// `r` in `T`, field by field.
fn cast_reference<T: Real>(r: &Reference<f64>) -> Reference<T> {
    Reference {
        position: cast(&r.position),
        velocity: cast(&r.velocity),
        acceleration: cast(&r.acceleration),
        yaw: T::c(r.yaw),
    }
}

fn check<T: Real>(cmd: &Command<T>, design: &Design<f64>) -> Result<(), TestCaseError> {
    let d = &cmd.diagnostics;
    let p = &d.position;
    let finite = cmd.wrench.thrust.is_finite()
        && cmd.wrench.torque.iter().all(|x| x.is_finite())
        && cmd.rotor_speed_sq.iter().all(|x| x.is_finite())
        && d.attitude_ref.iter().all(|x| x.is_finite())
        && d.attitude_error.iter().all(|x| x.is_finite())
        && d.achieved.thrust.is_finite()
        && d.achieved.torque.iter().all(|x| x.is_finite())
        && d.residual.thrust.is_finite()
        && d.residual.torque.iter().all(|x| x.is_finite())
        && [
            p.thrust,
            p.roll_ref,
            p.pitch_ref,
            p.lyapunov_z,
            p.lyapunov_p,
            p.v1,
            p.gamma_alt,
            p.gamma_pos,
        ]
        .iter()
        .all(|x| x.is_finite())
        && p.chi_z
            .iter()
            .chain(p.chi_p.iter())
            .chain(p.u_p.iter())
            .all(|x| x.is_finite());
    prop_assert!(finite, "non-finite output: {:?}", cmd);
    let l = &design.limits;
    let u1 = cmd.wrench.thrust.to_f64();
    prop_assert!(
        u1 >= l.actuator.min_thrust && u1 <= l.actuator.max_thrust,
        "thrust {u1}"
    );
    let tilt = d.attitude_ref.x.abs().max(d.attitude_ref.y.abs()).to_f64();
    prop_assert!(tilt <= l.actuator.max_tilt * (1.0 + 1e-6), "tilt {tilt}");
    let wmax = (design.vehicle.airframe.max_rotor_speed * design.vehicle.airframe.max_rotor_speed)
        * (1.0 + 1e-6);
    prop_assert!(
        cmd.rotor_speed_sq
            .iter()
            .all(|w| w.to_f64() >= 0.0 && w.to_f64() <= wmax)
    );
    Ok(())
}

fn run<T: Real>(
    kind: LawKind,
    s: &State<f64>,
    r: &Reference<f64>,
    dt: f64,
    ticks: usize,
) -> Result<(), TestCaseError> {
    let design = Design::<f64>::paper();
    let mut ctl =
        Controller::<T>::with_law(kind, &Design::paper(), AttitudePidConfig::paper()).unwrap();
    let state = State {
        position: cast(&s.position),
        velocity: cast(&s.velocity),
        attitude: cast(&s.attitude),
        attitude_rate: cast(&s.attitude_rate),
    };
    let reference = cast_reference(r);
    for _ in 0..ticks {
        let cmd = ctl.step(&state, &reference, T::c(dt));
        check(&cmd, &design)?;
        let screened = quadctl_core::guard::screen(
            &state,
            &reference,
            T::c(dt),
            &quadctl_core::Limits::paper(),
        );
        prop_assert_eq!(
            !screened.is_empty(),
            cmd.diagnostics.flags.contains(Flags::SAFE_COMMAND)
        );
    }
    Ok(())
}

/// A vehicle-derived cascade fed an estimator-style state: an arbitrary quaternion (zero, NaN,
/// Inf, huge, tiny and non-unit components included) and body rates, through the state alone
/// ([`State::from_quaternion`]) and with the rotation's trigonometry
/// ([`EstimatedState::from_quaternion`]).
fn run_vehicle<T: Real>(
    preset: usize,
    q: [f64; 4],
    s: &State<f64>,
    r: &Reference<f64>,
    dt: f64,
) -> Result<(), TestCaseError> {
    let q = Quaternion::new(T::c(q[0]), T::c(q[1]), T::c(q[2]), T::c(q[3]));
    let (p, v, w) = (cast(&s.position), cast(&s.velocity), cast(&s.attitude_rate));
    run_measured::<T, _>(preset, &State::from_quaternion(p, v, &q, w), r, dt)?;
    run_measured::<T, _>(preset, &EstimatedState::from_quaternion(p, v, &q, w), r, dt)
}

/// Three ticks of a vehicle-derived cascade on `measurement`: the outputs are finite and within
/// the limits, and the safe command comes exactly when the screen or the attitude's
/// trigonometry says so.
fn run_measured<T: Real, M: Measurement<T>>(
    preset: usize,
    measurement: &M,
    r: &Reference<f64>,
    dt: f64,
) -> Result<(), TestCaseError> {
    let name = Vehicle::<f64>::PRESETS[preset % Vehicle::<f64>::PRESETS.len()];
    let design = Design::for_vehicle(&Vehicle::<f64>::preset(name).unwrap()).unwrap();
    let mut ctl = Controller::<T>::for_vehicle(&Vehicle::<T>::preset(name).unwrap()).unwrap();
    let reference = cast_reference(r);
    let state = measurement.state();
    for _ in 0..3 {
        let cmd = ctl.step(measurement, &reference, T::c(dt));
        check(&cmd, &design)?;
        let screened = quadctl_core::guard::screen(state, &reference, T::c(dt), ctl.law().limits());
        let expected = !screened.is_empty() || !measurement.trig().is_finite();
        prop_assert_eq!(
            expected,
            cmd.diagnostics.flags.contains(Flags::SAFE_COMMAND)
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 10_000, ..ProptestConfig::default() })]

    #[test]
    fn vehicle_designs_with_quaternion_states_are_total(
        preset in 0usize..4,
        q in (any_value(), any_value(), any_value(), any_value()),
        s in state(),
        r in reference(),
        dt in dt(),
    ) {
        let q = [q.0, q.1, q.2, q.3];
        run_vehicle::<f32>(preset, q, &s, &r, dt)?;
        run_vehicle::<f64>(preset, q, &s, &r, dt)?;
    }

    /// Arbitrary 3x3 matrices (not rotations, NaN, Inf, huge entries) as an estimator's
    /// rotation: the same guarantees.
    #[test]
    fn rotation_states_are_total(
        preset in 0usize..4,
        m in (vec3(), vec3(), vec3()),
        s in state(),
        r in reference(),
        dt in dt(),
    ) {
        let rot = Matrix3::from_columns(&[m.0, m.1, m.2]);
        let (p, v, w) = (s.position, s.velocity, s.attitude_rate);
        run_measured::<f64, _>(preset, &EstimatedState::from_rotation(p, v, &rot, w), &r, dt)?;
        let rot32 = rot.map(|x| x as f32);
        let (p, v, w) = (cast(&p), cast(&v), cast(&w));
        run_measured::<f32, _>(preset, &EstimatedState::from_rotation(p, v, &rot32, w), &r, dt)?;
    }

    #[test]
    fn the_allocator_is_total_for_every_preset(preset in 0usize..4, w in (any_value(), vec3())) {
        let name = Vehicle::<f64>::PRESETS[preset];
        let v = Vehicle::<f64>::preset(name).unwrap();
        let mixer = quadctl_core::mixer::Mixer::new(&v);
        let out = mixer.mix(&quadctl_core::Wrench { thrust: w.0, torque: w.1 });
        let f = &v.airframe;
        let (lo, hi) = (f.min_rotor_speed * f.min_rotor_speed, f.max_rotor_speed * f.max_rotor_speed);
        prop_assert!(out.rotor_speed_sq.iter().all(|x| x.is_finite() && *x >= lo && *x <= hi), "{:?}", out);
        prop_assert_eq!(out.achieved, mixer.wrench(&out.rotor_speed_sq));
        prop_assert!(out.residual.thrust.is_finite() && out.residual.torque.iter().all(|x| x.is_finite()));
    }

    #[test]
    fn ioc_tick_is_total_f64(s in state(), r in reference(), dt in dt()) {
        run::<f64>(LawKind::InverseOptimal, &s, &r, dt, 3)?;
    }

    #[test]
    fn ioc_tick_is_total_f32(s in state(), r in reference(), dt in dt()) {
        run::<f32>(LawKind::InverseOptimal, &s, &r, dt, 3)?;
    }

    #[test]
    fn baselines_are_total(s in state(), r in reference(), dt in dt(), lqr in any::<bool>()) {
        let kind = if lqr { LawKind::Lqr } else { LawKind::Pd };
        run::<f32>(kind, &s, &r, dt, 2)?;
        run::<f64>(kind, &s, &r, dt, 2)?;
    }
}

/// A guarded tick falls back without touching the PID state: the next good tick is the same
/// as if the bad one never happened.
#[test]
fn safe_command_leaves_the_pid_state_alone() {
    let design = Design::<f64>::paper();
    let mut a =
        Controller::<f64>::with_law(LawKind::InverseOptimal, &design, AttitudePidConfig::paper())
            .unwrap();
    let mut b = a;
    let s = State::at_rest(Vector3::new(0.1, 0.2, 0.3));
    let r = Reference::setpoint(Vector3::new(1.0, 1.0, 1.0));
    a.step(&s, &r, 1e-3);
    b.step(&s, &r, 1e-3);
    let mut bad = s;
    bad.attitude.x = f64::NAN;
    assert!(
        b.step(&bad, &r, 1e-3)
            .diagnostics
            .flags
            .contains(Flags::SAFE_COMMAND)
    );
    let ca = a.step(&s, &r, 1e-3);
    let cb = b.step(&s, &r, 1e-3);
    assert_eq!(ca.wrench, cb.wrench);
}
