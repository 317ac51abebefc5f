//! Arguments in (any array-like or number, checked with a message that names the argument) and
//! numpy arrays out (built from a flat `Vec` in one go).

use crate::errors::{invalid, invalid_type};
use numpy::prelude::*;
use numpy::{PyArray1, PyArray2, PyArrayDyn};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyBool, PyBytes, PyFloat, PyInt, PyString};

static NUMPY: PyOnceLock<Py<PyModule>> = PyOnceLock::new();

/// The `numpy` module, imported once.
pub(crate) fn numpy(py: Python<'_>) -> PyResult<Bound<'_, PyModule>> {
    NUMPY
        .get_or_try_init(py, || py.import("numpy").map(Bound::unbind))
        .map(|m| m.bind(py).clone())
}

/// A dense real matrix, row-major.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Mat {
    /// Number of rows.
    pub rows: usize,
    /// Number of columns.
    pub cols: usize,
    /// `rows * cols` entries, row by row.
    pub data: Vec<f64>,
}

impl Mat {
    /// True if every entry is finite.
    pub fn is_finite(&self) -> bool {
        self.data.iter().all(|x| x.is_finite())
    }
}

/// `obj` as a C-contiguous float64 ndarray. Accepts ndarrays and nested sequences of real
/// numbers (float or integer dtypes); rejects strings, booleans, complex and object arrays with
/// `InvalidArgumentTypeError`, ragged sequences with `InvalidArgumentError`.
pub(crate) fn float_array<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let py = obj.py();
    if obj.is_instance_of::<PyString>() || obj.is_instance_of::<PyBytes>() {
        return Err(invalid_type(format!(
            "{name}: expected an array of real numbers, got {}",
            type_name(obj)
        )));
    }
    let np = numpy(py)?;
    let arr = np.call_method1("asarray", (obj,)).map_err(|e| {
        invalid(format!(
            "{name}: expected an array of real numbers, got {} ({})",
            type_name(obj),
            e.value(py)
        ))
    })?;
    let dtype = arr.getattr("dtype")?;
    let kind: String = dtype.getattr("kind")?.extract()?;
    match kind.as_str() {
        "f" | "i" | "u" => {}
        _ => {
            return Err(invalid_type(format!(
                "{name}: expected a real (float or integer) array, got dtype {}",
                dtype.str()?
            )));
        }
    }
    // np.asarray(..., order="C") keeps 0-D arrays 0-D (np.ascontiguousarray would make them 1-D).
    let kwargs = pyo3::types::PyDict::new(py);
    kwargs.set_item("dtype", np.getattr("float64")?)?;
    kwargs.set_item("order", "C")?;
    let arr = np.call_method("asarray", (arr,), Some(&kwargs))?;
    Ok(arr.cast_into::<PyArrayDyn<f64>>()?)
}

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".to_owned())
}

fn shape_str(shape: &[usize]) -> String {
    let parts: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    if parts.len() == 1 {
        format!("({},)", parts[0])
    } else {
        format!("({})", parts.join(", "))
    }
}

/// `obj` as a 2-D matrix; a scalar (0-D) is taken as 1x1. Finiteness is not checked here.
pub(crate) fn matrix(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Mat> {
    let arr = float_array(obj, name)?;
    let ro = arr.readonly();
    let shape = ro.shape().to_vec();
    let (rows, cols) = match shape.as_slice() {
        [] => (1, 1),
        [r, c] => (*r, *c),
        _ => {
            return Err(invalid(format!(
                "{name}: expected a 2-D array (matrix), got shape {}",
                shape_str(&shape)
            )));
        }
    };
    let data: Vec<f64> = ro.as_array().iter().copied().collect();
    Ok(Mat { rows, cols, data })
}

/// `obj` as a finite vector of length `N`.
pub(crate) fn vector<const N: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; N]> {
    let arr = float_array(obj, name)?;
    let ro = arr.readonly();
    let shape = ro.shape().to_vec();
    if shape.as_slice() != [N] {
        return Err(invalid(format!(
            "{name}: expected shape ({N},), got shape {}",
            shape_str(&shape)
        )));
    }
    let mut out = [0.0; N];
    for (o, x) in out.iter_mut().zip(ro.as_array().iter()) {
        *o = *x;
    }
    if out.iter().any(|x| !x.is_finite()) {
        return Err(invalid(format!(
            "{name}: every entry must be finite (no NaN or Inf), got {out:?}"
        )));
    }
    Ok(out)
}

static REAL: PyOnceLock<Py<PyAny>> = PyOnceLock::new();

/// True if `obj` is a real number: an instance of `numbers.Real` (int, float, numpy integer and
/// floating scalars, ...) other than a bool.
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

/// `obj` as a real number (see [`is_number`]); anything else (bool, str, complex, arrays) is
/// rejected with `InvalidArgumentTypeError`. Finiteness and range are the caller's business.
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

/// `obj` as a bool (a Python bool or numpy bool only).
pub(crate) fn boolean(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<bool> {
    if obj.is_instance_of::<PyBool>() {
        return obj.extract::<bool>();
    }
    let np = numpy(obj.py())?;
    if obj.is_instance(&np.getattr("bool_")?)? {
        return obj.call_method0("__bool__")?.extract::<bool>();
    }
    Err(invalid_type(format!(
        "{name}: expected a bool, got {}",
        type_name(obj)
    )))
}

/// `obj` as a str.
pub(crate) fn string(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<String> {
    obj.extract::<String>()
        .map_err(|_| invalid_type(format!("{name}: expected a str, got {}", type_name(obj))))
}

/// A 1-D float64 array.
pub(crate) fn arr1<'py>(py: Python<'py>, data: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, data)
}

/// A `rows x cols` float64 array from a row-major `Vec` (no per-element Python work).
pub(crate) fn arr2<'py>(
    py: Python<'py>,
    rows: usize,
    cols: usize,
    data: Vec<f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    PyArray1::from_vec(py, data).reshape([rows, cols])
}
