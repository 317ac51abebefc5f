#![doc = include_str!("../README.md")]
#![forbid(unsafe_code)]

/// The `no_std` controller: design, laws, PID, mixer, references, baselines.
pub use quadctl_core as control;
/// The simulator: plants, scenarios, metrics, Monte Carlo, MCAP.
pub use quadctl_sim as sim;

pub mod interrupt;
pub mod progress;
pub mod report;
pub mod trace_csv;
