//! The full static flexibility of the finite-element line (all droppers taut), on the tables of
//! [`Flexibility`]: columns of K⁻¹ for the loads the time stepping solves for.
//! - contact point x to contact point y: F(x, y) = N(y)ᵀ K⁻¹ N(x), N the Hermite weights of a
//!   point load on the contact wire ([`crate::catenary::fe::mesh::Mesh::point`]);
//! - contact point x to dropper d: F(x, d) = N(x)ᵀ K⁻¹ b_d, b_d = e_C − e_M the dropper's
//!   elongation pattern (its lower unknown less its upper one);
//! - dropper d to dropper e: F(d, e) = b_eᵀ K⁻¹ b_d.
//!
//! The sine series reach the same quantities through their spring network
//! ([`Flexibility::of_network`]); on a line both carry, the two agree to the FE's discretization.
use crate::catenary::fe::FeModel;
use crate::catenary::line::layout::WireId;
use crate::catenary::modal::model::Grid;
use crate::catenary::modal::residual::{dropper_reach, pair_offsets, Flexibility};
use rayon::prelude::*;

/// Right-hand sides solved together.
const BLOCK: usize = 32;

/// K⁻¹ x for a block of loads, each a list of (unknown, value): the solutions, one after another.
fn solve_loads(fe: &FeModel, loads: &[Vec<(usize, f64)>]) -> Vec<f64> {
    let n = fe.mesh.dofs;
    let mut x = vec![0.0; n * loads.len()];
    for (j, l) in loads.iter().enumerate() {
        for &(i, c) in l {
            x[j * n + i] += c;
        }
    }
    fe.static_stepper().solve_block_in_place(&mut x);
    x
}

/// K⁻¹ b_d of every dropper d, b_d = e_C − e_M (the static response to a unit pair of loads
/// stretching it), each a vector over the FE unknowns.
pub fn dropper_columns(fe: &FeModel) -> Vec<Vec<f64>> {
    let n = fe.mesh.dofs;
    let patterns: Vec<Vec<(usize, f64)>> = fe.dropper_dofs.iter().map(|&(top, c)| vec![(c, 1.0), (top, -1.0)]).collect();
    patterns.par_chunks(BLOCK).flat_map_iter(|loads| solve_loads(fe, loads).chunks_exact(n).map(<[f64]>::to_vec).collect::<Vec<_>>()).collect()
}

/// [`Flexibility`] of `fe` on `grid`; `columns`: [`dropper_columns`].
pub fn of_elements(fe: &FeModel, grid: &Grid, columns: &[Vec<f64>]) -> Flexibility {
    let mesh = &fe.mesh;
    let n = mesh.dofs;
    let xs = grid.points();

    // Dropper patterns: F(d, e) and F(x, d).
    let dropper_pair: Vec<f64> = columns.iter().flat_map(|col| fe.dropper_dofs.iter().map(move |&(top, c)| col[c] - col[top])).collect();
    let contact_dropper: Vec<(usize, Vec<f64>)> = columns
        .par_iter()
        .enumerate()
        .map(|(d, col)| {
            let (lo, hi) = dropper_reach(grid, fe.layout.droppers[d].x_m);
            (lo, (lo..=hi).map(|g| mesh.eval(col, WireId::Contact, xs[g])).collect())
        })
        .collect();

    // Contact point to contact point, for offsets up to the reach.
    let offsets = pair_offsets(grid);
    let gn = grid.n;
    let rows: Vec<f64> = (0..gn)
        .collect::<Vec<_>>()
        .par_chunks(BLOCK)
        .flat_map_iter(|gs| {
            let loads: Vec<Vec<(usize, f64)>> = gs.iter().map(|&g| mesh.point(WireId::Contact, xs[g]).terms().to_vec()).collect();
            let u = solve_loads(fe, &loads);
            let mut out = vec![0.0; gs.len() * offsets];
            for (j, &g) in gs.iter().enumerate() {
                let col = &u[j * n..(j + 1) * n];
                for o in 0..offsets.min(gn - g) {
                    out[j * offsets + o] = mesh.eval(col, WireId::Contact, xs[g + o]);
                }
            }
            out
        })
        .collect();
    Flexibility { dropper_pair, contact_dropper, contact_pair: rows, offsets }
}
