//! Simulator throughput: one closed-loop step (controller tick + RK4 plant step) with the paper
//! model and the rigid body, the full 10 s step scenario, and a 1,000-run Monte Carlo on 1 and 2
//! threads. `cargo bench --bench sim`.

use criterion::{Criterion, criterion_group, criterion_main};
use quadctl_core::{Controller, LawKind, Reference};
use quadctl_sim::{
    Integrator, McConfig, NullSink, PaperModel, Plant, PlantInput, PlantParams, RigidBody, Rk4,
    Scenario, SimConfig, monte_carlo, simulate,
};
use std::hint::black_box;

/// One closed-loop step of `plant`: observe, tick the controller, integrate 1 ms with RK4.
fn closed_loop_step<P: Plant>(c: &mut Criterion, name: &str, plant: P) {
    let mut controller = Controller::<f64>::paper().expect("paper design");
    let target = Reference::setpoint(nalgebra::Vector3::new(1.0, 1.0, 1.0));
    let start = quadctl_core::State::at_rest(nalgebra::Vector3::zeros());
    let mut x = plant.initial_state(&start);
    let mut rk4 = Rk4::new();
    let mut t = 0.0;
    let dt = 1e-3;
    c.bench_function(name, |b| {
        b.iter(|| {
            let measured = plant.observe(&x);
            let command = controller.step(&measured, black_box(&target), dt);
            let input = PlantInput::from_command(&command, nalgebra::Vector3::zeros());
            rk4.step(&plant, t, &mut x, &input, dt);
            t += dt;
            // Keep the run near its setpoint so every iteration does representative work.
            if t > 10.0 {
                x = plant.initial_state(&start);
                t = 0.0;
            }
        })
    });
}

fn benches(c: &mut Criterion) {
    closed_loop_step(
        c,
        "closed-loop step paper model",
        PaperModel::new(PlantParams::paper()),
    );
    closed_loop_step(
        c,
        "closed-loop step rigid body",
        RigidBody::new(PlantParams::paper()),
    );

    let step = SimConfig::paper(Scenario::Step, LawKind::InverseOptimal);
    c.bench_function("step scenario 10 s (10,001 ticks)", |b| {
        b.iter(|| simulate(black_box(&step), &mut NullSink).expect("step runs"))
    });

    let mut group = c.benchmark_group("monte carlo 1000 runs x 1 s");
    group.sample_size(10);
    let mut mc = McConfig::new(SimConfig {
        duration: 1.0,
        ..step
    });
    mc.runs = 1000;
    mc.converged_window = 0.5;
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        group.bench_function(format!("{threads} thread(s)"), |b| {
            b.iter(|| pool.install(|| monte_carlo(black_box(&mc)).expect("batch runs")))
        });
    }
    group.finish();
}

criterion_group!(sim, benches);
criterion_main!(sim);
