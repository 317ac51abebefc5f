//! The references beyond the paper (waypoints, lemniscate, sampled): velocity and acceleration
//! are the derivatives of position and velocity (central differences), position, velocity and
//! acceleration are continuous across the joins, sampled data of a smooth curve reproduce it,
//! and sampling never allocates. In f32 and f64.

use nalgebra::Vector3;
use quadctl_core::reference::Trajectory;
use quadctl_core::{Lemniscate, Real, Reference, Sampled, Waypoint, Waypoints};

/// Central-difference step and tolerance for a function `f` with `|f'''| <= m3` on the tested
/// times, `|f| <= f_max`, `|f'| <= d_max`, `|t| <= t_max`.
///
/// `(f(t + h) - f(t - h)) / 2h - f'(t)` has truncation error at most `h^2 m3 / 6` (Taylor with
/// integral remainder; needs `f''` absolutely continuous on `[t - h, t + h]`, so the tested
/// times stay more than `h` from any knot where the jerk jumps). Each sample carries rounding of
/// a few `EPS |f|`, plus `EPS |t| |f'|` from rounding `t` itself, so the difference over `2h`
/// has rounding error about `EPS (f_max + d_max t_max) / h`. `h` balances the two; the
/// tolerance is 4 times their sum (the "few" roundings per sample).
fn fd_step_and_tol<T: Real>(m3: f64, f_max: f64, d_max: f64, t_max: f64) -> (f64, f64) {
    let rounding = T::EPS.to_f64() * (f_max + d_max * t_max);
    let h = (3.0 * rounding / m3.max(1e-300)).cbrt();
    (h, 4.0 * (h * h * m3 / 6.0 + rounding / h))
}

/// Bounds on one trajectory over the tested times: `(|P'''|, |V'''|, |P|, |V|, |A|, t_max)`.
struct Bounds {
    jerk: f64,
    snap_rate: f64,
    position: f64,
    velocity: f64,
    acceleration: f64,
    t_max: f64,
}

/// The largest disagreement of velocity with the central difference of position, and of
/// acceleration with that of velocity, over `times` that stay more than `2 h` from `knots`;
/// asserts each is within its tolerance.
fn check_derivatives<T: Real>(
    traj: &impl Trajectory<T>,
    times: impl Iterator<Item = f64> + Clone,
    knots: &[f64],
    b: &Bounds,
    what: &str,
) -> (f64, f64) {
    let (hp, tol_p) = fd_step_and_tol::<T>(b.jerk, b.position, b.velocity, b.t_max);
    let (hv, tol_v) = fd_step_and_tol::<T>(b.snap_rate, b.velocity, b.acceleration, b.t_max);
    let far = |t: f64| knots.iter().all(|k| (t - k).abs() > 2.0 * hp.max(hv));
    let diff = |t: f64, h: f64, f: &dyn Fn(&Reference<T>) -> Vector3<T>| {
        let (tp, tm) = (T::c(t + h), T::c(t - h));
        let dt = tp.to_f64() - tm.to_f64(); // the step actually taken in T
        let (fp, fm) = (f(&traj.sample(tp)), f(&traj.sample(tm)));
        Vector3::from_fn(|i, _| (fp[i].to_f64() - fm[i].to_f64()) / dt)
    };
    let (mut worst_v, mut worst_a, mut count) = (0.0f64, 0.0f64, 0);
    for t in times.filter(|&t| far(t)) {
        let now = traj.sample(T::c(t));
        let dp = diff(t, hp, &|r| r.position);
        let dv = diff(t, hv, &|r| r.velocity);
        for i in 0..3 {
            worst_v = worst_v.max((dp[i] - now.velocity[i].to_f64()).abs());
            worst_a = worst_a.max((dv[i] - now.acceleration[i].to_f64()).abs());
        }
        count += 1;
    }
    assert!(count > 50, "{what}: only {count} times tested");
    assert!(worst_v <= tol_p, "{what}: V vs dP/dt {worst_v} > {tol_p}");
    assert!(worst_a <= tol_v, "{what}: A vs dV/dt {worst_a} > {tol_v}");
    (worst_v / tol_p, worst_a / tol_v)
}

/// The largest jump of position, velocity and acceleration across each knot, from about one ulp
/// before it to the knot itself, over the scale `|f| + |f'| |t|`; asserts it is rounding.
fn check_continuity<T: Real>(traj: &impl Trajectory<T>, knots: &[f64], what: &str) {
    for &k in knots {
        let tk = T::c(k);
        let before = tk - tk.abs().max(T::one()) * T::EPS;
        let (l, r) = (traj.sample(before), traj.sample(tk));
        let pairs = [
            (l.position, r.position, r.velocity),
            (l.velocity, r.velocity, r.acceleration),
            (l.acceleration, r.acceleration, r.acceleration),
        ];
        for (name, (a, b, rate)) in ["position", "velocity", "acceleration"].iter().zip(pairs) {
            let jump = (a - b).amax().to_f64();
            // Rounding of each side (a few EPS of the value, more where the jerk term carries
            // 1/h^3 cancellation) plus the motion over the ulp (|rate| EPS |t|), the
            // acceleration's rate (jerk) bounded by 1e3 on these data.
            let scale = b.amax().to_f64() + (rate.amax().to_f64() + 1e3) * k.abs().max(1.0);
            let tol = 256.0 * T::EPS.to_f64() * scale.max(1.0);
            assert!(
                jump <= tol,
                "{what}: {name} jumps {jump} > {tol} at t = {k}"
            );
        }
    }
}

fn square<T: Real>() -> [Waypoint<T>; 6] {
    let w = |x: f64, y: f64, z: f64, yaw: f64, t: f64| {
        Waypoint::new(Vector3::new(T::c(x), T::c(y), T::c(z)), T::c(yaw), T::c(t))
    };
    [
        w(0.0, 0.0, 1.0, 0.0, 0.5),
        w(2.0, 0.0, 1.0, 1.5, 2.5),
        w(2.0, 2.0, 1.5, 3.0, 4.0),
        w(0.0, 2.0, 1.0, -3.0, 6.5),
        w(0.0, 0.0, 1.0, 0.0, 8.0),
        w(-1.0, 0.5, 0.5, 0.2, 9.0),
    ]
}

fn waypoints_derivatives_and_continuity<T: Real>() -> (f64, f64) {
    let pts = square::<T>();
    let path = Waypoints::<T, 8>::new(&pts).unwrap();
    let knots: Vec<f64> = pts.iter().map(|p| p.time.to_f64()).collect();
    // Per segment: |P'''| <= 60 |dP| / h^3, |V'''| <= 360 |dP| / h^4, |V| <= 1.875 |dP| / h,
    // |A| <= 5.78 |dP| / h^2 (the extrema of s''', s'''', s', s'' on [0, 1]).
    let mut b = Bounds {
        jerk: 0.0,
        snap_rate: 0.0,
        position: 2.5,
        velocity: 0.0,
        acceleration: 0.0,
        t_max: 9.0,
    };
    for s in pts.windows(2) {
        let dp = (s[1].position - s[0].position).amax().to_f64();
        let h = (s[1].time - s[0].time).to_f64();
        b.jerk = b.jerk.max(60.0 * dp / h.powi(3));
        b.snap_rate = b.snap_rate.max(360.0 * dp / h.powi(4));
        b.velocity = b.velocity.max(1.875 * dp / h);
        b.acceleration = b.acceleration.max(5.78 * dp / h.powi(2));
    }
    let times = (0..=900).map(|k| 0.5 + 0.00943 * k as f64);
    let ratio = check_derivatives(&path, times, &knots, &b, "waypoints");
    check_continuity(&path, &knots, "waypoints");
    // The yaw is continuous too (the unwrapped yaws; -3 after 3 turns the short way).
    for &k in &knots {
        let tk = T::c(k);
        let before = tk - tk.abs().max(T::one()) * T::EPS;
        let jump = (path.sample(before).yaw - path.sample(tk).yaw)
            .abs()
            .to_f64();
        assert!(
            jump <= 64.0 * T::EPS.to_f64() * 8.0,
            "yaw jumps {jump} at {k}"
        );
    }
    ratio
}

fn lemniscate_derivatives<T: Real>() -> (f64, f64) {
    let fig = Lemniscate::<T>::figure_eight();
    let w = fig.angular_rate().to_f64();
    // a = 1, b = 1/2: |x'''| = a w^3, |y'''| = 8 b w^3 = 4 w^3; |V'''| <= 16 b w^4 = 8 w^4;
    // |P| <= 1 (z = 1), |V| <= max(a w, 2 b w) = w, |A| <= 4 b w^2 = 2 w^2.
    let b = Bounds {
        jerk: 4.0 * w.powi(3),
        snap_rate: 8.0 * w.powi(4),
        position: 1.0,
        velocity: w,
        acceleration: 2.0 * w * w,
        t_max: 16.0,
    };
    let times = (0..=400).map(|k| 0.04 * k as f64);
    check_derivatives(&fig, times, &[], &b, "lemniscate")
}

/// Samples of the figure-8 every 0.25 s for one lap.
struct Samples<T> {
    t: Vec<T>,
    p: Vec<[T; 3]>,
    v: Vec<[T; 3]>,
    a: Vec<[T; 3]>,
    yaw: Vec<T>,
}

fn figure_eight_samples<T: Real>() -> Samples<T> {
    let fig = Lemniscate::<T>::figure_eight();
    let arr = |v: Vector3<T>| [v.x, v.y, v.z];
    let t: Vec<T> = (0..=32).map(|k| T::c(0.25 * k as f64)).collect();
    let r: Vec<_> = t.iter().map(|&t| fig.sample(t)).collect();
    Samples {
        p: r.iter().map(|r| arr(r.position)).collect(),
        v: r.iter().map(|r| arr(r.velocity)).collect(),
        a: r.iter().map(|r| arr(r.acceleration)).collect(),
        yaw: (0..t.len()).map(|k| T::c(0.1 * k as f64)).collect(),
        t,
    }
}

fn sampled_derivatives_and_continuity<T: Real>() -> (f64, f64) {
    let d = figure_eight_samples::<T>();
    let s = Sampled::new(&d.t, &d.p, &d.v, &d.a, &d.yaw).unwrap();
    let knots: Vec<f64> = d.t.iter().map(|t| t.to_f64()).collect();
    // Rigorous bounds of the interpolant from its basis (maxima on [0, 1] of |H'''|: H5 60,
    // H1 and H4 36, H2 and H3 9; of |H''''|: H5 360, H1 and H4 192, H2 and H3 36), per segment.
    let n = |v: &[T; 3]| v.iter().fold(0.0f64, |m, x| m.max(x.to_f64().abs()));
    let mut b = Bounds {
        jerk: 0.0,
        snap_rate: 0.0,
        position: 2.0,
        velocity: 1.0,
        acceleration: 1.3,
        t_max: 8.0,
    };
    for k in 0..d.t.len() - 1 {
        let h = (d.t[k + 1] - d.t[k]).to_f64();
        let dp = (0..3).fold(0.0f64, |m, i| {
            m.max((d.p[k + 1][i] - d.p[k][i]).to_f64().abs())
        });
        let (v, a) = (n(&d.v[k]) + n(&d.v[k + 1]), n(&d.a[k]) + n(&d.a[k + 1]));
        b.jerk = b
            .jerk
            .max(60.0 * dp / h.powi(3) + 36.0 * v / h.powi(2) + 9.0 * a / h);
        b.snap_rate = b
            .snap_rate
            .max(360.0 * dp / h.powi(4) + 192.0 * v / h.powi(3) + 36.0 * a / h.powi(2));
    }
    let times = (0..=800).map(|k| 0.01 * k as f64);
    let ratio = check_derivatives(&s, times, &knots, &b, "sampled");
    // Interior samples only: at the ends the hold steps the velocity (the figure-8 does not
    // start at rest), as documented.
    check_continuity(&s, &knots[1..knots.len() - 1], "sampled");
    let first = s.sample(T::c(-1e-3));
    assert_eq!(first.velocity, Vector3::zeros());
    ratio
}

/// The interpolant of the figure-8's samples is the figure-8 to within the quintic Hermite
/// error: `|f - H| <= max|f^(6)| h^6 / (720 * 64)` (the remainder `f^(6)/6! tau^3 (1 - tau)^3
/// h^6`, `max tau^3 (1-tau)^3 = 1/64`), and the derivatives within `max|f^(6)| h^(6-k)` (a
/// conservative constant; the measured errors are far below). Here `max|f^(6)| = 64 b w^6 =
/// 32 w^6` (the y axis), h = 0.25, plus rounding.
fn sampled_reproduces_the_figure_eight<T: Real>() -> [f64; 3] {
    let d = figure_eight_samples::<T>();
    let s = Sampled::new(&d.t, &d.p, &d.v, &d.a, &d.yaw).unwrap();
    let fig = Lemniscate::<T>::figure_eight();
    let w = fig.angular_rate().to_f64();
    let (m6, h) = (32.0 * w.powi(6), 0.25f64);
    let rounding = 1e3 * T::EPS.to_f64();
    let bounds = [
        m6 * h.powi(6) / (720.0 * 64.0),
        m6 * h.powi(5),
        m6 * h.powi(4),
    ]
    .map(|x| x + rounding);
    let mut worst = [0.0f64; 3];
    for k in 0..=797 {
        let t = T::c(0.01003 * k as f64);
        let (a, b) = (s.sample(t), fig.sample(t));
        for (j, (x, y)) in [
            (a.position, b.position),
            (a.velocity, b.velocity),
            (a.acceleration, b.acceleration),
        ]
        .iter()
        .enumerate()
        {
            worst[j] = worst[j].max((x - y).amax().to_f64());
        }
        // Yaw 0.1 rad per sample, linearly.
        let want = 0.4 * t.to_f64();
        assert!(
            (a.yaw.to_f64() - want).abs() <= rounding * 8.0,
            "yaw at {t:?}"
        );
    }
    for j in 0..3 {
        assert!(
            worst[j] <= bounds[j],
            "derivative {j}: {} > {}",
            worst[j],
            bounds[j]
        );
    }
    worst
}

/// The sampled trajectory's checks, and how far it stays from the analytic figure-8 it samples.
fn sampled_checks<T: Real>() -> (f64, f64) {
    let r = sampled_derivatives_and_continuity::<T>();
    println!(
        "sampled vs figure-8: {:?}",
        sampled_reproduces_the_figure_eight::<T>()
    );
    r
}

/// Each `name: check` is a test in `mod f32_tests` and one in `mod f64_tests` running `check::<T>()` and
/// printing its worst error over the tolerance.
macro_rules! in_both_precisions {
    ($($name:ident: $check:ident),+ $(,)?) => {
        mod f32_tests { $(#[test] fn $name() { super::report::<f32>(stringify!($name), super::$check::<f32>) })+ }
        mod f64_tests { $(#[test] fn $name() { super::report::<f64>(stringify!($name), super::$check::<f64>) })+ }
    };
}

/// Runs `check` and prints its worst error over the tolerance.
fn report<T: Real>(what: &str, check: fn() -> (f64, f64)) {
    let r = check();
    println!(
        "{what} {}: worst / tolerance = {r:?}",
        core::any::type_name::<T>()
    );
}

in_both_precisions!(
    waypoints: waypoints_derivatives_and_continuity,
    lemniscate: lemniscate_derivatives,
    sampled: sampled_checks,
);

/// Sampling allocates nothing (the data are built before measuring).
#[test]
fn sampling_allocates_nothing() {
    let d = figure_eight_samples::<f64>();
    let s = Sampled::new(&d.t, &d.p, &d.v, &d.a, &d.yaw).unwrap();
    let path = Waypoints::<f64, 8>::new(&square::<f64>()).unwrap();
    let fig = Lemniscate::<f64>::figure_eight();
    let mut sum = 0.0;
    let info = allocation_counter::measure(|| {
        for k in 0..10_000 {
            let t = 0.001 * k as f64;
            sum +=
                s.sample(t).position.x + path.sample(t).velocity.y + fig.sample(t).acceleration.x;
        }
    });
    assert!(sum.is_finite());
    assert_eq!(info.count_total, 0);
}
