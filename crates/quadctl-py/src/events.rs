//! Timed events (`quadctl.Event`) and the `events=` argument: the Rust `quadctl_sim::events`,
//! made with one static constructor per kind, validated when made.

use crate::convert::{boolean, real, string, vector};
use crate::errors::{invalid, invalid_type, sim};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString, PyTuple};
use quadctl_sim::events::{AppliedEvent, Event as CoreEvent, EventKind, Events, MAX_EVENTS};

const KINDS: &str = "\"mass_step\", \"thrust_factor_step\", \"external_force\", \"wind_step\"";

/// A timed plant change. Make one with `Event.mass_step(t, factor, scale_inertia=False)`
/// (mass x factor, factor in [0.1, 10]; inertia too if `scale_inertia`),
/// `Event.thrust_factor_step(t, factor)` (rotor thrust factor b x factor, in [0.1, 2]; battery
/// sag < 1), `Event.external_force(force, t=0.0)` (earth-frame force [N] from t on, each
/// component in [-100, 100]) or `Event.wind_step(t, mean)` (mean wind [m/s] from t on, each
/// component in [-50, 50]; needs drag). `t` [s] must be >= 0 (and <= the run's duration). An
/// event acts at the first control tick at or after `t`; factors compound, a force or wind
/// replaces the previous one.
#[pyclass(module = "quadctl._core", frozen, eq, from_py_object)]
#[derive(Clone, PartialEq)]
pub(crate) struct Event {
    pub(crate) inner: CoreEvent,
}

/// `o` unless it is missing or None.
fn given<'a, 'py>(o: Option<&'a Bound<'py, PyAny>>) -> Option<&'a Bound<'py, PyAny>> {
    o.filter(|o| !o.is_none())
}

/// `o`, or an error naming the field `name` a `kind` event needs.
fn need<'a, 'py>(
    o: Option<&'a Bound<'py, PyAny>>,
    name: &str,
    kind: &str,
) -> PyResult<&'a Bound<'py, PyAny>> {
    o.ok_or_else(|| invalid(format!("{name}: required for a {kind} event")))
}

fn made(inner: CoreEvent) -> PyResult<Event> {
    inner.validate().map_err(sim)?;
    Ok(Event { inner })
}

#[pymethods]
impl Event {
    /// The general form (what pickling uses): `kind` one of "mass_step", "thrust_factor_step",
    /// "external_force", "wind_step", and exactly the fields of that kind.
    #[new]
    #[pyo3(signature = (kind, t, factor=None, force=None, mean=None, scale_inertia=None))]
    fn new(
        kind: &Bound<'_, PyAny>,
        t: &Bound<'_, PyAny>,
        factor: Option<&Bound<'_, PyAny>>,
        force: Option<&Bound<'_, PyAny>>,
        mean: Option<&Bound<'_, PyAny>>,
        scale_inertia: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let kind = string(kind, "kind")?;
        let t = real(t, "t")?;
        let (factor, force, mean, scale_inertia) = (
            given(factor),
            given(force),
            given(mean),
            given(scale_inertia),
        );
        let allowed: &[&str] = match kind.as_str() {
            "mass_step" => &["factor", "scale_inertia"],
            "thrust_factor_step" => &["factor"],
            "external_force" => &["force"],
            "wind_step" => &["mean"],
            other => {
                return Err(invalid(format!(
                    "kind: unknown event kind {other:?}; valid: {KINDS}"
                )));
            }
        };
        for (name, value) in [
            ("factor", factor),
            ("force", force),
            ("mean", mean),
            ("scale_inertia", scale_inertia),
        ] {
            if value.is_some() && !allowed.contains(&name) {
                return Err(invalid(format!(
                    "{name}: not a field of a {kind} event (its fields: {})",
                    allowed.join(", ")
                )));
            }
        }
        let k = kind.as_str();
        let kind = match k {
            "mass_step" => EventKind::MassStep {
                factor: real(need(factor, "factor", k)?, "factor")?,
                scale_inertia: match scale_inertia {
                    Some(o) => boolean(o, "scale_inertia")?,
                    None => false,
                },
            },
            "thrust_factor_step" => EventKind::ThrustFactorStep {
                factor: real(need(factor, "factor", k)?, "factor")?,
            },
            "external_force" => EventKind::ExternalForce {
                force: vector::<3>(need(force, "force", k)?, "force")?,
            },
            _ => EventKind::WindStep {
                mean: vector::<3>(need(mean, "mean", k)?, "mean")?,
            },
        };
        made(CoreEvent { t, kind })
    }

    /// At `t` [s] the plant's mass is multiplied by `factor` (in [0.1, 10]); with
    /// `scale_inertia` its inertia too (else a point payload at the centre of mass).
    #[staticmethod]
    #[pyo3(signature = (t, factor, scale_inertia=None), text_signature = "(t, factor, scale_inertia=False)")]
    fn mass_step(
        t: &Bound<'_, PyAny>,
        factor: &Bound<'_, PyAny>,
        scale_inertia: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        made(CoreEvent {
            t: real(t, "t")?,
            kind: EventKind::MassStep {
                factor: real(factor, "factor")?,
                scale_inertia: match given(scale_inertia) {
                    Some(o) => boolean(o, "scale_inertia")?,
                    None => false,
                },
            },
        })
    }

    /// At `t` [s] the rotors' thrust factor b is multiplied by `factor` (in [0.1, 2]). The paper
    /// model, which has no rotors, scales the applied u1, u2, u3 alike.
    #[staticmethod]
    fn thrust_factor_step(t: &Bound<'_, PyAny>, factor: &Bound<'_, PyAny>) -> PyResult<Self> {
        made(CoreEvent::thrust_factor_step(
            real(t, "t")?,
            real(factor, "factor")?,
        ))
    }

    /// From `t` [s] (default 0) on, the constant force `force` [N] (earth frame, z up; each
    /// component in [-100, 100]) acts on the centre of mass.
    #[staticmethod]
    #[pyo3(signature = (force, t=None), text_signature = "(force, t=0.0)")]
    fn external_force(force: &Bound<'_, PyAny>, t: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let t = match t {
            Some(t) => real(t, "t")?,
            None => 0.0,
        };
        made(CoreEvent::external_force(t, vector::<3>(force, "force")?))
    }

    /// At `t` [s] the mean wind becomes `mean` [m/s] (each component in [-50, 50]); needs drag.
    #[staticmethod]
    fn wind_step(t: &Bound<'_, PyAny>, mean: &Bound<'_, PyAny>) -> PyResult<Self> {
        made(CoreEvent::wind_step(
            real(t, "t")?,
            vector::<3>(mean, "mean")?,
        ))
    }

    /// `"mass_step"`, `"thrust_factor_step"`, `"external_force"` or `"wind_step"`.
    #[getter]
    fn kind(&self) -> &'static str {
        self.inner.kind.name()
    }
    /// Time [s].
    #[getter]
    fn t(&self) -> f64 {
        self.inner.t
    }
    /// The factor of a mass or thrust-factor step, else None.
    #[getter]
    fn factor(&self) -> Option<f64> {
        match self.inner.kind {
            EventKind::MassStep { factor, .. } | EventKind::ThrustFactorStep { factor } => {
                Some(factor)
            }
            _ => None,
        }
    }
    /// The force [N] of an external-force event, else None.
    #[getter]
    fn force<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        match self.inner.kind {
            EventKind::ExternalForce { force } => Some(PyArray1::from_slice(py, &force)),
            _ => None,
        }
    }
    /// The mean wind [m/s] of a wind step, else None.
    #[getter]
    fn mean<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        match self.inner.kind {
            EventKind::WindStep { mean } => Some(PyArray1::from_slice(py, &mean)),
            _ => None,
        }
    }
    /// Whether a mass step scales the inertia too (False for the other kinds).
    #[getter]
    fn scale_inertia(&self) -> bool {
        matches!(
            self.inner.kind,
            EventKind::MassStep {
                scale_inertia: true,
                ..
            }
        )
    }
    /// `kind`, `t` and the kind's own fields, as a dict (`Event(**d)` makes it again).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("kind", self.kind())?;
        d.set_item("t", self.inner.t)?;
        match self.inner.kind {
            EventKind::MassStep {
                factor,
                scale_inertia,
            } => {
                d.set_item("factor", factor)?;
                d.set_item("scale_inertia", scale_inertia)?;
            }
            EventKind::ThrustFactorStep { factor } => d.set_item("factor", factor)?,
            EventKind::ExternalForce { force } => {
                d.set_item("force", PyList::new(py, force.iter())?)?
            }
            EventKind::WindStep { mean } => d.set_item("mean", PyList::new(py, mean.iter())?)?,
        }
        Ok(d)
    }
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let e = slf.get();
        let none = || py.None().into_bound(py);
        let scale_inertia = match e.inner.kind {
            EventKind::MassStep { scale_inertia, .. } => {
                pyo3::types::PyBool::new(py, scale_inertia)
                    .to_owned()
                    .into_any()
            }
            _ => none(),
        };
        let args = PyTuple::new(
            py,
            [
                PyString::new(py, e.kind()).into_any(),
                e.inner.t.into_pyobject(py)?.into_any(),
                e.factor().into_pyobject(py)?.into_any(),
                e.force(py).map_or_else(none, Bound::into_any),
                e.mean(py).map_or_else(none, Bound::into_any),
                scale_inertia,
            ],
        )?;
        PyTuple::new(py, [slf.get_type().into_any(), args.into_any()])
    }
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let d = self.to_dict(py)?;
        let mut parts = Vec::new();
        for (k, v) in d.iter().skip(1) {
            parts.push(format!("{}={}", k, v.repr()?));
        }
        Ok(format!("Event.{}({})", self.kind(), parts.join(", ")))
    }
}

/// The `events` argument: a list or tuple of at most 8 `Event`s.
pub(crate) fn events_arg(obj: &Bound<'_, PyAny>) -> PyResult<Events> {
    if obj.is_instance_of::<PyString>() || obj.cast::<Event>().is_ok() {
        return Err(invalid_type(
            "events: expected a list of quadctl.Event (wrap a single event in a list)",
        ));
    }
    let items: Vec<Bound<'_, PyAny>> = obj
        .try_iter()
        .map_err(|_| invalid_type("events: expected a list of quadctl.Event"))?
        .collect::<PyResult<_>>()?;
    if items.len() > MAX_EVENTS {
        return Err(invalid(format!(
            "events: at most {MAX_EVENTS} events, got {}",
            items.len()
        )));
    }
    let mut out = Events::NONE;
    for (i, item) in items.iter().enumerate() {
        let e = item.cast::<Event>().map_err(|_| {
            invalid_type(format!(
                "events[{i}]: expected a quadctl.Event (e.g. Event.mass_step(t=5.0, factor=1.2)), got {}",
                item.get_type()
                    .name()
                    .map(|n| n.to_string())
                    .unwrap_or_default()
            ))
        })?;
        out.push(e.get().inner).map_err(sim)?;
    }
    Ok(out)
}

/// `events` as a list of `Event`s.
pub(crate) fn events_list<'py>(py: Python<'py>, events: &Events) -> PyResult<Bound<'py, PyList>> {
    PyList::new(py, events.as_slice().iter().map(|e| Event { inner: *e }))
}

/// One applied event as a dict: `tick`, `t` (the tick's time [s]), `event`, and the plant after
/// it: `mass_scale`, `inertia_scale`, `thrust_scale`, `external_force` [N], `wind_mean` [m/s].
pub(crate) fn applied_dict<'py>(py: Python<'py>, a: &AppliedEvent) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let fx = &a.effects;
    d.set_item("tick", a.tick)?;
    d.set_item("t", a.t)?;
    d.set_item("event", Event { inner: a.event })?;
    d.set_item("mass_scale", fx.mass_scale)?;
    d.set_item("inertia_scale", fx.inertia_scale)?;
    d.set_item("thrust_scale", fx.thrust_scale)?;
    d.set_item("external_force", PyList::new(py, fx.external_force.iter())?)?;
    d.set_item("wind_mean", PyList::new(py, fx.wind_mean.iter())?)?;
    Ok(d)
}
