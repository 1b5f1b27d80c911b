//! Residual modes of the droppers, span by span: the part of a dropper's static response that a
//! span's kept fixed-interface modes miss, given mass and kept as modes of the span.
//!
//! A dropper that slackens or snaps taut loads its span with b_d = e_C − e_M, whose response
//! lies largely far above any cut-off (the dropper's own stretch, short waves between droppers);
//! the static residual ([`super::residual`]) carries it without inertia, and the minimum of the
//! contact force, which the slack droppers shape, then comes out several per cent off. With Φ
//! the span's kept modes (K_II Φ = M_II Φ Ω², M_II-orthonormal) the residual shapes
//!
//!   Y = K_II⁻¹ B − Φ Ω⁻² Φᵀ B   (B: the span's dropper patterns)
//!
//! are K- and M-orthogonal to Φ (Φᵀ K_II Y = ΦᵀB − ΦᵀB = 0, Φᵀ M_II Y = Ω⁻²ΦᵀB − Ω⁻²ΦᵀB = 0
//! for exact eigenvectors), so the modes of (Yᵀ K_II Y, Yᵀ M_II Y), Y Q, join Φ without coupling
//! to it, and the static response to every dropper pattern lies in the span's modes exactly (as
//! fe-modal's [`crate::catenary::fe_modal::enrichment`] does for the line's global modes).
use crate::catenary::fe::FeModel;
use crate::catenary::fe_modal::components::Components;
use crate::catenary::modal::model::try_eigenmodes;
use nalgebra::DMatrix;
use rayon::prelude::*;

/// Adds to every span's kept modes the residual modes of its droppers (and their mass coupling
/// to the supports).
pub fn add_dropper_modes(fe: &FeModel, comps: &mut Components) -> Result<(), String> {
    let interface = comps.interface.clone();
    comps.spans.par_iter_mut().enumerate().try_for_each(|(j, c)| -> Result<(), String> {
        let row = |d: usize| c.interior.binary_search(&d).ok();
        let patterns: Vec<(usize, usize)> = fe.dropper_dofs.iter().filter_map(|&(m, cw)| Some((row(m)?, row(cw)?))).collect();
        if patterns.is_empty() {
            return Ok(());
        }
        let n = c.interior.len();
        let dense = |a: &crate::catenary::fe::assembly::Csr, cols: &[usize]| DMatrix::from_fn(n, cols.len(), |r, k| a.get(c.interior[r], cols[k]));
        let (k_ii, m_ii) = (dense(&fe.stiffness, &c.interior), dense(&fe.mass, &c.interior));
        let chol = k_ii.clone().cholesky().ok_or_else(|| format!("span {}: the interior stiffness is not positive definite", j + 1))?;
        let mut b = DMatrix::zeros(n, patterns.len());
        for (col, &(m, cw)) in patterns.iter().enumerate() {
            b[(cw, col)] = 1.0;
            b[(m, col)] = -1.0;
        }
        let chi = c.phi.transpose() * &b;
        let scaled = DMatrix::from_fn(chi.nrows(), chi.ncols(), |i, k| chi[(i, k)] / (c.omega[i] * c.omega[i]));
        let y = chol.solve(&b) - &c.phi * scaled;
        let (w, q) = try_eigenmodes(&(y.transpose() * &m_ii * &y), &(y.transpose() * &k_ii * &y)).map_err(|e| format!("span {}: the droppers' residual modes: {e}", j + 1))?;
        let extra = y * q;
        let sides: Vec<usize> = c.interface.iter().map(|&p| interface[p]).collect();
        let coupling = extra.transpose() * (dense(&fe.mass, &sides) + &m_ii * &c.psi);
        let (k0, ke) = (c.phi.ncols(), extra.ncols());
        c.phi = c.phi.clone().insert_columns(k0, ke, 0.0);
        c.phi.columns_mut(k0, ke).copy_from(&extra);
        c.mass_coupling = c.mass_coupling.clone().insert_rows(k0, ke, 0.0);
        c.mass_coupling.rows_mut(k0, ke).copy_from(&coupling);
        c.omega.extend(w);
        Ok(())
    })
}
