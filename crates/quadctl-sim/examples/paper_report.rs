//! Prints the numbers behind the paper's claims: the step metrics (Figures 3-7), the circle
//! comparison (Figures 11-15), the inverse optimality residual against dt, and a Monte Carlo
//! summary.
//!
//! ```text
//! cargo run --release -p quadctl-sim --example paper_report
//! ```

use quadctl_core::LawKind;
use quadctl_sim::{
    McConfig, Metrics, ModelKind, NullSink, Scenario, SensorNoise, SimConfig, SimError,
    monte_carlo, simulate,
};

fn opt(x: Option<f64>) -> String {
    x.map_or("-".into(), |v| format!("{v:.3}"))
}

/// The first columns of a row: law, model, RMSE per axis and 3-D [m].
fn errors(law: LawKind, model: ModelKind, m: &Metrics) -> String {
    format!(
        "{:4} {:6} {:.4} {:.4} {:.4} {:.4}",
        law.name(),
        model.name(),
        m.rmse[0],
        m.rmse[1],
        m.rmse[2],
        m.rmse_3d
    )
}

fn main() -> Result<(), SimError> {
    println!("# Step (0,0,0) -> (1,1,1), 10 s, dt = T_c = 1 ms, RK4");
    println!(
        "law model  rmse_x rmse_y rmse_z rmse3d | ts_x  ts_y  ts_z  ts3d | os_x   os_y   os_z  | tilt_deg u1_final"
    );
    for model in [ModelKind::Paper, ModelKind::Rigid] {
        for law in LawKind::ALL {
            let c = SimConfig {
                model,
                ..SimConfig::paper(Scenario::Step, law)
            };
            let m = simulate(&c, &mut NullSink)?.metrics;
            println!(
                "{} | {} {} {} {} | {} {} {} | {:.2} {:.5}",
                errors(law, model, &m),
                opt(m.settling_time_axis[0]),
                opt(m.settling_time_axis[1]),
                opt(m.settling_time_axis[2]),
                opt(m.settling_time),
                opt(m.overshoot[0]),
                opt(m.overshoot[1]),
                opt(m.overshoot[2]),
                m.max_tilt.to_degrees(),
                m.final_thrust
            );
        }
    }

    println!("\n# Circle (AscendingCircle::paper from (0,1,0)), 20 s");
    println!("law model  rmse_x rmse_y rmse_z rmse3d max_err | tilt_deg | u1 min/max [N] | t_sat");
    for model in [ModelKind::Paper, ModelKind::Rigid] {
        for law in LawKind::ALL {
            let c = SimConfig {
                model,
                ..SimConfig::paper(Scenario::Circle, law)
            };
            let r = simulate(&c, &mut NullSink)?;
            let m = r.metrics;
            let (lo, hi) = r
                .trace
                .thrust
                .iter()
                .fold((f64::MAX, f64::MIN), |(a, b), &u| (a.min(u), b.max(u)));
            println!(
                "{} {:.4} | {:.2} | {:.2}/{:.2} | {:.3}",
                errors(law, model, &m),
                m.max_error,
                m.max_tilt.to_degrees(),
                lo,
                hi,
                m.time_saturated
            );
        }
    }

    println!("\n# Inverse optimality under ideal attitude (step, limits raised): (cost - V0) / V0");
    println!("dt        z: cost V0 rel_err          p: cost V0 rel_err");
    for dt in [1e-3, 5e-4, 2.5e-4, 1.25e-4] {
        let c = SimConfig {
            dt,
            control_period: dt,
            ..SimConfig::paper(Scenario::Step, LawKind::InverseOptimal)
        }
        .unconstrained();
        let m = simulate(&c, &mut NullSink)?.metrics;
        println!(
            "{dt:.2e}  {:.8} {:.8} {:+.3e}   {:.8} {:.8} {:+.3e}",
            m.cost_z,
            m.lyapunov_z0,
            (m.cost_z - m.lyapunov_z0) / m.lyapunov_z0,
            m.cost_p,
            m.lyapunov_p0,
            (m.cost_p - m.lyapunov_p0) / m.lyapunov_p0
        );
    }

    println!(
        "\n# Monte Carlo (step, drag 0.1, gusts 0.5 m/s, noise, mass +-10 %, inertia +-20 %, wind <= 2 m/s)"
    );
    let mut base = SimConfig::paper(Scenario::Step, LawKind::InverseOptimal);
    base.options.drag = [0.1; 3];
    base.options.wind.gust_std = 0.5;
    base.options.noise = SensorNoise::new(0.002, 0.01, 0.002, 0.01);
    let s = monte_carlo(&McConfig::new(base))?;
    println!(
        "runs {} converged {} ({:.0} %) diverged {}",
        s.runs,
        s.converged,
        100.0 * s.converged_share,
        s.diverged
    );
    println!("rmse_3d  {:?}", s.rmse_3d);
    println!("settling {:?}", s.settling_time);
    println!("final    {:?}", s.final_error);
    Ok(())
}
