//! Arguments in and values out, by one converter per kind of value ([`Conv`]): a marker type
//! says how a Python argument becomes a Rust field (with a message that names the argument and
//! what is valid), how the field is shown to Python (numpy arrays for vectors) and how many of
//! them stack into one array (`Controller.step_batch`).

use crate::errors::{invalid, invalid_type};
use nalgebra::SMatrix;
use numpy::ndarray::{Array1, Array2};
use numpy::prelude::*;
use numpy::{PyArray1, PyArray2, PyArrayDyn};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString};
use std::marker::PhantomData;

/// How a field of type `T` crosses the language boundary.
pub(crate) trait Conv<T> {
    /// The Python argument `o` (not None) for the field `name`.
    fn load(o: &Bound<'_, PyAny>, name: &str) -> PyResult<T>;
    /// Sets `slot` from `o`; a converter whose value depends on the rest overrides this.
    fn set(o: &Bound<'_, PyAny>, name: &str, slot: &mut T) -> PyResult<()> {
        *slot = Self::load(o, name)?;
        Ok(())
    }
    /// The attribute's value.
    fn show<'py>(py: Python<'py>, v: &T) -> PyResult<Bound<'py, PyAny>>;
    /// The value in `to_dict` (what the constructor takes back): the attribute's by default.
    fn show_arg<'py>(py: Python<'py>, v: &T) -> PyResult<Bound<'py, PyAny>> {
        Self::show(py, v)
    }
    /// Many values as one numpy array (rows), or None if they do not stack.
    fn stack<'py>(_py: Python<'py>, _v: Vec<T>) -> PyResult<Option<Bound<'py, PyAny>>> {
        Ok(None)
    }
}

static NUMPY: PyOnceLock<Py<PyModule>> = PyOnceLock::new();
static REAL: PyOnceLock<Py<PyAny>> = PyOnceLock::new();

/// The `numpy` module, imported once.
pub(crate) fn numpy(py: Python<'_>) -> PyResult<Bound<'_, PyModule>> {
    NUMPY
        .get_or_try_init(py, || py.import("numpy").map(Bound::unbind))
        .map(|m| m.bind(py).clone())
}

/// The name of `obj`'s type.
pub(crate) fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map_or_else(|_| "?".to_owned(), |n| n.to_string())
}

fn shape_str(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// `obj` as a float64 ndarray: an ndarray of float64 as it is (no Python call), else through
/// `numpy.asarray` for nested sequences and integer dtypes; strings, booleans, complex and
/// object arrays are `InvalidArgumentTypeError`, ragged sequences `InvalidArgumentError`.
pub(crate) fn float_array<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    if let Ok(a) = obj.cast::<PyArrayDyn<f64>>() {
        return Ok(a.clone());
    }
    let py = obj.py();
    let expected = || {
        format!(
            "{name}: expected an array of real numbers, got {}",
            type_name(obj)
        )
    };
    if obj.is_instance_of::<PyString>() || obj.is_instance_of::<pyo3::types::PyBytes>() {
        return Err(invalid_type(expected()));
    }
    let np = numpy(py)?;
    let arr = np
        .call_method1("asarray", (obj,))
        .map_err(|e| invalid(format!("{} ({})", expected(), e.value(py))))?;
    let dtype = arr.getattr("dtype")?;
    let kind: String = dtype.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "f" | "i" | "u") {
        let dtype = dtype.str()?;
        return Err(invalid_type(format!(
            "{name}: expected a real (float or integer) array, got dtype {dtype}"
        )));
    }
    Ok(arr
        .call_method1("astype", ("float64",))?
        .cast_into::<PyArrayDyn<f64>>()?)
}

/// `obj` as `(rows, cols, row-major entries)`; a scalar (0-D) is 1x1. Finiteness unchecked.
pub(crate) fn matrix(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<(usize, usize, Vec<f64>)> {
    // A C-ordered float64 matrix (the common case, `solve_care`'s hot path) is copied as it is,
    // without the borrow bookkeeping of `readonly()`.
    if let Ok(a) = obj.cast::<PyArray2<f64>>()
        && a.is_c_contiguous()
        && let Ok(v) = a.to_vec()
    {
        return Ok((a.shape()[0], a.shape()[1], v));
    }
    let arr = float_array(obj, name)?;
    let ro = arr.readonly();
    let (rows, cols) = match ro.shape() {
        [] => (1, 1),
        [r, c] => (*r, *c),
        s => {
            return Err(invalid(format!(
                "{name}: expected a 2-D array (matrix), got shape {}",
                shape_str(s)
            )));
        }
    };
    Ok((rows, cols, ro.as_array().iter().copied().collect()))
}

/// `obj`'s shape and entries (row-major), as [`float_array`] reads it.
fn shaped(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<(Vec<usize>, Vec<f64>)> {
    let arr = float_array(obj, name)?;
    let ro = arr.readonly();
    Ok((ro.shape().to_vec(), ro.as_array().iter().copied().collect()))
}

/// `obj` as a vector of length `N`, every entry finite if `finite`.
pub(crate) fn vector<const N: usize>(
    obj: &Bound<'_, PyAny>,
    name: &str,
    finite: bool,
) -> PyResult<[f64; N]> {
    let (shape, v) = shaped(obj, name)?;
    if shape != [N] {
        // The state-like arguments (entries unchecked) print the shape as a list.
        let got = if finite {
            shape_str(&shape)
        } else {
            format!("{shape:?}")
        };
        return Err(invalid(format!(
            "{name}: expected shape ({N},), got shape {got}"
        )));
    }
    let out: [f64; N] = v.try_into().unwrap_or([0.0; N]);
    if finite && out.iter().any(|x| !x.is_finite()) {
        return Err(invalid(format!(
            "{name}: every entry must be finite (no NaN or Inf), got {out:?}"
        )));
    }
    Ok(out)
}

/// `(n, N)` rows of a 2-D array argument (entries unchecked).
pub(crate) fn rows<const N: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<[f64; N]>> {
    let (s, flat) = shaped(obj, name)?;
    if !matches!(s[..], [_, c] if c == N) {
        return Err(invalid(format!(
            "{name}: expected shape (N, {N}), got shape {s:?}"
        )));
    }
    Ok(flat
        .chunks_exact(N)
        .map(|c| c.try_into().unwrap_or([0.0; N]))
        .collect())
}

/// The entries of a 1-D array argument (entries unchecked).
pub(crate) fn column(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    let (s, v) = shaped(obj, name)?;
    if s.len() != 1 {
        return Err(invalid(format!(
            "{name}: expected shape (N,), got shape {s:?}"
        )));
    }
    Ok(v)
}

/// True if `obj` is a real number (`numbers.Real`: int, float, numpy scalars), not a bool.
pub(crate) fn is_number(obj: &Bound<'_, PyAny>) -> PyResult<bool> {
    if obj.is_instance_of::<PyBool>() {
        return Ok(false);
    }
    if obj.is_instance_of::<PyFloat>() || obj.is_instance_of::<PyInt>() {
        return Ok(true);
    }
    let py = obj.py();
    let real = REAL.get_or_try_init(py, || {
        py.import("numbers")?.getattr("Real").map(Bound::unbind)
    })?;
    obj.is_instance(real.bind(py))
}

/// `obj` as a real number (see [`is_number`]); finiteness and range are the caller's business.
pub(crate) fn real(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    let bad = || {
        invalid_type(format!(
            "{name}: expected a real number, got {}",
            type_name(obj)
        ))
    };
    if !is_number(obj)? {
        return Err(bad());
    }
    obj.extract::<f64>().map_err(|_| bad())
}

/// `obj` as a str.
pub(crate) fn string(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<String> {
    obj.extract::<String>()
        .map_err(|_| invalid_type(format!("{name}: expected a str, got {}", type_name(obj))))
}

/// `obj` as an int in `[0, 2**64 - 1]` (a bool or a non-integer is a type error).
pub(crate) fn u64_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<u64> {
    let expected = format!("{name}: expected an int in [0, 2**64 - 1]");
    if !is_number(obj)? {
        return Err(invalid_type(expected));
    }
    let index = obj
        .call_method0("__index__")
        .map_err(|_| invalid_type(format!("{expected}, got a non-integer")))?;
    index.extract::<u64>().map_err(|_| {
        invalid(format!(
            "{name} = {index}: must be an int in [0, 2**64 - 1]"
        ))
    })
}

/// The error for a name that is none of `valid`.
pub(crate) fn unknown(name: &str, what: &str, got: &str, valid: &[&str], hint: &str) -> PyErr {
    let valid: Vec<String> = valid.iter().map(|v| format!("{v:?}")).collect();
    invalid(format!(
        "{name}: unknown {what} {got:?}; valid: {}{hint}",
        valid.join(", ")
    ))
}

/// A read-only 1-D array that takes over `v` (no copy).
pub(crate) fn arr1<T: numpy::Element>(py: Python<'_>, v: Vec<T>) -> Bound<'_, PyAny> {
    let a = PyArray1::from_owned_array(py, Array1::from(v));
    let _ = a.readwrite().make_nonwriteable();
    a.into_any()
}

/// A read-only `(rows, N)` array that takes over `v` (no copy).
pub(crate) fn arr2<const N: usize>(py: Python<'_>, v: Vec<[f64; N]>) -> Bound<'_, PyAny> {
    let a = PyArray2::from_owned_array(py, Array2::from(v));
    let _ = a.readwrite().make_nonwriteable();
    a.into_any()
}

/// A column of values as a read-only numpy array that takes over the `Vec` (no copy), and back
/// from such an array (copied).
pub(crate) trait Column: Sized {
    fn into_py(self, py: Python<'_>) -> Bound<'_, PyAny>;
    fn from_py(a: &Bound<'_, PyAny>) -> Option<Self>;
}
macro_rules! column_1d {
    ($($t:ty),+) => {$(
        impl Column for Vec<$t> {
            fn into_py(self, py: Python<'_>) -> Bound<'_, PyAny> {
                arr1(py, self)
            }
            fn from_py(a: &Bound<'_, PyAny>) -> Option<Self> {
                a.cast::<PyArray1<$t>>().ok()?.to_vec().ok()
            }
        }
    )+};
}
column_1d!(f64, u32, u64, u8, bool);
impl<const N: usize> Column for Vec<[f64; N]> {
    fn into_py(self, py: Python<'_>) -> Bound<'_, PyAny> {
        arr2(py, self)
    }
    fn from_py(a: &Bound<'_, PyAny>) -> Option<Self> {
        let a = a.cast::<PyArray2<f64>>().ok()?.readonly();
        let v = a.as_array();
        (v.ncols() == N).then(|| {
            v.rows()
                .into_iter()
                .map(|r| std::array::from_fn(|i| r[i]))
                .collect()
        })
    }
}

/// A writable `(R, C)` array of a matrix.
pub(crate) fn mat_out<'py, const R: usize, const C: usize>(
    py: Python<'py>,
    m: &SMatrix<f64, R, C>,
) -> Bound<'py, PyAny> {
    PyArray2::from_owned_array(py, Array2::from_shape_fn((R, C), |(i, j)| m[(i, j)])).into_any()
}

// ----------------------------------------------------------------------------- the converters

/// A real number.
pub(crate) struct Real;
impl Conv<f64> for Real {
    fn load(o: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
        real(o, name)
    }
    fn show<'py>(py: Python<'py>, v: &f64) -> PyResult<Bound<'py, PyAny>> {
        Ok(PyFloat::new(py, *v).into_any())
    }
    fn stack<'py>(py: Python<'py>, v: Vec<f64>) -> PyResult<Option<Bound<'py, PyAny>>> {
        Ok(Some(PyArray1::from_vec(py, v).into_any()))
    }
}

/// A bool (Python's or numpy's).
pub(crate) struct Bool;
impl Conv<bool> for Bool {
    fn load(o: &Bound<'_, PyAny>, name: &str) -> PyResult<bool> {
        if o.is_instance_of::<PyBool>() || o.is_instance(&numpy(o.py())?.getattr("bool_")?)? {
            return o.is_truthy();
        }
        Err(invalid_type(format!(
            "{name}: expected a bool, got {}",
            type_name(o)
        )))
    }
    fn show<'py>(py: Python<'py>, v: &bool) -> PyResult<Bound<'py, PyAny>> {
        Ok(PyBool::new(py, *v).to_owned().into_any())
    }
}

/// A vector of `N` finite entries (or any entries, `FINITE = false`).
pub(crate) struct V<const N: usize, const FINITE: bool = true>;
impl<const N: usize, const F: bool, T> Conv<T> for V<N, F>
where
    T: From<[f64; N]> + Into<[f64; N]> + Copy,
{
    fn load(o: &Bound<'_, PyAny>, name: &str) -> PyResult<T> {
        vector::<N>(o, name, F).map(T::from)
    }
    fn show<'py>(py: Python<'py>, v: &T) -> PyResult<Bound<'py, PyAny>> {
        Ok(PyArray1::from_slice(py, &(*v).into()).into_any())
    }
    fn stack<'py>(py: Python<'py>, v: Vec<T>) -> PyResult<Option<Bound<'py, PyAny>>> {
        let rows: Vec<[f64; N]> = v.into_iter().map(Into::into).collect();
        Ok(Some(
            PyArray2::from_owned_array(py, Array2::from(rows)).into_any(),
        ))
    }
}

/// A 3-vector, or one number for all three axes.
pub(crate) struct V3s;
impl<T: From<[f64; 3]> + Into<[f64; 3]> + Copy> Conv<T> for V3s {
    fn load(o: &Bound<'_, PyAny>, name: &str) -> PyResult<T> {
        if is_number(o)? {
            return Ok(T::from([real(o, name)?; 3]));
        }
        V::<3>::load(o, name)
    }
    fn show<'py>(py: Python<'py>, v: &T) -> PyResult<Bound<'py, PyAny>> {
        V::<3>::show(py, v)
    }
}

/// An `R x C` matrix.
pub(crate) struct Mat;
impl<const R: usize, const C: usize> Conv<SMatrix<f64, R, C>> for Mat {
    fn load(o: &Bound<'_, PyAny>, name: &str) -> PyResult<SMatrix<f64, R, C>> {
        let (r, c, data) = matrix(o, name)?;
        if (r, c) != (R, C) {
            return Err(invalid(format!(
                "{name}: expected shape ({R}, {C}), got shape ({r}, {c})"
            )));
        }
        Ok(SMatrix::from_row_slice(&data))
    }
    fn show<'py>(py: Python<'py>, v: &SMatrix<f64, R, C>) -> PyResult<Bound<'py, PyAny>> {
        Ok(mat_out(py, v))
    }
}

/// An int in `[0, 2**64 - 1]`.
pub(crate) struct U64;
impl Conv<u64> for U64 {
    fn load(o: &Bound<'_, PyAny>, name: &str) -> PyResult<u64> {
        u64_arg(o, name)
    }
    fn show<'py>(py: Python<'py>, v: &u64) -> PyResult<Bound<'py, PyAny>> {
        Ok(v.into_pyobject(py)?.into_any())
    }
}

/// A kind by its name (an enum of the Rust crates).
pub(crate) trait Named: Copy + PartialEq + 'static {
    /// What the name names, for messages ("law", "scenario", ...).
    const WHAT: &'static str;
    /// Said after the list of valid names.
    const HINT: &'static str = "";
    /// Every kind, in the order messages list them.
    const ALL: &'static [Self];
    /// The kind's name.
    fn name(self) -> &'static str;
}

/// A kind given by its name (see [`Named`]).
pub(crate) struct Name;
impl<K: Named> Conv<K> for Name {
    fn load(o: &Bound<'_, PyAny>, name: &str) -> PyResult<K> {
        let s = string(o, name)?;
        K::ALL
            .iter()
            .copied()
            .find(|k| k.name() == s)
            .ok_or_else(|| {
                let valid: Vec<&str> = K::ALL.iter().map(|k| k.name()).collect();
                unknown(name, K::WHAT, &s, &valid, K::HINT)
            })
    }
    fn show<'py>(py: Python<'py>, v: &K) -> PyResult<Bound<'py, PyAny>> {
        Ok(PyString::new(py, v.name()).into_any())
    }
}

/// The names of the Rust enums, each table defined in the crate that owns it.
macro_rules! named {
    ($($ty:ty, $what:literal, $all:expr, $name:expr;)+) => {$(
        impl Named for $ty {
            const WHAT: &'static str = $what;
            const ALL: &'static [Self] = &$all;
            fn name(self) -> &'static str {
                ($name)(self)
            }
        }
    )+};
}

use quadctl_core::LawKind;
use quadctl_core::pid::DerivativePolicy;
use quadctl_sim::{IntegratorKind, ModelKind, Scenario};
named! {
    LawKind, "law", LawKind::WITH_TILT_COMPENSATED_LQR, LawKind::name;
    Scenario, "scenario", Scenario::ALL, Scenario::name;
    ModelKind, "model", [ModelKind::Paper, ModelKind::Rigid], ModelKind::name;
    IntegratorKind, "integrator", [IntegratorKind::Rk4, IntegratorKind::Euler], IntegratorKind::name;
    DerivativePolicy, "policy", [DerivativePolicy::OnError, DerivativePolicy::OnMeasurement],
        |p| if p == DerivativePolicy::OnError { "on_error" } else { "on_measurement" };
}

/// A Python class that wraps a `Clone` Rust value (every class of the package made by
/// `frozen_class!`).
pub(crate) trait Wrap:
    pyo3::PyClass<Frozen = pyo3::pyclass::boolean_struct::True>
    + Sync
    + Into<pyo3::PyClassInitializer<Self>>
{
    /// The wrapped Rust value.
    type Inner: Clone;
    /// The wrapped value.
    fn inner(&self) -> Self::Inner;
    /// Wraps `inner`.
    fn wrap(inner: Self::Inner) -> Self;
}

/// An instance of the class `P` (strict), or, with `DICT`, also a dict of its fields.
pub(crate) struct Obj<P, const DICT: bool = false>(PhantomData<P>);
impl<P, const DICT: bool> Conv<P::Inner> for Obj<P, DICT>
where
    P: crate::class::Frozen,
{
    fn load(o: &Bound<'_, PyAny>, name: &str) -> PyResult<P::Inner> {
        if let Ok(b) = o.cast::<P>() {
            return Ok(b.get().inner());
        }
        match o.cast::<PyDict>() {
            Ok(d) if DICT => crate::class::from_dict::<P>(d, name),
            _ => Err(invalid_type(format!(
                "{name}: expected a quadctl.{}{}, got {}",
                P::CLASS,
                if DICT { " or a dict of its fields" } else { "" },
                type_name(o)
            ))),
        }
    }
    fn show<'py>(py: Python<'py>, v: &P::Inner) -> PyResult<Bound<'py, PyAny>> {
        Ok(Bound::new(py, P::wrap(v.clone()))?.into_any())
    }
}
