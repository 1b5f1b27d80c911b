//! The modal catenary in time: explicit state, one step at a time.
//!
//! Between steps the state is the modal displacement η and velocity η̇. A step integrates every
//! kept mode exactly ([`super::integrator`]) under a load that varies linearly over the step
//! (first-order hold): the loads that depend on the motion go from their values at the start of
//! the step (the last step's solution) to their values at its end, which are solved implicitly,
//! together:
//! - penalty contact at each collector strip, F = k_c max(0, z − y_C(x)), compression only;
//! - droppers in tension only: a dropper whose tension T₀ − k e would turn negative gets the
//!   load that cancels its spring (an active set over the droppers).
//!
//! Every unknown load also deflects every other one's point quasi-statically through the modes
//! above the cut-off ([`super::residual`]: contact ↔ contact, contact ↔ dropper, dropper ↔
//! dropper), so the model has the full series' static flexibility between all of them: settled
//! under a constant force it reproduces the exact tension-only network statics. Given point
//! forces are held constant over the step. The order of every sum is fixed: the same inputs give
//! the same bits.
use crate::catenary::modal::integrator::ModeStep;
use crate::catenary::line::layout::Layout;
use crate::catenary::load_law::Kind;
use crate::catenary::model::{CatenaryModel, CatenaryState, Formulation, PenaltyContact, PointForce};
use crate::catenary::modal::diagnostics::{CheckCounts, CheckMode, StepProfile};
use crate::catenary::modal::model::ModalModel;
use crate::catenary::modal::kernels::{axpy, commit, contact_unknown, dist2, dot, dot_rows, free_step, mul_into};
use crate::catenary::modal::screen::{round_up, ScreenReference};
use crate::catenary::modal::active_set::{chi_of, interval, screened_taut, taut_mask, verdict, ChiRef, FreeMotion, Residuals, Solve, Unknown};
use std::sync::Arc;

/// The modal catenary's state and scratch space.
#[derive(Clone)]
pub struct Catenary {
    model: Arc<ModalModel>,
    eta: Vec<f64>,
    vel: Vec<f64>,
    /// Cancelling load of each dropper at the end of the last step (0 when taut), N.
    dropper_loads: Vec<f64>,
    /// The droppers whose `dropper_loads` entry is not 0, ascending (kept with it by
    /// [`Catenary::index_loaded`]).
    loaded: Vec<usize>,
    /// Positions of the last step's contacts, m.
    contact_x: Vec<f64>,
    /// Contact forces found in the last step (one per contact), N.
    contact_forces: Vec<f64>,
    /// Wire heights under each contact at the end of the last step, m.
    contact_heights: Vec<f64>,
    /// The given point forces of the last step (they deflect the wire through the dropped
    /// modes too).
    held: Vec<PointForce>,
    /// Step coefficients of the last few distinct dt, most recent last (a master whose clock
    /// counts whole nanoseconds, like libcosim, passes steps that differ by an ulp now and then).
    steps: Vec<(f64, Propagator)>,
    slack_count: usize,
    /// Droppers carry no compression (the default); false makes them linear springs.
    pub tension_only: bool,
    check_mode: CheckMode,
    counts: CheckCounts,
    profile: Option<StepProfile>,
    scratch: Scratch,
    uplift_ref: UpliftReference,
    dropper_x: DropperPositions,
}

/// The droppers' positions along the line, in one array (the check loop's scan over them reads
/// nothing else), m.
#[derive(Clone, Default)]
struct DropperPositions {
    x_m: Vec<f64>,
    /// Whether `x_m` ascends (then the droppers near a point are one range of indices). A
    /// validated description always gives ascending positions (each dropper strictly inside its
    /// span after the one before it, `CatenarySpec::validate`): the per-dropper scan is kept for
    /// a layout that breaks that, where bisection would silently miss droppers.
    ascending: bool,
}

impl DropperPositions {
    fn new(layout: &Layout) -> Self {
        let x_m: Vec<f64> = layout.droppers.iter().map(|d| d.x_m).collect();
        let ascending = x_m.windows(2).all(|w| w[0] <= w[1]);
        DropperPositions { x_m, ascending }
    }

    /// Sets `near[d]` for every dropper with |x_d − x| ≤ [`RECHECK_DISTANCE_M`] and returns a
    /// range of indices that holds them all. With the positions ascending, fl(x_d − x) ascends
    /// too (rounding is monotone), so the droppers within reach are the range between the first
    /// with fl(x_d − x) ≥ −R and the first with fl(x_d − x) > R: the same set as testing each.
    fn mark_near(&self, x: f64, near: &mut [bool]) -> (usize, usize) {
        let r = RECHECK_DISTANCE_M;
        if self.ascending {
            let lo = self.x_m.partition_point(|&xd| xd - x < -r);
            let hi = self.x_m.partition_point(|&xd| xd - x <= r).max(lo);
            near[lo..hi].iter_mut().for_each(|f| *f = true);
            (lo, hi)
        } else {
            for (flag, &xd) in near.iter_mut().zip(&self.x_m) {
                *flag |= (xd - x).abs() <= r;
            }
            (0, self.x_m.len())
        }
    }
}

/// The kept modes' uplift at some supports for a reference state, which bounds it for any
/// later state ([`CatenaryState::support_uplift_max`]).
#[derive(Clone, Default)]
struct UpliftReference {
    /// The supports, in the caller's order (empty: no reference yet).
    supports: Vec<usize>,
    /// η of the reference state.
    eta: Vec<f64>,
    /// ‖η‖₂ of the reference state, rounded up.
    eta_norm: f64,
    /// dot(ψ_j, η) at the reference state, as [`dot`] computes it (ψ_j: support j's modes).
    uplift: Vec<f64>,
    /// ‖ψ_j‖₂, rounded up.
    psi_norm: Vec<f64>,
}

/// Buffers reused from step to step (no allocation per step for the vectors over the modes).
#[derive(Clone, Default)]
pub(super) struct Scratch {
    pub(super) held: Vec<f64>,
    pub(super) phi: Vec<f64>,
    /// Shapes of the last step's contacts when not kept from that step (after a restore).
    pub(super) start_phi: Vec<Vec<f64>>,
    pub(super) eta_f: Vec<f64>,
    pub(super) vel_f: Vec<f64>,
    pub(super) eta_end: Vec<f64>,
    pub(super) w: Vec<f64>,
    /// Mode shapes of this step's contacts.
    pub(super) contact_chi: Vec<Vec<f64>>,
    /// Mode shapes of the last step's contacts, keyed by the bits of their position (the same
    /// bits as computing them again).
    pub(super) prev_chi: Vec<(u64, Vec<f64>)>,
    pub(super) eta32: Vec<f32>,
    /// Screened elongation of every dropper and the radius of its interval.
    pub(super) m_screen: Vec<f64>,
    pub(super) r_screen: Vec<f64>,
    pub(super) exact0: Vec<Option<f64>>,
    /// Whether this step's screened interval of a dropper has been refined.
    pub(super) refined: Vec<bool>,
    /// Droppers proven taut by the first screened interval.
    pub(super) taut0: Vec<bool>,
    pub(super) is_unknown: Vec<bool>,
    /// Whether each dropper is near a load of the step ([`RECHECK_DISTANCE_M`]).
    pub(super) near: Vec<bool>,
    /// Per unknown of the step: whether its load is active, and its value.
    pub(super) active: Vec<bool>,
    pub(super) u: Vec<f64>,
    /// Positions of the loads (contacts, given forces, slack droppers).
    pub(super) load_x: Vec<f64>,
    /// The active unknowns of the last solve.
    pub(super) act: Vec<usize>,
    /// The screened intervals of the last pass over all rows.
    pub(super) screen_ref: ScreenReference,
}

/// A pass over all rows of the screening replaces the widened reference intervals when more than
/// one dropper in this many would need its own row.
const FULL_PASS_SHARE: usize = 4;

/// After the first solve of a step, only droppers this close to a contact, a given force or a
/// slack dropper are checked again (all are checked against the free motion every step), m.
pub const RECHECK_DISTANCE_M: f64 = 30.0;

fn norm2(v: &[f64]) -> f64 {
    dot(v, v).sqrt()
}

impl Catenary {
    /// The catenary at rest in its static state.
    pub fn new(model: Arc<ModalModel>) -> Self {
        let k = model.modes();
        let nd = model.layout.droppers.len();
        let dropper_x = DropperPositions::new(&model.layout);
        Catenary {
            model,
            eta: vec![0.0; k],
            vel: vec![0.0; k],
            dropper_loads: vec![0.0; nd],
            loaded: Vec::new(),
            contact_x: Vec::new(),
            contact_forces: Vec::new(),
            contact_heights: Vec::new(),
            held: Vec::new(),
            steps: Vec::new(),
            slack_count: 0,
            tension_only: true,
            check_mode: CheckMode::default(),
            counts: CheckCounts::default(),
            profile: None,
            scratch: Scratch::default(),
            uplift_ref: UpliftReference::default(),
            dropper_x,
        }
    }

    pub fn model(&self) -> &Arc<ModalModel> {
        &self.model
    }

    /// How the dropper checks are decided (the results are the same either way).
    pub fn set_check_mode(&mut self, mode: CheckMode) {
        self.check_mode = mode;
    }

    pub fn check_mode(&self) -> CheckMode {
        self.check_mode
    }

    /// Dropper checks so far.
    pub fn check_counts(&self) -> CheckCounts {
        self.counts
    }

    /// Time the parts of each step from now on (a few clock reads per step), or stop.
    pub fn set_profiling(&mut self, on: bool) {
        self.profile = on.then(StepProfile::default);
    }

    pub fn profile(&self) -> Option<StepProfile> {
        self.profile
    }

    /// Set modal displacements and velocities (for tests: initial conditions).
    pub fn set_modal_state(&mut self, eta: &[f64], vel: &[f64]) {
        self.eta.copy_from_slice(eta);
        self.vel.copy_from_slice(vel);
    }

    /// Kinetic plus elastic energy of the kept modes' deviation from the static state, J.
    pub fn energy_j(&self) -> f64 {
        let m = &self.model;
        (0..m.modes()).map(|k| 0.5 * (self.vel[k] * self.vel[k] + m.omega[k] * m.omega[k] * self.eta[k] * self.eta[k])).sum()
    }

    /// Quasi-static deflection of the contact wire at x by the last step's contact forces and
    /// slack-dropper loads through the dropped modes, m.
    fn residual_deflection_m(&self, x_m: f64) -> f64 {
        let m = &self.model;
        let mut r: f64 = self.held.iter().map(|f| m.residual_contact_pair(x_m, f.x_m) * f.force_n).sum();
        for (&xc, &f) in self.contact_x.iter().zip(&self.contact_forces) {
            if f != 0.0 {
                r += m.residual_contact_pair(x_m, xc) * f;
            }
        }
        // the non-zero loads in ascending order: the same sum as over all droppers, skipping zeros
        for &d in &self.loaded {
            r += m.residual_contact_dropper(x_m, d) * self.dropper_loads[d];
        }
        r
    }

    /// Rebuilds the list of loaded droppers after `dropper_loads` changed.
    fn index_loaded(&mut self) {
        self.loaded.clear();
        self.loaded.extend(self.dropper_loads.iter().enumerate().filter(|(_, &u)| u != 0.0).map(|(d, _)| d));
    }

    /// [`CatenaryState::support_uplift_max`] against the reference `r`.
    fn uplift_max_with(&self, m: &ModalModel, r: &mut UpliftReference, supports: &[usize], max: f64) -> f64 {
        if !supports.is_empty() && r.supports == supports {
            let delta = round_up(dist2(&r.eta, &self.eta).sqrt());
            let gamma = m.screen.g64;
            let below = delta.is_finite()
                && supports.iter().enumerate().all(|(i, &j)| {
                    let e = round_up(r.psi_norm[i] * (delta + gamma * (2.0 * r.eta_norm + delta)));
                    let d0 = r.uplift[i];
                    // rounded up past the two roundings of the sum (each ≤ 2⁻⁵³ of |d0| + e)
                    let b = (d0 + e) + 1e-15 * (d0.abs() + e) + 1e-300;
                    b + self.residual_deflection_m(m.support_x[j]) < max
                });
            if below {
                return max;
            }
        }
        // The plain fold, keeping the dots as the new reference.
        if r.supports != supports {
            r.supports = supports.to_vec();
            r.psi_norm = supports.iter().map(|&j| round_up(norm2(m.support_modes(j)))).collect();
        }
        r.uplift.clear();
        let mut out = max;
        for &j in supports {
            let d = dot(m.support_modes(j), &self.eta);
            r.uplift.push(d);
            out = out.max(d + self.residual_deflection_m(m.support_x[j]));
        }
        r.eta.clear();
        r.eta.extend_from_slice(&self.eta);
        r.eta_norm = round_up(norm2(&self.eta));
        out
    }

    /// Contact-wire vertical velocity at x (kept modes), m/s.
    pub fn velocity_m_per_s(&self, x_m: f64) -> f64 {
        let mut phi = vec![0.0; self.model.modes()];
        self.model.contact_modes_into(x_m, &mut phi);
        dot(&phi, &self.vel)
    }

    /// Uplift of the contact wire at every interior support (steady arm), m.
    pub fn support_uplift_m(&self) -> Vec<f64> {
        let mut out = vec![0.0; self.model.support_x.len()];
        CatenaryState::support_uplifts_into(self, &mut out);
        out
    }

    /// Dynamic tension of dropper d (tension only), N.
    pub fn dropper_tension_n(&self, d: usize) -> f64 {
        let m = &self.model;
        let t0 = m.statics.dropper_tension_n[d];
        let k = m.statics.dropper_stiffness_n_per_m[d];
        let mut e = dot(m.dropper_modes(d), &self.eta) + self.held.iter().map(|f| m.residual_contact_dropper(f.x_m, d) * f.force_n).sum::<f64>();
        for (&xc, &f) in self.contact_x.iter().zip(&self.contact_forces) {
            e += m.residual_contact_dropper(xc, d) * f;
        }
        for (j, &u) in self.dropper_loads.iter().enumerate() {
            if u != 0.0 {
                e += m.residual_dropper_pair(d, j) * u;
            }
        }
        (t0 - k * e).max(0.0)
    }

    /// The screened intervals of every dropper's elongation in the free motion `eta_f` (into
    /// `sc.m_screen`, `sc.r_screen`) and which of them prove the dropper taut (`sc.taut0`). The
    /// intervals come from the reference of the last pass over all rows, widened by the drift
    /// since ([`ScreenReference`]); a dropper they leave open gets its own row's refined interval
    /// ([`Screen::refine`]). When too many are open, a new pass over all rows sets a new reference.
    fn screen_free_motion(&mut self, sc: &mut Scratch, dt: f64, eta_f: &[f64], eta_f_norm: f64, forces: &[PointForce]) {
        let model = &*self.model;
        sc.screen_ref.elapse(dt);
        let (screen, nd) = (&model.screen, model.statics.dropper_tension_n.len());
        let mut full = !sc.screen_ref.is_set();
        if !full {
            sc.screen_ref.widen_to(screen, eta_f, &mut sc.m_screen, &mut sc.r_screen);
            taut_mask(model, forces, &sc.m_screen, &sc.r_screen, eta_f_norm, &mut sc.taut0);
            let open = sc.taut0.iter().filter(|&&t| !t).count();
            full = open * FULL_PASS_SHARE > nd;
            if !full {
                for d in 0..nd {
                    if !sc.taut0[d] {
                        let (c, r) = screen.refine(d, &sc.eta32, eta_f_norm);
                        (sc.m_screen[d], sc.r_screen[d]) = (c, r);
                        sc.refined[d] = true;
                        sc.taut0[d] = screened_taut(model, forces, d, c, r, eta_f_norm);
                    }
                }
                self.counts.refined += open as u64;
                self.counts.rows += open as u64;
            }
        }
        if full {
            sc.screen_ref.pass(screen, eta_f, &sc.eta32, &sc.vel_f, &mut sc.m_screen, &mut sc.r_screen);
            self.counts.rows += nd as u64;
            taut_mask(model, forces, &sc.m_screen, &sc.r_screen, eta_f_norm, &mut sc.taut0);
        }
    }

    /// The step coefficients for dt: from the cache of the last [`PROPAGATOR_CACHE`] distinct
    /// steps (exact equality of dt, so the result is the same as computing them anew), else computed.
    fn propagator(&mut self, dt: f64) -> Propagator {
        match self.steps.iter().position(|(h, _)| *h == dt) {
            Some(i) => self.steps.remove(i).1,
            None => Propagator::new(&self.model, dt),
        }
    }

    /// Advance by dt under given point forces on the contact wire (held over the step),
    /// droppers in tension only.
    pub fn step(&mut self, dt: f64, forces: &[PointForce]) {
        CatenaryState::step_with_contacts(self, dt, forces, &[]);
    }

    /// One step of `dt` with its propagator (from the cache of step sizes).
    fn substep(&mut self, dt: f64, forces: &[PointForce], contacts: &[PenaltyContact]) {
        let mut prop = self.propagator(dt);
        self.advance(&mut prop, forces, contacts);
        if self.steps.len() >= PROPAGATOR_CACHE {
            self.steps.remove(0);
        }
        self.steps.push((dt, prop));
    }

    /// One step with the propagator `prop`, in four phases: the free motion
    /// ([`Catenary::free_motion`]), the contacts as unknown loads ([`Catenary::contact_unknowns`]),
    /// the active set of contacts and slack droppers solved together ([`Solve`],
    /// [`Catenary::check_droppers`]), and the commit of the end state
    /// ([`Catenary::commit_end_state`]).
    fn advance(&mut self, prop: &mut Propagator, forces: &[PointForce], contacts: &[PenaltyContact]) {
        let model = Arc::clone(&self.model);
        let mut sc = std::mem::take(&mut self.scratch);
        let clock = self.profile.is_some().then(std::time::Instant::now);
        let same_contacts = self.contact_x.len() == contacts.len();
        let (eta_f, eta_f_dot) = self.free_motion(&model, &mut sc, prop, forces, same_contacts);
        let t_free = clock.map(|c| c.elapsed().as_secs_f64());
        let unknowns = self.contact_unknowns(&model, &mut sc, &prop.e[3], &eta_f, forces, contacts, same_contacts);

        let nd = model.statics.dropper_tension_n.len();
        let mut solve = Solve::new(&mut sc, unknowns, contacts, forces, nd);
        let t_screen = clock.map(|c| c.elapsed().as_secs_f64());
        // ‖η‖ < 10³⁰ keeps every element within f32's range (and rules out NaN); eta32 already
        // holds eta_f in f32 (from the free step).
        let eta_f_norm = round_up(eta_f_dot.sqrt());
        let screened = self.tension_only && self.check_mode == CheckMode::Screened && nd > 0 && eta_f_norm < 1e30;
        sc.exact0.clear();
        sc.exact0.resize(nd, None);
        sc.refined.clear();
        sc.refined.resize(nd, false);
        if screened {
            self.screen_free_motion(&mut sc, prop.dt, &eta_f, eta_f_norm, forces);
        }
        // The screening counts as checking time.
        let mut t_check = match (clock, t_screen) {
            (Some(c), Some(t)) => c.elapsed().as_secs_f64() - t,
            _ => 0.0,
        };
        sc.near.clear();
        sc.near.resize(nd, false);
        for iter in 0..50 {
            let mut changed = solve.update_active();
            // All droppers against the free motion; after a solve only those near a load.
            if self.tension_only {
                let t_loop = clock.map(|c| c.elapsed().as_secs_f64());
                let free = FreeMotion { eta: &eta_f, norm: eta_f_norm, screened };
                changed |= self.check_droppers(&model, &mut sc, prop, &mut solve, &free, forces, iter, clock, &mut t_check);
                if let (Some(c), Some(t)) = (clock, t_loop) {
                    t_check += c.elapsed().as_secs_f64() - t;
                }
            }
            if !changed {
                break;
            }
            solve.solve(&model, &mut sc, &prop.e[3], &eta_f, eta_f_norm, !screened && self.tension_only);
        }
        self.commit_end_state(&model, &mut sc, prop, contacts, forces, eta_f, solve);
        self.scratch = sc;
        if let (Some(c), Some(p)) = (clock, self.profile.as_mut()) {
            let end = c.elapsed().as_secs_f64();
            let tf = t_free.unwrap_or(0.0);
            p.steps += 1;
            p.free_s += tf;
            p.check_s += t_check;
            p.solve_s += (end - tf - t_check).max(0.0);
        }
    }

    /// Phase 1, the free motion: the modal state at the end of the step under the loads held
    /// over it (the given forces) and the unknown loads' values at its start (the last step's
    /// contact forces on their shapes, kept from that step, and the slack droppers' loads).
    /// Returns η_free and ‖η_free‖²; leaves v_free and η_free in f32 in the scratch.
    fn free_motion(&self, model: &ModalModel, sc: &mut Scratch, prop: &Propagator, forces: &[PointForce], same_contacts: bool) -> (Vec<f64>, f64) {
        let k = model.modes();
        let held = if forces.is_empty() {
            None
        } else {
            sc.held.clear();
            sc.held.resize(k, 0.0);
            sc.phi.resize(k, 0.0);
            for f in forces {
                model.contact_modes_into(f.x_m, &mut sc.phi);
                axpy(f.force_n, &sc.phi, &mut sc.held);
            }
            Some(&sc.held[..])
        };
        if same_contacts {
            sc.start_phi.resize_with(self.contact_x.len(), Vec::new);
            for (i, (&x, &f)) in self.contact_x.iter().zip(&self.contact_forces).enumerate() {
                if f != 0.0 && !sc.prev_chi.iter().any(|(b, _)| *b == x.to_bits()) {
                    sc.start_phi[i].resize(k, 0.0);
                    model.contact_modes_into(x, &mut sc.start_phi[i]);
                }
            }
        }
        let mut terms: Vec<(f64, &[f64])> = Vec::with_capacity(self.contact_x.len() + 8);
        if same_contacts {
            for (i, (&x, &f)) in self.contact_x.iter().zip(&self.contact_forces).enumerate() {
                if f != 0.0 {
                    match sc.prev_chi.iter().find(|(b, _)| *b == x.to_bits()) {
                        Some((_, phi)) => terms.push((f, phi)),
                        None => terms.push((f, &sc.start_phi[i])),
                    }
                }
            }
        }
        for &d in &self.loaded {
            terms.push((self.dropper_loads[d], model.dropper_modes(d)));
        }
        let mut eta_f = std::mem::take(&mut sc.eta_f);
        let mut vel_f = std::mem::take(&mut sc.vel_f);
        let mut eta32 = std::mem::take(&mut sc.eta32);
        eta_f.resize(k, 0.0);
        vel_f.resize(k, 0.0);
        eta32.resize(model.screen.padded.max(k), 0.0);
        let eta_f_dot = prop.free(&self.eta, &self.vel, held, &terms, &mut eta_f, &mut vel_f, &mut eta32);
        drop(terms);
        sc.eta32 = eta32;
        sc.vel_f = vel_f;
        (eta_f, eta_f_dot)
    }

    /// Phase 2, the contacts as unknown loads: each one's shape χ, its displacement in the free
    /// motion and its flexibility to the earlier contacts (`resp`: the end displacement per unit
    /// modal load at the end of the step).
    #[allow(clippy::too_many_arguments)]
    fn contact_unknowns(&self, model: &ModalModel, sc: &mut Scratch, resp: &[f64], eta_f: &[f64], forces: &[PointForce], contacts: &[PenaltyContact], same_contacts: bool) -> Vec<Unknown> {
        let k = model.modes();
        let mut unknowns: Vec<Unknown> = Vec::with_capacity(contacts.len() + 8);
        sc.contact_chi.resize_with(contacts.len(), Vec::new);
        for (i, c) in contacts.iter().enumerate() {
            let mut chi = std::mem::take(&mut sc.contact_chi[i]);
            chi.resize(k, 0.0);
            let kind = Kind::Contact { k: c.stiffness_n_per_m, gap0: c.z_m - model.static_height_m(c.x_m), index: i, x_m: c.x_m };
            let (wt, rows) = model.contact_stencil(c.x_m);
            sc.w.resize(k, 0.0);
            let first = unknowns.first().map(|b| chi_of(b.chi, model, &sc.contact_chi));
            // the row this contact enters next, brought into the caches as the lanes run
            let ahead = if same_contacts { model.next_row(self.contact_x[i], c.x_m) } else { None };
            // w is read again only for the cross terms with the second and later unknowns
            let dots = contact_unknown(wt, rows, resp, eta_f, first, ahead, &mut chi, &mut sc.w, unknowns.len() >= 2);
            let mut g: Vec<f64> = Vec::with_capacity(unknowns.len() + 1);
            for (j, b) in unknowns.iter().enumerate() {
                let x = match (j, dots.cross) {
                    (0, Some(x)) => x,
                    _ => dot(chi_of(b.chi, model, &sc.contact_chi), &sc.w),
                };
                g.push(x + kind.residual(model, &b.kind));
            }
            g.push(dots.own + kind.residual(model, &kind));
            let w_norm = round_up(dots.ww.sqrt());
            sc.contact_chi[i] = chi;
            unknowns.push(Unknown { free: dots.free + kind.known_residual(model, forces), chi: ChiRef::Contact(i), kind, g, w_norm });
        }
        unknowns
    }

    /// Phase 3, the droppers against the current end state: every dropper against the free
    /// motion in the first iteration (screened when `free.screened`), after a solve only those
    /// near a load added since. A dropper found slack becomes an unknown load of the step.
    /// Returns whether any did.
    #[allow(clippy::too_many_arguments)]
    fn check_droppers(
        &mut self,
        model: &ModalModel,
        sc: &mut Scratch,
        prop: &mut Propagator,
        solve: &mut Solve,
        free: &FreeMotion<'_>,
        forces: &[PointForce],
        iter: usize,
        clock: Option<std::time::Instant>,
        t_check: &mut f64,
    ) -> bool {
        let (eta_f, eta_f_norm, screened) = (free.eta, free.norm, free.screened);
        let nd = model.statics.dropper_tension_n.len();
        let screen = &model.screen;
        let resp = &prop.e[3];
        let mut changed = false;
        let n_loads = solve.load_x.len();
        if iter > 0 {
            // mark the droppers near the loads added since the last marking
            for &xa in &solve.load_x[solve.marked..n_loads] {
                let (lo, hi) = self.dropper_x.mark_near(xa, &mut sc.near);
                if lo < hi {
                    (solve.near_lo, solve.near_hi) = (solve.near_lo.min(lo), solve.near_hi.max(hi));
                }
            }
            solve.marked = n_loads;
        }
        // after the first iteration only the marked droppers, all within near_lo..near_hi
        let checked = if iter == 0 { 0..nd } else { solve.near_lo..solve.near_hi.max(solve.near_lo) };
        for d in checked {
            if sc.is_unknown[d] {
                continue;
            }
            if iter == 0 && screened && sc.taut0[d] {
                self.counts.checks += 1;
                continue;
            }
            let xd = self.dropper_x.x_m[d];
            if iter > 0 && !sc.near[d] {
                continue;
            }
            let t0 = model.statics.dropper_tension_n[d];
            let kd = model.statics.dropper_stiffness_n_per_m[d];
            let probe = Kind::Dropper { k: kd, t0, d };
            self.counts.checks += 1;
            let (unknowns, active, u, delta) = (&solve.unknowns, &solve.active, &solve.u, solve.delta);
            let mut slack = None;
            if screened {
                let cn = screen.chi_norm[d];
                let (c, r) = if iter == 0 {
                    (sc.m_screen[d], sc.r_screen[d] + screen.g64 * cn * eta_f_norm)
                } else {
                    let (c, r0) = match sc.exact0[d] {
                        Some(m0) => (m0, screen.g64 * cn * eta_f_norm),
                        None => (sc.m_screen[d], sc.r_screen[d]),
                    };
                    (c, r0 + cn * delta + screen.g64 * cn * (eta_f_norm + delta))
                };
                let kr = probe.known_residual(model, forces);
                let residual_sum = |lo: &mut f64, hi: &mut f64| {
                    *lo += kr;
                    *hi += kr;
                    for (b, un) in unknowns.iter().enumerate() {
                        if active[b] && u[b] != 0.0 {
                            let t = probe.residual(model, &un.kind) * u[b];
                            *lo += t;
                            *hi += t;
                        }
                    }
                };
                let (mut lo, mut hi) = interval(c, r);
                residual_sum(&mut lo, &mut hi);
                slack = verdict(lo, hi, kd, t0).slack();
                if slack.is_none() && !sc.refined[d] && sc.exact0[d].is_none() {
                    // the sharper bound of this dropper's row
                    sc.refined[d] = true;
                    self.counts.refined += 1;
                    let (c1, r1) = screen.refine(d, &sc.eta32, eta_f_norm);
                    sc.m_screen[d] = c1;
                    sc.r_screen[d] = r1;
                    let r = if iter == 0 { r1 + screen.g64 * cn * eta_f_norm } else { r1 + cn * delta + screen.g64 * cn * (eta_f_norm + delta) };
                    let (mut lo, mut hi) = interval(c1, r);
                    residual_sum(&mut lo, &mut hi);
                    slack = verdict(lo, hi, kd, t0).slack();
                }
            }
            let mut free_m = None;
            let slack = match slack {
                Some(s) => s,
                None => {
                    // The plain check.
                    self.counts.exact += 1;
                    let eta_end: &[f64] = if iter == 0 {
                        eta_f
                    } else {
                        if !solve.eta_end_valid {
                            solve.materialize_end(model, sc, resp, eta_f);
                        }
                        &sc.eta_end
                    };
                    let m0 = dot(model.dropper_modes(d), eta_end);
                    let kr = probe.known_residual(model, forces);
                    if iter == 0 {
                        sc.exact0[d] = Some(m0);
                        free_m = Some(m0 + kr);
                    }
                    let mut m = m0 + kr;
                    for (b, un) in solve.unknowns.iter().enumerate() {
                        if solve.active[b] && solve.u[b] != 0.0 {
                            m += probe.residual(model, &un.kind) * solve.u[b];
                        }
                    }
                    t0 - kd * m < 0.0
                }
            };
            if slack {
                self.counts.slack += 1;
                sc.is_unknown[d] = true;
                let t = clock.map(|c| c.elapsed().as_secs_f64());
                let un = prop.cache.dropper_unknown(model, resp, d, probe, free_m, eta_f, forces, &solve.unknowns, &sc.contact_chi);
                if let (Some(c), Some(t)) = (clock, t) {
                    *t_check -= c.elapsed().as_secs_f64() - t; // counted as solve
                }
                solve.unknowns.push(un);
                solve.active.push(true);
                solve.u.push(0.0);
                solve.load_x.push(xd);
                changed = true;
            }
        }
        changed
    }

    /// Phase 4, the commit: the contact forces and heights, the slack droppers' loads, the modal
    /// state at the end of the step (η_free plus the solved loads), and this step's contact
    /// shapes kept as the next step's start loads.
    #[allow(clippy::too_many_arguments)]
    fn commit_end_state(&mut self, model: &ModalModel, sc: &mut Scratch, prop: &Propagator, contacts: &[PenaltyContact], forces: &[PointForce], eta_f: Vec<f64>, solve: Solve) {
        let Solve { unknowns, active, u, load_x, act, .. } = solve;
        self.contact_forces.clear();
        self.contact_forces.resize(contacts.len(), 0.0);
        self.contact_heights.clear();
        self.contact_heights.resize(contacts.len(), 0.0);
        self.contact_x.clear();
        self.contact_x.extend(contacts.iter().map(|c| c.x_m));
        for &d in &self.loaded {
            self.dropper_loads[d] = 0.0;
        }
        self.loaded.clear();
        let mut slack = 0;
        let mut added: Vec<(f64, &[f64])> = Vec::with_capacity(unknowns.len());
        for (a, un) in unknowns.iter().enumerate() {
            let ua = if active[a] { u[a] } else { 0.0 };
            if ua != 0.0 {
                added.push((ua, chi_of(un.chi, model, &sc.contact_chi)));
            }
            match un.kind {
                Kind::Contact { index, x_m: x, .. } => {
                    self.contact_forces[index] = ua;
                    let m = un.free + (0..unknowns.len()).filter(|&b| active[b]).map(|b| Unknown::flex(&unknowns, a, b) * u[b]).sum::<f64>();
                    self.contact_heights[index] = model.static_height_m(x) + m;
                }
                Kind::Dropper { d, .. } => {
                    if ua > 0.0 {
                        self.dropper_loads[d] = ua;
                        self.loaded.push(d);
                        slack += 1;
                    }
                }
            }
        }
        commit(&eta_f, &sc.vel_f, &prop.e[3], &prop.v[3], &added, &mut self.eta, &mut self.vel);
        drop(added);
        self.slack_count = slack;
        // ascending, as `index_loaded` lists them (each dropper is an unknown at most once)
        self.loaded.sort_unstable();
        // This step's contact shapes are the next step's start loads.
        sc.prev_chi.resize_with(contacts.len(), || (0, Vec::new()));
        for (i, c) in contacts.iter().enumerate() {
            std::mem::swap(&mut sc.prev_chi[i].1, &mut sc.contact_chi[i]);
            sc.prev_chi[i].0 = c.x_m.to_bits();
        }
        sc.eta_f = eta_f;
        (sc.active, sc.u, sc.load_x, sc.act) = (active, u, load_x, act);
        self.held.clear();
        self.held.extend_from_slice(forces);
    }
}

impl CatenaryState for Catenary {
    /// Advance by dt with penalty contacts (solved implicitly) and given point forces.
    /// Returns the contact forces, N (≥ 0, pressing the wire up). A contact's load starts the
    /// step at the last step's force of the contact with the same index (zero when the number of
    /// contacts changed).
    /// A step longer than [`ModalModel::max_substep_s`] is taken as equal sub-steps: the positions
    /// of the contacts and point forces and the strips' heights move linearly from the last
    /// step's to the new ones, the point forces' values are held.
    fn step_with_contacts(&mut self, dt: f64, forces: &[PointForce], contacts: &[PenaltyContact]) -> &[f64] {
        assert!(dt > 0.0 && dt.is_finite(), "time step must be positive");
        let n = (dt / self.model.max_substep_s()).ceil().max(1.0) as usize;
        if n == 1 {
            self.substep(dt, forces, contacts);
            return &self.contact_forces;
        }
        let h = dt / n as f64;
        let (held_x, contact_x): (Vec<f64>, Vec<f64>) = (self.held.iter().map(|f| f.x_m).collect(), self.contact_x.clone());
        // A strip in contact at the step's start was at the wire's height plus its force over the
        // contact stiffness; one out of contact is taken at its end height.
        let strip_z: Vec<f64> = if contact_x.len() == contacts.len() {
            contacts
                .iter()
                .zip(self.contact_heights.iter().zip(&self.contact_forces))
                .map(|(c, (&h, &f))| if f > 0.0 { h + f / c.stiffness_n_per_m } else { c.z_m })
                .collect()
        } else {
            Vec::new()
        };
        // Position at the end of sub-step i of a load that was at `from[k]` and ends at x1.
        let along = |from: &[f64], len: usize, k: usize, x1: f64, i: usize| {
            if from.len() == len { from[k] + (x1 - from[k]) * (i + 1) as f64 / n as f64 } else { x1 }
        };
        for i in 0..n {
            let f: Vec<PointForce> =
                forces.iter().enumerate().map(|(k, p)| PointForce { x_m: along(&held_x, forces.len(), k, p.x_m, i), ..*p }).collect();
            let c: Vec<PenaltyContact> = contacts
                .iter()
                .enumerate()
                .map(|(k, p)| PenaltyContact { x_m: along(&contact_x, contacts.len(), k, p.x_m, i), z_m: along(&strip_z, contacts.len(), k, p.z_m, i), ..*p })
                .collect();
            self.substep(h, &f, &c);
        }
        &self.contact_forces
    }

    fn settle(&mut self, forces: &[PointForce], speed_m_per_s: f64) {
        let mut prop = Propagator::static_limit(&self.model);
        let mut at = |this: &mut Self, shift: f64| {
            this.contact_x.clear();
            this.contact_forces.clear();
            this.dropper_loads.iter_mut().for_each(|v| *v = 0.0);
            this.index_loaded();
            let moved: Vec<PointForce> = forces.iter().map(|f| PointForce { x_m: f.x_m + shift, ..*f }).collect();
            this.advance(&mut prop, &moved, &[]);
            this.eta.clone()
        };
        let vel = if speed_m_per_s != 0.0 {
            let (ahead, behind) = (at(self, SETTLE_SHIFT_M), at(self, -SETTLE_SHIFT_M));
            ahead.iter().zip(&behind).map(|(a, b)| speed_m_per_s * (a - b) / (2.0 * SETTLE_SHIFT_M)).collect()
        } else {
            vec![0.0; self.eta.len()]
        };
        at(self, 0.0);
        self.vel = vel;
        self.held.clear();
        self.contact_x = forces.iter().map(|f| f.x_m).collect();
        self.contact_forces = forces.iter().map(|f| f.force_n).collect();
        self.contact_heights = forces.iter().map(|f| self.height_m(f.x_m)).collect();
    }

    /// Contact-wire height at x relative to the support level (kept modes plus the residual
    /// deflection of the last step's loads), m.
    fn height_m(&self, x_m: f64) -> f64 {
        let mut phi = vec![0.0; self.model.modes()];
        self.model.contact_modes_into(x_m, &mut phi);
        self.model.static_height_m(x_m) + dot(&phi, &self.eta) + self.residual_deflection_m(x_m)
    }

    fn support_uplift_at_m(&self, s: usize) -> f64 {
        dot(self.model.support_modes(s), &self.eta) + self.residual_deflection_m(self.model.support_x[s])
    }

    /// Skips the whole pass over η per support when a bound proves that no support of the list
    /// can raise `max`. With η₀ the reference state (where every ψ_j·η₀ was computed, as D⁰_j)
    /// and δ ≥ ‖η − η₀‖₂, Cauchy–Schwarz gives ψ_j·η ≤ ψ_j·η₀ + ‖ψ_j‖δ; the computed dots err
    /// by at most γ‖ψ_j‖‖η‖ (γ = γ_{K+2}, any summation order, Higham §3.1), and
    /// ‖η‖ ≤ ‖η₀‖ + δ, so the dot `dot(ψ_j, η)` that [`CatenaryState::support_uplift_at_m`]
    /// computes is at most
    ///
    ///   B_j = D⁰_j + ‖ψ_j‖ (δ + γ (2‖η₀‖ + δ)),
    ///
    /// evaluated here rounded up. Floating-point addition is monotone, so that support's uplift,
    /// fl(dot + R_j) with R_j the residual deflection (computed exactly as there), is at most
    /// fl(B_j + R_j). When fl(B_j + R_j) < `max` for every j, max(max, uplift_j) = max for every
    /// j (strictly below: not even the sign of a zero is in question): the result is `max`
    /// itself, as the plain fold would give. Otherwise every uplift is
    /// computed as the plain fold does, in order, and the state becomes the new reference.
    fn support_uplift_max(&mut self, supports: &[usize], max: f64) -> f64 {
        let m = Arc::clone(&self.model);
        let mut r = std::mem::take(&mut self.uplift_ref);
        let out = self.uplift_max_with(&m, &mut r, supports, max);
        self.uplift_ref = r;
        out
    }

    /// All at once: one pass over η per two supports ([`dot_rows`], the same bits as [`dot`]).
    fn support_uplifts_into(&self, out: &mut [f64]) {
        let m = &self.model;
        let k = m.modes();
        dot_rows(&m.support_modes_table()[..out.len() * k], k, &self.eta, out);
        for (s, o) in out.iter_mut().enumerate() {
            *o += self.residual_deflection_m(m.support_x[s]);
        }
    }

    fn contact_forces_n(&self) -> &[f64] {
        &self.contact_forces
    }

    fn contact_heights_m(&self) -> &[f64] {
        &self.contact_heights
    }

    fn slack_droppers(&self) -> usize {
        self.slack_count
    }

    fn set_tension_only(&mut self, on: bool) {
        self.tension_only = on;
    }

    fn set_check_mode(&mut self, mode: CheckMode) {
        Catenary::set_check_mode(self, mode);
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }

    fn as_any_mut(&mut self) -> &mut dyn std::any::Any {
        self
    }

    /// η, η̇, the droppers' cancelling loads, the number of contacts, their positions, forces
    /// and heights, then the number of given point forces, their positions and forces.
    fn state(&self) -> Vec<f64> {
        let nc = self.contact_forces.len();
        let mut s = Vec::with_capacity(2 * self.eta.len() + self.dropper_loads.len() + 3 * nc + 2 + 2 * self.held.len());
        s.extend(&self.eta);
        s.extend(&self.vel);
        s.extend(&self.dropper_loads);
        s.push(nc as f64);
        s.extend(&self.contact_x);
        s.extend(&self.contact_forces);
        s.extend(&self.contact_heights);
        s.push(self.held.len() as f64);
        s.extend(self.held.iter().map(|f| f.x_m));
        s.extend(self.held.iter().map(|f| f.force_n));
        s
    }

    fn restore(&mut self, s: &[f64]) -> Result<(), String> {
        let k = self.eta.len();
        let nd = self.dropper_loads.len();
        let bad = || format!("catenary state of {} values does not match {k} modes and {nd} droppers", s.len());
        if s.iter().any(|v| !v.is_finite()) {
            return Err("catenary state holds a value that is not finite".into());
        }
        let count = |at: usize| -> Result<usize, String> {
            let n = *s.get(at).ok_or_else(bad)?;
            if n >= 0.0 && n.fract() == 0.0 && n <= s.len() as f64 {
                Ok(n as usize)
            } else {
                Err(bad())
            }
        };
        let nc = count(2 * k + nd)?;
        let c0 = 2 * k + nd + 1;
        let nh = count(c0 + 3 * nc)?;
        let h0 = c0 + 3 * nc + 1;
        if s.len() != h0 + 2 * nh {
            return Err(bad());
        }
        self.eta.copy_from_slice(&s[..k]);
        self.vel.copy_from_slice(&s[k..2 * k]);
        self.dropper_loads.copy_from_slice(&s[2 * k..2 * k + nd]);
        self.index_loaded();
        self.contact_x = s[c0..c0 + nc].to_vec();
        self.contact_forces = s[c0 + nc..c0 + 2 * nc].to_vec();
        self.contact_heights = s[c0 + 2 * nc..c0 + 3 * nc].to_vec();
        self.held = (0..nh).map(|i| PointForce { x_m: s[h0 + i], force_n: s[h0 + nh + i] }).collect();
        Ok(())
    }

    fn clone_box(&self) -> Box<dyn CatenaryState> {
        Box::new(self.clone())
    }
}

impl CatenaryModel for ModalModel {
    fn formulation(&self) -> Formulation {
        match self.origin {
            crate::catenary::modal::model::Origin::Series => Formulation::Modal,
            crate::catenary::modal::model::Origin::Reduced { formulation, .. } => formulation,
        }
    }
    fn layout(&self) -> &Layout {
        &self.layout
    }
    fn dofs(&self) -> usize {
        self.modes()
    }
    fn support_x_m(&self) -> &[f64] {
        &self.support_x
    }
    fn static_height_m(&self, x_m: f64) -> f64 {
        ModalModel::static_height_m(self, x_m)
    }
    fn loaded_mean_height_m(&self, uplift_n: f64) -> f64 {
        ModalModel::loaded_mean_height_m(self, uplift_n)
    }
    fn start(self: Arc<Self>) -> Box<dyn CatenaryState> {
        Box::new(Catenary::new(self))
    }
}

/// Number of distinct time steps whose coefficients a [`Catenary`] keeps.
const PROPAGATOR_CACHE: usize = 16;

/// Step coefficients of all modes for a load varying linearly over the step (see
/// [`ModeStep`]): end displacement and velocity per initial displacement, initial velocity,
/// load at the start and load at the end. It also remembers, per dropper, what a slack dropper's
/// unknown needs that depends only on the step (r ∘ χ_d and the flexibilities between pairs of
/// droppers): the same values, computed once.
#[derive(Clone)]
struct Propagator {
    /// The step, s (zero for the static limit, whose free motion is no motion in time).
    dt: f64,
    e: [Vec<f64>; 4],
    v: [Vec<f64>; 4],
    cache: DropperCache,
}

/// What a slack dropper's unknown needs that depends only on the step.
#[derive(Clone)]
struct DropperCache {
    /// Per dropper: r ∘ χ_d (r = e[3]) and its norm rounded up, once computed.
    dropper_w: Vec<Option<(Vec<f64>, f64)>>,
    /// g between an earlier dropper unknown e and a new one d, row e, column d: the plain
    /// `dot(χ_e, r ∘ χ_d) + R(d, e)`; NaN until computed.
    dropper_g: Vec<f64>,
}

impl Propagator {
    fn new(model: &ModalModel, dt: f64) -> Self {
        let steps: Vec<ModeStep> = model.omega.iter().zip(&model.zeta).map(|(&w, &z)| ModeStep::new(w, z, dt)).collect();
        let col = |f: &dyn Fn(&ModeStep) -> f64| steps.iter().map(f).collect::<Vec<f64>>();
        Propagator::with(
            model,
            dt,
            [col(&|s| s.eta[0]), col(&|s| s.eta[1]), col(&|s| s.eta[2]), col(&|s| s.eta[3])],
            [col(&|s| s.vel[0]), col(&|s| s.vel[1]), col(&|s| s.vel[2]), col(&|s| s.vel[3])],
        )
    }

    fn with(model: &ModalModel, dt: f64, e: [Vec<f64>; 4], v: [Vec<f64>; 4]) -> Self {
        let nd = model.layout.droppers.len();
        Propagator { dt, e, v, cache: DropperCache { dropper_w: vec![None; nd], dropper_g: Vec::new() } }
    }

    /// The limit of a very long step: every mode at its static deflection 1/ω² per unit load
    /// (the end load), at rest.
    fn static_limit(model: &ModalModel) -> Self {
        let k = model.modes();
        let z = vec![0.0; k];
        let inv_w2: Vec<f64> = model.omega.iter().map(|w| 1.0 / (w * w)).collect();
        Propagator::with(model, 0.0, [z.clone(), z.clone(), z.clone(), inv_w2], [z.clone(), z.clone(), z.clone(), z])
    }

    /// End of step under the held load `held` (None: zero) and the unknown loads' start values
    /// Σ c·x over `start` only, into ef, vf (and ef in f32 into ef32); returns ef·ef.
    #[allow(clippy::too_many_arguments)]
    fn free(&self, eta: &[f64], vel: &[f64], held: Option<&[f64]>, start: &[(f64, &[f64])], ef: &mut [f64], vf: &mut [f64], ef32: &mut [f32]) -> f64 {
        let [e0, e1, es, ee] = &self.e;
        let [v0, v1, vs, ve] = &self.v;
        free_step([e0, e1, es, ee], [v0, v1, vs, ve], eta, vel, held, start, ef, vf, ef32)
    }
}

impl DropperCache {
    /// The unknown of slack dropper d, with its flexibilities to the unknowns already there
    /// (the same values as computing each anew); `free`: its free displacement if already known.
    #[allow(clippy::too_many_arguments)]
    fn dropper_unknown(&mut self, model: &ModalModel, resp: &[f64], d: usize, kind: Kind, free: Option<f64>, eta_f: &[f64], forces: &[PointForce], earlier: &[Unknown], contact_chi: &[Vec<f64>]) -> Unknown {
        let nd = self.dropper_w.len();
        let chi = model.dropper_modes(d);
        if self.dropper_w[d].is_none() {
            let mut w = vec![0.0; chi.len()];
            mul_into(chi, resp, &mut w);
            let n = round_up(norm2(&w));
            self.dropper_w[d] = Some((w, n));
        }
        if self.dropper_g.is_empty() {
            self.dropper_g = vec![f64::NAN; nd * nd];
        }
        let (w, w_norm) = self.dropper_w[d].as_ref().expect("just computed");
        let mut pair = |e: usize| -> f64 {
            let slot = &mut self.dropper_g[e * nd + d];
            if slot.is_nan() {
                *slot = dot(model.dropper_modes(e), w) + kind.residual(model, &Kind::Dropper { k: 0.0, t0: 0.0, d: e });
            }
            *slot
        };
        let mut g: Vec<f64> = Vec::with_capacity(earlier.len() + 1);
        for b in earlier {
            g.push(match b.chi {
                ChiRef::Dropper(e) => pair(e),
                ChiRef::Contact(_) => dot(chi_of(b.chi, model, contact_chi), w) + kind.residual(model, &b.kind),
            });
        }
        g.push(pair(d));
        // χ_d·eta_f plus the residual deflection by the given forces (known if already computed)
        let free = free.unwrap_or_else(|| dot(chi, eta_f) + kind.known_residual(model, forces));
        Unknown { chi: ChiRef::Dropper(d), kind, free, g, w_norm: *w_norm }
    }
}


/// Half the shift of the forces between the two static states whose difference gives the
/// quasi-static velocity of a settled line under moving forces, m.
const SETTLE_SHIFT_M: f64 = 0.05;

#[cfg(test)]
mod tests {
    use super::{Catenary, DropperPositions, Scratch, Solve, RECHECK_DISTANCE_M};
    use crate::catenary::line::spec::{CatenarySpec, Spans};
    use crate::catenary::model::{PenaltyContact, PointForce};
    use crate::catenary::modal::ModalModel;
    use std::sync::{Arc, OnceLock};

    /// The benchmark cut to four spans with a 30 Hz cut-off: a model built in a moment.
    fn model() -> Arc<ModalModel> {
        static M: OnceLock<Arc<ModalModel>> = OnceLock::new();
        M.get_or_init(|| {
            let mut s = CatenarySpec::benchmark();
            if let Spans::Uniform(u) = &mut s.spans {
                u.count = 4;
            }
            s.discretization.sine_terms_per_wire = 1000;
            s.discretization.modal_cutoff_hz = 30.0;
            Arc::new(ModalModel::new(&s).unwrap())
        })
        .clone()
    }

    #[test]
    fn phase_1_the_free_motion_of_the_line_at_rest_is_rest_and_a_held_force_moves_it() {
        let m = model();
        let mut c = Catenary::new(m.clone());
        let prop = c.propagator(1e-3);
        let mut sc = Scratch::default();
        let (eta, norm2) = c.free_motion(&m, &mut sc, &prop, &[], true);
        assert!(eta.iter().all(|&e| e == 0.0) && norm2 == 0.0, "at rest in its static state, no load: no motion");
        let up = [PointForce { x_m: 110.0, force_n: 150.0 }];
        let (eta, norm2) = c.free_motion(&m, &mut sc, &prop, &up, true);
        assert!(norm2 > 0.0 && eta.iter().any(|&e| e != 0.0));
        // pushed up at x, the line moves up there within the step (the modes' displacement)
        let mut phi = vec![0.0; m.modes()];
        m.contact_modes_into(110.0, &mut phi);
        assert!(super::dot(&phi, &eta) > 0.0);
    }

    #[test]
    fn phases_2_to_4_a_pressing_strip_is_solved_on_its_penalty_law_and_committed() {
        let m = model();
        let mut c = Catenary::new(m.clone());
        let prop = c.propagator(1e-3);
        let mut sc = Scratch::default();
        let x = 112.0;
        let k = 5.0e4;
        let contacts = [PenaltyContact { x_m: x, z_m: m.static_height_m(x) + 0.003, stiffness_n_per_m: k }];
        let (eta_f, _) = c.free_motion(&m, &mut sc, &prop, &[], false);
        let unknowns = c.contact_unknowns(&m, &mut sc, &prop.e[3], &eta_f, &[], &contacts, false);
        assert_eq!(unknowns.len(), 1);
        let nd = m.statics.dropper_tension_n.len();
        let mut solve = Solve::new(&mut sc, unknowns, &contacts, &[], nd);
        assert!(solve.update_active() && solve.active[0], "a strip 3 mm above the wire presses on it");
        solve.solve(&m, &mut sc, &prop.e[3], &eta_f, 0.0, false);
        let u = solve.u[0];
        // the law: u = k (gap₀ − m) with m the wire's displacement there under u
        let gap0 = 0.003;
        let disp = solve.unknowns[0].free + solve.unknowns[0].g[0] * u;
        assert!(u > 0.0 && (u - k * (gap0 - disp)).abs() <= 1e-9 * u, "u {u} N against k(gap₀ − m) {} N", k * (gap0 - disp));
        assert!(!solve.update_active(), "the solved set is consistent");
        // the commit keeps the force and the wire height the law was solved with
        c.commit_end_state(&m, &mut sc, &prop, &contacts, &[], eta_f, solve);
        assert_eq!(c.contact_forces[0], u);
        let h = c.contact_heights[0];
        assert!((h - (m.static_height_m(x) + disp)).abs() < 1e-15, "height {h} m");
        assert!((u - k * (contacts[0].z_m - h)).abs() <= 1e-6 * u, "committed force against the penalty law");
    }

    /// The flags each dropper's own test sets.
    fn each(x_m: &[f64], x: f64) -> Vec<bool> {
        x_m.iter().map(|&xd| (xd - x).abs() <= RECHECK_DISTANCE_M).collect()
    }

    #[test]
    fn the_range_of_near_droppers_is_the_set_each_dropper_tests_for_itself() {
        let ascending: Vec<f64> = (0..90).map(|i| 4.5 + 5.75 * i as f64).collect();
        let mut shuffled = ascending.clone();
        shuffled.swap(3, 40);
        for x_m in [ascending, shuffled] {
            let p = DropperPositions { ascending: x_m.windows(2).all(|w| w[0] <= w[1]), x_m: x_m.clone() };
            // on a dropper, exactly R from one, just inside and outside, off the line, NaN
            let probes = [x_m[10], x_m[10] + RECHECK_DISTANCE_M, x_m[10] - RECHECK_DISTANCE_M, 120.0 + 1e-13, -40.0, 1e4, f64::NAN];
            for x in probes {
                let mut near = vec![false; x_m.len()];
                let (lo, hi) = p.mark_near(x, &mut near);
                assert_eq!(near, each(&x_m, x), "x = {x}");
                assert!(near.iter().enumerate().all(|(d, &f)| !f || (lo..hi).contains(&d)), "x = {x}: a near dropper outside {lo}..{hi}");
            }
        }
    }
}
