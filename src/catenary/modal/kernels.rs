//! The loops over the modes that every step runs, each compiled three times — for any x86-64,
//! with AVX2 and with AVX-512F (chosen at run time) — and portable elsewhere. The hottest
//! ([`dot`], [`contact_unknown`], [`free_step`], [`commit`], [`miss2`]) are written out with
//! AVX2 intrinsics instead, taken by every CPU that has AVX2: the compiler's versions of their
//! sixteen-lane loops spilled accumulators to the stack or used half-width vectors (at AVX-512
//! too). [`contact_unknown`] has an AVX-512 kernel besides, in one pass where the AVX2 one needs
//! three (its four sums fit in 32 registers). They do the portable loop's operations lane for
//! lane, so the bits stay the same.
//!
//! Every kernel does the same IEEE operations in the same order in every build (Rust never
//! contracts a multiply and an add into an FMA, and the vector lanes of a loop without a
//! reduction are independent elements), so the choice changes the speed, never a bit.
//! [`dot`] is the reduction that defines the bits of every modal projection: sixteen interleaved
//! partial sums added pairwise in a fixed order and the tail last, whatever the instruction set.

/// `$name(args)` runs `$body` compiled for AVX-512F or AVX2 when the CPU has it, else for the
/// baseline (the widest first).
macro_rules! multiversion {
    ($(#[$m:meta])* $vis:vis fn $name:ident($($arg:ident : $ty:ty),* $(,)?) $(-> $ret:ty)? $body:block) => {
        $(#[$m])*
        #[inline]
        $vis fn $name($($arg: $ty),*) $(-> $ret)? {
            #[inline(always)]
            fn body($($arg: $ty),*) $(-> $ret)? $body
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx512f")]
                unsafe fn avx512($($arg: $ty),*) $(-> $ret)? {
                    body($($arg),*)
                }
                #[target_feature(enable = "avx2")]
                unsafe fn avx2($($arg: $ty),*) $(-> $ret)? {
                    body($($arg),*)
                }
                if crate::catenary::modal::simd::level() >= crate::catenary::modal::simd::Level::Avx512 {
                    // SAFETY: the CPU supports AVX-512F, checked just above.
                    return unsafe { avx512($($arg),*) };
                }
                if crate::catenary::modal::simd::level() >= crate::catenary::modal::simd::Level::Avx2 {
                    // SAFETY: the CPU supports AVX2, checked just above.
                    return unsafe { avx2($($arg),*) };
                }
            }
            body($($arg),*)
        }
    };
}
pub(crate) use multiversion;

/// Lanes of partial sums of [`dot`]: four AVX2 vectors in flight, enough to hide the adder's latency.
pub const LANES: usize = 16;

/// Dot product with sixteen interleaved partial sums, added in a fixed order: vectorizes, and
/// gives the same bits on every run and every x86-64 CPU (with AVX2, AVX-512 CPUs included,
/// written out in registers: the compiler's versions of the portable loop used half-width
/// vectors).
#[inline]
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    #[cfg(target_arch = "x86_64")]
    {
        if crate::catenary::modal::simd::level() >= crate::catenary::modal::simd::Level::Avx2 {
            let n = a.len().min(b.len());
            let full = n / LANES * LANES;
            let tail: f64 = a[full..n].iter().zip(&b[full..n]).map(|(x, y)| x * y).sum();
            // SAFETY: the CPU supports AVX2 (checked just above); both slices hold `full` elements.
            return unsafe { x86::dot_lanes_avx2(&a[..full], &b[..full]) } + tail;
        }
    }
    dot_portable(a, b)
}

#[inline(always)]
pub(crate) fn dot_portable(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0f64; LANES];
    let (ca, cb) = (a.chunks_exact(LANES), b.chunks_exact(LANES));
    let tail: f64 = ca.remainder().iter().zip(cb.remainder()).map(|(x, y)| x * y).sum();
    for (x, y) in ca.zip(cb) {
        for l in 0..LANES {
            acc[l] += x[l] * y[l];
        }
    }
    reduce(acc) + tail
}

/// ‖a − b‖₂², with sixteen interleaved partial sums (a bound's input: its rounding, like any
/// order's, is within γ_{n+1} of the exact value): [`miss2`] with τ = 0, so AVX2 in registers
/// (a non-finite element in either makes it infinite or NaN, which a bound rejects).
#[inline]
pub fn dist2(a: &[f64], b: &[f64]) -> f64 {
    miss2(a, b, 0.0, a)
}

/// ‖a − b − τv‖₂², each element formed as (a − b) − τv, with sixteen interleaved partial sums
/// (a bound's input, like [`dist2`]); AVX2 written out in registers as [`dot`] is.
#[inline]
pub fn miss2(a: &[f64], b: &[f64], tau: f64, v: &[f64]) -> f64 {
    let n = a.len().min(b.len()).min(v.len());
    #[cfg(target_arch = "x86_64")]
    {
        if crate::catenary::modal::simd::level() >= crate::catenary::modal::simd::Level::Avx2 {
            let full = n / LANES * LANES;
            // SAFETY: the CPU supports AVX2 (checked just above); the slices hold `full` elements.
            let lanes = unsafe { x86::miss_lanes_avx2(&a[..full], &b[..full], tau, &v[..full]) };
            return lanes + miss_tail(a, b, tau, v, full, n);
        }
    }
    miss2_portable(a, b, tau, v)
}

/// [`miss2`] without AVX2.
fn miss2_portable(a: &[f64], b: &[f64], tau: f64, v: &[f64]) -> f64 {
    let n = a.len().min(b.len()).min(v.len());
    let (a, b, v) = (&a[..n], &b[..n], &v[..n]);
    let mut acc = [0.0f64; LANES];
    let full = n / LANES * LANES;
    let mut i = 0;
    while i < full {
        let (x, y, w) = (at(a, i), at(b, i), at(v, i));
        for l in 0..LANES {
            let d = (x[l] - y[l]) - tau * w[l];
            acc[l] += d * d;
        }
        i += LANES;
    }
    reduce(acc) + miss_tail(a, b, tau, v, full, n)
}

/// The squares of [`miss2`] past its whole chunks (`full..n`), summed in order.
#[inline(always)]
fn miss_tail(a: &[f64], b: &[f64], tau: f64, v: &[f64], full: usize, n: usize) -> f64 {
    (full..n)
        .map(|i| {
            let d = (a[i] - b[i]) - tau * v[i];
            d * d
        })
        .sum()
}

/// The lanes of [`dot`], pairwise in its fixed order.
#[inline(always)]
fn reduce(mut acc: [f64; LANES]) -> f64 {
    let mut w = LANES;
    while w > 1 {
        w /= 2;
        for l in 0..w {
            acc[l] += acc[l + w];
        }
    }
    acc[0]
}

/// `out[r] = dot(rows[r], v)` for every row of the row-major `rows` (`k` per row).
pub fn dot_rows(rows: &[f64], k: usize, v: &[f64], out: &mut [f64]) {
    for (r, o) in out.iter_mut().enumerate() {
        *o = dot(&rows[r * k..(r + 1) * k], &v[..k]);
    }
}

multiversion! {
    /// y += a·x.
    pub fn axpy(a: f64, x: &[f64], y: &mut [f64]) {
        for (yi, xi) in y.iter_mut().zip(x) {
            *yi += a * xi;
        }
    }
}

multiversion! {
    /// out = a ∘ b (element by element).
    pub fn mul_into(a: &[f64], b: &[f64], out: &mut [f64]) {
        for ((o, x), y) in out.iter_mut().zip(a).zip(b) {
            *o = x * y;
        }
    }
}

multiversion! {
    /// y += (u·r) ∘ c, element by element: y_q ← y_q + (u r_q) c_q.
    pub fn add_scaled_product(u: f64, r: &[f64], c: &[f64], y: &mut [f64]) {
        for ((yq, rq), cq) in y.iter_mut().zip(r).zip(c) {
            *yq += u * rq * cq;
        }
    }
}

multiversion! {
    /// out = w₀ r₀ + w₁ r₁ + w₂ r₂ + w₃ r₃ (left to right), element by element.
    pub fn interpolate4(w: [f64; 4], r0: &[f64], r1: &[f64], r2: &[f64], r3: &[f64], out: &mut [f64]) {
        let n = out.len();
        let (r0, r1, r2, r3) = (&r0[..n], &r1[..n], &r2[..n], &r3[..n]);
        for i in 0..n {
            out[i] = w[0] * r0[i] + w[1] * r1[i] + w[2] * r2[i] + w[3] * r3[i];
        }
    }
}

/// The LANES elements of `x` from i, as an array (no bounds checks in the loops over it).
#[inline(always)]
fn at(x: &[f64], i: usize) -> &[f64; LANES] {
    x[i..i + LANES].try_into().expect("LANES elements")
}

#[inline(always)]
fn at_mut(x: &mut [f64], i: usize) -> &mut [f64; LANES] {
    (&mut x[i..i + LANES]).try_into().expect("LANES elements")
}

/// Σ_t c_t x_t[i], accumulated from 0 in the order of `terms`: what repeated [`axpy`] into a
/// zeroed vector leaves at i.
#[inline(always)]
fn accumulate<const W: usize>(terms: &[(f64, &[f64])], i: usize) -> [f64; W] {
    let mut s = [0.0f64; W];
    for (c, x) in terms {
        let x: &[f64; W] = x[i..i + W].try_into().expect("W elements");
        for l in 0..W {
            s[l] += c * x[l];
        }
    }
    s
}

/// One free modal step: ef = e₀η + e₁η̇ + (e_s + e_e)·held + e_s·start, vf likewise, where
/// start = Σ c_t x_t (the unknown loads' values at the start of the step, accumulated in the
/// order of `terms`) — the same operations as forming both vectors first. Without a held load
/// (None) its term is left out: adding (e_s + e_e)·0 = ±0 changes no element but the sign of
/// an exact zero. Also ef in f32 into `ef32` (zero beyond ef) and dot(ef, ef) (as [`dot`]
/// computes it). With AVX2 (AVX-512 CPUs included) the same operations are written out in
/// registers: the compiler's versions of the portable loop spilled or used half-width vectors.
#[allow(clippy::too_many_arguments)]
pub fn free_step(e: [&[f64]; 4], v: [&[f64]; 4], eta: &[f64], vel: &[f64], held: Option<&[f64]>, terms: &[(f64, &[f64])], ef: &mut [f64], vf: &mut [f64], ef32: &mut [f32]) -> f64 {
    let n = ef.len();
    assert!(e.iter().chain(&v).all(|x| x.len() >= n) && eta.len() >= n && vel.len() >= n && vf.len() >= n && held.is_none_or(|h| h.len() >= n) && terms.iter().all(|(_, x)| x.len() >= n));
    #[cfg(target_arch = "x86_64")]
    {
        if crate::catenary::modal::simd::level() >= crate::catenary::modal::simd::Level::Avx2 && ef32.len() >= n {
            let full = n / LANES * LANES;
            // SAFETY: the CPU supports AVX2 (checked just above); the asserted lengths keep every
            // load and store within the slices.
            let acc = unsafe {
                match held {
                    Some(h) => x86::free_lanes_avx2::<true>(e, v, eta, vel, h, terms, &mut ef[..full], vf, ef32),
                    None => x86::free_lanes_avx2::<false>(e, v, eta, vel, &[], terms, &mut ef[..full], vf, ef32),
                }
            };
            return acc + free_tail(e, v, eta, vel, held, terms, full, ef, vf, ef32);
        }
    }
    free_portable(e, v, eta, vel, held, terms, ef, vf, ef32)
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn free_portable(e: [&[f64]; 4], v: [&[f64]; 4], eta: &[f64], vel: &[f64], held: Option<&[f64]>, terms: &[(f64, &[f64])], ef: &mut [f64], vf: &mut [f64], ef32: &mut [f32]) -> f64 {
    match held {
        Some(h) => free_lanes::<true>(e, v, eta, vel, h, terms, ef, vf, ef32),
        None => free_lanes::<false>(e, v, eta, vel, &[], terms, ef, vf, ef32),
    }
}

/// The elements of [`free_step`] past its whole chunks of [`LANES`] (from `full`), and ef from
/// `full` on in f32: returns the sum of their squares (added after the lanes').
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn free_tail(e: [&[f64]; 4], v: [&[f64]; 4], eta: &[f64], vel: &[f64], held: Option<&[f64]>, terms: &[(f64, &[f64])], full: usize, ef: &mut [f64], vf: &mut [f64], ef32: &mut [f32]) -> f64 {
    let n = ef.len();
    let (e0, e1, es, ee) = (e[0], e[1], e[2], e[3]);
    let (v0, v1, vs, ve) = (v[0], v[1], v[2], v[3]);
    let mut tail = [0.0f64; LANES];
    for i in full..n {
        let st = terms.iter().fold(0.0, |s, (c, x)| s + c * x[i]);
        match held {
            Some(h) => {
                ef[i] = e0[i] * eta[i] + e1[i] * vel[i] + (es[i] + ee[i]) * h[i] + es[i] * st;
                vf[i] = v0[i] * eta[i] + v1[i] * vel[i] + (vs[i] + ve[i]) * h[i] + vs[i] * st;
            }
            None => {
                ef[i] = e0[i] * eta[i] + e1[i] * vel[i] + es[i] * st;
                vf[i] = v0[i] * eta[i] + v1[i] * vel[i] + vs[i] * st;
            }
        }
        tail[i - full] = ef[i];
    }
    let tail: f64 = tail[..n - full].iter().map(|x| x * x).sum();
    for (o, &x) in ef32.iter_mut().zip(ef.iter()).skip(full) {
        *o = x as f32;
    }
    ef32.iter_mut().skip(n).for_each(|o| *o = 0.0);
    tail
}

/// [`free_step`] with (`HELD`) or without the held load's term, portable.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn free_lanes<const HELD: bool>(e: [&[f64]; 4], v: [&[f64]; 4], eta: &[f64], vel: &[f64], held: &[f64], terms: &[(f64, &[f64])], ef: &mut [f64], vf: &mut [f64], ef32: &mut [f32]) -> f64 {
    let n = ef.len();
    let (e0, e1, es, ee) = (&e[0][..n], &e[1][..n], &e[2][..n], &e[3][..n]);
    let (v0, v1, vs, ve) = (&v[0][..n], &v[1][..n], &v[2][..n], &v[3][..n]);
    let (eta_n, vel_n, vf_n) = (&eta[..n], &vel[..n], &mut vf[..n]);
    let held_n = if HELD { &held[..n] } else { held };
    let mut acc = [0.0f64; LANES];
    let full = n / LANES * LANES;
    let mut i = 0;
    while i < full {
        let st: [f64; LANES] = accumulate(terms, i);
        let (e0, e1, es) = (at(e0, i), at(e1, i), at(es, i));
        let (v0, v1, vs) = (at(v0, i), at(v1, i), at(vs, i));
        let (x, y) = (at(eta_n, i), at(vel_n, i));
        let mut e = [0.0f64; LANES];
        let mut v = [0.0f64; LANES];
        if HELD {
            let (h, ee, ve) = (at(held_n, i), at(ee, i), at(ve, i));
            for l in 0..LANES {
                e[l] = e0[l] * x[l] + e1[l] * y[l] + (es[l] + ee[l]) * h[l] + es[l] * st[l];
                v[l] = v0[l] * x[l] + v1[l] * y[l] + (vs[l] + ve[l]) * h[l] + vs[l] * st[l];
            }
        } else {
            for l in 0..LANES {
                e[l] = e0[l] * x[l] + e1[l] * y[l] + es[l] * st[l];
                v[l] = v0[l] * x[l] + v1[l] * y[l] + vs[l] * st[l];
            }
        }
        for l in 0..LANES {
            acc[l] += e[l] * e[l];
        }
        *at_mut(ef, i) = e;
        *at_mut(vf_n, i) = v;
        i += LANES;
    }
    for (o, &x) in ef32.iter_mut().zip(ef[..full].iter()) {
        *o = x as f32;
    }
    reduce(acc) + free_tail(e, v, eta, vel, HELD.then_some(held), terms, full, ef, vf, ef32)
}

/// The end of a step: η = ef + r ∘ added, η̇ = vf + r_v ∘ added, where added = Σ u_t χ_t
/// accumulated in the order of `terms` (as repeated [`axpy`] into zeros). AVX2: written out in
/// registers, as [`free_step`] is.
pub fn commit(ef: &[f64], vf: &[f64], r: &[f64], rv: &[f64], terms: &[(f64, &[f64])], eta: &mut [f64], vel: &mut [f64]) {
    let n = eta.len();
    assert!(ef.len() >= n && vf.len() >= n && r.len() >= n && rv.len() >= n && vel.len() >= n && terms.iter().all(|(_, x)| x.len() >= n));
    #[cfg(target_arch = "x86_64")]
    {
        if crate::catenary::modal::simd::level() >= crate::catenary::modal::simd::Level::Avx2 {
            let full = n / LANES * LANES;
            // SAFETY: the CPU supports AVX2 (checked just above); the asserted lengths keep every
            // load and store within the slices.
            unsafe { x86::commit_lanes_avx2([ef, vf, r, rv], terms, &mut eta[..full], vel) };
            commit_tail(ef, vf, r, rv, terms, full, eta, vel);
            return;
        }
    }
    commit_portable(ef, vf, r, rv, terms, eta, vel)
}

/// The elements of [`commit`] past its whole chunks of [`LANES`] (from `full`).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn commit_tail(ef: &[f64], vf: &[f64], r: &[f64], rv: &[f64], terms: &[(f64, &[f64])], full: usize, eta: &mut [f64], vel: &mut [f64]) {
    for q in full..eta.len() {
        let a = terms.iter().fold(0.0, |s, (c, x)| s + c * x[q]);
        eta[q] = ef[q] + r[q] * a;
        vel[q] = vf[q] + rv[q] * a;
    }
}

/// [`commit`] without AVX2.
fn commit_portable(ef: &[f64], vf: &[f64], r: &[f64], rv: &[f64], terms: &[(f64, &[f64])], eta: &mut [f64], vel: &mut [f64]) {
    let n = eta.len();
    let (ef, vf, r, rv, vel) = (&ef[..n], &vf[..n], &r[..n], &rv[..n], &mut vel[..n]);
    let full = n / LANES * LANES;
    let mut i = 0;
    while i < full {
        let a: [f64; LANES] = accumulate(terms, i);
        let (ef, vf, r, rv) = (at(ef, i), at(vf, i), at(r, i), at(rv, i));
        let mut e = [0.0f64; LANES];
        let mut v = [0.0f64; LANES];
        for l in 0..LANES {
            e[l] = ef[l] + r[l] * a[l];
            v[l] = vf[l] + rv[l] * a[l];
        }
        *at_mut(eta, i) = e;
        *at_mut(vel, i) = v;
        i += LANES;
    }
    commit_tail(ef, vf, r, rv, terms, full, eta, vel);
}

/// What [`contact_unknown`] returns: the dots, each as [`dot`] computes it.
pub struct ContactDots {
    /// dot(χ_b, w) for the earlier direction b, if one was given.
    pub cross: Option<f64>,
    /// dot(χ, w).
    pub own: f64,
    /// dot(χ, η_f).
    pub free: f64,
    /// dot(w, w).
    pub ww: f64,
}

/// A contact's unknown: χ = w₀r₀ + w₁r₁ + w₂r₂ + w₃r₃ (the grid interpolation, into `chi`),
/// w = χ ∘ r (into `w`), and the dots of [`ContactDots`] — the same bits as
/// `contact_modes_into`, `mul_into` and one [`dot`] each. `ahead`: a row a later step will read,
/// prefetched as the lanes run (a hint that changes no bit: spread over the loop, the requests
/// wait on main memory beside the arithmetic instead of in a burst of their own). `keep_w`:
/// whether `w` is read afterwards; if not, a kernel that forms the dots without it (AVX-512)
/// leaves it unwritten, which saves a vector of stores.
#[allow(clippy::too_many_arguments)]
pub fn contact_unknown(wt: [f64; 4], rows: [&[f64]; 4], resp: &[f64], eta_f: &[f64], earlier: Option<&[f64]>, ahead: Option<&[f64]>, chi: &mut [f64], w: &mut [f64], keep_w: bool) -> ContactDots {
    let n = chi.len();
    let (r0, r1, r2, r3) = (&rows[0][..n], &rows[1][..n], &rows[2][..n], &rows[3][..n]);
    let (resp, eta_f, w) = (&resp[..n], &eta_f[..n], &mut w[..n]);
    let e = earlier.map(|e| &e[..n]);
    let full = n / LANES * LANES;
    let ahead = ahead.filter(|a| a.len() >= full);
    let [cross, own, free, ww] = contact_lanes(wt, [r0, r1, r2, r3], resp, eta_f, e, ahead, &mut chi[..full], &mut w[..full], keep_w);
    for j in full..n {
        chi[j] = wt[0] * r0[j] + wt[1] * r1[j] + wt[2] * r2[j] + wt[3] * r3[j];
        w[j] = chi[j] * resp[j];
    }
    let (c_tail, w_tail) = (&chi[full..n], &w[full..n]);
    ContactDots {
        cross: e.map(|e| cross + e[full..n].iter().zip(w_tail).map(|(x, y)| x * y).sum::<f64>()),
        own: own + c_tail.iter().zip(w_tail).map(|(x, y)| x * y).sum::<f64>(),
        free: free + c_tail.iter().zip(&eta_f[full..n]).map(|(x, y)| x * y).sum::<f64>(),
        ww: ww + w_tail.iter().map(|x| x * x).sum::<f64>(),
    }
}

/// The lanes of [`contact_unknown`] over its whole chunks of [`LANES`] (`chi.len()` elements):
/// χ and w into `chi` and `w`, and the four dots' lanes added pairwise ([`reduce`]): cross (zero
/// without `earlier`), own, free, ww. With AVX2 and with AVX-512 the same operations are written
/// out in registers (the compiler's version of the portable loop spilled its sixteen
/// accumulators).
#[allow(clippy::too_many_arguments)]
fn contact_lanes(wt: [f64; 4], rows: [&[f64]; 4], resp: &[f64], eta_f: &[f64], earlier: Option<&[f64]>, ahead: Option<&[f64]>, chi: &mut [f64], w: &mut [f64], keep_w: bool) -> [f64; 4] {
    let full = chi.len();
    assert!(full % LANES == 0 && w.len() == full && rows.iter().all(|r| r.len() >= full) && resp.len() >= full && eta_f.len() >= full && earlier.is_none_or(|e| e.len() >= full) && ahead.is_none_or(|a| a.len() >= full));
    #[cfg(target_arch = "x86_64")]
    {
        if crate::catenary::modal::simd::level() >= crate::catenary::modal::simd::Level::Avx512 {
            // SAFETY: the CPU supports AVX-512F (checked just above); the asserted lengths keep
            // every load and store within the slices.
            return unsafe {
                if keep_w {
                    x86::contact_lanes_avx512::<true>(wt, rows, resp, eta_f, earlier, ahead, chi, w)
                } else {
                    x86::contact_lanes_avx512::<false>(wt, rows, resp, eta_f, earlier, ahead, chi, w)
                }
            };
        }
        if crate::catenary::modal::simd::level() >= crate::catenary::modal::simd::Level::Avx2 {
            // SAFETY: the CPU supports AVX2 (checked just above); the asserted lengths keep every
            // load and store within the slices.
            return unsafe { x86::contact_lanes_avx2(wt, rows, resp, eta_f, earlier, ahead, chi, w) };
        }
    }
    contact_lanes_portable(wt, rows, resp, eta_f, earlier, chi, w)
}

#[inline(always)]
fn contact_lanes_portable(wt: [f64; 4], rows: [&[f64]; 4], resp: &[f64], eta_f: &[f64], earlier: Option<&[f64]>, chi: &mut [f64], w: &mut [f64]) -> [f64; 4] {
    let full = chi.len();
    let [r0, r1, r2, r3] = rows;
    let (mut acc_cross, mut acc_own, mut acc_free, mut acc_ww) = ([0.0f64; LANES], [0.0f64; LANES], [0.0f64; LANES], [0.0f64; LANES]);
    let mut i = 0;
    while i < full {
        let mut c = [0.0f64; LANES];
        let mut ws = [0.0f64; LANES];
        let (r0, r1, r2, r3, rs, ef) = (at(r0, i), at(r1, i), at(r2, i), at(r3, i), at(resp, i), at(eta_f, i));
        for l in 0..LANES {
            c[l] = wt[0] * r0[l] + wt[1] * r1[l] + wt[2] * r2[l] + wt[3] * r3[l];
            ws[l] = c[l] * rs[l];
            acc_own[l] += c[l] * ws[l];
            acc_free[l] += c[l] * ef[l];
            acc_ww[l] += ws[l] * ws[l];
        }
        if let Some(e) = earlier {
            let e = at(e, i);
            for l in 0..LANES {
                acc_cross[l] += e[l] * ws[l];
            }
        }
        *at_mut(chi, i) = c;
        *at_mut(w, i) = ws;
        i += LANES;
    }
    [reduce(acc_cross), reduce(acc_own), reduce(acc_free), reduce(acc_ww)]
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::LANES;
    use std::arch::x86_64::*;

    /// Sixteen lanes held as four vectors of four, added pairwise as [`super::reduce`] adds
    /// them: lanes l and l + 8, then l and l + 4, then l and l + 2, then 0 and 1.
    #[inline(always)]
    unsafe fn reduce4(a: [__m256d; 4]) -> f64 {
        let x = _mm256_add_pd(_mm256_add_pd(a[0], a[2]), _mm256_add_pd(a[1], a[3]));
        let h = _mm_add_pd(_mm256_castpd256_pd128(x), _mm256_extractf128_pd(x, 1));
        _mm_cvtsd_f64(_mm_add_sd(h, _mm_unpackhi_pd(h, h)))
    }

    /// Σ a·b over whole chunks of [`LANES`], the lanes added pairwise ([`super::dot`]'s bits).
    #[target_feature(enable = "avx2")]
    pub unsafe fn dot_lanes_avx2(a: &[f64], b: &[f64]) -> f64 {
        let (ap, bp, full) = (a.as_ptr(), b.as_ptr(), a.len().min(b.len()));
        let mut acc = [_mm256_setzero_pd(); 4];
        let mut i = 0;
        while i < full {
            for q in 0..LANES / 4 {
                acc[q] = _mm256_add_pd(acc[q], _mm256_mul_pd(_mm256_loadu_pd(ap.add(i + 4 * q)), _mm256_loadu_pd(bp.add(i + 4 * q))));
            }
            i += LANES;
        }
        reduce4(acc)
    }

    /// Σ ((a − b) − τv)² over whole chunks of [`LANES`], the lanes added pairwise
    /// ([`super::miss2`]).
    #[target_feature(enable = "avx2")]
    pub unsafe fn miss_lanes_avx2(a: &[f64], b: &[f64], tau: f64, v: &[f64]) -> f64 {
        let (ap, bp, vp, full) = (a.as_ptr(), b.as_ptr(), v.as_ptr(), a.len());
        let t = _mm256_set1_pd(tau);
        let mut acc = [_mm256_setzero_pd(); 4];
        let mut i = 0;
        while i < full {
            for q in 0..LANES / 4 {
                let k = i + 4 * q;
                let d = _mm256_sub_pd(_mm256_sub_pd(_mm256_loadu_pd(ap.add(k)), _mm256_loadu_pd(bp.add(k))), _mm256_mul_pd(t, _mm256_loadu_pd(vp.add(k))));
                acc[q] = _mm256_add_pd(acc[q], _mm256_mul_pd(d, d));
            }
            i += LANES;
        }
        reduce4(acc)
    }

    /// The whole chunks of [`super::commit`] (`eta.len()` elements): `ins` are ef, vf, r, r_v.
    #[target_feature(enable = "avx2")]
    pub unsafe fn commit_lanes_avx2(ins: [&[f64]; 4], terms: &[(f64, &[f64])], eta: &mut [f64], vel: &mut [f64]) {
        let full = eta.len();
        let [ef, vf, r, rv] = ins.map(|x| x.as_ptr());
        let (ep, vp) = (eta.as_mut_ptr(), vel.as_mut_ptr());
        let mut i = 0;
        while i < full {
            let a = start_lanes(terms, i);
            for q in 0..LANES / 4 {
                let k = i + 4 * q;
                _mm256_storeu_pd(ep.add(k), _mm256_add_pd(_mm256_loadu_pd(ef.add(k)), _mm256_mul_pd(_mm256_loadu_pd(r.add(k)), a[q])));
                _mm256_storeu_pd(vp.add(k), _mm256_add_pd(_mm256_loadu_pd(vf.add(k)), _mm256_mul_pd(_mm256_loadu_pd(rv.add(k)), a[q])));
            }
            i += LANES;
        }
    }

    /// Σ_t c_t x_t[i..i + LANES] accumulated from zero in the order of `terms` (as
    /// [`super::accumulate`]), four lanes per vector. The caller holds AVX2 and `i + LANES`
    /// elements in every x_t.
    #[inline(always)]
    unsafe fn start_lanes(terms: &[(f64, &[f64])], i: usize) -> [__m256d; 4] {
        let mut st = [_mm256_setzero_pd(); 4];
        for (c, t) in terms {
            let (c, p) = (_mm256_set1_pd(*c), t.as_ptr().add(i));
            for (q, s) in st.iter_mut().enumerate() {
                *s = _mm256_add_pd(*s, _mm256_mul_pd(c, _mm256_loadu_pd(p.add(4 * q))));
            }
        }
        st
    }

    /// The whole chunks of [`super::free_step`] for AVX2 (`ef.len()` elements, a multiple of
    /// [`LANES`]), and ef in f32 into `ef32` for them: returns the lanes of dot(ef, ef) added
    /// pairwise. The same operations per element as the portable loop, four at a time.
    #[target_feature(enable = "avx2")]
    #[allow(clippy::too_many_arguments)]
    pub unsafe fn free_lanes_avx2<const HELD: bool>(e: [&[f64]; 4], v: [&[f64]; 4], eta: &[f64], vel: &[f64], held: &[f64], terms: &[(f64, &[f64])], ef: &mut [f64], vf: &mut [f64], ef32: &mut [f32]) -> f64 {
        let full = ef.len();
        let [e0, e1, es, ee] = e.map(|x| x.as_ptr());
        let [v0, v1, vs, ve] = v.map(|x| x.as_ptr());
        let (x, y, h) = (eta.as_ptr(), vel.as_ptr(), held.as_ptr());
        let (ep, vp, fp) = (ef.as_mut_ptr(), vf.as_mut_ptr(), ef32.as_mut_ptr());
        let z = _mm256_setzero_pd();
        let mut acc = [z; 4];
        let mut i = 0;
        while i < full {
            let st = start_lanes(terms, i);
            for q in 0..LANES / 4 {
                let k = i + 4 * q;
                let (xk, yk) = (_mm256_loadu_pd(x.add(k)), _mm256_loadu_pd(y.add(k)));
                let (esk, vsk) = (_mm256_loadu_pd(es.add(k)), _mm256_loadu_pd(vs.add(k)));
                let mut ek = _mm256_add_pd(_mm256_mul_pd(_mm256_loadu_pd(e0.add(k)), xk), _mm256_mul_pd(_mm256_loadu_pd(e1.add(k)), yk));
                let mut vk = _mm256_add_pd(_mm256_mul_pd(_mm256_loadu_pd(v0.add(k)), xk), _mm256_mul_pd(_mm256_loadu_pd(v1.add(k)), yk));
                if HELD {
                    let hk = _mm256_loadu_pd(h.add(k));
                    ek = _mm256_add_pd(ek, _mm256_mul_pd(_mm256_add_pd(esk, _mm256_loadu_pd(ee.add(k))), hk));
                    vk = _mm256_add_pd(vk, _mm256_mul_pd(_mm256_add_pd(vsk, _mm256_loadu_pd(ve.add(k))), hk));
                }
                ek = _mm256_add_pd(ek, _mm256_mul_pd(esk, st[q]));
                vk = _mm256_add_pd(vk, _mm256_mul_pd(vsk, st[q]));
                acc[q] = _mm256_add_pd(acc[q], _mm256_mul_pd(ek, ek));
                _mm256_storeu_pd(ep.add(k), ek);
                _mm256_storeu_pd(vp.add(k), vk);
                _mm_storeu_ps(fp.add(k), _mm256_cvtpd_ps(ek));
            }
            i += LANES;
        }
        reduce4(acc)
    }

    /// Prefetches the chunk of [`LANES`] elements at i of `ahead` (two 64-byte lines), if given.
    #[inline(always)]
    unsafe fn prefetch_chunk(ahead: Option<&[f64]>, i: usize) {
        if let Some(a) = ahead {
            // a prefetch reads nothing and cannot fault
            _mm_prefetch::<_MM_HINT_T0>(a.as_ptr().add(i).cast());
            _mm_prefetch::<_MM_HINT_T0>(a.as_ptr().add(i + 8).cast());
        }
    }

    /// Sixteen lanes held as two vectors of eight, added pairwise as [`super::reduce`] adds them
    /// (lanes l and l + 8, then l and l + 4, then l and l + 2, then 0 and 1).
    #[inline(always)]
    unsafe fn reduce2(a: [__m512d; 2]) -> f64 {
        let x = _mm512_add_pd(a[0], a[1]);
        let y = _mm256_add_pd(_mm512_castpd512_pd256(x), _mm512_extractf64x4_pd::<1>(x));
        let h = _mm_add_pd(_mm256_castpd256_pd128(y), _mm256_extractf128_pd::<1>(y));
        _mm_cvtsd_f64(_mm_add_sd(h, _mm_unpackhi_pd(h, h)))
    }

    /// [`super::contact_lanes`] for AVX-512 in one pass: with 32 registers the four dots' sixteen
    /// lanes (two vectors each) stay in registers beside χ and w, so w is not read back. The
    /// same operations per element and lane as the portable loop. `KEEP_W`: whether w is stored.
    #[target_feature(enable = "avx512f")]
    #[allow(clippy::too_many_arguments)]
    pub unsafe fn contact_lanes_avx512<const KEEP_W: bool>(wt: [f64; 4], rows: [&[f64]; 4], resp: &[f64], eta_f: &[f64], earlier: Option<&[f64]>, ahead: Option<&[f64]>, chi: &mut [f64], w: &mut [f64]) -> [f64; 4] {
        let full = chi.len();
        let [r0, r1, r2, r3] = rows.map(|r| r.as_ptr());
        let (rs, ef, cp, wp) = (resp.as_ptr(), eta_f.as_ptr(), chi.as_mut_ptr(), w.as_mut_ptr());
        let [w0, w1, w2, w3] = wt.map(|x| _mm512_set1_pd(x));
        let z = _mm512_setzero_pd();
        let (mut own, mut free, mut ww, mut cross) = ([z; 2], [z; 2], [z; 2], [z; 2]);
        let mut i = 0;
        while i < full {
            prefetch_chunk(ahead, i);
            for q in 0..LANES / 8 {
                let k = i + 8 * q;
                let c = _mm512_add_pd(
                    _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(w0, _mm512_loadu_pd(r0.add(k))), _mm512_mul_pd(w1, _mm512_loadu_pd(r1.add(k)))), _mm512_mul_pd(w2, _mm512_loadu_pd(r2.add(k)))),
                    _mm512_mul_pd(w3, _mm512_loadu_pd(r3.add(k))),
                );
                let ws = _mm512_mul_pd(c, _mm512_loadu_pd(rs.add(k)));
                own[q] = _mm512_add_pd(own[q], _mm512_mul_pd(c, ws));
                free[q] = _mm512_add_pd(free[q], _mm512_mul_pd(c, _mm512_loadu_pd(ef.add(k))));
                ww[q] = _mm512_add_pd(ww[q], _mm512_mul_pd(ws, ws));
                if let Some(e) = earlier {
                    cross[q] = _mm512_add_pd(cross[q], _mm512_mul_pd(_mm512_loadu_pd(e.as_ptr().add(k)), ws));
                }
                _mm512_storeu_pd(cp.add(k), c);
                if KEEP_W {
                    _mm512_storeu_pd(wp.add(k), ws);
                }
            }
            i += LANES;
        }
        [reduce2(cross), reduce2(own), reduce2(free), reduce2(ww)]
    }

    /// [`super::contact_lanes`] for AVX2, in two passes: χ, w and the own and free dots (and the
    /// prefetch of `ahead`'s two lines per chunk), then the ww and cross dots from w as stored
    /// (each sum sees the same products in the same order).
    #[target_feature(enable = "avx2")]
    #[allow(clippy::too_many_arguments)]
    pub unsafe fn contact_lanes_avx2(wt: [f64; 4], rows: [&[f64]; 4], resp: &[f64], eta_f: &[f64], earlier: Option<&[f64]>, ahead: Option<&[f64]>, chi: &mut [f64], w: &mut [f64]) -> [f64; 4] {
        let full = chi.len();
        let [r0, r1, r2, r3] = rows.map(|r| r.as_ptr());
        let (rs, ef, cp, wp) = (resp.as_ptr(), eta_f.as_ptr(), chi.as_mut_ptr(), w.as_mut_ptr());
        let [w0, w1, w2, w3] = wt.map(|x| _mm256_set1_pd(x));
        let z = _mm256_setzero_pd();
        let (mut own, mut free) = ([z; 4], [z; 4]);
        let mut i = 0;
        while i < full {
            prefetch_chunk(ahead, i);
            for q in 0..LANES / 4 {
                let k = i + 4 * q;
                let c = _mm256_add_pd(
                    _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(w0, _mm256_loadu_pd(r0.add(k))), _mm256_mul_pd(w1, _mm256_loadu_pd(r1.add(k)))), _mm256_mul_pd(w2, _mm256_loadu_pd(r2.add(k)))),
                    _mm256_mul_pd(w3, _mm256_loadu_pd(r3.add(k))),
                );
                let ws = _mm256_mul_pd(c, _mm256_loadu_pd(rs.add(k)));
                own[q] = _mm256_add_pd(own[q], _mm256_mul_pd(c, ws));
                free[q] = _mm256_add_pd(free[q], _mm256_mul_pd(c, _mm256_loadu_pd(ef.add(k))));
                _mm256_storeu_pd(cp.add(k), c);
                _mm256_storeu_pd(wp.add(k), ws);
            }
            i += LANES;
        }
        let (mut ww, mut cross) = ([z; 4], [z; 4]);
        let mut i = 0;
        while i < full {
            for q in 0..LANES / 4 {
                let ws = _mm256_loadu_pd(wp.add(i + 4 * q));
                ww[q] = _mm256_add_pd(ww[q], _mm256_mul_pd(ws, ws));
            }
            i += LANES;
        }
        if let Some(e) = earlier {
            let ep = e.as_ptr();
            let mut i = 0;
            while i < full {
                for q in 0..LANES / 4 {
                    let k = i + 4 * q;
                    cross[q] = _mm256_add_pd(cross[q], _mm256_mul_pd(_mm256_loadu_pd(ep.add(k)), _mm256_loadu_pd(wp.add(k))));
                }
                i += LANES;
            }
        }
        [reduce4(cross), reduce4(own), reduce4(free), reduce4(ww)]
    }
}

multiversion! {
    /// out = x rounded to f32 (the rest of out, if longer, set to zero).
    pub fn to_f32(x: &[f64], out: &mut [f32]) {
        let n = x.len().min(out.len());
        for (o, &v) in out[..n].iter_mut().zip(&x[..n]) {
            *o = v as f32;
        }
        out[n..].iter_mut().for_each(|o| *o = 0.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_dispatched_kernels_give_the_portable_bits() {
        let n = 993;
        let a: Vec<f64> = (0..n).map(|i| ((i * 7919 % 1000) as f64 - 500.0) * 1.1e-3).collect();
        let b: Vec<f64> = (0..n).map(|i| ((i * 104729 % 997) as f64 - 498.0).sin()).collect();
        assert_eq!(dot(&a, &b).to_bits(), dot_portable(&a, &b).to_bits());
        let rows: Vec<f64> = a.iter().chain(&b).chain(&a).copied().collect();
        let mut out = [0.0; 3];
        dot_rows(&rows, n, &b, &mut out);
        assert_eq!(out.map(f64::to_bits), [dot_portable(&a, &b), dot_portable(&b, &b), dot_portable(&a, &b)].map(f64::to_bits));
        // every length's tail, and the miss against its compiled loop
        for m in [0, 1, 15, 16, 17, 40, 992] {
            assert_eq!(dot(&a[..m], &b[..m]).to_bits(), dot_portable(&a[..m], &b[..m]).to_bits(), "dot of {m}");
            let v: Vec<f64> = b.iter().rev().take(m).copied().collect();
            assert_eq!(miss2(&a[..m], &b[..m], 0.37, &v).to_bits(), miss2_portable(&a[..m], &b[..m], 0.37, &v).to_bits(), "miss of {m}");
            // the distance is the plain sum of squared differences, within its rounding bound
            let plain: f64 = a[..m].iter().zip(&b[..m]).map(|(x, y)| (x - y) * (x - y)).sum();
            assert!((dist2(&a[..m], &b[..m]) - plain).abs() <= 2.0 * (m as f64 + 1.0) * f64::EPSILON * plain, "dist of {m}");
        }
        let mut bad = a.clone();
        bad[5] = f64::INFINITY;
        assert!(!dist2(&bad, &b).is_finite() && !dist2(&b, &bad).is_finite());
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn every_contact_kernel_this_cpu_runs_gives_the_portable_bits() {
        // the dispatch takes the widest; the narrower ones are checked here directly
        let n = 992;
        let v = vecs(n, 9);
        let wt = [0.2, -0.4, 0.9, 0.3];
        let rows = [&v[0][..], &v[1][..], &v[2][..], &v[3][..]];
        let run = |k: &dyn Fn(&mut [f64], &mut [f64]) -> [f64; 4]| {
            let (mut chi, mut w) = (vec![0.0; n], vec![0.0; n]);
            let d = k(&mut chi, &mut w);
            (chi.iter().chain(&w).chain(&d).map(|x| x.to_bits()).collect::<Vec<_>>(), d)
        };
        for earlier in [None, Some(&v[6][..])] {
            let (portable, _) = run(&|c, w| contact_lanes_portable(wt, rows, &v[4], &v[5], earlier, c, w));
            if crate::catenary::modal::simd::level() >= crate::catenary::modal::simd::Level::Avx2 {
                // SAFETY: the CPU supports AVX2; every slice holds n elements, n a multiple of LANES.
                let (bits, _) = run(&|c, w| unsafe { x86::contact_lanes_avx2(wt, rows, &v[4], &v[5], earlier, Some(&v[7][..]), c, w) });
                assert_eq!(bits, portable, "AVX2");
            }
            if crate::catenary::modal::simd::level() >= crate::catenary::modal::simd::Level::Avx512 {
                // SAFETY: as above, with AVX-512F.
                let (bits, _) = run(&|c, w| unsafe { x86::contact_lanes_avx512::<true>(wt, rows, &v[4], &v[5], earlier, Some(&v[7][..]), c, w) });
                assert_eq!(bits, portable, "AVX-512");
                // without w stored: the same χ and dots
                let (mut chi, mut w) = (vec![0.0; n], vec![0.0; n]);
                // SAFETY: as above.
                let d = unsafe { x86::contact_lanes_avx512::<false>(wt, rows, &v[4], &v[5], earlier, None, &mut chi, &mut w) };
                let kept: Vec<u64> = chi.iter().chain(&d).map(|x| x.to_bits()).collect();
                assert_eq!(kept, portable[..n].iter().chain(&portable[2 * n..]).copied().collect::<Vec<_>>(), "AVX-512 without w");
            }
        }
    }

    fn vecs(n: usize, m: usize) -> Vec<Vec<f64>> {
        (0..m).map(|j| (0..n).map(|i| (((i * 31 + j * 17) % 101) as f64 - 50.0).sin() * (1.0 + j as f64)).collect()).collect()
    }

    #[test]
    fn the_fused_kernels_give_the_bits_of_their_parts() {
        for n in [993, 16, 7, 40] {
            let v = vecs(n, 14);
            // free step with two start terms, no held load
            let (mut ef, mut vf, mut e32) = (vec![0.0; n], vec![0.0; n], vec![0.0f32; n + 5]);
            let terms = [(1.5, &v[8][..]), (-0.25, &v[9][..])];
            let e = [&v[0][..], &v[1][..], &v[2][..], &v[3][..]];
            let w = [&v[4][..], &v[5][..], &v[6][..], &v[7][..]];
            let nn = free_step(e, w, &v[10], &v[11], None, &terms, &mut ef, &mut vf, &mut e32);
            let mut start = vec![0.0; n];
            axpy(1.5, &v[8], &mut start);
            axpy(-0.25, &v[9], &mut start);
            let held = vec![0.0; n];
            for i in 0..n {
                let x = v[0][i] * v[10][i] + v[1][i] * v[11][i] + (v[2][i] + v[3][i]) * held[i] + v[2][i] * start[i];
                let y = v[4][i] * v[10][i] + v[5][i] * v[11][i] + (v[6][i] + v[7][i]) * held[i] + v[6][i] * start[i];
                assert_eq!((ef[i].to_bits(), vf[i].to_bits(), e32[i]), (x.to_bits(), y.to_bits(), x as f32));
            }
            assert_eq!(nn.to_bits(), dot_portable(&ef, &ef).to_bits());
            assert!(e32[n..].iter().all(|&x| x == 0.0));
            // and with a held load
            free_step(e, w, &v[10], &v[11], Some(&v[12]), &terms, &mut ef, &mut vf, &mut e32);
            for i in 0..n {
                let h = v[12][i];
                let x = v[0][i] * v[10][i] + v[1][i] * v[11][i] + (v[2][i] + v[3][i]) * h + v[2][i] * start[i];
                let y = v[4][i] * v[10][i] + v[5][i] * v[11][i] + (v[6][i] + v[7][i]) * h + v[6][i] * start[i];
                assert_eq!((ef[i].to_bits(), vf[i].to_bits()), (x.to_bits(), y.to_bits()));
            }
            // commit
            let (mut eta, mut vel) = (vec![0.0; n], vec![0.0; n]);
            commit(&v[0], &v[1], &v[2], &v[3], &terms, &mut eta, &mut vel);
            for i in 0..n {
                assert_eq!(eta[i].to_bits(), (v[0][i] + v[2][i] * start[i]).to_bits());
                assert_eq!(vel[i].to_bits(), (v[1][i] + v[3][i] * start[i]).to_bits());
            }
            // contact unknown
            let wt = [0.1, 0.7, 0.3, -0.1];
            let (mut chi, mut wk) = (vec![0.0; n], vec![0.0; n]);
            // (with a row to prefetch, which changes no bit)
            let d = contact_unknown(wt, [&v[0], &v[1], &v[2], &v[3]], &v[4], &v[5], Some(&v[6][..]), Some(&v[0][..]), &mut chi, &mut wk, true);
            let mut c2 = vec![0.0; n];
            interpolate4(wt, &v[0], &v[1], &v[2], &v[3], &mut c2);
            let mut w = vec![0.0; n];
            mul_into(&c2, &v[4], &mut w);
            assert_eq!(chi.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), c2.iter().map(|x| x.to_bits()).collect::<Vec<_>>());
            assert_eq!(d.cross.unwrap().to_bits(), dot(&v[6], &w).to_bits());
            assert_eq!(wk.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), w.iter().map(|x| x.to_bits()).collect::<Vec<_>>());
            assert_eq!(d.own.to_bits(), dot(&c2, &w).to_bits());
            assert_eq!(d.free.to_bits(), dot(&c2, &v[5]).to_bits());
            assert_eq!(d.ww.to_bits(), dot(&w, &w).to_bits());
        }
    }
}
