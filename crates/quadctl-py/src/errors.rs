//! The exception hierarchy of `quadctl`, one table ([`exceptions!`]): each class with its bases,
//! its doc and the Rust error variants it stands for. Variant fields become attributes; a
//! wrapped error becomes `__cause__`. `SimError::Log` is raised as its `LogError` subclass.
//!
//! Python cannot express multiple inheritance through `create_exception!`, so the classes are
//! made with `type(name, bases, namespace)` once, in table order (bases first).

use pyo3::exceptions::{PyException, PyOSError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};
use quadctl_core::{DesignError, RiccatiError};
use quadctl_sim::{LogError, SimError};

/// A base of an exception class: a builtin, or an earlier class of the table.
#[derive(Clone, Copy)]
enum Base {
    Builtin(fn(Python<'_>) -> Bound<'_, PyType>),
    Exc(Exc),
}
use Base::Builtin as B;
use Base::Exc as Q;

macro_rules! exceptions {
    ($($name:ident [$($base:expr),+] $doc:literal $(<= $pat:pat)?,)+) => {
        /// Every exception class of the package, bases first.
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        #[allow(clippy::enum_variant_names)]
        pub(crate) enum Exc { $($name,)+ }

        const TABLE: &[(Exc, &str, &[Base], &str)] =
            &[$((Exc::$name, stringify!($name), &[$($base),+], $doc),)+];

        /// The class of a Rust error variant.
        fn class_of(e: &Error<'_>) -> Exc {
            match e {
                $($($pat => Exc::$name,)?)+
            }
        }
    };
}

/// Every Rust error that reaches Python.
enum Error<'a> {
    Riccati(&'a RiccatiError),
    Design(&'a DesignError),
    Sim(&'a SimError),
    Log(&'a LogError),
}

/// The builtin exception class `T`, as a [`Base`].
fn builtin<T: pyo3::PyTypeInfo>(py: Python<'_>) -> Bound<'_, PyType> {
    py.get_type::<T>()
}
const EXCEPTION: Base = B(builtin::<PyException>);
const VALUE: Base = B(builtin::<PyValueError>);
const TYPE: Base = B(builtin::<PyTypeError>);
const OS: Base = B(builtin::<PyOSError>);

use DesignError as DE;
use LogError as LE;
use RiccatiError as RE;
use SimError as SE;

exceptions! {
    QuadctlError [EXCEPTION] "Base class of every error raised by quadctl.",
    InvalidArgumentError [Q(Exc::QuadctlError), VALUE]
        "An argument has a bad value, shape or name; the message names the argument and what is valid.",
    InvalidArgumentTypeError [Q(Exc::QuadctlError), TYPE]
        "An argument has the wrong type or dtype; the message names the argument and what is valid.",
    RiccatiError [Q(Exc::QuadctlError)]
        "The continuous algebraic Riccati equation has no stabilizing solution the solver can return.",
    NonFiniteError [Q(Exc::RiccatiError), VALUE] "An entry of A, B, Q or R is NaN or infinite."
        <= Error::Riccati(RE::NonFinite),
    QNotSymmetricError [Q(Exc::RiccatiError), VALUE] "Q is not symmetric."
        <= Error::Riccati(RE::QNotSymmetric),
    QNotPositiveSemidefiniteError [Q(Exc::RiccatiError), VALUE] "Q is not positive semidefinite."
        <= Error::Riccati(RE::QNotPositiveSemidefinite),
    RNotPositiveDefiniteError [Q(Exc::RiccatiError), VALUE] "R is not symmetric positive definite."
        <= Error::Riccati(RE::RNotPositiveDefinite),
    UnstabilizableError [Q(Exc::RiccatiError)]
        "(A, B) is not stabilizable: an unstable mode cannot be moved by the input."
        <= Error::Riccati(RE::Unstabilizable),
    UndetectableError [Q(Exc::RiccatiError)]
        "(A, Q) is not detectable: an unstable mode is invisible in the cost."
        <= Error::Riccati(RE::Undetectable),
    NoConvergenceError [Q(Exc::RiccatiError)]
        "The Riccati iteration did not converge (ill-conditioned, or Hamiltonian eigenvalues near the imaginary axis)."
        <= Error::Riccati(RE::NoConvergence),
    NotStabilizingError [Q(Exc::RiccatiError)]
        "The iteration converged but A - B K is not Hurwitz, or P is not finite symmetric positive semidefinite."
        <= Error::Riccati(RE::NotStabilizing),
    DesignError [Q(Exc::QuadctlError), VALUE] "A controller design was rejected.",
    InvalidParameterError [Q(Exc::DesignError)]
        "A design parameter is outside its valid range (attributes: name, value, valid)."
        <= Error::Design(DE::InvalidParameter { .. }),
    InvalidWeightError [Q(Exc::DesignError)]
        "A weight matrix is not what the design needs (attributes: name, valid)."
        <= Error::Design(DE::InvalidWeight { .. }),
    InfeasibleError [Q(Exc::DesignError)]
        "The vehicle cannot fly the design: a derived quantity misses its bound (attributes: quantity, value, bound, relation)."
        <= Error::Design(DE::Infeasible { .. }),
    DesignRiccatiError [Q(Exc::DesignError)]
        "A Riccati equation of the design has no stabilizing solution (attribute: equation; __cause__ is the RiccatiError)."
        <= Error::Design(DE::Riccati { .. }),
    SimError [Q(Exc::QuadctlError)] "A simulation could not be configured or run.",
    InvalidConfigError [Q(Exc::SimError), VALUE]
        "A simulation configuration field is outside its valid range (attributes: field, value, valid)."
        <= Error::Sim(SE::InvalidConfig { .. }),
    SimDesignError [Q(Exc::SimError), VALUE]
        "The controller could not be designed from the configuration (__cause__ is the DesignError)."
        <= Error::Sim(SE::Design(_)),
    InvalidReferenceError [Q(Exc::InvalidArgumentError), Q(Exc::InvalidConfigError)]
        "A reference (waypoints, sampled arrays, hover, lemniscate) is invalid; the message names the argument, the entry and what is valid."
        <= Error::Sim(SE::Trajectory(_) | SE::Reference(_)),
    PlantArgumentError [Q(Exc::InvalidArgumentError), Q(Exc::InvalidConfigError)]
        "An argument of a Plant call (state, command, dt) or a command a Python controller returned is outside its range (attributes: field, value, valid), or a state of the other plant model."
        <= Error::Sim(SE::InvalidArgument { .. } | SE::WrongStateKind { .. }),
    DivergedError [Q(Exc::SimError)]
        "The plant state became NaN or infinite: the run stopped (attributes: t, quantity)."
        <= Error::Sim(SE::NonFinite { .. }),
    LogError [Q(Exc::QuadctlError)] "Writing a log (MCAP file) failed." <= Error::Sim(SE::Log(_)),
    LogIoError [Q(Exc::LogError), OS] "Writing or flushing the log file failed."
        <= Error::Log(LE::Io(_)),
    McapError [Q(Exc::LogError)] "The MCAP writer failed." <= Error::Log(LE::Mcap(_)),
    LogSerializationError [Q(Exc::LogError)] "A log message or schema could not be serialized."
        <= Error::Log(LE::Json(_)),
    LogStateError [Q(Exc::LogError)]
        "The log sink was used out of order (record before begin, begin twice, use after finish)."
        <= Error::Log(LE::NotStarted | LE::AlreadyStarted | LE::Finished),
    LogTimeError [Q(Exc::LogError)]
        "A tick time cannot be a log time (not finite, negative, too large, or going backwards)."
        <= Error::Log(LE::BadTime { .. } | LE::TimeWentBackwards { .. }),
}

static TYPES: PyOnceLock<Vec<Py<PyType>>> = PyOnceLock::new();

fn types(py: Python<'_>) -> PyResult<&Vec<Py<PyType>>> {
    TYPES.get_or_try_init(py, || {
        let type_ = py.import("builtins")?.getattr("type")?;
        let mut made: Vec<Py<PyType>> = Vec::with_capacity(TABLE.len());
        for (_, name, bases, doc) in TABLE {
            let bases = bases.iter().map(|b| match *b {
                Base::Builtin(f) => f(py),
                Base::Exc(e) => made[e as usize].bind(py).clone(),
            });
            let bases = PyTuple::new(py, bases.collect::<Vec<_>>())?;
            let ns = PyDict::new(py);
            ns.set_item("__module__", "quadctl._core")?;
            ns.set_item("__doc__", doc)?;
            made.push(
                type_
                    .call1((name, bases, ns))?
                    .cast_into::<PyType>()?
                    .unbind(),
            );
        }
        Ok(made)
    })
}

/// Creates the classes (once) and adds them to the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    for ((_, name, _, _), ty) in TABLE.iter().zip(types(m.py())?) {
        m.add(*name, ty.bind(m.py()))?;
    }
    Ok(())
}

/// An error of class `exc` with message `msg` and attributes `attrs` (set best effort: failing
/// to set an attribute must not hide the error).
fn raise<'py>(
    py: Python<'py>,
    exc: Exc,
    msg: String,
    attrs: &[(&str, Bound<'py, PyAny>)],
) -> PyErr {
    let ty = match types(py) {
        Ok(t) => t[exc as usize].bind(py).clone(),
        Err(e) => return e,
    };
    let e = PyErr::from_type(ty, (msg,));
    for (k, v) in attrs {
        let _ = e.value(py).setattr(*k, v);
    }
    e
}

/// An error of class `exc` with message `msg`.
pub(crate) fn err(exc: Exc, msg: impl Into<String>) -> PyErr {
    Python::attach(|py| raise(py, exc, msg.into(), &[]))
}

/// A bad value, shape or name: `InvalidArgumentError` (a `ValueError`).
pub(crate) fn invalid(msg: impl Into<String>) -> PyErr {
    err(Exc::InvalidArgumentError, msg)
}

/// A wrong type or dtype: `InvalidArgumentTypeError` (a `TypeError`).
pub(crate) fn invalid_type(msg: impl Into<String>) -> PyErr {
    err(Exc::InvalidArgumentTypeError, msg)
}

fn to_py<'py, V: IntoPyObject<'py>>(py: Python<'py>, v: V) -> Bound<'py, PyAny> {
    use pyo3::IntoPyObjectExt;
    v.into_bound_py_any(py)
        .unwrap_or_else(|_| py.None().into_bound(py))
}

fn convert(py: Python<'_>, e: Error<'_>) -> PyErr {
    let exc = class_of(&e);
    let p = |v: f64| to_py(py, v);
    let s = |v: &str| to_py(py, v);
    let (msg, attrs, cause) = match e {
        Error::Riccati(r) => (r.to_string(), vec![], None),
        Error::Design(d) => {
            let (attrs, cause) = match d {
                DE::InvalidParameter { name, value, valid } => (
                    vec![("name", s(name)), ("value", p(*value)), ("valid", s(valid))],
                    None,
                ),
                DE::InvalidWeight { name, valid } => {
                    (vec![("name", s(name)), ("valid", s(valid))], None)
                }
                DE::Infeasible {
                    quantity,
                    value,
                    bound,
                    relation,
                } => {
                    let attrs = vec![
                        ("quantity", s(quantity)),
                        ("value", p(*value)),
                        ("bound", p(*bound)),
                        ("relation", s(relation)),
                    ];
                    (attrs, None)
                }
                DE::Riccati { equation, error } => (
                    vec![("equation", s(equation))],
                    Some(convert(py, Error::Riccati(error))),
                ),
            };
            (d.to_string(), attrs, cause)
        }
        Error::Sim(e) => match e {
            SE::InvalidConfig {
                field: name,
                value,
                valid,
            }
            | SE::InvalidArgument { name, value, valid } => {
                let attrs = vec![
                    ("field", s(name)),
                    ("value", p(*value)),
                    ("valid", s(valid)),
                ];
                (e.to_string(), attrs, None)
            }
            SE::Trajectory(_) | SE::Reference(_) | SE::WrongStateKind { .. } => {
                (e.to_string(), vec![], None)
            }
            SE::Design(d) => (e.to_string(), vec![], Some(convert(py, Error::Design(d)))),
            SE::NonFinite { t, quantity } => (
                e.to_string(),
                vec![("t", p(*t)), ("quantity", s(quantity.name()))],
                None,
            ),
            SE::Log(l) => return convert(py, Error::Log(l)),
        },
        Error::Log(l) => (l.to_string(), vec![], None),
    };
    let pe = raise(py, exc, msg, &attrs);
    if cause.is_some() {
        pe.set_cause(py, cause);
    }
    pe
}

/// A `RiccatiError` as its Python class.
pub(crate) fn riccati(e: RiccatiError) -> PyErr {
    Python::attach(|py| convert(py, Error::Riccati(&e)))
}

/// A `DesignError` as its Python class, the variant's fields as attributes.
pub(crate) fn design(e: DesignError) -> PyErr {
    Python::attach(|py| convert(py, Error::Design(&e)))
}

/// A `SimError` as its Python class, the variant's fields as attributes.
pub(crate) fn sim(e: SimError) -> PyErr {
    Python::attach(|py| convert(py, Error::Sim(&e)))
}
