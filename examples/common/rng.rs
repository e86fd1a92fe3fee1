//! The benchmarks' random numbers: xorshift64*, seeded by the caller, so every run draws the
//! same scenes (a benchmark must measure the same work each time).

/// xorshift64* (Vigna 2016); the state must not be 0.
pub struct Rng(pub u64);

impl Rng {
    /// Uniform in [0, 1), 53 bits.
    pub fn unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// Uniform integer in 0..n (n > 0).
    #[allow(dead_code)] // not every benchmark draws integers
    pub fn below(&mut self, n: usize) -> usize {
        ((self.unit() * n as f64) as usize).min(n - 1)
    }
}
