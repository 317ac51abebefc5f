#![doc = include_str!("../README.md")]
#![forbid(unsafe_code)]

/// The `no_std` controller: design, laws, PID, mixer, references, baselines.
pub use quadctl_core as control;
