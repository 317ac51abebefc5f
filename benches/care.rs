//! The offline Riccati solve: the paper's 2x2 and 4x4 double integrators, the 3x3 and 6x6
//! double integrators with an integrator (integral action: a chain of three integrators, the
//! input on the last state), a 12x4 hover linearisation, plus the closed form.
//! `cargo bench --bench care`.

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Matrix2, Matrix3, Matrix4, SMatrix};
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

fn benches(c: &mut Criterion) {
    let az = Matrix2::new(0.0, 1.0, 0.0, 0.0);
    let bz = SMatrix::<f64, 2, 1>::new(0.0, 1.0);
    let rz = SMatrix::<f64, 1, 1>::new(0.03);
    c.bench_function("care 2x2 f64", |b| {
        b.iter(|| {
            solve_care(
                black_box(&az),
                black_box(&bz),
                black_box(&Matrix2::identity()),
                black_box(&rz),
            )
        })
    });
    let mut ap = Matrix4::zeros();
    ap[(0, 2)] = 1.0;
    ap[(1, 3)] = 1.0;
    let mut bp = SMatrix::<f64, 4, 2>::zeros();
    bp[(2, 0)] = 1.0;
    bp[(3, 1)] = 1.0;
    let rp = Matrix2::identity() * 0.001;
    c.bench_function("care 4x4 f64", |b| {
        b.iter(|| {
            solve_care(
                black_box(&ap),
                black_box(&bp),
                black_box(&Matrix4::identity()),
                black_box(&rp),
            )
        })
    });
    // Chains of three integrators (error integral, position, velocity), the input on the
    // velocity: one axis (3x3), and two axes (6x6, the state [i_x, i_y, p_x, p_y, v_x, v_y]).
    let a3 = Matrix3::new(0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0);
    let b3 = SMatrix::<f64, 3, 1>::new(0.0, 0.0, 1.0);
    let r3 = SMatrix::<f64, 1, 1>::new(0.03);
    c.bench_function("care 3x3 f64", |b| {
        b.iter(|| {
            solve_care(
                black_box(&a3),
                black_box(&b3),
                black_box(&Matrix3::identity()),
                black_box(&r3),
            )
        })
    });
    let mut a6 = SMatrix::<f64, 6, 6>::zeros();
    let mut b6 = SMatrix::<f64, 6, 2>::zeros();
    for i in 0..4 {
        a6[(i, i + 2)] = 1.0;
    }
    b6[(4, 0)] = 1.0;
    b6[(5, 1)] = 1.0;
    let r6 = Matrix2::identity() * 0.001;
    c.bench_function("care 6x6 f64", |b| {
        b.iter(|| {
            solve_care(
                black_box(&a6),
                black_box(&b6),
                black_box(&SMatrix::<f64, 6, 6>::identity()),
                black_box(&r6),
            )
        })
    });
    let (a12, b12) = hover_12x4();
    let q12 = SMatrix::<f64, 12, 12>::identity();
    let r4 = SMatrix::<f64, 4, 4>::identity();
    c.bench_function("care 12x4 f64", |b| {
        b.iter(|| {
            solve_care(
                black_box(&a12),
                black_box(&b12),
                black_box(&q12),
                black_box(&r4),
            )
        })
    });
    c.bench_function("care 2x2 closed form f64", |b| {
        b.iter(|| double_integrator_care(black_box(1.0), black_box(1.0), black_box(0.03)))
    });
}

criterion_group!(care, benches);
criterion_main!(care);
