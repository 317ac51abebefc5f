//! Each timed event has the effect the steady-state formulas of `quadctl_sim::events` predict,
//! acts exactly at the first control tick at or after its time, and leaves the run before it
//! untouched.
//!
//! Set-up: the paper's step to (1, 1, 1) (settled to ~1e-4 m by t = 10 s), the event at
//! t = 10 s, the run to t = 80 s. Without integral action the law leaves a constant error under
//! a constant extra demand; its size follows from (21) and the gains on the position errors,
//! `k_ez` (`k_z[1]` of `k_z = B_z0^T P_z / gamma_z`) and `k_ex` (`k_p[(0, 2)]` of
//! `k_p = B_p0^T P_p / gamma_p`, over `[int e, e, de]`):
//!
//! ```text
//! mass step f:          e_z = -g (f - 1) / k_ez     thrust-factor step f: e_z = -g (1/f - 1) / k_ez
//! external force F:     e_z = F_z / (m k_ez),  e_x = F_x / (m k_ex)
//! wind step w (drag c): e_x = c_x w_x / (m k_ex)
//! ```
//!
//! Tolerances, from the closed loop's slowest modes:
//!
//! - altitude: at hover the z loop is `s^2 + k_z[2] s + k_z[1] = s^2 + 6.70 s + 5.77` (poles
//!   -1.01 and -5.69 s^-1), so 70 s after the event its transient (< 0.5 m) is below 1e-30 m
//!   and what is left is rounding of the 1 m setpoint, measured 1.6e-13 m. [`STEADY_Z`] = 1e-9 m.
//! - horizontal: the position loop (`s^2 + 32.6 s + 31.6`, poles -1.0 and -31.6 s^-1) sits on
//!   the Table 1 attitude PID, whose integral gives a slow pole: the root of
//!   `Ixx s^3 + Kd s^2 + Kp s + Ki = 2.3e-3 s^3 + 0.2 s^2 + 3 s + 0.3` near `-Ki / Kp`, at
//!   -0.1007 s^-1 (the other two, -19 and -68 s^-1, are fast). The step's and the event's
//!   horizontal transients decay with it: measured (paper's derivative-on-error PID), the x
//!   error's distance from its steady value falls by e^2 every 20 s, from 2.2e-4 m (paper model)
//!   at t = 25 s to 8.9e-7 (paper) and 2.2e-7 m (rigid) at t = 80 s. [`STEADY_XY`] = 5e-6 m
//!   leaves a margin of 5.6.

use quadctl_core::{Design, LawKind};
use quadctl_sim::events::{Event, EventKind, Events};
use quadctl_sim::{ModelKind, NullSink, Scenario, SimConfig, SimResult, Trace, simulate};

/// Allowed distance of the altitude error from its steady-state formula at t = 80 s [m]
/// (module docs).
const STEADY_Z: f64 = 1e-9;
/// Allowed distance of the horizontal errors from their steady-state formulas at t = 80 s [m]
/// (module docs: the attitude PID's slow integral mode).
const STEADY_XY: f64 = 5e-6;
/// Time of the events [s].
const T_EVENT: f64 = 10.0;

fn base(model: ModelKind) -> SimConfig {
    SimConfig {
        model,
        duration: 80.0,
        ..SimConfig::paper(Scenario::Step, LawKind::InverseOptimal)
    }
}

fn with_events(mut c: SimConfig, events: &[Event]) -> SimConfig {
    c.events = Events::new(events).unwrap();
    c
}

fn run(c: &SimConfig) -> SimResult {
    simulate(c, &mut NullSink).unwrap()
}

/// [`base`] of `model` with `events`, run.
fn run_with(model: ModelKind, events: &[Event]) -> SimResult {
    run(&with_events(base(model), events))
}

/// The final tracking error `(e_x, e_y, e_z)` [m].
fn final_error(tr: &Trace) -> [f64; 3] {
    tr.error(tr.len() - 1).unwrap()
}

/// The position gains `k_z` on `e_z` and `k_p` on `e_x` [s^-2] of the paper design (the gains
/// are over the augmented states `[int e, e, de]`; without integral action the integral column
/// is zero).
fn gains() -> (f64, f64) {
    let g = Design::<f64>::paper().build().unwrap();
    (g.k_z[1], g.k_p[(0, 2)])
}

/// The first sample at which two traces' positions differ (`None` if they never do).
fn first_difference(a: &Trace, b: &Trace) -> Option<usize> {
    a.position
        .iter()
        .zip(&b.position)
        .position(|(p, q)| p.map(f64::to_bits) != q.map(f64::to_bits))
}

#[track_caller]
fn assert_near(got: f64, want: f64, tol: f64, what: &str) {
    assert!(
        (got - want).abs() <= tol,
        "{what}: {got} vs {want} (diff {:e})",
        got - want
    );
}

/// The brief's figure: -1.70 m of altitude per unit of mass error with the paper design
/// (`g / k_ez = g sqrt(gamma_z) = 9.806 sqrt(0.03)`).
#[test]
fn the_formula_gives_the_paper_designs_1_70_m_per_unit_of_mass_error() {
    let (kz, _) = gains();
    assert_near(9.806 / kz, 9.806 * 0.03f64.sqrt(), 1e-12, "g / k_ez");
    assert_near(-9.806 / kz, -1.6984, 1e-4, "sag per unit of mass error");
}

/// A 20 % payload picked up at hover: the altitude sags by 1.70 x 0.2 = 0.340 m; x and y stay.
/// Before the event the run is bit-identical to one without it; the first change is at the
/// sample after the event's tick (the state at the tick itself is continuous).
#[test]
fn mass_step_sags_the_altitude_by_the_formula() {
    let (kz, _) = gains();
    for model in [ModelKind::Paper, ModelKind::Rigid] {
        let plain = run(&base(model));
        let stepped = run_with(model, &[Event::mass_step(T_EVENT, 1.2)]);
        let e = final_error(&stepped.trace);
        let want = -9.806 * 0.2 / kz;
        assert_near(e[2], want, STEADY_Z, &format!("{model:?} e_z"));
        assert!(
            e[0].abs() < STEADY_XY && e[1].abs() < STEADY_XY,
            "{model:?} {e:?}"
        );
        assert_eq!(first_difference(&plain.trace, &stepped.trace), Some(10_001));
        // The controller's design mass is unchanged: the commanded hover thrust is 1.2 m g.
        let u1 = *stepped.trace.thrust.last().unwrap();
        assert_near(u1, 1.2 * 9.806, 1e-4, &format!("{model:?} final u1"));
    }
}

/// Scaling the inertia with the mass changes the attitude response, not the steady sag. In the
/// paper model the rate changes over a tick by `u h / I` (the torque is held, so RK4 is exact),
/// and both runs command the same torque at the event's tick (same state): the rate change of
/// that tick is 1.2 times smaller with the inertia scaled by 1.2, and the same as without the
/// event when only the mass changes. The event is at 0.1 s, mid-manoeuvre, where the torques
/// are large (with the paper's derivative-on-error PID the attitude has settled by 0.5 s).
#[test]
fn mass_step_with_inertia_slows_the_attitude_but_not_the_sag() {
    /// Rounding of a difference of two O(0.1) rad/s rates, relative.
    const RATIO_TOL: f64 = 1e-9;
    let (kz, _) = gains();
    let spread = |t: f64| Event {
        t,
        kind: EventKind::MassStep {
            factor: 1.2,
            scale_inertia: true,
        },
    };
    let plain = run(&base(ModelKind::Paper));
    let point = run_with(ModelKind::Paper, &[Event::mass_step(0.1, 1.2)]);
    let scaled = run_with(ModelKind::Paper, &[spread(0.1)]);
    let k = 100;
    let change = |r: &SimResult| {
        let a = &r.trace.attitude_rate;
        [0, 1].map(|i| a[k + 1][i] - a[k][i])
    };
    let (d0, d1, d2) = (change(&plain), change(&point), change(&scaled));
    for i in 0..2 {
        assert!(
            d0[i].abs() > 1e-3,
            "axis {i}: rate change {} too small to test",
            d0[i]
        );
        assert_near(d1[i], d0[i], RATIO_TOL * d0[i].abs(), "point payload");
        assert_near(d0[i] / d2[i], 1.2, RATIO_TOL, "distributed payload");
    }
    let late = run_with(ModelKind::Paper, &[spread(T_EVENT)]);
    assert_near(
        final_error(&late.trace)[2],
        -9.806 * 0.2 / kz,
        STEADY_Z,
        "e_z",
    );
}

/// Battery sag to 80 % of the thrust factor: the rotors give 0.8 of the commanded thrust, so
/// the law settles at u1 = m g / 0.8 and the altitude error at -g (1/0.8 - 1) / k_ez =
/// -0.425 m. The same in the paper model (scaled wrench) and the rigid body (scaled b).
#[test]
fn thrust_factor_step_sags_the_altitude_by_the_formula() {
    let (kz, _) = gains();
    for model in [ModelKind::Paper, ModelKind::Rigid] {
        let r = run_with(model, &[Event::thrust_factor_step(T_EVENT, 0.8)]);
        let e = final_error(&r.trace);
        assert_near(
            e[2],
            -9.806 * (1.0 / 0.8 - 1.0) / kz,
            STEADY_Z,
            &format!("{model:?} e_z"),
        );
        let u1 = *r.trace.thrust.last().unwrap();
        assert_near(u1, 9.806 / 0.8, 1e-4, &format!("{model:?} final u1"));
    }
}

/// A constant force (0.5, 0, -2) N: the vehicle is pushed downstream by F_x / (m k_ex) =
/// 1.6 cm and pulled down by 2 / (m k_ez) = 0.346 m.
#[test]
fn external_force_displaces_by_the_formula() {
    let (kz, kp) = gains();
    for model in [ModelKind::Paper, ModelKind::Rigid] {
        let r = run_with(model, &[Event::external_force(T_EVENT, [0.5, 0.0, -2.0])]);
        let e = final_error(&r.trace);
        assert_near(e[0], 0.5 / kp, STEADY_XY, &format!("{model:?} e_x"));
        assert!(e[1].abs() < STEADY_XY, "{model:?} {e:?}");
        assert_near(e[2], -2.0 / kz, STEADY_Z, &format!("{model:?} e_z"));
    }
}

/// A mean wind of 2 m/s along x from t = 10.0004 s with drag 0.5 N s/m: a drag force of 1 N at
/// rest, so e_x = 1 / (m k_ex) = 3.2 cm. The event acts at tick 10 001, the first at or
/// after 10.0004 s: the traces agree up to and including that tick.
#[test]
fn wind_step_acts_at_the_next_tick_and_displaces_by_the_formula() {
    let (_, kp) = gains();
    let mut still = base(ModelKind::Paper);
    still.options.drag = [0.5; 3];
    let windy = with_events(still.clone(), &[Event::wind_step(10.0004, [2.0, 0.0, 0.0])]);
    let (a, b) = (run(&still), run(&windy));
    assert_eq!(first_difference(&a.trace, &b.trace), Some(10_002));
    let e = final_error(&b.trace);
    assert_near(e[0], 0.5 * 2.0 / kp, STEADY_XY, "e_x");
    assert!(e[1].abs() < STEADY_XY && e[2].abs() < STEADY_Z, "{e:?}");
    assert_eq!(b.events.len(), 1);
    assert_eq!(
        (b.events[0].tick, b.events[0].effects.wind_mean),
        (10_001, [2.0, 0.0, 0.0])
    );
}

/// Events compound: picking up 20 % and dropping it again (1 / 1.2) returns to the start
/// mass, and the altitude error with it.
#[test]
fn opposite_mass_steps_cancel() {
    let r = run_with(
        ModelKind::Paper,
        &[
            Event::mass_step(5.0, 1.2),
            Event::mass_step(12.0, 1.0 / 1.2),
        ],
    );
    let e = final_error(&r.trace);
    assert!(e[0].abs() < STEADY_XY && e[1].abs() < STEADY_XY, "{e:?}");
    assert!(e[2].abs() < STEADY_Z, "{e:?}");
    let last = r.events.last().unwrap().effects;
    assert_near(last.mass_scale, 1.0, 1e-15, "mass scale");
}
