//! The static flexibility that each span's kept modes leave out, between the unknowns a load acts
//! on (the contact wire's w and θ, both wires at every dropper).
//!
//! A load inside span j deflects the span's interior, with its supports held, by K_II⁻¹ b; the
//! kept fixed-interface modes carry Φ Ω⁻² Φᵀ b of it (K_II Φ = M_II Φ Ω², Φ M_II-orthonormal),
//! the constraint modes nothing (they move with the supports). What is left,
//!
//!   R_j = K_II⁻¹ − Φ Ω⁻² Φᵀ,
//!
//! is local to the span: a load in another span, or at a support, has none. It acts
//! quasi-statically (the left-out modes lie above the components' cut-off) between the unknown
//! loads of a step, as fe-modal's residual flexibility does between its contacts and droppers;
//! with it the components' statics under point loads on these unknowns are the finite elements'.
use crate::catenary::bytes::{Reader, Writer};
use crate::catenary::fe::mesh::Dof;
use crate::catenary::fe::FeModel;
use crate::catenary::fe_modal::components::Components;
use crate::catenary::line::layout::WireId;
use nalgebra::DMatrix;
use rayon::prelude::*;

/// Each span's R on its load unknowns.
#[derive(Debug)]
pub struct SpanResiduals {
    /// Per FE unknown: (span, index among the span's load unknowns) of a load unknown.
    local: Vec<Option<(usize, usize)>>,
    /// Per span: R over its load unknowns, row-major.
    r: Vec<Vec<f64>>,
    /// Per span: the number of its load unknowns.
    n: Vec<usize>,
}

impl SpanResiduals {
    pub fn new(fe: &FeModel, comps: &Components) -> Result<Self, String> {
        let mesh = &fe.mesh;
        let mut is_load = vec![false; mesh.dofs];
        for node in 0..mesh.nodes() {
            for dof in [Dof::W, Dof::Theta] {
                if let Some(i) = mesh.dof(node, WireId::Contact, dof) {
                    is_load[i] = true;
                }
            }
        }
        for &(m, c) in &fe.dropper_dofs {
            is_load[m] = true;
            is_load[c] = true;
        }
        let mut local = vec![None; mesh.dofs];
        let parts: Vec<(Vec<usize>, Vec<f64>)> = comps
            .spans
            .par_iter()
            .enumerate()
            .map(|(j, c)| -> Result<(Vec<usize>, Vec<f64>), String> {
                // the interior rows that are load unknowns
                let rows: Vec<usize> = (0..c.interior.len()).filter(|&i| is_load[c.interior[i]]).collect();
                let n = c.interior.len();
                let k_ii = DMatrix::from_fn(n, n, |a, b| fe.stiffness.get(c.interior[a], c.interior[b]));
                let chol = k_ii.cholesky().ok_or_else(|| format!("span {}: the interior stiffness is not positive definite", j + 1))?;
                let mut rhs = DMatrix::zeros(n, rows.len());
                for (col, &i) in rows.iter().enumerate() {
                    rhs[(i, col)] = 1.0;
                }
                let x = chol.solve(&rhs);
                let nl = rows.len();
                let mut r = vec![0.0; nl * nl];
                for a in 0..nl {
                    for b in 0..nl {
                        let modal: f64 = (0..c.omega.len()).map(|m| c.phi[(rows[a], m)] * c.phi[(rows[b], m)] / (c.omega[m] * c.omega[m])).sum();
                        r[a * nl + b] = x[(rows[a], b)] - modal;
                    }
                }
                for a in 0..nl {
                    for b in 0..a {
                        let v = 0.5 * (r[a * nl + b] + r[b * nl + a]);
                        r[a * nl + b] = v;
                        r[b * nl + a] = v;
                    }
                }
                Ok((rows.iter().map(|&i| c.interior[i]).collect(), r))
            })
            .collect::<Result<_, String>>()?;
        let mut r = Vec::with_capacity(parts.len());
        let mut n = Vec::with_capacity(parts.len());
        for (j, (dofs, rj)) in parts.into_iter().enumerate() {
            for (i, &d) in dofs.iter().enumerate() {
                local[d] = Some((j, i));
            }
            n.push(dofs.len());
            r.push(rj);
        }
        Ok(SpanResiduals { local, r, n })
    }

    /// The residuals as bytes ([`crate::catenary::bytes`]), for the model cache.
    pub fn write(&self, w: &mut Writer) {
        let (span, index): (Vec<usize>, Vec<usize>) = self.local.iter().map(|l| l.map_or((0, 0), |(j, i)| (j + 1, i))).unzip();
        w.usizes(&span);
        w.usizes(&index);
        w.usizes(&self.n);
        for r in &self.r {
            w.f64s(r);
        }
    }

    /// [`SpanResiduals::write`] back, for a mesh of `fe_dofs` unknowns and `spans` spans; an
    /// error (never a panic) for bytes whose sizes or indices do not fit.
    pub fn read(r: &mut Reader, fe_dofs: usize, spans: usize) -> Result<Self, String> {
        let (span, index) = (r.usizes(spans + 1)?, r.usizes(fe_dofs)?);
        let n = r.usizes(fe_dofs + 1)?;
        if span.len() != fe_dofs || index.len() != fe_dofs || n.len() != spans {
            return Err("the components' residual flexibility does not fit the elements".into());
        }
        let mut rs = Vec::with_capacity(spans);
        for &nj in &n {
            let rj = r.f64s()?;
            if rj.len() != nj * nj {
                return Err("a span's residual flexibility has the wrong size".into());
            }
            rs.push(rj);
        }
        let local = span
            .iter()
            .zip(&index)
            .map(|(&j, &i)| match j {
                0 => Ok(None),
                j if i < n[j - 1] => Ok(Some((j - 1, i))),
                _ => Err("a load unknown outside its span's residual flexibility".to_string()),
            })
            .collect::<Result<_, String>>()?;
        Ok(SpanResiduals { local, r: rs, n })
    }

    /// A pattern over the FE unknowns as R reads it: its terms on one span's load unknowns
    /// (terms elsewhere, at a support, carry no residual).
    pub fn site(&self, terms: &[(usize, f64)]) -> Site {
        let mut site = Site::default();
        for &(d, w) in terms {
            if let Some((span, i)) = self.local[d] {
                if site.n == 0 {
                    site.span = span;
                }
                debug_assert_eq!(site.span, span, "a load's unknowns lie in one span");
                site.terms[site.n] = (i, w);
                site.n += 1;
            }
        }
        site
    }

    /// aᵀ R b (none between different spans), summed in the sites' order.
    pub fn between(&self, a: &Site, b: &Site) -> f64 {
        if a.n == 0 || b.n == 0 || a.span != b.span {
            return 0.0;
        }
        let (r, n) = (&self.r[a.span], self.n[a.span]);
        let mut out = 0.0;
        for &(ia, wa) in &a.terms[..a.n] {
            for &(ib, wb) in &b.terms[..b.n] {
                out += wa * wb * r[ia * n + ib];
            }
        }
        out
    }
}

/// Where a load acts, for [`SpanResiduals::between`]: its span and its terms there.
#[derive(Clone, Copy, Debug, Default)]
pub struct Site {
    span: usize,
    /// (index among the span's load unknowns, weight).
    terms: [(usize, f64); 4],
    n: usize,
}
