//! Stabilizability of `(A, B)` by the controllability staircase (Van Dooren, "The generalized
//! eigenstructure problem in linear system theory", IEEE TAC 26 (1981); SLICOT `AB01ND`) and
//! the eigenvalues of the part the input cannot reach: a numerically robust PBH test, with
//! orthogonal transformations only. Detectability of `(A, Q)` is the same test on
//! `(A^T, Q)`.
//!
//! ```text
//! U^T A U = [[A_c, *], [0, A_u]],   U^T B = [B_c; 0],   (A_c, B_c) controllable
//! (A, B) stabilizable  <=>  every eigenvalue of A_u has Re < 0
//! ```
//! The staircase finds the reachable subspace block by block: an orthogonal `U_0` compresses
//! the columns of `B` into its first `r_0` rows (Householder QR with column pivoting, rank
//! `r_0` = columns above the tolerance), the block of `A` below those rows is compressed
//! the same way, and so on until a block has rank 0 (what is left is `A_u`) or the whole
//! space is reached. A rank decision drops what is below `RANK_TOL * N * EPS` times the norm
//! of `B` (first block) or `A` (later blocks): the verdict is about a pair within that
//! relative distance, which is all rounding lets one know about it.

use nalgebra::SMatrix;

use super::eig::eigenvalues;
use super::scale::fro;
use crate::Real;

/// Rank tolerance factor: columns with norm below `RANK_TOL * N * EPS * ||X||_F` count as 0
/// (as the semidefiniteness test of `Q` does).
const RANK_TOL: f64 = 16.0;

/// Whether the part of `(A, B)` the input cannot reach has an eigenvalue in the closed right
/// half-plane (numerically: `Re(lambda) >= -sqrt(EPS) ||A_u||_F`, and at least the rounding
/// level of `A`). `Some(true)`: not stabilizable; `Some(false)`: stabilizable; `None`: the
/// eigenvalue iteration failed (no verdict).
///
/// The margin `sqrt(EPS)` covers an eigenvalue on the imaginary axis that rounding moved
/// (a Jordan block of size 2 at 0 splits into `+-sqrt(EPS)`); larger Jordan blocks split into
/// a ring around their eigenvalue, which puts part of it in the right half-plane anyway.
pub(crate) fn unstabilizable<T: Real, const N: usize, const M: usize>(
    a: &SMatrix<T, N, N>,
    b: &SMatrix<T, N, M>,
) -> Option<bool> {
    let (h, k) = staircase(a, b);
    if k >= N {
        return Some(false);
    }
    let (wr, _) = eigenvalues(&h, k)?;
    let mut block = T::zero();
    for row in h.iter().skip(k) {
        for x in row.iter().skip(k) {
            block = block.max(x.abs());
        }
    }
    let noise = T::c(RANK_TOL * N as f64) * T::EPS * fro(a);
    let margin = (T::EPS.sqrt() * block * T::c(N as f64)).max(noise);
    Some(wr.iter().skip(k).any(|&re| !(re < -margin)))
}

/// The staircase form: `U^T A U` as a row-major array and the dimension `k` of the reachable
/// part (the block `[k.., k..]` is `A_u`).
#[allow(clippy::needless_range_loop)]
fn staircase<T: Real, const N: usize, const M: usize>(
    a: &SMatrix<T, N, N>,
    b: &SMatrix<T, N, M>,
) -> ([[T; N]; N], usize) {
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
            let mut vn = zero;
            for i in k..M {
                vn += v[i] * v[i];
            }
            if !(vn > zero) {
                continue;
            }
            let beta = T::c(2.0) / vn;
            for j in k..N {
                let mut d = zero;
                for i in k..M {
                    d += v[i] * bt[i][j];
                }
                d *= beta;
                for i in k..M {
                    bt[i][j] -= d * v[i];
                }
            }
        }
        for i in 0..N {
            for j in 0..N {
                x[i][j] = if j <= i { bt[j][i] } else { zero };
            }
        }
    }
    let tol_b = T::c(RANK_TOL * N as f64) * T::EPS * fro(b);
    let tol_a = T::c(RANK_TOL * N as f64) * T::EPS * fro(a);
    let ncols_first = M.min(N);

    // Rows 0..k are reached. `x` holds the block to compress (rows k.., `nc` columns).
    let mut k = 0usize;
    let mut nc = ncols_first;
    let mut first = true;
    while k < N {
        let tol = if first { tol_b } else { tol_a };
        let r = compress(&mut h, &mut x, k, nc, tol);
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
        first = false;
    }
    (h, k)
}

/// Householder QR with column pivoting of `x[k.., 0..nc]`, applied as a similarity to `h`
/// (rows and columns `k..`): returns the numerical rank `r` (columns above `tol`); afterwards
/// rows `k + r..` of the compressed block are below `tol` (and set to 0 in `h` where the block
/// lives in `h`).
#[allow(clippy::needless_range_loop)]
fn compress<T: Real, const N: usize>(
    h: &mut [[T; N]; N],
    x: &mut [[T; N]; N],
    k: usize,
    nc: usize,
    tol: T,
) -> usize {
    let zero = T::zero();
    let mut used = [false; N];
    let mut r = 0usize;
    while k + r < N && r < nc {
        let row = k + r;
        // Pivot: the unused column with the largest norm in rows `row..`.
        let mut piv = N;
        let mut best = zero;
        for j in 0..nc {
            if used[j] {
                continue;
            }
            let mut s2 = zero;
            for i in row..N {
                s2 += x[i][j] * x[i][j];
            }
            let nrm = s2.sqrt();
            if piv == N || nrm > best {
                best = nrm;
                piv = j;
            }
        }
        if piv == N || !(best > tol) {
            break;
        }
        used[piv] = true;
        // Reflector v on rows row..N mapping x[row.., piv] to alpha e_row.
        let alpha = if x[row][piv] >= zero { -best } else { best };
        let mut v = [zero; N];
        for i in row..N {
            v[i] = x[i][piv];
        }
        v[row] -= alpha;
        let mut vn = zero;
        for i in row..N {
            vn += v[i] * v[i];
        }
        if vn > zero {
            let beta = T::c(2.0) / vn;
            // x <- (I - beta v v^T) x.
            for j in 0..nc {
                let mut d = zero;
                for i in row..N {
                    d += v[i] * x[i][j];
                }
                d *= beta;
                for i in row..N {
                    x[i][j] -= d * v[i];
                }
            }
            // h <- U^T h U with U = I - beta v v^T.
            for j in 0..N {
                let mut d = zero;
                for i in row..N {
                    d += v[i] * h[i][j];
                }
                d *= beta;
                for i in row..N {
                    h[i][j] -= d * v[i];
                }
            }
            for i in 0..N {
                let mut d = zero;
                for j in row..N {
                    d += h[i][j] * v[j];
                }
                d *= beta;
                for j in row..N {
                    h[i][j] -= d * v[j];
                }
            }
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
