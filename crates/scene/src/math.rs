//! `sin_cos`, `ln` and `exp` from IEEE-754 `+ - * /` only, so that a generated scene is the
//! same on every machine.
//!
//! Why not `f64::sin` and friends: their precision is documented as non-deterministic ("varies
//! by platform, Rust version, and can even differ within the same execution"); they call the
//! platform's maths library, and a last-bit difference in a cube's footprint can flip a
//! spot's accept/reject and change every draw after it. Basic arithmetic and `sqrt` are
//! correctly rounded everywhere. These are accurate to a few units in the last place, which
//! is all the generator needs: the same bits everywhere, not the best bits.

use std::f64::consts::{FRAC_2_PI, FRAC_PI_2, LN_2, SQRT_2};

/// The part of pi/2 that `FRAC_PI_2` misses, for the range reduction.
const FRAC_PI_2_LO: f64 = 6.123_233_995_736_766e-17;

/// ln 2 split so that `k * LN_2_HI` is exact for every exponent `k`: fdlibm's `ln2_hi` (its
/// low 32 bits zero) and `ln2_lo`, given by their bits.
const LN_2_HI: f64 = f64::from_bits(0x3FE6_2E42_FEE0_0000);
const LN_2_LO: f64 = f64::from_bits(0x3DEA_39EF_3579_3C76);

/// (sin x, cos x) for finite `x` of moderate size (the generator's yaws are within ±pi).
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    // x = k pi/2 + r with |r| <= pi/4; then the Taylor series to r^17 and r^16, whose first
    // omitted terms are below 1e-17 there.
    let k = (x * FRAC_2_PI).round();
    let r = (x - k * FRAC_PI_2) - k * FRAC_PI_2_LO;
    let r2 = r * r;
    let mut sin = 1.0;
    for d in [272.0, 210.0, 156.0, 110.0, 72.0, 42.0, 20.0, 6.0] {
        sin = 1.0 - r2 / d * sin; // d = (2j)(2j + 1)
    }
    let sin = r * sin;
    let mut cos = 1.0;
    for d in [240.0, 182.0, 132.0, 90.0, 56.0, 30.0, 12.0, 2.0] {
        cos = 1.0 - r2 / d * cos; // d = (2j - 1)(2j)
    }
    match (k as i64).rem_euclid(4) {
        0 => (sin, cos),
        1 => (cos, -sin),
        2 => (-sin, -cos),
        _ => (-cos, sin),
    }
}

/// The natural logarithm of a positive finite `x` (NaN for anything else).
pub(crate) fn ln(x: f64) -> f64 {
    if !(x > 0.0 && x.is_finite()) {
        return f64::NAN;
    }
    // Subnormals: scale into the normal range first (exact).
    let (x, shift) = if x < f64::MIN_POSITIVE {
        (x * 2f64.powi(54), -54)
    } else {
        (x, 0)
    };
    // x = 2^e m with m in [sqrt(1/2), sqrt(2)); ln m = 2 atanh(s), s = (m - 1)/(m + 1),
    // |s| <= 0.172: the atanh series to s^21 leaves less than 1e-18.
    let bits = x.to_bits();
    let mut e = ((bits >> 52) & 0x7ff) as i64 - 1023 + shift;
    let mut m = f64::from_bits((bits & 0x000F_FFFF_FFFF_FFFF) | 0x3FF0_0000_0000_0000);
    if m > SQRT_2 {
        m /= 2.0;
        e += 1;
    }
    let s = (m - 1.0) / (m + 1.0);
    let s2 = s * s;
    let mut sum = 0.0;
    for j in (0..=10).rev() {
        sum = sum * s2 + 1.0 / f64::from(2 * j + 1);
    }
    let e = e as f64;
    (e * LN_2_HI + 2.0 * s * sum) + e * LN_2_LO
}

/// e^x for finite `x` (0 below about -745, infinity above about 709.8).
pub(crate) fn exp(x: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    if x > 709.8 {
        return f64::INFINITY;
    }
    if x < -745.2 {
        return 0.0;
    }
    // x = k ln 2 + r with |r| <= ln 2 / 2; the Taylor series to r^13 leaves less than 1e-17.
    let k = (x / LN_2).round();
    let r = (x - k * LN_2_HI) - k * LN_2_LO;
    let mut p = 1.0;
    for d in (1..=13).rev() {
        p = 1.0 + r / f64::from(d) * p;
    }
    // Times 2^k, in two exact steps so that neither factor leaves the normal range.
    let k = k as i64;
    let half = k / 2;
    p * pow2(half) * pow2(k - half)
}

/// 2^k for k in -1022..=1023, built from its bits (exact).
fn pow2(k: i64) -> f64 {
    let biased = (k + 1023).clamp(1, 2046) as u64;
    f64::from_bits(biased << 52)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// How far these functions may be from the platform's: a few units in the last place.
    const TOLERANCE: f64 = 4.0 * f64::EPSILON;

    #[test]
    fn sin_cos_agrees_with_the_platform() {
        for i in -4000..=4000 {
            let x = f64::from(i) * std::f64::consts::PI / 4000.0 * 1.25;
            let (s, c) = sin_cos(x);
            assert!(
                (s - x.sin()).abs() <= TOLERANCE,
                "sin {x}: {s} vs {}",
                x.sin()
            );
            assert!(
                (c - x.cos()).abs() <= TOLERANCE,
                "cos {x}: {c} vs {}",
                x.cos()
            );
        }
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
    }

    #[test]
    fn ln_and_exp_agree_with_the_platform() {
        for i in -3000..=3000 {
            let x = f64::from(i) / 100.0;
            let e = exp(x);
            assert!((e - x.exp()).abs() <= TOLERANCE * x.exp(), "exp {x}: {e}");
            let y = 1.013f64.powi(i);
            let l = ln(y);
            assert!(
                (l - y.ln()).abs() <= TOLERANCE * y.ln().abs().max(1.0),
                "ln {y}: {l}"
            );
        }
        assert_eq!(exp(0.0), 1.0);
        assert_eq!(ln(1.0), 0.0);
        let tiny = 1e-310;
        assert!((ln(tiny) - tiny.ln()).abs() <= TOLERANCE * 714.0);
        assert!(ln(0.0).is_nan() && ln(-1.0).is_nan() && ln(f64::INFINITY).is_nan());
        assert_eq!(exp(1000.0), f64::INFINITY);
        assert_eq!(exp(-1000.0), 0.0);
    }
}
