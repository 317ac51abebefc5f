//! Scalar figures of merit of a run, computed from its [`Trace`] with precise definitions.

use crate::trace::Trace;
use nalgebra::{Matrix2, Matrix4, Vector2, Vector4};
use quadctl_core::Flags;

/// Half-width of the settling band, relative to the initial error (2 %).
pub const SETTLING_BAND: f64 = 0.02;

/// Calls `$callback!(rmse, rmse_3d, ..., final_thrust)` with every field of [`Metrics`], in
/// declaration order: the one field list the bindings build their dicts and encodings from. The
/// list is checked against the struct below (a field missing here does not compile).
#[macro_export]
macro_rules! metric_fields {
    ($callback:ident) => {
        $callback! {
            rmse,
            rmse_3d,
            max_error,
            final_error,
            settling_time,
            settling_time_axis,
            overshoot,
            max_tilt,
            time_saturated,
            time_rotor_saturated,
            thrust_effort,
            torque_effort,
            cost_z,
            cost_p,
            lyapunov_z0,
            lyapunov_p0,
            lyapunov_z_final,
            lyapunov_p_final,
            final_thrust
        }
    };
}

/// Figures of merit of one run. "Error" is the true position minus the reference position,
/// `e_k = P(t_k) - P_d(t_k)` [m], at the trace samples `t_k = k T_c`, `k = 0..=N`.
///
/// Integrals run over the `N` control periods `[t_k, t_k+1)`: held quantities (commands, `v1`,
/// `u_p`, the weights `gamma_alt`, `Gamma_p`) by the rectangle rule, which is exact for a
/// zero-order hold; the state terms `chi^T Q chi` by the trapezoidal rule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metrics {
    /// Root mean square error per axis `(x, y, z)` over all samples [m]:
    /// `sqrt(sum_k e_k,i^2 / (N + 1))`.
    pub rmse: [f64; 3],
    /// 3-D root mean square error `sqrt(sum_k |e_k|^2 / (N + 1))` [m].
    pub rmse_3d: f64,
    /// Largest 3-D error `max_k |e_k|` [m].
    pub max_error: f64,
    /// 3-D error at the last sample `|e_N|` [m].
    pub final_error: f64,
    /// 3-D settling time [s]: the earliest sample time `t_k` such that `|e_j| <= 0.02 |e_0|` for
    /// every `j >= k`. `None` if `|e_0| = 0` (nothing to settle, e.g. a run that starts on its
    /// reference) or if the last sample is outside the band.
    pub settling_time: Option<f64>,
    /// Per-axis settling time [s], same definition with `|e_k,i| <= 0.02 |e_0,i|`.
    pub settling_time_axis: [Option<f64>; 3],
    /// Per-axis overshoot as a fraction of the initial error: `max(0, max_k (-e_k,i sign(e_0,i)))
    /// / |e_0,i|` (how far the position passes beyond the reference, opposite to where it
    /// started). `None` if `e_0,i = 0`.
    pub overshoot: [Option<f64>; 3],
    /// Largest tilt [rad]: the angle between the body z axis and the vertical,
    /// `acos(cos(phi) cos(theta))`, over all samples (the largest of the trace's `tilt`).
    pub max_tilt: f64,
    /// Time during which any guard or limit flag was raised [s] (sum of the control periods of
    /// the flagged ticks, the last tick excluded).
    pub time_saturated: f64,
    /// Time during which the commanded wrench was beyond the rotors' reach [s] (ticks flagged
    /// [`quadctl_core::Flags::ROTOR_SATURATED`], the last tick excluded). The paper model
    /// applies the commanded wrench anyway, so there this is the time it flew on a wrench the
    /// rotors could not give; the rigid body flies what the allocator delivered.
    pub time_rotor_saturated: f64,
    /// Thrust effort `int u1^2 dt` [N^2 s] (commanded thrust).
    pub thrust_effort: f64,
    /// Torque effort `int |(u2, u3, u4)|^2 dt` [N^2 m^2 s] (commanded torques).
    pub torque_effort: f64,
    /// Accumulated altitude cost of Theorem 1, `int (chi_z^T Q_z chi_z + gamma_alt v1^2) dt`.
    /// Equals `V_z(chi_z(0))` along the ideal-attitude closed loop (25).
    pub cost_z: f64,
    /// Accumulated position cost of Theorem 2, `int (chi_p^T Q_p chi_p + u_p^T Gamma_p u_p) dt`.
    /// Equals `V_p(chi_p(0))` along the ideal-attitude closed loop (48).
    pub cost_p: f64,
    /// `V_z(chi_z(0))`.
    pub lyapunov_z0: f64,
    /// `V_p(chi_p(0))`.
    pub lyapunov_p0: f64,
    /// `V_z` at the last sample (the tail of the infinite-horizon cost not yet accumulated).
    pub lyapunov_z_final: f64,
    /// `V_p` at the last sample.
    pub lyapunov_p_final: f64,
    /// Commanded thrust at the last sample [N].
    pub final_thrust: f64,
}

/// Every field of [`Metrics`] is in [`metric_fields!`]: the destructuring is exhaustive.
macro_rules! all_fields_listed {
    ($($f:ident),+) => {
        const _: fn(&Metrics) = |m| {
            let Metrics { $($f: _),+ } = m;
        };
    };
}
metric_fields!(all_fields_listed);

impl Metrics {
    /// Computes every metric from `trace`, with the weights `q_z`, `q_p` of the costs (the
    /// design's `Q_z`, `Q_p`). An empty trace gives zeros and `None`s.
    pub fn from_trace(trace: &Trace, q_z: &Matrix2<f64>, q_p: &Matrix4<f64>) -> Self {
        let n = trace.len();
        let errors = || (0..n).filter_map(|k| trace.error(k));
        let norm = |e: [f64; 3]| (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();

        let mut sum_sq = [0.0; 3];
        let mut max_error = 0.0f64;
        for e in errors() {
            for i in 0..3 {
                sum_sq[i] += e[i] * e[i];
            }
            max_error = max_error.max(norm(e));
        }
        let count = n.max(1) as f64;
        let rmse = sum_sq.map(|s| (s / count).sqrt());
        let rmse_3d = ((sum_sq[0] + sum_sq[1] + sum_sq[2]) / count).sqrt();
        let e0 = trace.error(0).unwrap_or([0.0; 3]);
        let final_error = n
            .checked_sub(1)
            .and_then(|k| trace.error(k))
            .map_or(0.0, norm);

        let settling_time = settling(trace, norm(e0), |k| trace.error(k).map_or(0.0, norm));
        let settling_time_axis = [0, 1, 2].map(|i| {
            settling(trace, e0[i].abs(), |k| {
                trace.error(k).map_or(0.0, |e| e[i].abs())
            })
        });
        let overshoot = [0, 1, 2].map(|i| {
            if e0[i] == 0.0 {
                return None;
            }
            let s = e0[i].signum();
            let beyond = errors().map(|e| -e[i] * s).fold(0.0f64, f64::max);
            Some(beyond / e0[i].abs())
        });
        // The trace's tilt column holds acos(cos(phi) cos(theta)) per tick already.
        let max_tilt = trace.tilt.iter().copied().fold(0.0f64, f64::max);

        let mut time_saturated = 0.0;
        let mut time_rotor_saturated = 0.0;
        let mut thrust_effort = 0.0;
        let mut torque_effort = 0.0;
        let mut cost_z = 0.0;
        let mut cost_p = 0.0;
        let qz = |k: usize| {
            let c = Vector2::from(trace.chi_z[k]);
            c.dot(&(q_z * c))
        };
        let qp = |k: usize| {
            let c = Vector4::from(trace.chi_p[k]);
            c.dot(&(q_p * c))
        };
        for k in 0..n.saturating_sub(1) {
            let h = trace.t[k + 1] - trace.t[k];
            if !Flags(trace.flags[k]).is_empty() {
                time_saturated += h;
            }
            if Flags(trace.flags[k]).contains(Flags::ROTOR_SATURATED) {
                time_rotor_saturated += h;
            }
            let u1 = trace.thrust[k];
            let tau = trace.torque[k];
            thrust_effort += u1 * u1 * h;
            torque_effort += (tau[0] * tau[0] + tau[1] * tau[1] + tau[2] * tau[2]) * h;
            let v1 = trace.v1[k];
            let up = trace.u_p[k];
            cost_z += 0.5 * (qz(k) + qz(k + 1)) * h + trace.gamma_alt[k] * v1 * v1 * h;
            cost_p += 0.5 * (qp(k) + qp(k + 1)) * h
                + trace.gamma_pos[k] * (up[0] * up[0] + up[1] * up[1]) * h;
        }
        let first = |v: &Vec<f64>| v.first().copied().unwrap_or(0.0);
        let last = |v: &Vec<f64>| v.last().copied().unwrap_or(0.0);
        Self {
            rmse,
            rmse_3d,
            max_error,
            final_error,
            settling_time,
            settling_time_axis,
            overshoot,
            max_tilt,
            time_saturated,
            time_rotor_saturated,
            thrust_effort,
            torque_effort,
            cost_z,
            cost_p,
            lyapunov_z0: first(&trace.lyapunov_z),
            lyapunov_p0: first(&trace.lyapunov_p),
            lyapunov_z_final: last(&trace.lyapunov_z),
            lyapunov_p_final: last(&trace.lyapunov_p),
            final_thrust: last(&trace.thrust),
        }
    }
}

/// The settling time for the error magnitude `err(k)` with band `0.02 * initial`.
fn settling(trace: &Trace, initial: f64, err: impl Fn(usize) -> f64) -> Option<f64> {
    let n = trace.len();
    if initial == 0.0 || n == 0 {
        return None;
    }
    let band = SETTLING_BAND * initial;
    match (0..n).rev().find(|&k| err(k) > band) {
        None => trace.t.first().copied(),
        Some(k) => trace.t.get(k + 1).copied(),
    }
}

/// Order statistics of a sample, by linear interpolation between the sorted values (the
/// "type 7" rule, numpy's default): the `p` quantile of `n` sorted values `x_0..x_n-1` is
/// `x_j + f (x_j+1 - x_j)` with `j + f = p (n - 1)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Percentiles {
    /// Number of values.
    pub count: usize,
    /// Smallest value.
    pub min: f64,
    /// 5th percentile.
    pub p5: f64,
    /// Median.
    pub p50: f64,
    /// 95th percentile.
    pub p95: f64,
    /// Largest value.
    pub max: f64,
}

impl Percentiles {
    /// The percentiles of `values` (NaNs are ignored); `None` if no value remains.
    pub fn of(values: impl IntoIterator<Item = f64>) -> Option<Self> {
        let mut v: Vec<f64> = values.into_iter().filter(|x| !x.is_nan()).collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let q = |p: f64| {
            let pos = p * (v.len() - 1) as f64;
            let j = pos.floor() as usize;
            let f = pos - j as f64;
            match v.get(j + 1) {
                Some(&next) => v[j] + f * (next - v[j]),
                None => v[j],
            }
        };
        Some(Self {
            count: v.len(),
            min: v[0],
            p5: q(0.05),
            p50: q(0.5),
            p95: q(0.95),
            max: v[v.len() - 1],
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A synthetic trace: x error `-exp(-t)`, y error `-1 + 1.1 (1 - exp(-t))` (overshoots by
    /// 10 %), z error 0; the rest zero.
    fn synthetic(n: usize, h: f64) -> Trace {
        let mut tr = Trace::with_capacity(n);
        for k in 0..n {
            let t = k as f64 * h;
            tr.t.push(t);
            tr.position
                .push([-(-t).exp(), -1.0 + 1.1 * (1.0 - (-t).exp()), 0.0]);
            tr.position_ref.push([0.0; 3]);
            tr.velocity.push([0.0; 3]);
            tr.attitude.push([0.0, if k == 3 { 0.5 } else { 0.0 }, 0.0]);
            tr.tilt.push(if k == 3 { 0.5 } else { 0.0 });
            tr.attitude_rate.push([0.0; 3]);
            tr.velocity_ref.push([0.0; 3]);
            tr.attitude_ref.push([0.0; 3]);
            tr.thrust.push(2.0);
            tr.torque.push([1.0, 0.0, 0.0]);
            tr.rotor_speed.push([0.0; 4]);
            tr.chi_z.push([1.0, 0.0]);
            tr.chi_p.push([0.0; 4]);
            tr.lyapunov_z.push(3.0);
            tr.lyapunov_p.push(0.0);
            tr.v1.push(1.0);
            tr.gamma_alt.push(0.5);
            tr.u_p.push([0.0; 2]);
            tr.gamma_pos.push(0.0);
            tr.flags
                .push(if k < 10 { Flags::THRUST_LIMIT.0 } else { 0 });
        }
        tr
    }

    /// Closed forms sampled at h = 1e-3: the settling instants are exact to one sample, the
    /// integrals of constants are exact up to rounding.
    const SAMPLE: f64 = 1e-3;
    const ROUNDING: f64 = 1e-9;

    #[test]
    fn definitions_on_a_synthetic_trace() {
        let tr = synthetic(10_001, SAMPLE);
        let m = Metrics::from_trace(&tr, &Matrix2::identity(), &Matrix4::identity());
        // x: |e| = exp(-t) <= 0.02 from t = ln 50 = 3.912 s.
        let ts = m.settling_time_axis[0].unwrap();
        assert!((ts - 50f64.ln()).abs() <= SAMPLE, "{ts}");
        // y: e = 0.1 - 1.1 exp(-t): overshoot 0.1 of the initial 1, and the band 0.02 is never
        // re-entered (the error tends to 0.1): not settled.
        assert!((m.overshoot[1].unwrap() - (0.1 - 1.1 * (-10.0f64).exp())).abs() < ROUNDING);
        assert_eq!(m.settling_time_axis[1], None);
        assert_eq!(m.overshoot[2], None);
        assert_eq!(m.settling_time_axis[2], None);
        assert_eq!(m.overshoot[0], Some(0.0));
        assert!((m.max_tilt - 0.5).abs() < ROUNDING);
        // 10 flagged ticks of 1 ms.
        assert!((m.time_saturated - 10.0 * SAMPLE).abs() < ROUNDING);
        // Constants over 10 s: int 2^2 = 40, int 1 = 10, cost_z = int (1 + 0.5 * 1) = 15.
        assert!((m.thrust_effort - 40.0).abs() < ROUNDING);
        assert!((m.torque_effort - 10.0).abs() < ROUNDING);
        assert!((m.cost_z - 15.0).abs() < ROUNDING);
        assert_eq!(m.cost_p, 0.0);
        assert_eq!(m.lyapunov_z0, 3.0);
        assert_eq!(m.final_thrust, 2.0);
        // Max error at t = 0: |(-1, -1, 0)|.
        assert!((m.max_error - 2f64.sqrt()).abs() < ROUNDING);
    }

    #[test]
    fn rmse_of_a_known_signal() {
        let mut tr = synthetic(4, 1.0);
        tr.position = vec![
            [1.0, 0.0, 0.0],
            [-1.0, 2.0, 0.0],
            [1.0, 0.0, 0.0],
            [-1.0, 2.0, 0.0],
        ];
        let m = Metrics::from_trace(&tr, &Matrix2::identity(), &Matrix4::identity());
        assert_eq!(m.rmse, [1.0, 2f64.sqrt(), 0.0]);
        assert!((m.rmse_3d - 3f64.sqrt()).abs() < ROUNDING);
    }

    #[test]
    fn empty_trace_is_all_zero() {
        let m = Metrics::from_trace(
            &Trace::default(),
            &Matrix2::identity(),
            &Matrix4::identity(),
        );
        assert_eq!(m.rmse_3d, 0.0);
        assert_eq!(m.settling_time, None);
        assert_eq!(m.cost_z, 0.0);
    }

    #[test]
    fn percentiles_type7() {
        let p = Percentiles::of([4.0, 1.0, 3.0, 2.0, f64::NAN, 5.0]).unwrap();
        assert_eq!(p.count, 5);
        assert_eq!((p.min, p.p50, p.max), (1.0, 3.0, 5.0));
        // p5: pos = 0.05 * 4 = 0.2 -> 1.2; p95: pos = 3.8 -> 4.8.
        assert!((p.p5 - 1.2).abs() < ROUNDING && (p.p95 - 4.8).abs() < ROUNDING);
        assert_eq!(Percentiles::of([]), None);
        assert_eq!(Percentiles::of([7.0]).unwrap().p95, 7.0);
    }
}
