//! Residual vectors of the droppers: the part of each dropper's static response that the
//! modes below the cut-off miss, given mass and kept as modes of their own.
//!
//! A dropper that slackens or snaps taut loads the line with the pattern b_d = e_C − e_M, and
//! the response lies largely in modes far above any cut-off (the dropper's own stretch, short
//! waves between droppers). The static residual flexibility carries it without inertia; these
//! vectors carry it with the mass it moves. With Φ the kept modes (M-orthonormal, Ω² their
//! K), χ = Φᵀ b their dropper values and R = K⁻¹ B the droppers' static columns,
//!
//!   R' = R − Φ Ω⁻² χᵀ   (K-orthogonal to Φ: Φᵀ K R' = χᵀ − χᵀ = 0),
//!
//! R'ᵀ K R' = F_BB − χ Ω⁻² χᵀ (the droppers' residual flexibility) and R'ᵀ M R' their mass;
//! the modes of that pair, R' Q, join Φ. The static response to every dropper pattern is then in
//! the kept space exactly, and its residual flexibility vanishes. The mass coupling Φᵀ M R'
//! (zero for exact eigenvectors; here of the size of the component modes' error) is left out.
use crate::catenary::fe::FeModel;
use crate::catenary::modal::model::try_eigenmodes;
use nalgebra::DMatrix;
use rayon::prelude::*;

/// The droppers' residual modes: circular frequencies and shapes (one vector over the FE
/// unknowns per mode, M-orthonormal). `omega`, `full`: the kept modes (row-major, unknown ×
/// mode); `columns`: K⁻¹ b_d per dropper.
pub fn dropper_modes(fe: &FeModel, omega: &[f64], full: &[f64], columns: &[Vec<f64>]) -> Result<(Vec<f64>, Vec<Vec<f64>>), String> {
    let k = omega.len();
    let n = fe.mesh.dofs;
    let nd = columns.len();
    let row = |dof: usize| &full[dof * k..(dof + 1) * k];
    // R'_d = R_d − Φ Ω⁻² χ_d
    let projected: Vec<Vec<f64>> = fe
        .dropper_dofs
        .par_iter()
        .zip(columns)
        .map(|(&(top, c), col)| {
            let w: Vec<f64> = row(c).iter().zip(row(top)).zip(omega).map(|((a, b), om)| (a - b) / (om * om)).collect();
            (0..n).map(|i| col[i] - row(i).iter().zip(&w).map(|(p, q)| p * q).sum::<f64>()).collect()
        })
        .collect();
    let masses: Vec<Vec<f64>> = projected
        .par_iter()
        .map(|r| {
            let mut y = vec![0.0; n];
            fe.mass.mul_add(r, &mut y);
            y
        })
        .collect();
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let m = DMatrix::from_fn(nd, nd, |d, e| 0.5 * (dot(&projected[d], &masses[e]) + dot(&projected[e], &masses[d])));
    let stiff = |d: usize, e: usize| {
        let (top, c) = fe.dropper_dofs[e];
        projected[d][c] - projected[d][top]
    };
    let kk = DMatrix::from_fn(nd, nd, |d, e| 0.5 * (stiff(d, e) + stiff(e, d)));
    let (w, q) = try_eigenmodes(&m, &kk)?;
    let shapes = (0..nd).into_par_iter().map(|j| (0..n).map(|i| (0..nd).map(|d| projected[d][i] * q[(d, j)]).sum()).collect()).collect();
    Ok((w, shapes))
}

