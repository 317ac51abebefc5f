//! Exact power-of-two scaling: matrices as mantissa times `2^e`, and the symplectic balancing
//! of the Hamiltonian. Multiplying by a power of two rounds nothing (unless the result leaves
//! the normal range), so a problem can be brought to unit scale and its answer brought back
//! without changing a bit of either.

use nalgebra::SMatrix;

use super::linalg::max_abs;
use crate::Real;

/// Largest step of a power-of-two scaling applied in one multiplication: `2^100` in `f32`
/// (whose normal range is `2^-126 ..= 2^127`), `2^1000` in `f64`.
#[inline]
fn step_bits<T: Real>() -> i32 {
    if T::EPS > T::c(1e-10) { 100 } else { 1000 }
}

/// `2^e` as an `f64`, for `|e| <= 1000`.
#[inline]
fn pow2_f64(e: i32) -> f64 {
    f64::from_bits(((1023 + e as i64) as u64) << 52)
}

/// `x * 2^e`, exact while the result stays normal; in steps of at most [`step_bits`] so that
/// every factor is representable in `T`.
///
/// The common cases cost one multiplication or none: `e = 0` returns `x`, and a step that
/// fits in one factor multiplies once, which is what the loop does for it (a zero or
/// non-finite `x` comes out of the multiplication unchanged, as the loop leaves it).
#[inline]
pub(crate) fn ldexp<T: Real>(mut x: T, mut e: i32) -> T {
    let s = step_bits::<T>();
    if e == 0 {
        return x;
    }
    if -s <= e && e <= s {
        return x * T::c(pow2_f64(e));
    }
    while e != 0 && x != T::zero() && x.is_finite() {
        let k = e.clamp(-s, s);
        x *= T::c(pow2_f64(k));
        e -= k;
    }
    x
}

/// `m * 2^e` entry by entry (see [`ldexp`]).
pub(crate) fn ldexp_matrix<T: Real, const R: usize, const C: usize>(
    m: &SMatrix<T, R, C>,
    e: i32,
) -> SMatrix<T, R, C> {
    let s = step_bits::<T>();
    let mut out = *m;
    let mut e = e;
    while e != 0 {
        let k = e.clamp(-s, s);
        out *= T::c(pow2_f64(k));
        e -= k;
    }
    out
}

/// The binary exponent of a finite non-zero `x`: `2^e <= |x| < 2^(e+1)` (0 for 0 or a
/// non-finite `x`).
#[inline]
pub(crate) fn exponent<T: Real>(x: T) -> i32 {
    let v = x.to_f64().abs();
    if !(v > 0.0 && v.is_finite()) {
        return 0;
    }
    let bits = v.to_bits();
    let biased = (bits >> 52) as i32;
    if biased == 0 {
        // f64 subnormal (only an f64 input can be one): normalize first.
        let w = (v * pow2_f64(64)).to_bits();
        ((w >> 52) as i32) - 1023 - 64
    } else {
        biased - 1023
    }
}

/// Frobenius norm without overflow or underflow of the squares: the matrix is brought to unit
/// scale by a power of two first when its largest entry is far from 1.
pub(crate) fn fro<T: Real, const R: usize, const C: usize>(m: &SMatrix<T, R, C>) -> T {
    let big = max_abs(m);
    if big == T::zero() || !big.is_finite() {
        return big;
    }
    let e = exponent(big);
    let safe = step_bits::<T>() / 4;
    if e.abs() <= safe {
        m.norm()
    } else {
        ldexp(ldexp_matrix(m, -e).norm(), e)
    }
}

/// A matrix stored as `mantissa * 2^exp` with the largest mantissa entry in `[1, 2)`, or the
/// zero matrix (`exp = 0`, `zero = true`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Scaled<T, const R: usize, const C: usize> {
    /// The entries divided by `2^exp`.
    pub(crate) m: SMatrix<T, R, C>,
    /// The binary exponent.
    pub(crate) exp: i32,
    /// Whether every entry is 0.
    pub(crate) zero: bool,
}

impl<T: Real, const R: usize, const C: usize> Scaled<T, R, C> {
    /// Splits a finite matrix exactly into mantissa and exponent.
    pub(crate) fn new(x: &SMatrix<T, R, C>) -> Self {
        let big = max_abs(x);
        if big == T::zero() {
            return Self {
                m: *x,
                exp: 0,
                zero: true,
            };
        }
        let exp = exponent(big);
        Self {
            m: ldexp_matrix(x, -exp),
            exp,
            zero: false,
        }
    }

    /// The same split with an even exponent (largest mantissa entry in `[1, 4)`), so that a
    /// square root of the scale is again a power of two.
    pub(crate) fn new_even(x: &SMatrix<T, R, C>) -> Self {
        let mut s = Self::new(x);
        if s.exp % 2 != 0 {
            s.exp -= 1;
            s.m *= T::c(2.0);
        }
        s
    }
}

/// Symplectic balancing of the Hamiltonian `[[A, -G], [-Q, -A^T]]` by the state scaling
/// `x = D x~`, `D = diag(2^e_i)`:
///
/// ```text
/// A~ = D^-1 A D,   G~ = D^-1 G D^-1,   Q~ = D Q D,   P = D^-1 P~ D^-1
/// ```
///
/// which is the similarity `diag(D, D^-1)` of the Hamiltonian, so its eigenvalues (and the
/// closed-loop ones) are unchanged and nothing is rounded. Osborne's iteration as in LAPACK
/// `xGEBAL`, with the factor of state `i` shared by rows/columns `i` and `N + i`: row `i` of
/// the Hamiltonian is `[A_i., -G_i.]` and its column `i` is `[A_.i; -Q_.i]` (row and column
/// `N + i` repeat them), so `d_i` balances `r = sum_{j != i} |A_ij| + sum_j |G_ij|` against
/// `c = sum_{j != i} |A_ji| + sum_j |Q_ij|`, moving them to about `sqrt(r c)`. A step is taken
/// only if it cuts `r + c` by 5 % (counting the diagonal `G_ii / d^2`, `Q_ii d^2` exactly),
/// at most `BALANCE_SWEEPS` sweeps. Rows or columns that are zero are left alone.
///
/// Returns the exponents `e_i`; `a`, `g`, `q` are replaced by the balanced matrices.
#[allow(clippy::needless_range_loop)]
pub(crate) fn balance<T: Real, const N: usize>(
    a: &mut SMatrix<T, N, N>,
    g: &mut SMatrix<T, N, N>,
    q: &mut SMatrix<T, N, N>,
) -> [i32; N] {
    let mut e = [0i32; N];
    let gain = T::c(0.95);
    for _ in 0..BALANCE_SWEEPS {
        let mut changed = false;
        for i in 0..N {
            let (mut ra, mut ca) = (T::zero(), T::zero());
            for j in 0..N {
                if j != i {
                    ra += a[(i, j)].abs() + g[(i, j)].abs();
                    ca += a[(j, i)].abs() + q[(i, j)].abs();
                }
            }
            let (gii, qii) = (g[(i, i)].abs(), q[(i, i)].abs());
            let (r, c) = (ra + gii, ca + qii);
            if !(r > T::zero() && c > T::zero()) {
                continue;
            }
            // d = 2^k: r / d = c d for the off-diagonal sums, r / d^2 = c d^2 when the
            // diagonal G_ii, Q_ii dominate; the better of the two (and their midpoint).
            let k1 = (exponent(r) - exponent(c)) / 2;
            if k1 == 0 {
                continue;
            }
            let cost =
                |k: i32| ldexp(ra, -k) + ldexp(gii, -2 * k) + ldexp(ca, k) + ldexp(qii, 2 * k);
            let (mut k, mut new) = (0, r + c);
            for cand in [k1, k1 / 2, (3 * k1) / 4] {
                let f = cost(cand);
                if cand != 0 && f < new {
                    (k, new) = (cand, f);
                }
            }
            if k == 0 || !(new < gain * (r + c)) {
                continue;
            }
            for j in 0..N {
                a[(i, j)] = ldexp(a[(i, j)], -k);
                a[(j, i)] = ldexp(a[(j, i)], k);
                g[(i, j)] = ldexp(g[(i, j)], -k);
                g[(j, i)] = ldexp(g[(j, i)], -k);
                q[(i, j)] = ldexp(q[(i, j)], k);
                q[(j, i)] = ldexp(q[(j, i)], k);
            }
            e[i] += k;
            changed = true;
        }
        if !changed {
            break;
        }
    }
    e
}

/// Cap on balancing sweeps. Each step moves a factor to within a factor of 2 of its balance
/// point, so a few sweeps suffice; LAPACK's loop typically ends after 2 to 5.
const BALANCE_SWEEPS: usize = 16;

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix2;

    #[test]
    fn exponent_and_ldexp_are_exact() {
        assert_eq!(exponent(1.0f64), 0);
        assert_eq!(exponent(1.5f64), 0);
        assert_eq!(exponent(0.75f64), -1);
        assert_eq!(exponent(1e-310f64), -1030);
        assert_eq!(exponent(f64::MAX), 1023);
        assert_eq!(exponent(3.0e-39f32), -128);
        assert_eq!(ldexp(3.0f64, -1075 + 2), 3.0 * 2f64.powi(-1073));
        assert_eq!(ldexp(1.0f32, 127), 2f32.powi(127));
        assert_eq!(ldexp(ldexp(1.25f32, -140), 140), 1.25);
        assert_eq!(ldexp(ldexp(1.25f64, 2000), -2000), f64::INFINITY);
        assert_eq!(ldexp(ldexp(1.25f64, 1000), -1000), 1.25);
    }

    #[test]
    fn fro_does_not_underflow_or_overflow() {
        let m = Matrix2::<f64>::new(3e-200, 4e-200, 0.0, 0.0);
        assert!((fro(&m) / 5e-200 - 1.0).abs() < 1e-15);
        let m = Matrix2::<f64>::new(3e200, 4e200, 0.0, 0.0);
        assert!((fro(&m) / 5e200 - 1.0).abs() < 1e-15);
        let m = Matrix2::new(3e-30f32, 4e-30, 0.0, 0.0);
        assert!((fro(&m) / 5e-30 - 1.0).abs() < 1e-6);
    }

    #[test]
    fn scaled_splits_exactly() {
        let x = Matrix2::new(3e-300, -1e-301, 0.0, 2.5e-300);
        let s = Scaled::new(&x);
        assert!(max_abs(&s.m) >= 1.0 && max_abs(&s.m) < 2.0);
        assert_eq!(ldexp_matrix(&s.m, s.exp), x);
        let s = Scaled::new_even(&x);
        assert_eq!(s.exp % 2, 0);
        assert_eq!(ldexp_matrix(&s.m, s.exp), x);
        assert!(Scaled::new(&Matrix2::<f64>::zeros()).zero);
    }

    #[test]
    fn balancing_is_a_similarity_of_the_hamiltonian() {
        // A well-scaled problem written with its first state in units 2^20 too small.
        let d0 = Matrix2::new(ldexp(1.0, 20), 0.0, 0.0, 1.0);
        let d0i = Matrix2::new(ldexp(1.0, -20), 0.0, 0.0, 1.0);
        let a0 = d0i * Matrix2::new(-1.0, 1.0, 0.5, -2.0) * d0;
        let g0 = d0i * Matrix2::new(1.0, 0.25, 0.25, 1.0) * d0i;
        let q0 = d0 * Matrix2::new(2.0, 0.0, 0.0, 1.0) * d0;
        let (mut a, mut g, mut q) = (a0, g0, q0);
        let e = balance(&mut a, &mut g, &mut q);
        let d = Matrix2::new(ldexp(1.0, e[0]), 0.0, 0.0, ldexp(1.0, e[1]));
        let di = Matrix2::new(ldexp(1.0, -e[0]), 0.0, 0.0, ldexp(1.0, -e[1]));
        assert_eq!(a, di * a0 * d);
        assert_eq!(g, di * g0 * di);
        assert_eq!(q, d * q0 * d);
        // The badly scaled state is brought back to the scale of the other one.
        assert!(
            max_abs(&a) <= 8.0 && max_abs(&g) <= 8.0 && max_abs(&q) <= 8.0,
            "{e:?}"
        );
    }
}
