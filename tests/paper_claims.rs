//! The paper's claims, checked on the simulator.
//!
//! - Figures 3-7: the step (0,0,0) -> (1,1,1) settles, `u1 -> m g`, roll and pitch -> 0.
//! - Theorems 1 and 2 (i): `V(t) <= V(0) exp(-alpha t)` under perfect attitude tracking.
//! - Theorems 1 and 2 (ii), (25), (48): the accumulated cost equals `V(chi(0))`, to about 1e-5,
//!   and costs with wrong input weights do not.
//! - Figures 11-15: on the ascending circle the inverse optimal law tracks better than LQR and PD.
//!
//! Run with `--nocapture` to see the measured numbers.

use nalgebra::{Vector2, Vector4};
use quadctl_core::{Design, LawKind};
use quadctl_sim::{ModelKind, NullSink, Scenario, SimConfig, SimResult, simulate};

/// The paper's step claim: within 1 cm of (1, 1, 1) from t = 8 s on [m].
const STEP_ERROR_BOUND: f64 = 0.01;
/// Time from which the step claims must hold [s].
const STEP_SETTLED_BY: f64 = 8.0;
/// `u1 -> m g` within 0.1 % (relative).
const HOVER_THRUST_REL: f64 = 1e-3;
/// Roll and pitch "converge to 0": within 1 mrad (0.057 deg) from t = 8 s on [rad].
const LEVEL_BOUND: f64 = 1e-3;
/// Inverse optimality, altitude part: `|cost_z + V_z(T) - V_z(0)| / V_z(0)` at dt = 1 ms. Measured
/// 1.448e-6 at 1 ms, 3.61e-7 at 0.5 ms, 9.03e-8 at 0.25 ms (observed order 2.00); the bound is 1.38
/// times the 1 ms value and shrinks as `dt^2` with it ([`cost_tolerance`]). The run is
/// deterministic (`tests/sim_determinism.rs`), so the margin only has to cover libm differences
/// between platforms, which act at the 1e-15 level.
const COST_REL_Z_1MS: f64 = 2e-6;
/// Inverse optimality, position part, the same at dt = 1 ms. Measured 8.037e-6 at 1 ms, 1.993e-6 at
/// 0.5 ms, 4.96e-7 at 0.25 ms (observed order 2.01); the bound is 1.24 times the 1 ms value and
/// scales as `dt^2`.
const COST_REL_P_1MS: f64 = 1e-5;

/// The tolerance at `dt` of a residual measured `at_1ms` at dt = 1 ms and falling as `dt^2`
/// (the zero-order hold and the trapezoidal rule, see
/// [`accumulated_cost_equals_initial_lyapunov_value`]). At 0.25 ms the position bound is 6.3e-7,
/// still five decades above the rounding of the 40,000-term sums (about 1e-12 relative).
fn cost_tolerance(at_1ms: f64, dt: f64) -> f64 {
    at_1ms * (dt / 1e-3).powi(2)
}

/// `int_0^T (chi^T Q chi + w_k |u_k|^2) dt` over a trace with the quadrature of
/// [`quadctl_sim::Metrics`]: the trapezoidal rule on the state term, the rectangle rule on the
/// held input term. `q(k)` is `chi_k^T Q chi_k`, `u2(k)` is `|u_k|^2` and `w(k)` the input weight
/// used at tick `k`: the right one reproduces `Metrics::cost_*`, a wrong one gives the cost of
/// another functional along the same trajectory.
fn accumulated_cost(
    t: &[f64],
    q: impl Fn(usize) -> f64,
    u2: impl Fn(usize) -> f64,
    w: impl Fn(usize) -> f64,
) -> (f64, f64) {
    let (mut state, mut input) = (0.0, 0.0);
    for k in 0..t.len() - 1 {
        let h = t[k + 1] - t[k];
        state += 0.5 * (q(k) + q(k + 1)) * h;
        input += w(k) * u2(k) * h;
    }
    (state, input)
}

/// The tests `$paper` and `$rigid` check `$claim(model)` on the paper model and on the rigid
/// body with rotor dynamics, each claim once per model.
macro_rules! on_both_models {
    ($claim:ident: $(#[$paper_doc:meta])* $paper:ident, $(#[$rigid_doc:meta])* $rigid:ident) => {
        $(#[$paper_doc])*
        #[test]
        fn $paper() {
            $claim(ModelKind::Paper);
        }

        $(#[$rigid_doc])*
        #[test]
        fn $rigid() {
            $claim(ModelKind::Rigid);
        }
    };
}

fn run(config: &SimConfig) -> SimResult {
    simulate(config, &mut NullSink).expect("the run finishes")
}

/// The paper's step in the theorems' closed loop ([`SimConfig::unconstrained`]) at
/// `dt = T_c = dt` [s].
fn unconstrained(dt: f64) -> SimConfig {
    SimConfig {
        dt,
        control_period: dt,
        ..SimConfig::paper(Scenario::Step, LawKind::InverseOptimal)
    }
    .unconstrained()
}

fn step_claims(model: ModelKind) {
    let config = SimConfig {
        model,
        ..SimConfig::paper(Scenario::Step, LawKind::InverseOptimal)
    };
    let r = run(&config);
    let tr = &r.trace;
    let mg = config.design.vehicle.hover_thrust();
    let mut worst = (0.0f64, 0.0f64, 0.0f64);
    for k in (0..tr.len()).filter(|&k| tr.t[k] >= STEP_SETTLED_BY) {
        let e = tr.error(k).unwrap();
        let e = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
        let du = ((tr.thrust[k] - mg) / mg).abs();
        let tilt = tr.attitude[k][0].abs().max(tr.attitude[k][1].abs());
        worst = (worst.0.max(e), worst.1.max(du), worst.2.max(tilt));
    }
    let m = &r.metrics;
    eprintln!(
        "step ({}): from t = 8 s max |e| = {:.2e} m, max |u1 - mg|/mg = {:.2e}, max |phi|,|theta| = {:.2e} rad; \
         settling 2 % {:?} s, overshoot {:?}, max tilt {:.1} deg, u1(10 s) = {:.5} N",
        model.name(),
        worst.0,
        worst.1,
        worst.2,
        m.settling_time,
        m.overshoot,
        m.max_tilt.to_degrees(),
        m.final_thrust
    );
    assert!(
        worst.0 < STEP_ERROR_BOUND,
        "position error {} m after 8 s",
        worst.0
    );
    assert!(
        worst.1 < HOVER_THRUST_REL,
        "thrust off m g by {} after 8 s",
        worst.1
    );
    assert!(
        worst.2 < LEVEL_BOUND,
        "roll/pitch {} rad after 8 s",
        worst.2
    );
}

on_both_models!(step_claims:
    step_settles_with_hover_thrust_and_level_attitude,
    /// The same claims on the rigid body with rotor dynamics (not the paper's model; a
    /// robustness check of the claims against the unmodelled dynamics).
    step_claims_hold_on_the_rigid_body
);

/// Theorems 1 and 2 (i): `V(chi(t)) <= V(chi(0)) exp(-alpha t)`, `alpha = lambda_min(Q) /
/// lambda_max(P)`, for both parts, at every tick.
///
/// Slack: the bound is checked with a relative slack of 1e-9. At t = 0 both sides are the same
/// number; after it the margin `1 - V/bound` grows like `(|dV/dt(0)| / V(0) - alpha) t` (for the
/// altitude `|dV/dt(0)| / V(0) = 2 / p11 = 1.72` against `alpha_z = 0.84`), so the smallest
/// margin is at the first tick, about 9e-4 at 1 ms (printed). The slack covers only the rounding
/// of `V = chi^T P chi` and of `exp` (a few ulps, 1e-15 relative); the zero-order hold perturbs
/// `dV/dt` by `+gamma (v(chi(t)) - v_k)^2 = O(dt^2)` relative, far below that margin.
#[test]
fn lyapunov_decays_exponentially_under_ideal_attitude() {
    const SLACK: f64 = 1e-9;
    let config = unconstrained(1e-3);
    let gains = config.design.build().unwrap();
    let (alpha_z, alpha_p) = (gains.alpha_z(), gains.alpha_p());
    let r = run(&config);
    let tr = &r.trace;
    assert!(tr.flags.iter().all(|&f| f == 0), "a limit acted");
    let (vz0, vp0) = (tr.lyapunov_z[0], tr.lyapunov_p[0]);
    assert!(vz0 > 0.0 && vp0 > 0.0);
    let (mut margin_z, mut margin_p) = (f64::INFINITY, f64::INFINITY);
    for k in 1..tr.len() {
        let t = tr.t[k];
        let (bz, bp) = (vz0 * (-alpha_z * t).exp(), vp0 * (-alpha_p * t).exp());
        assert!(
            tr.lyapunov_z[k] <= bz * (1.0 + SLACK),
            "V_z({t}) = {} > {bz}",
            tr.lyapunov_z[k]
        );
        assert!(
            tr.lyapunov_p[k] <= bp * (1.0 + SLACK),
            "V_p({t}) = {} > {bp}",
            tr.lyapunov_p[k]
        );
        margin_z = margin_z.min(1.0 - tr.lyapunov_z[k] / bz);
        margin_p = margin_p.min(1.0 - tr.lyapunov_p[k] / bp);
    }
    eprintln!(
        "exponential stability: alpha_z = {alpha_z:.4}, alpha_p = {alpha_p:.4}; smallest relative margin \
         1 - V/bound over t in (0, 10] s: z {margin_z:.2e}, p {margin_p:.2e}"
    );
}

/// Theorems 1 and 2 (ii), (25) and (48): along the ideal-attitude closed loop
///
/// ```text
/// int_0^T (chi_z^T Q_z chi_z + gamma_alt v1^2) dt + V_z(chi_z(T)) = V_z(chi_z(0))
/// int_0^T (chi_p^T Q_p chi_p + u_p^T Gamma_p u_p) dt + V_p(chi_p(T)) = V_p(chi_p(0))
/// ```
///
/// (the infinite-horizon identity cut at `T = 10 s`; the tails are about 2e-9 of `V(0)`), within
/// [`COST_REL_Z_1MS`] and [`COST_REL_P_1MS`] scaled by `(dt / 1 ms)^2`.
///
/// Under the zero-order hold of the control the sampled identity is not exact:
///
/// ```text
/// -dV/dt = chi^T Q chi + gamma v_k^2 - gamma (v(chi(t)) - v_k)^2      on [t_k, t_k+1)
/// ```
///
/// so the accumulated cost exceeds `V(0) - V(T)` by `int gamma (v(chi(t)) - v_k)^2 dt = O(dt^2)`;
/// the trapezoidal quadrature of `chi^T Q chi` is also `O(dt^2)`. The test checks the identity at
/// each dt and that the residual falls as `dt^2` (observed order within 0.2 of 2).
///
/// The tolerances can fail: the input term is a small part of each cost (about 1.5 % of `J_p`,
/// printed), so the same trajectory is also costed with wrong input weights, the functionals the
/// theorems do *not* make optimal, and each must miss `V(0)` by more than the tolerance:
///
/// - altitude: the constant `gamma_z / m^2`, i.e. `gamma_alt` frozen at level flight (`T1 = 1/m`)
///   instead of `T1^2 gamma_z` (19);
/// - position: the constant `gamma_p` (Table 1's weight without `u1~^2`), and the hover weight
///   `gamma_p g^2` (41) with `u1~` frozen at `g`.
///
/// Measured at 1 ms: altitude +9.6e-2, position -1.5e-2 (constant) and -8.5e-3 (hover), 850 to
/// 48,000 times the tolerance; unlike the residual they do not fall with dt (they are other
/// functionals). The right weights, costed with the same quadrature, reproduce
/// `Metrics::cost_z`/`cost_p`.
#[test]
fn accumulated_cost_equals_initial_lyapunov_value() {
    const ORDER_TOL: f64 = 0.2;
    /// Own quadrature against `Metrics` (same sums in the same order up to association).
    const SAME_SUM: f64 = 1e-12;
    let dts = [1e-3, 5e-4, 2.5e-4];
    let mut errs = Vec::new();
    for dt in dts {
        let config = unconstrained(dt);
        let r = run(&config);
        let tr = &r.trace;
        assert!(tr.flags.iter().all(|&f| f == 0), "a limit acted");
        let m = &r.metrics;
        let (tol_z, tol_p) = (
            cost_tolerance(COST_REL_Z_1MS, dt),
            cost_tolerance(COST_REL_P_1MS, dt),
        );
        let d = &config.design;
        let (gamma_z, gamma_p) = (d.gamma_z, d.gamma_p);
        let hover_alt = gamma_z / (d.vehicle.mass * d.vehicle.mass);
        let hover_pos = gamma_p * d.vehicle.gravity * d.vehicle.gravity;
        let qz = |k: usize| {
            let c = Vector2::from(tr.chi_z[k]);
            c.dot(&(d.q_z * c))
        };
        let qp = |k: usize| {
            let c = Vector4::from(tr.chi_p[k]);
            c.dot(&(d.q_p * c))
        };
        let v2 = |k: usize| tr.v1[k] * tr.v1[k];
        let up2 = |k: usize| tr.u_p[k][0] * tr.u_p[k][0] + tr.u_p[k][1] * tr.u_p[k][1];
        // Relative miss of `cost + V(T)` from `V(0)`.
        let miss_z =
            |(s, i): (f64, f64)| (s + i + m.lyapunov_z_final - m.lyapunov_z0) / m.lyapunov_z0;
        let miss_p =
            |(s, i): (f64, f64)| (s + i + m.lyapunov_p_final - m.lyapunov_p0) / m.lyapunov_p0;

        let right_z = accumulated_cost(&tr.t, qz, v2, |k| tr.gamma_alt[k]);
        let right_p = accumulated_cost(&tr.t, qp, up2, |k| tr.gamma_pos[k]);
        assert!(((right_z.0 + right_z.1) / m.cost_z - 1.0).abs() < SAME_SUM);
        assert!(((right_p.0 + right_p.1) / m.cost_p - 1.0).abs() < SAME_SUM);
        let (ez, ep) = (miss_z(right_z), miss_p(right_p));
        eprintln!(
            "inverse optimality, dt = {dt:.2e} s: cost_z = {:.10}, V_z(0) = {:.10}, V_z(T) = {:.1e}, \
             miss {ez:+.3e} (tol {tol_z:.1e}, input share {:.2} %); cost_p = {:.10}, V_p(0) = {:.10}, \
             V_p(T) = {:.1e}, miss {ep:+.3e} (tol {tol_p:.1e}, input share {:.2} %)",
            m.cost_z,
            m.lyapunov_z0,
            m.lyapunov_z_final,
            100.0 * right_z.1 / m.cost_z,
            m.cost_p,
            m.lyapunov_p0,
            m.lyapunov_p_final,
            100.0 * right_p.1 / m.cost_p,
        );
        assert!(ez.abs() < tol_z, "altitude cost off by {ez:e} > {tol_z:e}");
        assert!(ep.abs() < tol_p, "position cost off by {ep:e} > {tol_p:e}");

        // Negative controls: the same trajectory, the wrong weight.
        let controls = [
            (
                "altitude, constant gamma_z / m^2",
                miss_z(accumulated_cost(&tr.t, qz, v2, |_| hover_alt)),
                tol_z,
            ),
            (
                "position, constant gamma_p",
                miss_p(accumulated_cost(&tr.t, qp, up2, |_| gamma_p)),
                tol_p,
            ),
            (
                "position, hover gamma_p g^2",
                miss_p(accumulated_cost(&tr.t, qp, up2, |_| hover_pos)),
                tol_p,
            ),
        ];
        for (name, miss, tol) in controls {
            eprintln!(
                "  negative control ({name}): miss {miss:+.3e} = {:.0} x the tolerance",
                miss.abs() / tol
            );
            assert!(
                miss.abs() > tol,
                "the wrong functional ({name}) passes: miss {miss:e} within {tol:e}"
            );
        }
        errs.push((ez.abs(), ep.abs()));
    }
    for w in errs.windows(2) {
        let oz = (w[0].0 / w[1].0).log2();
        let op = (w[0].1 / w[1].1).log2();
        eprintln!("observed order: altitude {oz:.3}, position {op:.3}");
        assert!((oz - 2.0).abs() < ORDER_TOL, "altitude residual order {oz}");
        assert!((op - 2.0).abs() < ORDER_TOL, "position residual order {op}");
    }
}

fn circle_comparison(model: ModelKind) {
    let runs: Vec<SimResult> = LawKind::ALL
        .iter()
        .map(|&law| {
            run(&SimConfig {
                model,
                ..SimConfig::paper(Scenario::Circle, law)
            })
        })
        .collect();
    for r in &runs {
        let tr = &r.trace;
        let (lo, hi) = tr
            .thrust
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &u| (a.min(u), b.max(u)));
        // Steady flight: after the first 5 s (the transient from rest is over).
        let steady_tilt = (0..tr.len())
            .filter(|&k| tr.t[k] >= 5.0)
            .map(|k| (tr.attitude[k][0].cos() * tr.attitude[k][1].cos()).acos())
            .fold(0.0f64, f64::max);
        let m = &r.metrics;
        eprintln!(
            "circle ({}) {:>3}: RMSE {:.4} m (x {:.4}, y {:.4}, z {:.4}), max error {:.3} m, max tilt {:.1} deg \
             (after 5 s {:.1} deg), u1 in [{lo:.2}, {hi:.2}] N, limits active {:.3} s",
            model.name(),
            r.config.law.name(),
            m.rmse_3d,
            m.rmse[0],
            m.rmse[1],
            m.rmse[2],
            m.max_error,
            m.max_tilt.to_degrees(),
            steady_tilt.to_degrees(),
            m.time_saturated
        );
    }
    let (ioc, lqr, pd) = (
        runs[0].metrics.rmse_3d,
        runs[1].metrics.rmse_3d,
        runs[2].metrics.rmse_3d,
    );
    assert!(ioc < lqr, "IOC RMSE {ioc} not below LQR's {lqr}");
    assert!(ioc < pd, "IOC RMSE {ioc} not below PD's {pd}");
}

on_both_models!(circle_comparison:
    /// Figures 11-15: the inverse optimal law tracks the ascending circle better than LQR and
    /// PD.
    circle_inverse_optimal_beats_lqr_and_pd,
    /// The same comparison on the rigid body with 5 ms rotor dynamics.
    circle_comparison_holds_on_the_rigid_body
);

/// The design the claims are checked with is the paper's: Table 1 weights and `Q = I`.
#[test]
fn claims_use_the_paper_design() {
    let c = SimConfig::paper(Scenario::Step, LawKind::InverseOptimal);
    assert_eq!(c.design, Design::paper());
    assert_eq!((c.dt, c.control_period, c.duration), (1e-3, 1e-3, 10.0));
}
