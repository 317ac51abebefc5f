//! The paper's runs of `reproduce` and the metrics table the CLI prints and `reproduce` saves
//! (one markdown row per run), shared by the CLI and the Python package.

use crate::{ModelKind, Options, Scenario, SimConfig, SimResult};
use quadctl_core::LawKind;
use std::fmt::Write as _;

/// The runs of `reproduce`, as `(name, configuration)`: the step with the inverse optimal law
/// (Figures 3-7), then the circle with the paper's three laws (Figures 8-15) and the
/// tilt-compensated LQR (how much of the inverse optimal law's lead is its division by
/// `cos(phi) cos(theta)`), all on the paper's defaults. The name, `"<scenario>-<law>"`, is the
/// stem of the run's MCAP file; with the dash as a space it labels the run's table row.
pub fn reproduce_runs() -> Vec<(String, SimConfig)> {
    let step = SimConfig::paper(Scenario::Step, LawKind::InverseOptimal);
    let circles =
        LawKind::WITH_TILT_COMPENSATED_LQR.map(|law| SimConfig::paper(Scenario::Circle, law));
    core::iter::once(step)
        .chain(circles)
        .map(|c| (format!("{}-{}", c.scenario.name(), c.law.name()), c))
        .collect()
}

/// The two parts of the inverse optimal law, each with its own theorem.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    /// Altitude, Theorem 1, cost (25).
    Altitude,
    /// Horizontal position, Theorem 2, cost (48).
    Position,
}

/// Why the identity `cost = V(chi(0))` of Theorems 1-2 (ii) does not apply to `part` of `run`,
/// or `None` when it does. The theorems hold for the paper's closed loop only: the inverse
/// optimal law, perfect attitude tracking (Assumption 3, `--ideal-attitude`), the paper's plant
/// (no rotor lag), no disturbance or mismatch, unconstrained inputs (no limit or guard flag on
/// any tick), and a reference without acceleration on the part's axes (its velocity never
/// changes), since the error dynamics (16) and (37) leave out `-zddot_d` and `-a_d`. Outside these a ratio such as 17.97 or 1551 is
/// not a check of anything, so the table prints the reason instead of a number.
pub fn theorem_gap(run: &SimResult, part: Part) -> Option<&'static str> {
    let c = &run.config;
    if c.law != LawKind::InverseOptimal {
        return Some("n/a: not IOC");
    }
    if !c.ideal_attitude {
        return Some("n/a: attitude loop");
    }
    if c.model != ModelKind::Paper {
        return Some("n/a: rotor lag");
    }
    if c.options != Options::default() {
        return Some("n/a: disturbed");
    }
    // The reference accelerates on the part's axes iff its velocity changes over the run.
    let axes = match part {
        Part::Altitude => 2..3,
        Part::Position => 0..2,
    };
    let accelerates = run
        .trace
        .velocity_ref
        .windows(2)
        .any(|w| axes.clone().any(|i| w[1][i] != w[0][i]));
    if accelerates {
        return Some("n/a: a_d != 0");
    }
    if run.trace.flags.iter().any(|&f| f != 0) {
        return Some("n/a: limited");
    }
    None
}

/// A markdown table of the runs' metrics, one row per `(label, run)`.
///
/// Columns: RMSE per axis and 3-D, max and final error [m], 2 % settling time [s], largest
/// overshoot over the axes [%], max tilt [deg], time with any limit or guard flag [s], final
/// thrust [N], and the inverse-optimality ratios `cost / V(chi(0))` for the altitude and position
/// parts (1 along the ideal-attitude closed loop, eqs (25) and (48)), printed only where the
/// theorems apply; elsewhere the cell gives the reason ([`theorem_gap`]).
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
        let ratio = |part: Part, cost: f64, v0: f64| match theorem_gap(run, part) {
            Some(reason) => reason.to_owned(),
            None if v0 > 0.0 => format!("{:.6}", cost / v0),
            None => "-".to_owned(),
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
            ratio(Part::Altitude, m.cost_z, m.lyapunov_z0),
            ratio(Part::Position, m.cost_p, m.lyapunov_p0),
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{NullSink, simulate};

    /// The theorems' closed loop ([`SimConfig::unconstrained`]).
    fn unconstrained(scenario: Scenario, law: LawKind) -> SimConfig {
        SimConfig::paper(scenario, law).unconstrained()
    }

    fn cells(config: &SimConfig) -> (String, String) {
        let run = simulate(config, &mut NullSink).unwrap();
        let table = metrics_table(&[("run", &run)]);
        let row: Vec<&str> = table.lines().nth(2).unwrap().split('|').collect();
        let n = row.len();
        (row[n - 3].trim().to_owned(), row[n - 2].trim().to_owned())
    }

    /// A printed ratio is 1 to within this: the paper-claims test bounds the residual by 1e-5
    /// at 1 ms (measured 1.4e-6 and 8.0e-6 on the step, 1.0e-5 on the circle's altitude).
    const NEAR_ONE: f64 = 2e-5;

    /// The step under the theorems' assumptions prints both ratios, with six decimals so that
    /// the residual shows.
    #[test]
    fn ratios_are_printed_where_the_theorems_apply() {
        let (z, p) = cells(&unconstrained(Scenario::Step, LawKind::InverseOptimal));
        for cell in [z, p] {
            let r: f64 = cell.parse().unwrap();
            assert!((r - 1.0).abs() < NEAR_ONE, "{cell}");
            assert_eq!(cell.split('.').nth(1).map(str::len), Some(6), "{cell}");
        }
    }

    #[test]
    fn ratios_are_withheld_where_they_do_not() {
        let step = SimConfig::paper(Scenario::Step, LawKind::InverseOptimal);
        assert_eq!(cells(&step).0, "n/a: attitude loop");
        let lqr = unconstrained(Scenario::Step, LawKind::Lqr);
        assert_eq!(cells(&lqr).1, "n/a: not IOC");
        // Default limits: the first ideal-attitude tick asks for more than the thrust limit.
        let limited = SimConfig {
            ideal_attitude: true,
            ..step
        };
        assert_eq!(cells(&limited).1, "n/a: limited");
        let mut windy = unconstrained(Scenario::Step, LawKind::InverseOptimal);
        windy.options.drag = [0.1; 3];
        assert_eq!(cells(&windy).1, "n/a: disturbed");
        let rigid = SimConfig {
            model: ModelKind::Rigid,
            ..unconstrained(Scenario::Step, LawKind::InverseOptimal)
        };
        assert_eq!(cells(&rigid).1, "n/a: rotor lag");
        // The circle's horizontal reference accelerates ((37) leaves out -a_d); its climb does
        // not, so Theorem 1 still applies once the tilt limit (80 deg, hit by the first ticks,
        // which must reach 2.8 m/s from rest) is out of the way.
        let mut circle = unconstrained(Scenario::Circle, LawKind::InverseOptimal);
        circle.design.limits.actuator.max_tilt = 1.55;
        circle.design.limits.guards.min_tilt_cosine = 0.001;
        let (z, p) = cells(&circle);
        assert_eq!(p, "n/a: a_d != 0");
        let z: f64 = z.parse().unwrap();
        assert!((z - 1.0).abs() < NEAR_ONE, "circle cost_z / V_z(0) = {z}");
    }
}
