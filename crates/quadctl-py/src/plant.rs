//! The simulated plant, open loop (`quadctl.Plant`, the Rust `OpenLoopPlant`): its state
//! (`PlantState`), the commands it takes (`Wrench`, rotor speeds squared, a `Command`) and the
//! argument that reads them ([`command_arg`]), shared with Python controllers in the loop.

use crate::controller::{Command, State};
use crate::convert::{Conv, Obj, Real, V, is_number, real, type_name, vector};
use crate::errors::{invalid, invalid_type, sim};
use crate::sim::{SimConfig, config_of};
use crate::vehicle::Vehicle;
use nalgebra::Vector3;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use quadctl_core::Wrench as CoreWrench;
use quadctl_sim::{
    OpenLoopPlant, PaperState, PlantCommand, PlantState as CoreState, RigidState,
    SimConfig as CoreConfig,
};

frozen_class! {
    /// A wrench command: collective thrust `u1` [N] and torques `(u2, u3, u4)` [N m] (roll,
    /// pitch, yaw), each finite (checked when the plant takes it). Default zero.
    Wrench(CoreWrench<f64>) = CoreWrench::zero(); prefix "wrench.";
    check |_: &CoreWrench<f64>| Ok(());
    fields {
        /// Thrust u1 [N].
        thrust: Real => thrust,
        /// Torques (u2, u3, u4) [N m].
        torque: V<3> => torque,
    }
    extra {}
}

/// A command for the plant, from Python: a `Wrench`; a `(thrust, torque)` pair; a `Command`
/// (from `Controller.step`: its wrench, which the run's allocator turns into the same rotor
/// speeds when the controller's design vehicle is the configuration's); or 4 rotor speeds
/// squared `Omega_i^2` [rad^2/s^2] (an array-like of 4). Values are checked by the plant.
pub(crate) fn command_arg(o: &Bound<'_, PyAny>, name: &str) -> PyResult<PlantCommand> {
    if let Ok(w) = o.cast::<Wrench>() {
        return Ok(PlantCommand::Wrench(w.get().inner));
    }
    if let Ok(c) = o.cast::<Command>() {
        return Ok(PlantCommand::Wrench(c.get().inner.wrench));
    }
    let pair = o.cast::<PyTuple>().map(|t| t.len() == 2).unwrap_or(false)
        || o.cast::<PyList>().map(|l| l.len() == 2).unwrap_or(false);
    if pair {
        let (thrust, torque): (Bound<'_, PyAny>, Bound<'_, PyAny>) = o.extract()?;
        if is_number(&thrust)? {
            let thrust = real(&thrust, &format!("{name} (thrust)"))?;
            let torque = match small_floats::<3>(&torque) {
                Some(t) => t,
                None => vector::<3>(&torque, &format!("{name} (torque)"), false)?,
            };
            return Ok(PlantCommand::Wrench(CoreWrench {
                thrust,
                torque: Vector3::from(torque),
            }));
        }
    }
    if is_number(o)? || o.is_instance_of::<pyo3::types::PyString>() || !o.hasattr("__len__")? {
        return Err(invalid_type(format!(
            "{name}: expected a quadctl.Wrench, a (thrust, torque) pair, a quadctl.Command or \
             4 rotor speeds squared, got {}",
            type_name(o)
        )));
    }
    match small_floats::<4>(o) {
        Some(w) => Ok(PlantCommand::RotorSpeedSquared(w)),
        None => vector::<4>(o, &format!("{name} (rotor speeds squared)"), false)
            .map(PlantCommand::RotorSpeedSquared),
    }
}

/// A tuple or list of `N` Python floats or ints read without numpy (the common return value of
/// a Python controller, once per tick); None for anything else (read by [`vector`]).
fn small_floats<const N: usize>(o: &Bound<'_, PyAny>) -> Option<[f64; N]> {
    let items: Vec<Bound<'_, PyAny>> = match (o.cast::<PyTuple>(), o.cast::<PyList>()) {
        (Ok(t), _) if t.len() == N => t.iter().collect(),
        (_, Ok(l)) if l.len() == N => l.iter().collect(),
        _ => return None,
    };
    let mut out = [0.0; N];
    for (slot, x) in out.iter_mut().zip(&items) {
        let number =
            x.is_instance_of::<pyo3::types::PyFloat>() || x.is_instance_of::<pyo3::types::PyInt>();
        if !number || x.is_instance_of::<pyo3::types::PyBool>() {
            return None;
        }
        *slot = x.extract().ok()?;
    }
    Some(out)
}

frozen_struct! {
    /// The full state of a plant model, as `Plant.step` takes and returns it: position [m],
    /// velocity [m/s] (earth frame, z up), Euler angles `(phi, theta, psi)` [rad], and for the
    /// paper model the Euler-angle rates [rad/s], for the rigid body the body rates `(p, q, r)`
    /// [rad/s] and the rotor speeds [rad/s]. Make one with `Plant.initial_state`,
    /// `PlantState.paper(...)` or `PlantState.rigid(...)`.
    PlantState(CoreState)
}

impl PlantState {
    /// The model's name.
    fn tag(&self) -> &'static str {
        self.inner.model().name()
    }
    /// `(field, value)`: position, velocity, attitude, then the model's own.
    fn fields<'py>(&self, py: Python<'py>) -> PyResult<Vec<(&'static str, Bound<'py, PyAny>)>> {
        let v = |x: &Vector3<f64>| V::<3>::show(py, x);
        let (p, w, a, own) = match &self.inner {
            CoreState::Paper(s) => (
                s.position,
                s.velocity,
                s.attitude,
                vec![("attitude_rate", v(&s.attitude_rate)?)],
            ),
            CoreState::Rigid(s) => (
                s.position,
                s.velocity,
                s.attitude,
                vec![
                    ("body_rate", v(&s.body_rate)?),
                    ("rotor_speed", V::<4>::show(py, &s.rotor_speed)?),
                ],
            ),
        };
        let shared = [
            ("position", v(&p)?),
            ("velocity", v(&w)?),
            ("attitude", v(&a)?),
        ];
        Ok(shared.into_iter().chain(own).collect())
    }
}

variant_getters! {
    PlantState,
    /// `"paper"` or `"rigid"`.
    model {
        /// Position [m].
        position,
        /// Velocity [m/s].
        velocity,
        /// Euler angles `(phi, theta, psi)` [rad].
        attitude,
        /// Euler-angle rates [rad/s] (paper model; None for the rigid body: see `Plant.observe`).
        attitude_rate,
        /// Body rates `(p, q, r)` [rad/s] (rigid body; None for the paper model).
        body_rate,
        /// Rotor speeds `Omega_i` [rad/s] (rigid body; None for the paper model).
        rotor_speed,
    }
    extra {
        /// A paper-model state (all finite).
        #[staticmethod]
        fn paper(
            position: &Bound<'_, PyAny>,
            velocity: &Bound<'_, PyAny>,
            attitude: &Bound<'_, PyAny>,
            attitude_rate: &Bound<'_, PyAny>,
        ) -> PyResult<Self> {
            Ok(Self {
                inner: CoreState::Paper(PaperState {
                    position: V::<3>::load(position, "position")?,
                    velocity: V::<3>::load(velocity, "velocity")?,
                    attitude: V::<3>::load(attitude, "attitude")?,
                    attitude_rate: V::<3>::load(attitude_rate, "attitude_rate")?,
                }),
            })
        }
        /// A rigid-body state (all finite; rotor speeds in [0, max_rotor_speed] are the plant's
        /// range).
        #[staticmethod]
        fn rigid(
            position: &Bound<'_, PyAny>,
            velocity: &Bound<'_, PyAny>,
            attitude: &Bound<'_, PyAny>,
            body_rate: &Bound<'_, PyAny>,
            rotor_speed: &Bound<'_, PyAny>,
        ) -> PyResult<Self> {
            Ok(Self {
                inner: CoreState::Rigid(RigidState {
                    position: V::<3>::load(position, "position")?,
                    velocity: V::<3>::load(velocity, "velocity")?,
                    attitude: V::<3>::load(attitude, "attitude")?,
                    body_rate: V::<3>::load(body_rate, "body_rate")?,
                    rotor_speed: V::<4>::load(rotor_speed, "rotor_speed")?,
                }),
            })
        }
    }
}

fn plant_state(o: &Bound<'_, PyAny>) -> PyResult<CoreState> {
    o.cast::<PlantState>().map(|s| s.get().inner).map_err(|_| {
        invalid_type(format!(
            "state: expected a quadctl.PlantState (from Plant.initial_state or Plant.step), got {}",
            type_name(o)
        ))
    })
}

/// The simulated plant, open loop: built from a `SimConfig` exactly as a run builds it (model,
/// vehicle after `mismatch`, rotor lag, drag, integrator and dt, events, wind with its gusts,
/// sensor noise, each random stream seeded as in the run), for your own controller or a
/// cross-check. Fed the commands a `simulate` run applied it reproduces the run's states bit
/// for bit.
///
/// `Plant(config)` takes a `SimConfig`; `Plant(**fields)` the `SimConfig` fields (`model=`,
/// `rotor_time_constant=`, `dt=`, `control_period=`, `drag=`, `wind=`, `noise=`,
/// `mismatch=`, `events=`, `seed=`, `initial_state=`, ...) and `vehicle=` (a `Vehicle`: the
/// design becomes `Design.for_vehicle(vehicle)`; the plant simulates the design's vehicle,
/// whose allocator turns a wrench into rotor speeds). The law, the attitude PID and the design's weights are not used.
///
/// Its clock counts control periods: `step(state, command, dt)` holds `command` for `dt`, a
/// positive multiple of `control_period`; each period begins as a run's tick does (gusts
/// advance, events due then act).
#[pyclass(module = "quadctl._core")]
pub(crate) struct Plant {
    inner: OpenLoopPlant,
    config: CoreConfig,
}

#[pymethods]
impl Plant {
    #[new]
    #[pyo3(signature = (config=None, vehicle=None, **fields))]
    fn new(
        py: Python<'_>,
        config: Option<&Bound<'_, PyAny>>,
        vehicle: Option<&Bound<'_, PyAny>>,
        fields: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        if let Some(c) = config
            && c.cast::<SimConfig>().is_err()
        {
            return Err(invalid_type(format!(
                "config: expected a quadctl.SimConfig (or give its fields as keywords), got {}",
                type_name(c)
            )));
        }
        let mut c = config_of(py, "Plant", config, None, fields)?;
        if let Some(v) = vehicle.filter(|v| !v.is_none()) {
            if config.is_some() || fields.is_some_and(|f| f.contains("design").unwrap_or(false)) {
                return Err(invalid(
                    "vehicle: give the vehicle in the design (design=Design(vehicle=...)) or \
                     as vehicle=, not both",
                ));
            }
            let v = Obj::<Vehicle>::load(v, "vehicle")?;
            c.design = quadctl_core::Design::for_vehicle(&v).map_err(crate::errors::design)?;
        }
        let inner = OpenLoopPlant::new(&c).map_err(sim)?;
        Ok(Self { inner, config: c })
    }
    /// The configuration the plant was built from.
    #[getter]
    fn config(&self) -> SimConfig {
        SimConfig {
            inner: self.config.clone(),
        }
    }
    /// `"paper"` or `"rigid"`.
    #[getter]
    fn model(&self) -> &'static str {
        self.inner.model().name()
    }
    /// The control period T_c [s], the unit of `step`'s `dt`.
    #[getter]
    fn control_period(&self) -> f64 {
        self.inner.control_period()
    }
    /// The plant's clock [s]: T_c times the control periods stepped so far.
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }
    /// The plant state for `state` (a `State`; checked as `initial_state=` is; the rigid
    /// body's rotors at hover speed), or with None the configuration's initial state, as a
    /// run starts.
    #[pyo3(signature = (state=None))]
    fn initial_state(&self, state: Option<&Bound<'_, PyAny>>) -> PyResult<PlantState> {
        let inner = match state.filter(|s| !s.is_none()) {
            None => self.inner.start(),
            Some(s) => {
                let s = Obj::<State>::load(s, "state")?;
                self.inner.initial_state(&s).map_err(sim)?
            }
        };
        Ok(PlantState { inner })
    }
    /// Holds `command` over `dt` [s] (a positive multiple of `control_period`) from the
    /// plant's clock and returns the state reached. `command`: a `Wrench`, a `(thrust,
    /// torque)` pair, a `Command`, or 4 rotor speeds squared [rad^2/s^2] (the rigid body's
    /// rotors track `sqrt` of them within their speed range; the paper model applies the
    /// wrench they give). Errors (`PlantArgumentError`) name `dt`, `command.thrust`,
    /// `command.rotor_speed_sq[i]`, `state.position`, ...; a state of the other model is one
    /// too; `DivergedError` if the state becomes non-finite.
    fn step(
        &mut self,
        state: &Bound<'_, PyAny>,
        command: &Bound<'_, PyAny>,
        dt: &Bound<'_, PyAny>,
    ) -> PyResult<PlantState> {
        let x = plant_state(state)?;
        let u = command_arg(command, "command")?;
        let dt = real(dt, "dt")?;
        let inner = self.inner.step(&x, &u, dt).map_err(sim)?;
        Ok(PlantState { inner })
    }
    /// The true state as a controller sees it (a `State`: Euler angles and Euler-angle rates).
    fn observe(&self, state: &Bound<'_, PyAny>) -> PyResult<State> {
        let inner = self.inner.observe(&plant_state(state)?).map_err(sim)?;
        Ok(State { inner })
    }
    /// `observe` plus one draw of the configuration's sensor noise from the run's noise
    /// stream: call it once per control period, before `step`, as a run measures once per
    /// tick.
    fn measure(&mut self, state: &Bound<'_, PyAny>) -> PyResult<State> {
        let inner = self.inner.measure(&plant_state(state)?).map_err(sim)?;
        Ok(State { inner })
    }
    /// The rotor speeds [rad/s] at `state` under `command`: the rigid body's own, or (the
    /// paper model has none) those the allocator gives for the command, (4,).
    fn rotor_speed<'py>(
        &self,
        py: Python<'py>,
        state: &Bound<'_, PyAny>,
        command: &Bound<'_, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let x = plant_state(state)?;
        let u = command_arg(command, "command")?;
        let w = self.inner.rotor_speed(&x, &u).map_err(sim)?;
        Ok(numpy::PyArray1::from_slice(py, &w).into_any())
    }
    fn __repr__(&self) -> String {
        format!(
            "Plant(model={:?}, control_period={}, time={})",
            self.model(),
            self.inner.control_period(),
            self.inner.time()
        )
    }
}
