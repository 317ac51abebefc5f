//! The paper's claims, checked on the simulator.
//!
//! - Figures 3-7: the step (0,0,0) -> (1,1,1) settles, `u1 -> m g`, roll and pitch -> 0.
//! - Theorems 1 and 2 (i): `V(t) <= V(0) exp(-alpha t)` under perfect attitude tracking.
//! - Theorems 1 and 2 (ii), (25), (48): the accumulated cost equals `V(chi(0))`.
//! - Figures 11-15: on the ascending circle the inverse optimal law tracks better than LQR and PD.
//!
//! Run with `--nocapture` to see the measured numbers.

use quadctl_core::pid::DerivativePolicy;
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
/// Inverse optimality: accumulated cost within 0.5 % of `V(chi(0))` (relative).
const COST_REL: f64 = 5e-3;

fn run(config: &SimConfig) -> SimResult {
    simulate(config, &mut NullSink).expect("the run finishes")
}

/// The theorems assume unconstrained inputs. Under ideal attitude the step tilts the vehicle by
/// 70.8 deg at t = 0 and asks for 47.6 N, above the default thrust limit (39.3 N) and the
/// mixer's `4 b Omega_max^2`; both are raised so that no limit acts (the runs check it).
fn unconstrained(dt: f64) -> SimConfig {
    let mut c = SimConfig {
        ideal_attitude: true,
        dt,
        control_period: dt,
        ..SimConfig::paper(Scenario::Step, LawKind::InverseOptimal)
    };
    c.design.limits.max_thrust = 100.0;
    c.design.vehicle.airframe.max_rotor_speed = 1000.0;
    // The attitude is imposed, so the PID's torque never acts; with the paper's derivative on
    // the error it would still difference the reference attitude and flag rotor saturation.
    c.attitude_pid.derivative = DerivativePolicy::OnMeasurement;
    c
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

#[test]
fn step_settles_with_hover_thrust_and_level_attitude() {
    step_claims(ModelKind::Paper);
}

/// The same claims on the rigid body with rotor dynamics (not the paper's model; a robustness
/// check of the claims against the unmodelled dynamics).
#[test]
fn step_claims_hold_on_the_rigid_body() {
    step_claims(ModelKind::Rigid);
}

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
/// `int_0^inf (chi_z^T Q_z chi_z + gamma_alt v1^2) dt = V_z(chi_z(0))`, and the same for the
/// position part, within 0.5 %; over 10 s the tail `V(10 s)` is below 1e-8 of `V(0)`.
///
/// Under the zero-order hold of the control the sampled identity is not exact:
///
/// ```text
/// -dV/dt = chi^T Q chi + gamma v_k^2 - gamma (v(chi(t)) - v_k)^2      on [t_k, t_k+1)
/// ```
///
/// so the accumulated cost exceeds `V(0) - V(T)` by `int gamma (v(chi(t)) - v_k)^2 dt = O(dt^2)`;
/// the trapezoidal quadrature of `chi^T Q chi` is also `O(dt^2)`. The test checks the 0.5 %
/// claim at each dt and that the residual falls as `dt^2` (observed order within 0.2 of 2).
#[test]
fn accumulated_cost_equals_initial_lyapunov_value() {
    const ORDER_TOL: f64 = 0.2;
    let dts = [1e-3, 5e-4, 2.5e-4];
    let mut errs = Vec::new();
    for dt in dts {
        let r = run(&unconstrained(dt));
        assert!(r.trace.flags.iter().all(|&f| f == 0), "a limit acted");
        let m = &r.metrics;
        let ez = (m.cost_z - m.lyapunov_z0) / m.lyapunov_z0;
        let ep = (m.cost_p - m.lyapunov_p0) / m.lyapunov_p0;
        eprintln!(
            "inverse optimality, dt = {dt:.2e} s: cost_z = {:.9}, V_z(0) = {:.9}, rel {ez:+.3e}; \
             cost_p = {:.9}, V_p(0) = {:.9}, rel {ep:+.3e}; tails V_z(T) = {:.1e}, V_p(T) = {:.1e}",
            m.cost_z,
            m.lyapunov_z0,
            m.cost_p,
            m.lyapunov_p0,
            m.lyapunov_z_final,
            m.lyapunov_p_final
        );
        assert!(ez.abs() < COST_REL, "altitude cost off by {ez}");
        assert!(ep.abs() < COST_REL, "position cost off by {ep}");
        errs.push((ez.abs(), ep.abs()));
    }
    for w in errs.windows(2) {
        let oz = (w[0].0 / w[1].0).log2();
        let op = (w[0].1 / w[1].1).log2();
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

/// Figures 11-15: the inverse optimal law tracks the ascending circle better than LQR and PD.
#[test]
fn circle_inverse_optimal_beats_lqr_and_pd() {
    circle_comparison(ModelKind::Paper);
}

/// The same comparison on the rigid body with 5 ms rotor dynamics.
#[test]
fn circle_comparison_holds_on_the_rigid_body() {
    circle_comparison(ModelKind::Rigid);
}

/// The design the claims are checked with is the paper's: Table 1 weights and `Q = I`.
#[test]
fn claims_use_the_paper_design() {
    let c = SimConfig::paper(Scenario::Step, LawKind::InverseOptimal);
    assert_eq!(c.design, Design::paper());
    assert_eq!((c.dt, c.control_period, c.duration), (1e-3, 1e-3, 10.0));
}
