//! Eigenvalues of a small real matrix block, allocation- and panic-free: Householder
//! reduction to Hessenberg form, then the Francis double-shift QR iteration (the `hqr`
//! algorithm of Wilkinson & Reinsch, Handbook for Automatic Computation II (1971), as written in
//! Press et al., Numerical Recipes, 3rd ed. (2007), 11.6). Used only to classify a failed
//! solve (which modes the input cannot reach or the cost cannot see), never on the fast path.

use super::householder::{self, Side};
use crate::Real;

/// Sweeps of the QR iteration per eigenvalue before giving up (the classic 30, with
/// exceptional shifts at 10 and 20).
const MAX_ITS: usize = 30;

/// Eigenvalues `(re, im)` of the trailing block `h[lo.., lo..]` of a row-major `N x N` array
/// (entries outside the block are ignored), and for each the largest entry of the diagonal
/// block of the Hessenberg form it belongs to (the blocks between exactly zero subdiagonal
/// entries, which the QR iteration treats separately: the scale of its rounding for that
/// eigenvalue). `None` if the QR iteration does not converge or an entry is not finite. The
/// result holds the eigenvalues in `re[lo..]`, `im[lo..]`, the scales in `scale[lo..]`.
#[allow(clippy::needless_range_loop, clippy::type_complexity)]
pub(crate) fn eigenvalues<T: Real, const N: usize>(
    h: &[[T; N]; N],
    lo: usize,
) -> Option<([T; N], [T; N], [T; N])> {
    let mut a = *h;
    hessenberg(&mut a, lo);
    let mut scale = [T::zero(); N];
    let mut start = lo;
    for end in lo..N {
        if end + 1 == N || a[end + 1][end] == T::zero() {
            let mut s = T::zero();
            if end == start + 1 {
                // A 2 x 2 block: its eigenvalues depend on the diagonal and on the product of
                // the off-diagonal entries (a diagonal similarity, which rounds nothing,
                // changes each but not the product), so the product is the scale, not the
                // larger of the two.
                s = a[start][start]
                    .abs()
                    .max(a[end][end].abs())
                    .max((a[start][end] * a[end][start]).abs().sqrt());
            } else {
                for i in start..=end {
                    for j in start..=end {
                        s = s.max(a[i][j].abs());
                    }
                }
            }
            for x in scale.iter_mut().take(end + 1).skip(start) {
                *x = s;
            }
            start = end + 1;
        }
    }
    let (wr, wi) = hqr(&mut a, lo)?;
    Some((wr, wi, scale))
}

/// Householder reduction of `a[lo.., lo..]` to upper Hessenberg form (a similarity).
#[allow(clippy::needless_range_loop)]
fn hessenberg<T: Real, const N: usize>(a: &mut [[T; N]; N], lo: usize) {
    let zero = T::zero();
    for k in lo..N.saturating_sub(2) {
        // Reflector zeroing a[k+2.., k].
        let mut scale = zero;
        for i in (k + 1)..N {
            scale += a[i][k].abs();
        }
        if scale == zero {
            continue;
        }
        if (k + 2..N).all(|i| a[i][k] == zero) {
            // Already Hessenberg in this column: no reflection (which would mix nothing but
            // could still round).
            continue;
        }
        let mut v = [zero; N];
        let mut s2 = zero;
        for i in (k + 1)..N {
            v[i] = a[i][k] / scale;
            s2 += v[i] * v[i];
        }
        let alpha = if v[k + 1] >= zero {
            -s2.sqrt()
        } else {
            s2.sqrt()
        };
        v[k + 1] -= alpha;
        let Some(beta) = householder::beta(&v, (k + 1)..N) else {
            continue;
        };
        // a <- (I - beta v v^T) a (I - beta v v^T) on the block.
        householder::reflect(a, &v, beta, Side::Left, (k + 1)..N, lo..N);
        householder::reflect(a, &v, beta, Side::Right, lo..N, (k + 1)..N);
        for i in (k + 2)..N {
            a[i][k] = zero;
        }
    }
}

/// `|a|` with the sign of `b`.
fn sign<T: Real>(a: T, b: T) -> T {
    if b >= T::zero() { a.abs() } else { -a.abs() }
}

/// Francis double-shift QR on the upper Hessenberg block `a[lo.., lo..]`.
#[allow(
    clippy::needless_range_loop,
    clippy::type_complexity,
    clippy::many_single_char_names
)]
fn hqr<T: Real, const N: usize>(a: &mut [[T; N]; N], lo: usize) -> Option<([T; N], [T; N])> {
    let zero = T::zero();
    let mut wr = [zero; N];
    let mut wi = [zero; N];
    if lo >= N {
        return Some((wr, wi));
    }
    let mut anorm = zero;
    for i in lo..N {
        for j in i.saturating_sub(1).max(lo)..N {
            anorm += a[i][j].abs();
        }
    }
    if !anorm.is_finite() {
        return None;
    }
    let half = T::c(0.5);
    // Indices are kept as isize so that `nn - 2` etc. never wrap; every access is at an index
    // in lo..N, checked by the loop structure (and `get`/`set` below return 0 / do nothing
    // otherwise, so a logic slip cannot panic).
    let lo_i = lo as isize;
    let mut nn = N as isize - 1;
    let mut t = zero;
    let at = |a: &[[T; N]; N], i: isize, j: isize| -> T {
        if i >= 0 && j >= 0 && (i as usize) < N && (j as usize) < N {
            a[i as usize][j as usize]
        } else {
            T::zero()
        }
    };
    fn put<T: Real, const N: usize>(a: &mut [[T; N]; N], i: isize, j: isize, v: T) {
        if i >= 0 && j >= 0 && (i as usize) < N && (j as usize) < N {
            a[i as usize][j as usize] = v;
        }
    }
    let (mut p, mut q, mut r) = (zero, zero, zero);
    while nn >= lo_i {
        let mut its = 0;
        loop {
            // A small subdiagonal element splits the matrix.
            let mut l = nn;
            while l > lo_i {
                let mut s = at(a, l - 1, l - 1).abs() + at(a, l, l).abs();
                if s == zero {
                    s = anorm;
                }
                if at(a, l, l - 1).abs() + s == s {
                    put(a, l, l - 1, zero);
                    break;
                }
                l -= 1;
            }
            let mut x = at(a, nn, nn);
            if l == nn {
                // One root.
                wr[nn as usize] = x + t;
                wi[nn as usize] = zero;
                nn -= 1;
                break;
            }
            let mut y = at(a, nn - 1, nn - 1);
            let mut w = at(a, nn, nn - 1) * at(a, nn - 1, nn);
            if l == nn - 1 {
                // Two roots.
                p = half * (y - x);
                q = p * p + w;
                let z0 = q.abs().sqrt();
                x += t;
                let (i0, i1) = ((nn - 1) as usize, nn as usize);
                if q >= zero {
                    let z = p + sign(z0, p);
                    wr[i0] = x + z;
                    wr[i1] = x + z;
                    if z != zero {
                        wr[i1] = x - w / z;
                    }
                    wi[i0] = zero;
                    wi[i1] = zero;
                } else {
                    wr[i0] = x + p;
                    wr[i1] = x + p;
                    wi[i0] = -z0;
                    wi[i1] = z0;
                }
                nn -= 2;
                break;
            }
            if its == MAX_ITS {
                return None;
            }
            if its == 10 || its == 20 {
                // Exceptional shift.
                t += x;
                for i in lo_i..=nn {
                    let v = at(a, i, i) - x;
                    put(a, i, i, v);
                }
                let s = at(a, nn, nn - 1).abs() + at(a, nn - 1, nn - 2).abs();
                x = T::c(0.75) * s;
                y = x;
                w = T::c(-0.4375) * s * s;
            }
            its += 1;
            // Two consecutive small subdiagonal elements.
            let mut m = nn - 2;
            while m >= l {
                let z = at(a, m, m);
                let r0 = x - z;
                let s0 = y - z;
                let sub = at(a, m + 1, m);
                if sub == zero {
                    return None;
                }
                p = (r0 * s0 - w) / sub + at(a, m, m + 1);
                q = at(a, m + 1, m + 1) - z - r0 - s0;
                r = at(a, m + 2, m + 1);
                let s = p.abs() + q.abs() + r.abs();
                if !(s > zero) {
                    return None;
                }
                p /= s;
                q /= s;
                r /= s;
                if m == l {
                    break;
                }
                let u = at(a, m, m - 1).abs() * (q.abs() + r.abs());
                let v = p.abs() * (at(a, m - 1, m - 1).abs() + z.abs() + at(a, m + 1, m + 1).abs());
                if u + v == v {
                    break;
                }
                m -= 1;
            }
            for i in (m + 2)..=nn {
                put(a, i, i - 2, zero);
                if i != m + 2 {
                    put(a, i, i - 3, zero);
                }
            }
            // Double QR step on rows l..=nn, columns m..=nn.
            let mut k = m;
            while k < nn {
                if k != m {
                    p = at(a, k, k - 1);
                    q = at(a, k + 1, k - 1);
                    r = if k != nn - 1 {
                        at(a, k + 2, k - 1)
                    } else {
                        zero
                    };
                    x = p.abs() + q.abs() + r.abs();
                    if x != zero {
                        p /= x;
                        q /= x;
                        r /= x;
                    }
                }
                let s = sign((p * p + q * q + r * r).sqrt(), p);
                if s != zero {
                    if k == m {
                        if l != m {
                            let v = -at(a, k, k - 1);
                            put(a, k, k - 1, v);
                        }
                    } else {
                        put(a, k, k - 1, -s * x);
                    }
                    p += s;
                    x = p / s;
                    y = q / s;
                    let z = r / s;
                    q /= p;
                    r /= p;
                    for j in k..=nn {
                        let mut pp = at(a, k, j) + q * at(a, k + 1, j);
                        if k != nn - 1 {
                            pp += r * at(a, k + 2, j);
                            let v = at(a, k + 2, j) - pp * z;
                            put(a, k + 2, j, v);
                        }
                        let v = at(a, k + 1, j) - pp * y;
                        put(a, k + 1, j, v);
                        let v = at(a, k, j) - pp * x;
                        put(a, k, j, v);
                    }
                    let mmin = if nn < k + 3 { nn } else { k + 3 };
                    for i in l..=mmin {
                        let mut pp = x * at(a, i, k) + y * at(a, i, k + 1);
                        if k != nn - 1 {
                            pp += z * at(a, i, k + 2);
                            let v = at(a, i, k + 2) - pp * r;
                            put(a, i, k + 2, v);
                        }
                        let v = at(a, i, k + 1) - pp * q;
                        put(a, i, k + 1, v);
                        let v = at(a, i, k) - pp;
                        put(a, i, k, v);
                    }
                }
                k += 1;
            }
            if !(at(a, nn, nn).is_finite() && at(a, nn, nn - 1).is_finite()) {
                return None;
            }
        }
    }
    if wr.iter().chain(wi.iter()).all(|v| v.is_finite()) {
        Some((wr, wi))
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use nalgebra::{Const, SMatrix};
    use std::vec::Vec;

    fn rows<const N: usize>(m: &SMatrix<f64, N, N>) -> [[f64; N]; N] {
        let mut a = [[0.0; N]; N];
        for i in 0..N {
            for j in 0..N {
                a[i][j] = m[(i, j)];
            }
        }
        a
    }

    fn sorted(mut v: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
        v.sort_by(|x, y| x.partial_cmp(y).unwrap());
        v
    }

    fn check<const N: usize>(m: SMatrix<f64, N, N>, lo: usize)
    where
        Const<N>: nalgebra::DimSub<nalgebra::U1>,
        nalgebra::DefaultAllocator: nalgebra::allocator::Allocator<Const<N>, nalgebra::DimDiff<Const<N>, nalgebra::U1>>
            + nalgebra::allocator::Allocator<nalgebra::DimDiff<Const<N>, nalgebra::U1>>,
    {
        let (wr, wi, _) = eigenvalues(&rows(&m), lo).expect("converges");
        let got = sorted((lo..N).map(|i| (wr[i], wi[i])).collect());
        // Reference: nalgebra's Schur on the trailing block.
        let mut block = SMatrix::<f64, N, N>::zeros();
        for i in lo..N {
            for j in lo..N {
                block[(i, j)] = m[(i, j)];
            }
        }
        let all = block.complex_eigenvalues();
        let mut want: Vec<(f64, f64)> = all.iter().map(|z| (z.re, z.im)).collect();
        // The zero rows and columns of the padding give `lo` zero eigenvalues.
        for _ in 0..lo {
            let i = want
                .iter()
                .position(|z| z.0.abs() + z.1.abs() < 1e-12)
                .unwrap();
            want.remove(i);
        }
        let want = sorted(want);
        let scale = m.norm();
        for (g, w) in got.iter().zip(want.iter()) {
            assert!(
                (g.0 - w.0).abs() + (g.1 - w.1).abs() <= 1e-10 * scale,
                "{got:?} vs {want:?}"
            );
        }
    }

    #[test]
    fn matches_nalgebra() {
        #[rustfmt::skip]
        let m = SMatrix::<f64, 5, 5>::from_row_slice(&[
            1.0, 2.0, -3.0, 0.5, 4.0,
            -2.0, 0.3, 1.0, 2.0, -1.0,
            0.7, -1.5, 2.0, 1.0, 0.0,
            3.0, 0.0, -0.4, -1.0, 2.5,
            -1.0, 1.0, 1.0, 0.2, 0.1,
        ]);
        for lo in 0..5 {
            check(m, lo);
        }
        // Rotation (complex pair), Jordan block, diagonal.
        check(SMatrix::<f64, 2, 2>::new(0.0, 1.0, -1.0, 0.0), 0);
        check(
            SMatrix::<f64, 3, 3>::new(2.0, 1.0, 0.0, 0.0, 2.0, 1.0, 0.0, 0.0, 2.0),
            0,
        );
        check(
            SMatrix::<f64, 3, 3>::from_diagonal(&nalgebra::Vector3::new(-1e-20, 3.0, -7.0)),
            0,
        );
        check(SMatrix::<f64, 1, 1>::new(-4.0), 0);
    }

    #[test]
    fn pseudo_random_12x12() {
        let mut s = 12345u64;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64) / ((1u64 << 53) as f64) - 0.5
        };
        for _ in 0..20 {
            let m = SMatrix::<f64, 12, 12>::from_fn(|_, _| next());
            check(m, 0);
            check(m, 5);
        }
    }
}
