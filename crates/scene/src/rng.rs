//! [`SplitMix64`]: the generator's seeded random stream, and the draws built on it.
//!
//! Hand-written rather than taken from `rand`: the algorithm is ten lines (Steele, Lea and
//! Flood, "Fast splittable pseudorandom number generators", 2014, as in Vigna's reference
//! `splitmix64.c`), it adds no dependency to the scene crate, and no crate update can change
//! the numbers it draws (`rand` does not promise value stability across versions). Every draw
//! below uses only integer and IEEE-754 `+ - * /` arithmetic, which give the same bits on every
//! machine; the log-uniform draw uses [`crate::math`] instead of `f64::ln` and `f64::exp`.

use crate::math;

/// SplitMix64: 64 bits of state, period 2^64, passes BigCrush; one seed, one stream.
#[derive(Debug, Clone)]
pub(crate) struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// The stream for `seed` (every seed, 0 included, gives a good stream).
    pub(crate) fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// The next 64 random bits.
    pub(crate) fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1): the top 53 bits as a fraction, every value equally likely.
    pub(crate) fn unit(&mut self) -> f64 {
        const SCALE: f64 = 1.0 / (1u64 << 53) as f64;
        (self.next_u64() >> 11) as f64 * SCALE
    }

    /// Uniform in [lo, hi] (hi itself only by rounding); `lo` when the range is empty.
    pub(crate) fn uniform(&mut self, [lo, hi]: [f64; 2]) -> f64 {
        (lo + (hi - lo) * self.unit()).clamp(lo, hi.max(lo))
    }

    /// Log-uniform in [lo, hi] (both positive): every factor of two equally likely.
    pub(crate) fn log_uniform(&mut self, [lo, hi]: [f64; 2]) -> f64 {
        let (a, b) = (math::ln(lo), math::ln(hi));
        math::exp(a + (b - a) * self.unit()).clamp(lo, hi.max(lo))
    }

    /// Uniform in 0..n, unbiased (Lemire's multiply-and-reject); 0 when n is 0.
    pub(crate) fn below(&mut self, n: usize) -> usize {
        let n = n as u64;
        if n == 0 {
            return 0;
        }
        // Products whose low half falls below 2^64 mod n would make some results more likely.
        let threshold = n.wrapping_neg() % n;
        loop {
            let product = u128::from(self.next_u64()) * u128::from(n);
            if product as u64 >= threshold {
                // The high half is < n, so it fits a usize as n did.
                return (product >> 64) as usize;
            }
        }
    }

    /// Uniform in lo..=hi; `lo` when hi < lo.
    pub(crate) fn inclusive(&mut self, [lo, hi]: [usize; 2]) -> usize {
        lo + self.below(hi.saturating_sub(lo).saturating_add(1))
    }

    /// One of `items`, uniformly; `None` if there are none.
    pub(crate) fn choose<'a, T>(&mut self, items: &'a [T]) -> Option<&'a T> {
        if items.is_empty() {
            None
        } else {
            items.get(self.below(items.len()))
        }
    }

    /// True with probability `p` (never for p <= 0, always for p >= 1).
    pub(crate) fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_reference_splitmix64() {
        // Vigna's splitmix64.c, seeded with 0 and with 1234567.
        let mut zero = SplitMix64::new(0);
        assert_eq!(zero.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(zero.next_u64(), 0x6E78_9E6A_A1B9_65F4);
        let mut other = SplitMix64::new(1_234_567);
        assert_eq!(other.next_u64(), 6_457_827_717_110_365_317);
        assert_eq!(other.next_u64(), 3_203_168_211_198_807_973);
    }

    #[test]
    fn draws_stay_in_their_ranges_and_cover_them() {
        let mut rng = SplitMix64::new(7);
        let mut counts = [0usize; 3];
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for _ in 0..30_000 {
            let k = rng.inclusive([2, 4]);
            assert!((2..=4).contains(&k));
            if let Some(c) = counts.get_mut(k - 2) {
                *c += 1;
            }
            let m = rng.log_uniform([0.05, 1.0]);
            assert!((0.05..=1.0).contains(&m));
            lo = lo.min(m);
            hi = hi.max(m);
        }
        // Each of three values about 10,000 times (5 sigma is about 410).
        assert!(
            counts.iter().all(|c| c.abs_diff(10_000) < 500),
            "{counts:?}"
        );
        assert!(lo < 0.051 && hi > 0.98, "{lo} {hi}");
        assert_eq!(rng.inclusive([3, 3]), 3);
        assert_eq!(rng.inclusive([3, 1]), 3);
        assert_eq!(rng.choose::<u8>(&[]), None);
        assert!(!rng.chance(0.0));
        assert!(rng.chance(1.0));
    }

    #[test]
    fn log_uniform_halves_are_equally_likely() {
        // [0.1, 0.4]: below 0.2 is one factor of two, above it the other.
        let mut rng = SplitMix64::new(11);
        let low = (0..20_000)
            .filter(|_| rng.log_uniform([0.1, 0.4]) < 0.2)
            .count();
        assert!(low.abs_diff(10_000) < 400, "{low}");
    }
}
