//! Reduced-precision screening of the dropper tension check, with a proven error bound.
//!
//! The tension check of dropper d asks whether t₀ − k·m < 0, where m = χ_d·η is its elongation
//! in the kept modes (computed by the f64 [`super::kernels::dot`], plus the residual terms of the
//! loads already solved for). Only the decision matters: the value is not used otherwise. So the
//! check can be decided from any interval that is *proven* to contain the f64 value the plain
//! check would compute, and the f64 dot is needed only when the interval straddles the threshold.
//!
//! Here the interval comes from the same dot product with χ_d stored in IEEE half precision
//! (scaled by a power of two per dropper, so that its largest element is near the top of the
//! f16 range) and η in f32, multiplied and summed in f32 — a quarter of the f64 table's memory
//! traffic, which is what this pass costs. The error of m̃ = Σ χ̃ᵢ η̃ᵢ is bounded by a multiple
//! of T = Σ |χ̃ᵢ||η̃ᵢ|, itself bounded by ‖χ̃‖₂‖η̃‖₂ (Cauchy–Schwarz) in the pass over all
//! droppers, and computed (S̃) for a dropper whose check that bound cannot decide
//! ([`Screen::refine`]):
//!
//! - storing: χ̃ᵢ = χᵢ(1 + δ), |δ| ≤ u₁₆ = 2⁻¹¹ for a normal f16, or an absolute error ≤ 2⁻²⁵
//!   for a subnormal one; η̃ᵢ = ηᵢ(1 + ε), |ε| ≤ u₃₂ = 2⁻²⁴ (plus 2⁻¹⁵⁰ if it underflows);
//! - summing (Higham, *Accuracy and Stability of Numerical Algorithms*, §3.1, §4.2): a sum
//!   evaluated along a tree in which every term passes through at most h roundings errs by at
//!   most γ_h Σ|terms|, γ_h = h·u/(1 − h·u); each term here passes through one fused
//!   multiply-add per element of its lane and the pairwise reduction of the lanes,
//!   h = K/L + log₂L (K padded modes, L = 16 lanes: the AVX2 and portable kernels; the AVX-512
//!   kernel's 32 lanes make a shallower tree, which the same bound covers); the computed S̃ of
//!   non-negative terms is at least (1 − γ_h) times its exact value;
//!
//! so |m̃ − χ·η| ≤ (u₁₆ + 2u₃₂ + γ_h)(1 + 10⁻⁶) T + 2⁻²⁴‖η̃‖₁ + a with T ≤ S̃/(1 − γ_h) or
//! T ≤ ‖χ̃‖‖η‖(1 + u₃₂), in scaled units (2u₃₂ allows for a conversion to f16 that rounds twice)
//! (a covers f32 underflow: ≤ 2⁻¹⁴⁹ per operation). The f64 dot of the plain check is within
//! γ₆₄(K + 2)‖χ‖‖η‖ of χ·η as well. Norms are computed in f64 and rounded up by a relative
//! 10⁻¹², far above their own rounding error (< K·2⁻⁵³ ≈ 10⁻¹³).
//!
//! In the benchmark the bound is ~5·10⁻⁴ of T, while the tension margins are 10⁻³…10⁻¹ of
//! ‖χ‖‖η‖ for 94 % of the checks: a few checks per step need the refinement, and about one in
//! a thousand the f64 dot.
//!
//! Most steps need no pass over all rows either. A pass also screens χ_d·v, and
//! [`ScreenReference`] carries both intervals forward along the predicted motion η + τv, widened
//! by a proven bound on the prediction's miss (Cauchy–Schwarz per band of [`BAND`] modes). Only
//! the droppers that the widened interval leaves open get their own row ([`Screen::refine`]);
//! when more than a quarter are open, the next pass sets a new reference. In the benchmark a pass
//! comes every third or fourth step and the check reads 30 rows per step instead of 90.
use super::kernels::{miss2, multiversion};
use half::f16;

/// Padding of the rows (two AVX-512 registers of f32).
pub const LANES32: usize = 32;

/// Lanes of partial sums the error bound assumes: the fewest any kernel below uses.
const BOUND_LANES: usize = 16;

/// Modes per band of the drift bound ([`Screen::add_drift`]).
pub const BAND: usize = 64;

/// Unit roundoffs (round to nearest).
const U16: f64 = 1.0 / 2048.0;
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

/// The dropper elongation patterns in half precision, and what the bounds need.
#[derive(Clone, Debug)]
pub struct Screen {
    /// Modes padded to a multiple of [`LANES32`].
    pub padded: usize,
    /// χ_d·2^s_d as f16 bits, row-major, `padded` per dropper (zeros in the padding).
    chi16: Vec<u16>,
    /// 2^−s_d, exact.
    unscale: Vec<f64>,
    /// ‖χ_d‖₂, rounded up.
    pub chi_norm: Vec<f64>,
    /// ‖χ̃_d‖₂ of the stored (scaled) row, rounded up.
    stored_norm: Vec<f64>,
    /// Bound factor of the f64 `dot` (any summation order) against the exact one.
    pub g64: f64,
    /// (u₁₆ + 2u₃₂ + γ_h)(1 + 10⁻⁶)/(1 − γ_h).
    rel: f64,
    /// (u₁₆ + 2u₃₂ + γ_h)(1 + 10⁻⁶)(1 + u₃₂): the factor of ‖χ̃‖‖η‖ in the Cauchy–Schwarz bound.
    rel_cs: f64,
    /// √K, to bound ‖η̃‖₁ by ‖η‖₂.
    sqrt_k: f64,
    /// Modes (unpadded).
    modes: usize,
    /// ‖χ_d‖₂ over each band of [`BAND`] modes, rounded up: band-major, `droppers()` per band.
    band_norm: Vec<f64>,
}

impl Screen {
    /// `rows`: χ_d of every dropper, row-major, `modes` per row.
    pub fn new(rows: &[f64], modes: usize) -> Self {
        let n = if modes == 0 { 0 } else { rows.len() / modes };
        let padded = modes.div_ceil(LANES32).max(1) * LANES32;
        let mut chi16 = vec![0u16; n * padded];
        let mut unscale = vec![1.0; n];
        let mut chi_norm = vec![0.0; n];
        let mut stored_norm = vec![0.0; n];
        let bands = modes.div_ceil(BAND);
        let mut band_norm = vec![0.0; n * bands];
        for d in 0..n {
            let r = &rows[d * modes..(d + 1) * modes];
            let max = r.iter().fold(0.0f64, |a, &x| a.max(x.abs()));
            // the largest element scaled into [2¹⁴, 2¹⁵): well inside f16's range (≤ 65504)
            let s = if max > 0.0 && max.is_finite() { 14 - max.log2().floor() as i32 } else { 0 };
            let scale = 2f64.powi(s);
            unscale[d] = 2f64.powi(-s);
            for (o, &x) in chi16[d * padded..].iter_mut().zip(r) {
                *o = f16::from_f64(x * scale).to_bits();
            }
            chi_norm[d] = round_up(r.iter().map(|x| x * x).sum::<f64>().sqrt());
            for (b, c) in r.chunks(BAND).enumerate() {
                band_norm[b * n + d] = round_up(c.iter().map(|x| x * x).sum::<f64>().sqrt());
            }
            stored_norm[d] = round_up(chi16[d * padded..(d + 1) * padded].iter().map(|&b| f16::from_bits(b).to_f64().powi(2)).sum::<f64>().sqrt());
        }
        let h = padded / BOUND_LANES + BOUND_LANES.trailing_zeros() as usize;
        let g = gamma(h, U32);
        // U16 + U32 for storing χ (in case the conversion from f64 rounds twice) and U32 for η
        let rel = (U16 + 2.0 * U32 + g) * (1.0 + 1e-6) / (1.0 - g);
        let rel_cs = (U16 + 2.0 * U32 + g) * (1.0 + 1e-6) * (1.0 + U32);
        Screen { padded, chi16, unscale, chi_norm, stored_norm, g64: gamma(modes + 2, U64), rel, rel_cs, sqrt_k: (padded as f64).sqrt(), modes, band_norm }
    }

    /// ‖a − b − τv‖₂ over each band into `out` (as computed in f64), each rounded up past the
    /// rounding of its sum of squares, underflow included (the squares of up to [`BAND`] values
    /// err by ≤ 2⁻¹⁰⁷⁴ each when they underflow, ≤ 10⁻¹⁵⁰ once under the root).
    pub fn band_misses(&self, a: &[f64], b: &[f64], tau: f64, v: &[f64], out: &mut Vec<f64>) {
        let k = self.modes;
        out.clear();
        out.extend((0..k).step_by(BAND).map(|i| {
            let j = (i + BAND).min(k);
            round_up(miss2(&a[i..j], &b[i..j], tau, &v[i..j]).sqrt()) + 1e-150
        }));
    }

    /// Adds to `out[d]`, for every dropper, a bound on |χ_d·x| from the band norms of x
    /// (`dist`, from [`Screen::band_misses`]): by Cauchy–Schwarz in each band,
    /// |χ_d·x| ≤ Σ_β ‖χ_d,β‖ ‖x_β‖. The caller rounds the sums up (a few non-negative terms err
    /// by far less than 10⁻¹²).
    pub fn add_drift(&self, dist: &[f64], out: &mut [f64]) {
        add_bands(&self.band_norm, dist, &mut out[..self.droppers()]);
    }

    pub fn droppers(&self) -> usize {
        self.chi_norm.len()
    }

    /// For every dropper, from the f32 sums `m` of its row with a vector x̃ (x in f32, padded)
    /// and ‖x‖₂ ≤ `norm`: the screened χ_d·x (into `center`) and a radius r such that
    /// |m̃ − χ_d·x| ≤ r (into `radius`), by Cauchy–Schwarz, Σ|χ̃ᵢ||x̃ᵢ| ≤ ‖χ̃‖‖x̃‖
    /// ([`Screen::refine`] is sharper).
    pub fn intervals(&self, m: &[f32], norm: f64, center: &mut Vec<f64>, radius: &mut Vec<f64>) {
        let extra = self.extra(norm);
        center.clear();
        radius.clear();
        for (d, &md) in m.iter().enumerate() {
            let u = self.unscale[d];
            center.push(md as f64 * u);
            radius.push((self.rel_cs * self.stored_norm[d] * norm + extra) * u + 1e-300);
        }
    }

    /// Dropper d's screened elongation and radius again, the radius from the computed Σ|χ̃ᵢ||η̃ᵢ|
    /// (one row, both sums).
    pub fn refine(&self, d: usize, eta32: &[f32], eta_norm: f64) -> (f64, f64) {
        let (mut m, mut s) = ([0.0f32], [0.0f32]);
        dot16_rows_abs(&self.chi16[d * self.padded..(d + 1) * self.padded], self.padded, eta32, &mut m, &mut s);
        let u = self.unscale[d];
        (m[0] as f64 * u, (self.rel * s[0] as f64 + self.extra(eta_norm)) * u + 1e-300)
    }

    /// The f16 subnormals' and f32 underflow's share of the radius, in scaled units.
    fn extra(&self, eta_norm: f64) -> f64 {
        // ‖η̃‖₁ ≤ (1 + u₃₂)√K ‖η‖₂; an f16 subnormal errs by ≤ 2⁻²⁵/(1 − u₁₆), times |η̃ᵢ|
        let subnormal = 2f64.powi(-24) * self.sqrt_k * eta_norm * (1.0 + 1e-6);
        // ≤ 2⁻¹⁵⁰ per f32 operation that underflows, and per η̃ᵢ that does times |χ̃ᵢ| ≤ 65504
        let underflow = (self.padded + 2 * LANES32) as f64 * 2f64.powi(-149) * (1.0 + 65504.0);
        subnormal + underflow
    }
}

/// Every dropper's screened elongation and elongation rate at a reference state (η_r, v_r),
/// which bound its elongation at any later state η as well. With τ the time since the
/// reference and p = η_r + τ v_r the state the reference predicts,
///
///   χ_d·η = χ_d·η_r + τ χ_d·v_r + χ_d·(η − p),  |χ_d·(η − p)| ≤ Σ_β ‖χ_d,β‖ ‖(η − p)_β‖ ([`Screen::add_drift`]),
///
/// so the interval c_d + τ c'_d ± (r_d + |τ| r'_d + drift) holds χ_d·η (the reference's two
/// screened intervals c ± r and c' ± r', widened by the prediction's miss). Between two passes
/// over all rows the check then needs the rows only of the droppers whose widened interval no
/// longer proves them taut. Any reference gives a valid bound (a stale one only a wide one), so
/// it is a cache of the step, not part of the state.
#[derive(Clone, Debug, Default)]
pub struct ScreenReference {
    /// η_r and v_r (empty: no reference yet).
    eta: Vec<f64>,
    vel: Vec<f64>,
    /// ‖η_r‖₂ and ‖v_r‖₂, rounded up.
    eta_norm: f64,
    vel_norm: f64,
    /// The screened χ_d·η_r and χ_d·v_r, and their radii.
    center: Vec<f64>,
    radius: Vec<f64>,
    rate: Vec<f64>,
    rate_radius: Vec<f64>,
    /// Time since the reference, s.
    elapsed_s: f64,
    /// Scratch: v_r in f32, the f32 sums, the band distances.
    vel32: Vec<f32>,
    m: Vec<f32>,
    mv: Vec<f32>,
    dist: Vec<f64>,
}

impl ScreenReference {
    pub fn is_set(&self) -> bool {
        !self.eta.is_empty()
    }

    /// Time passes: the next state is `dt` later than the last.
    pub fn elapse(&mut self, dt: f64) {
        self.elapsed_s += dt;
    }

    /// A pass over all rows at the state (`eta`, `vel`): it becomes the reference, and the
    /// screened intervals of χ_d·η go into `center` and `radius` (as [`Screen::intervals`]).
    /// `eta32`: η in f32, padded; `eta_norm` ≥ ‖η‖₂.
    pub fn pass(&mut self, screen: &Screen, eta: &[f64], eta32: &[f32], eta_norm: f64, vel: &[f64], center: &mut Vec<f64>, radius: &mut Vec<f64>) {
        let n = screen.droppers();
        self.vel32.resize(screen.padded, 0.0);
        super::kernels::to_f32(vel, &mut self.vel32);
        let vel_norm = round_up(super::kernels::dot(vel, vel).sqrt());
        (self.m.clear(), self.mv.clear());
        (self.m.resize(n, 0.0), self.mv.resize(n, 0.0));
        dot16_rows2(&screen.chi16, screen.padded, eta32, &self.vel32, &mut self.m, &mut self.mv);
        screen.intervals(&self.m, eta_norm, center, radius);
        screen.intervals(&self.mv, vel_norm, &mut self.rate, &mut self.rate_radius);
        (self.eta.clear(), self.vel.clear());
        self.eta.extend_from_slice(eta);
        self.vel.extend_from_slice(vel);
        (self.eta_norm, self.vel_norm) = (eta_norm, vel_norm);
        self.center.clear();
        self.center.extend_from_slice(center);
        self.radius.clear();
        self.radius.extend_from_slice(radius);
        self.elapsed_s = 0.0;
    }

    /// The reference intervals carried to the state `eta` (‖η‖₂ ≤ `eta_norm`), into `center`
    /// and `radius`. Besides the drift, the radius takes the rounding of forming η − p in f64
    /// (each element within 3u(|ηᵢ| + |η_r,ᵢ| + |τ v_r,ᵢ|) of its exact value, so the vector
    /// within 3u(‖η‖ + ‖η_r‖ + |τ|‖v_r‖), times ‖χ_d‖) and of the centre c + τc' (within
    /// 2u(|c| + 2|τc'|)).
    pub fn widen_to(&mut self, screen: &Screen, eta: &[f64], eta_norm: f64, center: &mut Vec<f64>, radius: &mut Vec<f64>) {
        let tau = self.elapsed_s;
        screen.band_misses(eta, &self.eta, tau, &self.vel, &mut self.dist);
        let u = f64::EPSILON / 2.0;
        let formed = 3.0 * u * (eta_norm + self.eta_norm + tau.abs() * self.vel_norm);
        let n = self.center.len();
        center.resize(n, 0.0);
        radius.resize(n, 0.0);
        widen(tau, formed, [&self.center, &self.rate, &self.radius, &self.rate_radius, &screen.chi_norm], center, radius);
        screen.add_drift(&self.dist, radius);
        round_up_all(radius);
    }
}

multiversion! {
    /// The centres c + τc' and the radii r + |τ|r' + ‖χ‖·`formed` + 2u(|c| + 2|τc'|) of
    /// [`ScreenReference::widen_to`] before the drift; `refs`: c, c', r, r', ‖χ‖ per dropper.
    fn widen(tau: f64, formed: f64, refs: [&[f64]; 5], center: &mut [f64], radius: &mut [f64]) {
        let u = f64::EPSILON / 2.0;
        let n = center.len();
        let [c, cv, r, rv, cn] = refs.map(|x| &x[..n]);
        let radius = &mut radius[..n];
        for d in 0..n {
            let m = tau * cv[d];
            center[d] = c[d] + m;
            radius[d] = r[d] + tau.abs() * rv[d] + cn[d] * formed + 2.0 * u * (c[d].abs() + 2.0 * m.abs());
        }
    }
}

multiversion! {
    /// out[d] += Σ_β norms[β·n + d]·dist[β] (n = out.len()), band by band.
    fn add_bands(norms: &[f64], dist: &[f64], out: &mut [f64]) {
        let n = out.len();
        for (b, &e) in dist.iter().enumerate() {
            for (o, &c) in out.iter_mut().zip(&norms[b * n..(b + 1) * n]) {
                *o += c * e;
            }
        }
    }
}

multiversion! {
    /// Every radius rounded up past its own rounding ([`round_up`]), plus the smallest normal.
    fn round_up_all(r: &mut [f64]) {
        for x in r.iter_mut() {
            *x = round_up(*x) + 1e-300;
        }
    }
}

/// Fills `m` and `mw` two rows at a time from `pair(r, second)`, a two-row kernel's sums of rows
/// r and r + `second` (`second` 1, or 0 for an odd last row, which it then reads twice).
#[cfg(target_arch = "x86_64")]
fn in_pairs(m: &mut [f32], mw: &mut [f32], pair: impl Fn(usize, usize) -> ((f32, f32), (f32, f32))) {
    let mut r = 0;
    while r < m.len() {
        let two = r + 2 <= m.len();
        let (a, b) = pair(r, usize::from(two));
        (m[r], mw[r]) = a;
        if two {
            (m[r + 1], mw[r + 1]) = b;
        }
        r += 2;
    }
}

/// `m[r] = Σ χ̃ ṽ` and `mw[r] = Σ χ̃ w̃` over row r of `rows` (f16 bits, `n` per row, a
/// multiple of [`LANES32`]) with two f32 vectors at once (each row converted once), in f32 with
/// fused multiply-adds: lanes, then pairwise, as [`dot16_rows_abs`].
pub fn dot16_rows2(rows: &[u16], n: usize, v: &[f32], w: &[f32], m: &mut [f32], mw: &mut [f32]) {
    assert!(n % LANES32 == 0 && v.len() >= n && w.len() >= n && rows.len() >= m.len() * n && mw.len() == m.len());
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU supports AVX-512F (checked just above); the asserted lengths keep
            // every load within the slices, and `in_pairs` passes rows that lie within `rows`.
            in_pairs(m, mw, |r, second| unsafe { x86::rows2x2_avx512(rows.as_ptr().add(r * n), second * n, v.as_ptr(), w.as_ptr(), n) });
            return;
        }
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") && std::arch::is_x86_feature_detected!("f16c") {
            // SAFETY: as above, with AVX2, FMA and F16C.
            in_pairs(m, mw, |r, second| unsafe { x86::rows2x2_avx2(rows.as_ptr().add(r * n), second * n, v.as_ptr(), w.as_ptr(), n) });
            return;
        }
    }
    let mut s = vec![0.0f32; m.len()];
    dot16_rows_abs_portable(rows, n, v, m, &mut s);
    dot16_rows_abs_portable(rows, n, w, mw, &mut s);
}

/// `m[r] = Σ χ̃ η̃` over row r and `s[r] = Σ |χ̃||η̃|` as well (the rows and lanes of
/// [`dot16_rows2`]).
pub fn dot16_rows_abs(rows: &[u16], n: usize, v: &[f32], m: &mut [f32], s: &mut [f32]) {
    assert!(n % LANES32 == 0 && v.len() >= n && rows.len() >= m.len() * n && s.len() == m.len());
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU supports AVX-512F (checked just above); the asserted lengths keep
            // every load within the slices.
            for r in 0..m.len() {
                (m[r], s[r]) = unsafe { x86::row_abs_avx512(rows.as_ptr().add(r * n), v.as_ptr(), n) };
            }
            return;
        }
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") && std::arch::is_x86_feature_detected!("f16c") {
            // SAFETY: as above, with AVX2, FMA and F16C.
            for r in 0..m.len() {
                (m[r], s[r]) = unsafe { x86::row_abs_avx2(rows.as_ptr().add(r * n), v.as_ptr(), n) };
            }
            return;
        }
    }
    dot16_rows_abs_portable(rows, n, v, m, s)
}

/// [`dot16_rows_abs`] in plain Rust: 16 lanes, then pairwise.
pub fn dot16_rows_abs_portable(rows: &[u16], n: usize, v: &[f32], m: &mut [f32], s: &mut [f32]) {
    for r in 0..m.len() {
        let row = &rows[r * n..(r + 1) * n];
        let mut acc = [0.0f32; BOUND_LANES];
        let mut abs = [0.0f32; BOUND_LANES];
        for (x, y) in row.chunks_exact(BOUND_LANES).zip(v[..n].chunks_exact(BOUND_LANES)) {
            for l in 0..BOUND_LANES {
                let c = f16::from_bits(x[l]).to_f32();
                acc[l] = c.mul_add(y[l], acc[l]);
                abs[l] = c.abs().mul_add(y[l].abs(), abs[l]);
            }
        }
        let mut w = BOUND_LANES;
        while w > 1 {
            w /= 2;
            for l in 0..w {
                acc[l] += acc[l + w];
                abs[l] += abs[l + w];
            }
        }
        m[r] = acc[0];
        s[r] = abs[0];
    }
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use std::arch::x86_64::*;

    #[inline(always)]
    unsafe fn ld16(p: *const u16) -> __m512 {
        _mm512_cvtph_ps(_mm256_loadu_si256(p as *const __m256i))
    }

    /// One row, Σ χ̃η̃ and Σ |χ̃||η̃|, 32 lanes each.
    #[target_feature(enable = "avx512f")]
    pub unsafe fn row_abs_avx512(p: *const u16, vp: *const f32, n: usize) -> (f32, f32) {
        let z = _mm512_setzero_ps();
        let (mut a, mut b, mut sa, mut sb) = (z, z, z, z);
        let mut i = 0;
        while i < n {
            let (c0, c1) = (ld16(p.add(i)), ld16(p.add(i + 16)));
            let (v0, v1) = (_mm512_loadu_ps(vp.add(i)), _mm512_loadu_ps(vp.add(i + 16)));
            a = _mm512_fmadd_ps(c0, v0, a);
            b = _mm512_fmadd_ps(c1, v1, b);
            sa = _mm512_fmadd_ps(_mm512_abs_ps(c0), _mm512_abs_ps(v0), sa);
            sb = _mm512_fmadd_ps(_mm512_abs_ps(c1), _mm512_abs_ps(v1), sb);
            i += 32;
        }
        (_mm512_reduce_add_ps(_mm512_add_ps(a, b)), _mm512_reduce_add_ps(_mm512_add_ps(sa, sb)))
    }

    /// Two rows (at p and p + `second`; `second` = 0 reads one row twice) with two vectors, Σ χ̃ṽ
    /// and Σ χ̃w̃ per row, 32 lanes each (two accumulators of sixteen), as [`row_abs_avx512`]:
    /// the two f32 vectors are loaded once for both rows (the loads, not the multiply-adds,
    /// bound a row's time).
    #[target_feature(enable = "avx512f")]
    pub unsafe fn rows2x2_avx512(p: *const u16, second: usize, vp: *const f32, wp: *const f32, n: usize) -> ((f32, f32), (f32, f32)) {
        let z = _mm512_setzero_ps();
        let (mut a0, mut b0, mut c0, mut d0) = (z, z, z, z);
        let (mut a1, mut b1, mut c1, mut d1) = (z, z, z, z);
        let q = p.add(second);
        let mut i = 0;
        while i < n {
            let (v0, v1) = (_mm512_loadu_ps(vp.add(i)), _mm512_loadu_ps(vp.add(i + 16)));
            let (w0, w1) = (_mm512_loadu_ps(wp.add(i)), _mm512_loadu_ps(wp.add(i + 16)));
            let (x0, x1) = (ld16(p.add(i)), ld16(p.add(i + 16)));
            a0 = _mm512_fmadd_ps(x0, v0, a0);
            b0 = _mm512_fmadd_ps(x1, v1, b0);
            c0 = _mm512_fmadd_ps(x0, w0, c0);
            d0 = _mm512_fmadd_ps(x1, w1, d0);
            let (y0, y1) = (ld16(q.add(i)), ld16(q.add(i + 16)));
            a1 = _mm512_fmadd_ps(y0, v0, a1);
            b1 = _mm512_fmadd_ps(y1, v1, b1);
            c1 = _mm512_fmadd_ps(y0, w0, c1);
            d1 = _mm512_fmadd_ps(y1, w1, d1);
            i += 32;
        }
        (
            (_mm512_reduce_add_ps(_mm512_add_ps(a0, b0)), _mm512_reduce_add_ps(_mm512_add_ps(c0, d0))),
            (_mm512_reduce_add_ps(_mm512_add_ps(a1, b1)), _mm512_reduce_add_ps(_mm512_add_ps(c1, d1))),
        )
    }

    /// Two rows (at p and p + `second`; `second` = 0 reads one row twice) with two vectors, Σ χ̃ṽ
    /// and Σ χ̃w̃ per row, 16 lanes each (two accumulators of eight), as [`row_abs_avx2`].
    #[target_feature(enable = "avx2,fma,f16c")]
    pub unsafe fn rows2x2_avx2(p: *const u16, second: usize, vp: *const f32, wp: *const f32, n: usize) -> ((f32, f32), (f32, f32)) {
        let z = _mm256_setzero_ps();
        let (mut a0, mut b0, mut c0, mut d0) = (z, z, z, z);
        let (mut a1, mut b1, mut c1, mut d1) = (z, z, z, z);
        let q = p.add(second);
        let mut i = 0;
        while i < n {
            let (v0, v1) = (_mm256_loadu_ps(vp.add(i)), _mm256_loadu_ps(vp.add(i + 8)));
            let (w0, w1) = (_mm256_loadu_ps(wp.add(i)), _mm256_loadu_ps(wp.add(i + 8)));
            let x = ld8(p.add(i));
            a0 = _mm256_fmadd_ps(x, v0, a0);
            c0 = _mm256_fmadd_ps(x, w0, c0);
            let x = ld8(p.add(i + 8));
            b0 = _mm256_fmadd_ps(x, v1, b0);
            d0 = _mm256_fmadd_ps(x, w1, d0);
            let x = ld8(q.add(i));
            a1 = _mm256_fmadd_ps(x, v0, a1);
            c1 = _mm256_fmadd_ps(x, w0, c1);
            let x = ld8(q.add(i + 8));
            b1 = _mm256_fmadd_ps(x, v1, b1);
            d1 = _mm256_fmadd_ps(x, w1, d1);
            i += 16;
        }
        (
            (hsum(_mm256_add_ps(a0, b0)), hsum(_mm256_add_ps(c0, d0))),
            (hsum(_mm256_add_ps(a1, b1)), hsum(_mm256_add_ps(c1, d1))),
        )
    }

    /// One row, Σ χ̃η̃ and Σ |χ̃||η̃|, 16 lanes each.
    #[target_feature(enable = "avx2,fma,f16c")]
    pub unsafe fn row_abs_avx2(p: *const u16, vp: *const f32, n: usize) -> (f32, f32) {
        let sign = _mm256_set1_ps(-0.0);
        let z = _mm256_setzero_ps();
        let (mut a, mut b, mut sa, mut sb) = (z, z, z, z);
        let mut i = 0;
        while i < n {
            let (c0, c1) = (ld8(p.add(i)), ld8(p.add(i + 8)));
            let (v0, v1) = (_mm256_loadu_ps(vp.add(i)), _mm256_loadu_ps(vp.add(i + 8)));
            a = _mm256_fmadd_ps(c0, v0, a);
            b = _mm256_fmadd_ps(c1, v1, b);
            sa = _mm256_fmadd_ps(_mm256_andnot_ps(sign, c0), _mm256_andnot_ps(sign, v0), sa);
            sb = _mm256_fmadd_ps(_mm256_andnot_ps(sign, c1), _mm256_andnot_ps(sign, v1), sb);
            i += 16;
        }
        (hsum(_mm256_add_ps(a, b)), hsum(_mm256_add_ps(sa, sb)))
    }

    #[inline(always)]
    unsafe fn hsum(a: __m256) -> f32 {
        let h = _mm_add_ps(_mm256_castps256_ps128(a), _mm256_extractf128_ps(a, 1));
        let h = _mm_add_ps(h, _mm_movehl_ps(h, h));
        let h = _mm_add_ss(h, _mm_shuffle_ps(h, h, 1));
        _mm_cvtss_f32(h)
    }

    #[inline(always)]
    unsafe fn ld8(p: *const u16) -> __m256 {
        _mm256_cvtph_ps(_mm_loadu_si128(p as *const __m128i))
    }

}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator (xorshift), values of all signs over many magnitudes.
    /// `v` in f32, padded to the screen's row length (as the free step writes η).
    fn padded32(s: &Screen, v: &[f64]) -> Vec<f32> {
        let mut out = vec![0.0f32; s.padded];
        crate::catenary::kernels::to_f32(v, &mut out);
        out
    }

    fn values(n: usize, seed: u64) -> Vec<f64> {
        let mut s = seed;
        (0..n)
            .map(|_| {
                s ^= s << 13;
                s ^= s >> 7;
                s ^= s << 17;
                let m = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                let e = ((s >> 3) % 40) as i32 - 30;
                m * 2f64.powi(e)
            })
            .collect()
    }

    #[test]
    fn every_kernel_lies_within_the_bound_of_the_f64_dot() {
        let k = 993;
        let rows: Vec<f64> = (0..21).flat_map(|d| values(k, 7 + d)).collect();
        let s = Screen::new(&rows, k);
        let mut worst: f64 = 0.0;
        for trial in 0..40 {
            let eta = values(k, 1000 + trial);
            let e32 = padded32(&s, &eta);
            let norm = round_up(eta.iter().map(|x| x * x).sum::<f64>().sqrt());
            let (mut c, mut r) = (Vec::new(), Vec::new());
            let (mut m, mut m_same) = (vec![0.0f32; s.droppers()], vec![0.0f32; s.droppers()]);
            dot16_rows2(&s.chi16, s.padded, &e32, &e32, &mut m, &mut m_same);
            assert_eq!(m, m_same);
            s.intervals(&m, norm, &mut c, &mut r);
            // the portable kernel gives values within the same bound, and so does the refinement
            let (mut m2, mut s2) = (vec![0.0f32; s.droppers()], vec![0.0f32; s.droppers()]);
            dot16_rows_abs_portable(&s.chi16, s.padded, &e32, &mut m2, &mut s2);
            for d in 0..s.droppers() {
                let exact = crate::catenary::kernels::dot(&rows[d * k..(d + 1) * k], &eta);
                let bound = r[d] + s.g64 * s.chi_norm[d] * norm;
                let err = (c[d] - exact).abs();
                assert!(err <= bound, "dropper {d}: error {err:e} above the bound {bound:e}");
                let err2 = (m2[d] as f64 * s.unscale[d] - exact).abs();
                assert!(err2 <= bound, "portable kernel, dropper {d}: error {err2:e} above the bound {bound:e}");
                let (c3, r3) = s.refine(d, &e32, norm);
                let bound3 = r3 + s.g64 * s.chi_norm[d] * norm;
                assert!((c3 - exact).abs() <= bound3 && r3 <= r[d], "refined, dropper {d}");
                worst = worst.max(err / bound);
            }
        }
        // and the bound is not vacuous: the error reaches a visible part of it
        assert!(worst > 1e-3, "worst error is only {worst:e} of the bound");
    }

    #[test]
    fn the_two_vector_rows_give_the_one_vector_sums() {
        // every dispatched kernel (2×2 rows, the odd last row) against the portable sums, and
        // within the bound of the f64 dot
        let k = 993;
        let rows: Vec<f64> = (0..7).flat_map(|d| values(k, 70 + d)).collect();
        let s = Screen::new(&rows, k);
        let (eta, vel) = (values(k, 5), values(k, 6));
        let (e32, v32) = (padded32(&s, &eta), padded32(&s, &vel));
        let n = s.droppers();
        let (mut m, mut mv) = (vec![0.0f32; n], vec![0.0f32; n]);
        dot16_rows2(&s.chi16, s.padded, &e32, &v32, &mut m, &mut mv);
        let (mut pm, mut pv, mut abs) = (vec![0.0f32; n], vec![0.0f32; n], vec![0.0f32; n]);
        dot16_rows_abs_portable(&s.chi16, s.padded, &e32, &mut pm, &mut abs);
        dot16_rows_abs_portable(&s.chi16, s.padded, &v32, &mut pv, &mut abs);
        let (en, vn) = (round_up(crate::catenary::kernels::dot(&eta, &eta).sqrt()), round_up(crate::catenary::kernels::dot(&vel, &vel).sqrt()));
        let (mut c, mut r, mut cv, mut rv) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let (mut pc, mut pr, mut pcv, mut prv) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        s.intervals(&m, en, &mut c, &mut r);
        s.intervals(&mv, vn, &mut cv, &mut rv);
        s.intervals(&pm, en, &mut pc, &mut pr);
        s.intervals(&pv, vn, &mut pcv, &mut prv);
        let mut worst: f64 = 0.0;
        for d in 0..n {
            let row = &rows[d * k..(d + 1) * k];
            let (exact, exact_v) = (crate::catenary::kernels::dot(row, &eta), crate::catenary::kernels::dot(row, &vel));
            let (g, gv) = (s.g64 * s.chi_norm[d] * en, s.g64 * s.chi_norm[d] * vn);
            for (what, x, e, rad) in [("η", c[d], exact, r[d] + g), ("v", cv[d], exact_v, rv[d] + gv), ("portable η", pc[d], exact, pr[d] + g), ("portable v", pcv[d], exact_v, prv[d] + gv)] {
                assert!((x - e).abs() <= rad, "row {d}, {what}: outside its interval");
                worst = worst.max((x - e).abs() / rad);
            }
        }
        assert!(worst > 1e-4, "the error reaches only {worst:e} of the radius");
    }

    #[test]
    fn the_widened_reference_holds_every_later_elongation_and_is_not_vacuous() {
        let k = 993;
        let rows: Vec<f64> = (0..30).flat_map(|d| values(k, 300 + d)).collect();
        let s = Screen::new(&rows, k);
        let norm = |v: &[f64]| round_up(crate::catenary::kernels::dot(v, v).sqrt());
        let eta0 = values(k, 11);
        let vel0 = values(k, 12);
        let e32 = padded32(&s, &eta0);
        let mut reference = ScreenReference::default();
        let (mut c, mut r) = (Vec::new(), Vec::new());
        reference.pass(&s, &eta0, &e32, norm(&eta0), &vel0, &mut c, &mut r);
        let mut widest: f64 = 0.0;
        let mut tightest = f64::INFINITY;
        for step in 1..=20 {
            let dt = 1e-3;
            reference.elapse(dt);
            // a state that moves with the reference's velocity plus a growing miss
            let tau = step as f64 * dt;
            let miss = values(k, 500 + step);
            let eta: Vec<f64> = (0..k).map(|i| eta0[i] + tau * vel0[i] + 1e-3 * tau * miss[i]).collect();
            reference.widen_to(&s, &eta, norm(&eta), &mut c, &mut r);
            for d in 0..s.droppers() {
                let exact = crate::catenary::kernels::dot(&rows[d * k..(d + 1) * k], &eta);
                let g = s.g64 * s.chi_norm[d] * norm(&eta);
                assert!((c[d] - exact).abs() <= r[d] + g, "step {step}, dropper {d}: outside the widened interval");
                let scale = s.chi_norm[d] * norm(&eta);
                widest = widest.max(r[d] / scale);
                tightest = tightest.min(r[d] / scale);
            }
        }
        // the radius stays a small part of ‖χ‖‖η‖: the prediction carries the motion
        assert!(widest < 0.05, "widest radius {widest:e} of ‖χ‖‖η‖");
        assert!(tightest > 0.0);
    }

    #[test]
    fn the_rows_are_scaled_into_the_half_precision_range() {
        let rows = vec![1e-9, -3e-9, 2e-10, 7.0, -65.0, 1e-3];
        let s = Screen::new(&rows, 3);
        for d in 0..2 {
            let max = s.chi16[d * s.padded..(d + 1) * s.padded].iter().map(|&b| f16::from_bits(b).to_f64().abs()).fold(0.0, f64::max);
            assert!((16384.0..32768.0).contains(&max), "row {d}: largest scaled element {max}");
        }
    }
}
