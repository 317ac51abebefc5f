//! The exception hierarchy of `quadctl` and the mapping of every Rust error variant onto it.
//!
//! ```text
//! QuadctlError(Exception)
//! +-- InvalidArgumentError(QuadctlError, ValueError)       bad value, shape or name of an argument
//! +-- InvalidArgumentTypeError(QuadctlError, TypeError)    wrong type or dtype of an argument
//! +-- RiccatiError(QuadctlError)                           one subclass per `RiccatiError` variant
//! |   +-- NonFiniteError, QNotSymmetricError,              (also ValueError: bad arguments)
//! |   |   QNotPositiveSemidefiniteError, RNotPositiveDefiniteError
//! |   +-- UnstabilizableError, UndetectableError, NoConvergenceError, NotStabilizingError
//! +-- DesignError(QuadctlError, ValueError)                one subclass per `DesignError` variant
//! |   +-- InvalidParameterError, InvalidWeightError, InfeasibleError, DesignRiccatiError
//! +-- SimError(QuadctlError)                               one subclass per `SimError` variant
//! |   +-- InvalidConfigError (also ValueError), SimDesignError (also ValueError), DivergedError
//! +-- LogError(QuadctlError)                               one subclass per `LogError` variant
//!     +-- LogIoError (also OSError), McapError, LogSerializationError, LogStateError, LogTimeError
//!
//! `SimError::Log` is raised as its `LogError` subclass (the wrapper adds nothing).
//! ```
//!
//! Python cannot express multiple inheritance through `create_exception!`, so the classes are
//! made with `type(name, bases, namespace)` at module initialisation and kept in a
//! [`PyOnceLock`].

use pyo3::exceptions::{PyException, PyOSError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};
use quadctl_core::{DesignError, RiccatiError};
use quadctl_sim::{LogError, SimError};

/// The base classes of an exception: another quadctl exception or a builtin.
#[derive(Clone, Copy)]
enum Base {
    Builtin(fn(Python<'_>) -> Bound<'_, PyType>),
    Exc(Exc),
}

macro_rules! exceptions {
    ($($name:ident : [$($base:expr),+] $doc:literal,)+) => {
        /// Every exception class of the package, in an order where bases come first.
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        #[allow(clippy::enum_variant_names)]
        pub(crate) enum Exc { $($name,)+ }

        impl Exc {
            const ALL: &'static [Exc] = &[$(Exc::$name,)+];
            fn name(self) -> &'static str {
                match self { $(Exc::$name => stringify!($name),)+ }
            }
            fn doc(self) -> &'static str {
                match self { $(Exc::$name => $doc,)+ }
            }
            fn bases(self) -> Vec<Base> {
                match self { $(Exc::$name => vec![$($base),+],)+ }
            }
        }
    };
}

fn exception(py: Python<'_>) -> Bound<'_, PyType> {
    py.get_type::<PyException>()
}
fn value_error(py: Python<'_>) -> Bound<'_, PyType> {
    py.get_type::<PyValueError>()
}
fn type_error(py: Python<'_>) -> Bound<'_, PyType> {
    py.get_type::<PyTypeError>()
}
fn os_error(py: Python<'_>) -> Bound<'_, PyType> {
    py.get_type::<PyOSError>()
}

const EXCEPTION: Base = Base::Builtin(exception);
const VALUE: Base = Base::Builtin(value_error);
const TYPE: Base = Base::Builtin(type_error);
const OS: Base = Base::Builtin(os_error);
const QUADCTL: Base = Base::Exc(Exc::QuadctlError);
const RICCATI: Base = Base::Exc(Exc::RiccatiError);
const DESIGN: Base = Base::Exc(Exc::DesignError);
const SIM: Base = Base::Exc(Exc::SimError);
const LOG: Base = Base::Exc(Exc::LogError);

exceptions! {
    QuadctlError: [EXCEPTION] "Base class of every error raised by quadctl.",
    InvalidArgumentError: [QUADCTL, VALUE]
        "An argument has a bad value, shape or name; the message names the argument and what is valid.",
    InvalidArgumentTypeError: [QUADCTL, TYPE]
        "An argument has the wrong type or dtype; the message names the argument and what is valid.",
    RiccatiError: [QUADCTL]
        "The continuous algebraic Riccati equation has no stabilizing solution the solver can return.",
    NonFiniteError: [RICCATI, VALUE] "An entry of A, B, Q or R is NaN or infinite.",
    QNotSymmetricError: [RICCATI, VALUE] "Q is not symmetric.",
    QNotPositiveSemidefiniteError: [RICCATI, VALUE] "Q is not positive semidefinite.",
    RNotPositiveDefiniteError: [RICCATI, VALUE] "R is not symmetric positive definite.",
    UnstabilizableError: [RICCATI] "(A, B) is not stabilizable: an unstable mode cannot be moved by the input.",
    UndetectableError: [RICCATI] "(A, Q) is not detectable: an unstable mode is invisible in the cost.",
    NoConvergenceError: [RICCATI]
        "The Riccati iteration did not converge (ill-conditioned, or Hamiltonian eigenvalues near the imaginary axis).",
    NotStabilizingError: [RICCATI]
        "The iteration converged but A - B K is not Hurwitz, or P is not finite symmetric positive semidefinite.",
    DesignError: [QUADCTL, VALUE] "A controller design was rejected.",
    InvalidParameterError: [DESIGN]
        "A design parameter is outside its valid range (attributes: name, value, valid).",
    InvalidWeightError: [DESIGN] "A weight matrix is not what the design needs (attributes: name, valid).",
    InfeasibleError: [DESIGN]
        "The vehicle cannot fly the design: a derived quantity misses its bound (attributes: quantity, value, bound, relation).",
    DesignRiccatiError: [DESIGN]
        "A Riccati equation of the design has no stabilizing solution (attribute: equation; __cause__ is the RiccatiError).",
    SimError: [QUADCTL] "A simulation could not be configured or run.",
    InvalidConfigError: [SIM, VALUE]
        "A simulation configuration field is outside its valid range (attributes: field, value, valid).",
    SimDesignError: [SIM, VALUE]
        "The controller could not be designed from the configuration (__cause__ is the DesignError).",
    DivergedError: [SIM] "The plant state became NaN or infinite: the run stopped (attributes: t, quantity).",
    LogError: [QUADCTL] "Writing a log (MCAP file) failed.",
    LogIoError: [LOG, OS] "Writing or flushing the log file failed.",
    McapError: [LOG] "The MCAP writer failed.",
    LogSerializationError: [LOG] "A log message or schema could not be serialized.",
    LogStateError: [LOG] "The log sink was used out of order (record before begin, begin twice, use after finish).",
    LogTimeError: [LOG] "A tick time cannot be a log time (not finite, negative, too large, or going backwards).",
}

static TYPES: PyOnceLock<Vec<Py<PyType>>> = PyOnceLock::new();

fn create_all(py: Python<'_>) -> PyResult<Vec<Py<PyType>>> {
    let builtins = py.import("builtins")?;
    let type_ = builtins.getattr("type")?;
    let mut made: Vec<Py<PyType>> = Vec::with_capacity(Exc::ALL.len());
    for &exc in Exc::ALL {
        let mut bases = Vec::new();
        for base in exc.bases() {
            let ty = match base {
                Base::Builtin(f) => f(py),
                Base::Exc(parent) => {
                    let i = Exc::ALL.iter().position(|&e| e == parent).unwrap_or(0);
                    match made.get(i) {
                        Some(t) => t.bind(py).clone(),
                        None => exception(py),
                    }
                }
            };
            bases.push(ty);
        }
        let ns = PyDict::new(py);
        ns.set_item("__module__", "quadctl._core")?;
        ns.set_item("__doc__", exc.doc())?;
        let ty = type_.call1((exc.name(), PyTuple::new(py, bases)?, ns))?;
        made.push(ty.cast_into::<PyType>()?.unbind());
    }
    Ok(made)
}

/// Creates the classes (once) and adds them to the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    let types = TYPES.get_or_try_init(py, || create_all(py))?;
    for (exc, ty) in Exc::ALL.iter().zip(types) {
        m.add(exc.name(), ty.bind(py))?;
    }
    Ok(())
}

/// The class of `exc`.
pub(crate) fn class(py: Python<'_>, exc: Exc) -> Bound<'_, PyType> {
    let i = Exc::ALL.iter().position(|&e| e == exc).unwrap_or(0);
    match TYPES
        .get_or_try_init(py, || create_all(py))
        .ok()
        .and_then(|t| t.get(i))
    {
        Some(t) => t.bind(py).clone(),
        None => exception(py),
    }
}

/// An error of class `exc` with message `msg`.
pub(crate) fn err(exc: Exc, msg: impl Into<String>) -> PyErr {
    let msg = msg.into();
    Python::attach(|py| PyErr::from_type(class(py, exc), (msg,)))
}

/// A bad value, shape or name: `InvalidArgumentError` (a `ValueError`).
pub(crate) fn invalid(msg: impl Into<String>) -> PyErr {
    err(Exc::InvalidArgumentError, msg)
}

/// A wrong type or dtype: `InvalidArgumentTypeError` (a `TypeError`).
pub(crate) fn invalid_type(msg: impl Into<String>) -> PyErr {
    err(Exc::InvalidArgumentTypeError, msg)
}

/// The class of each `RiccatiError` variant, variant by variant.
pub(crate) fn riccati_class(e: RiccatiError) -> Exc {
    match e {
        RiccatiError::NonFinite => Exc::NonFiniteError,
        RiccatiError::QNotSymmetric => Exc::QNotSymmetricError,
        RiccatiError::QNotPositiveSemidefinite => Exc::QNotPositiveSemidefiniteError,
        RiccatiError::RNotPositiveDefinite => Exc::RNotPositiveDefiniteError,
        RiccatiError::Unstabilizable => Exc::UnstabilizableError,
        RiccatiError::Undetectable => Exc::UndetectableError,
        RiccatiError::NoConvergence => Exc::NoConvergenceError,
        RiccatiError::NotStabilizing => Exc::NotStabilizingError,
    }
}

/// A `RiccatiError` as its Python subclass.
pub(crate) fn riccati(e: RiccatiError) -> PyErr {
    err(riccati_class(e), e.to_string())
}

/// Sets attribute `name` of the exception value of `e` (best effort: failing to set an
/// attribute must not hide the error itself).
fn set_attr<'py, V: IntoPyObject<'py>>(py: Python<'py>, e: &PyErr, name: &str, value: V) {
    let _ = e.value(py).setattr(name, value);
}

/// A `DesignError` as its Python subclass, with the variant's fields as attributes.
pub(crate) fn design(e: DesignError) -> PyErr {
    Python::attach(|py| match e {
        DesignError::InvalidParameter { name, value, valid } => {
            let pe = PyErr::from_type(class(py, Exc::InvalidParameterError), (e.to_string(),));
            set_attr(py, &pe, "name", name);
            set_attr(py, &pe, "value", value);
            set_attr(py, &pe, "valid", valid);
            pe
        }
        DesignError::InvalidWeight { name, valid } => {
            let pe = PyErr::from_type(class(py, Exc::InvalidWeightError), (e.to_string(),));
            set_attr(py, &pe, "name", name);
            set_attr(py, &pe, "valid", valid);
            pe
        }
        DesignError::Infeasible {
            quantity,
            value,
            bound,
            relation,
        } => {
            let pe = PyErr::from_type(class(py, Exc::InfeasibleError), (e.to_string(),));
            set_attr(py, &pe, "quantity", quantity);
            set_attr(py, &pe, "value", value);
            set_attr(py, &pe, "bound", bound);
            set_attr(py, &pe, "relation", relation);
            pe
        }
        DesignError::Riccati { equation, error } => {
            let pe = PyErr::from_type(class(py, Exc::DesignRiccatiError), (e.to_string(),));
            set_attr(py, &pe, "equation", equation);
            pe.set_cause(py, Some(riccati(error)));
            pe
        }
    })
}

/// A `SimError` as its Python subclass, with the variant's fields as attributes.
pub(crate) fn sim(e: SimError) -> PyErr {
    Python::attach(|py| match e {
        SimError::InvalidConfig {
            field,
            value,
            valid,
        } => {
            let pe = PyErr::from_type(class(py, Exc::InvalidConfigError), (e.to_string(),));
            set_attr(py, &pe, "field", field);
            set_attr(py, &pe, "value", value);
            set_attr(py, &pe, "valid", valid);
            pe
        }
        SimError::Design(d) => {
            let pe = PyErr::from_type(class(py, Exc::SimDesignError), (e.to_string(),));
            pe.set_cause(py, Some(design(d)));
            pe
        }
        SimError::NonFinite { t, quantity } => {
            let pe = PyErr::from_type(class(py, Exc::DivergedError), (e.to_string(),));
            set_attr(py, &pe, "t", t);
            set_attr(py, &pe, "quantity", quantity.name());
            pe
        }
        SimError::InvalidArgument { name, value, valid } => {
            let pe = PyErr::from_type(class(py, Exc::InvalidConfigError), (e.to_string(),));
            set_attr(py, &pe, "field", name);
            set_attr(py, &pe, "value", value);
            set_attr(py, &pe, "valid", valid);
            pe
        }
        SimError::Trajectory(_) | SimError::Reference(_) | SimError::WrongStateKind { .. } => {
            PyErr::from_type(class(py, Exc::InvalidConfigError), (e.to_string(),))
        }
        SimError::Log(l) => log(l),
    })
}

/// A `LogError` as its Python subclass.
pub(crate) fn log(e: LogError) -> PyErr {
    let exc = match &e {
        LogError::Io(_) => Exc::LogIoError,
        LogError::Mcap(_) => Exc::McapError,
        LogError::Json(_) => Exc::LogSerializationError,
        LogError::NotStarted | LogError::AlreadyStarted | LogError::Finished => Exc::LogStateError,
        LogError::BadTime { .. } | LogError::TimeWentBackwards { .. } => Exc::LogTimeError,
    };
    err(exc, e.to_string())
}
