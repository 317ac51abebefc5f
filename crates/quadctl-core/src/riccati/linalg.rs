//! Small fixed-size dense kernels of the CARE solver: LU with partial pivoting, Cholesky,
//! a pivoted-Cholesky semidefiniteness test and the symmetry test. No allocation, no panics:
//! every index is bounded by the const dimension, every division is by a pivot checked to be
//! non-zero and finite.

use nalgebra::{ArrayStorage, SMatrix};

use crate::Real;

/// Solves `A [X1 X2] = [B1 B2]` by Gaussian elimination with partial (row) pivoting, the row
/// operations applied to both right-hand sides in the same pass.
///
/// Works on the column-major arrays of the matrices (`cols[j][i]` is entry `(i, j)`) with
/// column-oriented loops bounded by `N`, so the compiler can drop the bounds checks and
/// vectorize. `None` if a pivot is zero or not finite (`A` singular or not finite); the
/// solutions may still overflow for a nearly singular `A`, so callers check them.
// Index loops with fixed bounds are deliberate: the compiler unrolls and vectorizes them.
#[allow(clippy::needless_range_loop)]
#[inline]
pub(crate) fn solve2<T: Real, const N: usize, const C1: usize, const C2: usize>(
    a: &SMatrix<T, N, N>,
    b1: &SMatrix<T, N, C1>,
    b2: &SMatrix<T, N, C2>,
) -> Option<(SMatrix<T, N, C1>, SMatrix<T, N, C2>)> {
    let mut a = a.data.0;
    let mut x1 = b1.data.0;
    let mut x2 = b2.data.0;
    let mut inv_diag = [T::one(); N];
    for k in 0..N {
        let mut piv = k;
        let mut best = a[k][k].abs();
        for i in (k + 1)..N {
            let v = a[k][i].abs();
            if v > best {
                best = v;
                piv = i;
            }
        }
        if !(best > T::zero() && best.is_finite()) {
            return None;
        }
        if piv != k {
            for c in k..N {
                a[c].swap(k, piv);
            }
            for c in 0..C1 {
                x1[c].swap(k, piv);
            }
            for c in 0..C2 {
                x2[c].swap(k, piv);
            }
        }
        let inv = T::one() / a[k][k];
        inv_diag[k] = inv;
        // Multipliers, zero on and above the pivot row: the row updates below run over all N
        // rows (fixed trip count, unrolled and vectorized) and leave rows 0..=k unchanged.
        let mut l = [T::zero(); N];
        for i in (k + 1)..N {
            l[i] = a[k][i] * inv;
        }
        for c in (k + 1)..N {
            let u = a[c][k];
            for i in 0..N {
                a[c][i] -= l[i] * u;
            }
        }
        for c in 0..C1 {
            let u = x1[c][k];
            for i in 0..N {
                x1[c][i] -= l[i] * u;
            }
        }
        for c in 0..C2 {
            let u = x2[c][k];
            for i in 0..N {
                x2[c][i] -= l[i] * u;
            }
        }
    }
    // Back substitution with the strictly upper part, again masked to full-length columns.
    let mut upper = [[T::zero(); N]; N];
    for j in 0..N {
        for i in 0..j {
            upper[j][i] = a[j][i];
        }
    }
    for j in (0..N).rev() {
        let d = inv_diag[j];
        for c in 0..C1 {
            let xj = x1[c][j] * d;
            x1[c][j] = xj;
            for i in 0..N {
                x1[c][i] -= upper[j][i] * xj;
            }
        }
        for c in 0..C2 {
            let xj = x2[c][j] * d;
            x2[c][j] = xj;
            for i in 0..N {
                x2[c][i] -= upper[j][i] * xj;
            }
        }
    }
    Some((
        SMatrix::from_array_storage(ArrayStorage(x1)),
        SMatrix::from_array_storage(ArrayStorage(x2)),
    ))
}

/// The product `A B`, bit for bit nalgebra's `a * b`: entry `(i, j)` is
/// `a_i0 b_0j + a_i1 b_1j + ...` accumulated from `k = 0` up, as nalgebra's column-by-column
/// `gemv` does (IEEE addition and multiplication are commutative, so only the order of the
/// sum matters). Written on the column arrays with fixed trip counts so that every column
/// update is one vectorized `axpy`, and without nalgebra's generic strides and copies; the
/// solver's products are its largest cost after the eliminations.
#[allow(clippy::needless_range_loop)]
#[inline]
pub(crate) fn mul<T: Real, const R: usize, const K: usize, const C: usize>(
    a: &SMatrix<T, R, K>,
    b: &SMatrix<T, K, C>,
) -> SMatrix<T, R, C> {
    let (ac, bc) = (&a.data.0, &b.data.0);
    let mut out = [[T::zero(); R]; C];
    if K > 0 {
        for j in 0..C {
            let b0 = bc[j][0];
            let col = &mut out[j];
            for i in 0..R {
                col[i] = ac[0][i] * b0;
            }
            for k in 1..K {
                let bk = bc[j][k];
                for i in 0..R {
                    col[i] += ac[k][i] * bk;
                }
            }
        }
    }
    SMatrix::from_array_storage(ArrayStorage(out))
}

/// Solves `A X = B` (see [`solve2`]).
#[inline]
pub(crate) fn solve<T: Real, const N: usize, const C: usize>(
    a: &SMatrix<T, N, N>,
    b: &SMatrix<T, N, C>,
) -> Option<SMatrix<T, N, C>> {
    solve2(a, b, &SMatrix::<T, N, 0>::zeros()).map(|(x, _)| x)
}

/// `A^-1` (see [`solve2`]).
#[inline]
pub(crate) fn inverse<T: Real, const N: usize>(a: &SMatrix<T, N, N>) -> Option<SMatrix<T, N, N>> {
    solve(a, &SMatrix::<T, N, N>::identity())
}

/// Whether the symmetric `P` is positive semidefinite within `16 N EPS max|P_ij|`: Cholesky
/// of `P + tol I` succeeds (every pivot positive), i.e. `lambda_min(P) > -tol` up to round-off.
pub(crate) fn is_psd<T: Real, const N: usize>(p: &SMatrix<T, N, N>) -> bool {
    let scale = max_abs(p);
    scale == T::zero() || exceeds(p, -(T::c(16.0 * N as f64) * T::EPS * scale))
}

/// Whether `lambda_min(S) > margin` for a symmetric `S`: Cholesky of `S - margin I` finds
/// only positive, finite pivots. (Cholesky is backward stable, so a `margin` a few
/// `N EPS ||S||` above 0 makes the answer hold for the exact `S` too.)
#[allow(clippy::needless_range_loop)]
pub(crate) fn exceeds<T: Real, const N: usize>(s: &SMatrix<T, N, N>, margin: T) -> bool {
    let mut l = [[T::zero(); N]; N];
    for j in 0..N {
        let mut d = s[(j, j)] - margin;
        for k in 0..j {
            d -= l[k][j] * l[k][j];
        }
        if !(d > T::zero() && d.is_finite()) {
            return false;
        }
        let ljj = d.sqrt();
        l[j][j] = ljj;
        let inv = T::one() / ljj;
        for i in (j + 1)..N {
            let mut v = s[(i, j)];
            for k in 0..j {
                v -= l[k][i] * l[k][j];
            }
            l[j][i] = v * inv;
        }
    }
    true
}

/// Lower Cholesky factor `L` of a symmetric positive definite `R = L L^T`, with every pivot
/// required to exceed `N * EPS * max_i R_ii` (numerically positive definite). `None` otherwise.
pub(crate) fn cholesky<T: Real, const M: usize>(r: &SMatrix<T, M, M>) -> Option<SMatrix<T, M, M>> {
    let mut max_diag = T::zero();
    for i in 0..M {
        max_diag = max_diag.max(r[(i, i)].abs());
    }
    let tol = T::c(M as f64) * T::EPS * max_diag;
    let mut l = SMatrix::<T, M, M>::zeros();
    for j in 0..M {
        let mut d = r[(j, j)];
        for k in 0..j {
            d -= l[(j, k)] * l[(j, k)];
        }
        if !(d > tol) || !d.is_finite() {
            return None;
        }
        let ljj = d.sqrt();
        l[(j, j)] = ljj;
        for i in (j + 1)..M {
            let mut s = r[(i, j)];
            for k in 0..j {
                s -= l[(i, k)] * l[(j, k)];
            }
            l[(i, j)] = s / ljj;
        }
    }
    Some(l)
}

/// Solves `L X = b` for a lower triangular `L` with non-zero diagonal (forward substitution).
pub(crate) fn solve_lower<T: Real, const M: usize, const C: usize>(
    l: &SMatrix<T, M, M>,
    b: &SMatrix<T, M, C>,
) -> SMatrix<T, M, C> {
    substitute(l, b, false)
}

/// Solves `L^T X = b` for a lower triangular `L` with non-zero diagonal (back substitution).
pub(crate) fn solve_lower_transpose<T: Real, const M: usize, const C: usize>(
    l: &SMatrix<T, M, M>,
    b: &SMatrix<T, M, C>,
) -> SMatrix<T, M, C> {
    substitute(l, b, true)
}

/// Substitution with the triangle `U = L` (forward, rows in increasing order) or `U = L^T`
/// (back, decreasing): `x_i = (b_i - sum_{j solved} U_ij x_j) / L_ii`, the sum in increasing
/// `j` either way.
fn substitute<T: Real, const M: usize, const C: usize>(
    l: &SMatrix<T, M, M>,
    b: &SMatrix<T, M, C>,
    transpose: bool,
) -> SMatrix<T, M, C> {
    let mut x = *b;
    for c in 0..C {
        for k in 0..M {
            let (i, solved) = if transpose {
                (M - 1 - k, (M - k)..M)
            } else {
                (k, 0..k)
            };
            let mut s = x[(i, c)];
            for j in solved {
                let u = if transpose { l[(j, i)] } else { l[(i, j)] };
                s -= u * x[(j, c)];
            }
            x[(i, c)] = s / l[(i, i)];
        }
    }
    x
}

/// Semidefiniteness of a symmetric matrix by Cholesky with complete (diagonal) pivoting, as
/// LAPACK `xPSTRF` does.
///
/// Returns `None` if the matrix is indefinite beyond the tolerance
/// `tol = 16 N EPS max_ij |S_ij|`, otherwise `Some(rank)`, where `rank` counts the pivots
/// above `tol` (`rank == N` means numerically positive definite).
pub(crate) fn psd_rank<T: Real, const N: usize>(s: &SMatrix<T, N, N>) -> Option<usize> {
    if cholesky(s).is_some() {
        // Fast path: pivots above N EPS max S_ii, numerically positive definite.
        return Some(N);
    }
    let mut w = *s;
    let scale = max_abs(&w);
    let tol = T::c(16.0 * N as f64) * T::EPS * scale;
    let mut done = [false; N];
    for rank in 0..N {
        // Largest remaining diagonal entry.
        let mut piv = N;
        let mut best = T::zero();
        for i in 0..N {
            if !done[i] && (piv == N || w[(i, i)] > best) {
                best = w[(i, i)];
                piv = i;
            }
        }
        if piv == N {
            return Some(rank);
        }
        if !(best > tol) {
            // The remaining Schur complement must vanish within tol (for a PSD matrix
            // |S_ij| <= sqrt(S_ii S_jj) <= tol).
            for i in 0..N {
                for j in 0..N {
                    if !done[i] && !done[j] && !(w[(i, j)].abs() <= tol) {
                        return None;
                    }
                }
            }
            return Some(rank);
        }
        done[piv] = true;
        let inv = T::one() / best;
        for i in 0..N {
            if done[i] {
                continue;
            }
            let f = w[(i, piv)] * inv;
            for j in 0..N {
                if !done[j] {
                    let v = w[(piv, j)];
                    w[(i, j)] -= f * v;
                }
            }
        }
    }
    Some(N)
}

/// Largest absolute entry (0 for an empty matrix). On the column arrays, in nalgebra's
/// iteration order (column by column), without its iterator.
#[inline]
pub(crate) fn max_abs<T: Real, const R: usize, const C: usize>(m: &SMatrix<T, R, C>) -> T {
    let mut v = T::zero();
    for col in &m.data.0 {
        for x in col {
            v = v.max(x.abs());
        }
    }
    v
}

/// Whether `m` is symmetric within `100 EPS ||m||_1` per entry (the test of SciPy's
/// `solve_continuous_are`, so the two accept the same inputs).
pub(crate) fn is_symmetric<T: Real, const N: usize>(m: &SMatrix<T, N, N>) -> bool {
    let mut norm1 = T::zero();
    for j in 0..N {
        let mut s = T::zero();
        for i in 0..N {
            s += m[(i, j)].abs();
        }
        norm1 = norm1.max(s);
    }
    let tol = T::c(100.0) * T::EPS * norm1;
    for i in 0..N {
        for j in (i + 1)..N {
            if !((m[(i, j)] - m[(j, i)]).abs() <= tol) {
                return false;
            }
        }
    }
    true
}

/// `(m + m^T) / 2`.
#[inline]
pub(crate) fn symmetrize<T: Real, const N: usize>(m: &SMatrix<T, N, N>) -> SMatrix<T, N, N> {
    (m + m.transpose()) * T::c(0.5)
}

/// Whether every entry is finite.
#[inline]
pub(crate) fn all_finite<T: Real, const R: usize, const C: usize>(m: &SMatrix<T, R, C>) -> bool {
    m.data.0.iter().all(|col| col.iter().all(|x| x.is_finite()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, Matrix3, Vector3};

    /// Round-off allowance for 3x3 well-conditioned solves in f64.
    const SOLVE_TOL: f64 = 1e-14;

    #[test]
    fn gauss_solves_and_inverts() {
        #[rustfmt::skip]
        let a = Matrix3::new(
            0.0, 2.0, 1.0,
            1.0, 1.0, 0.0,
            3.0, 0.0, 1.0,
        );
        let x = Vector3::new(1.0, -2.0, 0.5);
        let y = Matrix3::new(1.0, 0.0, 2.0, -1.0, 3.0, 0.0, 0.5, 0.5, 0.5);
        let (x1, y1) = solve2(&a, &(a * x), &(a * y)).expect("nonsingular");
        assert!((x1 - x).norm() <= SOLVE_TOL);
        assert!((y1 - y).norm() <= SOLVE_TOL);
        let inv = inverse(&a).expect("nonsingular");
        assert!((inv * a - Matrix3::identity()).norm() <= SOLVE_TOL);
    }

    #[test]
    fn product_is_nalgebras_bit_for_bit() {
        // Entries of many magnitudes and both signs of zero, so that any other order of the
        // sums (or a lost signed zero) shows.
        let x = |i: usize, j: usize, s: u32| {
            let v = ((i * 7 + j * 13 + s as usize) % 11) as f64 - 5.0;
            if v == 0.0 {
                -0.0
            } else {
                v * 1.1f64.powi((i + 3 * j) as i32 - 4) / 3.0
            }
        };
        let a = SMatrix::<f64, 4, 3>::from_fn(|i, j| x(i, j, 1));
        let b = SMatrix::<f64, 3, 5>::from_fn(|i, j| x(i, j, 2));
        let (p, q) = (mul(&a, &b), a * b);
        assert!(
            p.iter()
                .zip(q.iter())
                .all(|(u, v)| u.to_bits() == v.to_bits())
        );
        let c = SMatrix::<f32, 4, 4>::from_fn(|i, j| x(i, j, 3) as f32);
        let (p, q) = (mul(&c, &c.transpose()), c * c.transpose());
        assert!(
            p.iter()
                .zip(q.iter())
                .all(|(u, v)| u.to_bits() == v.to_bits())
        );
        let z = SMatrix::<f64, 2, 0>::zeros();
        assert_eq!(
            mul(&z, &SMatrix::<f64, 0, 3>::zeros()),
            SMatrix::<f64, 2, 3>::zeros()
        );
    }

    #[test]
    fn gauss_rejects_singular_and_nan() {
        let s = Matrix2::new(1.0, 2.0, 2.0, 4.0);
        assert!(inverse(&s).is_none());
        let n = Matrix2::new(f64::NAN, 1.0, 0.0, 1.0);
        assert!(inverse(&n).is_none());
    }

    #[test]
    fn psd_test_with_tolerance() {
        assert!(is_psd(&Matrix2::new(2.0, 1.0, 1.0, 1.0)));
        assert!(is_psd(&Matrix2::new(1.0, 1.0, 1.0, 1.0)));
        assert!(is_psd(&Matrix2::new(1.0, 0.0, 0.0, -1e-17)));
        assert!(is_psd(&Matrix2::<f64>::zeros()));
        assert!(!is_psd(&Matrix2::new(1.0, 0.0, 0.0, -1e-6)));
        assert!(!is_psd(&Matrix2::new(1.0, 2.0, 2.0, 1.0)));
    }

    #[test]
    fn cholesky_factors_and_rejects() {
        let r = Matrix2::new(4.0, 2.0, 2.0, 3.0);
        let l = cholesky(&r).expect("PD");
        assert!((l * l.transpose() - r).norm() <= SOLVE_TOL);
        assert!(cholesky(&Matrix2::new(1.0, 2.0, 2.0, 1.0)).is_none());
        assert!(cholesky(&Matrix2::<f64>::zeros()).is_none());
        let b = Matrix2::new(1.0, 0.0, 0.0, 1.0);
        let x = solve_lower(&l, &b);
        assert!((l * x - b).norm() <= SOLVE_TOL);
        let y = solve_lower_transpose(&l, &b);
        assert!((l.transpose() * y - b).norm() <= SOLVE_TOL);
    }

    #[test]
    fn psd_rank_classifies() {
        assert_eq!(psd_rank(&Matrix2::new(2.0, 0.0, 0.0, 1.0)), Some(2));
        assert_eq!(psd_rank(&Matrix2::new(0.0, 0.0, 0.0, 1.0)), Some(1));
        assert_eq!(psd_rank(&Matrix2::new(1.0, 1.0, 1.0, 1.0)), Some(1));
        assert_eq!(psd_rank(&Matrix2::<f64>::zeros()), Some(0));
        assert_eq!(psd_rank(&Matrix2::new(1.0, 0.0, 0.0, -1.0)), None);
        assert_eq!(psd_rank(&Matrix2::new(0.0, 1.0, 1.0, 0.0)), None);
    }

    #[test]
    fn symmetry_test_uses_relative_tolerance() {
        assert!(is_symmetric(&Matrix2::new(1.0, 2.0, 2.0 + 1e-15, 1.0)));
        assert!(!is_symmetric(&Matrix2::new(1.0, 2.0, 2.1, 1.0)));
        assert!(!is_symmetric(&Matrix2::new(1.0, 2.0, f64::NAN, 1.0)));
    }
}
