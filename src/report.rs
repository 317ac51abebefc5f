//! The metrics table the CLI prints and `reproduce` saves: [`quadctl_sim::report`], which the
//! Python package shares.

pub use quadctl_sim::report::*;
