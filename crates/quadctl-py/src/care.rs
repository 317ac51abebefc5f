//! `solve_care` and `lqr` for every size the core supports (`n` in 1..=12 states, `m` in 1..=4
//! inputs): the run-time sizes are dispatched to const-generic instantiations by a macro.

use crate::convert::matrix;
use crate::errors::{Exc, err, invalid, riccati};
use nalgebra::{DMatrix, SMatrix};
use numpy::ndarray::ArrayView2;
use numpy::{Complex64, PyArray1, PyArray2};
use pyo3::prelude::*;
use quadctl_core::RiccatiError;
use quadctl_core::riccati::{lqr as core_lqr, solve_care as core_solve_care};

/// Largest number of states.
pub(crate) const MAX_N: usize = 12;
/// Largest number of inputs.
pub(crate) const MAX_M: usize = 4;

/// A matrix argument: `(rows, cols, row-major entries)` (see [`matrix`]).
type Mat = (usize, usize, Vec<f64>);

/// What one solve returns, row-major: `P` (n x n) and, for the LQR, `K` (m x n) and the
/// closed-loop matrix `A - B K` (n x n).
type Solution = (Vec<f64>, Option<(Vec<f64>, Vec<f64>)>);

fn row_major<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> Vec<f64> {
    m.transpose().as_slice().to_vec()
}

#[allow(non_snake_case)]
fn solve_nm<const N: usize, const M: usize>(
    [a, b, q, r]: &[Mat; 4],
    with_gain: bool,
) -> Result<Solution, RiccatiError> {
    // Shapes were checked by `check`, so every slice has the right length.
    let A = SMatrix::<f64, N, N>::from_row_slice(&a.2);
    let B = SMatrix::<f64, N, M>::from_row_slice(&b.2);
    let Q = SMatrix::<f64, N, N>::from_row_slice(&q.2);
    let R = SMatrix::<f64, M, M>::from_row_slice(&r.2);
    if !with_gain {
        return Ok((row_major(&core_solve_care(&A, &B, &Q, &R)?), None));
    }
    let sol = core_lqr(&A, &B, &Q, &R)?;
    let closed = A - B * sol.k;
    Ok((
        row_major(&sol.p),
        Some((row_major(&sol.k), row_major(&closed))),
    ))
}

/// `Some(solve_nm::<n, m>(args))` for the run-time `(n, m)`, None outside the sizes listed.
macro_rules! dispatch {
    ($n:expr, $m:expr, $args:tt; $($N:literal)+; $ms:tt) => {
        match $n {
            $($N => dispatch!(@m $N, $m, $args, $ms),)+
            _ => None,
        }
    };
    (@m $N:literal, $m:expr, $args:tt, ($($M:literal)+)) => {
        match $m {
            $($M => Some(solve_nm::<$N, $M> $args),)+
            _ => None,
        }
    };
}

/// Checks the shapes of `(A, B, Q, R)` and their finiteness; returns `(n, m)`.
fn check(mats: &[Mat; 4]) -> PyResult<(usize, usize)> {
    let [(ar, ac, _), (br, bc, _), (qr, qc, _), (rr, rc, _)] = mats;
    let (n, m) = (*ar, *bc);
    if ar != ac || !(1..=MAX_N).contains(&n) {
        return Err(invalid(format!(
            "A: expected a square (n, n) matrix with n in 1..={MAX_N}, got shape ({ar}, {ac})"
        )));
    }
    if *br != n || !(1..=MAX_M).contains(&m) {
        return Err(invalid(format!(
            "B: expected shape (n, m) = ({n}, m) with m in 1..={MAX_M}, got shape ({br}, {bc})"
        )));
    }
    if (*qr, *qc) != (n, n) {
        return Err(invalid(format!(
            "Q: expected shape (n, n) = ({n}, {n}), got shape ({qr}, {qc})"
        )));
    }
    if (*rr, *rc) != (m, m) {
        return Err(invalid(format!(
            "R: expected shape (m, m) = ({m}, {m}), got shape ({rr}, {rc})"
        )));
    }
    for (name, mat) in ["A", "B", "Q", "R"].iter().zip(mats) {
        if mat.2.iter().any(|x| !x.is_finite()) {
            let msg = format!("{name}: every entry must be finite (no NaN or Inf)");
            return Err(err(Exc::NonFiniteError, msg));
        }
    }
    Ok((n, m))
}

#[allow(non_snake_case)]
fn solve(
    args: [(&Bound<'_, PyAny>, &str); 4],
    with_gain: bool,
) -> PyResult<(usize, usize, Solution)> {
    let [a, b, q, r] = args.map(|(o, name)| matrix(o, name));
    let mats = [a?, b?, q?, r?];
    let (n, m) = check(&mats)?;
    match dispatch!(n, m, (&mats, with_gain); 1 2 3 4 5 6 7 8 9 10 11 12; (1 2 3 4)) {
        Some(Ok(sol)) => Ok((n, m, sol)),
        Some(Err(e)) => Err(riccati(e)),
        None => Err(invalid(format!(
            "(n, m) = ({n}, {m}): n must be in 1..={MAX_N} and m in 1..={MAX_M}"
        ))),
    }
}

/// A writable `(rows, cols)` array from row-major entries (a fresh numpy array, copied: no
/// Rust-owned base object to make and free for a few entries).
fn out(
    py: Python<'_>,
    rows: usize,
    cols: usize,
    data: Vec<f64>,
) -> PyResult<Bound<'_, PyArray2<f64>>> {
    let a = ArrayView2::from_shape((rows, cols), &data).map_err(|e| invalid(e.to_string()))?;
    Ok(PyArray2::from_array(py, &a))
}

/// The stabilizing solution `P` of the continuous algebraic Riccati equation
/// `A^T P + P A - P B R^-1 B^T P + Q = 0` (n x n, n in 1..=12; B n x m, m in 1..=4).
#[pyfunction]
#[allow(non_snake_case)]
#[pyo3(signature = (A, B, Q, R))]
pub(crate) fn solve_care<'py>(
    py: Python<'py>,
    A: &Bound<'py, PyAny>,
    B: &Bound<'py, PyAny>,
    Q: &Bound<'py, PyAny>,
    R: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (n, _, (p, _)) = solve([(A, "A"), (B, "B"), (Q, "Q"), (R, "R")], false)?;
    out(py, n, n, p)
}

/// Eigenvalues of a square row-major matrix, by the real Schur form.
fn eigenvalues(n: usize, data: &[f64]) -> Option<Vec<Complex64>> {
    let m = DMatrix::from_row_slice(n, n, data);
    let schur = m.try_schur(f64::EPSILON, 10_000)?;
    let ev = schur.complex_eigenvalues();
    Some(ev.iter().map(|c| Complex64::new(c.re, c.im)).collect())
}

/// Linear quadratic regulator, python-control style: `(K, P, E)` with `u = -K x`,
/// `K = R^-1 B^T P` (m x n), `P` the CARE solution and `E` the closed-loop eigenvalues of
/// `A - B K` (complex, n).
#[pyfunction]
#[allow(non_snake_case, clippy::type_complexity)]
#[pyo3(signature = (A, B, Q, R))]
pub(crate) fn lqr<'py>(
    py: Python<'py>,
    A: &Bound<'py, PyAny>,
    B: &Bound<'py, PyAny>,
    Q: &Bound<'py, PyAny>,
    R: &Bound<'py, PyAny>,
) -> PyResult<(
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<Complex64>>,
)> {
    let (n, m, (p, gain)) = solve([(A, "A"), (B, "B"), (Q, "Q"), (R, "R")], true)?;
    let (k, closed) = gain.unwrap_or_default();
    let e = eigenvalues(n, &closed).ok_or_else(|| {
        err(
            Exc::NoConvergenceError,
            "the eigenvalues of A - B K did not converge (QR iteration budget)",
        )
    })?;
    Ok((
        out(py, m, n, k)?,
        out(py, n, n, p)?,
        PyArray1::from_vec(py, e),
    ))
}
