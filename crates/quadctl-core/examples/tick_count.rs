//! Runs `n` control ticks of one input path, for instruction counts that machine load does not
//! change (BENCHMARKS.md, "The control tick"):
//!
//! ```sh
//! cargo build --release -p quadctl-core --example tick_count
//! valgrind --tool=callgrind --callgrind-out-file=/dev/null \
//!     target/release/examples/tick_count <euler|quaternion|quaternion-state> <f64|f32> <n>
//! ```
//!
//! `euler-trig` and `conversion` run the attitude part alone: the Euler tick's trigonometry
//! (`AttitudeTrig::from_euler`) or the quaternion conversion (`EstimatedState::from_quaternion`).
//!
//! The per-tick count is the difference of two runs (`n` = 20,000 and 10,000) over 10,000. The
//! inputs are those of `benches/tick.rs`.

use nalgebra::{UnitQuaternion, Vector3};
use quadctl_core::{AttitudeTrig, Controller, EstimatedState, Real, Reference, State};
use std::hint::black_box;

const PATHS: &str = "euler | quaternion | quaternion-state | euler-trig | conversion";

fn run<T: Real>(path: &str, n: usize) -> T {
    let mut ctl = Controller::<T>::paper().expect("paper design");
    let mut state = State::at_rest(Vector3::new(T::c(0.2), T::c(-0.1), T::c(0.4)));
    state.velocity = Vector3::new(T::c(0.3), T::c(0.1), T::c(-0.05));
    state.attitude = Vector3::new(T::c(0.05), T::c(-0.08), T::c(0.02));
    state.attitude_rate = Vector3::new(T::c(0.1), T::c(0.0), T::c(-0.02));
    let reference = Reference::setpoint(Vector3::new(T::one(), T::one(), T::one()));
    let a = state.attitude;
    let q = UnitQuaternion::from_euler_angles(a.x, a.y, a.z).into_inner();
    let body_rate = Vector3::new(T::c(0.1), T::c(0.0), T::c(-0.02));
    let dt = T::c(1e-3);
    let mut sum = T::zero();
    for _ in 0..n {
        let (p, v, q, w) = (
            black_box(state.position),
            black_box(state.velocity),
            black_box(&q),
            black_box(body_rate),
        );
        let cmd = match path {
            "euler" => ctl.step(black_box(&state), black_box(&reference), black_box(dt)),
            "quaternion" => {
                let s = EstimatedState::from_quaternion(p, v, q, w);
                ctl.step(&s, black_box(&reference), black_box(dt))
            }
            "quaternion-state" => {
                let s = State::from_quaternion(p, v, q, w);
                ctl.step(&s, black_box(&reference), black_box(dt))
            }
            // The attitude part alone: the Euler tick's trigonometry, or the conversion.
            "euler-trig" => {
                let t = AttitudeTrig::from_euler(black_box(&state.attitude));
                sum += black_box(t).tilt_cosine;
                continue;
            }
            "conversion" => {
                let s = EstimatedState::from_quaternion(p, v, q, w);
                sum += black_box(s).state().attitude.y;
                continue;
            }
            other => panic!("unknown path {other:?}: {PATHS}"),
        };
        sum += black_box(cmd).wrench.thrust;
    }
    sum
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (path, float, n) = match args.as_slice() {
        [_, p, f, n] => (p.as_str(), f.as_str(), n.parse().expect("n: a count")),
        _ => panic!("usage: tick_count <{PATHS}> <f64|f32> <n>"),
    };
    match float {
        "f64" => println!("{}", run::<f64>(path, n)),
        "f32" => println!("{}", run::<f32>(path, n)),
        other => panic!("unknown float {other:?}: f64 | f32"),
    }
}
