//! Offline, allocation-free solver of the continuous algebraic Riccati equation (CARE)
//!
//! ```text
//! A^T P + P A - P G P + Q = 0,   G = B R^-1 B^T,   A - B K Hurwitz,   K = R^-1 B^T P
//! ```
//!
//! for the stabilizing `P` (the paper's ARE (20) for `P_z`, its 4x4 counterpart for `P_p`, and
//! the LQR baseline). Sizes are const generics (`N` states, `M` inputs; tested up to 12 x 4);
//! everything works on `N x N` blocks on the stack, so nothing allocates and the solver runs
//! under `no_std`. Every loop has a fixed cap, and every failure is a typed [`RiccatiError`]:
//! the solver never returns a `P` it has not checked.
//!
//! # Method: structure-preserving doubling (SDA)
//!
//! E. K.-W. Chu, H.-Y. Fan, W.-W. Lin, "A structure-preserving doubling algorithm for
//! continuous-time algebraic Riccati equations", Linear Algebra Appl. 396 (2005) 55-80.
//!
//! The stabilizing solution spans the stable invariant subspace of the Hamiltonian,
//! `H [I; P] = [I; P] S`, `S = A - G P`. A Cayley transform with a shift `gamma > 0` maps the
//! stable eigenvalues into the unit disc, `T = (S - gamma I)^-1 (S + gamma I)`, `rho(T) < 1`, and
//! puts the pencil in the standard symplectic form `[[E, 0], [-H, I]] - lambda [[I, G], [0, E^T]]`
//! with `N x N` blocks:
//!
//! ```text
//! A_g = A - gamma I,  Ghat = A_g^-1 G A_g^-T,  W = I + Ghat Q       (W is invertible: Ghat, Q PSD)
//! E_0 = I + 2 gamma W^-1 A_g^-1
//! G_0 = 2 gamma W^-1 Ghat
//! H_0 = 2 gamma A_g^-T Q W^-1 A_g^-1
//! ```
//!
//! (the paper's `E_0 = I + 2 gamma U^-1`, `G_0 = 2 gamma U^-1 G A_g^-T`,
//! `H_0 = 2 gamma U^-T Q A_g^-1` with `U = A_g + G A_g^-T Q = A_g W`). Doubling then squares the
//! pencil:
//!
//! ```text
//! E_{k+1} = E_k (I + G_k H_k)^-1 E_k
//! G_{k+1} = G_k + E_k (I + G_k H_k)^-1 G_k E_k^T
//! H_{k+1} = H_k + E_k^T H_k (I + G_k H_k)^-1 E_k        H_k -> P,  ||H_k - P|| = O(rho(T)^(2^(k+1)))
//! ```
//!
//! * Shift: the geometric mean of the closed-loop eigenvalue moduli, `|det H|^(1/2N)`
//!   (`H = [[A, -G], [-Q, -A^T]]` has the eigenvalues `+-lambda_i`), from Gaussian
//!   elimination on `H` with the pivots' exponents summed, so that it can neither overflow nor
//!   underflow; exact for `N = 1` and for the double integrator. It is moved by a factor `e`,
//!   `1/e` or `e^2` if `A - gamma I` is ill-conditioned.
//! * Linear algebra: Gaussian elimination with partial pivoting on the column arrays (both
//!   right-hand sides of `(I + G_k H_k) [Y1 Y2] = [E_k, G_k E_k^T]` in one pass), nalgebra's
//!   fixed-size products; no inverse of `I + G_k H_k` is formed.
//! * Convergence test: `max|H_{k+1} - H_k| <= sqrt(EPS) max|H_{k+1}|` and
//!   `max|E_{k+1}| <= sqrt(EPS)`. The next change is about `E^T H E`, so every part of `H` is
//!   then settled to about `EPS` of its own size; the change alone would stop while an unstable
//!   mode that the cost barely sees is still growing from `H ~ Q` to its large `P`. Cap:
//!   `j_max + 6` steps (31 in f64, 17 in f32), `j_max` the squaring cap of the Hurwitz
//!   certificate below. Typical counts: 5-9 steps on the paper's double integrators, 10 on the
//!   12-state quadrotor.
//! * Refinement (Newton-Kleinman, at most 6 steps): taken while the componentwise residual
//!   `omega` (below) exceeds 4 times the rounding level `(N + M + 4) EPS` of its evaluation; an
//!   iterate replaces the best one only if it halves the larger of `omega` and the norm-wise
//!   residual. The Lyapunov equation `(A - G P)^T D + D (A - G P) = -Res(P)` is solved by the
//!   squared Smith iteration (the SDA with `G = 0`).
//! * Fallback (regularized start): if the doubling fails, it is run again on `Q + c I`
//!   (`c ~ ||A||`) in the scale where `G ~ A`, and up to 40 Newton-Kleinman steps go from its
//!   solution to the true one. The doubling's `G_k` tends to the dual solution `Y` and
//!   `I + G_k H_k` to `I + Y P`; for an unstable mode that the cost barely sees `Y P ~ |A|^2 /
//!   (G Q)` is huge in any scale, rounding loses the `I`, and the doubling stalls. With
//!   `Q + c I` both are moderate, and Newton-Kleinman from a stabilizing start converges
//!   monotonically to the stabilizing solution (Kleinman 1968) without the dual.
//!
//! # Scale: the problem is solved in its own units
//!
//! Nothing above depends on the units of time, states and inputs, but floating point does: a
//! `Q` of `1e-300`, an `A` of `1e-20` next to a `B` of 1, or a state in micrometres next to one
//! in kilometres would underflow norms, defeat the shift or hide a mode. So the solver first
//! changes units, by powers of two only (exact; `riccati/problem.rs`): each input is split into
//! mantissa and exponent; `R` and `Q` are checked in equilibrated units; time is rescaled so
//! that the largest of `A`, `G`, `Q` is about 1; the state units are chosen by a symplectic
//! balancing of the Hamiltonian (Osborne's iteration, as LAPACK `xGEBAL`, with one factor per
//! state shared by its two rows), and the scale of `P` so that `G` and `Q` match. The answer
//! is brought back to the given units exactly; an answer whose largest entry overflows or
//! falls below the normal range of `T` is refused ([`RiccatiError::NotStabilizing`]).
//!
//! # Checks
//!
//! Before: all entries finite; `Q` symmetric (within `100 EPS ||Q||_1`, as SciPy) and PSD
//! (pivoted Cholesky of the equilibrated `Q`, tolerance `16 N EPS`); `R` symmetric and positive
//! definite (Cholesky of the equilibrated `R`, pivots above `M EPS`). If `Q` is singular,
//! `(A, Q)` must be detectable, decided as below for `(A^T, Q)`; a positive definite `Q` skips
//! this (detectability is then automatic), so the common path pays nothing for it.
//!
//! After, in the scaled units: both residuals at most `sqrt(EPS)`
//! ([`RiccatiError::NoConvergence`] otherwise), the norm-wise one
//!
//! ```text
//! ||A^T P + P A - P G P + Q||_F / (||A^T P||_F + ||P A||_F + ||P G P||_F + ||Q||_F)
//! ```
//! (which sees cancellation inside the terms) and the componentwise one
//!
//! ```text
//! omega = max_ij |Res_ij| / E_ij,   E = |A|^T |P| + |P| |A| + 2 (|P| |W|^T) |V|^T + |V| |V|^T + |Q|
//! ```
//! (`V = P W^T`, `G = W^T W`; entries with `E_ij` below `2^-600` (f64) or `2^-100` (f32) of
//! the largest count against that floor). `omega` does not change with diagonal changes of
//! units, so a part of `P` that is tiny next to the rest, and would pass the norm-wise test
//! however wrong, must be right too. Then `P` finite and symmetrized, and the closed loop
//! `A - B K` certified Hurwitz without eigenvalues ([`RiccatiError::NotStabilizing`]
//! otherwise), by either
//! * a Lyapunov certificate: `P > 0` and `-(A_cl^T P + P A_cl) > 0` (Cholesky, with margins
//!   above round-off); it holds whenever `Q > 0`, since then `-(A_cl^T P + P A_cl) = Q + P G P`
//!   up to the residual; or else
//! * `P` PSD (Cholesky of `P + 16 N EPS max|P_ij| I`) and the Cayley certificate: with
//!   `T = (A_cl - gamma I)^-1 (A_cl + gamma I)`, `||T^(2^j)||_F <= 1/2` for some `j <= j_max`
//!   proves `rho(T) <= 1 - ln 2 / 2^j < 1`, i.e. `A_cl` Hurwitz. `j_max` (25 in f64, 11 in
//!   f32) is the largest `j` with `2^j sqrt(EPS) <= ln 2`: a certified radius closer to 1 would
//!   be a rounding artefact (eigenvalues on the axis map to `|t| = 1 +- EPS`).
//!
//! Failures are classified only by proof, a PBH test done with orthogonal transformations
//! (`riccati/staircase.rs`): the controllability staircase separates the part of `(A, B)` the input
//! cannot reach, and [`RiccatiError::Unstabilizable`] is returned only if that part has an
//! eigenvalue with `Re >= -margin`, the margin being what rounding can have moved an eigenvalue
//! on the imaginary axis (0 for a mode no transformation mixed). Rank decisions are made
//! against the rounding each row has received, not the norm of `A`, so the verdict is the
//! same in every choice of units. The same test on `(A^T, Q)` decides
//! [`RiccatiError::Undetectable`] (checked first). Hamiltonian eigenvalues on the imaginary
//! axis are exactly the modes on the axis that the input cannot reach or the cost cannot see,
//! so they come out as one of the two. Everything else that fails is
//! [`RiccatiError::NoConvergence`] (or `NotStabilizing` when the iteration converged to an
//! uncertified closed loop).
//!
//! # Limits
//!
//! One Cayley shift serves all closed-loop eigenvalues, so their spread (largest over smallest
//! modulus) is bounded. On decoupled problems the adversarial sweep
//! (`tests/riccati_adversarial.rs`) solves spreads up to 1e9 (f64) and 1e3 (f32) and first
//! fails (`NoConvergence`) at about 9e9 and 1.4e4. On coupled ones the gain depends on the small
//! part of a `P` that is huge along the slow directions, and past spreads of about 1e6 (f64)
//! or 1e2-1e3 (f32) every answer found fails the residual test (`NoConvergence`); cheap
//! control of a long chain is the typical case. These are genuine failures of the iteration,
//! reported as such, never as an unverified `Ok`.

// NaN-safe tests are written `!(x <= tol)`, which is true for NaN (a plain `x > tol` is not):
// every check in this module must reject NaN, so the negated comparisons are deliberate.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod eig;
mod householder;
mod linalg;
mod lyapunov;
mod problem;
mod scale;
mod sda;
#[cfg(test)]
mod splitmix;
mod staircase;

use nalgebra::{Matrix2, SMatrix};

use crate::{Real, RiccatiError};
use linalg::{all_finite, cholesky, is_psd, is_symmetric, mul, solve, solve_lower, symmetrize};
use problem::{Branch, Input, Problem};
use scale::{Scaled, fro, ldexp_matrix};

/// Newton-Kleinman refinement steps at most (quadratic convergence: from a relative error
/// of 1e-3, which the SDA leaves on the worst-conditioned problems, 4 steps reach round-off).
const NEWTON_MAX_STEPS: usize = 6;

/// Newton-Kleinman steps at most from the regularized start ([`Branch::Regularized`]): the
/// iterates decrease monotonically and converge quadratically once close; the first steps
/// from a start far above the solution at least halve the distance.
const NEWTON_MAX_STEPS_FROM_START: usize = 40;

/// A Newton step is taken only while the componentwise residual (see [`Residual::omega`])
/// exceeds this multiple of the rounding level `(N + M + 4) EPS` of its own evaluation: at
/// that level a step only moves `P` by amplified noise. The SDA alone reaches it on
/// well-conditioned problems, which then pay for no Lyapunov solve.
const NOISE_MARGIN: f64 = 4.0;

/// A Newton iterate replaces the best one only if it cuts the residual at least by this
/// factor; a smaller gain near the rounding floor may come with a worse `P` (the step moves
/// `P` by amplified noise), so the iteration goes on from it but does not return it.
const NEWTON_MIN_GAIN: f64 = 0.5;

/// The floor of the componentwise residual, in bits below the largest bound: 600 in `f64`
/// (the test suite's unit-free errors use the same floor), 100 in `f32`.
pub(crate) fn omega_floor_bits<T: Real>() -> i32 {
    if T::EPS > T::c(1e-10) { 100 } else { 600 }
}

/// Relative residual above which a solution is rejected: `sqrt(EPS)`.
fn accept_tol<T: Real>() -> T {
    T::EPS.sqrt()
}

/// The LQR design: gain and Riccati solution.
///
/// ```text
/// u = -K x,   K = R^-1 B^T P,   A^T P + P A - P B R^-1 B^T P + Q = 0,   A - B K Hurwitz
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lqr<T, const N: usize, const M: usize> {
    /// State-feedback gain `K = R^-1 B^T P` (`M x N`, input units per state unit); the control
    /// is `u = -K x` and `A - B K` is Hurwitz.
    pub k: SMatrix<T, M, N>,
    /// Stabilizing CARE solution `P` (`N x N`, symmetric PSD, cost units per squared state
    /// unit): the optimal cost from `x0` is `x0^T P x0`.
    pub p: SMatrix<T, N, N>,
}

/// Solves `A^T P + P A - P B R^-1 B^T P + Q = 0` for the stabilizing `P`.
///
/// `A` is `N x N`, `B` is `N x M`, `Q` (`N x N`) symmetric positive semidefinite with `(A, Q)`
/// detectable, `R` (`M x M`) symmetric positive definite, `(A, B)` stabilizable. Returns `P`
/// symmetric PSD with `A - B R^-1 B^T P` certified Hurwitz, or the reason there is none (see
/// the module documentation for the method and every check). Never panics, never allocates.
pub fn solve_care<T: Real, const N: usize, const M: usize>(
    a: &SMatrix<T, N, N>,
    b: &SMatrix<T, N, M>,
    q: &SMatrix<T, N, N>,
    r: &SMatrix<T, M, M>,
) -> Result<SMatrix<T, N, N>, RiccatiError> {
    lqr(a, b, q, r).map(|s| s.p)
}

/// LQR gain `K = R^-1 B^T P` together with the stabilizing CARE solution `P`.
///
/// Same inputs, checks and errors as [`solve_care`]; `A - B K` is certified Hurwitz.
pub fn lqr<T: Real, const N: usize, const M: usize>(
    a: &SMatrix<T, N, N>,
    b: &SMatrix<T, N, M>,
    q: &SMatrix<T, N, N>,
    r: &SMatrix<T, M, M>,
) -> Result<Lqr<T, N, M>, RiccatiError> {
    if !(all_finite(a) && all_finite(b) && all_finite(q) && all_finite(r)) {
        return Err(RiccatiError::NonFinite);
    }
    let input = Input::new(a, b, q, r)?;
    if input.q_rank < N {
        // Detectability of (A, Q) = stabilizability of (A^T, Q).
        let (at, q_d) = input.for_detectability();
        if staircase::unstabilizable(&at, &q_d) == Some(true) {
            return Err(RiccatiError::Undetectable);
        }
    }
    let mut err = RiccatiError::NoConvergence;
    for &branch in input.branches() {
        let pr = input.problem(branch);
        match solve_scaled(&pr) {
            Ok(s) => return Ok(s),
            Err(e) => err = e,
        }
    }
    let (a_s, w_t) = input.for_stabilizability();
    if staircase::unstabilizable(&a_s, &w_t) == Some(true) {
        return Err(RiccatiError::Unstabilizable);
    }
    Err(err)
}

/// SDA, refinement and post-checks on the scaled problem (see [`problem`]).
fn solve_scaled<T: Real, const N: usize, const M: usize>(
    pr: &Problem<T, N, M>,
) -> Result<Lqr<T, N, M>, RiccatiError> {
    let (a, g, q, w) = (&pr.a, &pr.g, &pr.q, &pr.w);
    // The doubling: on the problem itself, or (regularized) on Q' + c I, c = ||A'||_max
    // (at least ||G'||_max), whose stabilizing solution is a stabilizing start.
    let regularized = pr.branch == Branch::Regularized;
    let sol = if regularized {
        let c = linalg::max_abs(a).max(linalg::max_abs(g));
        let c = if c > T::zero() { c } else { T::one() };
        sda::sda(a, g, &(q + SMatrix::identity() * c))
    } else {
        sda::sda(a, g, q)
    };
    let sol = sol?;
    let gamma = sol.gamma;
    // Newton-Kleinman, keeping the best iterate:
    // (A - G P)^T D + D (A - G P) + Res(P) = 0, P <- P + D.
    // From the doubling's solution it refines; from the regularized start it solves (every
    // step is taken: from a stabilizing start the iterates decrease monotonically to the
    // stabilizing solution, Kleinman 1968).
    let mut p = symmetrize(&sol.x);
    let mut r = residual_w(a, w, q, &p);
    let (mut p_cur, mut res_cur) = (p, r.res);
    let noise_floor = T::c(NOISE_MARGIN * (N + M + 4) as f64) * T::EPS;
    let steps = if regularized {
        NEWTON_MAX_STEPS_FROM_START
    } else {
        NEWTON_MAX_STEPS
    };
    for _ in 0..steps {
        if !(r.omega > noise_floor) {
            break;
        }
        let Some(d) = lyapunov::lyapunov(&(a - mul(g, &p_cur)), &res_cur, gamma) else {
            break;
        };
        p_cur = symmetrize(&(p_cur + d));
        let r_cur = residual_w(a, w, q, &p_cur);
        res_cur = r_cur.res;
        // Kept if it halves the larger of the two residuals (from the regularized start: if
        // it lowers it at all).
        let (old, new) = (r.omega.max(r.rel), r_cur.omega.max(r_cur.rel));
        if new <= old * T::c(NEWTON_MIN_GAIN) || (regularized && new < old) {
            (p, r) = (p_cur, r_cur);
        }
    }
    // Accepted only if both residuals are within sqrt(EPS): the norm-wise one (which sees
    // cancellation inside the terms) and the componentwise one (which sees every state at its
    // own scale, so that the verdict does not depend on the units: a part of P that is tiny
    // next to the rest, and would pass the norm-wise test however wrong, must be right too).
    if !(r.rel <= accept_tol::<T>() && r.omega <= accept_tol::<T>()) {
        return Err(RiccatiError::NoConvergence);
    }
    // Every term zero is a solution only if Q is zero (otherwise the scaled Q vanished in
    // the scaling, and with it the information).
    if r.den == T::zero() && !pr.q_zero {
        return Err(RiccatiError::NoConvergence);
    }
    if !all_finite(&p) {
        return Err(RiccatiError::NotStabilizing);
    }
    // Closed loop in the scaled units, A' - B' K' = A' - G' P': the cheap Lyapunov
    // certificate (holds for Q > 0), else the Cayley one.
    let a_cl = a - mul(g, &p);
    let certified = lyapunov::lyapunov_certificate(&a_cl, &p)
        || (is_psd(&p) && lyapunov::is_hurwitz(&a_cl, gamma));
    if !certified {
        return Err(RiccatiError::NotStabilizing);
    }
    let (p, k) = pr.unscale(&p).ok_or(RiccatiError::NotStabilizing)?;
    Ok(Lqr { k, p })
}

/// A residual evaluated with `P G P = V V^T`, `V = P W^T` (`G = W^T W`), which rounds less
/// than `(P G) P` when `P` is large and `P B` small.
struct Residual<T, const N: usize, const M: usize> {
    /// `A^T P + P A - V V^T + Q`.
    res: SMatrix<T, N, N>,
    /// `||res||_F / den`.
    rel: T,
    /// `||A^T P||_F + ||P A||_F + ||V V^T||_F + ||Q||_F`.
    den: T,
    /// The componentwise residual `max_ij |res_ij| / E_ij`, where
    ///
    /// ```text
    /// E = |A|^T |P| + |P| |A| + 2 (|P| |W|^T) |V|^T + |V| |V|^T + |Q|
    /// ```
    /// bounds the terms entry by entry, so that `(N + M + 4) EPS E` bounds the rounding error
    /// of evaluating `res` (`|fl(X Y) - X Y| <= k EPS |X| |Y|`, Higham, Accuracy and
    /// Stability of Numerical Algorithms, 2nd ed., 3.5). Unlike the norm-wise `rel`, it does
    /// not depend on the units of the states: a state whose part of `P` is small next to the
    /// others is refined to its own accuracy, not only to that of the largest part.
    omega: T,
}

/// The residual of `P` in the `W` form (see [`Residual`]), on a problem at unit scale.
fn residual_w<T: Real, const N: usize, const M: usize>(
    a: &SMatrix<T, N, N>,
    w: &SMatrix<T, M, N>,
    q: &SMatrix<T, N, N>,
    p: &SMatrix<T, N, N>,
) -> Residual<T, N, M> {
    let atp = mul(&a.transpose(), p);
    let pa = mul(p, a);
    let v = mul(p, &w.transpose());
    let pgp = mul(&v, &v.transpose());
    let res = atp + pa - pgp + q;
    let den = fro(&atp) + fro(&pa) + fro(&pgp) + fro(q);
    let (aa, ap, aw, av) = (a.abs(), p.abs(), w.abs(), v.abs());
    let bound = mul(&aa.transpose(), &ap)
        + mul(&ap, &aa)
        + mul(&mul(&ap, &aw.transpose()), &av.transpose()) * T::c(2.0)
        + mul(&av, &av.transpose())
        + q.abs();
    // Entries whose bound is below 2^-F of the largest (F = `omega_floor_bits`) are judged
    // against that floor: a part of P that is zero in truth (a stable mode with no cost) is
    // only ever approached, never reached, by Newton's steps, and below 2^-F it is zero for
    // every purpose.
    let floor = scale::ldexp(linalg::max_abs(&bound), -omega_floor_bits::<T>());
    let mut omega = T::zero();
    for (x, e) in res.iter().zip(bound.iter()) {
        if *x != T::zero() {
            // A non-zero residual over a zero bound cannot happen in exact terms; NaN or
            // infinity propagate as "not converged".
            let den = e.max(floor);
            omega = omega.max(if den > T::zero() {
                x.abs() / den
            } else {
                T::c(f64::INFINITY)
            });
        }
    }
    if !omega.is_finite() {
        omega = T::c(f64::INFINITY);
    }
    Residual {
        res,
        rel: relative(fro(&res), den),
        den,
        omega,
    }
}

/// `num / den`, 0 for `0 / 0`, `num` if only `den` is 0 (non-finite stays non-finite).
fn relative<T: Real>(num: T, den: T) -> T {
    if den > T::zero() {
        num / den
    } else if num == T::zero() {
        T::zero()
    } else {
        num
    }
}

/// Relative residual of a candidate CARE solution `P`:
///
/// ```text
/// ||A^T P + P A - P G P + Q||_F / (||A^T P||_F + ||P A||_F + ||P G P||_F + ||Q||_F),   G = B R^-1 B^T
/// ```
///
/// Dimensionless, in `[0, 1]` for finite inputs (0 when every term is 0). Every input is
/// first split exactly into a mantissa at unit scale and a power of two, and each of the four
/// terms is formed from the mantissas and scaled to the largest term only at the end, so no
/// norm or product can overflow or underflow: the result is the residual of the equation as
/// given, whatever its units (a term more than about `2^-1074` (`f64`) below the largest one
/// counts as 0, which changes the result by less than that). For a symmetric positive
/// definite `R`, `P G P` is evaluated as `V V^T` with `V = P B L^-T` (`R = L L^T`), which
/// rounds less than `(P G) P` when `P` is large and `P B` small; any other invertible `R` is
/// applied by an LU solve. If `R` is singular, or an input or intermediate is not finite, the
/// residual cannot be evaluated and `+inf` is returned.
pub fn care_residual<T: Real, const N: usize, const M: usize>(
    a: &SMatrix<T, N, N>,
    b: &SMatrix<T, N, M>,
    q: &SMatrix<T, N, N>,
    r: &SMatrix<T, M, M>,
    p: &SMatrix<T, N, N>,
) -> T {
    let inf = T::c(f64::INFINITY);
    if !(all_finite(a) && all_finite(b) && all_finite(q) && all_finite(r) && all_finite(p)) {
        return inf;
    }
    let (a, b, q, p) = (
        Scaled::new(a),
        Scaled::new(b),
        Scaled::new(q),
        Scaled::new(p),
    );
    let r = Scaled::new_even(r);
    let atp = a.m.transpose() * p.m;
    let pa = p.m * a.m;
    // P G P as a mantissa and its exponent.
    let (pgp, e_pgp) = if let Some(l) = cholesky(&r.m).filter(|_| is_symmetric(&r.m)) {
        let v = p.m * solve_lower(&l, &b.m.transpose()).transpose();
        (v * v.transpose(), 2 * (p.exp + b.exp) - r.exp)
    } else if let Some(z) = solve(&r.m, &b.m.transpose()) {
        (p.m * (b.m * z) * p.m, 2 * (p.exp + b.exp) - r.exp)
    } else {
        return inf;
    };
    let e_ap = a.exp + p.exp;
    let terms = [(&atp, e_ap), (&pa, e_ap), (&pgp, e_pgp), (&q.m, q.exp)];
    // The exponent of the largest term; everything is scaled to it.
    let mut top: Option<i32> = None;
    for (m, e) in terms {
        let big = linalg::max_abs(m);
        if !big.is_finite() {
            return inf;
        }
        if big > T::zero() {
            let x = scale::exponent(big) + e;
            top = Some(top.map_or(x, |t| t.max(x)));
        }
    }
    let Some(top) = top else {
        return T::zero();
    };
    let res = ldexp_matrix(&(atp + pa), e_ap - top) - ldexp_matrix(&pgp, e_pgp - top)
        + ldexp_matrix(&q.m, q.exp - top);
    let mut den = T::zero();
    for (m, e) in terms {
        den += scale::ldexp(fro(m), e - top);
    }
    let rel = relative(fro(&res), den);
    if rel.is_finite() { rel } else { inf }
}

/// Closed form of the double-integrator CARE, the paper's (20):
///
/// ```text
/// A = [[0, 1], [0, 0]],  B = [0, 1]^T,  Q = diag(q1, q2),  R = gamma
/// P12 = sqrt(q1 gamma),  P22 = sqrt(gamma (q2 + 2 P12)),  P11 = P12 P22 / gamma
/// ```
///
/// Valid for finite `q1 > 0` (position weight), `q2 >= 0` (velocity weight) and `gamma > 0`
/// (input weight); then the result is the stabilizing solution (the one [`solve_care`]
/// returns). Outside that range it is not: `q1 = 0` gives a non-stabilizing `P`, negative or
/// non-finite arguments give NaN entries. Validate first, or use [`solve_care`].
pub fn double_integrator_care<T: Real>(q1: T, q2: T, gamma: T) -> Matrix2<T> {
    let p12 = (q1 * gamma).sqrt();
    let p22 = (gamma * (q2 + p12 + p12)).sqrt();
    let p11 = p12 * p22 / gamma;
    Matrix2::new(p11, p12, p12, p22)
}

#[cfg(test)]
#[allow(non_snake_case)]
mod tests {
    extern crate std;

    use super::splitmix::Rng;
    use super::*;
    use nalgebra::allocator::Allocator;
    use nalgebra::{ComplexField, Const, DefaultAllocator, DimDiff, DimSub, Matrix4, U1};
    use proptest::prelude::*;

    /// Required relative residual (care_residual) in f64.
    const RESIDUAL_TOL: f64 = 1e-12;
    /// Required relative Frobenius agreement with a closed form in f64.
    const CLOSED_FORM_TOL: f64 = 1e-12;
    /// Relative residual in f32: about 84 `EPS_f32`. The f64 requirement `RESIDUAL_TOL` is
    /// about 4500 `EPS_f64`; f32 runs at the same relative round-off, and these small,
    /// well-conditioned cases reach about 12 `EPS_f32` (1.4e-6), so 84 `EPS_f32` keeps a margin
    /// of 7 without hiding a method error (those show up at 1e-3 and above).
    const F32_RESIDUAL_TOL: f32 = 1e-5;
    /// Relative Frobenius agreement with the closed form in f32, same reasoning (measured at
    /// most 5e-7; the closed form itself rounds at a few `EPS_f32`).
    const F32_CLOSED_FORM_TOL: f32 = 1e-5;
    /// Doubling steps the paper cases may take: quadratic convergence with the shift's
    /// contraction factor `rho <= 0.94` on them gives at most 10.
    const PAPER_MAX_SDA_STEPS: usize = 10;
    /// Round-off allowance for `K = R^-1 B^T P` recomputed in the test (well-conditioned R).
    const GAIN_TOL: f64 = 1e-13;
    /// The double-integrator input weights of the paper's cases (its Table 1 has 0.03, 1e-3).
    const PAPER_GAMMAS: [f64; 4] = [1e-6, 1e-3, 0.03, 1e3];
    /// Gravity [m/s^2], mass [kg] and inertias [kg m^2] of the paper.
    const G0: f64 = 9.806;
    const MASS: f64 = 1.0;
    const IXX: f64 = 2.3e-3;
    const IZZ: f64 = 5.09e-3;

    fn rel(a: f64, b: f64) -> f64 {
        a / b
    }

    /// Spectra by nalgebra (Schur, symmetric eigensolver), independent of the solver; one
    /// trait so that the dimension bounds nalgebra needs are written once.
    trait Spectrum {
        /// Largest real part of the eigenvalues.
        fn max_real_eig(&self) -> f64;
        /// Smallest eigenvalue of a symmetric matrix.
        fn min_sym_eig(&self) -> f64;
    }

    impl<const N: usize> Spectrum for SMatrix<f64, N, N>
    where
        Const<N>: DimSub<U1>,
        DefaultAllocator:
            Allocator<Const<N>, DimDiff<Const<N>, U1>> + Allocator<DimDiff<Const<N>, U1>>,
    {
        fn max_real_eig(&self) -> f64 {
            self.complex_eigenvalues()
                .iter()
                .map(|z| z.re)
                .fold(f64::NEG_INFINITY, f64::max)
        }
        fn min_sym_eig(&self) -> f64 {
            self.symmetric_eigenvalues()
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min)
        }
    }

    /// A CARE `(A, B, Q, R)` with `N` states and `M` inputs.
    type Care<T, const N: usize, const M: usize> = (
        SMatrix<T, N, N>,
        SMatrix<T, N, M>,
        SMatrix<T, N, N>,
        SMatrix<T, M, M>,
    );

    #[rustfmt::skip]
    fn di2<T: Real>(gamma: T) -> Care<T, 2, 1> {
        let (o, z) = (T::one(), T::zero());
        (
            Matrix2::new(z, o,
                         z, z),
            SMatrix::<T, 2, 1>::new(z, o),
            Matrix2::identity(),
            SMatrix::<T, 1, 1>::new(gamma),
        )
    }

    /// The paper's 4x4 position problem, state `[p_x, p_y, v_x, v_y]`.
    fn di4<T: Real>(gamma: T) -> Care<T, 4, 2> {
        // A = [[0, I], [0, 0]], B = [0; I] in 2 x 2 blocks.
        let one_at = |i: usize, j: usize, di: usize| if i == j + di { T::one() } else { T::zero() };
        (
            Matrix4::from_fn(|i, j| one_at(j, i, 2)),
            SMatrix::from_fn(|i, j| one_at(i, j, 2)),
            Matrix4::identity(),
            Matrix2::identity() * gamma,
        )
    }

    /// Closed form of the 4x4 problem: `P = P_2x2 (x) I_2` in the `[p; v]` ordering.
    fn di4_closed_form<T: Real>(gamma: T) -> Matrix4<T> {
        let p2 = double_integrator_care(T::one(), T::one(), gamma);
        let mut p = Matrix4::zeros();
        for i in 0..2 {
            for j in 0..2 {
                p[(2 * i, 2 * j)] = p2[(i, j)];
                p[(2 * i + 1, 2 * j + 1)] = p2[(i, j)];
            }
        }
        p
    }

    /// Hover linearisation, state `[x, y, z, phi, theta, psi, xdot, ydot, zdot, p, q, r]`,
    /// inputs `[u1, u2, u3, u4]`.
    fn quadrotor() -> (SMatrix<f64, 12, 12>, SMatrix<f64, 12, 4>) {
        let mut a = SMatrix::<f64, 12, 12>::zeros();
        for i in 0..6 {
            a[(i, i + 6)] = 1.0;
        }
        a[(6, 4)] = G0; // xddot = g theta
        a[(7, 3)] = -G0; // yddot = -g phi
        let mut b = SMatrix::<f64, 12, 4>::zeros();
        b[(8, 0)] = 1.0 / MASS;
        b[(9, 1)] = 1.0 / IXX;
        b[(10, 2)] = 1.0 / IXX; // Iyy = Ixx
        b[(11, 3)] = 1.0 / IZZ;
        (a, b)
    }

    /// Rounding-error bound of evaluating the relative residual in f64 as [`care_residual`]
    /// does (`P G P = V V^T`, `V = P W^T`, `W = L^-1 B^T`, `R = L L^T`), from
    /// `|fl(X Y) - X Y| <= k EPS |X| |Y|` term by term (Higham, Accuracy and Stability of
    /// Numerical Algorithms, 2nd ed., 3.5):
    ///
    /// ```text
    /// (N + M + 4) EPS || |A|^T |P| + |P| |A| + 2 |P| |W|^T |V|^T + |V| |V|^T + |Q| ||_F / den
    /// ```
    /// No floating-point `P`, not even the exact solution rounded, can be certified below it.
    /// For well-conditioned problems it is about `N EPS`, far below `RESIDUAL_TOL`; it exceeds
    /// that only when `P` is huge (weakly controllable modes, `||P||` up to 1e9 here).
    fn residual_rounding_bound<T: Real, const N: usize, const M: usize>(
        a: &SMatrix<T, N, N>,
        b: &SMatrix<T, N, M>,
        q: &SMatrix<T, N, N>,
        r: &SMatrix<T, M, M>,
        p: &SMatrix<T, N, N>,
    ) -> T {
        let l = r.cholesky().expect("R positive definite").l();
        let w = l
            .solve_lower_triangular(&b.transpose())
            .expect("L invertible");
        let v = p * w.transpose();
        let den =
            (a.transpose() * p).norm() + (p * a).norm() + (v * v.transpose()).norm() + q.norm();
        let (aa, ap, aw, av) = (a.abs(), p.abs(), w.abs(), v.abs());
        let e = aa.transpose() * ap
            + ap * aw.transpose() * av.transpose() * T::c(2.0)
            + ap * aa
            + av * av.transpose()
            + q.abs();
        T::c((N + M + 4) as f64) * T::EPS * e.norm() / den
    }

    /// Checks an f64 LQR result independently of the solver's own certificates.
    fn assert_valid<const N: usize, const M: usize>(
        a: &SMatrix<f64, N, N>,
        b: &SMatrix<f64, N, M>,
        q: &SMatrix<f64, N, N>,
        r: &SMatrix<f64, M, M>,
        s: &Lqr<f64, N, M>,
    ) where
        SMatrix<f64, N, N>: Spectrum,
    {
        let res = care_residual(a, b, q, r, &s.p);
        // The solver refines until its residual is within NOISE_MARGIN of the rounding bound
        // (or below RESIDUAL_TOL); the bound is recomputed here independently.
        let floor = NOISE_MARGIN * residual_rounding_bound(a, b, q, r, &s.p);
        assert!(
            res <= RESIDUAL_TOL.max(floor),
            "residual {res:e} > max(tol, {floor:e}) (N={N}, M={M})"
        );
        assert_eq!(s.p, s.p.transpose(), "P not symmetric");
        let lam = s.p.min_sym_eig();
        assert!(lam >= -1e-12 * s.p.norm(), "P not PSD: {lam:e}");
        let k = r.try_inverse().expect("R invertible") * b.transpose() * s.p;
        let gain_err = rel((k - s.k).norm(), s.k.norm().max(f64::MIN_POSITIVE));
        assert!(gain_err <= GAIN_TOL * 1e2, "K mismatch {gain_err:e}");
        let re = (a - b * s.k).max_real_eig();
        assert!(re < 0.0, "closed loop not Hurwitz: max Re = {re:e}");
    }

    #[test]
    fn scalar_hand_reference() {
        // a = b = q = r = 1: 2p - p^2 + 1 = 0, stabilizing root p = 1 + sqrt(2), K = p.
        let one = SMatrix::<f64, 1, 1>::new(1.0);
        let s = lqr(&one, &one, &one, &one).expect("solvable");
        let p_hand = 2.414_213_562_373_095;
        assert!(rel((s.p[(0, 0)] - p_hand).abs(), p_hand) <= CLOSED_FORM_TOL);
        assert!(rel((s.k[(0, 0)] - p_hand).abs(), p_hand) <= CLOSED_FORM_TOL);
    }

    #[test]
    fn double_integrator_hand_reference_gamma_0_03() {
        // The paper's gamma_z = 0.03 with Q = I, by hand from the closed form:
        // P12 = sqrt(0.03), P22 = sqrt(0.03 (1 + 2 P12)), P11 = P12 P22 / 0.03.
        let (p11, p12, p22) = (
            1.160_349_155_001_965_6,
            0.173_205_080_756_887_73,
            0.200_978_369_098_301_86,
        );
        let p_hand = Matrix2::new(p11, p12, p12, p22);
        let (a, b, q, r) = di2(0.03);
        let p = solve_care(&a, &b, &q, &r).expect("solvable");
        assert!(rel((p - p_hand).norm(), p_hand.norm()) <= CLOSED_FORM_TOL);
        let cf = double_integrator_care(1.0, 1.0, 0.03);
        assert!(rel((cf - p_hand).norm(), p_hand.norm()) <= CLOSED_FORM_TOL);
    }

    /// The f64 solve of the paper's problem `(a, b, q, r)` with input weight `gamma`, checked
    /// ([`assert_valid`]) and against its closed form `cf`.
    fn check_paper_case<const N: usize, const M: usize>(
        gamma: f64,
        (a, b, q, r): Care<f64, N, M>,
        cf: &SMatrix<f64, N, N>,
    ) -> Lqr<f64, N, M>
    where
        SMatrix<f64, N, N>: Spectrum,
    {
        let s = lqr(&a, &b, &q, &r).expect("solvable");
        assert_valid(&a, &b, &q, &r, &s);
        let err = rel((s.p - cf).norm(), cf.norm());
        assert!(
            err <= CLOSED_FORM_TOL,
            "{N}x{N}, gamma {gamma:e}: |P - P_cf| / |P_cf| = {err:e}"
        );
        s
    }

    #[test]
    fn double_integrator_2x2_paper_gammas() {
        for gamma in PAPER_GAMMAS {
            let (a, b, q, r) = di2(gamma);
            let cf = double_integrator_care(1.0, 1.0, gamma);
            let s = check_paper_case(gamma, (a, b, q, r), &cf);
            // K = B^T P / gamma = [P12, P22] / gamma.
            let k_cf = SMatrix::<f64, 1, 2>::new(cf[(0, 1)], cf[(1, 1)]) / gamma;
            assert!(rel((s.k - k_cf).norm(), k_cf.norm()) <= CLOSED_FORM_TOL);
            assert!(care_residual(&a, &b, &q, &r, &cf) <= RESIDUAL_TOL);
        }
    }

    #[test]
    fn double_integrator_4x4_paper_gammas() {
        for gamma in PAPER_GAMMAS {
            check_paper_case(gamma, di4(gamma), &di4_closed_form(gamma));
        }
    }

    #[test]
    fn double_integrator_singular_q_is_detectable() {
        // Q = diag(1, 0): position alone is observed, (A, Q) detectable; closed form with q2 = 0.
        let (a, b, _, r) = di2(0.5);
        let q = Matrix2::new(1.0, 0.0, 0.0, 0.0);
        let s = lqr(&a, &b, &q, &r).expect("detectable");
        assert_valid(&a, &b, &q, &r, &s);
        let cf = double_integrator_care(1.0, 0.0, 0.5);
        assert!(rel((s.p - cf).norm(), cf.norm()) <= CLOSED_FORM_TOL);
    }

    #[test]
    fn quadrotor_hover_12x4() {
        let (a, b) = quadrotor();
        let q = SMatrix::<f64, 12, 12>::identity();
        let r = Matrix4::identity();
        let s = lqr(&a, &b, &q, &r).expect("solvable");
        assert_valid(&a, &b, &q, &r, &s);
        assert!(s.p.min_sym_eig() > 0.0, "Q = I must give P > 0");
        // The z and psi loops decouple into double integrators: zddot = u1 / m with R = 1 is
        // the CARE (20) with gamma = m^2, psiddot = u4 / Izz the one with gamma = Izz^2.
        for (pos, vel, gamma) in [(2, 8, MASS * MASS), (5, 11, IZZ * IZZ)] {
            let cf = double_integrator_care(1.0, 1.0, gamma);
            let blk = Matrix2::new(
                s.p[(pos, pos)],
                s.p[(pos, vel)],
                s.p[(vel, pos)],
                s.p[(vel, vel)],
            );
            let err = rel((blk - cf).norm(), cf.norm());
            assert!(err <= CLOSED_FORM_TOL, "block ({pos},{vel}): {err:e}");
        }
    }

    /// An f32 solve of the problem `(a, b, q, r)` against its closed form `cf`.
    fn check_f32<const N: usize, const M: usize>(
        label: &str,
        (a, b, q, r): Care<f32, N, M>,
        cf: &SMatrix<f32, N, N>,
    ) {
        let p = solve_care(&a, &b, &q, &r).expect("solvable in f32");
        let res = care_residual(&a, &b, &q, &r, &p);
        assert!(res <= F32_RESIDUAL_TOL, "{label}: residual {res:e}");
        let err = (p - cf).norm() / cf.norm();
        assert!(err <= F32_CLOSED_FORM_TOL, "{label}: {err:e}");
    }

    #[test]
    fn f32_paper_cases() {
        for gamma in PAPER_GAMMAS.map(|g| g as f32) {
            let cf = double_integrator_care(1.0f32, 1.0, gamma);
            check_f32(&std::format!("2x2 gamma {gamma:e}"), di2(gamma), &cf);
            let cf = di4_closed_form(gamma);
            check_f32(&std::format!("4x4 gamma {gamma:e}"), di4(gamma), &cf);
        }
    }

    #[test]
    fn f32_quadrotor_hover_12x4() {
        let (a64, b64) = quadrotor();
        let (a, b) = (a64.map(|x| x as f32), b64.map(|x| x as f32));
        let q = SMatrix::<f32, 12, 12>::identity();
        let r = Matrix4::<f32>::identity();
        let s = lqr(&a, &b, &q, &r).expect("solvable in f32");
        // With G up to 1/Ixx^2 = 1.9e5 next to Q = I, merely evaluating the residual in f32
        // rounds at about 4.5e-6 (the bound below): F32_RESIDUAL_TOL is out of reach for any
        // f32 P here, so the solver's own guarantee (NOISE_MARGIN times the bound) is tested.
        let res = care_residual(&a, &b, &q, &r, &s.p);
        let floor = NOISE_MARGIN as f32 * residual_rounding_bound(&a, &b, &q, &r, &s.p);
        assert!(
            res <= F32_RESIDUAL_TOL.max(floor),
            "residual {res:e}, floor {floor:e}"
        );
        // The decoupled z and psi loops match their closed forms to f32 accuracy. (The x-theta
        // and y-phi chains are worse conditioned: they agree with the f64 solution to ~5e-5,
        // which is that conditioning times EPS_f32, not a solver error.)
        for (pos, vel, gamma) in [(2, 8, MASS * MASS), (5, 11, IZZ * IZZ)] {
            let cf = double_integrator_care(1.0f32, 1.0, gamma as f32);
            let blk = Matrix2::new(
                s.p[(pos, pos)],
                s.p[(pos, vel)],
                s.p[(vel, pos)],
                s.p[(vel, vel)],
            );
            let err = (blk - cf).norm() / cf.norm();
            assert!(err <= F32_CLOSED_FORM_TOL, "block ({pos},{vel}): {err:e}");
        }
        let re = (a64 - b64 * s.k.map(f64::from)).max_real_eig();
        assert!(re < 0.0, "f32 gain does not stabilize: max Re = {re:e}");
    }

    #[test]
    fn sda_converges_quadratically_on_paper_cases() {
        for gamma in PAPER_GAMMAS {
            let (a, b, q, r) = di4(gamma);
            let g = b * r.try_inverse().expect("R invertible") * b.transpose();
            let s = sda::sda(&a, &g, &q).expect("converges");
            assert!(
                s.iterations <= PAPER_MAX_SDA_STEPS,
                "gamma {gamma:e}: {} steps",
                s.iterations
            );
        }
        let (a, b) = quadrotor();
        let s = sda::sda(&a, &(b * b.transpose()), &SMatrix::identity()).expect("converges");
        assert!(
            s.iterations <= 2 * PAPER_MAX_SDA_STEPS,
            "quadrotor: {} steps",
            s.iterations
        );
    }

    /// Box-Muller normals from the shared SplitMix64.
    impl Rng {
        /// Uniform in `(0, 1]` (`[0, 1)` moved up by `2^-53`, exact).
        fn positive_uniform(&mut self) -> f64 {
            self.uniform() + f64::EPSILON / 2.0
        }
        fn normal(&mut self) -> f64 {
            let (u1, u2) = (self.positive_uniform(), self.positive_uniform());
            ComplexField::sqrt(-2.0 * ComplexField::ln(u1))
                * ComplexField::cos(core::f64::consts::TAU * u2)
        }
        fn matrix<const R: usize, const C: usize>(&mut self) -> SMatrix<f64, R, C> {
            SMatrix::from_fn(|_, _| self.normal())
        }
    }

    /// Random well-posed problem: `A ~ N(0,1)` (mostly unstable), `B ~ N(0,1)`,
    /// `Q = C^T C + 1e-3 I` (`C` `N x N`, or `1 x N` with no `I` term for a singular `Q`),
    /// `R = D^T D + 0.1 I`.
    fn random_problem<const N: usize, const M: usize>(
        rng: &mut Rng,
        singular_q: bool,
    ) -> Care<f64, N, M> {
        let a = rng.matrix::<N, N>();
        let b = rng.matrix::<N, M>();
        let q = if singular_q {
            let c = rng.matrix::<1, N>();
            c.transpose() * c
        } else {
            let c = rng.matrix::<N, N>();
            c.transpose() * c + SMatrix::<f64, N, N>::identity() * 1e-3
        };
        let d = rng.matrix::<M, M>();
        let r = d.transpose() * d + SMatrix::<f64, M, M>::identity() * 0.1;
        (a, b, q, r)
    }

    /// Solves `TRIALS` random problems of size `N x M`; returns how many had unstable `A`.
    fn random_systems<const N: usize, const M: usize>(seed: u64, singular_q: bool) -> usize
    where
        SMatrix<f64, N, N>: Spectrum,
    {
        const TRIALS: usize = 25;
        let mut rng = Rng(seed);
        let mut unstable = 0;
        for _ in 0..TRIALS {
            let (mut a, b, q, r) = random_problem::<N, M>(&mut rng, singular_q);
            if rng.positive_uniform() < 0.3 {
                // Make A Hurwitz: shift its spectrum left of -0.1.
                let re = a.max_real_eig();
                a -= SMatrix::<f64, N, N>::identity() * (re + 0.1);
            }
            if a.max_real_eig() >= 0.0 {
                unstable += 1;
            }
            let s = lqr(&a, &b, &q, &r)
                .unwrap_or_else(|e| panic!("N={N} M={M} singular_q={singular_q}: {e:?}"));
            assert_valid(&a, &b, &q, &r, &s);
        }
        unstable
    }

    #[test]
    fn random_stable_and_unstable_systems() {
        let mut unstable = 0;
        unstable += random_systems::<1, 1>(1, false);
        unstable += random_systems::<2, 1>(2, false);
        unstable += random_systems::<2, 2>(3, false);
        unstable += random_systems::<3, 1>(4, false);
        unstable += random_systems::<3, 2>(5, false);
        unstable += random_systems::<4, 1>(6, false);
        unstable += random_systems::<4, 2>(7, false);
        unstable += random_systems::<4, 4>(8, false);
        unstable += random_systems::<5, 2>(9, false);
        unstable += random_systems::<6, 3>(10, false);
        unstable += random_systems::<7, 1>(11, false);
        unstable += random_systems::<8, 2>(12, false);
        unstable += random_systems::<9, 4>(13, false);
        unstable += random_systems::<10, 3>(14, false);
        unstable += random_systems::<11, 2>(15, false);
        unstable += random_systems::<12, 1>(16, false);
        unstable += random_systems::<12, 4>(17, false);
        // 17 sizes x 25 trials, about 70% with an unstable A: both kinds were exercised.
        assert!(
            unstable > 100 && unstable < 17 * 25,
            "unstable count {unstable}"
        );
    }

    #[test]
    fn random_systems_with_rank_one_q() {
        // Q = c^T c, (A, c) observable almost surely: the detectability path.
        random_systems::<2, 1>(21, true);
        random_systems::<4, 2>(22, true);
        random_systems::<6, 1>(23, true);
        random_systems::<12, 4>(24, true);
    }

    #[test]
    fn error_non_finite() {
        let (mut a, b, q, mut r) = di2(1.0);
        a[(0, 1)] = f64::NAN;
        assert_eq!(solve_care(&a, &b, &q, &r), Err(RiccatiError::NonFinite));
        let (a, _, _, _) = di2(1.0);
        r[(0, 0)] = f64::INFINITY;
        assert_eq!(solve_care(&a, &b, &q, &r), Err(RiccatiError::NonFinite));
        let (_, mut b2, mut q2, r2) = di2(1.0);
        b2[(1, 0)] = f64::NEG_INFINITY;
        assert_eq!(solve_care(&a, &b2, &q, &r2), Err(RiccatiError::NonFinite));
        q2[(1, 1)] = f64::NAN;
        assert_eq!(lqr(&a, &b, &q2, &r2), Err(RiccatiError::NonFinite));
    }

    #[test]
    fn error_r_not_positive_definite() {
        let (a, b, q, _) = di2(1.0);
        for r in [0.0, -1.0] {
            let r = SMatrix::<f64, 1, 1>::new(r);
            assert_eq!(lqr(&a, &b, &q, &r), Err(RiccatiError::RNotPositiveDefinite));
        }
        let (a, b, q, _) = di4(1.0);
        let indefinite = Matrix2::new(1.0, 2.0, 2.0, 1.0);
        let unsymmetric = Matrix2::new(1.0, 0.5, 0.0, 1.0);
        for r in [indefinite, unsymmetric] {
            assert_eq!(lqr(&a, &b, &q, &r), Err(RiccatiError::RNotPositiveDefinite));
        }
    }

    #[test]
    fn error_q_not_symmetric_or_indefinite() {
        let (a, b, _, r) = di2(1.0);
        let psd_err = RiccatiError::QNotPositiveSemidefinite;
        for (q, want) in [
            (
                Matrix2::new(1.0, 0.5, 0.0, 1.0),
                RiccatiError::QNotSymmetric,
            ),
            (Matrix2::new(1.0, 0.0, 0.0, -1.0), psd_err),
            (Matrix2::new(1.0, 2.0, 2.0, 1.0), psd_err),
        ] {
            assert_eq!(solve_care(&a, &b, &q, &r), Err(want), "Q = {q}");
        }
    }

    #[test]
    fn error_unstabilizable() {
        let b = SMatrix::<f64, 2, 1>::new(0.0, 1.0);
        let one = SMatrix::<f64, 1, 1>::new(1.0);
        // Mode +1 is not reached by the input; an uncontrollable integrator (eigenvalue 0,
        // Hamiltonian eigenvalue on the axis).
        for a in [
            Matrix2::new(1.0, 0.0, 0.0, -1.0),
            Matrix2::new(0.0, 0.0, 0.0, -1.0),
        ] {
            let got = solve_care(&a, &b, &Matrix2::identity(), &one);
            assert_eq!(got, Err(RiccatiError::Unstabilizable), "A = {a}");
        }
    }

    #[test]
    fn error_undetectable() {
        // Mode +1 is invisible in the cost (a stabilizing solution of the CARE exists here, but
        // it is not the LQR optimum the caller asked for).
        let a = Matrix2::new(1.0, 0.0, 0.0, -1.0);
        let q = Matrix2::new(0.0, 0.0, 0.0, 1.0);
        let i2 = Matrix2::identity();
        assert_eq!(
            solve_care(&a, &i2, &q, &i2),
            Err(RiccatiError::Undetectable)
        );
    }

    #[test]
    fn error_hamiltonian_eigenvalues_on_imaginary_axis() {
        // Harmonic oscillator, eigenvalues +-i.
        let a = Matrix2::new(0.0, 1.0, -1.0, 0.0);
        let one = SMatrix::<f64, 1, 1>::new(1.0);
        // No input at all: the oscillation cannot be damped.
        let b0 = SMatrix::<f64, 2, 1>::zeros();
        assert_eq!(
            solve_care(&a, &b0, &Matrix2::identity(), &one),
            Err(RiccatiError::Unstabilizable)
        );
        // Controllable but Q = 0: the Hamiltonian [[A, -G], [0, -A^T]] keeps the eigenvalues
        // +-i of A, no stabilizing solution exists (P = 0 solves the CARE, but A is not Hurwitz),
        // and the undamped mode is not seen by the cost.
        let b = SMatrix::<f64, 2, 1>::new(0.0, 1.0);
        assert_eq!(
            solve_care(&a, &b, &Matrix2::zeros(), &one),
            Err(RiccatiError::Undetectable)
        );
    }

    #[test]
    fn zero_q_with_hurwitz_a_gives_zero_p() {
        // Q = 0 and A Hurwitz: P = 0 is the stabilizing solution (no control is optimal).
        let a = Matrix2::new(-1.0, 2.0, 0.0, -3.0);
        let b = SMatrix::<f64, 2, 1>::new(0.0, 1.0);
        let one = SMatrix::<f64, 1, 1>::new(1.0);
        let s = lqr(&a, &b, &Matrix2::zeros(), &one).expect("solvable");
        assert_eq!(s.p, Matrix2::zeros());
        assert_eq!(s.k, SMatrix::<f64, 1, 2>::zeros());
    }

    #[test]
    fn care_residual_edge_cases() {
        let (a, b, q, r) = di2(1.0);
        let cf = double_integrator_care(1.0, 1.0, 1.0);
        assert!(care_residual(&a, &b, &q, &r, &cf) <= RESIDUAL_TOL);
        // A wrong P has a large residual.
        assert!(care_residual(&a, &b, &q, &r, &(cf * 1.1)) > 1e-2);
        // Unevaluable inputs.
        let zero = SMatrix::<f64, 1, 1>::zeros();
        assert_eq!(care_residual(&a, &b, &q, &zero, &cf), f64::INFINITY);
        let mut p = cf;
        p[(0, 0)] = f64::NAN;
        assert_eq!(care_residual(&a, &b, &q, &r, &p), f64::INFINITY);
        // Everything zero: 0, not NaN.
        let z = Matrix2::zeros();
        assert_eq!(care_residual(&z, &b, &z, &r, &z), 0.0);
    }

    #[test]
    fn double_integrator_closed_form_out_of_range_is_not_finite() {
        assert!(
            double_integrator_care(1.0, 1.0, 0.0)
                .iter()
                .any(|x| !x.is_finite())
        );
        assert!(
            double_integrator_care(-1.0, 1.0, 1.0)
                .iter()
                .any(|x| !x.is_finite())
        );
        assert!(
            double_integrator_care(1.0, 1.0, f64::NAN)
                .iter()
                .any(|x| !x.is_finite())
        );
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(128))]

        /// Never panics, whatever the entries (NaN, Inf, huge, tiny, singular); an `Ok` is
        /// always a verified stabilizing solution.
        #[test]
        fn never_panics_and_ok_is_verified(
            entries in proptest::collection::vec(
                prop_oneof![
                    4 => -10.0f64..10.0,
                    1 => Just(0.0),
                    1 => Just(f64::NAN),
                    1 => Just(f64::INFINITY),
                    1 => prop_oneof![Just(1e300), Just(-1e300), Just(1e-300)],
                ],
                9 + 6 + 4,
            ),
            psd in proptest::bool::ANY,
        ) {
            let a = SMatrix::<f64, 3, 3>::from_iterator(entries[0..9].iter().copied());
            let b = SMatrix::<f64, 3, 2>::from_iterator(entries[9..15].iter().copied());
            let c = SMatrix::<f64, 2, 2>::from_iterator(entries[15..19].iter().copied());
            let r = if psd { c.transpose() * c } else { c };
            let q = if psd { a.transpose() * a } else { a };
            let r_f32 = r.map(|x| x as f32);
            let out32 = lqr(&a.map(|x| x as f32), &b.map(|x| x as f32), &q.map(|x| x as f32), &r_f32);
            if let Ok(s) = out32 {
                prop_assert!(s.p.iter().chain(s.k.iter()).all(|x| x.is_finite()));
            }
            if let Ok(s) = lqr(&a, &b, &q, &r) {
                let res = care_residual(&a, &b, &q, &r, &s.p);
                prop_assert!(res <= f64::EPSILON.sqrt(), "residual {}", res);
                prop_assert!(s.p.iter().chain(s.k.iter()).all(|x| x.is_finite()));
            }
        }

        /// The same at the largest tested size, 12 x 4, with a sprinkling of special values
        /// in otherwise well-posed problems.
        #[test]
        fn never_panics_12x4(
            seed in proptest::num::u64::ANY,
            specials in proptest::collection::vec(
                (0usize..(144 + 48 + 16), prop_oneof![
                    Just(f64::NAN), Just(f64::INFINITY), Just(0.0), Just(1e300), Just(-1e-300)
                ]),
                0..3,
            ),
        ) {
            let mut rng = Rng(seed);
            let (mut a, mut b, q, mut r) = random_problem::<12, 4>(&mut rng, false);
            for (i, v) in specials {
                match i {
                    i if i < 144 => a[i] = v,
                    i if i < 192 => b[i - 144] = v,
                    i => r[i - 192] = v,
                }
            }
            if let Ok(s) = lqr(&a, &b, &q, &r) {
                let res = care_residual(&a, &b, &q, &r, &s.p);
                prop_assert!(res <= f64::EPSILON.sqrt(), "residual {}", res);
                prop_assert!((a - b * s.k).max_real_eig() < 0.0);
            }
        }
    }
}
