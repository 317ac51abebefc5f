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
//! | [`ioc`] | altitude (11)-(21), position (30)-(41), reference angles (43)-(44) |
//! | [`pid`] | attitude PID, Section 4.1, Table 1 |
//! | [`airframe`] | rotor geometry, the allocation matrix; (52) is the `+` frame |
//! | [`mixer`] | the allocator: (52) both ways, attitude-first desaturation |
//! | [`reference`] | setpoint, ascending circle (Figures 3-15) |
//! | [`waypoints`], [`lemniscate`], [`sampled`], [`hover_reference`] | references beyond the paper |
//! | [`baseline_lqr`], [`baseline_pd`] | the comparison of Figures 11-15 |
//! | [`controller`] | the cascade of Figure 2 |
#![no_std]
#![forbid(unsafe_code)]

pub mod airframe;
pub mod baseline_lqr;
pub mod baseline_pd;
pub mod chi;
pub mod command;
pub mod controller;
pub mod design;
pub mod error;
pub mod guard;
pub(crate) mod hover;
pub mod hover_reference;
pub mod integral;
pub mod ioc;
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
pub use baseline_lqr::LqrPosition;
pub use baseline_pd::{PdGains, PdPosition};
pub use chi::ErrorState;
pub use command::{Command, Diagnostics, Flags, PositionOutput, Wrench};
pub use controller::Controller;
pub use design::{Design, Gains, IntegralAction};
pub use error::{DesignError, RiccatiError};
pub use hover_reference::Hover;
pub use ioc::InverseOptimal;
pub use lemniscate::Lemniscate;
pub use limits::Limits;
pub use position::{LawKind, PositionController, PositionLaw};
pub use real::Real;
pub use sampled::Sampled;
pub use state::{Reference, State};
pub use trajectory_error::TrajectoryError;
pub use vehicle::Vehicle;
pub use waypoints::{Waypoint, Waypoints};

#[cfg(test)]
mod test_util;
