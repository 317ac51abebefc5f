//! The per-tick cost: the whole cascade (law + PID + mixer) and the inverse optimal law alone,
//! in f32 and f64, fed Euler angles or an estimator's quaternion. `cargo bench --bench tick`
//! (`-- "cascade tick"` for the Euler/quaternion comparison in one run).

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use quadctl_core::{
    Controller, EstimatedState, InverseOptimal, PositionLaw, Real, Reference, State,
};
use std::hint::black_box;

fn inputs<T: Real>() -> (State<T>, Reference<T>) {
    let mut state = State::at_rest(Vector3::new(T::c(0.2), T::c(-0.1), T::c(0.4)));
    state.velocity = Vector3::new(T::c(0.3), T::c(0.1), T::c(-0.05));
    state.attitude = Vector3::new(T::c(0.05), T::c(-0.08), T::c(0.02));
    state.attitude_rate = Vector3::new(T::c(0.1), T::c(0.0), T::c(-0.02));
    (
        state,
        Reference::setpoint(Vector3::new(T::one(), T::one(), T::one())),
    )
}

fn bench_cascade<T: Real>(c: &mut Criterion, name: &str) {
    let mut ctl = Controller::<T>::paper().expect("paper design");
    let (state, reference) = inputs::<T>();
    let dt = T::c(1e-3);
    c.bench_function(name, |b| {
        b.iter(|| ctl.step(black_box(&state), black_box(&reference), black_box(dt)))
    });
}

fn bench_law<T: Real>(c: &mut Criterion, name: &str) {
    let law = InverseOptimal::<T>::paper().expect("paper design");
    let (state, reference) = inputs::<T>();
    c.bench_function(name, |b| {
        let integral = nalgebra::Vector3::zeros();
        b.iter(|| {
            law.update(
                black_box(&state),
                black_box(&reference),
                black_box(&integral),
            )
        })
    });
}

/// The estimator's path: a quaternion and body rates turned into the state and one tick, for the
/// same attitude as [`inputs`]. With `trig`, [`EstimatedState::from_quaternion`] (the rotation's
/// `R33` and yaw sine/cosine carried into the tick, no trigonometry on the attitude); without,
/// [`State::from_quaternion`] (Euler angles only; the tick recomputes `cos`, `cos`, `sin_cos`).
fn bench_quaternion<T: Real>(c: &mut Criterion, name: &str, trig: bool) {
    let mut ctl = Controller::<T>::paper().expect("paper design");
    let (state, reference) = inputs::<T>();
    let a = state.attitude;
    let q = nalgebra::UnitQuaternion::from_euler_angles(a.x, a.y, a.z).into_inner();
    let body_rate = Vector3::new(T::c(0.1), T::c(0.0), T::c(-0.02));
    let dt = T::c(1e-3);
    c.bench_function(name, |b| {
        b.iter(|| {
            let (p, v, q, w) = (
                black_box(state.position),
                black_box(state.velocity),
                black_box(&q),
                black_box(body_rate),
            );
            if trig {
                let s = EstimatedState::from_quaternion(p, v, q, w);
                ctl.step(&s, black_box(&reference), black_box(dt))
            } else {
                let s = State::from_quaternion(p, v, q, w);
                ctl.step(&s, black_box(&reference), black_box(dt))
            }
        })
    });
}

/// The cascade designed for a vehicle (integral action and feed-forward on, x frame).
fn bench_vehicle<T: Real>(c: &mut Criterion, name: &str) {
    let mut ctl =
        Controller::<T>::for_vehicle(&quadctl_core::Vehicle::hummingbird()).expect("design");
    let (state, reference) = inputs::<T>();
    let dt = T::c(1e-3);
    c.bench_function(name, |b| {
        b.iter(|| ctl.step(black_box(&state), black_box(&reference), black_box(dt)))
    });
}

fn benches(c: &mut Criterion) {
    bench_cascade::<f64>(c, "cascade tick f64");
    bench_cascade::<f32>(c, "cascade tick f32");
    bench_quaternion::<f64>(c, "cascade tick f64, quaternion input", true);
    bench_quaternion::<f32>(c, "cascade tick f32, quaternion input", true);
    bench_quaternion::<f64>(c, "cascade tick f64, quaternion via Euler state", false);
    bench_quaternion::<f32>(c, "cascade tick f32, quaternion via Euler state", false);
    bench_vehicle::<f64>(c, "cascade tick f64, hummingbird, integral on");
    bench_vehicle::<f32>(c, "cascade tick f32, hummingbird, integral on");
    bench_law::<f64>(c, "ioc law f64");
    bench_law::<f32>(c, "ioc law f32");
}

criterion_group!(tick, benches);
criterion_main!(tick);
