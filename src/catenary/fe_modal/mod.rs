//! The finite elements reduced to their modes: the fast formulation for every line the finite
//! elements carry (stitch wires, changes of density and of bending stiffness, any layout).
//!
//! The FE model ([`crate::catenary::fe`]) is built as it is for its own time stepping, at
//! [`ELEMENT_LENGTH_M`]; its modes below the cut-off (`discretization.fe_modal_cutoff_hz`) come
//! from component modes per span ([`components`], Craig–Bampton: fixed-interface modes up to
//! [`COMPONENT_CUTOFF_FACTOR`] × the cut-off, constraint modes for the interface), then the modes
//! of that reduced pair; one residual mode per dropper joins them ([`enrichment`]: the mass a
//! slackening dropper releases); the static flexibility of what is left comes from the FE's K⁻¹
//! ([`flexibility`]). What comes out is the modal model's tables ([`ModalTables`]): the same time
//! stepping, active set of slack droppers and contacts, and screening as the sine series' modal
//! model, on the FE's modes, and the FE's static state.
pub mod components;
pub mod enrichment;
pub mod flexibility;

use crate::catenary::fe::FeModel;
use crate::catenary::line::layout::WireId;
use crate::catenary::line::spec::{CatenarySpec, SpecError};
use crate::catenary::modal::model::{Grid, ModalModel, ModalTables, Origin};
use crate::catenary::statics::StaticState;
use components::Components;
use rayon::prelude::*;
use std::sync::Arc;

/// Element length of the FE model the modes are taken from, m (the FE formulation's default: its
/// element-size study, docs/performance.md "Element size"). It bounds the cut-off
/// ([`max_cutoff_hz`]).
pub const ELEMENT_LENGTH_M: f64 = 0.5;
/// Fixed-interface modes kept per span, as a multiple of the line's cut-off.
pub const COMPONENT_CUTOFF_FACTOR: f64 = 1.5;
/// Most unknowns between two supports: each span's fixed-interface modes are a dense
/// eigenproblem of that order (2000: a 250 m span; real spans are under 80 m).
pub const MAX_SPAN_UNKNOWNS: usize = 2000;
/// Dense n × n matrices alive at the peak of the reduced eigenproblem (as
/// [`crate::catenary::modal::budget::EIGEN_MATRICES`]).
const EIGEN_MATRICES: f64 = 12.0;
/// Seconds per n³ of the dense reduced eigenproblem on one thread (as the sine series' fit,
/// docs/performance.md "Resource estimates"), with its margin.
const S_PER_EIGEN_OP: f64 = 0.45e-9 * 1.25;

/// The reduced eigenproblem of order `size` (and the mode tables over `rows` unknowns and grid
/// points, at most `size` modes) against the memory budget and the build-time limit.
fn check_reduced(spec: &CatenarySpec, size: usize, rows: usize) -> Result<(), SpecError> {
    let bytes = EIGEN_MATRICES * 8.0 * (size as f64).powi(2) + 8.0 * rows as f64 * size as f64 + crate::catenary::modal::budget::PROCESS_BYTES;
    let seconds = S_PER_EIGEN_OP * (size as f64).powi(3);
    let (budget, limit) = (crate::limits::memory_budget_bytes() as f64, crate::catenary::modal::budget::build_time_limit_s());
    if bytes <= budget && seconds <= limit {
        return Ok(());
    }
    let cutoff = spec.discretization.fe_modal_cutoff_hz;
    Err(SpecError {
        field: "discretization.fe_modal_cutoff_hz".into(),
        message: format!(
            "{cutoff} Hz: the component modes of this {} m line make a reduced eigenproblem of {size} unknowns, about {:.0} MiB and {:.0} s to solve, over the memory budget of {:.0} MiB ({}) or the build-time limit of {limit} s ({}): lower the cut-off, or use the finite-element formulation (`--catenary-model fe`)",
            crate::limits::short(spec.total_length_m()),
            bytes / 1048576.0,
            seconds,
            budget / 1048576.0,
            crate::limits::MEMORY_BUDGET_ENV,
            crate::catenary::modal::budget::BUILD_TIME_ENV
        ),
    })
}

/// The highest cut-off the elements resolve: the frequency at which the slowest wire's waves
/// (the heaviest section of messenger or contact wire, a stitch wire) are two elements long, Hz.
/// Above it the "modes" are the mesh's, not the line's.
pub fn max_cutoff_hz(fe: &FeModel) -> f64 {
    let l = &fe.layout;
    let wires = [WireId::Messenger, WireId::Contact].into_iter().flat_map(|w| l.wire_sections(w).iter().map(|s| (s.data.tension_n, s.data.mass_per_length_kg_per_m)));
    let stitches = l.stitch_wires().into_iter().map(|s| (s.tension_n, s.mass_per_length_kg_per_m));
    let slowest = wires.chain(stitches).map(|(t, rho)| (t / rho).sqrt()).fold(f64::INFINITY, f64::min);
    slowest / (2.0 * ELEMENT_LENGTH_M)
}

/// Each span's interior against [`MAX_SPAN_UNKNOWNS`].
pub(crate) fn check_spans(fe: &FeModel) -> Result<(), SpecError> {
    let mesh = &fe.mesh;
    let mut first = 0usize;
    for (j, &s) in mesh.support_nodes.iter().chain(std::iter::once(&mesh.nodes())).enumerate() {
        let n = if s > first { mesh.node_dofs(s - 1).end - mesh.node_dofs(first).start } else { 0 };
        if n > MAX_SPAN_UNKNOWNS {
            let length = mesh.x_m[s.min(mesh.nodes() - 1)] - mesh.x_m[first.saturating_sub(1)];
            return Err(SpecError {
                field: "spans".into(),
                message: format!(
                    "span {} is {} m long: {n} finite-element unknowns between its supports, above the {MAX_SPAN_UNKNOWNS} whose modes this formulation computes densely; use shorter spans or the finite-element formulation (`--catenary-model fe`)",
                    j + 1,
                    crate::limits::short(length)
                ),
            });
        }
        first = s + 1;
    }
    Ok(())
}

/// The FE model the modes of `spec` are taken from.
pub(crate) fn elements(spec: &CatenarySpec) -> Result<FeModel, SpecError> {
    let mut fe_spec = spec.clone();
    fe_spec.discretization.fe_element_length_m = ELEMENT_LENGTH_M;
    FeModel::new(&fe_spec)
}

/// The model of `spec` from [`ModalModel::to_bytes`] of one [`build`] gave (the FE model, cheap,
/// is built again); an error for bytes that do not fit.
pub fn load(spec: &CatenarySpec, bytes: &[u8]) -> Result<ModalModel, String> {
    let fe = Arc::new(elements(spec).map_err(|e| e.to_string())?);
    ModalModel::decode(fe.layout.clone(), reduced(fe), bytes)
}

/// The modal model of `spec` from its finite elements.
pub fn build(spec: &CatenarySpec) -> Result<ModalModel, SpecError> {
    let fe = Arc::new(elements(spec)?);
    check_spans(&fe)?;
    let cutoff = spec.discretization.fe_modal_cutoff_hz;
    let most = max_cutoff_hz(&fe);
    if cutoff > most {
        return Err(SpecError {
            field: "discretization.fe_modal_cutoff_hz".into(),
            message: format!(
                "{} Hz is above the {most:.0} Hz that the {ELEMENT_LENGTH_M} m elements of this formulation resolve (the slowest wire's waves two elements long): lower the cut-off, or use the finite-element formulation (`--catenary-model fe`) with shorter elements",
                crate::limits::short(cutoff)
            ),
        });
    }
    let field_error = |message: String| SpecError { field: "discretization.fe_modal_cutoff_hz".into(), message };
    let comps = Components::new(&fe, COMPONENT_CUTOFF_FACTOR * cutoff).map_err(|e| field_error(format!("{cutoff} Hz: the component modes cannot be computed ({e})")))?;
    let size = comps.size();
    check_reduced(spec, size, fe.mesh.dofs + Grid::along(&fe.layout).n)?;
    let (omega, full) = comps.line_modes(fe.mesh.dofs, cutoff).map_err(|e| field_error(format!("{cutoff} Hz: the line's modes cannot be computed ({e})")))?;
    let columns = flexibility::dropper_columns(&fe);
    let (wr, shapes) = enrichment::dropper_modes(&fe, &omega, &full, &columns).map_err(|e| field_error(format!("{cutoff} Hz: the droppers' residual modes cannot be computed ({e})")))?;
    let (omega, full) = merge(fe.mesh.dofs, &omega, &full, &wr, &shapes);
    let k = omega.len();
    let row = |dof: usize| &full[dof * k..(dof + 1) * k];
    let layout = fe.layout.clone();
    let grid = Grid::along(&layout);
    let xs = grid.points();
    let grid_modes: Vec<f64> = xs
        .par_iter()
        .flat_map_iter(|&x| {
            let p = fe.mesh.point(WireId::Contact, x);
            let mut out = vec![0.0; k];
            for &(i, c) in p.terms() {
                out.iter_mut().zip(row(i)).for_each(|(o, v)| *o += c * v);
            }
            out
        })
        .collect();
    let dropper_modes: Vec<f64> = fe.dropper_dofs.iter().flat_map(|&(top, c)| row(c).iter().zip(row(top)).map(|(a, b)| a - b)).collect();
    let support_modes: Vec<f64> = fe.support_dofs.iter().flat_map(|&s| row(s).iter().copied()).collect();
    let grid_static: Vec<f64> = xs.iter().map(|&x| fe.static_height_m(x)).collect();
    let flexibility = flexibility::of_elements(&fe, &grid, &columns);
    drop(full);
    let st = &fe.statics;
    let statics = StaticState {
        dropper_tension_n: st.dropper_tension_n.clone(),
        dropper_length_m: st.dropper_length_m.clone(),
        dropper_stiffness_n_per_m: st.dropper_stiffness_n_per_m.clone(),
        supports: Vec::new(),
        anchor_reactions_n: [[0.0; 2]; 2],
        coefficients: [Vec::new(), Vec::new()],
    };
    let tables = ModalTables { omega, grid_modes, grid_static, dropper_modes, support_modes, flexibility };
    let rayleigh = [spec.damping.rayleigh_alpha_per_s, spec.damping.rayleigh_beta_s];
    Ok(ModalModel::from_tables(layout, statics, reduced(fe), tables, rayleigh, size, [0, 0]))
}

/// What the modes are modes of: the finite elements, whose statics the model keeps.
fn reduced(fe: Arc<FeModel>) -> Origin {
    Origin::Reduced { of: fe, formulation: crate::catenary::model::Formulation::FeModal }
}

/// The kept modes (row-major table) and further modes (one vector each) as one table, by
/// ascending frequency.
fn merge(dofs: usize, omega: &[f64], full: &[f64], more_omega: &[f64], more: &[Vec<f64>]) -> (Vec<f64>, Vec<f64>) {
    let (k, extra) = (omega.len(), more_omega.len());
    let mut order: Vec<usize> = (0..k + extra).collect();
    let w = |i: usize| if i < k { omega[i] } else { more_omega[i - k] };
    order.sort_by(|&a, &b| w(a).total_cmp(&w(b)));
    let kk = k + extra;
    let mut out = vec![0.0; dofs * kk];
    out.par_chunks_mut(kk).enumerate().for_each(|(i, r)| {
        for (p, &o) in order.iter().enumerate() {
            r[p] = if o < k { full[i * k + o] } else { more[o - k][i] };
        }
    });
    (order.iter().map(|&i| w(i)).collect(), out)
}
