//! Portable, branch-free elementary functions: `exp`, `ln` and the first-quadrant `atan2`.
//!
//! Written with `+ − × ÷`, comparisons and bit manipulation only (no calls into the platform's
//! libm, no fused multiply–add), so that:
//! - the results are the same bits on every platform and with every libm (the platform's `exp`,
//!   `ln` and `atan2` may differ in the last bit between systems and even between the FMA and
//!   non-FMA code paths of one libm), which the crate's determinism promise needs;
//! - a loop over arrays that calls them has no branches and no calls, so the compiler can
//!   vectorise it (the batched facet-law update relies on this).
//!
//! Accuracy: within 2 ulp of the correctly rounded result over the documented domains (the
//! tests compare with the standard library on 10⁵ samples per function; the measured worst cases
//! are 1 to 2 ulp).

/// 1.5·2⁵²: adding it to |x| < 2⁵¹ rounds x to an integer kept in the low mantissa bits.
const SHIFT: f64 = 6_755_399_441_055_744.0;
/// ln 2 split in a high part with 11 trailing zero bits (k·LN2_HI exact for |k| < 2¹¹) and a low part.
const LN2_HI: f64 = f64::from_bits(0x3FE6_2E42_FEE0_0000);
const LN2_LO: f64 = f64::from_bits(0x3DEA_39EF_3579_3C76);
const LOG2_E: f64 = std::f64::consts::LOG2_E;

/// 2^k for an integer-valued `k` in [−1022, 1023] given as `SHIFT + k` (its bits).
#[inline(always)]
fn pow2_from_shifted(shifted: f64) -> f64 {
    // The low 12 bits of the bits of SHIFT + k are k mod 4096 (SHIFT's are zero).
    f64::from_bits((shifted.to_bits().wrapping_add(1023)) << 52)
}

/// e^x, correct to 2 ulp for x ∈ [−708, 709.78]; 0 below ≈ −745 and +∞ above ≈ 709.78
/// (results in the subnormal range lose precision gradually); NaN for NaN.
#[inline(always)]
pub fn exp(x: f64) -> f64 {
    // Clamp (NaN stays NaN).
    let xc = x.clamp(-746.0, 710.0);
    // x = k ln2 + r, |r| ≤ ln2/2 (+ rounding).
    let shifted = xc * LOG2_E + SHIFT;
    let k = shifted - SHIFT;
    let r = (xc - k * LN2_HI) - k * LN2_LO;
    // e^r by its Taylor polynomial of degree 13 (truncation < 5e-18 for |r| ≤ 0.35), Estrin form.
    let r2 = r * r;
    let r4 = r2 * r2;
    let r6 = r4 * r2;
    const C: [f64; 14] = [
        1.0,
        1.0,
        1.0 / 2.0,
        1.0 / 6.0,
        1.0 / 24.0,
        1.0 / 120.0,
        1.0 / 720.0,
        1.0 / 5040.0,
        1.0 / 40320.0,
        1.0 / 362_880.0,
        1.0 / 3_628_800.0,
        1.0 / 39_916_800.0,
        1.0 / 479_001_600.0,
        1.0 / 6_227_020_800.0,
    ];
    let p23 = C[2] + C[3] * r;
    let p45 = C[4] + C[5] * r;
    let p67 = C[6] + C[7] * r;
    let p89 = C[8] + C[9] * r;
    let p1011 = C[10] + C[11] * r;
    let p1213 = C[12] + C[13] * r;
    let q2_7 = (p23 + p45 * r2) + (p67 * r4);
    let q8_13 = (p89 + p1011 * r2) + (p1213 * r4);
    let tail = r2 * (q2_7 + q8_13 * r6);
    let p = 1.0 + (r + tail);
    // 2^k as 2^k1 · 2^k2 with k1 = round(k/2), so that k ∈ [−1076, 1024] is representable.
    let s1 = k * 0.5 + SHIFT;
    let k1 = s1 - SHIFT;
    let s2 = (k - k1) + SHIFT;
    p * pow2_from_shifted(s1) * pow2_from_shifted(s2)
}

/// Natural logarithm, correct to 2 ulp for every positive finite x (subnormals included);
/// ln 0 = −∞, ln +∞ = +∞, NaN for negative x and NaN.
#[inline(always)]
pub fn ln(x: f64) -> f64 {
    const TWO54: f64 = 18_014_398_509_481_984.0;
    let sub = x < f64::MIN_POSITIVE;
    let xs = if sub { x * TWO54 } else { x };
    let bits = xs.to_bits();
    // Mantissa m ∈ [1, 2) and biased exponent as a float (exact: 2⁵² + e − 2⁵²).
    let m = f64::from_bits((bits & 0x000F_FFFF_FFFF_FFFF) | 0x3FF0_0000_0000_0000);
    let e_biased = f64::from_bits(0x4330_0000_0000_0000 | (bits >> 52)) - 4_503_599_627_370_496.0;
    // m ∈ [√½, √2): halve large mantissas.
    let big = m > std::f64::consts::SQRT_2;
    let m = if big { m * 0.5 } else { m };
    let e = e_biased - 1023.0 + if big { 1.0 } else { 0.0 } - if sub { 54.0 } else { 0.0 };
    // ln m = 2 atanh f, f = (m − 1)/(m + 1) ∈ [−0.1716, 0.1716] (m − 1 exact).
    let f = (m - 1.0) / (m + 1.0);
    let s = f * f;
    let s2 = s * s;
    let s4 = s2 * s2;
    // Σ_{k≥1} s^k/(2k+1) up to k = 10 (truncation < 2e-17 relative).
    let a = 1.0 / 3.0 + s * (1.0 / 5.0);
    let b = 1.0 / 7.0 + s * (1.0 / 9.0);
    let c = 1.0 / 11.0 + s * (1.0 / 13.0);
    let d = 1.0 / 15.0 + s * (1.0 / 17.0);
    let g = 1.0 / 19.0 + s * (1.0 / 21.0);
    let series = s * ((a + b * s2) + (c + d * s2) * s4 + g * (s4 * s4));
    let two_f = 2.0 * f;
    let ln_m = two_f + two_f * series;
    let r = e * LN2_HI + (ln_m + e * LN2_LO);
    if x > 0.0 && x < f64::INFINITY {
        r
    } else if x == 0.0 {
        f64::NEG_INFINITY
    } else if x == f64::INFINITY {
        f64::INFINITY
    } else {
        f64::NAN
    }
}

/// atan2(y, x) = the angle of (x, y) for y ≥ 0, x ≥ 0, not both zero, both finite: a value in
/// [0, π/2] correct to 2 ulp. Outside that domain the result is unspecified (no panic).
#[inline(always)]
pub fn atan2_first_quadrant(y: f64, x: f64) -> f64 {
    /// tan(π/16), tan(3π/16): the split points of the reduction.
    const T_LO: f64 = 0.198_912_367_379_658;
    const T_HI: f64 = 0.668_178_637_919_298_9;
    /// The reduction centres t and atan(t): the double nearest tan(π/8), whose arctangent
    /// rounds to the same double as π/8.
    const T1: f64 = 0.414_213_562_373_095_03;
    const C1: f64 = std::f64::consts::FRAC_PI_8;
    const PI_4: f64 = std::f64::consts::FRAC_PI_4;
    const PI_2_HI: f64 = std::f64::consts::FRAC_PI_2;
    const PI_2_LO: f64 = 6.123_233_995_736_766e-17;
    let swap = y > x;
    let u = if swap { x } else { y };
    let v = if swap { y } else { x };
    // atan(u/v) = c + atan((u − t v)/(v + t u)), |argument| ≤ tan(π/16).
    let (t, c) = if u <= T_LO * v {
        (0.0, 0.0)
    } else if u <= T_HI * v {
        (T1, C1)
    } else {
        (1.0, PI_4)
    };
    let z = (u - t * v) / (v + t * u);
    let s = z * z;
    let s2 = s * s;
    let s4 = s2 * s2;
    // atan z = z (1 − s/3 + s²/5 − … − s¹¹/23), truncation < 2e-17 relative for s ≤ 0.0396.
    let a = -1.0 / 3.0 + s * (1.0 / 5.0);
    let b = -1.0 / 7.0 + s * (1.0 / 9.0);
    let cc = -1.0 / 11.0 + s * (1.0 / 13.0);
    let d = -1.0 / 15.0 + s * (1.0 / 17.0);
    let g = -1.0 / 19.0 + s * (1.0 / 21.0);
    let h = -1.0 / 23.0;
    let series = s * ((a + b * s2) + (cc + d * s2) * s4 + (g + h * s2) * (s4 * s4));
    let r = c + (z + z * series);
    if swap {
        PI_2_HI - (r - PI_2_LO)
    } else {
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in units in the last place (same-sign finite values).
    fn ulps(a: f64, b: f64) -> u64 {
        if a == b {
            return 0;
        }
        assert_eq!(a.is_sign_negative(), b.is_sign_negative(), "{a} vs {b}");
        a.to_bits().abs_diff(b.to_bits())
    }

    /// A portable xorshift stream of uniform numbers in [0, 1).
    struct Stream(u64);
    impl Stream {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    #[test]
    fn exp_matches_std_within_2_ulp() {
        let mut r = Stream(0x9E37_79B9_7F4A_7C15);
        let mut worst = 0;
        for i in 0..100_000 {
            // Half in the range the law uses, half over the whole normal range.
            let x = if i % 2 == 0 {
                -40.0 + 45.0 * r.next()
            } else {
                -708.0 + 1417.7 * r.next()
            };
            worst = worst.max(ulps(exp(x), x.exp()));
        }
        for x in [
            0.0,
            -0.0,
            1e-300,
            -1e-17,
            0.5 * std::f64::consts::LN_2,
            1.0,
            -1.0,
            709.7,
        ] {
            worst = worst.max(ulps(exp(x), x.exp()));
        }
        assert!(worst <= 2, "worst {worst} ulp");
        assert_eq!(exp(0.0), 1.0);
        assert_eq!(exp(-1000.0), 0.0);
        assert_eq!(exp(f64::NEG_INFINITY), 0.0);
        assert_eq!(exp(1000.0), f64::INFINITY);
        assert!(exp(f64::NAN).is_nan());
    }

    #[test]
    fn ln_matches_std_within_2_ulp() {
        let mut r = Stream(0xD1B5_4A32_D192_ED03);
        let mut worst = 0;
        for i in 0..100_000 {
            let x = match i % 3 {
                0 => r.next(),                                               // (0, 1): ln(2ω/π)
                1 => 0.5 + r.next(),                                         // around 1
                _ => (-700.0 + 1400.0 * r.next()).exp2() * (1.0 + r.next()), // all scales
            };
            if x > 0.0 {
                worst = worst.max(ulps(ln(x), x.ln()));
            }
        }
        for x in [
            1.0,
            2.0,
            0.5,
            std::f64::consts::E,
            1e-310,
            5e-324,
            f64::MAX,
            f64::MIN_POSITIVE,
        ] {
            worst = worst.max(ulps(ln(x), x.ln()));
        }
        assert!(worst <= 2, "worst {worst} ulp");
        assert_eq!(ln(1.0), 0.0);
        assert_eq!(ln(0.0), f64::NEG_INFINITY);
        assert_eq!(ln(f64::INFINITY), f64::INFINITY);
        assert!(ln(-1.0).is_nan());
        assert!(ln(f64::NAN).is_nan());
    }

    #[test]
    fn atan2_first_quadrant_matches_std_within_2_ulp() {
        let mut r = Stream(0x2545_F491_4F6C_DD1D);
        let mut worst = 0;
        for i in 0..100_000 {
            let (y, x) = match i % 3 {
                0 => (r.next(), r.next()),
                1 => (r.next() * 1e-6, r.next() * 3e-4), // strain-sized arguments
                _ => (r.next() * (20.0 * r.next() - 10.0).exp2(), r.next()),
            };
            if y > 0.0 || x > 0.0 {
                worst = worst.max(ulps(atan2_first_quadrant(y, x), y.atan2(x)));
            }
        }
        for (y, x) in [
            (1.0, 0.0),
            (0.0, 1.0),
            (1.0, 1.0),
            (1e-300, 1.0),
            (1.0, 1e-300),
        ] {
            worst = worst.max(ulps(atan2_first_quadrant(y, x), y.atan2(x)));
        }
        assert!(worst <= 2, "worst {worst} ulp");
        assert_eq!(atan2_first_quadrant(0.0, 1.0), 0.0);
        assert_eq!(atan2_first_quadrant(1.0, 0.0), std::f64::consts::FRAC_PI_2);
    }
}
