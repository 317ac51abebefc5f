//! A small, self-contained, seeded pseudo-random number generator.
//!
//! Results must not depend on the platform, the thread count or a dependency's version, so the
//! generator is written out here rather than taken from a crate whose algorithm may change:
//!
//! - integers: xoshiro256++ (Blackman and Vigna, "Scrambled linear pseudorandom number
//!   generators", ACM TOMS 47(4), 2021), seeded through SplitMix64 (Steele, Lea and Flood,
//!   "Fast splittable pseudorandom number generators", OOPSLA 2014) as its authors recommend;
//! - uniform floats: the top 53 bits of a 64-bit output, `[0, 1)`;
//! - normal floats: the Box-Muller transform with `libm`'s `log`, `sin`, `cos` (pure Rust, the
//!   same bits on every platform), both outputs used.
//!
//! Independent streams are derived from `(seed, stream)`: a run of a Monte Carlo batch is seeded
//! from `(batch seed, run index)`, and inside a run wind and sensor noise draw from different
//! streams so that switching one on does not change the other's realisation.

/// SplitMix64: a 64-bit mixing generator, used to expand seeds.
///
/// ```text
/// z = (s += 0x9E3779B97F4A7C15)
/// z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9
/// z = (z ^ (z >> 27)) * 0x94D049BB133111EB
/// return z ^ (z >> 31)
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator starting from `seed` (any value).
    pub const fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// The next 64-bit output.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
}

/// xoshiro256++ with a cached second Box-Muller normal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rng {
    s: [u64; 4],
    /// The second normal of the last Box-Muller pair, not yet returned.
    spare_normal: Option<f64>,
}

impl Rng {
    /// A generator for stream `stream` of seed `seed`. Distinct `(seed, stream)` pairs give
    /// statistically independent sequences; the same pair always gives the same sequence.
    pub fn new(seed: u64, stream: u64) -> Self {
        let mut outer = SplitMix64::new(seed);
        let key = outer.next_u64() ^ stream.wrapping_mul(0xD1B5_4A32_D192_ED03);
        let mut inner = SplitMix64::new(key);
        let mut s = [0u64; 4];
        for word in &mut s {
            *word = inner.next_u64();
        }
        // xoshiro must not start from the all-zero state (SplitMix64 makes it essentially
        // impossible, but the guard costs nothing).
        if s == [0; 4] {
            s[0] = 1;
        }
        Self {
            s,
            spare_normal: None,
        }
    }

    /// The next 64-bit output of xoshiro256++.
    ///
    /// ```text
    /// result = rotl(s0 + s3, 23) + s0
    /// t = s1 << 17;  s2 ^= s0;  s3 ^= s1;  s1 ^= s2;  s0 ^= s3;  s2 ^= t;  s3 = rotl(s3, 45)
    /// ```
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[0].wrapping_add(s[3]).rotate_left(23).wrapping_add(s[0]);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// A uniform float in `[0, 1)` (53 random bits).
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A uniform float in `[lo, hi)`; `lo` when `hi <= lo`.
    #[inline]
    pub fn uniform_in(&mut self, lo: f64, hi: f64) -> f64 {
        if hi > lo {
            lo + (hi - lo) * self.uniform()
        } else {
            lo
        }
    }

    /// A standard normal variate (mean 0, variance 1), Box-Muller:
    ///
    /// ```text
    /// u1 in (0, 1], u2 in [0, 1):  r = sqrt(-2 ln u1),  n1 = r cos(2 pi u2),  n2 = r sin(2 pi u2)
    /// ```
    pub fn normal(&mut self) -> f64 {
        if let Some(n) = self.spare_normal.take() {
            return n;
        }
        // 1 - [0, 1) is (0, 1]: the logarithm stays finite.
        let u1 = 1.0 - self.uniform();
        let u2 = self.uniform();
        let r = libm::sqrt(-2.0 * libm::log(u1));
        let a = core::f64::consts::TAU * u2;
        self.spare_normal = Some(r * libm::sin(a));
        r * libm::cos(a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Published first outputs of SplitMix64 from seed 1234567 (the reference test vector of
    /// the authors' C code, also used by other ports).
    #[test]
    fn splitmix_reference_vector() {
        let mut g = SplitMix64::new(1_234_567);
        let want = [
            6_457_827_717_110_365_317u64,
            3_203_168_211_198_807_973,
            9_817_491_932_198_370_423,
            4_593_380_528_125_082_431,
            16_408_922_859_458_223_821,
        ];
        for w in want {
            assert_eq!(g.next_u64(), w);
        }
    }

    #[test]
    fn same_seed_same_stream_same_sequence() {
        let mut a = Rng::new(42, 7);
        let mut b = Rng::new(42, 7);
        for _ in 0..1000 {
            assert_eq!(a.next_u64(), b.next_u64());
        }
        let mut c = Rng::new(42, 8);
        let mut d = Rng::new(43, 7);
        let mut a = Rng::new(42, 7);
        let (x, y, z) = (a.next_u64(), c.next_u64(), d.next_u64());
        assert!(x != y && x != z && y != z);
    }

    /// Sample moments of 200 000 normals. The standard error of the mean is `1/sqrt(n) =
    /// 0.0022` and of the variance `sqrt(2/n) = 0.0032`; the tolerances are five of each.
    #[test]
    fn normal_moments() {
        const N: usize = 200_000;
        const MEAN_TOL: f64 = 5.0 * 0.0023;
        const VAR_TOL: f64 = 5.0 * 0.0032;
        let mut g = Rng::new(1, 0);
        let (mut s1, mut s2) = (0.0, 0.0);
        for _ in 0..N {
            let x = g.normal();
            assert!(x.is_finite());
            s1 += x;
            s2 += x * x;
        }
        let mean = s1 / N as f64;
        let var = s2 / N as f64 - mean * mean;
        assert!(mean.abs() < MEAN_TOL, "mean {mean}");
        assert!((var - 1.0).abs() < VAR_TOL, "variance {var}");
    }

    #[test]
    fn uniform_in_range() {
        let mut g = Rng::new(3, 1);
        let (mut lo, mut hi) = (1.0f64, 0.0f64);
        for _ in 0..100_000 {
            let u = g.uniform();
            assert!((0.0..1.0).contains(&u));
            lo = lo.min(u);
            hi = hi.max(u);
            let v = g.uniform_in(-2.0, 3.0);
            assert!((-2.0..3.0).contains(&v));
        }
        // 100 000 draws cover [0, 1) to within a few 1e-5.
        assert!(lo < 1e-3 && hi > 1.0 - 1e-3);
        assert_eq!(g.uniform_in(1.0, 1.0), 1.0);
    }
}
