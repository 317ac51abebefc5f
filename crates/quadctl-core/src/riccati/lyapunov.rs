//! Cayley-transform tools on `N x N` matrices: a Hurwitz certificate without eigenvalues and
//! the squared Smith iteration for the Lyapunov equation of a Newton-Kleinman step.

use core::f64::consts::E;

use nalgebra::SMatrix;

use super::linalg::{all_finite, exceeds, inverse, mul, symmetrize};
use super::scale::fro;
use crate::Real;

/// Cap on squarings of the Cayley transform `T` of a Hurwitz matrix: the largest `j` with
/// `2^j sqrt(EPS) <= ln 2` (25 in f64, 11 in f32).
///
/// `||T^(2^j)|| <= 1/2` proves `rho(T) <= 2^(-2^-j) ~ 1 - ln 2 / 2^j`. Round-off perturbs the
/// eigenvalues of the computed `T` by about `cond * EPS`, so a certificate for a radius closer
/// to 1 than `sqrt(EPS)` would be an artefact (an eigenvalue at 0 or on the imaginary axis maps
/// to `|t| = 1 +- EPS`, which enough squarings would send to 0). The certified margin is
/// `1 - rho(T) >= sqrt(EPS)`: closed-loop eigenvalues `lambda` with
/// `|lambda - gamma| / |lambda + gamma| > 1 - sqrt(EPS)` (damping ratios below about
/// `sqrt(EPS)`, or moduli more than `1 / sqrt(EPS)` away from the shift) are not certified.
pub(crate) fn max_squarings<T: Real>() -> usize {
    let ln2 = T::c(core::f64::consts::LN_2);
    let root_eps = T::EPS.sqrt();
    let mut scale = T::one();
    let mut j = 0;
    while j < 64 && scale * T::c(2.0) * root_eps <= ln2 {
        scale *= T::c(2.0);
        j += 1;
    }
    j
}

/// Factors tried on the shift when `A - gamma I` is singular (`gamma` an eigenvalue of `A`).
const SHIFT_FACTORS: [f64; 3] = [1.0, E, 1.0 / E];

/// Cayley transform `T = (A - gamma I)^-1 (A + gamma I) = I + 2 gamma (A - gamma I)^-1`,
/// also returning `(A - gamma I)^-1` and the shift used.
///
/// `gamma` should be near the geometric mean of the eigenvalue moduli of `A` (the SDA's shift
/// is: it was chosen for the same closed loop); it is moved by `e` or `1/e` if `A - gamma I`
/// is singular. `None` if no shift works or a result is not finite.
fn cayley<T: Real, const N: usize>(
    a: &SMatrix<T, N, N>,
    gamma: T,
) -> Option<(SMatrix<T, N, N>, SMatrix<T, N, N>, T)> {
    if !(gamma.is_finite() && gamma > T::zero()) {
        return None;
    }
    let id = SMatrix::<T, N, N>::identity();
    for f in SHIFT_FACTORS {
        let g = gamma * T::c(f);
        let Some(inv) = inverse(&(a - id * g)) else {
            continue;
        };
        let t = id + inv * (g + g);
        if all_finite(&t) {
            return Some((t, inv, g));
        }
    }
    None
}

/// Whether every eigenvalue of `a` has a negative real part, decided without eigenvalues.
///
/// ```text
/// A Hurwitz  <=>  rho(T) < 1,  T = (A - gamma I)^-1 (A + gamma I),  any gamma > 0
/// ||T^(2^j)||_F <= 1/2 for some j  =>  rho(T) <= 2^(-2^-j) < 1
/// ```
/// `T` is squared until its Frobenius norm drops to `1/2` (certified), becomes non-finite
/// (an eigenvalue outside the unit disc: not Hurwitz) or [`max_squarings`] pass (eigenvalues
/// on or numerically on the imaginary axis: not certified).
/// Any shift `gamma > 0` gives a valid certificate; one near the eigenvalue moduli of `a`
/// needs the fewest squarings.
pub(crate) fn is_hurwitz<T: Real, const N: usize>(a: &SMatrix<T, N, N>, gamma: T) -> bool {
    let Some((mut t, _, _)) = cayley(a, gamma) else {
        return false;
    };
    let half = T::c(0.5);
    for j in 0..=max_squarings::<T>() {
        let n = t.norm();
        if !n.is_finite() {
            return false;
        }
        if n <= half {
            return true;
        }
        if j < max_squarings::<T>() {
            t = mul(&t, &t);
        }
    }
    false
}

/// Lyapunov certificate that `a` is Hurwitz, given a candidate `P`:
///
/// ```text
/// P > 0  and  M = -(A^T P + P A) > 0   =>   A Hurwitz   (V = x^T P x decreases strictly)
/// ```
/// both tested by Cholesky with margins above round-off: `4 N EPS max_i P_ii` for `P`, and for
/// `M` the evaluation bound `2 N EPS ||A||_F ||P||_F` doubled. For the stabilizing Riccati
/// solution, `M = Q + P G P` up to the residual, so this holds whenever `Q > 0`; when it does
/// not (singular `Q`), `false` only means "no certificate here": use [`is_hurwitz`].
pub(crate) fn lyapunov_certificate<T: Real, const N: usize>(
    a: &SMatrix<T, N, N>,
    p: &SMatrix<T, N, N>,
) -> bool {
    let n = T::c(N as f64);
    let mut max_diag = T::zero();
    for i in 0..N {
        max_diag = max_diag.max(p[(i, i)]);
    }
    let ap = mul(&a.transpose(), p);
    let m = -(ap + ap.transpose());
    let tol_m = T::c(4.0) * n * T::EPS * fro(a) * fro(p);
    exceeds(p, T::c(4.0) * n * T::EPS * max_diag) && tol_m.is_finite() && exceeds(&m, tol_m)
}

/// Solves the Lyapunov equation `A^T X + X A + C = 0` for a Hurwitz `A` and symmetric `C`
/// by the squared Smith iteration (Smith 1968; the SDA with `G = 0`):
///
/// ```text
/// T = (A - gamma I)^-1 (A + gamma I),  C_gamma = 2 gamma (A - gamma I)^-T C (A - gamma I)^-1
/// X = sum_j (T^T)^j C_gamma T^j:   X_0 = C_gamma, X_{k+1} = X_k + T_k^T X_k T_k, T_{k+1} = T_k^2
/// ```
/// Stops once `||T_{k+1}||_F^2 <= EPS` (the remaining terms are below round-off), at most 64
/// squarings. `None` if `A` is not certified Hurwitz (the norm must reach `1/2` within
/// [`max_squarings`], as in [`is_hurwitz`]) or a result is not finite.
pub(crate) fn lyapunov<T: Real, const N: usize>(
    a: &SMatrix<T, N, N>,
    c: &SMatrix<T, N, N>,
    gamma: T,
) -> Option<SMatrix<T, N, N>> {
    let (mut t, inv, gamma) = cayley(a, gamma)?;
    let mut x = symmetrize(&(mul(&mul(&inv.transpose(), c), &inv) * (gamma + gamma)));
    let half = T::c(0.5);
    let small = T::EPS.sqrt();
    let mut certified = false;
    let cap = max_squarings::<T>();
    for j in 0..64 {
        x += symmetrize(&mul(&mul(&t.transpose(), &x), &t));
        t = mul(&t, &t);
        let n = t.norm();
        if !(n.is_finite() && all_finite(&x)) {
            return None;
        }
        certified |= n <= half && j < cap;
        if !certified && j >= cap {
            return None;
        }
        if n <= small {
            return if certified { Some(x) } else { None };
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix2;

    /// Round-off allowance for a well-conditioned 2x2 Lyapunov solve in f64.
    const LYAP_TOL: f64 = 1e-13;

    #[test]
    fn hurwitz_classifies() {
        for gamma in [1e-3, 1.0, 1e3] {
            assert!(is_hurwitz(&Matrix2::new(-1.0, 5.0, 0.0, -2.0), gamma));
            assert!(is_hurwitz(&Matrix2::new(-1e-3, 1.0, -1.0, -1e-3), gamma));
            assert!(is_hurwitz(&Matrix2::new(-1e4, 0.0, 0.0, -1e-2), gamma));
            assert!(!is_hurwitz(&Matrix2::new(1.0, 0.0, 0.0, -1.0), gamma));
            assert!(!is_hurwitz(&Matrix2::new(0.0, 1.0, -1.0, 0.0), gamma));
            assert!(!is_hurwitz(&Matrix2::new(0.0, 1.0, 0.0, -1.0), gamma));
            assert!(!is_hurwitz(&Matrix2::new(1e-3, 1.0, -1.0, 1e-3), gamma));
            assert!(!is_hurwitz(&Matrix2::new(f64::NAN, 0.0, 0.0, -1.0), gamma));
        }
        // A shift equal to an eigenvalue is moved, not trusted.
        assert!(!is_hurwitz(&Matrix2::new(2.0, 0.0, 0.0, -1.0), 2.0));
        assert!(is_hurwitz(&Matrix2::new(-2.0, 0.0, 0.0, -1.0), 2.0));
    }

    #[test]
    fn lyapunov_certificate_needs_both_definite() {
        let a = Matrix2::new(-1.0, 2.0, -0.5, -3.0);
        let x = lyapunov(&a, &Matrix2::identity(), 2.0).expect("Hurwitz");
        assert!(lyapunov_certificate(&a, &x));
        // P = I does not certify this A (A^T + A is indefinite), though A is Hurwitz.
        let b = Matrix2::new(-1.0, 10.0, 0.0, -1.0);
        assert!(!lyapunov_certificate(&b, &Matrix2::identity()));
        assert!(is_hurwitz(&b, 1.0));
        // An unstable A has no certificate with any P.
        let u = Matrix2::new(1.0, 0.0, 0.0, -1.0);
        assert!(!lyapunov_certificate(&u, &Matrix2::identity()));
        assert!(!lyapunov_certificate(
            &u,
            &Matrix2::new(1.0, 0.0, 0.0, 1e-9)
        ));
    }

    #[test]
    fn lyapunov_solves_and_refuses_unstable() {
        let a = Matrix2::new(-1.0, 2.0, -0.5, -3.0);
        let c = Matrix2::new(2.0, 0.5, 0.5, 1.0);
        let x = lyapunov(&a, &c, 2.0).expect("Hurwitz");
        let r = a.transpose() * x + x * a + c;
        assert!(r.norm() <= LYAP_TOL * c.norm());
        assert!(lyapunov(&Matrix2::new(1.0, 0.0, 0.0, -1.0), &c, 1.0).is_none());
        assert!(lyapunov(&Matrix2::new(0.0, 1.0, -1.0, 0.0), &c, 1.0).is_none());
    }
}
