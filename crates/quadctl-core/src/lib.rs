//! # quadctl-core
//!
//! The `no_std`, allocation-free, panic-free inverse optimal position controller of
//! "Inverse Optimal Design for Position Control of a Quadrotor" (the paper), with its offline
//! Riccati design, the attitude PID and mixer of its Section 4, references and baselines.
//!
//! Design is separate from run time: a [`Design`] validates its inputs and solves the Riccati
//! equations once, returning immutable `Copy` [`Gains`]; a [`Controller`] then runs one cascade
//! tick per call with [`Controller::step`], which cannot fail, never allocates and never returns
//! NaN. Everything is generic over [`Real`] (`f32` and `f64`).
//!
//! | module | paper |
//! |---|---|
//! | [`riccati`] | the CAREs (20) and after (41), solved offline |
//! | [`design`] | validated design, `P_z`, `P_p`, Table 1 defaults |
//! | [`position`] | the position laws: [`position::ioc`] altitude (11)-(21), position (30)-(41), reference angles (43)-(44); the LQR and PD baselines of Figures 11-15 |
//! | [`limits`] | actuator limits, invertibility guards, input bounds |
//! | [`guard`] | input screening, thrust and tilt clamps, the Assumption 2 guard |
//! | [`bound`] | the valid range of each design parameter, and its error message |
//! | [`attitude`] | the rotation (2) and rates (3): Euler angles and the tick's trigonometry |
//! | [`pid`] | attitude PID, Section 4.1, Table 1 |
//! | [`airframe`] | rotor geometry, the allocation matrix; (52) is the `+` frame |
//! | [`mixer`] | the allocator: (52) both ways, attitude-first desaturation |
//! | [`reference`] | setpoint, ascending circle (Figures 3-15) |
//! | [`waypoints`], [`lemniscate`], [`sampled`], [`hover_reference`] | references beyond the paper |
//! | [`controller`] | the cascade of Figure 2 |
#![no_std]
#![forbid(unsafe_code)]

pub mod airframe;
pub mod attitude;
pub mod bound;
pub mod chi;
pub mod command;
pub mod controller;
pub mod design;
pub mod error;
pub mod flags;
pub mod guard;
pub mod hover_reference;
pub mod integral;
pub mod lemniscate;
pub mod limits;
pub mod mixer;
pub mod pid;
pub mod position;
pub(crate) mod quintic;
pub mod real;
pub mod reference;
pub mod riccati;
pub mod sampled;
pub mod state;
pub mod trajectory_error;
pub mod trig;
pub mod vehicle;
pub mod waypoints;

pub use airframe::{Airframe, Rotor, Spin};
pub use attitude::{AttitudeTrig, EstimatedState, Measurement};
pub use chi::ErrorState;
pub use command::{Command, Diagnostics, Flags, PositionOutput, Wrench};
pub use controller::Controller;
pub use design::{Design, Gains, IntegralAction};
pub use error::{DesignError, RiccatiError};
pub use hover_reference::Hover;
pub use lemniscate::Lemniscate;
pub use limits::{ActuatorLimits, Guards, InputBounds, Limits};
pub use position::ioc::InverseOptimal;
pub use position::lqr::LqrPosition;
pub use position::pd::{PdGains, PdPosition};
pub use position::{LawKind, PositionController, PositionLaw};
/// The module paths before the laws moved into [`position`] (kept for downstream code).
pub use position::{ioc, lqr as baseline_lqr, pd as baseline_pd};
pub use real::Real;
pub use sampled::Sampled;
pub use state::{Reference, State};
pub use trajectory_error::TrajectoryError;
pub use vehicle::Vehicle;
pub use waypoints::{Waypoint, Waypoints};

#[cfg(test)]
mod test_rng;
#[cfg(test)]
mod test_util;
