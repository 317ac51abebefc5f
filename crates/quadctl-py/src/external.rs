//! A Python controller in the loop: `simulate(controller=obj)` with any object whose
//! `step(state, reference, dt)` returns a command, run by the Rust `simulate_external` (the
//! built-in loop and plant, the object in place of the built-in controller).
//!
//! Each control tick calls `obj.step(State, Reference, dt)` with the GIL held (the run cannot
//! release it: every tick runs Python). An exception raised by `step` stops the run and is
//! raised again as it is, with a note giving the tick's time; a return value that is not a
//! command, or a command out of range (NaN thrust, negative rotor speed squared), is a
//! `InvalidArgumentTypeError` / `PlantArgumentError`.

use crate::controller::{Reference, State};
use crate::errors::sim;
use crate::plant::command_arg;
use pyo3::prelude::*;
use quadctl_core::{Reference as CoreReference, State as CoreState};
use quadctl_sim::{ControllerRunError, ExternalController, PlantCommand, SimResult, Sink};

/// Whether `obj` is a controller object for [`run`]: not a str, with a callable `step`.
pub(crate) fn is_external(obj: &Bound<'_, PyAny>) -> bool {
    !obj.is_instance_of::<pyo3::types::PyString>()
        && obj.cast::<crate::controller::Controller>().is_err()
        && obj.getattr("step").is_ok_and(|s| s.is_callable())
}

/// The object's bound `step`, called once per tick.
struct PyController<'py> {
    step: Bound<'py, PyAny>,
}

impl ExternalController for PyController<'_> {
    type Error = PyErr;
    fn step(
        &mut self,
        state: &CoreState<f64>,
        reference: &CoreReference<f64>,
        dt: f64,
    ) -> Result<PlantCommand, PyErr> {
        let py = self.step.py();
        let s = Bound::new(py, State { inner: *state })?;
        let r = Bound::new(py, Reference { inner: *reference })?;
        let out = self.step.call1((s, r, dt))?;
        command_arg(&out, "controller.step() return value")
    }
}

/// Runs `config` with `obj` in the loop, into `sink`.
pub(crate) fn run<S: Sink>(
    obj: &Bound<'_, PyAny>,
    config: &quadctl_sim::SimConfig,
    sink: &mut S,
) -> PyResult<SimResult> {
    let py = obj.py();
    let mut ctl = PyController {
        step: obj.getattr("step")?,
    };
    quadctl_sim::simulate_external(config, &mut ctl, sink).map_err(|e| match e {
        ControllerRunError::Sim(e) => sim(e),
        ControllerRunError::Controller { t, error } => {
            let note = format!("raised by controller.step at t = {t} s of the simulation");
            let _ = error.value(py).call_method1("add_note", (note,));
            error
        }
    })
}
