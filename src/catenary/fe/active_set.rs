//! The unknown loads at the end of a step, solved together: the same laws as the modal model
//! ([`crate::catenary::modal::stepping`]), on the FE influence columns.
//!
//! - Penalty contact at x: F = k_c max(0, z − y_C(x)), compression only, y_C(x) = bᵀq with b the
//!   Hermite weights of x's element.
//! - Dropper in tension only: tension T₀ − k (q_C − q_M) at its node; when it would turn negative
//!   the dropper gets the load u = k (q_C − q_M) − T₀ (up on the contact wire, down on the
//!   messenger) that cancels its spring and its static tension.
//!
//! With q = q_free + Σ u_b g_b (g_b = K_eff⁻¹ b_b), each unknown's displacement is
//! m_a = b_aᵀ q_free + Σ_b (b_aᵀ g_b) u_b, and the active ones satisfy
//!   contact: m_a + u_a/k_c = z − y_static,   dropper: m_a − u_a/k = T₀/k
//! — a small dense system ([`crate::catenary::load_law::solve_active`], shared with the modal
//! model), with an active-set iteration (contacts that would pull, droppers that slacken or
//! tighten again). Every sum runs in a fixed order: the same inputs give the same bits.
use super::newmark::Column;
use crate::catenary::model::PenaltyContact;
use crate::catenary::load_law::{solve_active, Kind};
use std::borrow::Cow;

struct Unknown<'a> {
    /// The load pattern b: (unknown, weight).
    b: Vec<(usize, f64)>,
    /// K_eff⁻¹ b.
    col: Cow<'a, Column>,
    kind: Kind,
    /// bᵀ q_free.
    free: f64,
    /// bᵀ g of every earlier unknown and itself.
    g: Vec<f64>,
}

fn dot_b(b: &[(usize, f64)], v: &[f64]) -> f64 {
    b.iter().map(|&(i, c)| c * v[i]).sum()
}

fn dot_col(b: &[(usize, f64)], v: &Column) -> f64 {
    b.iter().map(|&(i, c)| c * v.at(i)).sum()
}

impl<'a> Unknown<'a> {
    fn new(b: Vec<(usize, f64)>, col: Cow<'a, Column>, kind: Kind, q_free: &[f64], earlier: &[Unknown<'a>]) -> Self {
        let mut g: Vec<f64> = earlier.iter().map(|e| dot_col(&b, &e.col)).collect();
        g.push(dot_col(&b, &col));
        Unknown { free: dot_b(&b, q_free), b, col, kind, g }
    }

    fn flex(all: &[Unknown], a: usize, b: usize) -> f64 {
        if a >= b {
            all[a].g[b]
        } else {
            all[b].g[a]
        }
    }
}

/// What the active set needs of a step's factored K_eff: each dropper's influence column.
pub trait Influence {
    /// K_eff⁻¹ b of dropper d's pattern b ([`DropperLaw::patterns`]).
    fn dropper_column(&self, d: usize) -> &Column;
}

/// The droppers as the active set sees them.
pub struct DropperLaw<'a> {
    /// Each dropper's elongation q_C − q_M as a pattern over the unknowns, (unknown, weight):
    /// the two nodal unknowns (+1, −1) of the finite elements, the rows of both wires' unknowns
    /// in a reduced basis.
    pub patterns: &'a [Vec<(usize, f64)>],
    pub stiffness: &'a [f64],
    pub tension0: &'a [f64],
    /// false: linear springs, never slack.
    pub tension_only: bool,
}

/// The end of a step.
pub struct Solution {
    pub q: Vec<f64>,
    /// Per contact: force (≥ 0) and the wire's displacement under it (bᵀq).
    pub contact_force_n: Vec<f64>,
    pub contact_displacement_m: Vec<f64>,
    /// Cancelling load of each dropper (0 when taut), N.
    pub dropper_loads: Vec<f64>,
    pub slack: usize,
}

/// Solve the unknown loads of a step whose free end state is `q_free`: `contacts` with their
/// load patterns and columns (as [`super::newmark::Stepper::point`] gives them) and static wire heights.
pub fn solve(
    stepper: &impl Influence,
    q_free: Vec<f64>,
    contacts: &[PenaltyContact],
    contact_loads: Vec<(Vec<(usize, f64)>, Column)>,
    static_heights: &[f64],
    droppers: &DropperLaw,
) -> Solution {
    let mut unknowns: Vec<Unknown> = Vec::new();
    for (i, ((c, (b, col)), &y0)) in contacts.iter().zip(contact_loads).zip(static_heights).enumerate() {
        let kind = Kind::Contact { k: c.stiffness_n_per_m, gap0: c.z_m - y0, index: i, x_m: c.x_m };
        let un = Unknown::new(b, Cow::Owned(col), kind, &q_free, &unknowns);
        unknowns.push(un);
    }
    let nd = droppers.patterns.len();
    let mut is_unknown = vec![false; nd];
    let mut active = vec![false; unknowns.len()];
    let mut u = vec![0.0; unknowns.len()];
    for _ in 0..50 {
        let mut changed = false;
        for a in 0..unknowns.len() {
            let m = unknowns[a].free + (0..unknowns.len()).filter(|&b| active[b]).map(|b| Unknown::flex(&unknowns, a, b) * u[b]).sum::<f64>();
            let unloaded = unknowns[a].kind.law().unloaded(m);
            if active[a] && u[a] < 0.0 {
                active[a] = false;
                changed = true;
            } else if !active[a] && unloaded {
                active[a] = true;
                changed = true;
            }
        }
        if droppers.tension_only {
            for d in 0..nd {
                if is_unknown[d] {
                    continue;
                }
                let pattern = &droppers.patterns[d];
                let mut m = dot_b(pattern, &q_free);
                for (b, un) in unknowns.iter().enumerate() {
                    if active[b] && u[b] != 0.0 {
                        m += u[b] * dot_col(pattern, &un.col);
                    }
                }
                let (k, t0) = (droppers.stiffness[d], droppers.tension0[d]);
                if t0 - k * m < 0.0 {
                    is_unknown[d] = true;
                    let b = pattern.clone();
                    let un = Unknown::new(b, Cow::Borrowed(stepper.dropper_column(d)), Kind::Dropper { k, t0, d }, &q_free, &unknowns);
                    unknowns.push(un);
                    active.push(true);
                    u.push(0.0);
                    changed = true;
                }
            }
        }
        if !changed {
            break;
        }
        let act: Vec<usize> = (0..unknowns.len()).filter(|&a| active[a]).collect();
        solve_active(&act, |a, b| Unknown::flex(&unknowns, a, b), |a| (unknowns[a].kind.law(), unknowns[a].free), &mut u);
    }

    // The end state.
    let mut q = q_free;
    let mut contact_force_n = vec![0.0; contacts.len()];
    let mut dropper_loads = vec![0.0; nd];
    let mut slack = 0;
    for (a, un) in unknowns.iter().enumerate() {
        let ua = if active[a] { u[a] } else { 0.0 };
        if ua != 0.0 {
            un.col.add_to(ua, &mut q);
        }
        match un.kind {
            Kind::Contact { index, .. } => contact_force_n[index] = ua,
            Kind::Dropper { d, .. } => {
                if ua > 0.0 {
                    dropper_loads[d] = ua;
                    slack += 1;
                }
            }
        }
    }
    let contact_displacement_m = unknowns.iter().filter(|un| matches!(un.kind, Kind::Contact { .. })).map(|un| dot_b(&un.b, &q)).collect();
    Solution { q, contact_force_n, contact_displacement_m, dropper_loads, slack }
}
