//! Deterministic uniform numbers for tests, shared by the unit tests and the integration tests
//! (which include this file by path): the same sequence everywhere, no dependency.

/// Uniform numbers in [0, 1) from a 64-bit linear congruential generator (Knuth's MMIX
/// constants); the state is the seed.
pub struct Lcg(pub u64);

impl Lcg {
    /// The next number: the top 53 bits of the state over `2^53`.
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}
