//! The validated CARE, brought to unit scale exactly: every scaling is by powers of two, so
//! the scaled problem is the given one with its units changed, and the answer is brought back
//! without rounding.
//!
//! ```text
//! x = D_t x',  D_t = 2^u diag(2^e_i)   (state units: balancing, and the scale of P)
//! t = 2^-tau t'                        (time unit)
//! A' = D_t^-1 A D_t 2^-tau,  G' = D_t^-1 G D_t^-1 2^-tau,  Q' = D_t Q D_t 2^-tau
//! P  = D_t^-1 P' D_t^-1,     K  = K' D_t^-1 (with K' = R^-1 B'^T P', B' = D_t^-1 B 2^-tau/2)
//! ```
//!
//! `A'^T P' + P' A' - P' G' P' + Q' = 0` is the CARE in the new units (divided by `2^tau`), so
//! its stabilizing solution is `P'` and its closed loop is `A - B K` in the new units.
//!
//! The scale is chosen in three steps:
//! 1. each input is split into mantissa and exponent, so that no check and no product of the
//!    inputs can overflow or underflow; `Q` and `R` are checked in equilibrated units (unit
//!    diagonal), so that badly chosen units are not mistaken for a singular `R` or `Q`;
//! 2. `u` equalizes the sizes of `G` and `Q`, `tau` brings the largest of `A`, `G`, `Q` to
//!    about 1, and the Hamiltonian is balanced ([`balance`]);
//! 3. `u` and `tau` are set again on the balanced matrices, for the attempt at hand
//!    ([`Branch`]).
//!
//! When the coupling `sqrt(||G|| ||Q||)` is smaller than `||A||` (by more than
//! [`DOMINANT_BITS`]), `P` is small on the stable modes (`P ~ Q / |A|`) and large on the
//! unstable ones (`P ~ |A| / G`), and the doubling is best run with `P' ~ 1` on one of the two:
//! first the stable one (`Q' ~ A'`, which is right when `A` is Hurwitz), then the unstable one,
//! regularized (see [`Branch::Regularized`]). When the gap exceeds about 2^400 (f64) or 2^40
//! (f32), the stable part of `P` is then below 2^-800 (2^-80) of the unstable part and is only
//! as accurate as that ratio allows: the answer is accurate norm-wise, not part by part.

use nalgebra::SMatrix;

use super::linalg::{cholesky, is_symmetric, max_abs, mul, psd_rank, solve_lower, symmetrize};
use super::scale::{Scaled, balance, exponent, ldexp, ldexp_matrix};
use crate::{Real, RiccatiError};

/// How many bits `||A||` must exceed the coupling `sqrt(||G|| ||Q||)` by before the scale
/// of `P` is chosen for one part of `P` ([`Branch::Stable`], [`Branch::Unstable`]) instead of
/// between them ([`Branch::Equal`]). With `G' ~ Q' ~ delta` (`delta` the ratio), an unstable
/// mode's `H_k` grows from `delta` to `P' ~ 1 / delta` while `G_k` grows as well, and
/// `I + G_k H_k` reaches `1 / delta^2`, where rounding loses the `I` once `delta^2` nears
/// `EPS`; with `G' ~ A'` nothing grows past `1 / delta`. 8 bits keeps `I + G_k H_k` below
/// `2^16` on the equal branch.
const DOMINANT_BITS: i32 = 8;

/// How the scaled problem is set up for one attempt.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Branch {
    /// `G' ~ Q'`: both parts of `P` in range (the usual case).
    Equal,
    /// `Q' ~ A'`: `P' ~ 1` on the stable modes of `A` (the others, if any, overflow).
    Stable,
    /// `G' ~ A'`: `P' ~ 1` on the unstable modes (the stable ones, far smaller).
    Unstable,
    /// As [`Branch::Unstable`], with the doubling run on `Q' + c I` (`c ~ ||A'||`) and
    /// Newton-Kleinman from its solution on the true equation (see `solve_scaled`). The
    /// doubling's `G_k` converges to the solution `Y` of the dual equation, and
    /// `I + G_k H_k -> I + Y P`: for an unstable mode the cost barely sees (`Q` small next
    /// to `|A|`) `Y ~ |A| / Q` is huge and rounding loses the `I`, whatever the scale of `P`
    /// (`Y P` does not change with it). With `Q' + c I` both `Y` and `P` are moderate, its
    /// stabilizing solution is a stabilizing start, and Newton-Kleinman from a stabilizing
    /// start converges to the stabilizing solution (Kleinman 1968) without the dual.
    Regularized,
}

/// The validated inputs as mantissas and exponents, with the balancing of the Hamiltonian.
pub(crate) struct Input<T, const N: usize, const M: usize> {
    /// `A = a.m 2^a.exp`.
    a: Scaled<T, N, N>,
    /// `W = L^-1 B^T = w.m 2^w.exp` (`G = W^T W`, `R = L L^T`).
    w: Scaled<T, M, N>,
    /// `Q = q.m 2^q.exp`, `q.m` symmetrized.
    q: Scaled<T, N, N>,
    /// Cholesky factor of the equilibrated `R~ = S R S 2^-r_exp`, `S = diag(2^s_j)`.
    l: SMatrix<T, M, M>,
    /// The (even) exponent `r_exp` and the input units `s_j`.
    r_exp: i32,
    s: [i32; M],
    /// Numerical rank of `Q` (of the equilibrated `E Q E`, `E = diag(2^eq_i)`).
    pub(crate) q_rank: usize,
    eq: [i32; N],
    /// Balancing exponents `e_i`.
    bal: [i32; N],
    /// `u` of step 2 and the exponents of the largest entries of the balanced `A`, `G`, `Q` at
    /// that scale (`None` for a zero matrix).
    u0: i32,
    tau0: i32,
    mags: [Option<i32>; 3],
}

/// One scaled problem (see the module documentation).
pub(crate) struct Problem<T, const N: usize, const M: usize> {
    /// `A'`.
    pub(crate) a: SMatrix<T, N, N>,
    /// `W'` with `G' = W'^T W'`.
    pub(crate) w: SMatrix<T, M, N>,
    /// `G'`.
    pub(crate) g: SMatrix<T, N, N>,
    /// `Q'`.
    pub(crate) q: SMatrix<T, N, N>,
    /// Cholesky factor of the scaled `R` (`K' = L^-T W' P'`).
    pub(crate) l: SMatrix<T, M, M>,
    /// Which scale.
    pub(crate) branch: Branch,
    /// Whether `Q` is zero (then so is `P`).
    pub(crate) q_zero: bool,
    /// `P_ij = P'_ij 2^-(2u + e_i + e_j)`.
    u: i32,
    bal: [i32; N],
    /// `K_ij = K'_ij 2^(k_exp + s_i - e_j)`.
    k_exp: i32,
    s: [i32; M],
}

/// Exponent of the largest entry, `None` for a zero matrix.
fn mag<T: Real, const R: usize, const C: usize>(m: &SMatrix<T, R, C>) -> Option<i32> {
    let v = max_abs(m);
    if v > T::zero() {
        Some(exponent(v))
    } else {
        None
    }
}

/// The smallest even integer `>= x`.
fn even_up(x: i32) -> i32 {
    x + (x & 1)
}

/// `m_ij 2^(common + row_i + col_j)`, exact unless the entry leaves the normal range.
pub(crate) fn scale_entries<T: Real, const R: usize, const C: usize>(
    m: &SMatrix<T, R, C>,
    common: i32,
    row: &[i32; R],
    col: &[i32; C],
) -> SMatrix<T, R, C> {
    SMatrix::from_fn(|i, j| ldexp(m[(i, j)], common + row[i] + col[j]))
}

/// `m_ij 2^(row_i + col_j)` times the power of two that brings the largest entry to `[1, 2)`
/// (computed without overflow: the exponent of the result is found first).
fn unit_entries<T: Real, const R: usize, const C: usize>(
    m: &SMatrix<T, R, C>,
    row: &[i32; R],
    col: &[i32; C],
) -> SMatrix<T, R, C> {
    scaled_entries(m, row, col).m
}

/// `m_ij 2^(row_i + col_j)` as mantissa and exponent (see [`unit_entries`]).
fn scaled_entries<T: Real, const R: usize, const C: usize>(
    m: &SMatrix<T, R, C>,
    row: &[i32; R],
    col: &[i32; C],
) -> Scaled<T, R, C> {
    match top(m, row, col) {
        Some(t) => Scaled {
            m: scale_entries(m, -t, row, col),
            exp: t,
            zero: false,
        },
        None => Scaled {
            m: *m,
            exp: 0,
            zero: true,
        },
    }
}

/// The largest `exponent(m_ij) + row_i + col_j` over the non-zero entries.
fn top<T: Real, const R: usize, const C: usize>(
    m: &SMatrix<T, R, C>,
    row: &[i32; R],
    col: &[i32; C],
) -> Option<i32> {
    let mut top: Option<i32> = None;
    for i in 0..R {
        for j in 0..C {
            if m[(i, j)] != T::zero() {
                let e = exponent(m[(i, j)]) + row[i] + col[j];
                top = Some(top.map_or(e, |t| t.max(e)));
            }
        }
    }
    top
}

/// Exponents `s_i` that bring the positive diagonal of a symmetric `m` to `[1, 4)` in
/// `2^(s_i + s_j) m_ij` (0 where the diagonal is not positive).
fn equilibration<T: Real, const K: usize>(m: &SMatrix<T, K, K>) -> [i32; K] {
    core::array::from_fn(|i| {
        if m[(i, i)] > T::zero() {
            -exponent(m[(i, i)]).div_euclid(2)
        } else {
            0
        }
    })
}

impl<T: Real, const N: usize, const M: usize> Input<T, N, M> {
    /// Checks `Q` and `R` (entries must be finite) and prepares the scaling.
    pub(crate) fn new(
        a: &SMatrix<T, N, N>,
        b: &SMatrix<T, N, M>,
        q: &SMatrix<T, N, N>,
        r: &SMatrix<T, M, M>,
    ) -> Result<Self, RiccatiError> {
        let a = Scaled::new(a);
        let mut q = Scaled::new(q);
        if !is_symmetric(&q.m) {
            return Err(RiccatiError::QNotSymmetric);
        }
        q.m = symmetrize(&q.m);
        // Semidefiniteness and rank of Q in equilibrated units (E Q E with unit diagonal):
        // a congruence by a diagonal changes neither, and the rank decision is then about
        // every state at its own scale, not only the largest.
        if (0..N).any(|i| q.m[(i, i)] < T::zero()) {
            return Err(RiccatiError::QNotPositiveSemidefinite);
        }
        let eq = equilibration(&q.m);
        let q_rank = psd_rank(&unit_entries(&q.m, &eq, &eq))
            .ok_or(RiccatiError::QNotPositiveSemidefinite)?;
        // R in equilibrated input units: R~ = S R S with unit diagonal (G = B R^-1 B^T is
        // unchanged with B S in place of B), so that inputs in different units are not
        // mistaken for a singular R.
        let r = Scaled::new_even(r);
        if r.zero || !is_symmetric(&r.m) || (0..M).any(|j| !(r.m[(j, j)] > T::zero())) {
            return Err(RiccatiError::RNotPositiveDefinite);
        }
        let s_in = equilibration(&r.m);
        let rt = Scaled::new_even(&scale_entries(&symmetrize(&r.m), 0, &s_in, &s_in));
        let l = cholesky(&rt.m).ok_or(RiccatiError::RNotPositiveDefinite)?;
        // R = 2^r_exp S^-1 (L L^T) S^-1, so W = L^-1 (B S)^T 2^(-r_exp / 2), G = W^T W.
        let r_exp = r.exp + rt.exp;
        let bs = scaled_entries(b, &[0; N], &s_in);
        let mut w = Scaled::new(&solve_lower(&l, &bs.m.transpose()));
        if !w.zero {
            w.exp += bs.exp - r_exp / 2;
        }
        let mut input = Self {
            a,
            w,
            q,
            l,
            r_exp,
            s: s_in,
            q_rank,
            eq,
            bal: [0; N],
            u0: 0,
            tau0: 0,
            mags: [None; 3],
        };
        input.balance();
        Ok(input)
    }

    /// Step 2 of the module documentation.
    fn balance(&mut self) {
        let ghat = mul(&self.w.m.transpose(), &self.w.m);
        let e_a = (!self.a.zero).then_some(self.a.exp);
        let e_g = mag(&ghat)
            .filter(|_| !self.w.zero)
            .map(|x| x + 2 * self.w.exp);
        let e_q = (!self.q.zero).then_some(self.q.exp);
        let u0 = match (e_g, e_q) {
            (Some(g), Some(q)) => (g - q).div_euclid(4),
            _ => 0,
        };
        let top = [e_a, e_g.map(|g| g - 2 * u0), e_q.map(|q| q + 2 * u0)]
            .into_iter()
            .flatten()
            .max()
            .unwrap_or(0);
        let tau0 = even_up(top);
        let mut a1 = ldexp_matrix(&self.a.m, self.a.exp - tau0);
        let mut g1 = ldexp_matrix(&ghat, 2 * self.w.exp - 2 * u0 - tau0);
        let mut q1 = ldexp_matrix(&self.q.m, self.q.exp + 2 * u0 - tau0);
        self.bal = balance(&mut a1, &mut g1, &mut q1);
        self.u0 = u0;
        self.tau0 = tau0;
        self.mags = [mag(&a1), mag(&g1), mag(&q1)];
    }

    /// The attempts, in order (see [`Branch`]).
    pub(crate) fn branches(&self) -> &'static [Branch] {
        match self.mags {
            [_, None, _] => &[Branch::Stable],
            [_, _, None] => &[Branch::Unstable, Branch::Regularized],
            [Some(ea), Some(eg), Some(eq)] if (eg + eq).div_euclid(2) - ea < -DOMINANT_BITS => {
                &[Branch::Stable, Branch::Regularized]
            }
            _ => &[Branch::Equal, Branch::Regularized],
        }
    }

    /// The problem scaled for `branch` (step 3 of the module documentation).
    pub(crate) fn problem(&self, branch: Branch) -> Problem<T, N, M> {
        let [ea, eg, eq] = self.mags;
        // Shift s of u: G' ~ 2^(eg - 2s), Q' ~ 2^(eq + 2s).
        let s = match (branch, ea, eg, eq) {
            (Branch::Equal, _, Some(g), Some(q)) => (g - q).div_euclid(4),
            (Branch::Stable, Some(a), _, Some(q)) => (a - q).div_euclid(2),
            (Branch::Unstable | Branch::Regularized, Some(a), Some(g), _) => (g - a).div_euclid(2),
            (_, None, Some(g), Some(q)) => (g - q).div_euclid(4),
            _ => 0,
        };
        let high = [ea, eg.map(|g| g - 2 * s), eq.map(|q| q + 2 * s)]
            .into_iter()
            .flatten()
            .max()
            .unwrap_or(0);
        let tau = self.tau0 + even_up(high);
        let u = self.u0 + s;
        let e = &self.bal;
        let neg = e.map(|x| -x);
        let zero_m = [0i32; M];
        let a = scale_entries(&self.a.m, self.a.exp - tau, &neg, e);
        let w = scale_entries(&self.w.m, self.w.exp - u - tau / 2, &zero_m, &neg);
        let q = scale_entries(&self.q.m, self.q.exp + 2 * u - tau, e, e);
        let g = mul(&w.transpose(), &w);
        Problem {
            a,
            w,
            g,
            q,
            l: self.l,
            branch,
            q_zero: self.q.zero,
            u,
            bal: self.bal,
            k_exp: tau / 2 - u - self.r_exp / 2,
            s: self.s,
        }
    }

    /// `(A, W^T)` for the stabilizability test, in units where the diagonal of `G` is
    /// about 1 (balanced units for the states with `G_ii = 0`); each matrix at its own
    /// scale, which the test does not depend on.
    pub(crate) fn for_stabilizability(&self) -> (SMatrix<T, N, N>, SMatrix<T, N, M>) {
        let g = self.w.m.transpose() * self.w.m;
        let d: [i32; N] = core::array::from_fn(|i| {
            if g[(i, i)] > T::zero() {
                exponent(g[(i, i)]).div_euclid(2)
            } else {
                self.bal[i]
            }
        });
        let neg = d.map(|x| -x);
        let a = unit_entries(&self.a.m, &neg, &d);
        let w = unit_entries(&self.w.m, &[0i32; M], &neg);
        (a, w.transpose())
    }

    /// `(A^T, Q)` for the detectability test, in units where the diagonal of `Q` is about 1
    /// (balanced units for the states with `Q_ii = 0`).
    pub(crate) fn for_detectability(&self) -> (SMatrix<T, N, N>, SMatrix<T, N, N>) {
        // x = D x~, D = diag(2^d): Q~ = D Q D, A~ = D^-1 A D.
        let d: [i32; N] = core::array::from_fn(|i| {
            if self.q.m[(i, i)] > T::zero() {
                self.eq[i]
            } else {
                self.bal[i]
            }
        });
        let neg = d.map(|x| -x);
        let a = unit_entries(&self.a.m, &neg, &d);
        let q = unit_entries(&self.q.m, &d, &d);
        (a.transpose(), q)
    }
}

impl<T: Real, const N: usize, const M: usize> Problem<T, N, M> {
    /// `P` and `K = R^-1 B^T P` in the given units from `P'` (`None` if an entry overflows
    /// or the largest one of a non-zero matrix falls below the normal range).
    #[allow(clippy::type_complexity)]
    pub(crate) fn unscale(
        &self,
        p: &SMatrix<T, N, N>,
    ) -> Option<(SMatrix<T, N, N>, SMatrix<T, M, N>)> {
        let e = &self.bal;
        let neg = e.map(|x| -x);
        let p_out = scale_entries(p, -2 * self.u, &neg, &neg);
        let k1 = super::linalg::solve_lower_transpose(&self.l, &mul(&self.w, p));
        let k_out = scale_entries(&k1, self.k_exp, &self.s, &neg);
        (representable(p, &p_out) && representable(&k1, &k_out)).then_some((p_out, k_out))
    }
}

/// Whether `scaled` (computed from `orig` by powers of two) kept its information: finite,
/// and its largest entry normal unless `orig` is zero.
fn representable<T: Real, const R: usize, const C: usize>(
    orig: &SMatrix<T, R, C>,
    scaled: &SMatrix<T, R, C>,
) -> bool {
    let tiny = if T::EPS > T::c(1e-10) {
        T::c(f32::MIN_POSITIVE as f64)
    } else {
        T::c(f64::MIN_POSITIVE)
    };
    let big = max_abs(scaled);
    big.is_finite() && (max_abs(orig) == T::zero() || big >= tiny)
}
