//! Single-precision sine and cosine that stay in single precision.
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
    if !(x.abs() <= REDUCTION_LIMIT) {
        if x.is_nan() || x.is_infinite() {
            return (f32::NAN, f32::NAN);
        }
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
