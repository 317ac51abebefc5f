//! The largest CARE the core is tested on, on the target: the 12-state, 4-input hover
//! linearisation of the paper's quadrotor in f64 (soft-float doubles on the M4F), `Q = I`,
//! `R = I`, the problem of `quadctl_core::riccati`'s `quadrotor_hover_12x4` test. Its z and yaw
//! loops decouple into double integrators, so two 2x2 blocks of `P` have the closed form
//! `double_integrator_care(1, 1, gamma)` with `gamma = m^2` and `gamma = Izz^2`: the check.

use nalgebra::{Matrix2, SMatrix};
use quadctl_core::Vehicle;
use quadctl_core::riccati::{double_integrator_care, lqr};

/// States `[x, y, z, phi, theta, psi, xdot, ydot, zdot, p, q, r]`, inputs `[u1, u2, u3, u4]`.
pub type P12 = SMatrix<f64, 12, 12>;

/// Solves the problem; `None` if the solver returned an error.
#[inline(never)]
pub fn solve() -> Option<P12> {
    let v = Vehicle::<f64>::paper();
    let mut a = P12::zeros();
    for i in 0..6 {
        a[(i, i + 6)] = 1.0;
    }
    a[(6, 4)] = v.gravity; // xddot = g theta
    a[(7, 3)] = -v.gravity; // yddot = -g phi
    let mut b = SMatrix::<f64, 12, 4>::zeros();
    b[(8, 0)] = 1.0 / v.mass;
    b[(9, 1)] = 1.0 / v.inertia.x;
    b[(10, 2)] = 1.0 / v.inertia.y;
    b[(11, 3)] = 1.0 / v.inertia.z;
    let q = P12::identity();
    let r = SMatrix::<f64, 4, 4>::identity();
    lqr(&a, &b, &q, &r).ok().map(|s| s.p)
}

/// Largest relative error of the z and yaw blocks of `p` against their closed form.
pub fn closed_form_error(p: &P12) -> f64 {
    let v = Vehicle::<f64>::paper();
    let mut worst = 0.0f64;
    for (pos, vel, gamma) in [(2, 8, v.mass * v.mass), (5, 11, v.inertia.z * v.inertia.z)] {
        let cf = double_integrator_care(1.0, 1.0, gamma);
        let blk = Matrix2::new(p[(pos, pos)], p[(pos, vel)], p[(vel, pos)], p[(vel, vel)]);
        worst = worst.max((blk - cf).norm() / cf.norm());
    }
    worst
}
