//! Per-pixel Gaussian noise that depends only on the capture's seed and the pixel: the same
//! in any order and on any number of threads.

/// SplitMix64's finaliser: a 64-bit hash of `x`.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A number of mean 0 and standard deviation 1 for pixel `index` of the capture seeded
/// `seed`, nearly Gaussian: the sum of four uniform numbers (the four 16-bit words of one
/// hash), centred and scaled (Irwin-Hall of order 4: its tails end at 3.5 standard
/// deviations, and its kurtosis is 2.7 against a Gaussian's 3). No `ln` or `cos`, and one
/// hash: a 320 x 240 capture draws 77k of them.
pub fn gaussian(seed: u64, index: u64) -> f64 {
    let a = mix(seed ^ mix(index));
    let sum = (a & 0xFFFF) + ((a >> 16) & 0xFFFF) + ((a >> 32) & 0xFFFF) + (a >> 48);
    // Each uniform is (x + 0.5) / 65536: mean 1/2, variance 1/12.
    const N: f64 = 4.0;
    let sum = (sum as f64 + N * 0.5) / 65536.0;
    (sum - N * 0.5) * (12.0f64 / N).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_is_standard_and_repeatable() {
        let n = 20_000;
        let xs: Vec<f64> = (0..n).map(|i| gaussian(7, i)).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.03, "{mean}");
        assert!((var.sqrt() - 1.0).abs() < 0.03, "{var}");
        assert_eq!(gaussian(7, 123), xs[123]);
        assert_ne!(gaussian(8, 123), xs[123]);
    }
}
