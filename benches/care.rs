//! The offline Riccati solve: the paper's 2x2 and 4x4 double integrators, the 3x3 and 6x6
//! double integrators with an integrator (integral action: a chain of three integrators, the
//! input on the last state), a 12x4 hover linearisation, plus the closed form.
//! `cargo bench --bench care`.

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::SMatrix;
use quadctl_core::riccati::{double_integrator_care, solve_care};
use std::hint::black_box;

#[allow(non_snake_case)]
fn hover_12x4() -> (SMatrix<f64, 12, 12>, SMatrix<f64, 12, 4>) {
    // state [x y z phi theta psi xd yd zd p q r], input [u1 u2 u3 u4], about hover.
    let (g, m, ixx, iyy, izz) = (9.806, 1.0, 2.3e-3, 2.3e-3, 5.09e-3);
    let mut A = SMatrix::<f64, 12, 12>::zeros();
    for i in 0..6 {
        A[(i, i + 6)] = 1.0;
    }
    A[(6, 4)] = g;
    A[(7, 3)] = -g;
    let mut B = SMatrix::<f64, 12, 4>::zeros();
    B[(8, 0)] = 1.0 / m;
    B[(9, 1)] = 1.0 / ixx;
    B[(10, 2)] = 1.0 / iyy;
    B[(11, 3)] = 1.0 / izz;
    (A, B)
}

/// A CARE `(A, B, Q, R)` with `N` states and `M` inputs.
type Care<const N: usize, const M: usize> = (
    SMatrix<f64, N, N>,
    SMatrix<f64, N, M>,
    SMatrix<f64, N, N>,
    SMatrix<f64, M, M>,
);

/// Benchmarks `solve_care` on one problem.
fn bench_care<const N: usize, const M: usize>(
    c: &mut Criterion,
    name: &str,
    (a, b, q, r): Care<N, M>,
) {
    c.bench_function(name, |bench| {
        bench.iter(|| solve_care(black_box(&a), black_box(&b), black_box(&q), black_box(&r)))
    });
}

/// `M` chains of `N / M` integrators, interleaved (state `[x_1 .. x_M, x_1' .. x_M', ...]`),
/// input `i` on the last state of chain `i`; `Q = I`, `R = gamma I`.
fn chains<const N: usize, const M: usize>(gamma: f64) -> Care<N, M> {
    let unit = |cond: bool| if cond { 1.0 } else { 0.0 };
    (
        SMatrix::from_fn(|i, j| unit(j == i + M)),
        SMatrix::from_fn(|i, j| unit(i == N - M + j)),
        SMatrix::identity(),
        SMatrix::identity() * gamma,
    )
}

fn benches(c: &mut Criterion) {
    // The paper's z (2x2, gamma_z = 0.03) and position (4x4, gamma_p = 0.001) problems.
    bench_care(c, "care 2x2 f64", chains::<2, 1>(0.03));
    bench_care(c, "care 4x4 f64", chains::<4, 2>(0.001));
    // Chains of three integrators (error integral, position, velocity), the input on the
    // velocity: one axis (3x3), and two axes (6x6, the state [i_x, i_y, p_x, p_y, v_x, v_y]).
    bench_care(c, "care 3x3 f64", chains::<3, 1>(0.03));
    bench_care(c, "care 6x6 f64", chains::<6, 2>(0.001));
    let (a12, b12) = hover_12x4();
    let hover = (a12, b12, SMatrix::identity(), SMatrix::identity());
    bench_care(c, "care 12x4 f64", hover);
    c.bench_function("care 2x2 closed form f64", |b| {
        b.iter(|| double_integrator_care(black_box(1.0), black_box(1.0), black_box(0.03)))
    });
}

criterion_group!(care, benches);
criterion_main!(care);
