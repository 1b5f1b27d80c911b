//! Reduced-precision screening of the dropper tension check, with a proven error bound.
//!
//! The tension check of dropper d asks whether t₀ − k·m < 0, where m = χ_d·η is its elongation
//! in the kept modes (computed by the f64 [`crate::catenary::modal::kernels::dot`], plus the residual terms of the
//! loads already solved for). Only the decision matters: the value is not used otherwise. So the
//! check can be decided from any interval that is *proven* to contain the f64 value the plain
//! check would compute, and the f64 dot is needed only when the interval straddles the threshold.
//!
//! Here the interval comes from the same dot product with χ_d stored in IEEE half precision
//! (scaled by a power of two per dropper, so that its largest element is near the top of the
//! f16 range) and η in f32, multiplied and summed in f32 — a quarter of the f64 table's memory
//! traffic, which is what this pass costs. The error of m̃ = Σ χ̃ᵢ η̃ᵢ is bounded by a multiple
//! of T = Σ |χ̃ᵢ||η̃ᵢ|, itself bounded by Cauchy–Schwarz band by band (Σ_β ‖χ̃_β‖₂‖η̃_β‖₂, the
//! same bound for each band's own sum) in the pass over all droppers, and computed (S̃) for a
//! dropper whose check that bound cannot decide ([`Screen::refine`]):
//!
//! - storing: χ̃ᵢ = χᵢ(1 + δ), |δ| ≤ u₁₆ = 2⁻¹¹ for a normal f16, or an absolute error ≤ 2⁻²⁵
//!   for a subnormal one; η̃ᵢ = ηᵢ(1 + ε), |ε| ≤ u₃₂ = 2⁻²⁴ (plus 2⁻¹⁵⁰ if it underflows);
//! - summing (Higham, *Accuracy and Stability of Numerical Algorithms*, §3.1, §4.2): a sum
//!   evaluated along a tree in which every term passes through at most h roundings errs by at
//!   most γ_h Σ|terms|, γ_h = h·u/(1 − h·u); each term here passes through one fused
//!   multiply-add per element of its lane and the pairwise reduction of the lanes,
//!   h = K/L + log₂L (K padded modes, L = 16 lanes: the AVX2 and portable kernels; the AVX-512
//!   kernel's 32 lanes make a shallower tree, which the same bound covers; a band's own sum is
//!   one lane's, shallower still); the computed S̃ of non-negative terms is at least (1 − γ_h)
//!   times its exact value;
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
//! Most steps need no pass over all rows either. A pass sums each row with η and with v band by
//! band ([`BANDS`] bands of neighbouring frequencies, one per lane of the sums: the model stores
//! the modes interleaved by band, [`crate::catenary::modal::model::interleaved_by_band`]), and
//! [`ScreenReference`] carries these sums forward: each band of a later state is fitted, by least
//! squares, as C η_r + S v_r of the reference's band (a band turns at nearly one frequency), and
//! the fit's miss is bounded by Cauchy–Schwarz per band. Only the droppers that the widened
//! interval leaves open get their own row ([`Screen::refine`]); when more than a quarter are
//! open, the next pass sets a new reference. In the benchmark a pass comes every seventh or
//! eighth step and the check reads 16 rows per step instead of 90.
use crate::math;
use crate::catenary::modal::kernels::multiversion;
use half::f16;

/// Padding of the rows (two AVX-512 registers of f32).
pub const LANES32: usize = 32;

/// Lanes of partial sums the error bound assumes: the fewest any kernel below uses.
const BOUND_LANES: usize = 16;

/// Bands of the screening reference: element p of a vector over the modes is in band
/// p mod `BANDS` (a lane of the sixteen-lane sums).
pub const BANDS: usize = 16;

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

/// The smallest f32 at least x (x ≥ 0).
fn up32(x: f64) -> f32 {
    let y = x as f32;
    if (y as f64) < x {
        f32::from_bits(y.to_bits() + 1)
    } else {
        y
    }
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
    /// Bound factor of the f64 `dot` (any summation order) against the exact one.
    pub g64: f64,
    /// (u₁₆ + 2u₃₂ + γ_h)(1 + 10⁻⁶)/(1 − γ_h).
    rel: f64,
    /// (u₁₆ + 2u₃₂ + γ_h)(1 + 10⁻⁶)(1 + u₃₂): the factor of ‖χ̃‖‖η‖ in the Cauchy–Schwarz bound.
    rel_cs: f64,
    /// √K, to bound ‖η̃‖₁ by ‖η‖₂.
    sqrt_k: f64,
    /// ‖χ_d‖₂ over each of the [`BANDS`] bands, rounded up (to an f32): band-major,
    /// `droppers()` per band.
    band_norm: Vec<f32>,
    /// ‖χ̃_d‖₂ of the stored (scaled) row over each band, rounded up, band-major.
    stored_band_norm: Vec<f64>,
}

impl Screen {
    /// `rows`: χ_d of every dropper, row-major, `modes` per row.
    pub fn new(rows: &[f64], modes: usize) -> Self {
        let n = if modes == 0 { 0 } else { rows.len() / modes };
        let padded = modes.div_ceil(LANES32).max(1) * LANES32;
        let mut chi16 = vec![0u16; n * padded];
        let mut unscale = vec![1.0; n];
        let mut chi_norm = vec![0.0; n];
        let mut band_norm = vec![0.0f32; n * BANDS];
        let mut stored_band_norm = vec![0.0; n * BANDS];
        for d in 0..n {
            let r = &rows[d * modes..(d + 1) * modes];
            let max = r.iter().fold(0.0f64, |a, &x| a.max(x.abs()));
            // the largest element scaled into [2¹⁴, 2¹⁵): well inside f16's range (≤ 65504)
            let s = if max > 0.0 && max.is_finite() { 14 - math::log2(max).floor() as i32 } else { 0 };
            let scale = 2f64.powi(s);
            unscale[d] = 2f64.powi(-s);
            for (o, &x) in chi16[d * padded..].iter_mut().zip(r) {
                *o = f16::from_f64(x * scale).to_bits();
            }
            chi_norm[d] = round_up(r.iter().map(|x| x * x).sum::<f64>().sqrt());
            let stored: Vec<f64> = chi16[d * padded..(d + 1) * padded].iter().map(|&b| f16::from_bits(b).to_f64()).collect();
            for b in 0..BANDS {
                let band_sq = |v: &[f64]| v.iter().skip(b).step_by(BANDS).map(|x| x * x).sum::<f64>();
                band_norm[b * n + d] = up32(round_up(band_sq(r).sqrt()));
                stored_band_norm[b * n + d] = round_up(band_sq(&stored).sqrt());
            }
        }
        let h = padded / BOUND_LANES + BOUND_LANES.trailing_zeros() as usize;
        let g = gamma(h, U32);
        // U16 + U32 for storing χ (in case the conversion from f64 rounds twice) and U32 for η
        let rel = (U16 + 2.0 * U32 + g) * (1.0 + 1e-6) / (1.0 - g);
        let rel_cs = (U16 + 2.0 * U32 + g) * (1.0 + 1e-6) * (1.0 + U32);
        Screen { padded, chi16, unscale, chi_norm, g64: gamma(modes + 2, U64), rel, rel_cs, sqrt_k: (padded as f64).sqrt(), band_norm, stored_band_norm }
    }

    pub fn droppers(&self) -> usize {
        self.chi_norm.len()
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

/// Every dropper's screened elongation at a reference state (η_r, v_r), band by band, which
/// bounds its elongation at any later state η as well. For any numbers C_β, S_β per band β
/// (x_β: the elements of x in band β),
///
///   χ_d·η = Σ_β (C_β χ_d,β·η_r,β + S_β χ_d,β·v_r,β + χ_d,β·δ_β),   δ_β = η_β − C_β η_r,β − S_β v_r,β,
///
/// exactly; the pass's band sums P_dβ ≈ χ_d,β·η_r,β and Q_dβ ≈ χ_d,β·v_r,β are within
/// E_dβ = rel·‖χ̃_d,β‖‖η_r,β‖ (and F_dβ with v_r) by Cauchy–Schwarz per band, and
/// |χ_d,β·δ_β| ≤ ‖χ_d,β‖‖δ_β‖. So with c = max|C_β| and s = max|S_β|, the interval
///
///   Σ_β (C_β P_dβ + S_β Q_dβ) ± (c Σ_β E_dβ + s Σ_β F_dβ + Σ_β ‖χ_d,β‖‖δ_β‖)
///
/// holds χ_d·η (plus the rounding of forming it, [`ScreenReference::widen_to`]). Any C and S
/// give a valid bound; a good choice gives a tight one. A band holds neighbouring frequencies,
/// so its free motion is close to one rotation in the plane of (η_r,β, v_r,β): C_β and S_β are
/// the least-squares fit of η_β in that plane (for one mode alone, cos ωτ and sin ωτ/ω, less
/// damping), which leaves in δ the forced motion and the spread of the band's frequencies. A
/// stale reference gives only a wide bound, so it is a cache of the step, not part of the state.
#[derive(Clone, Debug, Default)]
pub struct ScreenReference {
    /// η_r and v_r (empty: no reference yet).
    eta: Vec<f64>,
    vel: Vec<f64>,
    /// Per band: η_r,β·η_r,β, η_r,β·v_r,β and v_r,β·v_r,β (the fit's normal equations), the
    /// inverse of their determinant (NaN where the fit is ill-conditioned: then C = 1 and S = τ,
    /// the linear prediction) and the square roots of the first and last.
    gram: [[f64; 3]; BANDS],
    inv_det: [f64; BANDS],
    gram_roots: [[f64; 2]; BANDS],
    /// P_dβ and Q_dβ in the rows' scaled units (P_dβ = p·2^−s_d exactly), band-major
    /// (`droppers()` per band).
    p: Vec<f32>,
    q: Vec<f32>,
    /// Per dropper: Σ_β E_dβ, Σ_β F_dβ (each rounded up), Σ_β |P_dβ| and Σ_β |Q_dβ|.
    err_p: Vec<f64>,
    err_q: Vec<f64>,
    abs_p: Vec<f64>,
    abs_q: Vec<f64>,
    /// Time since the reference, s.
    elapsed_s: f64,
    /// Scratch: v_r in f32.
    vel32: Vec<f32>,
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
    /// screened intervals of χ_d·η go into `center` and `radius` (the band sums added in f64,
    /// the radius Σ_β E_dβ plus their rounding). `eta32`: η in f32, padded.
    pub fn pass(&mut self, screen: &Screen, eta: &[f64], eta32: &[f32], vel: &[f64], center: &mut Vec<f64>, radius: &mut Vec<f64>) {
        let n = screen.droppers();
        self.vel32.resize(screen.padded, 0.0);
        crate::catenary::modal::kernels::to_f32(vel, &mut self.vel32);
        (self.p.resize(n * BANDS, 0.0), self.q.resize(n * BANDS, 0.0));
        dot16_rows2(&screen.chi16, screen.padded, eta32, &self.vel32, &mut self.p, &mut self.q);
        let (ee, _, ev) = lane_dots3(eta, eta, vel);
        let (vv, _, _) = lane_dots3(vel, vel, vel);
        for b in 0..BANDS {
            let (a11, a12, a22) = (ee[b], ev[b], vv[b]);
            self.gram[b] = [a11, a12, a22];
            let det = a11 * a22 - a12 * a12;
            self.inv_det[b] = if det > 1e-10 * a11 * a22 && det.is_finite() { 1.0 / det } else { f64::NAN };
            self.gram_roots[b] = [a11.sqrt(), a22.sqrt()];
        }
        for v in [&mut self.abs_p, &mut self.abs_q, &mut *center] {
            v.resize(n, 0.0);
        }
        band_sums([&self.p, &self.q], &screen.unscale[..n], center, [&mut self.abs_p, &mut self.abs_q]);
        // Σ_β E_dβ and Σ_β F_dβ, with ‖η_r,β‖ and ‖v_r,β‖ rounded up past their sums' rounding
        let errs = |sq: &[f64; BANDS], out: &mut Vec<f64>| {
            let norms = sq.map(|x| round_up(x.sqrt()) + 1e-150);
            let extra: f64 = norms.iter().map(|&x| screen.extra(x)).sum();
            out.clear();
            out.resize(n, 0.0);
            for (b, &x) in norms.iter().enumerate() {
                let r = screen.rel_cs * x;
                for (o, &c) in out.iter_mut().zip(&screen.stored_band_norm[b * n..(b + 1) * n]) {
                    *o += r * c;
                }
            }
            // a few non-negative terms: rounded up past their sums' rounding
            for (o, &u) in out.iter_mut().zip(&screen.unscale) {
                *o = round_up((*o + extra) * u) + 1e-300;
            }
        };
        errs(&ee, &mut self.err_p);
        errs(&vv, &mut self.err_q);
        // this state's own intervals: C = 1 and S = 0, no miss
        radius.resize(n, 0.0);
        for d in 0..n {
            radius[d] = round_up(self.err_p[d] + 1e-14 * self.abs_p[d]) + 1e-300;
        }
        (self.eta.clear(), self.vel.clear());
        self.eta.extend_from_slice(eta);
        self.vel.extend_from_slice(vel);
        self.elapsed_s = 0.0;
    }

    /// The reference carried to the state `eta`, into `center` and `radius`. The misses come
    /// from the normal equations' sums alone (one pass over η, η_r and v_r): with N = ‖η_β‖²,
    /// y₁ = η_β·η_r,β, y₂ = η_β·v_r,β and the reference's Gram sums g,
    ///
    ///   ‖δ_β‖² = N − 2(C y₁ + S y₂) + C² g₁₁ + 2CS g₁₂ + S² g₂₂,
    ///
    /// evaluated in f64 and widened by its rounding and that of the sums: each sum errs by at
    /// most γ_m of the product of its two vectors' norms (m the band's length plus the
    /// additions), so the whole by at most 4γ_{m+8}(√N + |C|√g₁₁ + |S|√g₂₂)². The centres and
    /// radii then come from [`carry`], which bounds its own rounding.
    pub fn widen_to(&mut self, screen: &Screen, eta: &[f64], center: &mut Vec<f64>, radius: &mut Vec<f64>) {
        let tau = self.elapsed_s;
        let (nn, y1, y2) = lane_dots3(eta, &self.eta, &self.vel);
        let g = gamma(eta.len().div_ceil(BANDS) + 8, f64::EPSILON / 2.0);
        let (mut c, mut s, mut dist) = ([1.0; BANDS], [tau; BANDS], [0.0; BANDS]);
        for b in 0..BANDS {
            let ([a11, a12, a22], r) = (self.gram[b], self.inv_det[b]);
            let (cb, sb) = ((y1[b] * a22 - y2[b] * a12) * r, (a11 * y2[b] - a12 * y1[b]) * r);
            let fit = cb.is_finite() && sb.is_finite();
            (c[b], s[b]) = (if fit { cb } else { 1.0 }, if fit { sb } else { tau });
        }
        for b in 0..BANDS {
            let ([a11, a12, a22], [r11, r22], cb, sb) = (self.gram[b], self.gram_roots[b], c[b], s[b]);
            let d2 = (nn[b] - 2.0 * (cb * y1[b] + sb * y2[b])) + (cb * cb * a11 + 2.0 * cb * sb * a12 + sb * sb * a22);
            let scale = nn[b].sqrt() + cb.abs() * r11 + sb.abs() * r22;
            // rounded up past the roundings of the root (a NaN state gives NaN: nothing decided)
            dist[b] = round_up((d2.max(0.0) + 4.0 * g * scale * scale).sqrt()) + 1e-150;
        }
        let cmax = c.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let smax = s.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let n = self.abs_p.len();
        center.resize(n, 0.0);
        radius.resize(n, 0.0);
        carry(&c, &s, &dist, [&self.p, &self.q, &screen.band_norm], &screen.unscale, [&self.err_p, &self.err_q, &self.abs_p, &self.abs_q], [cmax, smax], center, radius);
    }
}

multiversion! {
    /// Per dropper d (`unscale.len()` of them) from the scaled band sums p and q (band-major):
    /// `sum[d]` = 2^−s_d Σ_β p_dβ and `abs` = 2^−s_d Σ_β |p_dβ|, 2^−s_d Σ_β |q_dβ| (in f64).
    fn band_sums(tables: [&[f32]; 2], unscale: &[f64], sum: &mut [f64], abs: [&mut [f64]; 2]) {
        let n = unscale.len();
        let [ap, aq] = abs;
        let (sum, ap, aq) = (&mut sum[..n], &mut ap[..n], &mut aq[..n]);
        for d in 0..n {
            (sum[d], ap[d], aq[d]) = (0.0, 0.0, 0.0);
        }
        for b in 0..BANDS {
            let [p, q] = tables.map(|t| &t[b * n..(b + 1) * n]);
            for d in 0..n {
                let (x, y) = (p[d] as f64, q[d] as f64);
                sum[d] += x;
                ap[d] += x.abs();
                aq[d] += y.abs();
            }
        }
        for d in 0..n {
            let u = unscale[d];
            (sum[d], ap[d], aq[d]) = (sum[d] * u, ap[d] * u, aq[d] * u);
        }
    }
}

multiversion! {
    /// The carried intervals of every dropper (`center.len()` droppers), the sums over the
    /// bands in f32 (in the rows' scaled units): centre 2^−s_d Σ_β (C̃_β p_dβ + S̃_β q_dβ) (C̃, S̃:
    /// C and S in f32) and radius c Σ E + s Σ F + 10⁻⁵(c Σ|P| + s Σ|Q|) + (1 + 10⁻⁵) Σ_β ‖χ_d,β‖ ‖δ_β‖,
    /// rounded up. The 10⁻⁵ terms cover the f32 sums of 2·[`BANDS`] products (two roundings per
    /// term and addition: γ₆₆ ≈ 4·10⁻⁶ of their absolute sum) and the rounding of C and S to f32 (2⁻²⁴ of c Σ|P| + s Σ|Q|).
    /// `tables`: the scaled band sums p and q and the band norms, band-major; `unscale`: 2^−s_d;
    /// `sums`: Σ E, Σ F, Σ|P|, Σ|Q|.
    fn carry(c: &[f64; BANDS], s: &[f64; BANDS], dist: &[f64; BANDS], tables: [&[f32]; 3], unscale: &[f64], sums: [&[f64]; 4], cs_max: [f64; 2], center: &mut [f64], radius: &mut [f64]) {
        let n = center.len();
        let [ep, eq, ap, aq] = sums.map(|x| &x[..n]);
        let [cm, sm] = cs_max;
        let (radius, unscale) = (&mut radius[..n], &unscale[..n]);
        let (c32, s32, e32) = (c.map(|x| x as f32), s.map(|x| x as f32), dist.map(up32));
        let mut m = [0.0f32; 128];
        let mut r = [0.0f32; 128];
        for start in (0..n).step_by(128) {
            let w = (n - start).min(128);
            let (m, r) = (&mut m[..w], &mut r[..w]);
            m.iter_mut().for_each(|x| *x = 0.0);
            r.iter_mut().for_each(|x| *x = 0.0);
            for b in 0..BANDS {
                let [p, q, bn] = tables.map(|t| &t[b * n + start..b * n + start + w]);
                let (cb, sb, e) = (c32[b], s32[b], e32[b]);
                for d in 0..w {
                    m[d] += cb * p[d] + sb * q[d];
                    r[d] += bn[d] * e;
                }
            }
            for j in 0..w {
                let d = start + j;
                center[d] = m[j] as f64 * unscale[d];
                let own = cm * ep[d] + sm * eq[d] + 1e-5 * (cm * ap[d] + sm * aq[d]);
                radius[d] = round_up(own + (1.0 + 1e-5) * r[j] as f64) + 1e-300;
            }
        }
    }
}

/// Per band β: (a_β·a_β, a_β·b_β, a_β·v_β), in f64 (element i in band i mod [`BANDS`]):
/// sixteen lanes of fused multiply-adds, one band each.
fn lane_dots3(a: &[f64], b: &[f64], v: &[f64]) -> ([f64; BANDS], [f64; BANDS], [f64; BANDS]) {
    let n = a.len().min(b.len()).min(v.len());
    let full = n / BANDS * BANDS;
    let (mut aa, mut ab, mut av) = lane_dots3_chunks(&a[..full], &b[..full], &v[..full]);
    for i in full..n {
        let l = i - full;
        aa[l] = a[i].mul_add(a[i], aa[l]);
        ab[l] = a[i].mul_add(b[i], ab[l]);
        av[l] = a[i].mul_add(v[i], av[l]);
    }
    (aa, ab, av)
}

/// [`lane_dots3`] over whole chunks of [`BANDS`] (`a.len()` elements, a multiple of it).
fn lane_dots3_chunks(a: &[f64], b: &[f64], v: &[f64]) -> ([f64; BANDS], [f64; BANDS], [f64; BANDS]) {
    #[cfg(target_arch = "x86_64")]
    {
        if crate::catenary::modal::simd::level() >= crate::catenary::modal::simd::Level::Avx512 {
            // SAFETY: the CPU supports AVX-512F (checked just above); the slices hold a.len() elements.
            return unsafe { x86::lane_dots3_avx512(a.as_ptr(), b.as_ptr(), v.as_ptr(), a.len()) };
        }
        if crate::catenary::modal::simd::level() >= crate::catenary::modal::simd::Level::Avx2 {
            // SAFETY: as above, with AVX2 and FMA.
            return unsafe { x86::lane_dots3_avx2(a.as_ptr(), b.as_ptr(), v.as_ptr(), a.len()) };
        }
    }
    let (mut aa, mut ab, mut av) = ([0.0f64; BANDS], [0.0f64; BANDS], [0.0f64; BANDS]);
    for ((x, y), w) in a.chunks_exact(BANDS).zip(b.chunks_exact(BANDS)).zip(v.chunks_exact(BANDS)) {
        for l in 0..BANDS {
            aa[l] = x[l].mul_add(x[l], aa[l]);
            ab[l] = x[l].mul_add(y[l], ab[l]);
            av[l] = x[l].mul_add(w[l], av[l]);
        }
    }
    (aa, ab, av)
}

/// Fills `m` and `mw` (band-major: `m[β·rows + r]`) two rows at a time from `pair(r, second)`,
/// a two-row kernel's band sums of rows r and r + `second` with the two vectors (`second` 1, or
/// 0 for an odd last row, which it then reads twice): [row r·v, row r·w, row r+1·v, row r+1·w].
#[cfg(target_arch = "x86_64")]
fn in_pairs(m: &mut [f32], mw: &mut [f32], pair: impl Fn(usize, usize) -> [[f32; BANDS]; 4]) {
    let rows = m.len() / BANDS;
    let mut r = 0;
    while r < rows {
        let two = r + 2 <= rows;
        let [a, aw, b, bw] = pair(r, usize::from(two));
        for l in 0..BANDS {
            (m[l * rows + r], mw[l * rows + r]) = (a[l], aw[l]);
            if two {
                (m[l * rows + r + 1], mw[l * rows + r + 1]) = (b[l], bw[l]);
            }
        }
        r += 2;
    }
}

/// `m[β·rows + r]` = Σ χ̃ ṽ over the elements of row r of `rows` in band β (f16 bits, `n` per
/// row, a multiple of [`LANES32`]; band-major, `rows` = `m.len()`/[`BANDS`]), and `mw` the same
/// with w̃: both vectors at once (each row
/// converted once), in f32 with fused multiply-adds, one band per lane (the AVX-512 kernel adds
/// its two accumulators of sixteen lanes at the end).
pub fn dot16_rows2(rows: &[u16], n: usize, v: &[f32], w: &[f32], m: &mut [f32], mw: &mut [f32]) {
    let nr = m.len() / BANDS;
    assert!(n % LANES32 == 0 && v.len() >= n && w.len() >= n && m.len() % BANDS == 0 && rows.len() >= nr * n && mw.len() == m.len());
    #[cfg(target_arch = "x86_64")]
    {
        if crate::catenary::modal::simd::level() >= crate::catenary::modal::simd::Level::Avx512 {
            // SAFETY: the CPU supports AVX-512F (checked just above); the asserted lengths keep
            // every load within the slices, and `in_pairs` passes rows that lie within `rows`.
            in_pairs(m, mw, |r, second| unsafe { x86::rows2x2_avx512(rows.as_ptr().add(r * n), second * n, v.as_ptr(), w.as_ptr(), n) });
            return;
        }
        if crate::catenary::modal::simd::level() >= crate::catenary::modal::simd::Level::Avx2 {
            // SAFETY: as above, with AVX2, FMA and F16C.
            in_pairs(m, mw, |r, second| unsafe { x86::rows2x2_avx2(rows.as_ptr().add(r * n), second * n, v.as_ptr(), w.as_ptr(), n) });
            return;
        }
    }
    rows_bands_portable(rows, n, v, m);
    rows_bands_portable(rows, n, w, mw);
}

/// One vector of [`dot16_rows2`] in plain Rust.
pub fn rows_bands_portable(rows: &[u16], n: usize, v: &[f32], m: &mut [f32]) {
    let nr = m.len() / BANDS;
    for r in 0..nr {
        let mut acc = [0.0f32; BANDS];
        for (x, y) in rows[r * n..(r + 1) * n].chunks_exact(BANDS).zip(v[..n].chunks_exact(BANDS)) {
            for l in 0..BANDS {
                acc[l] = f16::from_bits(x[l]).to_f32().mul_add(y[l], acc[l]);
            }
        }
        for l in 0..BANDS {
            m[l * nr + r] = acc[l];
        }
    }
}

/// `m[r] = Σ χ̃ η̃` over row r and `s[r] = Σ |χ̃||η̃|` as well (the rows and lanes of
/// [`dot16_rows2`]).
pub fn dot16_rows_abs(rows: &[u16], n: usize, v: &[f32], m: &mut [f32], s: &mut [f32]) {
    assert!(n % LANES32 == 0 && v.len() >= n && rows.len() >= m.len() * n && s.len() == m.len());
    #[cfg(target_arch = "x86_64")]
    {
        if crate::catenary::modal::simd::level() >= crate::catenary::modal::simd::Level::Avx512 {
            // SAFETY: the CPU supports AVX-512F (checked just above); the asserted lengths keep
            // every load within the slices.
            for r in 0..m.len() {
                (m[r], s[r]) = unsafe { x86::row_abs_avx512(rows.as_ptr().add(r * n), v.as_ptr(), n) };
            }
            return;
        }
        if crate::catenary::modal::simd::level() >= crate::catenary::modal::simd::Level::Avx2 {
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
    use super::BANDS;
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

    /// Two rows (at p and p + `second`; `second` = 0 reads one row twice) with two vectors, the
    /// band sums of χ̃ṽ and χ̃w̃ per row (two accumulators of sixteen lanes each, added at the
    /// end: lane l holds band l): the two f32 vectors are loaded once for both rows (the loads,
    /// not the multiply-adds, bound a row's time).
    #[target_feature(enable = "avx512f")]
    pub unsafe fn rows2x2_avx512(p: *const u16, second: usize, vp: *const f32, wp: *const f32, n: usize) -> [[f32; BANDS]; 4] {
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
        let mut out = [[0.0f32; BANDS]; 4];
        for (o, x) in out.iter_mut().zip([_mm512_add_ps(a0, b0), _mm512_add_ps(c0, d0), _mm512_add_ps(a1, b1), _mm512_add_ps(c1, d1)]) {
            _mm512_storeu_ps(o.as_mut_ptr(), x);
        }
        out
    }

    /// Two rows (at p and p + `second`; `second` = 0 reads one row twice) with two vectors, the
    /// band sums of χ̃ṽ and χ̃w̃ per row: two accumulators of eight lanes each, bands 0–7 and
    /// 8–15.
    #[target_feature(enable = "avx2,fma,f16c")]
    pub unsafe fn rows2x2_avx2(p: *const u16, second: usize, vp: *const f32, wp: *const f32, n: usize) -> [[f32; BANDS]; 4] {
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
        let mut out = [[0.0f32; BANDS]; 4];
        for (o, (lo, hi)) in out.iter_mut().zip([(a0, b0), (c0, d0), (a1, b1), (c1, d1)]) {
            _mm256_storeu_ps(o.as_mut_ptr(), lo);
            _mm256_storeu_ps(o.as_mut_ptr().add(8), hi);
        }
        out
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

    /// [`super::lane_dots3_chunks`]: two vectors of eight lanes per sum.
    #[target_feature(enable = "avx512f")]
    pub unsafe fn lane_dots3_avx512(a: *const f64, b: *const f64, v: *const f64, n: usize) -> ([f64; BANDS], [f64; BANDS], [f64; BANDS]) {
        let z = _mm512_setzero_pd();
        let (mut aa, mut ab, mut av) = ([z; 2], [z; 2], [z; 2]);
        let mut i = 0;
        while i < n {
            for h in 0..2 {
                let x = _mm512_loadu_pd(a.add(i + 8 * h));
                aa[h] = _mm512_fmadd_pd(x, x, aa[h]);
                ab[h] = _mm512_fmadd_pd(x, _mm512_loadu_pd(b.add(i + 8 * h)), ab[h]);
                av[h] = _mm512_fmadd_pd(x, _mm512_loadu_pd(v.add(i + 8 * h)), av[h]);
            }
            i += BANDS;
        }
        let mut out = [[0.0; BANDS]; 3];
        for (o, acc) in out.iter_mut().zip([aa, ab, av]) {
            for h in 0..2 {
                _mm512_storeu_pd(o.as_mut_ptr().add(8 * h), acc[h]);
            }
        }
        (out[0], out[1], out[2])
    }

    /// [`super::lane_dots3_chunks`]: four vectors of four lanes per sum.
    #[target_feature(enable = "avx2,fma")]
    pub unsafe fn lane_dots3_avx2(a: *const f64, b: *const f64, v: *const f64, n: usize) -> ([f64; BANDS], [f64; BANDS], [f64; BANDS]) {
        let z = _mm256_setzero_pd();
        let (mut aa, mut ab, mut av) = ([z; 4], [z; 4], [z; 4]);
        let mut i = 0;
        while i < n {
            for h in 0..4 {
                let x = _mm256_loadu_pd(a.add(i + 4 * h));
                aa[h] = _mm256_fmadd_pd(x, x, aa[h]);
                ab[h] = _mm256_fmadd_pd(x, _mm256_loadu_pd(b.add(i + 4 * h)), ab[h]);
                av[h] = _mm256_fmadd_pd(x, _mm256_loadu_pd(v.add(i + 4 * h)), av[h]);
            }
            i += BANDS;
        }
        let mut out = [[0.0; BANDS]; 3];
        for (o, acc) in out.iter_mut().zip([aa, ab, av]) {
            for h in 0..4 {
                _mm256_storeu_pd(o.as_mut_ptr().add(4 * h), acc[h]);
            }
        }
        (out[0], out[1], out[2])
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
    use crate::catenary::modal::kernels::dot;

    /// `v` in f32, padded to the screen's row length (as the free step writes η).
    fn padded32(s: &Screen, v: &[f64]) -> Vec<f32> {
        let mut out = vec![0.0f32; s.padded];
        crate::catenary::modal::kernels::to_f32(v, &mut out);
        out
    }

    /// A small deterministic generator (xorshift), values of all signs over many magnitudes.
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

    fn norm(v: &[f64]) -> f64 {
        round_up(dot(v, v).sqrt())
    }

    /// Row d's elements in band b, dotted with x's, in f64.
    fn band_dot(row: &[f64], x: &[f64], b: usize) -> f64 {
        row.iter().zip(x).skip(b).step_by(BANDS).map(|(a, c)| a * c).sum()
    }

    #[test]
    fn the_bands_interleave_neighbouring_frequencies() {
        for k in [1, 5, 16, 17, 993, 1024] {
            let order = crate::catenary::modal::model::interleaved_by_band(k);
            let mut seen = order.clone();
            seen.sort_unstable();
            assert_eq!(seen, (0..k).collect::<Vec<_>>(), "a permutation of {k}");
            // each band a run of consecutive modes, the bands in order, their sizes within one
            let runs: Vec<Vec<usize>> = (0..BANDS).map(|b| order.iter().copied().skip(b).step_by(BANDS).collect()).collect();
            for (b, r) in runs.iter().enumerate() {
                assert!(r.windows(2).all(|w| w[1] == w[0] + 1), "k {k}, band {b}: {r:?}");
                if b > 0 && !r.is_empty() {
                    assert_eq!(r[0], runs[b - 1].last().unwrap() + 1, "k {k}, band {b}");
                }
            }
            let sizes: Vec<usize> = runs.iter().map(Vec::len).collect();
            assert!(sizes.iter().max().unwrap() - sizes.iter().min().unwrap() <= 1, "{sizes:?}");
        }
    }

    #[test]
    fn every_kernels_band_sums_lie_within_their_bound_and_the_pass_holds_the_f64_dot() {
        let k = 993;
        let rows: Vec<f64> = (0..21).flat_map(|d| values(k, 7 + d)).collect();
        let s = Screen::new(&rows, k);
        let n = s.droppers();
        let mut worst: f64 = 0.0;
        for trial in 0..20 {
            let (eta, vel) = (values(k, 1000 + trial), values(k, 2000 + trial));
            let (e32, v32) = (padded32(&s, &eta), padded32(&s, &vel));
            let (mut m, mut mv) = (vec![0.0f32; n * BANDS], vec![0.0f32; n * BANDS]);
            dot16_rows2(&s.chi16, s.padded, &e32, &v32, &mut m, &mut mv);
            let (mut pm, mut pv) = (vec![0.0f32; n * BANDS], vec![0.0f32; n * BANDS]);
            rows_bands_portable(&s.chi16, s.padded, &e32, &mut pm);
            rows_bands_portable(&s.chi16, s.padded, &v32, &mut pv);
            for (x, sums) in [(&eta, [&m, &pm]), (&vel, [&mv, &pv])] {
                for b in 0..BANDS {
                    let xb: Vec<f64> = x.iter().copied().skip(b).step_by(BANDS).collect();
                    let xn = norm(&xb);
                    for d in 0..n {
                        let exact = band_dot(&rows[d * k..(d + 1) * k], x, b);
                        let bound = (s.rel_cs * s.stored_band_norm[b * n + d] * xn + s.extra(xn)) * s.unscale[d] + 1e-300;
                        for t in sums {
                            let err = (t[b * n + d] as f64 * s.unscale[d] - exact).abs();
                            assert!(err <= bound, "dropper {d}, band {b}: error {err:e} above {bound:e}");
                            worst = worst.max(err / bound);
                        }
                    }
                }
            }
            // the pass's own intervals hold the plain check's f64 dot, and so does the refinement
            let mut r = ScreenReference::default();
            let (mut c, mut rad) = (Vec::new(), Vec::new());
            r.pass(&s, &eta, &e32, &vel, &mut c, &mut rad);
            for d in 0..n {
                let f64_dot = dot(&rows[d * k..(d + 1) * k], &eta);
                let g = s.g64 * s.chi_norm[d] * norm(&eta);
                assert!((c[d] - f64_dot).abs() <= rad[d] + g, "pass, dropper {d}");
                let (c3, r3) = s.refine(d, &e32, norm(&eta));
                assert!((c3 - f64_dot).abs() <= r3 + g, "refined, dropper {d}");
            }
        }
        // and the bound is not vacuous: the error reaches a visible part of it
        assert!(worst > 1e-3, "worst error is only {worst:e} of the bound");
    }

    /// Modes with frequencies ascending in the natural order, stored interleaved by band as the
    /// model stores them: (ω, ζ) per stored position.
    fn spectrum(k: usize) -> Vec<(f64, f64)> {
        let order = crate::catenary::modal::model::interleaved_by_band(k);
        order.iter().map(|&i| (3.0 + 380.0 * i as f64 / k as f64, 0.01)).collect()
    }

    /// The free motion of (η, v) over τ for each mode, exactly.
    fn rotate(modes: &[(f64, f64)], eta: &[f64], vel: &[f64], tau: f64) -> Vec<f64> {
        modes
            .iter()
            .zip(eta.iter().zip(vel))
            .map(|(&(w, z), (&x, &v))| {
                let wd = w * (1.0 - z * z).sqrt();
                let e = (-z * w * tau).exp();
                e * (x * ((wd * tau).cos() + z * w / wd * (wd * tau).sin()) + v * (wd * tau).sin() / wd)
            })
            .collect()
    }

    #[test]
    fn the_carried_reference_holds_every_later_elongation_and_follows_the_free_motion() {
        let k = 993;
        let rows: Vec<f64> = (0..30).flat_map(|d| values(k, 300 + d)).collect();
        let s = Screen::new(&rows, k);
        let modes = spectrum(k);
        // a state of some size in every mode
        let eta0: Vec<f64> = values(k, 11).iter().map(|x| 1e-3 * x.signum() * (1.0 + x.abs().min(1.0))).collect();
        let vel0: Vec<f64> = values(k, 12).iter().zip(&modes).map(|(x, m)| 1e-3 * m.0 * x.signum()).collect();
        let e32 = padded32(&s, &eta0);
        let mut reference = ScreenReference::default();
        let (mut c, mut r) = (Vec::new(), Vec::new());
        reference.pass(&s, &eta0, &e32, &vel0, &mut c, &mut r);
        let (mut widest, mut widest_linear): (f64, f64) = (0.0, 0.0);
        for step in 1..=20 {
            let dt = 1e-3;
            reference.elapse(dt);
            let tau = step as f64 * dt;
            // the free motion plus a forced part
            let forced = values(k, 500 + step);
            let eta: Vec<f64> = rotate(&modes, &eta0, &vel0, tau).iter().zip(&forced).map(|(x, f)| x + 1e-6 * f).collect();
            reference.widen_to(&s, &eta, &mut c, &mut r);
            // the linear prediction η_r + τ v_r's miss, for comparison
            let linear: Vec<f64> = (0..k).map(|i| eta[i] - eta0[i] - tau * vel0[i]).collect();
            for d in 0..s.droppers() {
                let row = &rows[d * k..(d + 1) * k];
                let exact = dot(row, &eta);
                let g = s.g64 * s.chi_norm[d] * norm(&eta);
                assert!((c[d] - exact).abs() <= r[d] + g, "step {step}, dropper {d}: outside the carried interval");
                let scale = s.chi_norm[d] * norm(&eta);
                widest = widest.max(r[d] / scale);
                let lin: f64 = (0..BANDS).map(|b| s.band_norm[b * s.droppers() + d] as f64 * norm(&linear.iter().copied().skip(b).step_by(BANDS).collect::<Vec<_>>())).sum();
                widest_linear = widest_linear.max(lin / scale);
            }
        }
        // the fit carries the rotation (over 20 ms, a band's spread of frequencies turns by up
        // to a quarter radian): its radius stays a part of ‖χ‖‖η‖, a small fraction of what the
        // linear prediction's miss alone would give (here 0.13 against 4.0)
        assert!(widest < 0.2, "widest radius {widest:e} of ‖χ‖‖η‖");
        assert!(widest < 0.1 * widest_linear, "fit {widest:e} against the linear prediction's {widest_linear:e}");
    }

    #[test]
    fn a_state_that_is_not_finite_decides_nothing() {
        let k = 100;
        let rows: Vec<f64> = (0..4).flat_map(|d| values(k, 40 + d)).collect();
        let s = Screen::new(&rows, k);
        let (eta, vel) = (values(k, 1), values(k, 2));
        let mut reference = ScreenReference::default();
        let (mut c, mut r) = (Vec::new(), Vec::new());
        reference.pass(&s, &eta, &padded32(&s, &eta), &vel, &mut c, &mut r);
        reference.elapse(1e-3);
        let mut bad = eta.clone();
        bad[7] = f64::NAN;
        reference.widen_to(&s, &bad, &mut c, &mut r);
        assert!(r.iter().zip(&c).all(|(r, c)| !(r.is_finite() && c.is_finite())), "{r:?}");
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

    #[test]
    fn f32_norms_round_up() {
        for x in [0.0, 1.0, 0.1, 1e-30, 3.0e38, 1.0 + 1e-12] {
            let y = up32(x);
            assert!(y as f64 >= x && (y as f64) <= x * (1.0 + 2.0 * 2f64.powi(-24)) + 1e-45, "{x} → {y}");
        }
    }
}
