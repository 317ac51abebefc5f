//! Householder reflections `U = I - beta v v^T`, `beta = 2 / (v^T v)`, applied to row-major
//! arrays on a range of rows and columns: the one orthogonal transformation of the
//! controllability staircase (`staircase.rs`) and the Hessenberg reduction (`eig.rs`).
//! Only the given ranges are touched, and each product is accumulated in index order, so a
//! caller working on a trailing block pays for nothing outside it.

use core::ops::Range;

use crate::Real;

/// `beta = 2 / (v^T v)` over `v[rows]`, or `None` if `v` vanishes there (then `U` would be
/// the identity: nothing to apply).
pub(crate) fn beta<T: Real, const R: usize>(v: &[T; R], rows: Range<usize>) -> Option<T> {
    let mut vn = T::zero();
    for i in rows {
        vn += v[i] * v[i];
    }
    (vn > T::zero()).then(|| T::c(2.0) / vn)
}

/// Which side of `x` the reflection multiplies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Side {
    /// `x <- U x`: column by column, `x_.j -= beta (v^T x_.j) v`, `v` supported on the rows.
    Left,
    /// `x <- x U`: row by row, `x_i. -= beta (x_i. v) v^T`, `v` supported on the columns.
    Right,
}

/// `x <- U x` or `x <- x U` (see [`Side`]) on the block `x[rows, cols]`.
pub(crate) fn reflect<T: Real, const R: usize, const C: usize>(
    x: &mut [[T; C]; R],
    v: &[T],
    beta: T,
    side: Side,
    rows: Range<usize>,
    cols: Range<usize>,
) {
    // Lines of the block (columns for Left, rows for Right), indexed (line, position).
    let (lines, along) = match side {
        Side::Left => (cols, rows),
        Side::Right => (rows, cols),
    };
    let at = |o: usize, k: usize| match side {
        Side::Left => (k, o),
        Side::Right => (o, k),
    };
    for o in lines {
        let mut d = T::zero();
        for k in along.clone() {
            let (i, j) = at(o, k);
            d += v[k] * x[i][j];
        }
        d *= beta;
        for k in along.clone() {
            let (i, j) = at(o, k);
            x[i][j] -= d * v[k];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Round-off allowance of one 2x2 reflection in f64.
    const TOL: f64 = 1e-15;

    #[test]
    fn reflection_maps_a_column_to_an_axis() {
        // v = x - alpha e_0 with alpha = -|x|: U x = alpha e_0, and U is an involution.
        let mut x = [[3.0f64, 1.0], [4.0, 2.0]];
        let mut v = [3.0 + 5.0, 4.0];
        let b = beta(&v, 0..2).expect("non-zero v");
        reflect(&mut x, &v, b, Side::Left, 0..2, 0..2);
        assert!((x[0][0] + 5.0).abs() <= TOL && x[1][0].abs() <= TOL);
        reflect(&mut x, &v, b, Side::Left, 0..2, 0..2);
        assert!((x[0][0] - 3.0).abs() <= TOL && (x[1][1] - 2.0).abs() <= TOL);
        // From the right on the transpose, the same.
        let mut y = [[3.0f64, 4.0], [1.0, 2.0]];
        reflect(&mut y, &v, b, Side::Right, 0..2, 0..2);
        assert!((y[0][0] + 5.0).abs() <= TOL && y[0][1].abs() <= TOL);
        v = [0.0, 0.0];
        assert_eq!(beta(&v, 0..2), None);
    }
}
