//! # quadctl-sim
//!
//! The simulator of quadctl: plant models, integrators, the paper's scenarios, metrics,
//! logging sinks and parallel batch runs, around the `no_std` controller of `quadctl-core`.
//!
//! | module | what |
//! |---|---|
//! | [`paper_model`] | the paper's Section 4.1 model (5) + `phi'' = u2/Ixx`, ..., the default |
//! | [`rigid_body`] | Newton-Euler (4), Euler's equations with gyroscopic terms, (1)-(3), rotor lag, (52) |
//! | [`integrator`] | the model/integrator split: [`Rk4`] (default), [`Euler`], public `step(dt)` |
//! | [`disturbance`] | drag, wind (mean + Ornstein-Uhlenbeck gusts), sensor noise, mismatch |
//! | [`events`] | timed plant changes: mass step, thrust-factor step, external force, wind step |
//! | [`config`] | [`Scenario`] (step, circle, figure8, mission), [`SimConfig`] with `validate` |
//! | [`flight_reference`] | [`FlightReference`]: the scenario's path, hover, lemniscate, waypoints, samples |
//! | [`waypoint_list`], [`sampled_trajectory`] | a user's waypoints (any number) and sampled arrays, owned |
//! | [`runner`] | the closed loop: [`simulate`], [`compare`], [`simulate_external`] (a foreign controller) |
//! | [`plant_rig`], [`open_loop`] | the plant as a run drives it; [`OpenLoopPlant`]`::step` from outside |
//! | [`plant_command`] | [`PlantCommand`]: rotor speeds squared or a wrench |
//! | [`trace`], [`metrics`] | struct-of-arrays [`Trace`], [`Metrics`] with precise definitions |
//! | [`mod@monte_carlo`] | [`monte_carlo()`] over mismatch, wind and noise, thread-count independent; [`run_range`] chunks |
//! | [`dispersion`], [`mc_table`] | [`Distribution`]s of the dispersed quantities; [`McTable`], per-run columns |
//! | [`sink`], [`mod@mcap`] | the injected logging sink, the MCAP file sink for Foxglove ([`McapSink`]) |
//! | [`rng`] | the seeded, platform-independent PRNG |
//! | [`report`] | the runs of `reproduce` and the metrics table of the CLI and Python |
//!
//! ```
//! use quadctl_core::LawKind;
//! use quadctl_sim::{NullSink, Scenario, SimConfig, simulate};
//! let run = simulate(&SimConfig::paper(Scenario::Step, LawKind::InverseOptimal), &mut NullSink)?;
//! assert!(run.metrics.final_error < 0.01); // (1, 1, 1) reached within 1 cm by t = 10 s
//! # Ok::<(), quadctl_sim::SimError>(())
//! ```
#![forbid(unsafe_code)]

pub mod config;
pub mod dispersion;
pub mod disturbance;
pub mod error;
pub mod events;
pub mod flight_reference;
pub mod frame_preset;
pub mod integrator;
pub mod kind;
pub mod mc_table;
pub mod mc_wire;
pub mod mcap;
pub mod metrics;
pub mod monte_carlo;
pub mod open_loop;
pub mod paper_model;
pub mod plant;
pub mod plant_command;
pub mod plant_rig;
pub mod report;
pub mod rigid_body;
pub mod rng;
pub mod runner;
pub mod sampled_trajectory;
pub mod sink;
pub mod trace;
pub mod waypoint_list;

/// The MCAP sink's module under its former name.
pub use self::mcap as mcap_sink;
pub use self::mcap::McapSink;
pub use config::{ModelKind, Scenario, SimConfig, check_initial_state};
pub use dispersion::{Dispersion, Distribution};
pub use disturbance::{Mismatch, Options, SensorNoise, Wind};
pub use error::{Quantity, SimError};
pub use events::{AppliedEvent, Event, EventEffects, EventKind, EventedPlant, Events};
pub use flight_reference::{ActiveReference, FlightReference};
pub use integrator::{Dynamics, Euler, Integrator, IntegratorKind, Rk4, StateVector};
pub use kind::Kind;
pub use mc_table::McTable;
pub use metrics::{Metrics, Percentiles};
pub use monte_carlo::{
    ControlLoss, McConfig, McOutcome, McRun, McSummary, Within, monte_carlo, run_range,
};
pub use open_loop::{OpenLoopPlant, PlantState};
pub use paper_model::{PaperModel, PaperState};
pub use plant::{Plant, PlantInput, PlantParams};
pub use plant_command::PlantCommand;
pub use rigid_body::{RigidBody, RigidState};
pub use runner::{
    ControllerRunError, ExternalController, SimResult, compare, run_controller, simulate,
    simulate_external,
};
pub use sampled_trajectory::SampledTrajectory;
pub use sink::{LogError, NullSink, RunInfo, Sink, TickRecord};
pub use trace::{COLUMNS as TRACE_COLUMNS, Column, ColumnData, Trace};
pub use waypoint_list::WaypointList;
