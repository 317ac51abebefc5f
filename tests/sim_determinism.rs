//! Determinism: a seed fixes a run bit for bit, and a Monte Carlo batch does not depend on the
//! number of threads.

mod common;

use quadctl_core::LawKind;
use quadctl_sim::{
    Event, EventKind, Events, McConfig, McSummary, ModelKind, NullSink, Scenario, SensorNoise,
    SimConfig, SimResult, monte_carlo, simulate,
};

/// A run with every random option on: wind gusts, sensor noise, drag, mismatch.
fn noisy(model: ModelKind, seed: u64) -> SimConfig {
    let mut c = SimConfig {
        model,
        duration: 3.0,
        seed,
        ..SimConfig::paper(Scenario::Circle, LawKind::InverseOptimal)
    };
    common::gusty(&mut c);
    c.options.noise = SensorNoise::new(0.005, 0.02, 0.003, 0.02);
    c.options.mismatch.mass_scale = 1.05;
    c.options.mismatch.inertia_scale = [0.9, 1.1, 1.0];
    c
}

/// [`noisy`] with one event of each kind, two of them in the same tick.
fn eventful(model: ModelKind, seed: u64) -> SimConfig {
    let mut c = noisy(model, seed);
    c.events = Events::new(&[
        Event::wind_step(0.8, [-1.0, 2.0, 0.0]),
        Event {
            t: 1.2,
            kind: EventKind::MassStep {
                factor: 1.15,
                scale_inertia: true,
            },
        },
        Event::thrust_factor_step(1.2, 0.9),
        Event::external_force(2.0, [0.3, -0.2, -0.5]),
    ])
    .unwrap();
    c
}

/// Runs `config` twice and checks that the two runs agree bit for bit (trace, metrics and
/// applied events); returns the first.
fn run_twice(config: &SimConfig) -> SimResult {
    let a = simulate(config, &mut NullSink).unwrap();
    let b = simulate(config, &mut NullSink).unwrap();
    let what = format!("{:?}", config.model);
    assert_eq!(
        common::trace_bits(&a.trace),
        common::trace_bits(&b.trace),
        "{what}"
    );
    assert_eq!((a.metrics, &a.events), (b.metrics, &b.events), "{what}");
    a
}

#[test]
fn same_seed_gives_bit_identical_traces() {
    for model in [ModelKind::Paper, ModelKind::Rigid] {
        let a = run_twice(&noisy(model, 7));
        // The seed matters: another one gives another noise realisation.
        let c = simulate(&noisy(model, 8), &mut NullSink).unwrap();
        assert_ne!(
            common::trace_bits(&a.trace),
            common::trace_bits(&c.trace),
            "{model:?}"
        );
    }
}

#[test]
fn same_seed_and_events_give_bit_identical_traces() {
    for model in [ModelKind::Paper, ModelKind::Rigid] {
        let a = run_twice(&eventful(model, 7));
        assert_eq!(a.events.len(), 4);
        // The events change the run, and only from the first one's tick (0.8 s) on.
        let quiet = simulate(&noisy(model, 7), &mut NullSink).unwrap();
        let first = a
            .trace
            .position
            .iter()
            .zip(&quiet.trace.position)
            .position(|(p, q)| p.map(f64::to_bits) != q.map(f64::to_bits));
        assert_eq!(first, Some(801), "{model:?}");
    }
}

fn batch() -> McConfig {
    let mut base = SimConfig {
        duration: 4.0,
        ..SimConfig::paper(Scenario::Step, LawKind::InverseOptimal)
    };
    base.options.drag = [0.1; 3];
    base.options.wind.gust_std = 0.5;
    base.options.noise = SensorNoise::new(0.002, 0.0, 0.002, 0.0);
    McConfig {
        runs: 12,
        seed: 2024,
        ..McConfig::new(base)
    }
}

fn summary_bits(s: &McSummary) -> Vec<u64> {
    s.results
        .iter()
        .flat_map(|r| {
            let m = r.outcome.metrics().expect("no run diverges in this batch");
            [
                r.seed,
                r.mass_scale.to_bits(),
                m.rmse_3d.to_bits(),
                m.cost_p.to_bits(),
                m.final_error.to_bits(),
            ]
        })
        .collect()
}

#[test]
fn monte_carlo_is_identical_on_one_and_two_threads() {
    let mut with_events = batch();
    with_events.base.events = Events::new(&[
        Event::mass_step(1.5, 1.3),
        Event::wind_step(2.5, [1.5, 0.0, 0.0]),
    ])
    .unwrap();
    for mc in [batch(), with_events] {
        identical_on_one_and_two_threads(mc);
    }
}

fn identical_on_one_and_two_threads(mc: McConfig) {
    let on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| monte_carlo(&mc)).unwrap()
    };
    let one = on(1);
    let two = on(2);
    assert_eq!(one.runs, 12);
    assert_eq!(summary_bits(&one), summary_bits(&two));
    assert_eq!(one, two);
    // The runs really differ from one another (the perturbations are drawn per run).
    let rmse: Vec<u64> = one
        .results
        .iter()
        .map(|r| r.outcome.metrics().unwrap().rmse_3d.to_bits())
        .collect();
    assert!(rmse.windows(2).all(|w| w[0] != w[1]));
}

/// Issue 11: a batch with every quantity dispersed; any chunk of it run alone (`run_range`, one
/// thread) gives those runs of the full batch bit for bit, and the chunks put together summarise
/// to the full batch's summary.
#[test]
fn chunks_reproduce_the_full_batch_bit_for_bit() {
    use quadctl_sim::{Dispersion, Distribution, McSummary, McTable, run_range};
    let mut mc = batch();
    mc.base.model = ModelKind::Rigid;
    mc.dispersion = Dispersion {
        mass_scale: Distribution::normal(1.0, 0.05, 0.9, 1.1),
        inertia_scale: Distribution::uniform(0.9, 1.1),
        thrust_factor_scale: Distribution::normal(1.0, 0.03, 0.9, 1.05),
        rotor_time_constant: Distribution::uniform(0.003, 0.008),
        gust_std: Distribution::uniform(0.0, 1.0),
        noise_scale: Distribution::uniform(0.5, 2.0),
        initial_position: Distribution::normal(0.0, 0.1, -0.3, 0.3),
        initial_velocity: Distribution::uniform(-0.2, 0.2),
        initial_attitude: Distribution::normal(0.0, 0.05, -0.15, 0.15),
        initial_attitude_rate: Distribution::uniform(-0.1, 0.1),
    };
    let full = monte_carlo(&mc).unwrap();
    let mut chunks = Vec::new();
    for range in [0..5, 5..6, 6..12] {
        chunks.extend(run_range(&mc, range).unwrap());
    }
    assert_eq!(format!("{chunks:?}"), format!("{:?}", full.results));
    assert_eq!(chunks, full.results);
    assert_eq!(McSummary::from_runs(&mc, chunks), full);
    // A single run alone, too.
    assert_eq!(run_range(&mc, 7..8).unwrap()[0], full.results[7]);
    // Every dispersed quantity differs between runs and stays within its bounds.
    let t = McTable::from_runs(&full.results);
    assert_eq!(t.len(), 12);
    for k in 1..12 {
        assert_ne!(t.thrust_factor_scale[k], t.thrust_factor_scale[0]);
        assert_ne!(t.rotor_time_constant[k], t.rotor_time_constant[0]);
        assert_ne!(t.initial_position[k], t.initial_position[0]);
        assert_ne!(t.noise_std[k], t.noise_std[0]);
    }
    assert!(
        t.rotor_time_constant
            .iter()
            .all(|x| (0.003..0.008).contains(x))
    );
    assert!(
        t.initial_attitude
            .iter()
            .all(|a| a.iter().all(|x| x.abs() <= 0.15))
    );
    assert!(
        t.mass_scale
            .iter()
            .all(|m| (0.9 * 0.9..=1.1 * 1.1).contains(m))
    );
    assert!(t.outcome.iter().all(|&o| o == 0), "{:?}", t.outcome);
    assert!(t.rmse_3d.iter().all(|x| x.is_finite()));
    // Bad ranges are typed errors naming the argument.
    let err = run_range(&mc, 4..13).unwrap_err();
    assert!(err.to_string().contains("range"), "{err}");
    let mut bad = mc.clone();
    bad.dispersion.rotor_time_constant = Distribution::uniform(0.001, 0.008);
    let err = monte_carlo(&bad).unwrap_err();
    assert!(
        err.to_string()
            .contains("dispersion.rotor_time_constant.low"),
        "{err}"
    );
}
