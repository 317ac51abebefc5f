//! Refactors must not move a single bit: every scenario's trace, hashed, against the hashes of
//! main at 806fc32 (2026-12-15, before the single-source refactor of issue 12), updated once for
//! an intended change of numbers (the crate's own `atan` in (43), (44), 2026-12-22).
//!
//! Each case runs the simulator through its public API and hashes the trace's time, true state,
//! references, command, rotor speeds, internal signals and flags (FNV-1a over the IEEE bits),
//! then the metrics. The cases cover every scenario with every position law on the paper's
//! model, every vehicle preset on the rigid body, ideal attitude, disturbances (drag, wind
//! gusts, sensor noise, mismatch), timed events, integral action and a Monte Carlo batch.
//!
//! A refactor that changes any number fails here. If a change of numbers is intended (a
//! corrected law, a new default), say so in its commit and CHANGELOG.md, then print the new
//! table with `QUADCTL_PRINT_HASHES=1 cargo test --release --test bit_identical -- --nocapture`
//! and paste it below.

mod common;

use quadctl_core::{LawKind, Vehicle};
use quadctl_sim::{
    ColumnData, McConfig, ModelKind, NullSink, Scenario, SensorNoise, SimConfig, SimResult,
    TRACE_COLUMNS, monte_carlo, simulate,
};

/// FNV-1a, 64 bit.
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
    fn bytes(&mut self, b: &[u8]) {
        for &x in b {
            self.0 ^= u64::from(x);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    fn f(&mut self, x: f64) {
        self.bytes(&x.to_bits().to_le_bytes());
    }
    fn fs(&mut self, xs: &[f64]) {
        xs.iter().for_each(|&x| self.f(x));
    }
    fn opt(&mut self, x: Option<f64>) {
        // `None` hashes as a NaN pattern no finite metric can take.
        self.f(x.unwrap_or(f64::from_bits(0x7ff8_dead_beef_0001)));
    }
}

/// The trace columns hashed, in the order of the recorded hashes: pinned here, so that a new
/// column does not change the table.
const HASHED: [&str; 21] = [
    "t",
    "position",
    "velocity",
    "attitude",
    "attitude_rate",
    "position_ref",
    "velocity_ref",
    "attitude_ref",
    "thrust",
    "torque",
    "rotor_speed",
    "chi_z",
    "chi_p",
    "integral",
    "lyapunov_z",
    "lyapunov_p",
    "v1",
    "gamma_alt",
    "u_p",
    "gamma_pos",
    "flags",
];

fn hash_run(r: &SimResult) -> u64 {
    let tr = &r.trace;
    let columns = HASHED.map(|name| {
        let column = TRACE_COLUMNS.iter().find(|c| c.name == name);
        (column
            .unwrap_or_else(|| panic!("no trace column {name}"))
            .data)(tr)
    });
    let mut h = Fnv::new();
    // Tick after tick, each tick's columns in `HASHED` order.
    for k in 0..tr.len() {
        for column in &columns {
            match column {
                ColumnData::Float { values, width } => h.fs(&values[k * width..(k + 1) * width]),
                ColumnData::Flags(flags) => h.bytes(&flags[k].to_le_bytes()),
            }
        }
    }
    let m = &r.metrics;
    h.fs(&m.rmse);
    h.fs(&[m.rmse_3d, m.max_error, m.final_error, m.max_tilt]);
    h.opt(m.settling_time);
    m.settling_time_axis.iter().for_each(|&s| h.opt(s));
    m.overshoot.iter().for_each(|&s| h.opt(s));
    h.fs(&[m.time_saturated, m.time_rotor_saturated]);
    h.fs(&[m.thrust_effort, m.torque_effort, m.cost_z, m.cost_p]);
    h.0
}

/// Every case, by name.
fn cases() -> Vec<(String, SimConfig)> {
    let mut out = Vec::new();
    for scenario in Scenario::ALL {
        for law in LawKind::WITH_TILT_COMPENSATED_LQR {
            out.push((
                format!("paper/{}/{}", scenario.name(), law.name()),
                SimConfig::paper(scenario, law),
            ));
        }
    }
    for name in Vehicle::<f64>::PRESETS {
        let vehicle = Vehicle::preset(name).unwrap();
        for scenario in Scenario::ALL {
            let config =
                SimConfig::for_vehicle(scenario, LawKind::InverseOptimal, &vehicle).unwrap();
            out.push((format!("rigid/{name}/{}", scenario.name()), config));
        }
    }
    for scenario in [Scenario::Step, Scenario::Circle] {
        let mut c = SimConfig::paper(scenario, LawKind::InverseOptimal);
        c.ideal_attitude = true;
        out.push((format!("ideal/{}", scenario.name()), c));
        let mut c = SimConfig::paper(scenario, LawKind::InverseOptimal);
        c.model = ModelKind::Rigid;
        out.push((format!("paper-design-rigid/{}", scenario.name()), c));
    }
    let mut c = SimConfig::paper(Scenario::Circle, LawKind::InverseOptimal);
    c.seed = 3;
    c.options.drag = [0.3, 0.3, 0.1];
    c.options.wind.mean = [1.0, -0.5, 0.0];
    c.options.wind.gust_std = 0.5;
    c.options.noise = SensorNoise::new(0.01, 0.05, 0.002, 0.01);
    c.options.mismatch.mass_scale = 1.08;
    out.push(("disturbed/circle".into(), c));
    let vehicle = Vehicle::preset("x500").unwrap();
    let mut c = SimConfig::for_vehicle(Scenario::Step, LawKind::InverseOptimal, &vehicle).unwrap();
    c.options.drag = [0.2; 3];
    c.events = common::one_of_each([3.0, 5.0, 6.0, 7.0], [2.0, 0.0, 0.0]);
    out.push(("events/x500/step".into(), c));
    out
}

fn hash_monte_carlo() -> u64 {
    let mut mc = McConfig::new(SimConfig::paper(Scenario::Step, LawKind::InverseOptimal));
    mc.runs = 12;
    mc.seed = 7;
    mc.base.duration = 4.0;
    let s = monte_carlo(&mc).unwrap();
    let mut h = Fnv::new();
    for run in &s.results {
        h.bytes(&run.seed.to_le_bytes());
        h.f(run.mass_scale);
        h.fs(&run.inertia_scale);
        h.fs(&run.wind_mean);
        h.opt(run.final_window_error);
        if let Some(m) = run.outcome.metrics() {
            h.fs(&[m.rmse_3d, m.max_error, m.final_error, m.max_tilt]);
        }
    }
    h.0
}

/// The hashes of main at 806fc32, with the one intended change since: the reference angles
/// (43), (44) by the crate's own `atan` (issue 7, 2026-12-22; every inverse optimal run moves at
/// rounding level, the LQR and PD runs keep 806fc32's hashes).
const EXPECTED: &[(&str, u64)] = &[
    ("paper/step/ioc", 0x482eb743283137fe),
    ("paper/step/lqr", 0x3190656380067040),
    ("paper/step/pd", 0xd8b697842c8d865b),
    ("paper/step/lqr_tilt", 0x34adcc3c414f8d4d),
    ("paper/circle/ioc", 0x0dc5e2431b9a39bc),
    ("paper/circle/lqr", 0x435ad0502bfdfa43),
    ("paper/circle/pd", 0x787df185f45ce847),
    ("paper/circle/lqr_tilt", 0x37891907be4698df),
    ("paper/figure8/ioc", 0x6ba0ec5a487e2e06),
    ("paper/figure8/lqr", 0x8a5f29d1d87701c7),
    ("paper/figure8/pd", 0x080974315de21a36),
    ("paper/figure8/lqr_tilt", 0x3ec1e469655b9a7e),
    ("paper/mission/ioc", 0x8d702bcc42414d03),
    ("paper/mission/lqr", 0xfa44ade3b0210fea),
    ("paper/mission/pd", 0x5867aef121c72cc2),
    ("paper/mission/lqr_tilt", 0x72a8e3b5ae6b7ace),
    ("rigid/paper/step", 0xc9e87ec39acb7dad),
    ("rigid/paper/circle", 0x6803bb0600ece4e5),
    ("rigid/paper/figure8", 0x864c832035701c10),
    ("rigid/paper/mission", 0x22d163e13a4e47af),
    ("rigid/crazyflie/step", 0x3e4664e65b0a8575),
    ("rigid/crazyflie/circle", 0x350b1585595720c4),
    ("rigid/crazyflie/figure8", 0x75daf27d43752fa8),
    ("rigid/crazyflie/mission", 0x0c6d3c81c7c196f6),
    ("rigid/hummingbird/step", 0x9d361364c2a80dc4),
    ("rigid/hummingbird/circle", 0xbf6eb366585505a0),
    ("rigid/hummingbird/figure8", 0xbb4c395cf29b2ce2),
    ("rigid/hummingbird/mission", 0xb1e6d09fa0cbff8b),
    ("rigid/x500/step", 0xb4b841017b32561d),
    ("rigid/x500/circle", 0x851f9801785bdb0a),
    ("rigid/x500/figure8", 0xd8029f669e3a26ac),
    ("rigid/x500/mission", 0xa74dca2d747a0302),
    ("ideal/step", 0x48601b84252ad7e6),
    ("paper-design-rigid/step", 0xf8166e0f77583885),
    ("ideal/circle", 0x6af1c20279e92f3e),
    ("paper-design-rigid/circle", 0x95b7ab9e00bd9db7),
    ("disturbed/circle", 0xf47a8f316269323e),
    ("events/x500/step", 0x36509245cffd0cdd),
    ("monte_carlo/step/12", 0x024f76cf1c7da35c),
];

#[test]
fn every_scenario_is_bit_identical_to_the_recorded_main() {
    let mut got: Vec<(String, u64)> = cases()
        .into_iter()
        .map(|(name, config)| {
            let r = simulate(&config, &mut NullSink).unwrap_or_else(|e| panic!("{name}: {e}"));
            (name, hash_run(&r))
        })
        .collect();
    got.push(("monte_carlo/step/12".into(), hash_monte_carlo()));
    if std::env::var_os("QUADCTL_PRINT_HASHES").is_some() {
        for (name, h) in &got {
            println!("    (\"{name}\", 0x{h:016x}),");
        }
    }
    let mut wrong = Vec::new();
    for (name, h) in &got {
        match EXPECTED.iter().find(|(n, _)| n == name) {
            Some((_, want)) if want == h => {}
            Some((_, want)) => wrong.push(format!("{name}: 0x{h:016x}, recorded 0x{want:016x}")),
            None => wrong.push(format!("{name}: no recorded hash")),
        }
    }
    for (name, _) in EXPECTED {
        if !got.iter().any(|(n, _)| n == name) {
            wrong.push(format!("{name}: recorded but no longer run"));
        }
    }
    assert!(
        wrong.is_empty(),
        "{} of {} cases differ from the recorded main:\n{}",
        wrong.len(),
        got.len(),
        wrong.join("\n")
    );
}
