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
mod mc_wire;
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
    m.add_function(wrap_pyfunction!(care::solve_care, m)?)?;
    m.add_function(wrap_pyfunction!(care::lqr, m)?)?;
    m.add_function(wrap_pyfunction!(controller::flag_names, m)?)?;
    m.add_class::<vehicle::Vehicle>()?;
    m.add_class::<design::Limits>()?;
    m.add_class::<design::IntegralAction>()?;
    m.add_class::<design::Design>()?;
    m.add_class::<design::Gains>()?;
    m.add_class::<design::PidGains>()?;
    m.add_class::<design::AttitudeSpec>()?;
    m.add_class::<design::AttitudePidConfig>()?;
    m.add_class::<design::PdGains>()?;
    m.add_class::<controller::State>()?;
    m.add_class::<controller::Reference>()?;
    m.add_class::<controller::Command>()?;
    m.add_class::<controller::Controller>()?;
    m.add_class::<sim::Wind>()?;
    m.add_class::<sim::SensorNoise>()?;
    m.add_class::<sim::Mismatch>()?;
    m.add_class::<events::Event>()?;
    m.add_class::<sim::SimConfig>()?;
    m.add_class::<sim::SimResult>()?;
    m.add_function(wrap_pyfunction!(sim::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(sim::compare, m)?)?;
    m.add_function(wrap_pyfunction!(sim::_sim_result, m)?)?;
    m.add_function(wrap_pyfunction!(sim::reproduce, m)?)?;
    m.add_function(wrap_pyfunction!(sim::reproduce_runs, m)?)?;
    m.add_function(wrap_pyfunction!(sim::metrics_table, m)?)?;
    // Issue 11 (py11a): references, the open-loop plant.
    m.add_class::<reference::Hover>()?;
    m.add_class::<reference::Lemniscate>()?;
    m.add_class::<reference::Waypoints>()?;
    m.add_class::<reference::SampledTrajectory>()?;
    m.add_class::<plant::Wrench>()?;
    m.add_class::<plant::PlantState>()?;
    m.add_class::<plant::Plant>()?;
    sim::add_constants(m)?;
    m.add_class::<monte_carlo::Fixed>()?;
    m.add_class::<monte_carlo::Uniform>()?;
    m.add_class::<monte_carlo::Normal>()?;
    m.add_class::<monte_carlo::Dispersion>()?;
    m.add_class::<monte_carlo::MonteCarloConfig>()?;
    m.add_class::<monte_carlo::MonteCarloResult>()?;
    m.add_function(wrap_pyfunction!(monte_carlo::monte_carlo, m)?)?;
    monte_carlo::add_constants(m)?;
    Ok(())
}
