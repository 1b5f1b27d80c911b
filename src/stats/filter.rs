//! The 20 Hz low-pass filter applied to contact force before statistics (EN 50317 / EN 50318).
//!
//! Design: a **4th-order Butterworth** low-pass, discretised by the **bilinear transform with
//! pre-warping** of the cutoff, realised as two cascaded second-order sections (biquads,
//! transposed direct form II), and applied **forward then backward** over the whole record
//! (zero phase, like `scipy.signal.filtfilt`).
//!
//! With `K = tan(π·fc·dt)` and the Butterworth section qualities
//! `Q_k = 1 / (2·cos((2k−1)·π/8))`, k = 1, 2 (Q₁ ≈ 0.5412, Q₂ ≈ 1.3066), each section is
//!
//! ```text
//!   H_k(z) = K²·(1 + 2z⁻¹ + z⁻²) / ((1 + K/Q_k + K²) + 2(K² − 1)·z⁻¹ + (1 − K/Q_k + K²)·z⁻²)
//! ```
//!
//! The one-pass magnitude is `|H(f)|² = 1 / (1 + (tan(π f dt) / tan(π fc dt))⁸)`; the forward–backward
//! pass squares it, so the **effective gain** (output amplitude / input amplitude of a sine of
//! frequency f, no phase shift) is
//!
//! ```text
//!   G(f) = |H(f)|² = 1 / (1 + (tan(π f dt) / tan(π fc dt))⁸)
//! ```
//!
//! G(0) = 1 (DC passes unchanged), G(fc) = 1/2 (−6 dB), and for fc = 20 Hz, dt → 0:
//! G(5 Hz) ≈ 1 − 1.5·10⁻⁵, G(40 Hz) ≈ 1/257, G(60 Hz) ≈ 1/6562.
//!
//! End effects: before each pass the record is extended at both ends by an odd reflection
//! (`2·x₀ − x_i`) of `min(n − 1, ⌈6 / (fc·dt)⌉)` samples (six cutoff periods, 0.3 s at 20 Hz), and each section
//! starts in its steady state for the first (extended) sample, so a constant record is returned
//! unchanged and a linear trend passes without an edge transient. Statistics are taken over the
//! central spans anyway, well away from the ends.
use crate::math;
use super::StatsError;

/// The cutoff the standards prescribe for contact-force statistics, Hz.
pub const CUTOFF_HZ: f64 = 20.0;

/// One second-order section, `y = (b0 + b1 z⁻¹ + b2 z⁻²) / (1 + a1 z⁻¹ + a2 z⁻²) · x`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Biquad {
    b0: f64,
    b1: f64,
    b2: f64,
    a1: f64,
    a2: f64,
}

impl Biquad {
    /// Bilinear-transformed low-pass section `1 / (s² + s/Q + 1)` with pre-warped `K = tan(π fc dt)`.
    fn lowpass(k: f64, q: f64) -> Self {
        let k2 = k * k;
        let norm = 1.0 / (1.0 + k / q + k2);
        let b0 = k2 * norm;
        Biquad {
            b0,
            b1: 2.0 * b0,
            b2: b0,
            a1: 2.0 * (k2 - 1.0) * norm,
            a2: (1.0 - k / q + k2) * norm,
        }
    }

    /// Filters `x` in place, starting from the steady state for a constant input `x[0]`.
    fn run(&self, x: &mut [f64]) {
        let Some(&x0) = x.first() else { return };
        let g = (self.b0 + self.b1 + self.b2) / (1.0 + self.a1 + self.a2); // DC gain (= 1)
        let mut s2 = (self.b2 - self.a2 * g) * x0;
        let mut s1 = (self.b1 - self.a1 * g) * x0 + s2;
        for v in x.iter_mut() {
            let xin = *v;
            let y = self.b0 * xin + s1;
            s1 = self.b1 * xin - self.a1 * y + s2;
            s2 = self.b2 * xin - self.a2 * y;
            *v = y;
        }
    }

    /// |H(e^{iω})| at ω = 2π f dt.
    fn magnitude(&self, w: f64) -> f64 {
        // numerator and denominator evaluated at z⁻¹ = e^{−iω}
        let (c1, s1) = (math::cos(w), -math::sin(w));
        let (c2, s2) = (math::cos(2.0 * w), -math::sin(2.0 * w));
        let nr = self.b0 + self.b1 * c1 + self.b2 * c2;
        let ni = self.b1 * s1 + self.b2 * s2;
        let dr = 1.0 + self.a1 * c1 + self.a2 * c2;
        let di = self.a1 * s1 + self.a2 * s2;
        math::hypot(nr, ni) / math::hypot(dr, di)
    }
}

/// A zero-phase (forward–backward) 4th-order Butterworth low-pass; see the module doc.
#[derive(Debug, Clone, PartialEq)]
pub struct LowPass {
    cutoff_hz: f64,
    dt: f64,
    sections: [Biquad; 2],
}

fn check_dt(dt: f64) -> Result<(), StatsError> {
    if dt.is_finite() && dt > 0.0 {
        Ok(())
    } else {
        Err(StatsError::BadStep { dt })
    }
}

impl LowPass {
    /// Designs the filter for sample step `dt` (s). Errors if `dt ≤ 0` or not finite, or if
    /// `cutoff_hz` is not in (0, Nyquist) with Nyquist = 1 / (2 dt).
    pub fn butterworth4(cutoff_hz: f64, dt: f64) -> Result<Self, StatsError> {
        check_dt(dt)?;
        let nyquist_hz = 0.5 / dt;
        if !(cutoff_hz.is_finite() && cutoff_hz > 0.0 && cutoff_hz < nyquist_hz) {
            return Err(StatsError::CutoffAboveNyquist { cutoff_hz, nyquist_hz });
        }
        let k = math::tan(std::f64::consts::PI * cutoff_hz * dt);
        let q = |i: f64| 1.0 / (2.0 * math::cos((2.0 * i - 1.0) * std::f64::consts::PI / 8.0));
        Ok(LowPass { cutoff_hz, dt, sections: [Biquad::lowpass(k, q(1.0)), Biquad::lowpass(k, q(2.0))] })
    }

    /// The standard 20 Hz filter ([`CUTOFF_HZ`]) for step `dt`.
    pub fn en50317(dt: f64) -> Result<Self, StatsError> {
        Self::butterworth4(CUTOFF_HZ, dt)
    }

    pub fn cutoff_hz(&self) -> f64 {
        self.cutoff_hz
    }

    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Effective forward–backward gain `|H(f)|²` computed from the filter's own coefficients
    /// (should equal [`butterworth4_gain`]; a test checks it). `f_hz` in [0, Nyquist].
    pub fn gain(&self, f_hz: f64) -> f64 {
        let w = 2.0 * std::f64::consts::PI * f_hz * self.dt;
        let h: f64 = self.sections.iter().map(|s| s.magnitude(w)).product();
        h * h
    }

    /// Filters a whole record forward and backward (zero phase). Errors on a non-finite sample.
    /// An empty record gives an empty result.
    pub fn filtfilt(&self, x: &[f64]) -> Result<Vec<f64>, StatsError> {
        if let Some(index) = x.iter().position(|v| !v.is_finite()) {
            return Err(StatsError::NonFinite { index, value: x[index] });
        }
        let n = x.len();
        if n < 2 {
            return Ok(x.to_vec());
        }
        let pad = ((6.0 / (self.cutoff_hz * self.dt)).ceil() as usize).min(n - 1);
        // odd extension: [2x₀ − x_pad … 2x₀ − x₁ | x₀ … x_{n−1} | 2x_{n−1} − x_{n−2} … ]
        let mut ext = Vec::with_capacity(n + 2 * pad);
        ext.extend((1..=pad).rev().map(|i| 2.0 * x[0] - x[i]));
        ext.extend_from_slice(x);
        ext.extend((1..=pad).map(|i| 2.0 * x[n - 1] - x[n - 1 - i]));
        for s in &self.sections {
            s.run(&mut ext);
        }
        ext.reverse();
        for s in &self.sections {
            s.run(&mut ext);
        }
        ext.reverse();
        Ok(ext[pad..pad + n].to_vec())
    }
}

/// Design gain of the forward–backward 4th-order Butterworth low-pass with cutoff `cutoff_hz`:
/// `G(f) = 1 / (1 + (tan(π f dt) / tan(π fc dt))⁸)`, for 0 ≤ f ≤ Nyquist = 1 / (2 dt).
pub fn butterworth4_gain(f_hz: f64, cutoff_hz: f64, dt: f64) -> Result<f64, StatsError> {
    LowPass::butterworth4(cutoff_hz, dt)?; // validates dt and cutoff
    let nyquist_hz = 0.5 / dt;
    if !(f_hz.is_finite() && (0.0..=nyquist_hz).contains(&f_hz)) {
        return Err(StatsError::FrequencyOutOfRange { f_hz, nyquist_hz });
    }
    if f_hz == nyquist_hz {
        return Ok(0.0);
    }
    let pi = std::f64::consts::PI;
    let r = math::tan(pi * f_hz * dt) / math::tan(pi * cutoff_hz * dt);
    Ok(1.0 / (1.0 + r.powi(8)))
}

/// Design gain of the standard 20 Hz filter, [`butterworth4_gain`] with `fc` = [`CUTOFF_HZ`].
pub fn filter_gain(f_hz: f64, dt: f64) -> Result<f64, StatsError> {
    butterworth4_gain(f_hz, CUTOFF_HZ, dt)
}

/// Filters a record with the standard 20 Hz zero-phase filter ([`LowPass::en50317`]).
pub fn lowpass_20hz(x: &[f64], dt: f64) -> Result<Vec<f64>, StatsError> {
    LowPass::en50317(dt)?.filtfilt(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    const DT: f64 = 1e-3; // 1 kHz sampling

    /// Amplitude of the f-component of `y` by least squares on sin and cos over whole periods.
    fn amplitude(y: &[f64], f: f64, dt: f64) -> f64 {
        let (mut ss, mut sc, mut s2, mut c2, mut sxc) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for (i, v) in y.iter().enumerate() {
            let (s, c) = (2.0 * PI * f * i as f64 * dt).sin_cos();
            ss += v * s;
            sc += v * c;
            s2 += s * s;
            c2 += c * c;
            sxc += s * c;
        }
        // solve [s2 sxc; sxc c2] [a; b] = [ss; sc]
        let det = s2 * c2 - sxc * sxc;
        let a = (ss * c2 - sc * sxc) / det;
        let b = (sc * s2 - ss * sxc) / det;
        a.hypot(b)
    }

    fn measured_gain(f: f64) -> f64 {
        let n = 20_000; // 20 s
        let x: Vec<f64> = (0..n).map(|i| 3.0 * (2.0 * PI * f * i as f64 * DT + 0.3).sin()).collect();
        let y = lowpass_20hz(&x, DT).unwrap();
        // centre 10 s, away from the ends (an integer number of periods for these f)
        amplitude(&y[5000..15000], f, DT) / amplitude(&x[5000..15000], f, DT)
    }

    #[test]
    fn design_formula_values() {
        assert_eq!(filter_gain(0.0, DT).unwrap(), 1.0);
        assert!((filter_gain(20.0, DT).unwrap() - 0.5).abs() < 1e-12);
        // 1 kHz: tan warping makes 40 Hz a ratio 2.0079 to the cutoff, G = 1/265.3
        let g40 = filter_gain(40.0, DT).unwrap();
        assert!((g40 * 265.3 - 1.0).abs() < 1e-3, "{g40}");
        // fine sampling approaches the analog Butterworth 1/(1 + 2⁸) = 1/257
        assert!((filter_gain(40.0, 1e-6).unwrap() * 257.0 - 1.0).abs() < 1e-4);
        assert_eq!(filter_gain(500.0, DT).unwrap(), 0.0);
    }

    #[test]
    fn coefficient_response_matches_design_formula() {
        let lp = LowPass::en50317(DT).unwrap();
        for f in [0.0, 1.0, 5.0, 10.0, 19.0, 20.0, 21.0, 30.0, 40.0, 60.0, 100.0, 250.0] {
            let (g, d) = (lp.gain(f), filter_gain(f, DT).unwrap());
            assert!((g - d).abs() <= 1e-9 * d.max(1e-12) + 1e-15, "f = {f}: {g} vs {d}");
        }
    }

    #[test]
    fn measured_sine_gain_matches_design() {
        let g5 = measured_gain(5.0);
        assert!((g5 - 1.0).abs() < 0.01, "5 Hz gain {g5}");
        for f in [5.0, 10.0, 20.0, 40.0, 60.0] {
            let (m, d) = (measured_gain(f), filter_gain(f, DT).unwrap());
            assert!((m - d).abs() / d < 1e-6, "f = {f}: measured {m}, design {d}");
        }
        assert!(measured_gain(40.0) < 0.005 && measured_gain(60.0) < 2e-4);
    }

    #[test]
    fn constant_and_ramp_pass_unchanged() {
        let c = vec![117.5; 3000];
        let y = lowpass_20hz(&c, DT).unwrap();
        assert!(y.iter().all(|v| (v - 117.5).abs() < 1e-9), "constant changed");
        let r: Vec<f64> = (0..3000).map(|i| 1.0 + 0.01 * i as f64).collect();
        let y = lowpass_20hz(&r, DT).unwrap();
        let worst = y.iter().zip(&r).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(worst < 1e-6, "ramp error {worst}");
    }

    #[test]
    fn short_records_and_errors() {
        assert_eq!(lowpass_20hz(&[], DT).unwrap(), Vec::<f64>::new());
        assert_eq!(lowpass_20hz(&[4.0], DT).unwrap(), vec![4.0]);
        assert!(lowpass_20hz(&[1.0, 2.0, 3.0], DT).unwrap().iter().all(|v| v.is_finite()));
        assert!(matches!(lowpass_20hz(&[1.0, 2.0], 0.0), Err(StatsError::BadStep { .. })));
        assert!(matches!(lowpass_20hz(&[1.0, 2.0], -1e-3), Err(StatsError::BadStep { .. })));
        // 40 Hz sampling: Nyquist 20 Hz, cutoff not below it
        assert!(matches!(LowPass::en50317(0.025), Err(StatsError::CutoffAboveNyquist { .. })));
        assert!(matches!(lowpass_20hz(&[1.0, f64::NAN], DT), Err(StatsError::NonFinite { index: 1, .. })));
        assert!(matches!(filter_gain(600.0, DT), Err(StatsError::FrequencyOutOfRange { .. })));
    }
}
