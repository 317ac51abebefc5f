//! The tick's own trigonometry: single-precision sine and cosine that stay in single precision,
//! an `atan2` for the attitude of an estimator's rotation and an `atan` for the reference angles
//! (43), (44), both in both precisions.
//!
//! The `libm` crate's `sinf`, `cosf` and `sincosf` (the FreeBSD/musl kernels `k_sinf`, `k_cosf`
//! and `rem_pio2f`) evaluate their polynomials and the argument reduction in `f64`. On a
//! Cortex-M4F, whose FPU is single precision only, every one of those operations is a software
//! call (`__muldf3`, `__adddf3`): they were half of the firmware tick's cycles and took the worst
//! tick over its 5 % budget (BENCHMARKS.md, "On the target").
//!
//! [`sin_cos_f32`] reduces the argument by `pi/2` in three parts (Cody and Waite) and evaluates
//! minimax polynomials on `[-pi/4, pi/4]` in `f32` only: the reduction is exact to the last bit
//! for `|x| <= REDUCTION_LIMIT`, and the result is within 2 ulp of the correctly rounded sine and
//! cosine there (tested against `f64` below and in `tests/properties.rs`). Beyond that limit
//! (angles of thousands of radians, which no attitude has) it defers to `libm` (through
//! nalgebra's `ComplexField`). NaN and infinities give NaN, as `libm` does.
//!
//! [`atan2_f64`] and [`atan2_f32`] turn the rotation's entries into the ZYX angles of
//! [`crate::EstimatedState`] (three per tick). They reduce `a = |y| / |x|` to `|r| <= 0.26`
//! around one of five centres, in the ratio form that needs one division and no `y / x`, and
//! evaluate an odd polynomial fitted for this crate (below), at about half the instructions of
//! glibc's `atan` and in `f32` in single precision only. Tested below over the whole range:
//! worst 1 ulp from libm's `atan2` in `f64`, 1.39 ulp from the true value in `f32`.
//! [`atan_f64`] and [`atan_f32`] are the same reduction at `x = 1` (1 ulp from libm's `atan`,
//! 1.42 ulp in `f32`); the polynomial is evaluated by Estrin's scheme.

use crate::real::Real;

/// `|x|` up to which the three-part reduction is accurate: `|j| <= 5216`, whose products with
/// the short `PIO2_HI` and `PIO2_MID` are exact in `f32`.
pub const REDUCTION_LIMIT: f32 = 8192.0;

/// `pi/2` in three parts (Cephes' `DP1`, `DP2`, `DP3`, doubled): the first two with 8 and 11
/// significant bits, so `j * PIO2_HI` and `j * PIO2_MID` are exact for `|j| < 2^13`; the three
/// sum to `pi/2` within 2e-15.
const PIO2_HI: f32 = 1.570_312_5; // 201/128
const PIO2_MID: f32 = 4.837_513e-4; // 0x39fd_a000
const PIO2_LO: f32 = 7.549_79e-8;
const TWO_OVER_PI: f32 = core::f32::consts::FRAC_2_PI;

/// Minimax coefficients of `sin(r) = r + r^3 (S1 + r^2 (S2 + r^2 S3))` and
/// `cos(r) = 1 - r^2/2 + r^4 (C1 + r^2 (C2 + r^2 C3))` on `[-pi/4, pi/4]`, the single-precision
/// sets of the Cephes library (S. L. Moshier, `sinf.c`).
const S1: f32 = -1.666_665_5e-1;
const S2: f32 = 8.332_161e-3;
const S3: f32 = -1.951_529_6e-4;
const C1: f32 = 4.166_664_6e-2;
const C2: f32 = -1.388_731_6e-3;
const C3: f32 = 2.443_315_7e-5;

/// `(sin x, cos x)` in single precision only (see the module docs).
#[inline]
pub fn sin_cos_f32(x: f32) -> (f32, f32) {
    if !x.is_finite() {
        return (f32::NAN, f32::NAN);
    }
    if x.abs() > REDUCTION_LIMIT {
        return nalgebra::ComplexField::sin_cos(x);
    }
    // j = round(x 2/pi); |j| <= 5216, exact in f32 and in i32.
    let jf = round_half_away(x * TWO_OVER_PI);
    let r = ((x - jf * PIO2_HI) - jf * PIO2_MID) - jf * PIO2_LO;
    let z = r * r;
    let s = r + r * z * (S1 + z * (S2 + z * S3));
    let c = 1.0 - 0.5 * z + z * z * (C1 + z * (C2 + z * C3));
    match (jf as i32) & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// `round` without `libm` (half away from zero), for `|x| < 2^23`.
#[inline]
fn round_half_away(x: f32) -> f32 {
    let t = (x.abs() + 0.5) as i32 as f32;
    if x < 0.0 { -t } else { t }
}

/// The bounds on `a = |y| / |x|` between the reduction's centres `0, 1/2, 1, 2, inf`.
/// `tan(1/4)`: below it `a` is not reduced, so that no angle under `1/4` (the binade where an
/// ulp is smallest against the reduced part) carries the reduction's round-off. Then
/// `tan((atan c1 + atan c2) / 2)` between neighbouring centres (`|r| <= 0.1623`), and `4`
/// before infinity, where the reduction around `2` stops being exact. `|r| <= 0.2554` in all.
const BOUNDS: [f64; 4] = [
    0.255_341_921_221_036_3,
    0.720_759_220_056_126_4,
    1.387_425_886_722_793,
    4.0,
];

/// The centres `1/2`, `1`, `2` (powers of two: `c |x|` is exact, and so is `|y| - c |x|` on the
/// centre's interval, by Sterbenz's lemma, leaving two roundings in `r`) and their arc tangents
/// split as `hi + lo` (`hi` rounded to `f64`, `lo` the rest; 50 digits, mpmath), with `pi/2` for
/// the reduction around infinity.
const ATAN_CENTRES: [(f64, f64); 4] = [
    (0.463_647_609_000_806_1, 2.269_877_745_296_168_7e-17),
    (core::f64::consts::FRAC_PI_4, 3.061_616_997_868_383e-17),
    (1.107_148_717_794_090_4, 9.404_471_373_566_38e-17),
    (core::f64::consts::FRAC_PI_2, 6.123_233_995_736_766e-17),
];
/// The part of `pi` below `f64`'s `PI`.
const PI_LO: f64 = 1.224_646_799_147_353_2e-16;

/// `atan(r) = r + r^3 P(r^2)` on `r^2 <= 0.0667`: the coefficients of `P`, highest power first.
/// Chebyshev fits made for this crate (mpmath `chebyfit`, 50 digits) of
/// `(atan(sqrt z) - sqrt z) / z^(3/2)`; their maximum errors, 7.3e-18 (`f64`, 9 terms) and
/// 1.2e-8 (`f32`, 4 terms), are below a hundredth of an ulp of `atan(r)` after the factor `r^2`.
const POLY_F64: [f64; 9] = [
    -0.040_369_137_364_790_2,
    0.057_368_679_492_936_8,
    -0.066_571_052_833_394_7,
    0.076_919_374_232_166_35,
    -0.090_909_006_206_643_87,
    0.111_111_110_019_032_26,
    -0.142_857_142_850_073_66,
    0.199_999_999_999_982_35,
    -0.333_333_333_333_333_3,
];
const POLY_F32: [f32; 4] = [0.099_864_55, -0.142_399_31, 0.199_993_95, -0.333_333_3];

/// `atan2(y, x)` in `(-pi, pi]` for the tick in `f64` (see the module docs): within 1 ulp of
/// libm's. `y = -0` counts as positive (`atan2(-0, -1) = pi`); `x = y = 0` and NaN give NaN; an
/// infinite `y` with finite `x` gives `+-pi/2`. For `|x|` or `|y|` above half the largest
/// finite value the reduction can overflow and the result be NaN (the tick's arguments are
/// entries of a rotation, at most `1e8`).
#[inline]
pub fn atan2_f64(y: f64, x: f64) -> f64 {
    atan2_reduced(y, x, &POLY_F64)
}

/// `atan2(y, x)` in single precision only, as [`atan2_f64`]: within 1.39 ulp of the true value
/// (worst case found by the tests below), within 2 ulp asserted.
#[inline]
pub fn atan2_f32(y: f32, x: f32) -> f32 {
    atan2_reduced(y, x, &POLY_F32)
}

/// `atan(x)` for the tick in `f64`: [`atan2_f64`]`(x, 1)` with the sign of `x` kept (so
/// `atan(-0) = -0`, as libm's). With `x = 1` folded in, a tilt below 14 deg (`|x| <= 0.2553`)
/// costs no division. Within 1 ulp of libm's `atan` (tested below). `+-Inf` gives `+-pi/2`, NaN
/// gives NaN.
#[inline]
pub fn atan_f64(x: f64) -> f64 {
    atan_reduced(x, &POLY_F64)
}

/// `atan(x)` in single precision only, as [`atan_f64`]: within 2 ulp of the true value.
#[inline]
pub fn atan_f32(x: f32) -> f32 {
    atan_reduced(x, &POLY_F32)
}

/// `atan(|x|)` by the reduction of [`atan2_reduced`] at `x = 1`, then the sign of `x`.
#[inline(always)]
fn atan_reduced<T: Real, const N: usize>(x: T, poly: &[T; N]) -> T {
    let a = atan2_reduced(x.abs(), T::one(), poly);
    if x.is_sign_negative() { -a } else { a }
}

/// The reduction and the polynomial of [`atan2_f64`] and [`atan2_f32`]. For `a = |y| / |x|` near
/// a centre `c`, `atan(a) = atan(c) + atan(r)` with `r = (a - c) / (1 + a c)`, written as
/// `r = (|y| - c |x|) / (|x| + c |y|)`; around infinity `atan(a) = pi/2 + atan(-|x| / |y|)`.
#[inline(always)]
fn atan2_reduced<T: Real, const N: usize>(y: T, x: T, poly: &[T; N]) -> T {
    let (ay, ax) = (y.abs(), x.abs());
    let b = |i: usize| T::c(BOUNDS[i]) * ax;
    let first_quadrant = if ay <= b(0) {
        odd_poly(ay / ax, poly)
    } else {
        let half = T::c(0.5);
        // Each branch names its centre's constants, so that their split folds at compile time
        // (split at run time, from an index, it costs f64 arithmetic, which a Cortex-M4F does in
        // software).
        let (num, den, (hi, lo)) = if ay <= b(1) {
            (ay - half * ax, ax + half * ay, split::<T>(ATAN_CENTRES[0]))
        } else if ay <= b(2) {
            (ay - ax, ax + ay, split::<T>(ATAN_CENTRES[1]))
        } else if ay <= b(3) {
            (ay - (ax + ax), ax + (ay + ay), split::<T>(ATAN_CENTRES[2]))
        } else {
            // NaN lands here and stays NaN.
            (-ax, ay, split::<T>(ATAN_CENTRES[3]))
        };
        hi + (odd_poly(num / den, poly) + lo)
    };
    let a = if x < T::zero() {
        (split::<T>((core::f64::consts::PI, PI_LO)).0 - first_quadrant)
            + split::<T>((core::f64::consts::PI, PI_LO)).1
    } else {
        first_quadrant
    };
    if y < T::zero() { -a } else { a }
}

/// `hi + lo` (an `f64` pair) as a pair in `T`: `hi` rounded to `T`, `lo` the rest (constants:
/// the conversions fold at compile time).
#[inline(always)]
fn split<T: Real>((hi, lo): (f64, f64)) -> (T, T) {
    let h = T::c(hi);
    (h, T::c((hi - h.to_f64()) + lo))
}

/// `r + r^3 P(r^2)`, `P` by Estrin's scheme: pairs `c_i z + c_(i+1)` combined with `z^2`, `z^4`,
/// ..., a dependency chain of about `2 log2 N` multiply-adds instead of Horner's `N` (the tick's
/// latency, not its instruction count, is what the polynomial adds to: 72 cycles of chain for
/// Horner's 9 terms in f64 at 4-cycle multiplies and adds, 32 for Estrin's).
#[inline(always)]
fn odd_poly<T: Real, const N: usize>(r: T, poly: &[T; N]) -> T {
    let z = r * r;
    r + r * z * estrin(z, poly)
}

/// `P(z) = poly[0] z^(N-1) + ... + poly[N-1]` (highest power first) by Estrin's scheme.
#[inline(always)]
fn estrin<T: Real, const N: usize>(z: T, poly: &[T; N]) -> T {
    // Level 0: the coefficients from the lowest power up; each level halves the list,
    // combining neighbours as `lo + hi x` with `x = z, z^2, z^4, ...`.
    let mut terms = [T::zero(); N];
    for (t, &c) in terms.iter_mut().zip(poly.iter().rev()) {
        *t = c;
    }
    let (mut len, mut x) = (N, z);
    while len > 1 {
        let half = len / 2;
        for i in 0..half {
            terms[i] = terms[2 * i] + terms[2 * i + 1] * x;
        }
        if len % 2 == 1 {
            terms[half] = terms[len - 1];
        }
        len = half + len % 2;
        x = x * x;
    }
    terms[0]
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::ComplexField;

    /// Distance in units in the last place between an `f32` and the `f64` truth.
    fn ulp_err(got: f32, want: f64) -> f64 {
        let ulp = if want == 0.0 {
            f64::from(f32::MIN_POSITIVE)
        } else {
            let w = want as f32;
            f64::from(f32::from_bits(w.abs().to_bits() + 1) - w.abs())
        };
        (f64::from(got) - want).abs() / ulp
    }

    #[test]
    fn within_two_ulp_of_the_f64_functions() {
        let mut worst: f64 = 0.0;
        // Dense near the attitudes the controller sees, then out to the reduction limit.
        let mut x = -8.0f32;
        while x <= 8.0 {
            let (s, c) = sin_cos_f32(x);
            let xd = f64::from(x);
            worst = worst
                .max(ulp_err(s, ComplexField::sin(xd)))
                .max(ulp_err(c, ComplexField::cos(xd)));
            x += 1.0e-4;
        }
        let mut x = 8.0f32;
        while x <= REDUCTION_LIMIT {
            for v in [x, -x] {
                let (s, c) = sin_cos_f32(v);
                let vd = f64::from(v);
                // Absolute error near the zeros, where one ulp of the result is tiny.
                assert!(
                    (f64::from(s) - ComplexField::sin(vd)).abs() <= 2.0 * f64::from(f32::EPSILON)
                );
                assert!(
                    (f64::from(c) - ComplexField::cos(vd)).abs() <= 2.0 * f64::from(f32::EPSILON)
                );
            }
            x *= 1.001;
        }
        assert!(worst <= 2.0, "worst {worst} ulp");
    }

    #[test]
    fn exact_points_and_non_finite_inputs() {
        assert_eq!(sin_cos_f32(0.0), (0.0, 1.0));
        let (s, c) = sin_cos_f32(-0.0);
        assert!(s == 0.0 && c == 1.0);
        for x in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
            let (s, c) = sin_cos_f32(x);
            assert!(s.is_nan() && c.is_nan());
        }
        // Beyond the reduction limit: libm's values.
        assert_eq!(sin_cos_f32(1.0e6), ComplexField::sin_cos(1.0e6f32));
        // Magnitudes never exceed 1.
        let mut x = -4.0f32;
        while x < 4.0 {
            let (s, c) = sin_cos_f32(x);
            assert!(s.abs() <= 1.0 && c.abs() <= 1.0, "{x}");
            x += 0.37e-3;
        }
    }
}

#[cfg(test)]
mod atan2_tests {
    extern crate std;
    use super::*;
    use core::f64::consts::{FRAC_PI_2, PI};

    /// Units in the last place of `want` (as a `T`) between `got` and `want`.
    fn ulps<T: Real>(got: T, want: f64) -> f64 {
        let w = T::c(want).abs();
        let ulp = if w == T::zero() {
            T::c(f64::MIN_POSITIVE).to_f64()
        } else {
            // The spacing above |want| in T: T's epsilon scaled to the binade of |want|.
            let binade = 2f64.powi(want.abs().log2().floor() as i32);
            T::EPS.to_f64() * binade
        };
        (got.to_f64() - want).abs() / ulp
    }

    /// `(y, x)` pairs over the whole range: every direction at radii from `1 / big` to `big`,
    /// ratios `y / x` from `1 / big` to `big` in all four quadrants, and points dense around the
    /// reduction's bounds.
    fn cases(big: f64, mut f: impl FnMut(f64, f64)) {
        let n = 200_000;
        for i in 0..=n {
            let a = -PI + 2.0 * PI * i as f64 / n as f64;
            let (s, c) = a.sin_cos();
            for r in [1.0 / big, 1e-3, 1.0, 7.0, big] {
                f(r * s, r * c);
            }
        }
        let decades = big.log10().floor() as i32 * 10;
        for k in -decades..=decades {
            let t = 10f64.powf(f64::from(k) / 10.0);
            for (sy, sx) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
                f(sy * t, sx);
                f(sy, sx / t);
            }
        }
        for b in BOUNDS {
            for j in -1000..=1000 {
                f(b * (1.0 + j as f64 * 1e-13), 1.0);
            }
        }
    }

    /// The worst error of `at` over [`cases`] in ulps of the reference, libm's `f64` `atan2` of
    /// the same inputs (with this module's convention `-0 = +0` for `y`), and where.
    fn worst<T: Real>(big: f64, at: impl Fn(T, T) -> T) -> (f64, (T, T)) {
        let (mut worst, mut arg) = (0.0f64, (T::zero(), T::zero()));
        cases(big, |y, x| {
            let (y, x) = (T::c(y), T::c(x));
            let got = at(y, x);
            assert!(got.abs() <= T::pi(), "atan2({y}, {x}) = {got}");
            let e = ulps(got, (y.to_f64() + 0.0).atan2(x.to_f64()));
            if e > worst {
                (worst, arg) = (e, (y, x));
            }
        });
        (worst, arg)
    }

    /// `f64`: the worst distance from libm's `atan2`, printed (`-- --nocapture`).
    #[test]
    fn atan2_f64_within_two_ulp_of_libm() {
        let (worst, at) = worst(1e300, atan2_f64);
        std::println!("atan2_f64: worst {worst:.3} ulp of libm, at {at:?}");
        assert!(worst <= 2.0, "worst {worst} ulp at {at:?}");
    }

    /// `f32`: the worst error against the true value (libm's `f64` `atan2`), printed.
    #[test]
    fn atan2_f32_within_two_ulp_of_the_true_value() {
        let (worst, at) = worst(1e30, atan2_f32);
        std::println!("atan2_f32: worst {worst:.3} ulp of the true value, at {at:?}");
        assert!(worst <= 2.0, "worst {worst} ulp at {at:?}");
    }

    /// The axes, signed zeros, infinities and NaN.
    #[test]
    fn atan2_special_values() {
        fn check<T: Real>(at: impl Fn(T, T) -> T) {
            let t = |v: f64| T::c(v);
            let (inf, nan) = (t(f64::INFINITY), t(f64::NAN));
            assert_eq!(at(t(0.0), t(1.0)), t(0.0));
            assert_eq!(at(t(0.0), t(-1.0)), t(PI));
            assert_eq!(at(t(-0.0), t(-1.0)), t(PI)); // -0 counts as positive: (-pi, pi]
            assert_eq!(at(t(1.0), t(0.0)), t(FRAC_PI_2));
            assert_eq!(at(t(-1.0), t(0.0)), t(-FRAC_PI_2));
            assert_eq!(at(t(1.0), t(1.0)), t(core::f64::consts::FRAC_PI_4));
            assert_eq!(at(t(-1.0), t(-1.0)), t(-3.0 * core::f64::consts::FRAC_PI_4));
            assert_eq!(at(inf, t(3.0)), t(FRAC_PI_2));
            assert_eq!(at(t(3.0), inf), t(0.0));
            assert_eq!(at(t(3.0), -inf), t(PI));
            for (y, x) in [(t(0.0), t(0.0)), (nan, t(1.0)), (t(1.0), nan), (inf, inf)] {
                assert!(!at(y, x).is_finite() && at(y, x) != at(y, x));
            }
        }
        check::<f64>(atan2_f64);
        check::<f32>(atan2_f32);
        assert_eq!(atan2_f64(1e-300, 1.0), 1e-300);
        assert_eq!(atan2_f32(1e-30, 1.0), 1e-30);
    }

    /// `atan` agrees with libm's within 1 ulp in `f64` and with the truth within 2 ulp in
    /// `f32`, over the tick's range (dense near 0 and every reduction bound) and far beyond.
    #[test]
    fn atan_within_one_ulp_of_libm() {
        let (mut worst64, mut worst32): (f64, f64) = (0.0, 0.0);
        let mut check = |x: f64| {
            for v in [x, -x] {
                worst64 = worst64.max(ulps(atan_f64(v), v.atan()));
                let v32 = v as f32;
                worst32 = worst32.max(ulps(atan_f32(v32), f64::from(v32).atan()));
            }
        };
        for i in 0..=400_000 {
            check(i as f64 * 2.5e-5); // [0, 10], through the four bounds
        }
        for k in -300..=300 {
            check(10f64.powf(f64::from(k) / 10.0)); // 1e-30 .. 1e30
        }
        for b in BOUNDS {
            for j in -2000..=2000 {
                check(b * (1.0 + f64::from(j) * 1e-9));
            }
        }
        assert!(worst64 <= 1.0, "f64: worst {worst64} ulp");
        assert!(worst32 <= 2.0, "f32: worst {worst32} ulp");
        std::println!("atan: worst {worst64} ulp (f64, from libm), {worst32} ulp (f32, from f64)");
    }

    #[test]
    fn atan_special_values() {
        assert_eq!(atan_f64(0.0).to_bits(), 0.0f64.to_bits());
        assert_eq!(atan_f64(-0.0).to_bits(), (-0.0f64).to_bits());
        assert_eq!(atan_f32(-0.0).to_bits(), (-0.0f32).to_bits());
        assert_eq!(atan_f64(f64::INFINITY), FRAC_PI_2);
        assert_eq!(atan_f64(f64::NEG_INFINITY), -FRAC_PI_2);
        assert_eq!(atan_f32(f32::INFINITY), core::f32::consts::FRAC_PI_2);
        assert!(atan_f64(f64::NAN).is_nan() && atan_f32(f32::NAN).is_nan());
        assert_eq!(atan_f64(1.0), core::f64::consts::FRAC_PI_4);
        // Odd: atan(-x) = -atan(x) to the bit.
        for x in [1e-300, 0.1, 0.2553, 0.7, 1.3, 3.9, 4.1, 1e300] {
            assert_eq!(atan_f64(-x), -atan_f64(x));
        }
    }
}
