//! The reduced (Ritz) coordinates the catenary is time-stepped in.
//!
//! Each wire keeps its low sine terms n ≤ n_c of eq. (8) and, for every loaded point p (dropper,
//! interior support), one attachment function: the part of the wire's static response to a unit
//! force at p carried by the terms above n_c,
//!   t_p(x) = Σ_{n_c<n≤n₀} sin(kₙx_p) sin(kₙx)/Kₙₙ / (the same at x = x_p).
//! The basis holds the exact n₀-term static response to every point force, so the static state
//! of the reduced model is the static state of the full series, while its size stays near
//! 2 n_c + (points). Mass and stiffness follow eqs. (18)–(25) evaluated in this basis, the
//! point masses by eqs. (19)/(23), the springs and droppers as point springs; a section of a
//! wire with its own density (`wire_changes`) adds its Galerkin mass Δρ∫ψᵢψⱼ, which couples the
//! sine terms ([`WireBasis::bare_matrices`]). (A section with its own EI would make the bare
//! stiffness, and with it the static flexibility every static solve uses, non-diagonal: not
//! carried.)
use crate::math;
use crate::catenary::statics::series::SineSeries;
use crate::catenary::line::layout::{Layout, WireId};
use crate::catenary::statics::StaticState;
use nalgebra::DMatrix;
use rayon::prelude::*;

/// The reduced basis of one wire.
#[derive(Clone, Debug)]
pub struct WireBasis {
    pub wire: WireId,
    /// Low sine terms kept as they are.
    pub low_terms: usize,
    /// Attachment points, m (NaN for a load-tail function, see [`WireBasis::with_load_tail`]).
    pub points_m: Vec<f64>,
    /// Tail coefficients of each attachment function (terms n_c+1 … n₀), one row per point,
    /// normalized so that t_p(x_p) = 1.
    tails: DMatrix<f64>,
}

impl WireBasis {
    pub fn new(layout: &Layout, wire: WireId, low_terms: usize, points_m: Vec<f64>) -> Self {
        let series = SineSeries::of(layout, wire);
        let n0 = series.terms;
        let nc = low_terms.min(n0);
        let ntail = n0 - nc;
        let k = series.stiffnesses();
        let mut tails = DMatrix::zeros(points_m.len(), ntail);
        let mut s = vec![0.0; n0];
        for (i, &x) in points_m.iter().enumerate() {
            series.sines_into(x, &mut s);
            let mut own = 0.0;
            for j in 0..ntail {
                let n = nc + j;
                let c = s[n] / k[n];
                tails[(i, j)] = c;
                own += c * s[n];
            }
            if own > 0.0 {
                tails.row_mut(i).scale_mut(1.0 / own);
            }
        }
        WireBasis { wire, low_terms: nc, points_m, tails }
    }

    /// Add one more function: the tail (terms above n_c) of the static response to the
    /// generalized load `q` (all n₀ terms), normalized to unit largest coefficient.
    pub fn with_load_tail(mut self, layout: &Layout, q: &[f64]) -> Self {
        let k = SineSeries::of(layout, self.wire).stiffnesses();
        let nc = self.low_terms;
        let tail: Vec<f64> = (nc..k.len()).map(|n| q[n] / k[n]).collect();
        let big = tail.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if big > 0.0 {
            let p = self.tails.nrows();
            let mut t = self.tails.clone().insert_row(p, 0.0);
            for (j, v) in tail.iter().enumerate() {
                t[(p, j)] = v / big;
            }
            self.tails = t;
            self.points_m.push(f64::NAN);
        }
        self
    }

    /// Generalized load of `q` (all n₀ sine terms) on this basis: low terms as they are, each
    /// attachment function by its tail coefficients.
    pub fn project_load(&self, q: &[f64]) -> nalgebra::DVector<f64> {
        let nc = self.low_terms;
        let mut out = nalgebra::DVector::zeros(self.len());
        for n in 0..nc {
            out[n] = q[n];
        }
        for p in 0..self.tails.nrows() {
            out[nc + p] = (0..self.tails.ncols()).map(|j| self.tails[(p, j)] * q[nc + j]).sum();
        }
        out
    }

    /// Number of basis functions.
    pub fn len(&self) -> usize {
        self.low_terms + self.points_m.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Values of all basis functions at the points `xs`: one row per point.
    pub fn values(&self, layout: &Layout, xs: &[f64]) -> DMatrix<f64> {
        let series = SineSeries::of(layout, self.wire);
        let n0 = series.terms;
        let nc = self.low_terms;
        let mut sines = DMatrix::zeros(xs.len(), n0);
        let mut s = vec![0.0; n0];
        for (i, &x) in xs.iter().enumerate() {
            series.sines_into(x, &mut s);
            for (j, v) in s.iter().enumerate() {
                sines[(i, j)] = *v;
            }
        }
        let mut out = DMatrix::zeros(xs.len(), self.len());
        out.view_mut((0, 0), (xs.len(), nc)).copy_from(&sines.view((0, 0), (xs.len(), nc)));
        if !self.points_m.is_empty() {
            let tail_vals = sines.view((0, nc), (xs.len(), n0 - nc)) * self.tails.transpose();
            out.view_mut((0, nc), (xs.len(), self.points_m.len())).copy_from(&tail_vals);
        }
        out
    }

    /// Eqs. (20)/(21) (and 24/25) in this basis: the bare wire's mass and stiffness.
    pub fn bare_matrices(&self, layout: &Layout) -> (DMatrix<f64>, DMatrix<f64>) {
        let series = SineSeries::of(layout, self.wire);
        let nc = self.low_terms;
        let m0 = series.modal_mass();
        let k: Vec<f64> = series.stiffnesses();
        let b = self.len();
        let mut m = DMatrix::zeros(b, b);
        let mut kk = DMatrix::zeros(b, b);
        for n in 0..nc {
            m[(n, n)] = m0;
            kk[(n, n)] = k[n];
        }
        let p = self.points_m.len();
        if p > 0 {
            let kt = &k[nc..];
            let mut weighted_k = self.tails.clone();
            let mut weighted_m = self.tails.clone();
            for (j, kn) in kt.iter().enumerate() {
                weighted_k.column_mut(j).scale_mut(*kn);
                weighted_m.column_mut(j).scale_mut(m0);
            }
            let kt_block = &weighted_k * self.tails.transpose();
            let mt_block = &weighted_m * self.tails.transpose();
            kk.view_mut((nc, nc), (p, p)).copy_from(&kt_block);
            m.view_mut((nc, nc), (p, p)).copy_from(&mt_block);
        }
        for (a, b, d) in layout.density_steps(self.wire) {
            m += self.density_section_mass(layout, a, b, d);
        }
        (m, kk)
    }

    /// The mass a section [a, b] of density ρ + Δρ adds to the bare wire (`wire_changes`):
    /// ΔM = Δρ ∫ₐᵇ ψᵢ ψⱼ dx over the basis functions ψ. On the sine terms (1-based n, m)
    ///   Sₙₘ = Δρ ∫ₐᵇ sin kₙx sin kₘx dx = ½Δρ (C_{|n−m|} − C_{n+m}),
    ///   C_j = ∫ₐᵇ cos(jπx/L) dx = (sin(jπb/L) − sin(jπa/L))/(jπ/L),  C₀ = b − a;
    /// the attachment functions are sums of the tail terms, so ΔM = Bᵀ S B with B the basis in
    /// sine coordinates ([I, 0; 0, Tᵀ], T the tails), formed row by row of S (memory n₀ × basis).
    /// Exact for the basis: the Ritz (Galerkin) mass of the piecewise density.
    fn density_section_mass(&self, layout: &Layout, a: f64, b: f64, d_rho: f64) -> DMatrix<f64> {
        let series = SineSeries::of(layout, self.wire);
        let (n0, nc, p) = (series.terms, self.low_terms, self.points_m.len());
        let ntail = n0 - nc;
        let c: Vec<f64> = (0..=2 * n0)
            .map(|j| {
                if j == 0 {
                    b - a
                } else {
                    let k = j as f64 * std::f64::consts::PI / layout.length_m;
                    (math::sin(k * b) - math::sin(k * a)) / k
                }
            })
            .collect();
        // W = S B, one row per sine term.
        let rows: Vec<Vec<f64>> = (0..n0)
            .into_par_iter()
            .map(|n| {
                let s_row: Vec<f64> = (0..n0).map(|m| 0.5 * d_rho * (c[n.abs_diff(m)] - c[n + m + 2])).collect();
                let mut w = vec![0.0; nc + p];
                w[..nc].copy_from_slice(&s_row[..nc]);
                for q in 0..p {
                    w[nc + q] = (0..ntail).map(|t| self.tails[(q, t)] * s_row[nc + t]).sum();
                }
                w
            })
            .collect();
        let bsize = nc + p;
        let w = DMatrix::from_fn(n0, bsize, |r, col| rows[r][col]);
        // ΔM = Bᵀ W: the low rows as they are, each attachment row through its tail.
        let mut dm = DMatrix::zeros(bsize, bsize);
        dm.view_mut((0, 0), (nc, bsize)).copy_from(&w.view((0, 0), (nc, bsize)));
        if p > 0 {
            let tail_rows = &self.tails * w.view((nc, 0), (ntail, bsize));
            dm.view_mut((nc, 0), (p, bsize)).copy_from(&tail_rows);
        }
        // symmetric in exact arithmetic; make it so in floating point
        let t = dm.transpose();
        (dm + t) * 0.5
    }
}

/// The assembled two-wire reduced model: mass and stiffness of the linear catenary with every
/// dropper taut, linearized about the static state.
pub struct Assembly {
    pub bases: [WireBasis; 2],
    pub mass: DMatrix<f64>,
    pub stiffness: DMatrix<f64>,
    /// Basis values at the droppers on each wire: rows = droppers.
    pub dropper_values: [DMatrix<f64>; 2],
    /// Basis values at the interior supports on each wire.
    pub support_values: [DMatrix<f64>; 2],
}

impl Assembly {
    /// Offset of wire `w`'s block in the assembled coordinates.
    pub fn offset(&self, w: WireId) -> usize {
        match w {
            WireId::Messenger => 0,
            WireId::Contact => self.bases[0].len(),
        }
    }

    pub fn size(&self) -> usize {
        self.bases[0].len() + self.bases[1].len()
    }

    pub fn new(layout: &Layout, statics: &StaticState, low_terms: [usize; 2]) -> Self {
        let dx: Vec<f64> = layout.droppers.iter().map(|d| d.x_m).collect();
        let sx: Vec<f64> = layout.interior_supports().map(|s| s.x_m).collect();
        let mut pts = dx.clone();
        pts.extend(&sx);
        let bases = [
            WireBasis::new(layout, WireId::Messenger, low_terms[0], pts.clone()),
            WireBasis::new(layout, WireId::Contact, low_terms[1], pts),
        ];
        let n = bases[0].len() + bases[1].len();
        let mut mass = DMatrix::zeros(n, n);
        let mut stiffness = DMatrix::zeros(n, n);
        let mut dropper_values = [DMatrix::zeros(0, 0), DMatrix::zeros(0, 0)];
        let mut support_values = [DMatrix::zeros(0, 0), DMatrix::zeros(0, 0)];
        for w in [WireId::Messenger, WireId::Contact] {
            let basis = &bases[w as usize];
            let off = if w == WireId::Messenger { 0 } else { bases[0].len() };
            let b = basis.len();
            let (m, k) = basis.bare_matrices(layout);
            let mut mb = mass.view_mut((off, off), (b, b));
            mb += &m;
            let mut kb = stiffness.view_mut((off, off), (b, b));
            kb += &k;
            let dv = basis.values(layout, &dx);
            let sv = basis.values(layout, &sx);
            // Eqs. (19)/(23): point masses of clamps and droppers, and of the steady arms.
            for (i, d) in layout.droppers.iter().enumerate() {
                let mp = layout.dropper_point_mass_kg(w, d);
                let row = dv.row(i);
                let mut mb = mass.view_mut((off, off), (b, b));
                mb.ger(mp, &row.transpose(), &row.transpose(), 1.0);
            }
            for (i, sup) in layout.interior_supports().enumerate() {
                let ms = layout.support_point_mass_at(w, sup);
                let ks = layout.support_stiffness_at(w, sup);
                let row = sv.row(i).transpose();
                if ms > 0.0 {
                    let mut mb = mass.view_mut((off, off), (b, b));
                    mb.ger(ms, &row, &row, 1.0);
                }
                let mut kb = stiffness.view_mut((off, off), (b, b));
                kb.ger(ks, &row, &row, 1.0);
            }
            dropper_values[w as usize] = dv;
            support_values[w as usize] = sv;
        }
        // Droppers: springs EA/l₀ between the wires, on the elongation y_M − y_C.
        let bm = bases[0].len();
        for (i, kd) in statics.dropper_stiffness_n_per_m.iter().enumerate() {
            let mut e = nalgebra::DVector::zeros(n);
            e.rows_mut(0, bm).copy_from(&dropper_values[0].row(i).transpose());
            let c = -dropper_values[1].row(i).transpose();
            e.rows_mut(bm, n - bm).copy_from(&c);
            stiffness.ger(*kd, &e, &e, 1.0);
        }
        Assembly { bases, mass, stiffness, dropper_values, support_values }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::catenary::line::spec::CatenarySpec;

    fn small_layout() -> Layout {
        let mut spec = CatenarySpec::benchmark();
        spec.spans = crate::catenary::line::spec::Spans::uniform(2, 55.0);
        spec.discretization.sine_terms_per_wire = 120;
        Layout::new(&spec)
    }

    #[test]
    fn a_section_over_the_whole_wire_adds_the_uniform_mass() {
        let layout = small_layout();
        let basis = WireBasis::new(&layout, WireId::Contact, 30, vec![10.0, 37.5, 61.0]);
        let (m, _) = basis.bare_matrices(&layout);
        let dm = basis.density_section_mass(&layout, 0.0, layout.length_m, 0.27);
        // the bare mass is linear in ρ: ΔM = (0.27/ρ) M
        let expect = &m * (0.27 / SineSeries::of(&layout, WireId::Contact).rho_kg_per_m);
        let err = (&dm - &expect).abs().max() / expect.abs().max();
        assert!(err < 1e-12, "relative error {err}");
    }

    #[test]
    fn the_section_mass_is_the_integral_of_the_basis_products() {
        let layout = small_layout();
        let basis = WireBasis::new(&layout, WireId::Contact, 30, vec![10.0, 37.5, 61.0]);
        let (a, b, d) = (23.4, 71.9, 0.27);
        let dm = basis.density_section_mass(&layout, a, b, d);
        // composite Simpson on a fine grid (the highest term has 120 half-waves over 110 m)
        let n = 20_000;
        let h = (b - a) / n as f64;
        let xs: Vec<f64> = (0..=n).map(|i| a + i as f64 * h).collect();
        let v = basis.values(&layout, &xs);
        let mut q = DMatrix::zeros(basis.len(), basis.len());
        for (i, _) in xs.iter().enumerate() {
            let w = if i == 0 || i == n { 1.0 } else if i % 2 == 1 { 4.0 } else { 2.0 };
            let r = v.row(i).transpose();
            q.ger(d * w * h / 3.0, &r, &r, 1.0);
        }
        let err = (&dm - &q).abs().max() / q.abs().max();
        assert!(err < 1e-9, "relative error {err}");
    }
}
