//! The modal formulation's unknown loads of a step and their active set: the contacts and the
//! slack droppers as unknowns ([`Unknown`]) with the residual flexibility of the dropped modes
//! between them ([`Residuals`]), the screened dropper checks' decisions ([`verdict`],
//! [`taut_mask`]), and the joint solve of the active ones ([`Solve`], on
//! [`crate::catenary::load_law`]). [`super::stepping`] runs them each step.
use super::kernels::add_scaled_product;
use super::model::ModalModel;
use super::screen::round_up;
use super::stepping::Scratch;
use crate::catenary::load_law::{solve_active, Kind};
use crate::catenary::model::{PenaltyContact, PointForce};

/// Where an unknown's modal direction is kept.
#[derive(Clone, Copy)]
pub(super) enum ChiRef {
    /// This step's contact i (`Scratch::contact_chi`).
    Contact(usize),
    /// Dropper d's elongation pattern (the model's table).
    Dropper(usize),
}

#[inline]
pub(super) fn chi_of<'a>(r: ChiRef, model: &'a ModalModel, contact_chi: &'a [Vec<f64>]) -> &'a [f64] {
    match r {
        ChiRef::Contact(i) => &contact_chi[i],
        ChiRef::Dropper(d) => model.dropper_modes(d),
    }
}

/// One unknown load of the implicit solve.
pub(super) struct Unknown {
    /// Modal direction: load u puts u·χ into the modal load, and χ·η is its displacement.
    pub(super) chi: ChiRef,
    pub(super) kind: Kind,
    /// Its displacement under the free motion, χ·η_free.
    pub(super) free: f64,
    /// Flexibility to every earlier unknown and itself: the step's (χ_b·(r ∘ χ)) plus the
    /// residual static one of the dropped modes.
    pub(super) g: Vec<f64>,
    /// ‖r ∘ χ‖₂ rounded up: bounds how far a unit of this load moves the end state.
    pub(super) w_norm: f64,
}

impl Unknown {
    /// Flexibility between unknowns a and b.
    pub(super) fn flex(all: &[Unknown], a: usize, b: usize) -> f64 {
        if a >= b {
            all[a].g[b]
        } else {
            all[b].g[a]
        }
    }
}

/// The modal model's residual (dropped-mode) flexibilities of an unknown load's pattern.
pub(super) trait Residuals {
    /// Residual deflection of this unknown's pattern by given point forces on the contact wire, m.
    fn known_residual(&self, model: &ModalModel, forces: &[PointForce]) -> f64;
    /// Residual (dropped-mode) static flexibility between two unknown loads, m/N.
    fn residual(&self, model: &ModalModel, other: &Kind) -> f64;
}

impl Residuals for Kind {
    fn known_residual(&self, model: &ModalModel, forces: &[PointForce]) -> f64 {
        forces
            .iter()
            .map(|f| match *self {
                Kind::Contact { x_m: x, .. } => model.residual_contact_pair(x, f.x_m) * f.force_n,
                Kind::Dropper { d, .. } => model.residual_contact_dropper(f.x_m, d) * f.force_n,
            })
            .sum()
    }

    fn residual(&self, model: &ModalModel, other: &Kind) -> f64 {
        match (*self, *other) {
            (Kind::Contact { x_m: a, .. }, Kind::Contact { x_m: b, .. }) => model.residual_contact_pair(a, b),
            (Kind::Contact { x_m: x, .. }, Kind::Dropper { d, .. }) | (Kind::Dropper { d, .. }, Kind::Contact { x_m: x, .. }) => {
                model.residual_contact_dropper(x, d)
            }
            (Kind::Dropper { d, .. }, Kind::Dropper { d: e, .. }) => model.residual_dropper_pair(d, e),
        }
    }
}

/// The outcome of a screened check.
pub(super) enum Verdict {
    Slack,
    Taut,
    /// The interval straddles the threshold: compute the f64 value.
    Undecided,
}

impl Verdict {
    /// Slack (`Some(true)`), taut (`Some(false)`), or left to the f64 check (`None`).
    pub(super) fn slack(self) -> Option<bool> {
        match self {
            Verdict::Slack => Some(true),
            Verdict::Taut => Some(false),
            Verdict::Undecided => None,
        }
    }
}

/// Decide `t₀ − k·m < 0` for every m in [lo, hi] (after the same residual additions as the
/// plain check, applied to both ends: floating-point addition, multiplication by k > 0 and
/// subtraction from t₀ are monotone, so the plain check's value lies between the two results).
#[inline]
pub(super) fn verdict(lo: f64, hi: f64, kd: f64, t0: f64) -> Verdict {
    if !(kd > 0.0 && lo.is_finite() && hi.is_finite() && t0.is_finite()) {
        return Verdict::Undecided;
    }
    if !(t0 - kd * hi < 0.0) {
        Verdict::Taut
    } else if t0 - kd * lo < 0.0 {
        Verdict::Slack
    } else {
        Verdict::Undecided
    }
}

/// `matches!(verdict(lo, hi, kd, t0), Verdict::Taut)`, without branches.
#[inline]
pub(super) fn proven_taut(lo: f64, hi: f64, kd: f64, t0: f64) -> bool {
    (kd > 0.0) & lo.is_finite() & hi.is_finite() & t0.is_finite() & !(t0 - kd * hi < 0.0)
}

/// An interval [c − r, c + r] widened past the rounding of its own two ends.
#[inline]
pub(super) fn interval(c: f64, r: f64) -> (f64, f64) {
    let r = r * (1.0 + 1e-9) + 1e-14 * c.abs() + 1e-300;
    (c - r, c + r)
}

/// Whether the screened interval (c ± r) of dropper d's elongation in the free motion proves it
/// taut, with the f64 dot's own error (γ‖χ_d‖‖η_f‖) and the given forces' residual terms added as
/// the plain check adds them.
#[inline]
pub(super) fn screened_taut(model: &ModalModel, forces: &[PointForce], d: usize, c: f64, r: f64, eta_f_norm: f64) -> bool {
    let (t0, kd) = (model.statics.dropper_tension_n[d], model.statics.dropper_stiffness_n_per_m[d]);
    let screen = &model.screen;
    let (lo, hi) = interval(c, r + screen.g64 * screen.chi_norm[d] * eta_f_norm);
    let kr = Kind::Dropper { k: kd, t0, d }.known_residual(model, forces);
    proven_taut(lo + kr, hi + kr, kd, t0)
}

/// [`screened_taut`] for every dropper, into `out`.
pub(super) fn taut_mask(model: &ModalModel, forces: &[PointForce], c: &[f64], r: &[f64], eta_f_norm: f64, out: &mut Vec<bool>) {
    let nd = model.statics.dropper_tension_n.len();
    out.clear();
    if forces.is_empty() {
        // No given forces: the residual term is the empty sum, ±0, whose addition to an end
        // changes no verdict (t₀ − k·(±0) = t₀): left out, the loop runs over the arrays alone.
        out.resize(nd, false);
        let g = model.screen.g64 * eta_f_norm;
        taut_flags([&c[..nd], &r[..nd], &model.screen.chi_norm[..nd], &model.statics.dropper_tension_n[..nd], &model.statics.dropper_stiffness_n_per_m[..nd]], g, out);
    } else {
        out.extend((0..nd).map(|d| screened_taut(model, forces, d, c[d], r[d], eta_f_norm)));
    }
}

crate::catenary::modal::kernels::multiversion! {
    /// `out[d]`: whether c ± (r + g‖χ‖) proves dropper d taut (`cols`: c, r, ‖χ‖, t₀, k per
    /// dropper) — the loop of [`taut_mask`] without given forces, in vector lanes.
    pub(super) fn taut_flags(cols: [&[f64]; 5], g: f64, out: &mut [bool]) {
        let n = out.len();
        let [c, r, cn, ts, ks] = cols.map(|x| &x[..n]);
        for d in 0..n {
            let (lo, hi) = interval(c[d], r[d] + g * cn[d]);
            out[d] = proven_taut(lo, hi, ks[d], ts[d]);
        }
    }
}


/// The free motion of a step as the dropper checks read it.
pub(super) struct FreeMotion<'a> {
    /// η_free.
    pub(super) eta: &'a [f64],
    /// ‖η_free‖₂, rounded up.
    pub(super) norm: f64,
    /// Whether the checks are screened this step.
    pub(super) screened: bool,
}

/// The unknown loads of one step and their active set (phase 3 of [`Catenary::advance`]).
pub(super) struct Solve {
    pub(super) unknowns: Vec<Unknown>,
    /// Per unknown: whether its load is active, and its value.
    pub(super) active: Vec<bool>,
    pub(super) u: Vec<f64>,
    /// Positions of the loads (contacts, given forces, slack droppers).
    pub(super) load_x: Vec<f64>,
    /// The active unknowns of the last solve. The end state of the last solve is η_free plus
    /// their loads (materialized in `Scratch::eta_end` only when an f64 check needs it).
    pub(super) act: Vec<usize>,
    pub(super) eta_end_valid: bool,
    /// Bound of ‖η_end − η_free‖.
    pub(super) delta: f64,
    /// Droppers within [`RECHECK_DISTANCE_M`] of the first `marked` loads are marked, all within
    /// `near_lo..near_hi`.
    pub(super) marked: usize,
    pub(super) near_lo: usize,
    pub(super) near_hi: usize,
}

impl Solve {
    /// The contacts as the first unknowns, none active yet (the vectors reused from `sc`).
    pub(super) fn new(sc: &mut Scratch, unknowns: Vec<Unknown>, contacts: &[PenaltyContact], forces: &[PointForce], nd: usize) -> Self {
        sc.is_unknown.clear();
        sc.is_unknown.resize(nd, false);
        let mut active = std::mem::take(&mut sc.active);
        active.clear();
        active.resize(unknowns.len(), false);
        let mut u = std::mem::take(&mut sc.u);
        u.clear();
        u.resize(unknowns.len(), 0.0);
        let mut load_x = std::mem::take(&mut sc.load_x);
        load_x.clear();
        load_x.extend(contacts.iter().map(|c| c.x_m).chain(forces.iter().map(|f| f.x_m)));
        let mut act = std::mem::take(&mut sc.act);
        act.clear();
        Solve { unknowns, active, u, load_x, act, eta_end_valid: false, delta: 0.0, marked: 0, near_lo: nd, near_hi: 0 }
    }

    /// Check every unknown against the current end state (its own and the others' loads): a
    /// load that pulls leaves the active set, an unloaded one that its law wants enters it.
    /// Returns whether the set changed.
    pub(super) fn update_active(&mut self) -> bool {
        let mut changed = false;
        let (unknowns, active, u) = (&self.unknowns, &mut self.active, &self.u);
        for a in 0..unknowns.len() {
            let m = unknowns[a].free + (0..unknowns.len()).filter(|&b| active[b]).map(|b| Unknown::flex(unknowns, a, b) * u[b]).sum::<f64>();
            let ua = if active[a] { u[a] } else { 0.0 };
            let unloaded = unknowns[a].kind.law().unloaded(m);
            if active[a] && ua < 0.0 {
                active[a] = false;
                changed = true;
            } else if !active[a] && unloaded {
                active[a] = true;
                changed = true;
            }
        }
        changed
    }

    /// Solve the active loads together ([`solve_active`]); `plain`: the plain check reads the end
    /// state after every solve, so it is materialized at once.
    pub(super) fn solve(&mut self, model: &ModalModel, sc: &mut Scratch, resp: &[f64], eta_f: &[f64], eta_f_norm: f64, plain: bool) {
        self.act.clear();
        self.act.extend((0..self.unknowns.len()).filter(|&a| self.active[a]));
        let n = self.act.len();
        let unknowns = &self.unknowns;
        solve_active(&self.act, |a, b| Unknown::flex(unknowns, a, b), |a| (unknowns[a].kind.law(), unknowns[a].free), &mut self.u);
        self.eta_end_valid = false;
        if plain {
            self.materialize_end(model, sc, resp, eta_f);
        }
        // ‖eta_end − eta_f‖ ≤ Σ|u_a|‖r∘χ_a‖(1 + γ) + γ‖eta_f‖, γ = γ(n + 2) of the sums per mode.
        let gam = (n + 2) as f64 * f64::EPSILON / (1.0 - (n + 2) as f64 * f64::EPSILON);
        let s: f64 = self.act.iter().map(|&ai| self.u[ai].abs() * self.unknowns[ai].w_norm).sum();
        self.delta = round_up(s * (1.0 + gam) + gam * eta_f_norm);
    }

    /// η_end = η_free + Σ u_a (r ∘ χ_a) over the active loads of the last solve, into
    /// `sc.eta_end`.
    pub(super) fn materialize_end(&mut self, model: &ModalModel, sc: &mut Scratch, resp: &[f64], eta_f: &[f64]) {
        sc.eta_end.clear();
        sc.eta_end.extend_from_slice(eta_f);
        for &ai in &self.act {
            add_scaled_product(self.u[ai], resp, chi_of(self.unknowns[ai].chi, model, &sc.contact_chi), &mut sc.eta_end);
        }
        self.eta_end_valid = true;
    }
}
