//! A deterministic workload for counting instructions per tick (BENCHMARKS.md): the step
//! scenario for DURATION s into a `NullSink`, with the paper or rigid model, optionally with one
//! mass step at 1 s.
//!
//! ```text
//! cargo build --release -p quadctl-sim --example step_run
//! valgrind --tool=callgrind --callgrind-out-file=/dev/null target/release/examples/step_run 30 paper
//! ```
//!
//! Instructions per tick = (count at 30 s - count at 10 s) / 20 000.

use quadctl_core::LawKind;
use quadctl_sim::{Event, Events, ModelKind, NullSink, Scenario, SimConfig, simulate};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let usage = "usage: step_run DURATION paper|rigid [event]";
    let mut c = SimConfig::paper(Scenario::Step, LawKind::InverseOptimal);
    c.duration = args.get(1).ok_or(usage)?.parse()?;
    c.model = ModelKind::from_name(args.get(2).ok_or(usage)?).ok_or(usage)?;
    if args.get(3).is_some_and(|a| a == "event") {
        c.events = Events::new(&[Event::mass_step(1.0, 1.2)])?;
    }
    let run = simulate(&c, &mut NullSink)?;
    println!("final position {:?}", run.trace.position.last());
    Ok(())
}
