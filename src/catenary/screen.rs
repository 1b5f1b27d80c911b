//! Reduced-precision screening of the dropper tension check, with a proven error bound.
//!
//! The tension check of dropper d asks whether t₀ − k·m < 0, where m = χ_d·η is its elongation
//! in the kept modes (computed by [`super::dynamics`]' f64 `dot`, plus the residual terms of the
//! loads already solved for). Only the decision matters: the value is not used otherwise. So the
//! check can be decided from any interval that is *proven* to contain the f64 value the plain
//! check would compute, and the f64 dot is needed only when the interval straddles the threshold.
//!
//! Here the interval comes from the same dot product in f32 (half the memory traffic, twice the
//! lanes), with the a-priori bound of floating-point summation (Higham, *Accuracy and Stability
//! of Numerical Algorithms*, §3.1 and §4.2): a sum evaluated along a tree in which every term
//! passes through at most h roundings has an error of at most γ_h Σ|terms|, γ_h = h·u/(1 − h·u).
//! A term of the f32 dot passes through two conversions to f32 (χ and η), one fused
//! multiply-add per element of its lane and the pairwise reduction of the lanes, so
//!
//!   |m₃₂ − χ·η| ≤ γ₃₂(h) Σ|χᵢ||ηᵢ| + a,   h = ⌈K/L⌉ + log₂L + 2 (L lanes, K padded modes),
//!
//! with a covering the products that underflow (gradual underflow: each operation's absolute
//! error is at most 2⁻¹⁵⁰ there). The kernels use 16 lanes (AVX2, portable) or 32 (AVX-512, a
//! shallower tree); the bound takes L = 16, which covers both. Cauchy–Schwarz gives Σ|χᵢ||ηᵢ| ≤ ‖χ‖₂‖η‖₂. The f64 dot of the
//! plain check is within γ₆₄(K + 2)‖χ‖‖η‖ of χ·η as well. Every norm is computed in f64 and
//! rounded up by a relative 10⁻¹², far above its own rounding error (< K·2⁻⁵³ ≈ 10⁻¹³).
//!
//! In this benchmark about one dropper check in 10⁴ falls within the f32 bound of its threshold
//! (the bound is ~2·10⁻⁶ of ‖χ‖‖η‖, the tension margins are 10⁻⁴…10⁻¹ of it).

/// Padding of the f32 rows (two AVX-512 registers).
pub const LANES32: usize = 32;

/// Unit roundoff of f32 and f64 (round to nearest).
const U32: f64 = 1.0 / (1u64 << 24) as f64;
const U64: f64 = f64::EPSILON / 2.0;

/// γ_h = h u / (1 − h u).
fn gamma(h: usize, u: f64) -> f64 {
    let hu = h as f64 * u;
    assert!(hu < 0.5, "summation too long for the error bound");
    hu / (1.0 - hu)
}

/// Rounds a computed norm up past its own rounding error.
#[inline]
pub fn round_up(x: f64) -> f64 {
    x * (1.0 + 1e-12)
}

/// The dropper elongation patterns in f32, and what the bounds need.
#[derive(Clone, Debug)]
pub struct Screen {
    /// Modes padded to a multiple of [`LANES32`].
    pub padded: usize,
    /// χ_d in f32, row-major, `padded` per dropper (zeros in the padding).
    chi32: Vec<f32>,
    /// ‖χ_d‖₂, rounded up.
    pub chi_norm: Vec<f64>,
    /// Bound factor of the f32 dot against the exact one: |m₃₂ − χ·η| ≤ g32 ‖χ‖‖η‖ + abs.
    pub g32: f64,
    /// Bound factor of the f64 `dot` (any summation order) against the exact one.
    pub g64: f64,
    /// Absolute allowance for underflow per unit (1 + ‖η‖).
    abs_per_eta: f64,
}

impl Screen {
    /// `rows`: χ_d of every dropper, row-major, `modes` per row.
    pub fn new(rows: &[f64], modes: usize) -> Self {
        let n = if modes == 0 { 0 } else { rows.len() / modes };
        let padded = modes.div_ceil(LANES32).max(1) * LANES32;
        let mut chi32 = vec![0.0f32; n * padded];
        let mut chi_norm = vec![0.0; n];
        for d in 0..n {
            let r = &rows[d * modes..(d + 1) * modes];
            for (o, &x) in chi32[d * padded..].iter_mut().zip(r) {
                *o = x as f32;
            }
            chi_norm[d] = round_up(r.iter().map(|x| x * x).sum::<f64>().sqrt());
        }
        let h = padded / BOUND_LANES + BOUND_LANES.trailing_zeros() as usize + 2;
        // Each of the ≤ padded + LANES32 operations that underflows errs by at most 2⁻¹⁵⁰ times
        // the size of what it multiplies (≤ 1 + ‖η‖ for |χ| ≤ 1 after a conversion).
        let max_chi = rows.iter().fold(0.0f64, |a, &x| a.max(x.abs())).max(1.0);
        let abs_per_eta = (padded + 2 * LANES32) as f64 * 2f64.powi(-149) * max_chi;
        Screen { padded, chi32, chi_norm, g32: gamma(h, U32), g64: gamma(modes + 2, U64), abs_per_eta }
    }

    pub fn droppers(&self) -> usize {
        self.chi_norm.len()
    }

    /// η in f32, padded; returns false (screening off) if η is not finite or too large for f32
    /// (the step itself checks ‖η‖ < 10³⁰ instead, which implies both).
    pub fn convert(&self, eta: &[f64], out: &mut Vec<f32>) -> bool {
        out.clear();
        out.resize(self.padded, 0.0);
        let mut ok = true;
        for (o, &x) in out.iter_mut().zip(eta) {
            ok &= x.abs() < 1e30;
            *o = x as f32;
        }
        ok
    }

    /// Absolute allowance for a vector of norm `eta_norm`.
    pub fn abs_allowance(&self, eta_norm: f64) -> f64 {
        self.abs_per_eta * (1.0 + eta_norm) + 1e-300
    }

    /// m₃₂ for every dropper into `out`.
    pub fn elongations(&self, eta32: &[f32], out: &mut Vec<f32>) {
        out.clear();
        out.resize(self.droppers(), 0.0);
        dot32_rows(&self.chi32, self.padded, eta32, out);
    }
}

/// Lanes of partial sums the error bound assumes: the fewest any kernel below uses (the AVX2 and
/// portable kernels 16, the AVX-512 one 32, whose tree is shallower), so it holds for all.
const BOUND_LANES: usize = 16;

/// f32 dot product of two slices of equal length, a multiple of [`LANES32`]: one fused
/// multiply-add per element in each of the lanes, then the lanes pairwise (the tree the bound
/// of [`Screen`] assumes).
pub fn dot32(a: &[f32], b: &[f32]) -> f32 {
    let mut out = [0.0f32; 1];
    dot32_rows(a, a.len(), b, &mut out);
    out[0]
}

/// `out[r] = dot32(rows[r], v)` for the row-major `rows` (`n` per row, a multiple of
/// [`LANES32`]), four rows per pass over v.
pub fn dot32_rows(rows: &[f32], n: usize, v: &[f32], out: &mut [f32]) {
    assert!(n % LANES32 == 0 && v.len() >= n && rows.len() >= out.len() * n);
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU supports AVX-512F (checked just above); the asserted lengths keep
            // every load within the slices.
            return unsafe { x86::rows_avx512(rows, n, v, out) };
        }
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
            // SAFETY: as above, with AVX2 and FMA.
            return unsafe { x86::rows_avx2(rows, n, v, out) };
        }
    }
    for (r, o) in out.iter_mut().enumerate() {
        *o = dot32_portable(&rows[r * n..(r + 1) * n], &v[..n]);
    }
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use std::arch::x86_64::*;

    /// Four rows at a time, 32 lanes per row in two zmm accumulators.
    #[target_feature(enable = "avx512f")]
    pub unsafe fn rows_avx512(rows: &[f32], n: usize, v: &[f32], out: &mut [f32]) {
        let (rp, vp) = (rows.as_ptr(), v.as_ptr());
        let mut r = 0;
        while r < out.len() {
            let m = (out.len() - r).min(4);
            let mut acc = [[_mm512_setzero_ps(); 2]; 4];
            let mut i = 0;
            while i < n {
                let v0 = _mm512_loadu_ps(vp.add(i));
                let v1 = _mm512_loadu_ps(vp.add(i + 16));
                for j in 0..4 {
                    if j < m {
                        let p = rp.add((r + j) * n + i);
                        acc[j][0] = _mm512_fmadd_ps(_mm512_loadu_ps(p), v0, acc[j][0]);
                        acc[j][1] = _mm512_fmadd_ps(_mm512_loadu_ps(p.add(16)), v1, acc[j][1]);
                    }
                }
                i += 32;
            }
            for j in 0..m {
                out[r + j] = _mm512_reduce_add_ps(_mm512_add_ps(acc[j][0], acc[j][1]));
            }
            r += m;
        }
    }

    /// Four rows at a time, 16 lanes per row in two ymm accumulators.
    #[target_feature(enable = "avx2,fma")]
    pub unsafe fn rows_avx2(rows: &[f32], n: usize, v: &[f32], out: &mut [f32]) {
        let (rp, vp) = (rows.as_ptr(), v.as_ptr());
        let mut r = 0;
        while r < out.len() {
            let m = (out.len() - r).min(4);
            let mut acc = [[_mm256_setzero_ps(); 2]; 4];
            let mut i = 0;
            while i < n {
                let v0 = _mm256_loadu_ps(vp.add(i));
                let v1 = _mm256_loadu_ps(vp.add(i + 8));
                for j in 0..4 {
                    if j < m {
                        let p = rp.add((r + j) * n + i);
                        acc[j][0] = _mm256_fmadd_ps(_mm256_loadu_ps(p), v0, acc[j][0]);
                        acc[j][1] = _mm256_fmadd_ps(_mm256_loadu_ps(p.add(8)), v1, acc[j][1]);
                    }
                }
                i += 16;
            }
            for j in 0..m {
                let s = _mm256_add_ps(acc[j][0], acc[j][1]);
                let h = _mm_add_ps(_mm256_castps256_ps128(s), _mm256_extractf128_ps(s, 1));
                let h = _mm_add_ps(h, _mm_movehl_ps(h, h));
                let h = _mm_add_ss(h, _mm_shuffle_ps(h, h, 1));
                out[r + j] = _mm_cvtss_f32(h);
            }
            r += m;
        }
    }
}

/// 16 lanes, then pairwise.
fn dot32_portable(a: &[f32], b: &[f32]) -> f32 {
    let mut acc = [0.0f32; BOUND_LANES];
    for (x, y) in a.chunks_exact(BOUND_LANES).zip(b.chunks_exact(BOUND_LANES)) {
        for l in 0..BOUND_LANES {
            acc[l] = x[l].mul_add(y[l], acc[l]);
        }
    }
    let mut w = BOUND_LANES;
    while w > 1 {
        w /= 2;
        for l in 0..w {
            acc[l] += acc[l + w];
        }
    }
    acc[0]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator (xorshift), values of all signs over many magnitudes.
    fn values(n: usize, seed: u64) -> Vec<f64> {
        let mut s = seed;
        (0..n)
            .map(|_| {
                s ^= s << 13;
                s ^= s >> 7;
                s ^= s << 17;
                let m = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                let e = ((s >> 3) % 24) as i32 - 12;
                m * 2f64.powi(e)
            })
            .collect()
    }

    #[test]
    fn the_f32_dot_lies_within_its_bound_of_the_f64_dot() {
        let k = 993;
        let rows: Vec<f64> = (0..20).flat_map(|d| values(k, 7 + d)).collect();
        let s = Screen::new(&rows, k);
        let mut worst: f64 = 0.0;
        for trial in 0..50 {
            let eta = values(k, 1000 + trial);
            let mut e32 = Vec::new();
            assert!(s.convert(&eta, &mut e32));
            let mut m = Vec::new();
            s.elongations(&e32, &mut m);
            let m: Vec<f64> = m.iter().map(|&x| x as f64).collect();
            let norm = round_up(eta.iter().map(|x| x * x).sum::<f64>().sqrt());
            for d in 0..s.droppers() {
                let exact = super::super::kernels::dot(&rows[d * k..(d + 1) * k], &eta);
                let bound = (s.g32 + s.g64) * s.chi_norm[d] * norm + s.abs_allowance(norm);
                let err = (m[d] - exact).abs();
                assert!(err <= bound, "dropper {d}: error {err:e} above the bound {bound:e}");
                worst = worst.max(err / bound);
            }
        }
        // the bound is not vacuous either: the error reaches a visible part of it
        assert!(worst > 1e-4, "worst error is only {worst:e} of the bound");
    }

    #[test]
    fn non_finite_states_turn_screening_off() {
        let s = Screen::new(&[1.0, 2.0, 3.0], 3);
        let mut e32 = Vec::new();
        assert!(!s.convert(&[1.0, f64::NAN, 0.0], &mut e32));
        assert!(!s.convert(&[1.0, 1e300, 0.0], &mut e32));
        assert!(s.convert(&[1.0, 2.0, 0.0], &mut e32));
    }
}
