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
#![no_std]
#![forbid(unsafe_code)]

pub mod command;
pub mod error;
pub mod mixer;
pub mod pid;
pub mod real;
pub mod reference;
pub mod riccati;
pub mod state;
pub mod vehicle;

pub use command::{Command, Diagnostics, Flags, PositionOutput, Wrench};
pub use error::{DesignError, RiccatiError};
pub use real::Real;
pub use state::{Reference, State};
pub use vehicle::Vehicle;
