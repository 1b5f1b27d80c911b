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
//! m_a = b_aᵀ q_free + Σ_b (b_aᵀ g_b + R_ab) u_b + Σ_f R_af F_f, R the static flexibility that a
//! reduced basis of the elements leaves out between two sites ([`Influence::residual`]: none in
//! the elements' own unknowns; the component modes': [`crate::catenary::components::residual`]),
//! F_f the step's given forces; and the active ones satisfy
//!   contact: m_a + u_a/k_c = z − y_static,   dropper: m_a − u_a/k = T₀/k
//! — a small dense system ([`crate::catenary::load_law::solve_active`], shared with the modal
//! model), with an active-set iteration (contacts that would pull, droppers that slacken or
//! tighten again). Every sum runs in a fixed order: the same inputs give the same bits.
//!
//! Where a dropper's pattern is long (a reduced basis: a span's modes), its flexibility to each
//! load is first bounded, |bᵀg| ≤ ‖b‖₂ ‖g over b's hull‖₂ ([`PatternBound`]), and the dropper
//! passed over when its tension stays positive for any flexibilities within their bounds, with
//! room for rounding: the same decision as the exact sum, so the same bits.
use super::newmark::Column;
use crate::catenary::modal::kernels::dot;
use crate::catenary::model::PenaltyContact;
use crate::catenary::load_law::{solve_active, Kind};
use std::borrow::Cow;

/// A load pattern b over the unknowns: a few scattered terms, then a dense run of consecutive
/// unknowns (the finite elements' patterns are a few nodal terms; a reduced basis adds one
/// span's modal coordinates as the run).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Pattern {
    /// (unknown, weight), summed in this order.
    pub terms: Vec<(usize, f64)>,
    /// First unknown of the run.
    pub run_start: usize,
    pub run: Vec<f64>,
}

impl Pattern {
    /// Only scattered terms.
    pub fn terms(terms: Vec<(usize, f64)>) -> Self {
        Pattern { terms, run_start: 0, run: Vec::new() }
    }

    /// bᵀ v: the terms in order, then the run.
    pub fn dot(&self, v: &[f64]) -> f64 {
        let s: f64 = self.terms.iter().map(|&(i, c)| c * v[i]).sum();
        if self.run.is_empty() {
            return s;
        }
        s + dot(&self.run, &v[self.run_start..self.run_start + self.run.len()])
    }

    /// bᵀ c for a column c (zero outside its entries).
    pub fn dot_col(&self, c: &Column) -> f64 {
        let s: f64 = self.terms.iter().map(|&(i, w)| w * c.at(i)).sum();
        if self.run.is_empty() {
            return s;
        }
        let (a, e) = (self.run_start.max(c.start), (self.run_start + self.run.len()).min(c.end()));
        if a >= e {
            return s;
        }
        s + dot(&self.run[a - self.run_start..e - self.run_start], &c.values[a - c.start..e - c.start])
    }
}

/// What bounds bᵀc for any column c: b's hull (every unknown it weighs lies in lo..hi) and its
/// 2-norm, so that |bᵀc| ≤ ‖b‖₂ ‖c over lo..hi‖₂ (Cauchy–Schwarz).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PatternBound {
    pub lo: usize,
    pub hi: usize,
    pub norm: f64,
}

impl PatternBound {
    pub fn of(b: &Pattern) -> Self {
        let run_end = b.run_start + b.run.len();
        let lo = b.terms.iter().map(|t| t.0).chain((!b.run.is_empty()).then_some(b.run_start)).min().unwrap_or(0);
        let hi = b.terms.iter().map(|t| t.0 + 1).chain((!b.run.is_empty()).then_some(run_end)).max().unwrap_or(0);
        let norm = (b.terms.iter().map(|t| t.1 * t.1).sum::<f64>() + b.run.iter().map(|v| v * v).sum::<f64>()).sqrt();
        PatternBound { lo, hi, norm }
    }
}

/// Entries of a column per block of [`ColumnNorms`].
const NORM_BLOCK: usize = 16;

/// A column's sums of squares per block of [`NORM_BLOCK`] unknowns: an upper bound of its
/// 2-norm over any range in a few additions.
struct ColumnNorms {
    /// The unknown the first block starts at (the column's start).
    start: usize,
    squares: Vec<f64>,
}

impl ColumnNorms {
    fn new(c: &Column) -> Self {
        ColumnNorms { start: c.start, squares: block_squares(&c.values) }
    }

    /// At least ‖c over lo..hi‖₂: the blocks that meet the range, rounding allowed for.
    fn over(&self, lo: usize, hi: usize) -> f64 {
        let first = lo.saturating_sub(self.start) / NORM_BLOCK;
        let last = (hi.saturating_sub(self.start)).div_ceil(NORM_BLOCK).min(self.squares.len());
        if first >= last {
            return 0.0;
        }
        (self.squares[first..last].iter().sum::<f64>() * (1.0 + 1e-12)).sqrt()
    }
}

crate::catenary::modal::kernels::multiversion! {
    /// Σ v² over each block of [`NORM_BLOCK`] entries of `v`, in lanes (the order of a bound's
    /// sum is free: it only bounds).
    fn block_squares(v: &[f64]) -> Vec<f64> {
        v.chunks(NORM_BLOCK)
            .map(|b| {
                let mut lanes = [0.0f64; 4];
                let mut quads = b.chunks_exact(4);
                for q in &mut quads {
                    for l in 0..4 {
                        lanes[l] += q[l] * q[l];
                    }
                }
                lanes.iter().sum::<f64>() + quads.remainder().iter().map(|x| x * x).sum::<f64>()
            })
            .collect()
    }
}

struct Unknown<'a, S> {
    /// The load pattern b.
    b: Pattern,
    site: S,
    /// K_eff⁻¹ b.
    col: Cow<'a, Column>,
    kind: Kind,
    /// bᵀ q_free.
    free: f64,
    /// bᵀ g of every earlier unknown and itself.
    g: Vec<f64>,
}

impl<'a, S> Unknown<'a, S> {
    /// With g against every earlier unknown and itself: bᵀ K_eff⁻¹ b' plus the residual; the
    /// free displacement with the residual of the given forces `held`.
    fn new<I: Influence<Site = S>>(b: Pattern, col: Cow<'a, Column>, kind: Kind, q_free: &[f64], held: &[(S, f64)], earlier: &[Unknown<'a, S>], step: &I) -> Self {
        let site = step.site(&kind);
        let mut g: Vec<f64> = earlier.iter().map(|e| b.dot_col(&e.col) + step.residual(&site, &e.site)).collect();
        g.push(b.dot_col(&col) + step.residual(&site, &site));
        let free = b.dot(q_free) + held_residual(step, &site, held);
        Unknown { free, b, site, col, kind, g }
    }

    fn flex(all: &[Unknown<S>], a: usize, b: usize) -> f64 {
        if a >= b {
            all[a].g[b]
        } else {
            all[b].g[a]
        }
    }
}

/// What the active set needs of a step's factored K_eff: each dropper's influence column, and
/// the static flexibility that a reduced basis leaves out between two unknown loads.
pub trait Influence {
    /// Where an unknown load acts, as [`Influence::residual`] reads it.
    type Site;
    /// K_eff⁻¹ b of dropper d's pattern b ([`DropperLaw::patterns`]).
    fn dropper_column(&self, d: usize) -> &Column;
    fn site(&self, kind: &Kind) -> Self::Site;
    /// The site of a given force on the contact wire at x.
    fn point_site(&self, x_m: f64) -> Self::Site;
    /// The quasi-static displacement at site a per unit load at site b through what the basis
    /// leaves out (symmetric; none for the finite elements' own unknowns), m/N.
    fn residual(&self, a: &Self::Site, b: &Self::Site) -> f64;
}

/// The quasi-static displacement at `site` of the given forces `held` through what the basis
/// leaves out, m (nothing without given forces).
pub fn held_residual<I: Influence>(step: &I, site: &I::Site, held: &[(I::Site, f64)]) -> f64 {
    held.iter().map(|(h, f)| f * step.residual(site, h)).sum()
}

/// The droppers as the active set sees them.
pub struct DropperLaw<'a> {
    /// Each dropper's elongation q_C − q_M as a pattern over the unknowns, (unknown, weight):
    /// the two nodal unknowns (+1, −1) of the finite elements, the rows of both wires' unknowns
    /// in a reduced basis.
    pub patterns: &'a [Pattern],
    pub stiffness: &'a [f64],
    pub tension0: &'a [f64],
    /// false: linear springs, never slack.
    pub tension_only: bool,
    /// Each pattern's [`PatternBound`], to pass over the droppers that no load of the step can
    /// slacken without their flexibilities to the loads (long patterns: a reduced basis); None:
    /// every dropper's flexibilities are computed (a dropper's two nodal unknowns).
    pub bounds: Option<&'a [PatternBound]>,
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
/// load patterns and columns (as [`super::newmark::Stepper::point`] gives them) and static wire
/// heights; `held`: the step's given forces at their sites.
pub fn solve<I: Influence>(
    stepper: &I,
    q_free: Vec<f64>,
    contacts: &[PenaltyContact],
    contact_loads: Vec<(Pattern, Column)>,
    static_heights: &[f64],
    held: &[(I::Site, f64)],
    droppers: &DropperLaw,
) -> Solution {
    let mut unknowns: Vec<Unknown<I::Site>> = Vec::new();
    for (i, ((c, (b, col)), &y0)) in contacts.iter().zip(contact_loads).zip(static_heights).enumerate() {
        let kind = Kind::Contact { k: c.stiffness_n_per_m, gap0: c.z_m - y0, index: i, x_m: c.x_m };
        let un = Unknown::new(b, Cow::Owned(col), kind, &q_free, held, &unknowns, stepper);
        unknowns.push(un);
    }
    let nd = droppers.patterns.len();
    let mut is_unknown = vec![false; nd];
    // each dropper's free elongation and site, once per solve (the same bits every iteration),
    // and its flexibility to each unknown when first needed
    let free: Vec<(f64, I::Site)> = if droppers.tension_only {
        (0..nd)
            .map(|d| {
                let site = stepper.site(&Kind::Dropper { k: droppers.stiffness[d], t0: droppers.tension0[d], d });
                (droppers.patterns[d].dot(&q_free) + held_residual(stepper, &site, held), site)
            })
            .collect()
    } else {
        Vec::new()
    };
    let mut flex: Vec<Vec<Option<f64>>> = vec![Vec::new(); free.len()];
    // each unknown's column norms, when a dropper's screen first needs them
    let mut norms: Vec<Option<ColumnNorms>> = Vec::new();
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
        norms.resize_with(unknowns.len(), || None);
        for (d, (m0, site)) in free.iter().enumerate() {
            if is_unknown[d] {
                continue;
            }
            let pattern = &droppers.patterns[d];
            let (k, t0) = (droppers.stiffness[d], droppers.tension0[d]);
            let loaded = |b: usize| active[b] && u[b] != 0.0;
            if let Some(bounds) = droppers.bounds {
                // taut for any flexibilities within their bounds, with room for rounding: then
                // taut in the exact sum too (the same decision, the same bits)
                let pb = bounds[d];
                let mut reach = 0.0;
                for (b, un) in unknowns.iter().enumerate().filter(|&(b, _)| loaded(b)) {
                    let g = match flex[d].get(b).copied().flatten() {
                        Some(g) => g.abs(),
                        None => pb.norm * norms[b].get_or_insert_with(|| ColumnNorms::new(&un.col)).over(pb.lo, pb.hi) + stepper.residual(site, &un.site).abs(),
                    };
                    reach += u[b].abs() * g;
                }
                let (lo, scale) = (t0 - k * (m0 + reach), t0.abs() + k * (m0.abs() + reach));
                if lo > 1e-9 * scale {
                    continue;
                }
            }
            let fd = &mut flex[d];
            fd.resize(unknowns.len(), None);
            let mut m = *m0;
            for (b, un) in unknowns.iter().enumerate().filter(|&(b, _)| loaded(b)) {
                let g = *fd[b].get_or_insert_with(|| pattern.dot_col(&un.col) + stepper.residual(site, &un.site));
                m += u[b] * g;
            }
            if t0 - k * m < 0.0 {
                is_unknown[d] = true;
                let un = Unknown::new(pattern.clone(), Cow::Borrowed(stepper.dropper_column(d)), Kind::Dropper { k, t0, d }, &q_free, held, &unknowns, stepper);
                unknowns.push(un);
                active.push(true);
                u.push(0.0);
                changed = true;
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
    // each contact's pattern in the end state, with the residual of every load on it
    let contact_displacement_m = unknowns
        .iter()
        .filter(|un| matches!(un.kind, Kind::Contact { .. }))
        .map(|un| {
            let loads = unknowns.iter().zip(&active).zip(&u).filter(|((_, &on), &ub)| on && ub != 0.0);
            un.b.dot(&q) + loads.map(|((o, _), &ub)| ub * stepper.residual(&un.site, &o.site)).sum::<f64>() + held_residual(stepper, &un.site, held)
        })
        .collect();
    Solution { q, contact_force_n, contact_displacement_m, dropper_loads, slack }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_chacha::rand_core::{RngCore, SeedableRng};

    #[test]
    fn the_pattern_bound_holds_for_any_column() {
        // |bᵀc| ≤ ‖b‖₂ · (c's norm over b's hull), for scattered terms and a run placed anywhere
        // against the column (inside, across either end, outside)
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut uniform = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0;
        let mut tightest = 0.0f64;
        for case in 0..400 {
            let n = 300;
            let start = case % 97;
            let c = Column { start, values: (0..150 + case % 50).map(|_| uniform()).collect() };
            let run_start = (case * 7) % 250;
            let run: Vec<f64> = (0..(case % 40)).map(|_| uniform()).collect();
            let terms: Vec<(usize, f64)> = (0..case % 5).map(|t| ((case * 13 + t * 31) % n, uniform())).collect();
            let b = Pattern { terms, run_start, run };
            let exact = b.dot_col(&c).abs();
            let bound = PatternBound::of(&b);
            let most = bound.norm * ColumnNorms::new(&c).over(bound.lo, bound.hi);
            assert!(exact <= most, "case {case}: |bᵀc| = {exact} above its bound {most}");
            if most > 0.0 {
                tightest = tightest.max(exact / most);
            }
        }
        assert!(tightest > 0.5, "the bound is never near the value ({tightest}): the test reaches no tight case");
    }
}
