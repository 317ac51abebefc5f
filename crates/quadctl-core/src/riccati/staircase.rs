//! Stabilizability of `(A, B)` by the controllability staircase (Van Dooren, "The generalized
//! eigenstructure problem in linear system theory", IEEE TAC 26 (1981); SLICOT `AB01ND`) and
//! the eigenvalues of the part the input cannot reach: a numerically robust PBH test, with
//! orthogonal transformations and permutations only. Detectability of `(A, Q)` is the same
//! test on `(A^T, Q)`.
//!
//! ```text
//! U^T A U = [[A_c, *], [0, A_u]],   U^T B = [B_c; 0],   (A_c, B_c) controllable
//! (A, B) stabilizable  <=>  every eigenvalue of A_u has Re < 0
//! ```
//! The staircase finds the reachable subspace block by block: an orthogonal `U_0` compresses
//! the columns of `B` into its first `r_0` rows (Householder QR with column and row
//! pivoting), the block of `A` below those rows is compressed the same way, and so on until a
//! block has rank 0 (what is left is `A_u`) or the whole space is reached.
//!
//! Rank decisions are made against the rounding each row has actually received, not against
//! the norm of `A`: a row that no reflection has touched is exact (the input is taken as
//! given), so a mode coupled to the rest only through an entry `1e-100` times the largest one
//! is still reached, whatever the units; a row that reflections have mixed carries noise of
//! about `EPS` times the entries they mixed, and what is below `RANK_TOL * N * EPS` times that
//! counts as zero. The verdict is thus the same in every choice of state units.

use nalgebra::SMatrix;

use super::eig::eigenvalues;
use super::householder::{self, Side};
use crate::Real;

/// Noise factor: an entry below `RANK_TOL * N * EPS` times the scale its row has mixed counts
/// as zero (the factor of the semidefiniteness test of `Q`).
const RANK_TOL: f64 = 16.0;

/// Whether the part of `(A, B)` the input cannot reach has an eigenvalue in the closed right
/// half-plane, numerically: `Re(lambda) >= -margin`, where the margin is what rounding can
/// have moved an eigenvalue on the imaginary axis (see the body; 0 when nothing was mixed, as
/// for a mode that is decoupled from the rest). `Some(true)`: not stabilizable;
/// `Some(false)`: stabilizable; `None`: the eigenvalue iteration failed (no verdict).
///
/// Jordan blocks of size 3 and more split into a ring around their eigenvalue, which puts
/// part of it in the right half-plane anyway.
pub(crate) fn unstabilizable<T: Real, const N: usize, const M: usize>(
    a: &SMatrix<T, N, N>,
    b: &SMatrix<T, N, M>,
) -> Option<bool> {
    let (h, k, level) = staircase(a, b);
    if k >= N {
        return Some(false);
    }
    let (wr, _, scale) = eigenvalues(&h, k)?;
    // How far rounding can have moved each eigenvalue of A_u: the staircase added about
    // EPS times the entries it mixed into these rows (`level`), the QR iteration EPS times
    // the entries of the eigenvalue's own diagonal block of the Hessenberg form (`scale`).
    // A simple eigenvalue moves by about that much, one of a Jordan block of size 2 by the
    // square root of it times the block scale.
    let mut mixed = T::zero();
    for l in level.iter().skip(k) {
        mixed = mixed.max(*l);
    }
    let tol = T::c(RANK_TOL * N as f64) * T::EPS;
    Some((k..N).any(|i| {
        let delta = tol * (mixed + scale[i]);
        let margin = delta.max((delta * scale[i]).sqrt());
        !(wr[i] < -margin)
    }))
}

/// The staircase form: `U^T A U` as a row-major array, the dimension `k` of the reachable
/// part (the block `[k.., k..]` is `A_u`) and, per index, the largest entry a transformation
/// touching that row and column has mixed in (the scale of the rounding it left there).
#[allow(clippy::needless_range_loop, clippy::type_complexity)]
fn staircase<T: Real, const N: usize, const M: usize>(
    a: &SMatrix<T, N, N>,
    b: &SMatrix<T, N, M>,
) -> ([[T; N]; N], usize, [T; N]) {
    let zero = T::zero();
    let mut h = [[zero; N]; N];
    for i in 0..N {
        for j in 0..N {
            h[i][j] = a[(i, j)];
        }
    }
    // The first block to compress: B (rows 0.., all M columns), copied into an N x N array
    // (zero columns beyond M change nothing).
    let mut x = [[zero; N]; N];
    if M <= N {
        for i in 0..N {
            for j in 0..M {
                x[i][j] = b[(i, j)];
            }
        }
    } else {
        // More inputs than states: B^T = Q R (Householder), and X = R^T (N x N, the first
        // N rows of R) has the column space of B (B B^T = R^T R).
        let mut bt = [[zero; N]; M];
        for i in 0..M {
            for j in 0..N {
                bt[i][j] = b[(j, i)];
            }
        }
        for k in 0..N {
            let mut s2 = zero;
            for i in k..M {
                s2 += bt[i][k] * bt[i][k];
            }
            let nrm = s2.sqrt();
            if nrm == zero {
                continue;
            }
            let alpha = if bt[k][k] >= zero { -nrm } else { nrm };
            let mut v = [zero; M];
            for i in k..M {
                v[i] = bt[i][k];
            }
            v[k] -= alpha;
            if let Some(beta) = householder::beta(&v, k..M) {
                householder::reflect(&mut bt, &v, beta, Side::Left, k..M, k..N);
            }
        }
        for i in 0..N {
            for j in 0..N {
                x[i][j] = if j <= i { bt[j][i] } else { zero };
            }
        }
    }
    let mut k = 0usize;
    let mut nc = M.min(N);
    let mut level = [zero; N];
    while k < N {
        let r = compress(&mut h, &mut x, &mut level, k, nc);
        if r == 0 {
            break;
        }
        let prev = k;
        k += r;
        // Next block: A[k.., prev..k].
        nc = r;
        for i in 0..N {
            for j in 0..N {
                x[i][j] = if i >= k && j < r {
                    h[i][prev + j]
                } else {
                    zero
                };
            }
        }
    }
    (h, k, level)
}

/// Householder QR with column and row pivoting of `x[k.., 0..nc]`, applied as a similarity
/// to `h` (rows and columns `k..`): returns the numerical rank `r`, the number of columns
/// with an entry above the noise of its row (`RANK_TOL N EPS level_i`). Each step first
/// swaps the largest entry of its column into the pivot row (a permutation, exact), so that
/// a column with a single non-zero needs no reflection and modes that are decoupled from
/// the rest are never mixed with it; `level` records, per index, the largest entry a
/// reflection touching it has mixed.
#[allow(clippy::needless_range_loop)]
fn compress<T: Real, const N: usize>(
    h: &mut [[T; N]; N],
    x: &mut [[T; N]; N],
    level: &mut [T; N],
    k: usize,
    nc: usize,
) -> usize {
    let zero = T::zero();
    let tol = T::c(RANK_TOL * N as f64) * T::EPS;
    let mut used = [false; N];
    let mut r = 0usize;
    while k + r < N && r < nc {
        let row = k + r;
        // Pivot: the unused column with the largest norm of its entries above the noise.
        let mut piv = N;
        let mut best = zero;
        for j in 0..nc {
            if used[j] {
                continue;
            }
            let mut s2 = zero;
            for i in row..N {
                if x[i][j].abs() > tol * level[i] {
                    s2 += x[i][j] * x[i][j];
                }
            }
            let nrm = s2.sqrt();
            if nrm > best {
                best = nrm;
                piv = j;
            }
        }
        if piv == N || !(best > zero) {
            break;
        }
        // The reflection works on the whole column, noise included.
        let mut s2 = zero;
        for i in row..N {
            s2 += x[i][piv] * x[i][piv];
        }
        let best = s2.sqrt();
        used[piv] = true;
        // Row pivot: the largest entry of the column to `row` (swap rows and columns of h).
        let mut prow = row;
        for i in row..N {
            if x[i][piv].abs() > x[prow][piv].abs() {
                prow = i;
            }
        }
        if prow != row {
            x.swap(prow, row);
            h.swap(prow, row);
            for hr in h.iter_mut() {
                hr.swap(prow, row);
            }
            level.swap(prow, row);
        }
        // Reflector v on rows row..N mapping x[row.., piv] to alpha e_row; it is the identity
        // (skipped) when the column has no other non-zero entry.
        let alpha = if x[row][piv] >= zero { -best } else { best };
        let mut v = [zero; N];
        let mut other = false;
        for i in row..N {
            v[i] = x[i][piv];
            other |= i != row && v[i] != zero;
        }
        v[row] -= alpha;
        if let Some(beta) = householder::beta(&v, row..N).filter(|_| other) {
            // The scale of what this reflection mixes.
            let mut touched = zero;
            for i in row..N {
                if v[i] != zero {
                    for j in 0..N {
                        touched = touched.max(h[i][j].abs()).max(h[j][i].abs());
                    }
                    for j in 0..nc {
                        touched = touched.max(x[i][j].abs());
                    }
                }
            }
            for i in row..N {
                if v[i] != zero {
                    level[i] = level[i].max(touched);
                }
            }
            // x <- U x, h <- U^T h U with U = I - beta v v^T.
            householder::reflect(x, &v, beta, Side::Left, row..N, 0..nc);
            householder::reflect(h, &v, beta, Side::Left, row..N, 0..N);
            householder::reflect(h, &v, beta, Side::Right, 0..N, row..N);
        }
        r += 1;
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, Matrix3, SMatrix};

    #[test]
    fn classifies_textbook_pairs() {
        // Unstable mode +1 unreached.
        let a = Matrix2::new(1.0, 0.0, 0.0, -1.0);
        let b = SMatrix::<f64, 2, 1>::new(0.0, 1.0);
        assert_eq!(unstabilizable(&a, &b), Some(true));
        // The stable mode unreached: stabilizable.
        let b = SMatrix::<f64, 2, 1>::new(1.0, 0.0);
        assert_eq!(unstabilizable(&a, &b), Some(false));
        // Double integrator: controllable through the chain.
        let a = Matrix2::new(0.0, 1.0, 0.0, 0.0);
        let b = SMatrix::<f64, 2, 1>::new(0.0, 1.0);
        assert_eq!(unstabilizable(&a, &b), Some(false));
        // Integrator unreached (eigenvalue 0 exactly on the axis).
        let a = Matrix2::new(0.0, 0.0, 0.0, -1.0);
        assert_eq!(unstabilizable(&a, &b), Some(true));
        // Oscillator with no input.
        let a = Matrix2::new(0.0, 1.0, -1.0, 0.0);
        assert_eq!(
            unstabilizable(&a, &SMatrix::<f64, 2, 1>::zeros()),
            Some(true)
        );
        // Rotated: the unreached unstable mode hidden in a dense basis.
        let c = core::f64::consts::FRAC_1_SQRT_2;
        let u = Matrix3::new(c, -c, 0.0, c, c, 0.0, 0.0, 0.0, 1.0);
        let a = u * Matrix3::new(2.0, 0.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0, -3.0) * u.transpose();
        let b = u * SMatrix::<f64, 3, 1>::new(0.0, 0.0, 1.0);
        assert_eq!(unstabilizable(&a, &b), Some(true));
        // More inputs than states.
        let b = SMatrix::<f64, 2, 3>::new(0.0, 1.0, 1.0, 1.0, 0.0, 1.0);
        assert_eq!(
            unstabilizable(&Matrix2::new(1.0, 0.0, 0.0, 2.0), &b),
            Some(false)
        );
    }
}
