//! Timed events (`quadctl.Event`, the Rust `quadctl_sim::events`), made with one static
//! constructor per kind and validated when made, and the `events=` argument.

use crate::convert::{Bool, Conv, Real, V, real, string, type_name, unknown};
use crate::errors::{invalid, invalid_type, sim};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyFloat, PyList, PyString, PyTuple};
use quadctl_sim::events::{
    AppliedEvent, Event as CoreEvent, EventFields, EventKind, Events, MAX_EVENTS,
};

frozen_struct! {
    /// A timed plant change. Make one with `Event.mass_step(t, factor, scale_inertia=False)`
    /// (mass x factor, factor in [0.1, 10]; inertia too if `scale_inertia`),
    /// `Event.thrust_factor_step(t, factor)` (rotor thrust factor b x factor, in [0.1, 2]; battery
    /// sag < 1), `Event.external_force(force, t=0.0)` (earth-frame force [N] from t on, each
    /// component in [-100, 100]) or `Event.wind_step(t, mean)` (mean wind [m/s] from t on, each
    /// component in [-50, 50]; needs drag). `t` [s] must be >= 0 (and <= the run's duration). An
    /// event acts at the first control tick at or after `t`; factors compound, a force or wind
    /// replaces the previous one.
    Event(CoreEvent)
}

/// `(field, value)` of each of `factor`, `force`, `mean`, `scale_inertia`, None if absent.
type Own<'py> = [(&'static str, Option<Bound<'py, PyAny>>); 4];

impl Event {
    /// `(field, value)` of the kind's own fields (the Rust `EventKind::fields`), in constructor
    /// order, None where the kind has no such field.
    fn own<'py>(&self, py: Python<'py>) -> PyResult<Own<'py>> {
        let EventFields {
            factor,
            force,
            mean,
            scale_inertia,
        } = self.inner.kind.fields();
        let real = factor.map(|f| Real::show(py, &f)).transpose()?;
        let v3 = |v: Option<[f64; 3]>| v.map(|v| V::<3>::show(py, &v)).transpose();
        let flag = scale_inertia.map(|b| Bool::show(py, &b)).transpose()?;
        Ok([
            ("factor", real),
            ("force", v3(force)?),
            ("mean", v3(mean)?),
            ("scale_inertia", flag),
        ])
    }
    /// `t`, then `(field, value)` of the fields the kind has.
    fn fields<'py>(&self, py: Python<'py>) -> PyResult<Vec<(&'static str, Bound<'py, PyAny>)>> {
        let t = ("t", Real::show(py, &self.inner.t)?);
        let own = self.own(py)?.into_iter().filter_map(|(k, v)| Some((k, v?)));
        Ok(std::iter::once(t).chain(own).collect())
    }
    /// The kind's name.
    fn tag(&self) -> &'static str {
        self.inner.kind.name()
    }
    /// An event of kind `k` at `t` with `[factor, force, mean, scale_inertia]` (those given).
    fn make<'py>(
        k: &str,
        t: &Bound<'py, PyAny>,
        [factor, force, mean, scale_inertia]: [Option<&Bound<'py, PyAny>>; 4],
    ) -> PyResult<Self> {
        let t = real(t, "t")?;
        if !EventKind::NAMES.contains(&k) {
            return Err(unknown("kind", "event kind", k, &EventKind::NAMES, ""));
        }
        let fields = EventFields {
            factor: factor.map(|o| real(o, "factor")).transpose()?,
            force: force.map(|o| V::<3>::load(o, "force")).transpose()?,
            mean: mean.map(|o| V::<3>::load(o, "mean")).transpose()?,
            scale_inertia: scale_inertia
                .map(|o| Bool::load(o, "scale_inertia"))
                .transpose()?,
        };
        let kind = EventKind::from_fields(k, fields).map_err(|e| invalid(e.to_string()))?;
        let inner = CoreEvent { t, kind };
        inner.validate().map_err(sim)?;
        Ok(Self { inner })
    }
}

variant_getters! {
    Event,
    /// `"mass_step"`, `"thrust_factor_step"`, `"external_force"` or `"wind_step"`.
    kind {
        /// The factor of a mass or thrust-factor step, else None.
        factor,
        /// The force [N] of an external-force event, else None.
        force,
        /// The mean wind [m/s] of a wind step, else None.
        mean,
    }
    extra {
    /// The general form (what pickling uses): `kind` one of "mass_step", "thrust_factor_step",
    /// "external_force", "wind_step", and exactly the fields of that kind.
    #[new]
    #[pyo3(signature = (kind, t, factor=None, force=None, mean=None, scale_inertia=None))]
    fn new<'py>(
        kind: &Bound<'py, PyAny>,
        t: &Bound<'py, PyAny>,
        factor: Option<&Bound<'py, PyAny>>,
        force: Option<&Bound<'py, PyAny>>,
        mean: Option<&Bound<'py, PyAny>>,
        scale_inertia: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Self> {
        let k = string(kind, "kind")?;
        Self::make(&k, t, [factor, force, mean, scale_inertia])
    }

    /// At `t` [s] the plant's mass is multiplied by `factor` (in [0.1, 10]); with
    /// `scale_inertia` its inertia too (else a point payload at the centre of mass).
    #[staticmethod]
    #[pyo3(signature = (t, factor, scale_inertia=None), text_signature = "(t, factor, scale_inertia=False)")]
    fn mass_step<'py>(
        t: &Bound<'py, PyAny>,
        factor: &Bound<'py, PyAny>,
        scale_inertia: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Self> {
        Self::make("mass_step", t, [Some(factor), None, None, scale_inertia])
    }

    /// At `t` [s] the rotors' thrust factor b is multiplied by `factor` (in [0.1, 2]). The
    /// paper model, which has no rotors, scales the applied u1, u2, u3 alike.
    #[staticmethod]
    fn thrust_factor_step<'py>(
        t: &Bound<'py, PyAny>,
        factor: &Bound<'py, PyAny>,
    ) -> PyResult<Self> {
        Self::make("thrust_factor_step", t, [Some(factor), None, None, None])
    }

    /// From `t` [s] (default 0) on, the constant force `force` [N] (earth frame, z up; each
    /// component in [-100, 100]) acts on the centre of mass.
    #[staticmethod]
    #[pyo3(signature = (force, t=None), text_signature = "(force, t=0.0)")]
    fn external_force<'py>(
        force: &Bound<'py, PyAny>,
        t: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Self> {
        let zero = PyFloat::new(force.py(), 0.0).into_any();
        let t = t.unwrap_or(&zero);
        Self::make("external_force", t, [None, Some(force), None, None])
    }

    /// At `t` [s] the mean wind becomes `mean` [m/s] (each component in [-50, 50]); needs drag.
    #[staticmethod]
    fn wind_step<'py>(t: &Bound<'py, PyAny>, mean: &Bound<'py, PyAny>) -> PyResult<Self> {
        Self::make("wind_step", t, [None, None, Some(mean), None])
    }

    /// Time [s].
    #[getter]
    fn t(&self) -> f64 {
        self.inner.t
    }
    /// Whether a mass step scales the inertia too (False for the other kinds).
    #[getter]
    fn scale_inertia(&self) -> bool {
        self.inner.kind.fields().scale_inertia == Some(true)
    }
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let (py, e) = (slf.py(), slf.get());
        let head = [
            PyString::new(py, e.tag()).into_any(),
            Real::show(py, &e.inner.t)?,
        ];
        let none = || py.None().into_bound(py);
        let own = e.own(py)?.into_iter().map(|(_, v)| v.unwrap_or_else(none));
        let args: Vec<_> = head.into_iter().chain(own).collect();
        (slf.get_type(), PyTuple::new(py, args)?).into_pyobject(py)
    }
    }
}

/// The `events` argument: a list or tuple of at most 8 `Event`s.
pub(crate) struct EventList;
impl Conv<Events> for EventList {
    fn load(obj: &Bound<'_, PyAny>, _: &str) -> PyResult<Events> {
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
            let n = items.len();
            return Err(invalid(format!(
                "events: at most {MAX_EVENTS} events, got {n}"
            )));
        }
        let mut out = Events::NONE;
        for (i, item) in items.iter().enumerate() {
            let e = item.cast::<Event>().map_err(|_| {
                invalid_type(format!(
                    "events[{i}]: expected a quadctl.Event (e.g. Event.mass_step(t=5.0, factor=1.2)), got {}",
                    type_name(item)
                ))
            })?;
            out.push(e.get().inner).map_err(sim)?;
        }
        Ok(out)
    }
    fn show<'py>(py: Python<'py>, events: &Events) -> PyResult<Bound<'py, PyAny>> {
        let items = events.as_slice().iter().map(|e| Event { inner: *e });
        Ok(PyList::new(py, items)?.into_any())
    }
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
    d.set_item("external_force", fx.external_force)?;
    d.set_item("wind_mean", fx.wind_mean)?;
    Ok(d)
}
