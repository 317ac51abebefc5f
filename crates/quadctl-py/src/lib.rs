//! Python bindings of quadctl: the extension module `quadctl._core`.
//!
//! A thin layer over `quadctl-core` and `quadctl-sim`: it converts arguments (numpy in, with
//! messages that name the argument), maps every Rust error variant onto a Python exception
//! class ([`errors`]), and returns trajectories as numpy arrays built in one go. Long runs
//! release the GIL. Nothing here computes what the Rust crates already compute.

#[macro_use]
mod class;
mod care;
mod controller;
mod convert;
mod design;
mod errors;
mod events;
mod external;
mod monte_carlo;
mod plant;
mod reference;
mod sim;
mod vehicle;

use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The extension module.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("MAX_STATES", care::MAX_N)?;
    m.add("MAX_INPUTS", care::MAX_M)?;
    errors::register(m)?;
    let flags = PyDict::new(py);
    for (name, f) in controller::flag_table() {
        flags.set_item(name, f)?;
    }
    m.add("FLAGS", flags)?;
    macro_rules! add {
        (classes $($c:path),+; functions $($f:path),+;) => {
            $(m.add_class::<$c>()?;)+
            $(m.add_function(wrap_pyfunction!($f, m)?)?;)+
        };
    }
    add! {
        classes vehicle::Vehicle, design::Limits, design::IntegralAction, design::Design,
            design::Gains, design::PidGains, design::AttitudeSpec, design::AttitudePidConfig,
            design::PdGains, controller::State, controller::Reference, controller::Command,
            controller::Controller, sim::Wind, sim::SensorNoise, sim::Mismatch, events::Event,
            sim::SimConfig, sim::SimResult, reference::Hover, reference::Lemniscate,
            reference::Waypoints, reference::SampledTrajectory, plant::Wrench, plant::PlantState,
            plant::Plant, monte_carlo::Fixed, monte_carlo::Uniform, monte_carlo::Normal,
            monte_carlo::Dispersion, monte_carlo::MonteCarloConfig, monte_carlo::MonteCarloResult;
        functions care::solve_care, care::lqr, controller::flag_names, sim::simulate,
            sim::compare, sim::_sim_result, sim::reproduce, sim::reproduce_runs,
            sim::metrics_table, monte_carlo::monte_carlo;
    }
    sim::add_constants(m)?;
    monte_carlo::add_constants(m)?;
    Ok(())
}
