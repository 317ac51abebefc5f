//! Theorems 1 and 2 for the integral-augmented design ([`quadctl_core::IntegralAction`]),
//! checked numerically as `tests/paper_claims.rs` checks the paper's, each with a negative
//! control that must fail.
//!
//! What carries over (see the docs of `quadctl_core::design::IntegralAction`): with
//! `chi_z = [int e_z, e_z, de_z]` and `chi_p = [int e_x, int e_y, e_x, e_y, de_x, de_y]` the
//! error dynamics are `chi' = A chi + B(t) u` with `A` a chain of integrators and the paper's
//! time-varying `B_z(t) = B_z0 T1`, `B_p(t) = B_p0 T2`; Lemma 1 and Remark 1 do not involve `A`,
//! so under Assumptions 1 and 3 (ideal attitude), no input limits and a constant reference,
//! (i) `V(t) <= V(0) exp(-alpha t)` with `alpha = lambda_min(Q) / lambda_max(P)` over the
//! augmented `Q`, `P`, and (ii) the accumulated augmented cost equals `V(chi(0))`.

use nalgebra::{Matrix3, SMatrix, Vector3};
use quadctl_core::{IntegralAction, LawKind};
use quadctl_sim::{NullSink, Scenario, SimConfig, SimResult, simulate};

/// The step under ideal attitude with integral action, no limits acting (see
/// [`SimConfig::unconstrained`] for why the thrust and rotor limits are raised).
fn augmented(dt: f64) -> SimConfig {
    let mut c = SimConfig {
        dt,
        control_period: dt,
        duration: 20.0,
        ..SimConfig::paper(Scenario::Step, LawKind::InverseOptimal)
    }
    .unconstrained();
    // The integral bounds (anti-windup) are input limits too: raised so they never act.
    c.design.integral = IntegralAction {
        max_accel_z: 1e3,
        max_accel_p: 1e3,
        ..IntegralAction::on(c.design.vehicle.gravity)
    };
    c
}

fn run(c: &SimConfig) -> SimResult {
    let r = simulate(c, &mut NullSink).expect("the run finishes");
    let bad: Vec<(usize, u32)> = r
        .trace
        .flags
        .iter()
        .copied()
        .enumerate()
        .filter(|&(_, f)| f != 0)
        .take(5)
        .collect();
    assert!(bad.is_empty(), "a limit acted: {bad:?}");
    r
}

/// (i) for the augmented states, with the alphas of the augmented design. Negative control: the
/// same check on a run without Assumption 3 (the real attitude loop) must fail.
#[test]
fn augmented_lyapunov_function_decays_exponentially() {
    const SLACK: f64 = 1e-9;
    let c = augmented(1e-3);
    let g = c.design.build().unwrap();
    let r = run(&c);
    let tr = &r.trace;
    let (vz0, vp0) = (tr.lyapunov_z[0], tr.lyapunov_p[0]);
    assert!(vz0 > 0.0 && vp0 > 0.0);
    let holds = |az: f64, ap: f64| {
        (1..tr.len()).all(|k| {
            let t = tr.t[k];
            tr.lyapunov_z[k] <= vz0 * (-az * t).exp() * (1.0 + SLACK)
                && tr.lyapunov_p[k] <= vp0 * (-ap * t).exp() * (1.0 + SLACK)
        })
    };
    let (az, ap) = (g.alpha_z(), g.alpha_p());
    eprintln!("augmented alpha_z = {az:.4}, alpha_p = {ap:.4}");
    assert!(holds(az, ap), "V(t) <= V(0) exp(-alpha t) fails");
    // Negative control: the same check on the same design flown with the real attitude loop
    // (Assumption 3 does not hold, the thrust direction lags) must fail.
    let real = simulate(
        &SimConfig {
            ideal_attitude: false,
            ..c
        },
        &mut NullSink,
    )
    .unwrap();
    let rt = &real.trace;
    let real_holds = (1..rt.len()).all(|k| {
        let t = rt.t[k];
        rt.lyapunov_z[k] <= rt.lyapunov_z[0] * (-az * t).exp() * (1.0 + SLACK)
            && rt.lyapunov_p[k] <= rt.lyapunov_p[0] * (-ap * t).exp() * (1.0 + SLACK)
    });
    assert!(
        !real_holds,
        "negative control: the real attitude loop should violate the bound"
    );
}

/// The accumulated costs over `[0, T]` plus the tails `V(T)`, relative to `V(0)` (which they
/// equal by (25), (48) for the augmented system), with optional wrong weights for the negative
/// controls: `drop_integral` leaves the integral states' weight out of `Q`, `hover_weight`
/// replaces the time-varying input weights by their hover values.
fn cost_errors(r: &SimResult, drop_integral: bool, hover_weight: bool) -> (f64, f64) {
    let tr = &r.trace;
    let g = r.config.design.build().unwrap();
    let (mut qz, mut qp): (Matrix3<f64>, SMatrix<f64, 6, 6>) = (g.q_z, g.q_p);
    if drop_integral {
        qz[(0, 0)] = 0.0;
        qp[(0, 0)] = 0.0;
        qp[(1, 1)] = 0.0;
    }
    let v = &r.config.design.vehicle;
    let (hover_alt, hover_pos) = (
        g.gamma_z / (v.mass * v.mass),
        g.gamma_p * v.gravity * v.gravity,
    );
    let chi_z = |k: usize| {
        let (i, c) = (tr.integral[k], tr.chi_z[k]);
        Vector3::new(i[2], c[0], c[1])
    };
    let chi_p = |k: usize| {
        let (i, c) = (tr.integral[k], tr.chi_p[k]);
        SMatrix::<f64, 6, 1>::from([i[0], i[1], c[0], c[1], c[2], c[3]])
    };
    let (mut jz, mut jp) = (0.0, 0.0);
    for k in 0..tr.len() - 1 {
        let h = tr.t[k + 1] - tr.t[k];
        let (z0, z1) = (chi_z(k), chi_z(k + 1));
        let (p0, p1) = (chi_p(k), chi_p(k + 1));
        let ga = if hover_weight {
            hover_alt
        } else {
            tr.gamma_alt[k]
        };
        let gp = if hover_weight {
            hover_pos
        } else {
            tr.gamma_pos[k]
        };
        let up = tr.u_p[k];
        jz += 0.5 * (z0.dot(&(qz * z0)) + z1.dot(&(qz * z1))) * h + ga * tr.v1[k] * tr.v1[k] * h;
        jp += 0.5 * (p0.dot(&(qp * p0)) + p1.dot(&(qp * p1))) * h
            + gp * (up[0] * up[0] + up[1] * up[1]) * h;
    }
    let n = tr.len() - 1;
    let (vz0, vp0) = (tr.lyapunov_z[0], tr.lyapunov_p[0]);
    (
        (jz + tr.lyapunov_z[n] - vz0) / vz0,
        (jp + tr.lyapunov_p[n] - vp0) / vp0,
    )
}

/// (ii) for the augmented design: the accumulated cost plus the tail equals `V(chi(0))`, within
/// tolerances set from the measured error at dt = 1 ms (which falls as dt^2, checked); the two
/// negative controls miss by orders of magnitude more.
#[test]
fn augmented_cost_equals_the_initial_lyapunov_value() {
    // Measured at dt = 1 ms: about 2e-6 (altitude) and 1e-5 (position); twice that.
    const TOL_Z: f64 = 5e-6;
    const TOL_P: f64 = 2.5e-5;
    const ORDER_TOL: f64 = 0.3;
    let (ez1, ep1) = cost_errors(&run(&augmented(1e-3)), false, false);
    let (ez2, ep2) = cost_errors(&run(&augmented(5e-4)), false, false);
    let order = |a: f64, b: f64| (a.abs() / b.abs()).log2();
    eprintln!(
        "augmented inverse optimality: dt 1e-3 z {ez1:+.3e} p {ep1:+.3e}; dt 5e-4 z {ez2:+.3e} p {ep2:+.3e}; orders {:.2} {:.2}",
        order(ez1, ez2),
        order(ep1, ep2)
    );
    assert!(ez1.abs() < TOL_Z && ep1.abs() < TOL_P, "{ez1} {ep1}");
    assert!((order(ez1, ez2) - 2.0).abs() < ORDER_TOL, "altitude order");
    assert!((order(ep1, ep2) - 2.0).abs() < ORDER_TOL, "position order");
    let r = run(&augmented(1e-3));
    let (dz, dp) = cost_errors(&r, true, false);
    let (hz, hp) = cost_errors(&r, false, true);
    eprintln!(
        "negative controls: no integral weight z {dz:+.3e} p {dp:+.3e}; hover weights z {hz:+.3e} p {hp:+.3e}"
    );
    assert!(
        dz.abs() > 100.0 * TOL_Z && dp.abs() > 100.0 * TOL_P,
        "no-integral-weight control passed"
    );
    assert!(
        hz.abs() > 100.0 * TOL_Z && hp.abs() > 100.0 * TOL_P,
        "hover-weight control passed"
    );
}
