//! The finite elements' reduced pair in the component coordinates, and its factored steps.
//!
//! The coordinates run along the line: span 0's modal coordinates η₀, the interface unknowns at
//! the support after it, η₁, … ([`Reduced::new`]), so that what a load in one span moves lies in
//! one stretch of them. In q = (u_B, η_j) the pair is ([`crate::catenary::fe_modal::components`])
//!
//!   M = [M_BB  Mᵀ_ηB; M_ηB  I],   K = [K_BB  0; 0  Ω²],
//!
//! each M_ηB,j = Φ_jᵀ(M_IB + M_II Ψ_j) coupling span j's modes to its own supports only. Newmark's
//! K_eff = c_K K + c_M M (c_M = 4/h² + 2α/h, c_K = 1 + 2β/h) then has diagonal interior blocks
//! D_j = c_M + c_K Ω_j², and K_eff x = r is solved span by span through the Schur complement of
//! the interface, S = c_K K_BB + c_M M_BB − c_M² Σ_j M_ηB,jᵀ D_j⁻¹ M_ηB,j, banded along the line:
//!
//!   z_j = D_j⁻¹ r_j,   S x_B = r_B − c_M Σ_j M_ηB,jᵀ z_j,   x_j = z_j − c_M D_j⁻¹ M_ηB,j x_B.
use super::residual::{Site, SpanResiduals};
use crate::catenary::bytes::{Reader, Writer};
use crate::catenary::fe::active_set::{Influence, Pattern};
use crate::catenary::fe::FeModel;
use crate::catenary::line::layout::WireId;
use crate::catenary::load_law::Kind;
use crate::catenary::fe::newmark::Column;
use crate::catenary::fe::solver::Envelope;
use crate::catenary::fe_modal::components::Components;
use crate::catenary::modal::kernels::{dot, multiversion};
use std::sync::{Arc, OnceLock};

/// Where an FE unknown lives in the component coordinates.
#[derive(Clone, Copy, Debug)]
pub(super) enum Place {
    /// An interface unknown, its reduced index.
    Interface(usize),
    /// Row `row` of span `span`'s interior.
    Interior { span: usize, row: usize },
}

/// One span's component.
#[derive(Debug)]
pub(super) struct SpanBlock {
    /// First reduced index of its modal coordinates.
    pub offset: usize,
    /// Kept fixed-interface modes.
    pub k: usize,
    /// Reduced indices of the interface unknowns it couples to.
    pub iface: Vec<usize>,
    /// Constraint modes Ψ, interior × interface, row-major.
    psi: Vec<f64>,
    /// Fixed-interface modes Φ, interior × kept, row-major.
    phi: Vec<f64>,
    /// Ω², rad²/s².
    pub omega2: Vec<f64>,
    /// M_ηB column by column (interface × kept): the passes run along the modes.
    coupling: Vec<f64>,
}

impl SpanBlock {
    /// Interior unknowns (rows of Ψ and Φ).
    fn rows(&self) -> usize {
        if self.k > 0 { self.phi.len() / self.k } else { self.psi.len().checked_div(self.iface.len()).unwrap_or(0) }
    }
    fn coupling_column(&self, x: usize) -> &[f64] {
        &self.coupling[x * self.k..(x + 1) * self.k]
    }
}

/// The reduced pair.
#[derive(Debug)]
pub struct Reduced {
    /// Number of reduced coordinates.
    pub n: usize,
    pub(super) spans: Vec<SpanBlock>,
    /// Reduced index of each interface unknown (in the order of [`Components::interface`]).
    interface: Vec<usize>,
    /// Nonzeros of M_BB and K_BB: (row, column, m, k), reduced indices.
    bb: Vec<(usize, usize, f64, f64)>,
    /// Each FE unknown's place.
    pub(super) place: Vec<Place>,
}

impl Reduced {
    pub fn new(comps: &Components, fe_dofs: usize) -> Self {
        // the blocks in the order of their first FE unknown: along the line
        enum Item {
            Span(usize),
            Iface(usize),
        }
        let mut items: Vec<(usize, Item)> = comps.interface.iter().enumerate().map(|(p, &d)| (d, Item::Iface(p))).collect();
        items.extend(comps.spans.iter().enumerate().filter(|(_, c)| !c.interior.is_empty()).map(|(j, c)| (c.interior[0], Item::Span(j))));
        items.sort_by_key(|(key, _)| *key);
        let mut interface = vec![0; comps.interface.len()];
        let mut offsets = vec![0; comps.spans.len()];
        let mut n = 0;
        for (_, item) in &items {
            match *item {
                Item::Iface(p) => {
                    interface[p] = n;
                    n += 1;
                }
                Item::Span(j) => {
                    offsets[j] = n;
                    n += comps.spans[j].omega.len();
                }
            }
        }
        let mut place = vec![Place::Interface(0); fe_dofs];
        for (p, &d) in comps.interface.iter().enumerate() {
            place[d] = Place::Interface(interface[p]);
        }
        let row_major = |m: &nalgebra::DMatrix<f64>| (0..m.nrows()).flat_map(|r| (0..m.ncols()).map(move |c| m[(r, c)])).collect::<Vec<f64>>();
        let spans = comps
            .spans
            .iter()
            .enumerate()
            .map(|(j, c)| {
                for (row, &d) in c.interior.iter().enumerate() {
                    place[d] = Place::Interior { span: j, row };
                }
                let k = c.omega.len();
                let coupling = (0..c.interface.len()).flat_map(|x| (0..k).map(move |i| c.mass_coupling[(i, x)])).collect();
                SpanBlock {
                    offset: offsets[j],
                    k,
                    iface: c.interface.iter().map(|&p| interface[p]).collect(),
                    psi: row_major(&c.psi),
                    phi: row_major(&c.phi),
                    omega2: c.omega.iter().map(|w| w * w).collect(),
                    coupling,
                }
            })
            .collect();
        let nb = comps.interface.len();
        let mut bb = Vec::new();
        for a in 0..nb {
            for b in 0..nb {
                let (m, k) = (comps.interface_mass[(a, b)], comps.interface_stiffness[(a, b)]);
                if m != 0.0 || k != 0.0 {
                    bb.push((interface[a], interface[b], m, k));
                }
            }
        }
        Reduced { n, spans, interface, bb, place }
    }

    /// The pair as bytes ([`crate::catenary::bytes`]), for the model cache.
    pub fn write(&self, w: &mut Writer) {
        w.u64(self.n as u64);
        w.u64(self.spans.len() as u64);
        for s in &self.spans {
            w.u64(s.offset as u64);
            w.u64(s.k as u64);
            w.usizes(&s.iface);
            w.u64(s.rows() as u64);
            w.f64s(&s.psi);
            w.f64s(&s.phi);
            w.f64s(&s.omega2);
            w.f64s(&s.coupling);
        }
        w.usizes(&self.interface);
        w.usizes(&self.bb.iter().flat_map(|&(i, j, _, _)| [i, j]).collect::<Vec<_>>());
        w.f64s(&self.bb.iter().flat_map(|&(_, _, m, k)| [m, k]).collect::<Vec<_>>());
        let (kind, index): (Vec<usize>, Vec<usize>) = self
            .place
            .iter()
            .flat_map(|p| match *p {
                Place::Interface(i) => [(0, i), (0, 0)],
                Place::Interior { span, row } => [(1, span), (1, row)],
            })
            .unzip();
        w.usizes(&kind);
        w.usizes(&index);
    }

    /// [`Reduced::write`] back, for a mesh of `fe_dofs` unknowns; an error (never a panic) for
    /// bytes whose sizes or indices do not fit.
    pub fn read(r: &mut Reader, fe_dofs: usize) -> Result<Self, String> {
        let n = r.len(usize::MAX / 2)?;
        let nspans = r.len(1 << 20)?;
        let mut spans = Vec::with_capacity(nspans);
        let mut rows = Vec::with_capacity(nspans);
        for j in 0..nspans {
            let offset = r.len(n)?;
            let k = r.len(n - offset)?;
            let iface = r.usizes(n)?;
            let nrows = r.len(fe_dofs)?;
            let (psi, phi, omega2, coupling) = (r.f64s()?, r.f64s()?, r.f64s()?, r.f64s()?);
            if psi.len() != nrows * iface.len() || phi.len() != nrows * k || omega2.len() != k || coupling.len() != iface.len() * k {
                return Err(format!("span {} of the components' model has tables of the wrong size", j + 1));
            }
            rows.push(nrows);
            spans.push(SpanBlock { offset, k, iface, psi, phi, omega2, coupling });
        }
        let interface = r.usizes(n)?;
        let (pairs, values) = (r.usizes(n)?, r.f64s()?);
        if pairs.len() != values.len() || pairs.len() % 2 != 0 {
            return Err("the components' interface matrices have the wrong size".into());
        }
        let bb = pairs.chunks_exact(2).zip(values.chunks_exact(2)).map(|(p, v)| (p[0], p[1], v[0], v[1])).collect();
        let (kind, index) = (r.usizes(2)?, r.usizes(usize::MAX)?);
        if kind.len() != 2 * fe_dofs || index.len() != 2 * fe_dofs {
            return Err(format!("the components' model places {} unknowns, the elements have {fe_dofs}", kind.len() / 2));
        }
        let place = (0..fe_dofs)
            .map(|d| match kind[2 * d] {
                0 if index[2 * d] < n => Ok(Place::Interface(index[2 * d])),
                1 if index[2 * d] < nspans && index[2 * d + 1] < rows[index[2 * d]] => Ok(Place::Interior { span: index[2 * d], row: index[2 * d + 1] }),
                _ => Err(format!("unknown {d} has no place in the components' model")),
            })
            .collect::<Result<_, String>>()?;
        Ok(Reduced { n, spans, interface, bb, place })
    }

    /// Σ wₜ T[dofₜ, :] as a pattern over the reduced coordinates: the interface terms
    /// (ascending, each once), and the modal coordinates of the span the interior terms lie in
    /// as the run (a second span's, which no element or dropper reaches, as terms).
    pub(super) fn pattern(&self, terms: &[(usize, f64)]) -> Pattern {
        let mut scattered: Vec<(usize, f64)> = Vec::new();
        let add = |i: usize, v: f64, out: &mut Vec<(usize, f64)>| match out.iter_mut().find(|(j, _)| *j == i) {
            Some((_, acc)) => *acc += v,
            None => out.push((i, v)),
        };
        let mut run: Option<(usize, Vec<f64>)> = None;
        for &(d, w) in terms {
            match self.place[d] {
                Place::Interface(i) => add(i, w, &mut scattered),
                Place::Interior { span, row } => {
                    let s = &self.spans[span];
                    let ni = s.iface.len();
                    for (&i, &v) in s.iface.iter().zip(&s.psi[row * ni..(row + 1) * ni]) {
                        add(i, w * v, &mut scattered);
                    }
                    let phi = &s.phi[row * s.k..(row + 1) * s.k];
                    match &mut run {
                        None => run = Some((span, phi.iter().map(|v| w * v).collect())),
                        Some((j, r)) if *j == span => r.iter_mut().zip(phi).for_each(|(o, v)| *o += w * v),
                        Some(_) => {
                            for (m, &v) in phi.iter().enumerate() {
                                add(s.offset + m, w * v, &mut scattered);
                            }
                        }
                    }
                }
            }
        }
        scattered.sort_by_key(|&(i, _)| i);
        match run {
            Some((span, run)) => Pattern { terms: scattered, run_start: self.spans[span].offset, run },
            None => Pattern::terms(scattered),
        }
    }

    /// FE unknown `dof` of the reduced state q.
    pub(super) fn expand(&self, q: &[f64], dof: usize) -> f64 {
        match self.place[dof] {
            Place::Interface(i) => q[i],
            Place::Interior { span, row } => {
                let s = &self.spans[span];
                let ni = s.iface.len();
                let b: f64 = s.iface.iter().zip(&s.psi[row * ni..(row + 1) * ni]).map(|(&i, &v)| v * q[i]).sum();
                b + dot(&s.phi[row * s.k..(row + 1) * s.k], &q[s.offset..s.offset + s.k])
            }
        }
    }

    /// out += M y₁ + K y₂.
    pub fn add_mass_stiffness(&self, y1: &[f64], y2: &[f64], out: &mut [f64]) {
        add_mass_stiffness(self, y1, y2, out);
    }
}

multiversion! {
    /// [`Reduced::add_mass_stiffness`], compiled for the widest vectors the CPU has.
    fn add_mass_stiffness(red: &Reduced, y1: &[f64], y2: &[f64], out: &mut [f64]) {
        for &(i, j, m, k) in &red.bb {
            out[i] += m * y1[j] + k * y2[j];
        }
        for s in &red.spans {
            let r = s.offset..s.offset + s.k;
            let (a, b) = (&y1[r.clone()], &y2[r.clone()]);
            for ((o, (p, q)), w2) in out[r.clone()].iter_mut().zip(a.iter().zip(b)).zip(&s.omega2) {
                *o += p + w2 * q;
            }
            for (x, &i) in s.iface.iter().enumerate() {
                let col = s.coupling_column(x);
                let yb = y1[i];
                for (o, c) in out[r.clone()].iter_mut().zip(col) {
                    *o += c * yb;
                }
                out[i] += dot(col, a);
            }
        }
    }
}

/// Entries of an influence column below this fraction of its largest are dropped. In the
/// elements' own unknowns K_eff⁻¹ decays within metres; in the components' it decays by about a
/// factor of four per span (the constraint modes reach from support to support), so the columns
/// are cut where they have fallen twelve orders, two or three spans either side.
pub const COLUMN_CUTOFF: f64 = 1e-12;

/// K_eff of one step (or K for statics), factored.
pub struct ComponentStep {
    /// Step, s (∞ for the static problem).
    pub dt: f64,
    red: Arc<Reduced>,
    /// Each dropper's elongation pattern (the model's).
    dropper_patterns: Arc<[Pattern]>,
    /// The elements (their loaded points) and the flexibility the kept modes leave out.
    fe: Arc<FeModel>,
    residuals: Arc<SpanResiduals>,
    c_m: f64,
    /// D_j⁻¹ per span.
    d_inv: Vec<Vec<f64>>,
    /// The interface's Schur complement S, over the interface unknowns in their reduced order.
    schur: Envelope,
    /// The interface unknowns' reduced indices, ascending (S's order).
    interface: Vec<usize>,
    /// Per span: its interface unknowns' places in S's order.
    span_iface: Vec<Vec<usize>>,
    dropper_columns: Vec<OnceLock<Column>>,
    /// K_eff⁻¹ T[w, :]ᵀ and K_eff⁻¹ T[θ, :]ᵀ of the contact wire at each FE node.
    pub(super) node_columns: Vec<OnceLock<[Column; 2]>>,
}

impl ComponentStep {
    /// The step of size `dt` (`f64::INFINITY`: statics) for Rayleigh's α and β.
    pub fn new(red: Arc<Reduced>, dropper_patterns: Arc<[Pattern]>, fe: Arc<FeModel>, residuals: Arc<SpanResiduals>, alpha: f64, beta: f64, dt: f64) -> Result<Self, String> {
        let nodes = fe.mesh.nodes();
        let (c_m, c_k) = crate::catenary::fe::newmark::Stepper::coefficients(dt, alpha, beta);
        let d_inv: Vec<Vec<f64>> = red.spans.iter().map(|s| s.omega2.iter().map(|w2| 1.0 / (c_m + c_k * w2)).collect()).collect();
        let mut interface = red.interface.clone();
        interface.sort_unstable();
        let pos = |i: usize| interface.binary_search(&i).expect("an interface unknown");
        let mut t: Vec<(usize, usize, f64)> = red.bb.iter().filter(|(i, j, _, _)| j <= i).map(|&(i, j, m, k)| (pos(i), pos(j), c_k * k + c_m * m)).collect();
        if c_m != 0.0 {
            for (s, d) in red.spans.iter().zip(&d_inv) {
                for (a, &ia) in s.iface.iter().enumerate() {
                    for (b, &ib) in s.iface.iter().enumerate().take(a + 1) {
                        let (ca, cb) = (s.coupling_column(a), s.coupling_column(b));
                        let v: f64 = (0..s.k).map(|i| ca[i] * d[i] * cb[i]).sum();
                        let (r, c) = (pos(ia).max(pos(ib)), pos(ia).min(pos(ib)));
                        t.push((r, c, -c_m * c_m * v));
                    }
                }
            }
        }
        let schur = Envelope::new(interface.len(), &t)?;
        let span_iface = red.spans.iter().map(|s| s.iface.iter().map(|&i| pos(i)).collect()).collect();
        let droppers = dropper_patterns.len();
        Ok(ComponentStep {
            dt,
            red,
            dropper_patterns,
            fe,
            residuals,
            c_m,
            d_inv,
            schur,
            interface,
            span_iface,
            dropper_columns: (0..droppers).map(|_| OnceLock::new()).collect(),
            node_columns: (0..nodes).map(|_| OnceLock::new()).collect(),
        })
    }

    /// x ← K_eff⁻¹ x (module docs: each span's D⁻¹, the interface's Schur complement).
    pub fn solve_in_place(&self, x: &mut [f64]) {
        solve_in_place(self, x, None);
    }

    /// K_eff⁻¹ b of a pattern b, without its ends below [`COLUMN_CUTOFF`] of its largest entry.
    pub(super) fn column(&self, b: &Pattern) -> Column {
        let mut x = vec![0.0; self.red.n];
        for &(i, v) in &b.terms {
            x[i] += v;
        }
        for (o, v) in x[b.run_start..b.run_start + b.run.len()].iter_mut().zip(&b.run) {
            *o += v;
        }
        // the first sweep only where b has modal terms: elsewhere it would add zeros
        let run = b.run_start..b.run_start + b.run.len();
        let touched: Vec<bool> = self
            .red
            .spans
            .iter()
            .map(|s| {
                let modes = s.offset..s.offset + s.k;
                (!run.is_empty() && run.start < modes.end && modes.start < run.end) || b.terms.iter().any(|t| modes.contains(&t.0))
            })
            .collect();
        solve_in_place(self, &mut x, Some(&touched));
        let big = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let keep = |v: &f64| v.abs() > COLUMN_CUTOFF * big;
        match (x.iter().position(keep), x.iter().rposition(keep)) {
            (Some(a), Some(e)) => Column { start: a, values: x[a..=e].to_vec() },
            _ => Column::default(),
        }
    }
}

multiversion! {
    /// [`ComponentStep::solve_in_place`], compiled for the widest vectors the CPU has; with
    /// `touched`, the first sweep passes over the spans whose modal coordinates are all zero.
    fn solve_in_place(step: &ComponentStep, x: &mut [f64], touched: Option<&[bool]>) {
        let red = &step.red;
        let mut rb: Vec<f64> = step.interface.iter().map(|&i| x[i]).collect();
        for (j, ((s, d), places)) in red.spans.iter().zip(&step.d_inv).zip(&step.span_iface).enumerate() {
            if touched.is_some_and(|t| !t[j]) {
                continue;
            }
            let z = &mut x[s.offset..s.offset + s.k];
            z.iter_mut().zip(d).for_each(|(v, d)| *v *= d);
            if step.c_m != 0.0 {
                for (a, &p) in places.iter().enumerate() {
                    rb[p] -= step.c_m * dot(s.coupling_column(a), z);
                }
            }
        }
        step.schur.solve_in_place(&mut rb);
        for (&i, v) in step.interface.iter().zip(&rb) {
            x[i] = *v;
        }
        if step.c_m != 0.0 {
            for ((s, d), places) in red.spans.iter().zip(&step.d_inv).zip(&step.span_iface) {
                let z = &mut x[s.offset..s.offset + s.k];
                for (a, &p) in places.iter().enumerate() {
                    let xb = step.c_m * rb[p];
                    for ((v, c), d) in z.iter_mut().zip(s.coupling_column(a)).zip(d) {
                        *v -= d * c * xb;
                    }
                }
            }
        }
    }
}

impl Influence for ComponentStep {
    type Site = Site;

    fn dropper_column(&self, d: usize) -> &Column {
        self.dropper_columns[d].get_or_init(|| self.column(&self.dropper_patterns[d]))
    }

    fn point_site(&self, x_m: f64) -> Site {
        self.residuals.site(self.fe.mesh.point(WireId::Contact, x_m).terms())
    }

    fn site(&self, kind: &Kind) -> Site {
        match *kind {
            Kind::Contact { x_m, .. } => self.point_site(x_m),
            Kind::Dropper { d, .. } => {
                let (m, c) = self.fe.dropper_dofs[d];
                self.residuals.site(&[(c, 1.0), (m, -1.0)])
            }
        }
    }

    fn residual(&self, a: &Site, b: &Site) -> f64 {
        self.residuals.between(a, b)
    }
}
