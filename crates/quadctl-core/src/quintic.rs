//! Quintic polynomial pieces shared by the piecewise references ([`crate::waypoints`],
//! [`crate::sampled`]): the quintic Hermite basis on the unit interval and the knot search.
//!
//! On a segment `[t0, t1]` of length `h = t1 - t0` with normalised time `tau = (t - t0) / h`, the
//! quintic that matches position, velocity and acceleration at both ends is
//!
//! ```text
//! p(tau) = p0 + H5(tau) (p1 - p0) + h (H1(tau) v0 + H4(tau) v1) + h^2 (H2(tau) a0 + H3(tau) a1)
//!
//! H5 = 10 tau^3 - 15 tau^4 + 6 tau^5          (the minimum-jerk profile; H0 = 1 - H5)
//! H1 = tau - 6 tau^3 + 8 tau^4 - 3 tau^5
//! H4 = -4 tau^3 + 7 tau^4 - 3 tau^5
//! H2 = tau^2 (1 - tau)^3 / 2
//! H3 = tau^3 (1 - tau)^2 / 2
//! ```
//!
//! Each basis function has value, first and second derivative 1 at exactly one end condition and
//! 0 at the other five, so `p`, `dp/dt` and `d^2p/dt^2` take the given values at both ends, and
//! velocity and acceleration are the exact time derivatives (`d/dt = (1/h) d/dtau`).
//! With `v0 = v1 = a0 = a1 = 0` only `H5` is left: the rest-to-rest minimum-jerk segment
//! (Flash and Hogan, "The coordination of arm movements", J. Neurosci. 5(7), 1985).

use crate::real::Real;

/// A basis function's value and its first two derivatives with respect to `tau`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Basis<T> {
    /// `H(tau)`.
    pub value: T,
    /// `dH/dtau`.
    pub d1: T,
    /// `d^2H/dtau^2`.
    pub d2: T,
}

/// Evaluates `c0 + c1 x + c2 x^2 + ...` (Horner), coefficients in `f64` converted to `T`.
#[inline]
fn poly<T: Real>(c: &[f64], x: T) -> T {
    c.iter().rev().fold(T::zero(), |acc, &k| acc * x + T::c(k))
}

/// The quintic `H(tau) = c0 + c1 tau + ... + c5 tau^5` with its first two derivatives, whose
/// coefficients `(k + 1) c_k+1` and `(k + 2)(k + 1) c_k+2` are exact in `f64` for the basis
/// below (small integers and halves).
#[inline]
fn quintic<T: Real>(c: &[f64; 6], tau: T) -> Basis<T> {
    let d1 = [c[1], 2.0 * c[2], 3.0 * c[3], 4.0 * c[4], 5.0 * c[5]];
    let d2 = [2.0 * c[2], 6.0 * c[3], 12.0 * c[4], 20.0 * c[5]];
    Basis {
        value: poly(c, tau),
        d1: poly(&d1, tau),
        d2: poly(&d2, tau),
    }
}

/// The minimum-jerk profile `H5`, rising from 0 to 1 with zero slope and curvature at both ends:
///
/// ```text
/// H5   = 10 tau^3 - 15 tau^4 + 6 tau^5
/// H5'  = 30 tau^2 (1 - tau)^2
/// H5'' = 60 tau (1 - tau) (1 - 2 tau)
/// ```
///
/// `H5(0) = 0` and `H5(1) = 1` exactly in floating point (the coefficients sum to 1 exactly).
#[inline]
pub(crate) fn min_jerk<T: Real>(tau: T) -> Basis<T> {
    quintic(&[0.0, 0.0, 0.0, 10.0, -15.0, 6.0], tau)
}

/// The velocity basis functions `(H1, H4)` (unit slope at the start, respectively the end).
#[inline]
pub(crate) fn velocity_basis<T: Real>(tau: T) -> (Basis<T>, Basis<T>) {
    (
        quintic(&[0.0, 1.0, 0.0, -6.0, 8.0, -3.0], tau),
        quintic(&[0.0, 0.0, 0.0, -4.0, 7.0, -3.0], tau),
    )
}

/// The acceleration basis functions `(H2, H3)` (unit curvature at the start, respectively the
/// end).
#[inline]
pub(crate) fn acceleration_basis<T: Real>(tau: T) -> (Basis<T>, Basis<T>) {
    (
        quintic(&[0.0, 0.0, 0.5, -1.5, 1.5, -0.5], tau),
        quintic(&[0.0, 0.0, 0.0, 0.5, -1.0, 0.5], tau),
    )
}

/// Where `t` falls among `n >= 2` strictly increasing knot times `time(0) < ... < time(n - 1)`:
/// the segment `k` in `0..=n-2` with `time(k) <= t < time(k + 1)` (the last segment also takes
/// `t >= time(n - 1)`, and the first `t < time(0)`), and `tau = (t - time(k)) / h` clamped to
/// `[0, 1]`, with `h = time(k + 1) - time(k)`. Binary search: `O(log n)`, no indexing.
#[inline]
pub(crate) fn locate<T: Real>(n: usize, time: impl Fn(usize) -> T, t: T) -> (usize, T, T) {
    // Invariant: time(lo) <= t (or lo = 0) and t < time(hi) (or hi = n - 1).
    let (mut lo, mut hi) = (0usize, n.saturating_sub(1));
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        if time(mid) <= t {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let (t0, t1) = (time(lo), time(lo + 1));
    let h = t1 - t0;
    let tau = ((t - t0) / h).max(T::zero()).min(T::one());
    (lo, tau, h)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The six end conditions (value, slope, curvature at 0 and at 1) of each basis function:
    /// exactly one is 1, the others 0 (evaluated at exact float points 0 and 1, so exact).
    #[test]
    fn each_basis_function_meets_one_end_condition() {
        let at = |tau: f64| {
            let (h1, h4) = velocity_basis(tau);
            let (h2, h3) = acceleration_basis(tau);
            [min_jerk(tau), h1, h4, h2, h3]
        };
        let (b0, b1) = (at(0.0), at(1.0));
        // Which end condition equals 1: (end, derivative order).
        let want = [(1, 0), (0, 1), (1, 1), (0, 2), (1, 2)];
        for (i, &(end, order)) in want.iter().enumerate() {
            for (e, b) in [b0[i], b1[i]].iter().enumerate() {
                for (o, x) in [b.value, b.d1, b.d2].iter().enumerate() {
                    let expect = if (e, o) == (end, order) { 1.0 } else { 0.0 };
                    assert_eq!(*x, expect, "basis {i}, end {e}, order {o}");
                }
            }
        }
    }

    /// `d1` and `d2` are the derivatives of `value` (central differences at h = 1e-5: truncation
    /// `h^2 |H'''| / 6 <= 1e-10 * 360 / 6`, rounding `EPS * 10 / h ~ 2e-10`).
    #[test]
    fn derivatives_match_finite_differences() {
        let h = 1e-5;
        let all = |tau: f64| {
            let (h1, h4) = velocity_basis(tau);
            let (h2, h3) = acceleration_basis(tau);
            [min_jerk(tau), h1, h4, h2, h3]
        };
        for k in 1..100 {
            let tau = k as f64 / 100.0;
            let (p, m, c) = (all(tau + h), all(tau - h), all(tau));
            for i in 0..5 {
                let d1 = (p[i].value - m[i].value) / (2.0 * h);
                let d2 = (p[i].d1 - m[i].d1) / (2.0 * h);
                assert!((d1 - c[i].d1).abs() < 1e-8, "basis {i} d1 at {tau}");
                assert!((d2 - c[i].d2).abs() < 1e-8, "basis {i} d2 at {tau}");
            }
        }
    }

    #[test]
    fn locate_finds_the_segment() {
        let knots = [0.0, 1.0, 2.5, 4.0];
        let time = |i: usize| knots.get(i).copied().unwrap_or(0.0);
        assert_eq!(locate(4, time, -1.0), (0, 0.0, 1.0));
        assert_eq!(locate(4, time, 0.5), (0, 0.5, 1.0));
        assert_eq!(locate(4, time, 1.0), (1, 0.0, 1.5));
        assert_eq!(locate(4, time, 3.25), (2, 0.5, 1.5));
        assert_eq!(locate(4, time, 4.0), (2, 1.0, 1.5));
        assert_eq!(locate(4, time, 9.0), (2, 1.0, 1.5));
        assert_eq!(locate(2, time, 0.25), (0, 0.25, 1.0));
    }
}
