//! The Wilson score interval of a success rate, and the count of distinct runs it is taken
//! over.

use std::collections::BTreeSet;

/// The normal quantile of a two-sided 95% interval, as the issue asks (1.96).
pub const WILSON_Z_95: f64 = 1.96;

/// The Wilson score interval `(low, high)` of `passes` successes in `runs` trials, at the
/// normal quantile `z` (use [`WILSON_Z_95`]). Unlike the normal approximation it stays inside
/// [0, 1] and is not empty at 0 or `runs` passes. No runs: the whole of [0, 1].
pub fn wilson_interval(passes: usize, runs: usize, z: f64) -> (f64, f64) {
    if runs == 0 {
        return (0.0, 1.0);
    }
    let n = runs as f64;
    let p = passes.min(runs) as f64 / n;
    let z2 = z * z;
    let denominator = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denominator;
    let half = z * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / denominator;
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// The distinct runs among `runs` and how many of them passed: runs with the same identity
/// (`state_hash`: the same simulation, step for step) are one sample, not several. Each run is
/// (identity, passed); a run with an empty identity is counted on its own.
pub fn distinct_runs<'a>(runs: impl IntoIterator<Item = (&'a str, bool)>) -> (usize, usize) {
    let mut seen: BTreeSet<(&str, bool)> = BTreeSet::new();
    let (mut distinct, mut passes) = (0, 0);
    for (identity, passed) in runs {
        if identity.is_empty() || seen.insert((identity, passed)) {
            distinct += 1;
            passes += usize::from(passed);
        }
    }
    (distinct, passes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identical_runs_count_once() {
        assert_eq!(
            distinct_runs([("a", true), ("a", true), ("a", true)]),
            (1, 1)
        );
        assert_eq!(
            distinct_runs([("a", true), ("b", false), ("a", true), ("c", true)]),
            (3, 2)
        );
        assert_eq!(distinct_runs([("", false), ("", false)]), (2, 0));
        assert_eq!(distinct_runs([]), (0, 0));
    }

    /// Published values are given to 4 decimals.
    const PUBLISHED_TOLERANCE: f64 = 5e-5;

    fn close(actual: (f64, f64), expected: (f64, f64)) -> bool {
        (actual.0 - expected.0).abs() < PUBLISHED_TOLERANCE
            && (actual.1 - expected.1).abs() < PUBLISHED_TOLERANCE
    }

    #[test]
    fn matches_known_values() {
        // 5 of 10: the textbook [0.2366, 0.7634]; 0 of 10: [0, 0.2775]; 0 and 5 of 5.
        assert!(close(wilson_interval(5, 10, WILSON_Z_95), (0.2366, 0.7634)));
        assert!(close(wilson_interval(0, 10, WILSON_Z_95), (0.0, 0.2775)));
        assert!(close(wilson_interval(10, 10, WILSON_Z_95), (0.7225, 1.0)));
        assert!(close(wilson_interval(0, 5, WILSON_Z_95), (0.0, 0.4345)));
        assert!(close(wilson_interval(5, 5, WILSON_Z_95), (0.5655, 1.0)));
        // Newcombe (1998), 81 of 263: [0.2553, 0.3662].
        assert!(close(
            wilson_interval(81, 263, WILSON_Z_95),
            (0.2553, 0.3662)
        ));
    }

    #[test]
    fn is_symmetric_and_contains_the_rate() {
        for n in 1..30 {
            for k in 0..=n {
                let (lo, hi) = wilson_interval(k, n, WILSON_Z_95);
                let (lo2, hi2) = wilson_interval(n - k, n, WILSON_Z_95);
                assert!((lo - (1.0 - hi2)).abs() < 1e-12 && (hi - (1.0 - lo2)).abs() < 1e-12);
                let p = k as f64 / n as f64;
                assert!(lo <= p + 1e-12 && p <= hi + 1e-12, "{k}/{n}: [{lo}, {hi}]");
            }
        }
        assert_eq!(wilson_interval(0, 0, WILSON_Z_95), (0.0, 1.0));
    }
}
