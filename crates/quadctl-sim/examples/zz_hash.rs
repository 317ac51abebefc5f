//! Temporary: hashes of every scenario trace (not committed).
use quadctl_core::LawKind;
use quadctl_sim::*;
use std::hash::{Hash, Hasher};
fn main() {
    let mut out = String::new();
    for s in Scenario::ALL {
        for law in LawKind::ALL {
            for m in [ModelKind::Paper, ModelKind::Rigid] {
                for ev in [false, true] {
                    let mut c = SimConfig {
                        model: m,
                        ..SimConfig::paper(s, law)
                    };
                    if ev {
                        c.events = Events::new(&[
                            Event::mass_step(1.0, 1.2),
                            Event::external_force(2.0, [0.5, 0.0, -1.0]),
                        ])
                        .unwrap();
                        c.options.noise.position_std = 0.01;
                        c.options.drag = [0.1; 3];
                        c.options.wind.gust_std = 0.5;
                    }
                    let r = simulate(&c, &mut NullSink).unwrap();
                    let mut h = std::collections::hash_map::DefaultHasher::new();
                    let tr = &r.trace;
                    for v in [&tr.t, &tr.thrust, &tr.v1, &tr.lyapunov_z] {
                        for x in v.iter() {
                            x.to_bits().hash(&mut h);
                        }
                    }
                    for v in [
                        &tr.position,
                        &tr.velocity,
                        &tr.attitude,
                        &tr.attitude_rate,
                        &tr.position_ref,
                        &tr.velocity_ref,
                        &tr.attitude_ref,
                        &tr.torque,
                    ] {
                        for x in v.iter().flatten() {
                            x.to_bits().hash(&mut h);
                        }
                    }
                    for x in tr.rotor_speed.iter().flatten() {
                        x.to_bits().hash(&mut h);
                    }
                    tr.flags.hash(&mut h);
                    out += &format!(
                        "{} {} {} {} {:016x}\n",
                        s.name(),
                        law.name(),
                        m.name(),
                        ev,
                        h.finish()
                    );
                }
            }
        }
    }
    let mut mc = McConfig::new(SimConfig {
        duration: 4.0,
        ..SimConfig::paper(Scenario::Step, LawKind::InverseOptimal)
    });
    mc.runs = 16;
    mc.seed = 7;
    let s = monte_carlo(&mc).unwrap();
    for r in &s.results {
        out += &format!(
            "mc {} {:016x} {:?}\n",
            r.index,
            r.seed,
            r.outcome.metrics().map(|m| m.rmse_3d.to_bits())
        );
    }
    print!("{out}");
}
