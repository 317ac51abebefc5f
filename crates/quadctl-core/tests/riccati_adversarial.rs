//! Adversarial sweep of the CARE solver: problems with a known answer, scaled far apart.
//!
//! Every problem is built so that its answer is known without the solver:
//!
//! * **Decoupled** (`decoupled`): scalar modes, double-integrator chains and oscillators,
//!   each with a closed-form `P`, permuted and written in state units `2^k` apart
//!   (`x = Pi D x~`, exact), inputs permuted and rescaled (exact), and `A`, `B`, `Q`, `R`
//!   multiplied by independent powers of two up to `2^+-498` (about `1e+-150`). The closed
//!   forms are evaluated in an extended-exponent float ([`Xf`]) with the scaled parameters,
//!   so the scaled answer is known whatever its size. Modes the input cannot reach and
//!   modes the cost cannot see are mixed in: their verdict (`Unstabilizable`,
//!   `Undetectable`) is known by construction, and weakly reached unstable modes make
//!   nearly unstabilizable pairs whose huge `P` is known too.
//! * **Dense** (`dense`): integer problems with an integer answer. `P = U^T U` (`U`
//!   unimodular), `R = L L^T` (`L` unimodular), `B` and a skew `S` random integers, and
//!   `A = P^-1 (S + (P G P - Q) / 2)`, which makes `A^T P + P A - P G P + Q = 0` hold
//!   exactly (checked), with `A - G P` Hurwitz because `Q + P G P > 0`. Then rescaled
//!   exactly: state units, and the scalings of `A`, `B`, `Q`, `R` that change the units of
//!   time and of `P` (`s_a^2 = s_g s_q`, `s_g = s_b^2 / s_r`), each up to `2^+-498`.
//! * **Random** (`random_scaled`): the issue's class, random stabilizable systems with `A`,
//!   `B`, `Q`, `R` scaled independently by `1e-8 ..= 1e8`; the truth is "stabilizable and
//!   detectable" (by construction, with a margin), checked through the residual.
//!
//! "Verified independently": every `Ok` is compared with the constructed `P` (and `K`) in
//! extended-exponent arithmetic, its closed loop is checked Hurwitz block by block (or by
//! nalgebra's eigenvalues), and for the random class its residual is evaluated here, in
//! [`Xf`], where nothing can underflow.

#![allow(clippy::needless_range_loop, clippy::too_many_arguments)]
// NaN-safe checks are written `!(x <= tol)`, which is true for NaN (a plain `x > tol` is not):
// a NaN in an answer must fail its check, so the negated comparisons are deliberate.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use nalgebra::SMatrix;
use quadctl_core::{
    Real, RiccatiError,
    riccati::{care_residual, double_integrator_care, lqr},
};

// ---------------------------------------------------------------------------------------
// Extended-exponent float.

/// `m 2^e` with `0.5 <= |m| < 1` (or `m = 0`): products and sums of numbers far outside
/// the range of `f64`, with `f64` precision.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Xf {
    m: f64,
    e: i64,
}

fn frexp(x: f64) -> (f64, i64) {
    if x == 0.0 || !x.is_finite() {
        return (x, 0);
    }
    let bits = x.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i64;
    if biased == 0 {
        let (m, e) = frexp(x * 2f64.powi(64));
        return (m, e - 64);
    }
    let e = biased - 1022;
    let m = f64::from_bits((bits & !(0x7ffu64 << 52)) | (1022u64 << 52));
    (m, e)
}

fn ldexp(mut x: f64, mut e: i64) -> f64 {
    while e > 1000 {
        x *= 2f64.powi(1000);
        e -= 1000;
    }
    while e < -1000 {
        x *= 2f64.powi(-1000);
        e += 1000;
    }
    x * 2f64.powi(e as i32)
}

impl Xf {
    const ZERO: Xf = Xf { m: 0.0, e: 0 };
    fn new(x: f64) -> Xf {
        assert!(x.is_finite(), "Xf of {x}");
        let (m, e) = frexp(x);
        Xf { m, e }
    }
    fn pow2(e: i64) -> Xf {
        Xf { m: 0.5, e: e + 1 }
    }
    fn norm(m: f64, e: i64) -> Xf {
        if m == 0.0 {
            return Xf::ZERO;
        }
        let (mm, ee) = frexp(m);
        Xf { m: mm, e: e + ee }
    }
    fn mul(self, o: Xf) -> Xf {
        Xf::norm(self.m * o.m, self.e + o.e)
    }
    fn div(self, o: Xf) -> Xf {
        assert!(o.m != 0.0, "Xf division by zero");
        Xf::norm(self.m / o.m, self.e - o.e)
    }
    fn add(self, o: Xf) -> Xf {
        if self.m == 0.0 {
            return o;
        }
        if o.m == 0.0 {
            return self;
        }
        let d = self.e - o.e;
        if d >= 0 {
            Xf::norm(self.m + ldexp(o.m, -d), self.e)
        } else {
            Xf::norm(ldexp(self.m, d) + o.m, o.e)
        }
    }
    fn neg(self) -> Xf {
        Xf {
            m: -self.m,
            e: self.e,
        }
    }
    fn sub(self, o: Xf) -> Xf {
        self.add(o.neg())
    }
    fn abs(self) -> Xf {
        Xf {
            m: self.m.abs(),
            e: self.e,
        }
    }
    fn sqrt(self) -> Xf {
        assert!(self.m >= 0.0, "sqrt of a negative Xf");
        if self.m == 0.0 {
            return self;
        }
        let (m, e) = if self.e % 2 != 0 {
            (self.m * 2.0, self.e - 1)
        } else {
            (self.m, self.e)
        };
        Xf::norm(m.sqrt(), e / 2)
    }
    fn is_zero(self) -> bool {
        self.m == 0.0
    }
    fn gt(self, o: Xf) -> bool {
        self.sub(o).m > 0.0
    }
    fn max(self, o: Xf) -> Xf {
        if self.gt(o) { self } else { o }
    }
    /// log2 |x| (-inf for 0).
    fn log2(self) -> f64 {
        if self.m == 0.0 {
            f64::NEG_INFINITY
        } else {
            self.m.abs().log2() + self.e as f64
        }
    }
    fn to_f64(self) -> f64 {
        ldexp(self.m, self.e)
    }
}

/// Frobenius norm of Xf entries.
fn xnorm(v: &[Xf]) -> Xf {
    let mut s = Xf::ZERO;
    for x in v {
        s = s.add(x.mul(*x));
    }
    s.sqrt()
}

// ---------------------------------------------------------------------------------------
// Deterministic randomness.

#[path = "../src/riccati/splitmix.rs"]
mod splitmix;
use splitmix::Rng;

impl Rng {
    fn int(&mut self, lo: i64, hi: i64) -> i64 {
        lo + (self.next_u64() % ((hi - lo + 1) as u64)) as i64
    }
    fn chance(&mut self, p: f64) -> bool {
        self.uniform() < p
    }
    fn normal(&mut self) -> f64 {
        let (u1, u2) = (1.0 - self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
    /// A positive dyadic number with a 12-bit mantissa, `2^lo ..= 2^hi`.
    fn dyadic(&mut self, lo: i64, hi: i64) -> f64 {
        let m = self.int(2048, 4095) as f64 / 4096.0;
        ldexp(m, self.int(lo, hi))
    }
    fn perm(&mut self, n: usize) -> Vec<usize> {
        let mut p: Vec<usize> = (0..n).collect();
        for i in (1..n).rev() {
            let j = self.int(0, i as i64) as usize;
            p.swap(i, j);
        }
        p
    }
}

// ---------------------------------------------------------------------------------------
// What the solver must answer.

/// The known verdict of a problem.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Truth {
    /// `P` and `K` as constructed; `strict`: an `Ok` is required (else an `Ok` or a
    /// genuine iteration failure, `NoConvergence`/`NotStabilizing`, is accepted: see
    /// [`Case::expect`]).
    Solvable {
        strict: bool,
    },
    /// The answer exists but is not representable in the float type: any error.
    OutOfRange,
    Unstabilizable,
    Undetectable,
}

/// One problem with its known answer, in `f64`.
struct Case<const N: usize, const M: usize> {
    a: SMatrix<f64, N, N>,
    b: SMatrix<f64, N, M>,
    q: SMatrix<f64, N, N>,
    r: SMatrix<f64, M, M>,
    truth: Truth,
    /// `P` and `K` (row-major), when solvable.
    p: Vec<Xf>,
    k: Vec<Xf>,
    /// Ratio of the largest to the smallest closed-loop eigenvalue modulus.
    spread: f64,
    /// How the closed loop is checked Hurwitz.
    check: Check,
    /// Describes the case for failure messages.
    label: String,
}

/// The coordinates in which the closed loop of an `Ok` is checked.
#[derive(Debug, Clone)]
enum Check {
    /// Nice coordinates `x~_i = 2^-d_i x[perm i]` are block diagonal, blocks
    /// `(offset, dim)`: each diagonal block Hurwitz (closed form), the rest negligible.
    Blocks {
        perm: Vec<usize>,
        dexp: Vec<i64>,
        blocks: Vec<(usize, usize)>,
    },
    /// Nice coordinates (time unit `2^ka`) are at unit scale: nalgebra's eigenvalues.
    Nice {
        perm: Vec<usize>,
        dexp: Vec<i64>,
        ka: i64,
    },
    /// The user's coordinates are at unit scale: nalgebra's eigenvalues.
    User,
}

// ---------------------------------------------------------------------------------------
// Decoupled problems: closed-form blocks.

/// A block of the decoupled problem, in its own coordinates (parameters before scaling).
#[derive(Debug, Clone, Copy)]
enum Block {
    /// `x' = a x + b u`, cost `q x^2` (`b = 0`: no input reaches it).
    Scalar { a: f64, b: f64, q: f64 },
    /// `x1' = alpha x2, x2' = b u`, cost `q1 x1^2 + q2 x2^2`.
    Chain {
        alpha: f64,
        b: f64,
        q1: f64,
        q2: f64,
    },
    /// `x' = [[s, w], [-w, s]] x` (no input), cost `q |x|^2`.
    Oscillator { s: f64, w: f64, q: f64 },
}

impl Block {
    fn dim(&self) -> usize {
        match self {
            Block::Scalar { .. } => 1,
            _ => 2,
        }
    }
    fn has_input(&self) -> bool {
        match self {
            Block::Scalar { b, .. } | Block::Chain { b, .. } => *b != 0.0,
            Block::Oscillator { .. } => false,
        }
    }
}

/// Closed-form solution of one scaled block: `P` (dim x dim, row-major), the closed-loop
/// eigenvalue moduli, and whether it is stabilizable / detectable.
struct BlockTruth {
    p: Vec<Xf>,
    moduli: Vec<Xf>,
    stabilizable: bool,
    detectable: bool,
    /// Closed-loop eigenvalues with a real part within 1e-6 of their modulus from the axis
    /// (not certifiable in f32 and barely in f64).
    near_axis: bool,
}

/// `sa`, `sg`, `sq`: the factors of `A`, `G = B R^-1 B^T`, `Q`; `g` is the block's `b^2 / r`.
fn block_truth(blk: &Block, g: Xf, sa: Xf, sq: Xf) -> BlockTruth {
    solved_block(blk, g, sa, sq).unwrap_or_else(|verdict| verdict)
}

/// The verdict alone (`Err`) unless the block is both stabilizable and detectable.
fn solvable(stabilizable: bool, detectable: bool) -> Result<(), BlockTruth> {
    if stabilizable && detectable {
        Ok(())
    } else {
        Err(BlockTruth {
            p: vec![],
            moduli: vec![],
            stabilizable,
            detectable,
            near_axis: false,
        })
    }
}

/// The solution of a block that has one (`Ok`), else its verdict (see [`block_truth`]).
fn solved_block(blk: &Block, g: Xf, sa: Xf, sq: Xf) -> Result<BlockTruth, BlockTruth> {
    Ok(match *blk {
        Block::Scalar { a, q, .. } => {
            let a = Xf::new(a).mul(sa);
            let q = Xf::new(q).mul(sq);
            let a_neg = a.m < 0.0;
            let stabilizable = !g.is_zero() || a_neg;
            let detectable = !q.is_zero() || a_neg;
            solvable(stabilizable, detectable)?;
            // 2 a p - g p^2 + q = 0, p >= 0, closed loop -sqrt(a^2 + g q).
            let root = a.mul(a).add(g.mul(q)).sqrt();
            let p = if a_neg {
                q.div(a.abs().add(root))
            } else {
                a.add(root).div(g)
            };
            BlockTruth {
                p: vec![p],
                moduli: vec![root],
                stabilizable,
                detectable,
                near_axis: false,
            }
        }
        Block::Chain { alpha, q1, q2, .. } => {
            let al = Xf::new(alpha).mul(sa);
            let q1 = Xf::new(q1).mul(sq);
            let q2 = Xf::new(q2).mul(sq);
            let stabilizable = !g.is_zero();
            let detectable = !q1.is_zero();
            solvable(stabilizable, detectable)?;
            // (1,1): q1 - g p2^2 = 0; (2,2): 2 alpha p2 - g p3^2 + q2 = 0; (1,2): alpha p1 = g p2 p3.
            // Stabilizing: sign(p2) = sign(alpha), p3 > 0.
            let mut p2 = q1.div(g).sqrt();
            if alpha < 0.0 {
                p2 = p2.neg();
            }
            let p3 = q2.add(Xf::new(2.0).mul(al).mul(p2)).div(g).sqrt();
            let p1 = g.mul(p2).mul(p3).div(al);
            // Closed loop s^2 + g p3 s + alpha g p2: product c = alpha g p2 > 0, sum b = g p3.
            let bsum = g.mul(p3);
            let c = al.mul(g).mul(p2);
            let disc = bsum.mul(bsum).sub(Xf::new(4.0).mul(c));
            let moduli = if disc.m >= 0.0 {
                let fast = bsum.add(disc.sqrt()).mul(Xf::new(0.5));
                vec![fast, c.div(fast)]
            } else {
                vec![c.sqrt(), c.sqrt()]
            };
            BlockTruth {
                p: vec![p1, p2, p2, p3],
                moduli,
                stabilizable,
                detectable,
                near_axis: false,
            }
        }
        Block::Oscillator { s, w, q } => {
            let s = Xf::new(s).mul(sa);
            let w = Xf::new(w).mul(sa);
            let q = Xf::new(q).mul(sq);
            let stabilizable = s.m < 0.0;
            let detectable = !q.is_zero() || s.m < 0.0;
            solvable(stabilizable, detectable)?;
            // A^T P + P A = 2 s P: P = q / (2 |s|) I.
            let p = q.div(Xf::new(2.0).mul(s.abs()));
            let modulus = s.mul(s).add(w.mul(w)).sqrt();
            let near_axis = !s.abs().gt(modulus.mul(Xf::new(1e-6)));
            BlockTruth {
                p: vec![p, Xf::ZERO, Xf::ZERO, p],
                moduli: vec![modulus, modulus],
                stabilizable,
                detectable,
                near_axis,
            }
        }
    })
}

/// Scale exponents of one decoupled case.
#[derive(Debug, Clone, Copy)]
struct Scales {
    /// Powers of two multiplying A, B, Q, R.
    ka: i64,
    kb: i64,
    kq: i64,
    kr: i64,
    /// Range of the state-unit exponents and of the input-unit exponents.
    kd: i64,
    ku: i64,
}

/// Draws a decoupled case of size N x M in type-T range (`f32`: every entry must be a normal
/// `f32`).
fn decoupled<const N: usize, const M: usize>(
    rng: &mut Rng,
    sc: Scales,
    f32_range: bool,
) -> Case<N, M> {
    // Blocks: fill N states.
    let mut blocks: Vec<Block> = Vec::new();
    let mut dim = 0;
    let mut inputs = 0;
    let weak = rng.chance(0.25);
    // Most cases are well posed (stabilizable and detectable); the rest may hide a mode
    // the input cannot reach or the cost cannot see among the others.
    let well_posed = rng.chance(0.6);
    while dim < N {
        let room = N - dim;
        let kind = rng.int(0, 9);
        let want_input = inputs < M && rng.chance(0.8);
        let sign = if rng.chance(0.5) { 1.0 } else { -1.0 };
        let blk = if room >= 2 && kind >= 8 && !want_input {
            // Oscillator: damped, or (rarely) on the axis (unstabilizable).
            let w = rng.dyadic(-3, 3);
            let s = if !well_posed && rng.chance(0.1) {
                0.0
            } else {
                -w * rng.dyadic(-6, 0)
            };
            let q = if rng.chance(0.1) {
                0.0
            } else {
                rng.dyadic(-3, 3)
            };
            Block::Oscillator { s, w, q }
        } else if room >= 2 && kind >= 6 && want_input {
            let q1 = if !well_posed && rng.chance(0.05) {
                0.0
            } else {
                rng.dyadic(-4, 4)
            };
            let q2 = if rng.chance(0.3) {
                0.0
            } else {
                rng.dyadic(-4, 4)
            };
            Block::Chain {
                alpha: sign * rng.dyadic(-3, 3),
                b: rng.dyadic(-3, 3),
                q1,
                q2,
            }
        } else if room >= 2 && kind >= 6 && !well_posed && rng.chance(0.1) {
            // A chain no input reaches (Jordan block at 0): unstabilizable.
            Block::Chain {
                alpha: sign * rng.dyadic(-3, 3),
                b: 0.0,
                q1: rng.dyadic(-4, 4),
                q2: rng.dyadic(-4, 4),
            }
        } else {
            let a = match rng.int(0, 5) {
                0 => 0.0,
                1 | 2 => rng.dyadic(-4, 4),
                _ => -rng.dyadic(-4, 4),
            };
            let b = if want_input {
                // A weakly reached mode: b down to 2^-20 (nearly unstabilizable when a > 0).
                if weak && rng.chance(0.5) {
                    rng.dyadic(-20, -8)
                } else {
                    rng.dyadic(-3, 3)
                }
            } else {
                0.0
            };
            let q = if rng.chance(0.1) {
                0.0
            } else {
                rng.dyadic(-4, 4)
            };
            // Well posed: an unreached or unseen mode must be stable.
            let a = if well_posed && (b == 0.0 || q == 0.0) && a >= 0.0 {
                -rng.dyadic(-4, 4)
            } else {
                a
            };
            Block::Scalar { a, b, q }
        };
        if blk.has_input() {
            inputs += 1;
        }
        dim += blk.dim();
        blocks.push(blk);
    }
    // Exact unit changes: states x = Pi D x~, inputs u = V u~ with V = Pi_u diag(2^c).
    let perm = rng.perm(N);
    let dexp: Vec<i64> = (0..N).map(|_| rng.int(-sc.kd, sc.kd)).collect();
    let uperm = rng.perm(M);
    let uexp: Vec<i64> = (0..M).map(|_| rng.int(-sc.ku, sc.ku)).collect();
    // Input weights r_j = 2^k (so that g = b^2 / r is exact).
    let rexp: Vec<i64> = (0..M).map(|_| rng.int(-3, 3)).collect();
    decoupled_from::<N, M>(blocks, perm, dexp, uperm, uexp, rexp, sc, f32_range)
}

/// The decoupled case of given blocks and unit changes (see [`decoupled`]).
fn decoupled_from<const N: usize, const M: usize>(
    blocks: Vec<Block>,
    perm: Vec<usize>,
    dexp: Vec<i64>,
    uperm: Vec<usize>,
    uexp: Vec<i64>,
    rexp: Vec<i64>,
    sc: Scales,
    f32_range: bool,
) -> Case<N, M> {
    // Nice coordinates: At, Bt, Qt, Rt (diagonal), state i of block, input j of block.
    let mut at = vec![0.0; N * N];
    let mut bt = vec![0.0; N * M];
    let mut qt = vec![0.0; N * N];
    let mut offset = 0;
    let mut inp = 0;
    let mut block_input: Vec<Option<usize>> = Vec::new();
    for blk in &blocks {
        let o = offset;
        match *blk {
            Block::Scalar { a, b, q } => {
                at[o * N + o] = a;
                qt[o * N + o] = q;
                if b != 0.0 {
                    bt[o * M + inp] = b;
                }
            }
            Block::Chain { alpha, b, q1, q2 } => {
                at[o * N + o + 1] = alpha;
                qt[o * N + o] = q1;
                qt[(o + 1) * N + o + 1] = q2;
                if b != 0.0 {
                    bt[(o + 1) * M + inp] = b;
                }
            }
            Block::Oscillator { s, w, q } => {
                at[o * N + o] = s;
                at[o * N + o + 1] = w;
                at[(o + 1) * N + o] = -w;
                at[(o + 1) * N + o + 1] = s;
                qt[o * N + o] = q;
                qt[(o + 1) * N + o + 1] = q;
            }
        }
        if blk.has_input() {
            block_input.push(Some(inp));
            inp += 1;
        } else {
            block_input.push(None);
        }
        offset += blk.dim();
    }
    // User coordinates. State i~ of the nice basis is user state perm[i~] with unit 2^dexp[i~]:
    // x_user[perm[i]] = 2^dexp[i] x~_i. A_user[perm i, perm j] = 2^(d_i - d_j) At_ij,
    // B_user[perm i, j'] = 2^d_i Bt_ij 2^c_j' with input j~ = uperm[j'] ... (u~_j = 2^c u_j).
    let mut a = SMatrix::<f64, N, N>::zeros();
    let mut b = SMatrix::<f64, N, M>::zeros();
    let mut q = SMatrix::<f64, N, N>::zeros();
    let mut r = SMatrix::<f64, M, M>::zeros();
    for i in 0..N {
        for j in 0..N {
            a[(perm[i], perm[j])] = ldexp(at[i * N + j], dexp[i] - dexp[j] + sc.ka);
            q[(perm[i], perm[j])] = ldexp(qt[i * N + j], -dexp[i] - dexp[j] + sc.kq);
        }
        for j in 0..M {
            // User input uperm[j] drives nice input j, with unit 2^uexp[j].
            b[(perm[i], uperm[j])] = ldexp(bt[i * M + j], dexp[i] + uexp[j] + sc.kb);
        }
    }
    for j in 0..M {
        r[(uperm[j], uperm[j])] = ldexp(1.0, rexp[j] + 2 * uexp[j] + sc.kr);
    }
    // Scaled parameters: A x 2^ka, G x 2^(2 kb - kr), Q x 2^kq.
    let sa = Xf::pow2(sc.ka);
    let sq = Xf::pow2(sc.kq);
    let truth;
    let mut stabilizable = true;
    let mut detectable = true;
    let mut near_axis = false;
    let mut ptil = vec![Xf::ZERO; N * N];
    let mut moduli: Vec<Xf> = Vec::new();
    let mut offset = 0;
    for (blk, bi) in blocks.iter().zip(block_input.iter()) {
        let g = match (blk, bi) {
            (Block::Scalar { b, .. } | Block::Chain { b, .. }, Some(j)) => Xf::new(*b)
                .mul(Xf::new(*b))
                .mul(Xf::pow2(2 * sc.kb - sc.kr - rexp[*j])),
            _ => Xf::ZERO,
        };
        let bt_ = block_truth(blk, g, sa, sq);
        stabilizable &= bt_.stabilizable;
        detectable &= bt_.detectable;
        near_axis |= bt_.near_axis;
        let d = blk.dim();
        for i in 0..bt_.p.len() {
            ptil[(offset + i / d) * N + offset + i % d] = bt_.p[i];
        }
        moduli.extend(bt_.moduli);
        offset += d;
    }
    let mut p = vec![Xf::ZERO; N * N];
    let mut k = vec![Xf::ZERO; M * N];
    let mut spread = 1.0;
    if !detectable {
        truth = Truth::Undetectable;
    } else if !stabilizable {
        truth = Truth::Unstabilizable;
    } else {
        // P_user[perm i, perm j] = 2^(-d_i - d_j) P~_ij.
        for i in 0..N {
            for j in 0..N {
                p[perm[i] * N + perm[j]] = ptil[i * N + j].mul(Xf::pow2(-dexp[i] - dexp[j]));
            }
        }
        // K = R^-1 B^T P (R diagonal, each input on one state: exact).
        for ju in 0..M {
            for col in 0..N {
                let mut s = Xf::ZERO;
                for row in 0..N {
                    if b[(row, ju)] != 0.0 {
                        s = s.add(Xf::new(b[(row, ju)]).mul(p[row * N + col]));
                    }
                }
                k[ju * N + col] = s.div(Xf::new(r[(ju, ju)]));
            }
        }
        let (mut lo, mut hi) = (moduli[0], moduli[0]);
        for m in &moduli {
            lo = if lo.gt(*m) { *m } else { lo };
            hi = hi.max(*m);
        }
        spread = (hi.log2() - lo.log2()).exp2();
        // How far A dominates the coupling, in bits: beyond the solver's scale range (400
        // bits in f64, 40 in f32) the stable part of P is below 2^-800 (2^-80) of the
        // unstable part in balanced units and is returned to norm-wise accuracy only.
        let dominance = sc.ka - (2 * sc.kb - sc.kr + sc.kq) / 2;
        let range = if f32_range { 40 } else { 400 };
        truth = solvable_truth(
            &p,
            &k,
            f32_range,
            !near_axis && spread <= spread_limit(f32_range) && dominance <= range,
        );
    }
    let mut starts = Vec::new();
    let mut o = 0;
    for blk in &blocks {
        starts.push((o, blk.dim()));
        o += blk.dim();
    }
    Case {
        a,
        b,
        q,
        r,
        truth,
        p,
        k,
        spread,
        check: Check::Blocks {
            perm: perm.clone(),
            dexp: dexp.clone(),
            blocks: starts,
        },
        label: format!(
            "decoupled {N}x{M} {sc:?} blocks {blocks:?} perm {perm:?} d {dexp:?} uperm {uperm:?} u {uexp:?} r {rexp:?}"
        ),
    }
}

/// Closed-loop spread (largest over smallest eigenvalue modulus) up to which an `Ok` is
/// required of a decoupled case: `1e9` in f64, `1e3` in f32. The structure-preserving
/// doubling works with one Cayley shift, which must map every closed-loop eigenvalue well
/// inside the unit disc in the available doubling steps (31 in f64, 17 in f32), and the
/// Newton steps' Lyapunov solver uses the same shift: the sweep's first failures appear at
/// spreads of 9e9 (f64) and 1.4e4 (f32). `NoConvergence` is then a genuine failure of the
/// iteration (documented in the solver).
fn spread_limit(f32_range: bool) -> f64 {
    if f32_range { 1e3 } else { 1e9 }
}

/// How an answer fits the float type.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Fit {
    /// Every non-zero entry within the normal range, with a margin of 2^8 at the top and
    /// 2^60 at the bottom (so that no entry, nor its products in a check, is subnormal).
    Inside,
    /// The largest entry overflows (by a factor of 2 or more): no answer can be given.
    Outside,
    /// In between (an entry near the edges, or the largest one below the normal range, when
    /// an exact 0 or an error are both fair): an `Ok` (verified) or an error are both right.
    Edge,
}

fn fit(v: &[Xf], f32_range: bool) -> Fit {
    let (lo, hi) = if f32_range {
        (-126.0, 128.0)
    } else {
        (-1022.0, 1024.0)
    };
    let nz: Vec<f64> = v
        .iter()
        .filter(|x| !x.is_zero())
        .map(|x| x.log2())
        .collect();
    if nz.is_empty() {
        return Fit::Inside;
    }
    let big = nz.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let small = nz.iter().cloned().fold(f64::INFINITY, f64::min);
    if big >= hi + 1.0 {
        Fit::Outside
    } else if big < hi - 8.0 && small >= lo + 60.0 {
        Fit::Inside
    } else {
        Fit::Edge
    }
}

/// The truth of a solvable case given how `P` and `K` fit and whether it is within reach.
fn solvable_truth(p: &[Xf], k: &[Xf], f32_range: bool, in_reach: bool) -> Truth {
    match (fit(p, f32_range), fit(k, f32_range)) {
        (Fit::Outside, _) | (_, Fit::Outside) => Truth::OutOfRange,
        (Fit::Inside, Fit::Inside) if in_reach => Truth::Solvable { strict: true },
        _ => Truth::Solvable { strict: false },
    }
}

// ---------------------------------------------------------------------------------------
// Dense integer problems with an integer answer.

/// Row-major integer matrix helpers (exact in f64 for the small sizes used here).
fn imul(a: &[f64], b: &[f64], n: usize, k: usize, m: usize) -> Vec<f64> {
    let mut c = vec![0.0; n * m];
    for i in 0..n {
        for j in 0..m {
            let mut s = 0.0;
            for l in 0..k {
                s += a[i * k + l] * b[l * m + j];
            }
            c[i * m + j] = s;
        }
    }
    c
}

fn itr(a: &[f64], n: usize, m: usize) -> Vec<f64> {
    let mut t = vec![0.0; n * m];
    for i in 0..n {
        for j in 0..m {
            t[j * n + i] = a[i * m + j];
        }
    }
    t
}

/// A unimodular integer matrix and its (integer) inverse, from `ops` elementary row
/// operations `row_i += c row_j`, `c = +-1`.
fn unimodular(rng: &mut Rng, n: usize, ops: usize) -> (Vec<f64>, Vec<f64>) {
    let mut u = vec![0.0; n * n];
    let mut ui = vec![0.0; n * n];
    for i in 0..n {
        u[i * n + i] = 1.0;
        ui[i * n + i] = 1.0;
    }
    if n < 2 {
        return (u, ui);
    }
    for _ in 0..ops {
        let i = rng.int(0, n as i64 - 1) as usize;
        let mut j = rng.int(0, n as i64 - 2) as usize;
        if j >= i {
            j += 1;
        }
        let c = if rng.chance(0.5) { 1.0 } else { -1.0 };
        // U <- E U (row i += c row j); U^-1 <- U^-1 E^-1 (column j -= c column i).
        for col in 0..n {
            u[i * n + col] += c * u[j * n + col];
        }
        for row in 0..n {
            ui[row * n + j] -= c * ui[row * n + i];
        }
    }
    (u, ui)
}

/// Scale exponents of a dense case: `A x 2^ka`, `B x 2^kb`, `Q x 2^kq` with
/// `kr = kq - 2 ka + 2 kb` (so that only the units of time and of `P` change).
fn dense<const N: usize, const M: usize>(
    rng: &mut Rng,
    range: i64,
    kd: i64,
    f32_range: bool,
) -> Case<N, M>
where
    SMatrix<f64, N, N>: Spectrum,
{
    loop {
        let (u, ui) = unimodular(rng, N, 2 * N);
        let pt = imul(&itr(&u, N, N), &u, N, N, N); // P = U^T U
        let pinv = imul(&ui, &itr(&ui, N, N), N, N, N); // P^-1 = U^-1 U^-T
        let (l, li) = unimodular(rng, M, M);
        let rt = imul(&l, &itr(&l, M, M), M, M, M); // R = L L^T
        let rinv = imul(&itr(&li, M, M), &li, M, M, M); // R^-1 = L^-T L^-1
        let bt: Vec<f64> = (0..N * M).map(|_| rng.int(-2, 2) as f64).collect();
        let gt = imul(&imul(&bt, &rinv, N, M, M), &itr(&bt, N, M), N, M, N);
        let c: Vec<f64> = (0..N * N).map(|_| rng.int(-2, 2) as f64).collect();
        let mut q0 = imul(&itr(&c, N, N), &c, N, N, N);
        for i in 0..N {
            q0[i * N + i] += 1.0; // Q > 0: detectable
        }
        let mut s = vec![0.0; N * N];
        for i in 0..N {
            for j in (i + 1)..N {
                let v = rng.int(-3, 3) as f64;
                s[i * N + j] = v;
                s[j * N + i] = -v;
            }
        }
        let pgp = imul(&imul(&pt, &gt, N, N, N), &pt, N, N, N);
        let mm: Vec<f64> = (0..N * N).map(|i| s[i] + 0.5 * (pgp[i] - q0[i])).collect();
        let at = imul(&pinv, &mm, N, N, N);
        // The construction is exact: A^T P + P A - P G P + Q = 0 in integer arithmetic.
        let atp = imul(&itr(&at, N, N), &pt, N, N, N);
        let pa = imul(&pt, &at, N, N, N);
        let exact = (0..N * N).all(|i| atp[i] + pa[i] - pgp[i] + q0[i] == 0.0);
        let big = at
            .iter()
            .chain(pt.iter())
            .chain(gt.iter())
            .chain(q0.iter())
            .fold(0.0f64, |m, x| m.max(x.abs()));
        if !exact || big > 1e6 {
            continue;
        }
        // Closed loop A - G P, its spread.
        let acl = SMatrix::<f64, N, N>::from_fn(|i, j| {
            at[i * N + j] - (0..N).map(|k| gt[i * N + k] * pt[k * N + j]).sum::<f64>()
        });
        let ev = acl.eigenvalues();
        let re_max = ev.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
        assert!(re_max < 0.0, "construction: closed loop not Hurwitz");
        let mods: Vec<f64> = ev.iter().map(|z| z.re.hypot(z.im)).collect();
        let spread = mods.iter().cloned().fold(0.0, f64::max)
            / mods.iter().cloned().fold(f64::INFINITY, f64::min);
        // Scales.
        let (ka, kb, kq) = (
            rng.int(-range, range),
            rng.int(-range, range),
            rng.int(-range, range),
        );
        let kr = kq - 2 * ka + 2 * kb;
        if kr.abs() > range {
            continue;
        }
        let perm = rng.perm(N);
        let dexp: Vec<i64> = (0..N).map(|_| rng.int(-kd, kd)).collect();
        let uperm = rng.perm(M);
        let uexp: Vec<i64> = (0..M).map(|_| rng.int(-kd, kd)).collect();
        let mut a = SMatrix::<f64, N, N>::zeros();
        let mut b = SMatrix::<f64, N, M>::zeros();
        let mut q = SMatrix::<f64, N, N>::zeros();
        let mut r = SMatrix::<f64, M, M>::zeros();
        let mut p = vec![Xf::ZERO; N * N];
        for i in 0..N {
            for j in 0..N {
                a[(perm[i], perm[j])] = ldexp(at[i * N + j], dexp[i] - dexp[j] + ka);
                q[(perm[i], perm[j])] = ldexp(q0[i * N + j], -dexp[i] - dexp[j] + kq);
                p[perm[i] * N + perm[j]] =
                    Xf::new(pt[i * N + j]).mul(Xf::pow2(ka - 2 * kb + kr - dexp[i] - dexp[j]));
            }
            for j in 0..M {
                b[(perm[i], uperm[j])] = ldexp(bt[i * M + j], dexp[i] + uexp[j] + kb);
            }
        }
        for i in 0..M {
            for j in 0..M {
                r[(uperm[i], uperm[j])] = ldexp(rt[i * M + j], uexp[i] + uexp[j] + kr);
            }
        }
        // K~ = R^-1 B^T P (integers); K[uperm j, perm i] = 2^(ka - kb - c_j - d_i) K~_ji.
        let kt = imul(&imul(&rinv, &itr(&bt, N, M), M, M, N), &pt, M, N, N);
        let mut k = vec![Xf::ZERO; M * N];
        for j in 0..M {
            for i in 0..N {
                k[uperm[j] * N + perm[i]] =
                    Xf::new(kt[j * N + i]).mul(Xf::pow2(ka - kb - uexp[j] - dexp[i]));
            }
        }
        let truth = solvable_truth(&p, &k, f32_range, spread <= spread_limit(f32_range));
        return Case {
            a,
            b,
            q,
            r,
            truth,
            p,
            k,
            spread,
            check: Check::Nice {
                perm: perm.clone(),
                dexp: dexp.clone(),
                ka,
            },
            label: format!(
                "dense {N}x{M} ka {ka} kb {kb} kq {kq} kr {kr} perm {perm:?} d {dexp:?} u {uexp:?}\nA~ {at:?}\nB~ {bt:?}\nQ~ {q0:?}\nR~ {rt:?}"
            ),
        };
    }
}

// ---------------------------------------------------------------------------------------
// Random stabilizable systems scaled independently (the issue's report).

fn random_scaled<const N: usize, const M: usize>(
    rng: &mut Rng,
    decades: f64,
    f32_range: bool,
) -> Case<N, M> {
    let mut a = SMatrix::<f64, N, N>::from_fn(|_, _| rng.normal());
    if rng.chance(0.3) {
        for i in 0..N {
            a[(i, i)] -= 2.0 * (N as f64).sqrt();
        }
    }
    let b = SMatrix::<f64, N, M>::from_fn(|_, _| rng.normal());
    let c = SMatrix::<f64, N, N>::from_fn(|_, _| rng.normal());
    let q = c.transpose() * c + SMatrix::<f64, N, N>::identity() * 1e-3;
    let d = SMatrix::<f64, M, M>::from_fn(|_, _| rng.normal());
    let r = d.transpose() * d + SMatrix::<f64, M, M>::identity() * 0.1;
    let mut s = || 10f64.powf(decades * (2.0 * rng.uniform() - 1.0));
    let (sa, sb, sq, sr) = (s(), s(), s(), s());
    let (a, b, q, r) = (a * sa, b * sb, q * sq, r * sr);
    let spread = hamiltonian_spread(&a, &b, &q, &r);
    Case {
        a,
        b,
        q,
        r,
        truth: Truth::Solvable {
            strict: spread <= coupled_reach(f32_range),
        },
        p: vec![],
        k: vec![],
        spread,
        check: Check::User,
        label: format!(
            "random {N}x{M} scales A {sa:e} B {sb:e} Q {sq:e} R {sr:e}\nA {a:?}\nB {b:?}\nQ {q:?}\nR {r:?}"
        ),
    }
}

/// Estimated closed-loop spread up to which an `Ok` is required of a random (coupled) case:
/// `1e5` in f64, `1e2` in f32, about `EPS^-1/2 / 300`. In a coupled problem whose closed
/// loop spreads far (cheap control of a chain, say), the stabilizing `P` is huge along the
/// slow directions and the gain depends on its small part along the fast ones; a relative
/// error `EPS` in `P` then moves the gain by `EPS` times the spread, and the doubling's
/// iterates `I + G_k H_k` (which tend to `I + Y P`, `Y` the dual solution) lose the identity
/// to rounding. Past about `EPS^-1/2` the residual test refuses every answer the method
/// finds (`NoConvergence`), so only an `Ok` that passes verification or `NoConvergence` is
/// right there.
fn coupled_reach(f32_range: bool) -> f64 {
    if f32_range { 1e2 } else { 1e5 }
}

/// The spread of the closed-loop eigenvalues estimated from nalgebra's eigenvalues of the
/// Hamiltonian `[[A, -G], [-Q, -A^T]]` (the closed-loop ones and their negatives), with `G`
/// and `Q` brought to the same norm first (a symplectic scaling). Eigenvalues below the
/// rounding level `1e3 EPS ||H||` count as that level. The `2N x 2N` matrix is embedded in a
/// 24 x 24 one with the rest `c I` (`c` far outside the spectrum), whose `c`s are dropped.
fn hamiltonian_spread<const N: usize, const M: usize>(
    a: &SMatrix<f64, N, N>,
    b: &SMatrix<f64, N, M>,
    q: &SMatrix<f64, N, N>,
    r: &SMatrix<f64, M, M>,
) -> f64 {
    let g = b * r.cholesky().expect("R > 0").solve(&b.transpose());
    let beta = (q.norm() / g.norm()).sqrt();
    let (g, q) = (g * beta, q / beta);
    let mut h = SMatrix::<f64, 24, 24>::zeros();
    for i in 0..N {
        for j in 0..N {
            h[(i, j)] = a[(i, j)];
            h[(i, N + j)] = -g[(i, j)];
            h[(N + i, j)] = -q[(i, j)];
            h[(N + i, N + j)] = -a[(j, i)];
        }
    }
    let c = 4.0 * h.norm();
    for i in 2 * N..24 {
        h[(i, i)] = c * (1.0 + i as f64 / 24.0);
    }
    // nalgebra's `complex_eigenvalues` iterates without a cap; ask for a bounded one.
    let Some(schur) = h.try_schur(f64::EPSILON, 10_000) else {
        return f64::INFINITY;
    };
    let mut mods: Vec<f64> = schur
        .complex_eigenvalues()
        .iter()
        .map(|z| z.re.hypot(z.im))
        .collect();
    mods.sort_by(|x, y| x.partial_cmp(y).unwrap());
    mods.truncate(2 * N);
    let floor = 1e3 * f64::EPSILON * c / 4.0;
    mods[2 * N - 1] / mods[0].max(floor)
}

// ---------------------------------------------------------------------------------------
// Independent verification.

/// nalgebra's spectra of an `N x N` matrix (independent of the solver), as one trait so that
/// the dimension bounds they need are written once.
trait Spectrum {
    /// The eigenvalues (Schur form).
    fn eigenvalues(&self) -> Vec<nalgebra::Complex<f64>>;
    /// The smallest eigenvalue of a symmetric matrix.
    fn min_sym_eig(&self) -> f64;
}

impl<const N: usize> Spectrum for SMatrix<f64, N, N>
where
    nalgebra::Const<N>: nalgebra::DimSub<nalgebra::U1>,
    nalgebra::DefaultAllocator: nalgebra::allocator::Allocator<
            nalgebra::Const<N>,
            nalgebra::DimDiff<nalgebra::Const<N>, nalgebra::U1>,
        > + nalgebra::allocator::Allocator<nalgebra::DimDiff<nalgebra::Const<N>, nalgebra::U1>>,
{
    fn eigenvalues(&self) -> Vec<nalgebra::Complex<f64>> {
        self.complex_eigenvalues().iter().copied().collect()
    }
    fn min_sym_eig(&self) -> f64 {
        self.symmetric_eigenvalues()
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
    }
}

fn xmat<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> Vec<Xf> {
    let mut v = vec![Xf::ZERO; R * C];
    for i in 0..R {
        for j in 0..C {
            v[i * C + j] = Xf::new(m[(i, j)]);
        }
    }
    v
}

fn xmul(a: &[Xf], b: &[Xf], n: usize, k: usize, m: usize) -> Vec<Xf> {
    let mut c = vec![Xf::ZERO; n * m];
    for i in 0..n {
        for j in 0..m {
            let mut s = Xf::ZERO;
            for l in 0..k {
                s = s.add(a[i * k + l].mul(b[l * m + j]));
            }
            c[i * m + j] = s;
        }
    }
    c
}

fn xtr(a: &[Xf], n: usize, m: usize) -> Vec<Xf> {
    let mut t = vec![Xf::ZERO; n * m];
    for i in 0..n {
        for j in 0..m {
            t[j * n + i] = a[i * m + j];
        }
    }
    t
}

/// `||got - want||_F / ||want||_F` (`||got||_F` if `want` is zero: then it must be 0).
fn rel_err(got: &[Xf], want: &[Xf]) -> f64 {
    let diff: Vec<Xf> = got.iter().zip(want).map(|(g, w)| g.sub(*w)).collect();
    let (d, w) = (xnorm(&diff), xnorm(want));
    if w.is_zero() {
        if d.is_zero() { 0.0 } else { f64::INFINITY }
    } else {
        d.div(w).to_f64()
    }
}

/// Errors of `P` and `K` that do not depend on the units of the states and inputs:
///
/// ```text
/// e_P = max_ij |P_ij - P*_ij| / sqrt(P*_ii P*_jj)
/// e_K = max_ij |K_ij - K*_ij| / ((|R^-1| |B|^T s)_i s_j),   s_k = sqrt(P*_kk)
/// ```
/// (`P*`, `K*` the truth). For a PSD `P*`, `|P*_ij| <= sqrt(P*_ii P*_jj)`, and the `K`
/// weight bounds what an error of that size in `P` does to `K = R^-1 B^T P`; both sides scale
/// alike under `x = D x~`, `u = V u~` (diagonal `D`, `V`), so the measure is the same in every
/// choice of units, unlike a norm-wise error, which in badly chosen units only sees the
/// largest entries. A floor of `2^-600` times the largest weight keeps exact zeros of the truth
/// (`P*_ii = 0`) from demanding exact zeros of the answer.
fn unit_free_errors<const N: usize, const M: usize>(
    case: &Case<N, M>,
    p: &SMatrix<f64, N, N>,
    k: &SMatrix<f64, M, N>,
) -> (f64, f64) {
    let sq: Vec<Xf> = (0..N).map(|i| case.p[i * N + i].abs().sqrt()).collect();
    let wp: Vec<Xf> = (0..N * N).map(|ij| sq[ij / N].mul(sq[ij % N])).collect();
    // |R^-1 B^T| through the equilibrated R (D R D with unit diagonal, D_ii = R_ii^-1/2).
    let dr: Vec<Xf> = (0..M).map(|i| Xf::new(case.r[(i, i)]).sqrt()).collect();
    let rn = SMatrix::<f64, M, M>::from_fn(|i, j| {
        Xf::new(case.r[(i, j)]).div(dr[i].mul(dr[j])).to_f64()
    });
    let rn_inv = rn.try_inverse().expect("R invertible");
    let mut rb = vec![Xf::ZERO; M * N];
    for i in 0..M {
        for kk in 0..N {
            let mut s_ = Xf::ZERO;
            for l in 0..M {
                if case.b[(kk, l)] != 0.0 {
                    s_ = s_.add(
                        Xf::new(rn_inv[(i, l)])
                            .div(dr[i].mul(dr[l]))
                            .mul(Xf::new(case.b[(kk, l)]))
                            .abs(),
                    );
                }
            }
            rb[i * N + kk] = s_.abs();
        }
    }
    let mut wk = vec![Xf::ZERO; M * N];
    for i in 0..M {
        for j in 0..N {
            let mut s_ = Xf::ZERO;
            for kk in 0..N {
                s_ = s_.add(rb[i * N + kk].mul(sq[kk]));
            }
            wk[i * N + j] = s_.mul(sq[j]);
        }
    }
    let worst = |got: Vec<Xf>, want: &[Xf], w: &[Xf]| -> f64 {
        let floor = w
            .iter()
            .fold(Xf::ZERO, |m, x| m.max(*x))
            .mul(Xf::pow2(-600));
        let mut e = 0.0f64;
        for i in 0..want.len() {
            let d = got[i].sub(want[i]).abs();
            let den = w[i].add(floor);
            let r = if den.is_zero() {
                if d.is_zero() { 0.0 } else { f64::INFINITY }
            } else {
                d.div(den).to_f64()
            };
            e = e.max(r);
        }
        e
    };
    (worst(xmat(p), &case.p, &wp), worst(xmat(k), &case.k, &wk))
}

/// `A - B K` (row-major, Xf).
fn closed_loop<const N: usize, const M: usize>(
    case: &Case<N, M>,
    k: &SMatrix<f64, M, N>,
) -> Vec<Xf> {
    let bk = xmul(&xmat(&case.b), &xmat(k), N, M, N);
    xmat(&case.a)
        .iter()
        .zip(bk)
        .map(|(a, x)| a.sub(x))
        .collect()
}

/// In nice coordinates: `X~_ij = 2^(d_j - d_i + shift) X[perm i, perm j]`.
fn to_nice(x: &[Xf], n: usize, perm: &[usize], dexp: &[i64], shift: i64) -> Vec<Xf> {
    let mut out = vec![Xf::ZERO; n * n];
    for i in 0..n {
        for j in 0..n {
            out[i * n + j] = x[perm[i] * n + perm[j]].mul(Xf::pow2(dexp[j] - dexp[i] + shift));
        }
    }
    out
}

/// The componentwise relative residual, evaluated here in Xf:
///
/// ```text
/// max_ij |Res_ij| / E_ij,   E = |A|^T |P| + |P| |A| + |P| |B| |R^-1| |B|^T |P| + |Q|
/// ```
/// (entries with `E_ij` below `2^-F` of the largest, `F` = 600 in f64 and 100 in f32, are
/// measured against that floor). It does not change with the units of states and inputs
/// (diagonal scalings), so it checks the solver's unit-free contract in the given units.
fn componentwise_xf<const N: usize, const M: usize>(
    case: &Case<N, M>,
    p: &SMatrix<f64, N, N>,
    floor_bits: i64,
) -> f64 {
    let (a, pp, q) = (xmat(&case.a), xmat(p), xmat(&case.q));
    let bb = xmat(&case.b);
    // R^-1 through the equilibrated R (unit diagonal), in Xf.
    let dr: Vec<Xf> = (0..M).map(|i| Xf::new(case.r[(i, i)]).sqrt()).collect();
    let rn = SMatrix::<f64, M, M>::from_fn(|i, j| {
        Xf::new(case.r[(i, j)]).div(dr[i].mul(dr[j])).to_f64()
    });
    let rn_inv = rn.try_inverse().expect("R invertible");
    let rinv: Vec<Xf> = (0..M * M)
        .map(|ij| Xf::new(rn_inv[(ij / M, ij % M)]).div(dr[ij / M].mul(dr[ij % M])))
        .collect();
    let g = xmul(&xmul(&bb, &rinv, N, M, M), &xtr(&bb, N, M), N, M, N);
    let res: Vec<Xf> = {
        let atp = xmul(&xtr(&a, N, N), &pp, N, N, N);
        let pa = xmul(&pp, &a, N, N, N);
        let pgp = xmul(&xmul(&pp, &g, N, N, N), &pp, N, N, N);
        (0..N * N)
            .map(|i| atp[i].add(pa[i]).sub(pgp[i]).add(q[i]))
            .collect()
    };
    let abs = |v: &[Xf]| -> Vec<Xf> { v.iter().map(|x| x.abs()).collect() };
    let (aa, ap, ab, ar, aq) = (abs(&a), abs(&pp), abs(&bb), abs(&rinv), abs(&q));
    let t1 = xmul(&xtr(&aa, N, N), &ap, N, N, N);
    let t2 = xmul(&ap, &aa, N, N, N);
    let ag = xmul(&xmul(&ab, &ar, N, M, M), &xtr(&ab, N, M), N, M, N);
    let t3 = xmul(&xmul(&ap, &ag, N, N, N), &ap, N, N, N);
    let e: Vec<Xf> = (0..N * N)
        .map(|i| t1[i].add(t2[i]).add(t3[i]).add(aq[i]))
        .collect();
    let floor = e
        .iter()
        .fold(Xf::ZERO, |m, x| m.max(*x))
        .mul(Xf::pow2(-floor_bits));
    let mut w = 0.0f64;
    for i in 0..N * N {
        if !res[i].is_zero() {
            let den = e[i].max(floor);
            w = w.max(if den.is_zero() {
                f64::INFINITY
            } else {
                res[i].abs().div(den).to_f64()
            });
        }
    }
    w
}

/// Relative residual of the CARE, evaluated here in Xf (nothing can underflow).
fn residual_xf<const N: usize, const M: usize>(case: &Case<N, M>, p: &SMatrix<f64, N, N>) -> f64 {
    let rinv_bt = case.r.cholesky().expect("R > 0").solve(&case.b.transpose());
    let (a, pp) = (xmat(&case.a), xmat(p));
    let atp = xmul(&xtr(&a, N, N), &pp, N, N, N);
    let pa = xmul(&pp, &a, N, N, N);
    let pb = xmul(&pp, &xmat(&case.b), N, N, M);
    let pgp = xmul(&pb, &xmul(&xmat(&rinv_bt), &pp, M, N, N), N, M, N);
    let q = xmat(&case.q);
    let res: Vec<Xf> = (0..N * N)
        .map(|i| atp[i].add(pa[i]).sub(pgp[i]).add(q[i]))
        .collect();
    let den = xnorm(&atp).add(xnorm(&pa)).add(xnorm(&pgp)).add(xnorm(&q));
    if den.is_zero() {
        0.0
    } else {
        xnorm(&res).div(den).to_f64()
    }
}

/// Why an `Ok` is wrong, if it is.
fn verify<const N: usize, const M: usize>(
    case: &Case<N, M>,
    p: &SMatrix<f64, N, N>,
    k: &SMatrix<f64, M, N>,
    tol: f64,
    res_tol: f64,
    worst: &mut Worst,
) -> Option<String>
where
    SMatrix<f64, N, N>: Spectrum,
{
    if !(p.iter().chain(k.iter()).all(|x| x.is_finite())) {
        return Some("non-finite entry".into());
    }
    if p != &p.transpose() {
        return Some("P not symmetric".into());
    }
    let strict = matches!(case.truth, Truth::Solvable { strict: true });
    if strict {
        // Within reach: the solver's unit-free contract, checked here independently (in Xf,
        // in the given units): componentwise residual within sqrt(EPS).
        let floor_bits = if res_tol > 1e-6 { 100 } else { 600 };
        let omega = componentwise_xf(case, p, floor_bits);
        worst.res = worst.res.max(omega);
        if !(omega <= res_tol) {
            return Some(format!("componentwise residual {omega:e} > {res_tol:e}"));
        }
    }
    // Every Ok: the norm-wise residual (which sees cancellation inside the terms) in the
    // given units. The solver accepts at sqrt(EPS) in its balanced units; the change to the
    // given ones moves this normalized residual by a small factor (measured at most 1.2), so
    // beyond reach, where the componentwise floor is not unit-free, 4 sqrt(EPS) is the bound.
    let res = residual_xf(case, p);
    let bound = if strict {
        res_tol
    } else {
        NORMWISE_SLACK * res_tol
    };
    if !(res <= bound) {
        return Some(format!("residual {res:e} > {bound:e}"));
    }
    if !case.p.is_empty() && matches!(case.truth, Truth::Solvable { strict: true }) {
        let (ep, ek) = unit_free_errors(case, p, k);
        worst.fwd = worst.fwd.max(ep.max(ek));
        if matches!(case.truth, Truth::Solvable { strict: true }) {
            worst.fwd_strict = worst.fwd_strict.max(ep.max(ek));
            let b = (ep.max(ek).max(1e-300)).log10().floor() as i64;
            *worst.hist.entry(b).or_default() += 1;
        }
        if !(ep <= tol && ek <= tol) {
            let (np, nk) = (rel_err(&xmat(p), &case.p), rel_err(&xmat(k), &case.k));
            return Some(format!(
                "error P {ep:e}, K {ek:e} > {tol:e} (norm-wise in the given units: P {np:e}, K {nk:e})"
            ));
        }
    } else if case.p.is_empty() {
        let lam = p.min_sym_eig();
        if !(lam >= -tol * p.norm()) {
            return Some(format!("P not PSD: {lam:e}"));
        }
    }
    let acl = closed_loop(case, k);
    match &case.check {
        Check::Blocks { perm, dexp, blocks } => {
            let x = to_nice(&acl, N, perm, dexp, 0);
            let scale: Vec<Xf> = blocks
                .iter()
                .map(|&(o, d)| {
                    let mut s = Xf::ZERO;
                    for i in o..o + d {
                        for j in o..o + d {
                            s = s.max(x[i * N + j].abs());
                        }
                    }
                    s
                })
                .collect();
            for (bi, &(o, d)) in blocks.iter().enumerate() {
                let stable = if d == 1 {
                    x[o * N + o].m < 0.0
                } else {
                    let tr = x[o * N + o].add(x[(o + 1) * N + o + 1]);
                    let det = x[o * N + o]
                        .mul(x[(o + 1) * N + o + 1])
                        .sub(x[o * N + o + 1].mul(x[(o + 1) * N + o]));
                    tr.m < 0.0 && det.m > 0.0
                };
                if !stable {
                    return Some(format!("closed-loop block {bi} not Hurwitz"));
                }
                for (bj, &(o2, d2)) in blocks.iter().enumerate() {
                    if bi == bj {
                        continue;
                    }
                    let lim = scale[bi].mul(scale[bj]).sqrt().mul(Xf::new(tol));
                    for i in o..o + d {
                        for j in o2..o2 + d2 {
                            if x[i * N + j].abs().gt(lim) {
                                return Some(format!("closed loop couples blocks {bi}, {bj}"));
                            }
                        }
                    }
                }
            }
            None
        }
        Check::Nice { perm, dexp, ka } => not_hurwitz::<N>(&to_nice(&acl, N, perm, dexp, -ka)),
        Check::User => not_hurwitz::<N>(&acl),
    }
}

/// Why the row-major `N x N` closed loop `x` (converted to `f64`) is not Hurwitz by
/// nalgebra's eigenvalues, or `None` if it is.
fn not_hurwitz<const N: usize>(x: &[Xf]) -> Option<String>
where
    SMatrix<f64, N, N>: Spectrum,
{
    let m = SMatrix::<f64, N, N>::from_fn(|i, j| x[i * N + j].to_f64());
    let re = m
        .eigenvalues()
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max);
    (!(re < 0.0)).then(|| format!("closed loop not Hurwitz: max Re {re:e}"))
}

#[derive(Default, Debug)]
struct Worst {
    fwd: f64,
    res: f64,
    fwd_strict: f64,
    hist: std::collections::BTreeMap<i64, usize>,
}

/// Tally of one sweep.
#[derive(Default)]
struct Stats {
    cases: usize,
    ok: usize,
    /// `Ok` returned, but the answer is wrong (or no answer exists).
    wrong_answers: Vec<String>,
    /// An error where the truth says otherwise.
    wrong_verdicts: Vec<String>,
    /// Accepted failures on problems beyond the method's reach (spread, representability).
    excused: usize,
    by_truth: std::collections::BTreeMap<String, usize>,
    worst: Worst,
    random_spreads: Vec<(f64, bool)>,
}

/// Runs one case in `T` and scores it.
fn score<T: Real, const N: usize, const M: usize>(case: &Case<N, M>, tol: f64, st: &mut Stats)
where
    SMatrix<f64, N, N>: Spectrum,
{
    let conv = |x: &f64| T::c(*x);
    let out = lqr(
        &case.a.map(|x| conv(&x)),
        &case.b.map(|x| conv(&x)),
        &case.q.map(|x| conv(&x)),
        &case.r.map(|x| conv(&x)),
    );
    st.cases += 1;
    *st.by_truth.entry(format!("{:?}", case.truth)).or_default() += 1;
    let describe = |what: String| {
        format!(
            "{what}\n  truth {:?}, spread {:e}\n  {}",
            case.truth, case.spread, case.label
        )
    };
    if case.label.starts_with("random") {
        st.random_spreads.push((case.spread, out.is_ok()));
    }
    match out {
        Ok(s) => {
            st.ok += 1;
            let p = s.p.map(|x| x.to_f64());
            let k = s.k.map(|x| x.to_f64());
            match case.truth {
                Truth::Solvable { .. } => {
                    let res_tol = if T::EPS > T::c(1e-10) {
                        RES_TOL_F32
                    } else {
                        RES_TOL_F64
                    };
                    if let Some(why) = verify(case, &p, &k, tol, res_tol, &mut st.worst) {
                        st.wrong_answers.push(describe(format!("Ok but {why}")));
                    }
                }
                t => st
                    .wrong_answers
                    .push(describe(format!("Ok where the truth is {t:?}"))),
            }
        }
        Err(e) => {
            let right = match case.truth {
                Truth::Solvable { strict: true } => false,
                Truth::Solvable { strict: false } | Truth::OutOfRange => {
                    st.excused += 1;
                    matches!(
                        e,
                        RiccatiError::NoConvergence | RiccatiError::NotStabilizing
                    )
                }
                Truth::Unstabilizable => e == RiccatiError::Unstabilizable,
                Truth::Undetectable => e == RiccatiError::Undetectable,
            };
            if !right {
                st.wrong_verdicts.push(describe(format!("{e:?}")));
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// The sweep.

/// Unit-free forward-error tolerance of an `Ok` on a case within reach (strict), in f64 and
/// f32. Measured worst over the sweep: 3.5e-13 (f64), 1.5e-3 (f32, a dense 9 x 4 case with a
/// spread of 600: f32 round-off 1.2e-7 times the conditioning of these problems, up to about
/// 1e4); the tolerances leave a factor of about 300 (f64) and 7 (f32).
const TOL_F64: f64 = 1e-10;
const TOL_F32: f32 = 1e-2;

/// Residual tolerance of every `Ok`, the solver's own acceptance level `sqrt(EPS)` (its
/// contract: the relative residual, norm-wise and componentwise, is at most that), evaluated
/// here independently in extended-exponent arithmetic and in the given units.
const RES_TOL_F64: f64 = 1.4901161193847656e-8;

/// See `verify`: the factor between the solver's balanced units and the given ones.
const NORMWISE_SLACK: f64 = 4.0;
const RES_TOL_F32: f64 = 3.4526698e-4;

/// Cases per size and class.
const DECOUPLED: usize = 80;
const DENSE: usize = 20;
const RANDOM: usize = 24;

fn draw_scales(rng: &mut Rng, range: i64, kd: i64, ku: i64) -> Scales {
    Scales {
        ka: rng.int(-range, range),
        kb: rng.int(-range, range),
        kq: rng.int(-range, range),
        kr: rng.int(-range, range),
        kd,
        ku,
    }
}

fn sweep_size<const N: usize, const M: usize>(seed: u64, st64: &mut Stats, st32: &mut Stats)
where
    SMatrix<f64, N, N>: Spectrum,
{
    let mut rng = Rng(seed);
    // f64: independent scales up to 2^+-498 (1e+-150), up to 2^+-27 (1e+-8), none.
    for (range, kd, ku) in [(498, 60, 30), (27, 20, 10), (0, 0, 0)] {
        for _ in 0..DECOUPLED {
            let sc = draw_scales(&mut rng, range, kd, ku);
            score::<f64, N, M>(&decoupled::<N, M>(&mut rng, sc, false), TOL_F64, st64);
        }
    }
    for (range, kd) in [(498, 60), (0, 0)] {
        for _ in 0..DENSE {
            score::<f64, N, M>(&dense::<N, M>(&mut rng, range, kd, false), TOL_F64, st64);
        }
    }
    for _ in 0..RANDOM {
        score::<f64, N, M>(&random_scaled::<N, M>(&mut rng, 8.0, false), TOL_F64, st64);
    }
    // f32: every input a normal f32.
    for (range, kd, ku) in [(30, 8, 4), (0, 0, 0)] {
        for _ in 0..DECOUPLED {
            let sc = draw_scales(&mut rng, range, kd, ku);
            score::<f32, N, M>(&decoupled::<N, M>(&mut rng, sc, true), TOL_F32 as f64, st32);
        }
    }
    for _ in 0..DENSE {
        score::<f32, N, M>(&dense::<N, M>(&mut rng, 30, 8, true), TOL_F32 as f64, st32);
    }
    for _ in 0..RANDOM {
        score::<f32, N, M>(
            &random_scaled::<N, M>(&mut rng, 8.0, true),
            TOL_F32 as f64,
            st32,
        );
    }
}

fn report(name: &str, st: &Stats) {
    println!(
        "{name}: {} cases, {} Ok, {} excused failures, {} wrong answers, {} wrong verdicts; truths {:?}; worst forward error {:e}, worst residual {:e}",
        st.cases,
        st.ok,
        st.excused,
        st.wrong_answers.len(),
        st.wrong_verdicts.len(),
        st.by_truth,
        st.worst.fwd,
        st.worst.res
    );
    let mut hist = std::collections::BTreeMap::<i64, (usize, usize)>::new();
    for (sp, ok) in &st.random_spreads {
        let e = hist.entry(sp.log10().floor() as i64).or_default();
        if *ok { e.0 += 1 } else { e.1 += 1 }
    }
    println!("{name} random: log10 spread -> (ok, err) {hist:?}");
    println!(
        "{name} strict forward errors: worst {:e}, log10 histogram {:?}",
        st.worst.fwd_strict, st.worst.hist
    );
    for w in st.wrong_answers.iter().take(40) {
        println!("WRONG ANSWER {w}\n");
    }
    for w in st.wrong_verdicts.iter().take(40) {
        println!("WRONG VERDICT {w}\n");
    }
}

#[test]
fn adversarial_sweep() {
    let mut st64 = Stats::default();
    let mut st32 = Stats::default();
    macro_rules! sizes {
        ($(($n:literal, $m:literal)),*) => {
            $( sweep_size::<$n, $m>(1000 * $n + $m, &mut st64, &mut st32); )*
        };
    }
    sizes!(
        (1, 1),
        (1, 2),
        (2, 1),
        (2, 2),
        (3, 1),
        (3, 2),
        (3, 4),
        (4, 1),
        (4, 2),
        (4, 4),
        (5, 2),
        (6, 1),
        (6, 3),
        (8, 2),
        (9, 4),
        (10, 3),
        (12, 1),
        (12, 4)
    );
    report("f64", &st64);
    report("f32", &st32);
    // The targets: no wrong answer in f64 or f32, every f64 verdict right.
    assert!(
        st64.wrong_answers.is_empty(),
        "{} wrong f64 answers",
        st64.wrong_answers.len()
    );
    assert!(
        st64.wrong_verdicts.is_empty(),
        "{} wrong f64 verdicts",
        st64.wrong_verdicts.len()
    );
    assert!(
        st32.wrong_answers.is_empty(),
        "{} wrong f32 answers",
        st32.wrong_answers.len()
    );
    // And the sweep is what it claims: every class is there in numbers.
    for (st, name) in [(&st64, "f64"), (&st32, "f32")] {
        for (truth, min) in [
            ("Solvable { strict: true }", 1000),
            ("Unstabilizable", 200),
            ("Undetectable", 100),
        ] {
            let n = st.by_truth.get(truth).copied().unwrap_or(0);
            assert!(n >= min, "{name}: only {n} cases of {truth}");
        }
        assert!(st.ok >= 2000, "{name}: only {} Ok", st.ok);
    }
}

/// The cases of the issue, one by one (each was a wrong answer or a wrong verdict before).
#[test]
fn issue_reproducers() {
    use nalgebra::{Matrix2, Matrix4};
    let rel = |x: f64, y: f64| ((x - y) / y).abs();
    // The double integrator with Q = 1e-300 I, R = 1e-300: P = 1e-300 P(Q = I, R = 1). It
    // came back 5.9 % off with a residual of exactly 0 (the norms underflowed).
    let a = Matrix2::new(0.0, 1.0, 0.0, 0.0);
    let b = SMatrix::<f64, 2, 1>::new(0.0, 1.0);
    let (q, r) = (
        Matrix2::identity() * 1e-300,
        SMatrix::<f64, 1, 1>::new(1e-300),
    );
    let p = lqr(&a, &b, &q, &r).expect("solvable").p;
    let want = double_integrator_care(1.0, 1.0, 1.0) * 1e-300;
    assert!(
        // (compared at unit scale: the squares of 1e-300 underflow in `norm`)
        ((p - want) * 1e300).norm() / (want * 1e300).norm() <= 1e-14,
        "{p:e} vs {want:e}"
    );
    assert!(care_residual(&a, &b, &q, &r, &p) <= 1e-15);
    // And the residual sees a P 5.9 % off: it no longer underflows to 0.
    assert!(care_residual(&a, &b, &q, &r, &(want * 1.059)) > 1e-2);
    // Stabilizable problems that were called Unstabilizable.
    let one = SMatrix::<f64, 1, 1>::new(1.0);
    for (av, want) in [(-1e-20, 1.0), (-1e20, 0.5e-20), (1e-20, 1.0), (1e20, 2e20)] {
        let p = lqr(&SMatrix::<f64, 1, 1>::new(av), &one, &one, &one)
            .expect("solvable")
            .p[(0, 0)];
        assert!(
            rel(p, want) <= 1e-14,
            "a = {av:e}: P = {p:e}, want {want:e}"
        );
    }
    let i4 = Matrix4::<f64>::identity();
    let p = lqr(&(i4 * -1e-20), &i4, &i4, &i4).expect("solvable").p;
    assert!((p - i4).norm() <= 1e-14, "{p:e}");
    let one32 = SMatrix::<f32, 1, 1>::new(1.0);
    let p = lqr(&SMatrix::<f32, 1, 1>::new(-1e-10), &one32, &one32, &one32)
        .expect("solvable")
        .p[(0, 0)];
    assert!((p - 1.0).abs() <= 1e-6, "f32: P = {p:e}");
    // An unstable mode that B cannot reach, in dense coordinates: it came back NoConvergence.
    let c = std::f64::consts::FRAC_1_SQRT_2;
    let u = Matrix2::new(c, -c, c, c);
    let a = u * Matrix2::new(1.0, 0.0, 0.0, -1.0) * u.transpose();
    let b = u * SMatrix::<f64, 2, 1>::new(0.0, 1.0);
    assert_eq!(
        lqr(&a, &b, &Matrix2::identity(), &one).map(|_| ()),
        Err(RiccatiError::Unstabilizable)
    );
    // The same mode seen by nothing in the cost: Undetectable (checked first).
    let q = u * Matrix2::new(0.0, 0.0, 0.0, 1.0) * u.transpose();
    let b = u * SMatrix::<f64, 2, 1>::new(1.0, 1.0);
    assert_eq!(
        lqr(&a, &b, &q, &one).map(|_| ()),
        Err(RiccatiError::Undetectable)
    );
}

/// The integral-action designs (a chain of three integrators, the input on the last state)
/// in one axis and two, `Q = I`, `R = gamma`: residual and closed loop checked, the entry
/// `P_13 = sqrt(gamma)` that the (1,1) entry of the equation fixes, the 6x6 answer equal to two
/// interleaved copies of the 3x3 one, and f32 agreeing with f64.
#[test]
fn integrator_chains_3x3_and_6x6() {
    use nalgebra::Matrix3;
    for gamma in [1e-3, 0.03, 1.0] {
        let a = Matrix3::new(0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0);
        let b = SMatrix::<f64, 3, 1>::new(0.0, 0.0, 1.0);
        let q = Matrix3::<f64>::identity();
        let r = SMatrix::<f64, 1, 1>::new(gamma);
        let s = lqr(&a, &b, &q, &r).expect("solvable");
        assert!(
            care_residual(&a, &b, &q, &r, &s.p) <= 1e-14,
            "gamma {gamma}"
        );
        assert!(
            (a - b * s.k)
                .complex_eigenvalues()
                .iter()
                .all(|z| z.re < 0.0),
            "gamma {gamma}"
        );
        // P_13 = sqrt(gamma) (entry (1,1) of the equation: 1 - P13^2 / gamma = 0).
        assert!((s.p[(0, 2)] - gamma.sqrt()).abs() <= 1e-13 * s.p.norm());
        // Two axes: the same 3x3 answer on each, interleaved.
        let mut a6 = SMatrix::<f64, 6, 6>::zeros();
        let mut b6 = SMatrix::<f64, 6, 2>::zeros();
        for i in 0..4 {
            a6[(i, i + 2)] = 1.0;
        }
        b6[(4, 0)] = 1.0;
        b6[(5, 1)] = 1.0;
        let p6 = lqr(
            &a6,
            &b6,
            &SMatrix::identity(),
            &(nalgebra::Matrix2::identity() * gamma),
        )
        .expect("solvable")
        .p;
        for i in 0..3 {
            for j in 0..3 {
                for ax in 0..2 {
                    let d = p6[(2 * i + ax, 2 * j + ax)] - s.p[(i, j)];
                    assert!(d.abs() <= 1e-12 * s.p.norm(), "gamma {gamma} ({i},{j})");
                    assert_eq!(p6[(2 * i + ax, 2 * j + 1 - ax)], 0.0);
                }
            }
        }
        // f32 agrees with f64 to f32 accuracy.
        let p32 = lqr(
            &a.map(|x| x as f32),
            &b.map(|x| x as f32),
            &q.map(|x| x as f32),
            &r.map(|x| x as f32),
        )
        .expect("solvable in f32")
        .p;
        let e = (p32.map(f64::from) - s.p).norm() / s.p.norm();
        assert!(e <= 1e-4, "gamma {gamma}: f32 {e:e}");
    }
}
