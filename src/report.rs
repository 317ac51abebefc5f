//! The metrics table the CLI prints and `reproduce` saves: one markdown row per run.

use quadctl_sim::SimResult;
use std::fmt::Write as _;

/// A markdown table of the runs' metrics, one row per `(label, run)`.
///
/// Columns: RMSE per axis and 3-D, max and final error [m], 2 % settling time [s], largest
/// overshoot over the axes [%], max tilt [deg], time with any limit or guard flag [s], final
/// thrust [N], and the inverse-optimality ratios `cost / V(chi(0))` for the altitude and position
/// parts (1 along the ideal-attitude closed loop, eqs (25) and (48)).
pub fn metrics_table(runs: &[(&str, &SimResult)]) -> String {
    let mut s = String::new();
    s.push_str(
        "| run | RMSE x [m] | RMSE y [m] | RMSE z [m] | RMSE 3-D [m] | max err [m] | final err [m] \
         | settling [s] | overshoot [%] | max tilt [deg] | limited [s] | final u1 [N] \
         | cost_z/V_z(0) | cost_p/V_p(0) |\n",
    );
    s.push_str("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for (label, run) in runs {
        let m = &run.metrics;
        let settling = m
            .settling_time
            .map_or_else(|| "-".to_owned(), |t| format!("{t:.3}"));
        let overshoot = m
            .overshoot
            .iter()
            .flatten()
            .copied()
            .fold(None, |acc: Option<f64>, o| {
                Some(acc.map_or(o, |a| a.max(o)))
            })
            .map_or_else(|| "-".to_owned(), |o| format!("{:.2}", 100.0 * o));
        let ratio = |cost: f64, v0: f64| {
            if v0 > 0.0 {
                format!("{:.4}", cost / v0)
            } else {
                "-".to_owned()
            }
        };
        let _ = writeln!(
            s,
            "| {label} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.2e} | {settling} | {overshoot} | {:.1} | {:.3} | {:.4} | {} | {} |",
            m.rmse[0],
            m.rmse[1],
            m.rmse[2],
            m.rmse_3d,
            m.max_error,
            m.final_error,
            m.max_tilt.to_degrees(),
            m.time_saturated,
            m.final_thrust,
            ratio(m.cost_z, m.lyapunov_z0),
            ratio(m.cost_p, m.lyapunov_p0),
        );
    }
    s
}
