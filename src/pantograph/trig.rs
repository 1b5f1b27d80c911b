//! Sine and cosine in plain IEEE arithmetic (additions, subtractions and multiplications only),
//! for the frame's bar directions: the same bits on every platform and C library, and no
//! lookup tables for the coupled step's other data to evict.
//!
//! x = n·π/2 + r with n the nearest integer to x·2/π and r formed in three parts of π/2
//! (Cody–Waite: each part's product with n is exact for |n| < 2²⁰), |r| ≤ π/4 + ε; then
//!
//!   sin r = r + r³ Σ_{j≥1} (−1)ʲ r^(2j−2)/(2j+1)!,  cos r = 1 + r² Σ_{j≥1} (−1)ʲ r^(2j−2)/(2j)!,
//!
//! (Taylor series to r¹⁷ and r¹⁸: the first term left out is below 10⁻¹⁹ at π/4), the sums
//! evaluated in r² by Estrin's scheme, and the quadrant n mod 4 picks signs and order. The result is within an
//! ulp or two of the correctly rounded value (tested against the C library's).

/// |x| up to this uses the reduction above (n < 2²⁰); beyond it, and for non-finite x, the
/// reduction of [`crate::math::sin_cos`] (never reached by a pantograph's angles).
const REDUCED_UP_TO: f64 = 1.0e5;

/// π/2 in three parts: the first two with trailing zero bits, so that n times them is exact.
const PIO2_HI: f64 = 1.570_796_326_734_125_614_17;
const PIO2_MID: f64 = 6.077_100_506_303_965_976_60e-11;
const PIO2_LO: f64 = 2.022_266_248_795_950_631_54e-21;

/// 1.5·2⁵²: adding and subtracting it rounds a value below 2⁵¹ to the nearest integer (ties to
/// even), in plain arithmetic.
const ROUNDER: f64 = 6_755_399_441_055_744.0;

/// (sin x, cos x).
pub fn sin_cos(x: f64) -> (f64, f64) {
    if !(x.abs() <= REDUCED_UP_TO) {
        return crate::math::sin_cos(x);
    }
    let n = (x * std::f64::consts::FRAC_2_PI + ROUNDER) - ROUNDER;
    let r = ((x - n * PIO2_HI) - n * PIO2_MID) - n * PIO2_LO;
    let (s, c) = (sin_taylor(r), cos_taylor(r));
    match (n as i64).rem_euclid(4) {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// 1/k! for k = 0..=18.
const INV_FACT: [f64; 19] = {
    let mut f = [1.0f64; 19];
    let mut k = 1;
    let mut p = 1.0f64;
    while k < 19 {
        p *= k as f64;
        f[k] = 1.0 / p;
        k += 1;
    }
    f
};

/// c₀ + c₁z + … + c₇z⁷ by Estrin's scheme (pairs, then pairs of pairs: three levels of
/// multiply-adds instead of seven in a chain; the frame's stages wait on these values).
#[inline(always)]
fn estrin8(c: [f64; 8], z: f64) -> f64 {
    let z2 = z * z;
    let z4 = z2 * z2;
    let (p01, p23, p45, p67) = (c[0] + c[1] * z, c[2] + c[3] * z, c[4] + c[5] * z, c[6] + c[7] * z);
    (p01 + p23 * z2) + (p45 + p67 * z2) * z4
}

/// (−1)ʲ/(2j+1)! for j = 1..=8, and (−1)ʲ/(2j)! for j = 2..=9.
const SIN_C: [f64; 8] = [-INV_FACT[3], INV_FACT[5], -INV_FACT[7], INV_FACT[9], -INV_FACT[11], INV_FACT[13], -INV_FACT[15], INV_FACT[17]];
const COS_C: [f64; 8] = [INV_FACT[4], -INV_FACT[6], INV_FACT[8], -INV_FACT[10], INV_FACT[12], -INV_FACT[14], INV_FACT[16], -INV_FACT[18]];

#[inline(always)]
fn sin_taylor(r: f64) -> f64 {
    if r.abs() < 1.0 / (1u64 << 27) as f64 {
        // r³/6 is below half an ulp of r (and −0 stays −0)
        return r;
    }
    let z = r * r;
    r + r * z * estrin8(SIN_C, z)
}

#[inline(always)]
fn cos_taylor(r: f64) -> f64 {
    let z = r * r;
    1.0 + z * (-0.5 + z * estrin8(COS_C, z))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// |a − b| in units of the last place of b.
    fn ulps(a: f64, b: f64) -> f64 {
        let ulp = b.abs().next_up() - b.abs();
        (a - b).abs() / ulp
    }

    #[test]
    fn within_two_ulps_of_the_c_library_over_many_turns() {
        let (mut worst_s, mut worst_c): (f64, f64) = (0.0, 0.0);
        let mut differ = 0;
        let n = 400_000;
        for i in 0..=n {
            // −20…20 rad, and the multiples of π/4 and their neighbours
            let x = -20.0 + 40.0 * i as f64 / n as f64;
            let m = (x * 4.0).round() * std::f64::consts::FRAC_PI_4;
            for x in [x, m, m.next_up()] {
                let (s, c) = sin_cos(x);
                let (s0, c0) = x.sin_cos();
                worst_s = worst_s.max(ulps(s, s0));
                worst_c = worst_c.max(ulps(c, c0));
                differ += usize::from(s != s0 || c != c0);
            }
        }
        assert!(worst_s <= 2.0 && worst_c <= 2.0, "sin {worst_s} ulp, cos {worst_c} ulp");
        // and they are not just the library's values
        assert!(differ > 0);
    }

    #[test]
    fn zeros_signs_quadrants_and_the_fallback() {
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert_eq!(sin_cos(-0.0).0.to_bits(), (-0.0f64).to_bits());
        let (s, c) = sin_cos(std::f64::consts::PI);
        assert!(s.abs() < 1e-15 && (c + 1.0).abs() < 1e-15);
        let (s, c) = sin_cos(-std::f64::consts::FRAC_PI_2);
        assert!((s + 1.0).abs() < 1e-15 && c.abs() < 1e-15);
        assert_eq!(sin_cos(1e6), 1e6f64.sin_cos());
        let (s, c) = sin_cos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
        let (s, c) = sin_cos(f64::INFINITY);
        assert!(s.is_nan() && c.is_nan());
    }

    #[test]
    fn the_identity_holds_to_rounding() {
        for i in 0..10_000 {
            let x = -7.0 + 14.0 * i as f64 / 10_000.0;
            let (s, c) = sin_cos(x);
            assert!((s * s + c * c - 1.0).abs() < 4.0 * f64::EPSILON, "x = {x}");
        }
    }
}
