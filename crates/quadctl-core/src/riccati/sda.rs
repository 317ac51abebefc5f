//! The structure-preserving doubling algorithm (SDA) of Chu, Fan & Lin (2005) on `N x N`
//! blocks. See the module documentation of [`crate::riccati`] for the equations.

use core::f64::consts::E;

use nalgebra::SMatrix;

use super::linalg::{all_finite, inverse, max_abs, mul, solve2, symmetrize};
use super::lyapunov::max_squarings;
use super::scale::{exponent, ldexp};
use crate::{Real, RiccatiError};

/// Cap on doubling steps: [`max_squarings`] + 6 (31 in f64, 17 in f32).
///
/// Step `k` leaves an error of about `rho^(2^(k+1))`, `rho` the spectral radius of the
/// Cayley transform of the closed loop. The post-check certifies a Hurwitz closed loop only for
/// `rho <= 1 - sqrt(EPS)` (see [`max_squarings`]); for those, `2^(k+1) >= ln(1/EPS) / sqrt(EPS)`
/// steps reach round-off, which is `k = max_squarings + 6`. Running longer could only
/// produce a solution that the post-check refuses; hitting the cap means Hamiltonian
/// eigenvalues on (or numerically on) the imaginary axis.
fn max_iter<T: Real>() -> usize {
    max_squarings::<T>() + 6
}

/// Factors tried on the first shift when `A - gamma I` is ill-conditioned (an eigenvalue of
/// `A` close to `gamma`).
const GAMMA_FACTORS: [f64; 4] = [1.0, E, 1.0 / E, E * E];

/// Shift of the Cayley transform.
///
/// The doubling error after `k` steps is about `rho^(2^(k+1))` with
/// `rho = max_i |lambda_i - gamma| / |lambda_i + gamma|` over the closed-loop eigenvalues
/// `lambda_i`, so `gamma` is best near their geometric mean. Those are unknown before the solve;
/// `||A||_F / sqrt(N)` (the RMS singular value) estimates the open-loop scale and
/// `sqrt(||G||_F ||Q||_F) / sqrt(N)` the scale of the fastest mode the weights create (exact
/// for the scalar CARE; for the double integrator with `Q = I` it is the fast mode
/// `(1 / gamma_R)^(1/2)` scaled by `2^-1/4`), and `gamma` is their geometric mean. A factor
/// of 4 off costs about 2 steps.
fn initial_gamma<T: Real, const N: usize>(
    a: &SMatrix<T, N, N>,
    g: &SMatrix<T, N, N>,
    q: &SMatrix<T, N, N>,
) -> T {
    let root_n = T::c(N as f64).sqrt();
    let na = a.norm() / root_n;
    let coupling = (g.norm() * q.norm()).sqrt() / root_n;
    let zero = T::zero();
    let gamma = if na > zero && coupling > zero {
        (na * coupling).sqrt()
    } else if na > zero {
        na
    } else if coupling > zero {
        coupling
    } else {
        T::one()
    };
    if gamma.is_finite() && gamma > zero {
        gamma
    } else {
        T::one()
    }
}

/// Geometric mean of the moduli of the eigenvalues of the Hamiltonian
/// `H = [[A, -G], [-Q, -A^T]]`, i.e. of the closed-loop eigenvalues `lambda_i`:
///
/// ```text
/// eig(H) = {lambda_i, -lambda_i},   |det H|^(1/2N) = (prod_i |lambda_i|)^(1/N)
/// ```
/// the best shift when the closed-loop moduli spread symmetrically about it (exact for
/// `N = 1` and for the double integrator, whose two closed-loop poles it balances). `det H`
/// comes from Gaussian elimination with partial pivoting on the `2N x 2N` matrix, held as
/// `N`-blocks, its pivots accumulated as mantissa and exponent so that the product can neither
/// overflow nor underflow. `None` if `H` is singular (an eigenvalue at 0: no stabilizing
/// solution exists, and any shift serves to find that out).
#[allow(clippy::needless_range_loop)]
// Out of line (it runs once per solve): its cost shows apart in a profile.
#[inline(never)]
pub(crate) fn hamiltonian_mean<T: Real, const N: usize>(
    a: &SMatrix<T, N, N>,
    g: &SMatrix<T, N, N>,
    q: &SMatrix<T, N, N>,
) -> Option<T> {
    let zero = T::zero();
    // h[cb][j][rb][i]: entry (rb N + i, cb N + j) of H.
    let mut h = [[[[zero; N]; 2]; N]; 2];
    for j in 0..N {
        for i in 0..N {
            h[0][j][0][i] = a[(i, j)];
            h[1][j][0][i] = -g[(i, j)];
            h[0][j][1][i] = -q[(i, j)];
            h[1][j][1][i] = -a[(j, i)];
        }
    }
    let (mut mant, mut ex) = (T::one(), 0i32);
    for k in 0..2 * N {
        let (kb, kk) = (k / N, k % N);
        let mut piv = (kb, kk);
        let mut best = zero;
        for rb in kb..2 {
            let start = if rb == kb { kk } else { 0 };
            for i in start..N {
                let v = h[kb][kk][rb][i].abs();
                if v > best {
                    best = v;
                    piv = (rb, i);
                }
            }
        }
        if !(best > zero && best.is_finite()) {
            return None;
        }
        if piv != (kb, kk) {
            for cb in 0..2 {
                for j in 0..N {
                    let t = h[cb][j][kb][kk];
                    h[cb][j][kb][kk] = h[cb][j][piv.0][piv.1];
                    h[cb][j][piv.0][piv.1] = t;
                }
            }
        }
        let pivot = h[kb][kk][kb][kk];
        mant *= pivot.abs();
        let e = exponent(mant);
        mant = ldexp(mant, -e);
        ex += e;
        // Multipliers below the pivot (zero on and above it).
        let mut l = [[zero; N]; 2];
        for rb in kb..2 {
            let start = if rb == kb { kk + 1 } else { 0 };
            for i in start..N {
                l[rb][i] = h[kb][kk][rb][i] / pivot;
            }
        }
        for cb in kb..2 {
            let start = if cb == kb { kk + 1 } else { 0 };
            for j in start..N {
                let u = h[cb][j][kb][kk];
                for rb in 0..2 {
                    for i in 0..N {
                        h[cb][j][rb][i] -= l[rb][i] * u;
                    }
                }
            }
        }
    }
    let log2_det = T::c(ex as f64) + mant.log2();
    let mean = T::c(2.0).powf(log2_det / T::c((2 * N) as f64));
    (mean.is_finite() && mean > zero).then_some(mean)
}

/// `(A - gamma I)^-1` for a shift that keeps `A - gamma I` well-conditioned: the first of
/// `GAMMA_FACTORS * gamma_0` with Frobenius condition number below `EPS^-1/2`, else the best.
// Out of line, as `hamiltonian_mean`.
#[inline(never)]
fn shifted_inverse<T: Real, const N: usize>(
    a: &SMatrix<T, N, N>,
    gamma0: T,
) -> Option<(T, SMatrix<T, N, N>)> {
    let cond_ok = T::one() / T::EPS.sqrt();
    let mut best: Option<(T, T, SMatrix<T, N, N>)> = None;
    for f in GAMMA_FACTORS {
        let gamma = gamma0 * T::c(f);
        let a_g = a - SMatrix::<T, N, N>::identity() * gamma;
        let Some(inv) = inverse(&a_g) else { continue };
        let cond = a_g.norm() * inv.norm();
        if !cond.is_finite() {
            continue;
        }
        if cond <= cond_ok {
            return Some((gamma, inv));
        }
        if best.as_ref().is_none_or(|(c, _, _)| cond < *c) {
            best = Some((cond, gamma, inv));
        }
    }
    best.map(|(_, gamma, inv)| (gamma, inv))
}

/// Result of a converged doubling run.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SdaSolution<T, const N: usize> {
    /// The limit of `H_k`: the stabilizing solution if one exists (symmetrized).
    pub(crate) x: SMatrix<T, N, N>,
    /// The shift `gamma` that was used.
    pub(crate) gamma: T,
    /// Doubling steps taken (read by the tests).
    #[allow(dead_code)]
    pub(crate) iterations: usize,
}

/// Relative change of `H_k` below which the doubling stops: `sqrt(EPS)`.
///
/// Convergence is quadratic: `||H_k - P|| ~ c rho^(2^(k+1))` with `c >= ||P||` (the error of
/// `H_0` is of the size of `P`), so the step that changes `H` by `delta ||H||` leaves an error
/// of about `(delta ||H||)^2 / c <= delta^2 ||H||`. Stopping at `delta <= sqrt(EPS)` leaves
/// at most about `EPS`: the step that would follow only adds round-off. (For Jordan blocks the
/// constant grows like `2^k`, a few bits.) The residual post-check, with a Newton step if
/// needed, covers what this estimate misses.
fn stop_tol<T: Real>() -> T {
    T::EPS.sqrt()
}

/// Runs the SDA on `A^T X + X A - X G X + Q = 0` with `G`, `Q` symmetric PSD.
///
/// Errors with [`RiccatiError::NoConvergence`] if no usable shift exists, an iterate becomes
/// non-finite, or [`max_iter`] steps pass without convergence.
pub(crate) fn sda<T: Real, const N: usize>(
    a: &SMatrix<T, N, N>,
    g: &SMatrix<T, N, N>,
    q: &SMatrix<T, N, N>,
) -> Result<SdaSolution<T, N>, RiccatiError> {
    let id = SMatrix::<T, N, N>::identity();
    let gamma0 = hamiltonian_mean(a, g, q).unwrap_or_else(|| initial_gamma(a, g, q));
    let (gamma, a_inv) = shifted_inverse(a, gamma0).ok_or(RiccatiError::NoConvergence)?;
    let two_gamma = gamma + gamma;

    // Initial SSF-I pencil from the Cayley transform (see the module doc):
    // Ghat = A_g^-1 G A_g^-T, W = I + Ghat Q,
    // E_0 = I + 2 gamma W^-1 A_g^-1, G_0 = 2 gamma W^-1 Ghat, H_0 = 2 gamma A_g^-T Q W^-1 A_g^-1.
    let g_hat = symmetrize(&mul(&mul(&a_inv, g), &a_inv.transpose()));
    let w = id + mul(&g_hat, q);
    let (y1, y2) = solve2(&w, &a_inv, &g_hat).ok_or(RiccatiError::NoConvergence)?;
    let mut e = id + y1 * two_gamma;
    let mut gk = symmetrize(&(y2 * two_gamma));
    let mut hk = symmetrize(&(mul(&mul(&a_inv.transpose(), q), &y1) * two_gamma));
    if !(all_finite(&e) && all_finite(&gk) && all_finite(&hk)) {
        return Err(RiccatiError::NoConvergence);
    }

    let tol = stop_tol::<T>();
    for k in 0..max_iter::<T>() {
        // E_{k+1} = E_k (I + G_k H_k)^-1 E_k
        // G_{k+1} = G_k + E_k (I + G_k H_k)^-1 G_k E_k^T
        // H_{k+1} = H_k + E_k^T H_k (I + G_k H_k)^-1 E_k = H_k + [(I + G_k H_k)^-1 E_k]^T H_k E_k
        let w = id + mul(&gk, &hk);
        let Some((y1, y2)) = solve2(&w, &e, &mul(&gk, &e.transpose())) else {
            return Err(RiccatiError::NoConvergence);
        };
        let dh = symmetrize(&mul(&y1.transpose(), &mul(&hk, &e)));
        gk = symmetrize(&(gk + mul(&e, &y2)));
        e = mul(&e, &y1);
        hk += dh;
        // A non-finite E or G shows up in H (and W) one step later.
        // Largest entries, not Frobenius norms: their squares could underflow (a P of 1e-200).
        let dn = max_abs(&dh);
        let hn = max_abs(&hk);
        if !(dn.is_finite() && hn.is_finite()) {
            return Err(RiccatiError::NoConvergence);
        }
        // Converged when the change is small next to H and E_{k+1} is small: the next
        // change is about E^T H E, so with |E| <= sqrt(EPS) every part of H is settled to
        // about EPS of its own size. The change alone is not enough: an unstable mode that
        // the cost barely sees starts with H ~ Q (tiny) and grows by squaring to its large
        // P, and while it is small its change is negligible next to the other modes' H.
        if dn <= tol * hn && max_abs(&e) <= tol {
            return Ok(SdaSolution {
                x: hk,
                gamma,
                iterations: k + 1,
            });
        }
    }
    Err(RiccatiError::NoConvergence)
}
