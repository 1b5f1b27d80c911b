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
use super::integrator::ModeStep;
use super::layout::Layout;
use super::model::{CatenaryModel, CatenaryState, Formulation, PenaltyContact, PointForce};
use super::modes::ModalModel;
use nalgebra::{DMatrix, DVector};
use std::sync::Arc;

/// The modal catenary's state and scratch space.
#[derive(Clone)]
pub struct Catenary {
    model: Arc<ModalModel>,
    eta: Vec<f64>,
    vel: Vec<f64>,
    /// Cancelling load of each dropper at the end of the last step (0 when taut), N.
    dropper_loads: Vec<f64>,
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
}

/// After the first solve of a step, only droppers this close to a contact, a given force or a
/// slack dropper are checked again (all are checked against the free motion every step), m.
pub const RECHECK_DISTANCE_M: f64 = 30.0;

/// One unknown load of the implicit solve.
struct Unknown {
    /// Modal direction: load u puts u·χ into the modal load, and χ·η is its displacement.
    chi: Vec<f64>,
    kind: Kind,
    /// Its displacement under the free motion, χ·η_free.
    free: f64,
    /// Flexibility to every earlier unknown and itself: the step's (χ_b·(r ∘ χ)) plus the
    /// residual static one of the dropped modes.
    g: Vec<f64>,
}

impl Unknown {
    /// A new unknown, with its flexibilities to the ones already there. Its free displacement
    /// includes the residual deflection by the given (known) point forces.
    fn new(model: &ModalModel, chi: Vec<f64>, kind: Kind, resp: &[f64], eta_free: &[f64], forces: &[PointForce], earlier: &[Unknown]) -> Self {
        let w: Vec<f64> = chi.iter().zip(resp).map(|(c, r)| c * r).collect();
        let mut g: Vec<f64> = earlier.iter().map(|b| dot(&b.chi, &w) + kind.residual(model, &b.kind)).collect();
        g.push(dot(&chi, &w) + kind.residual(model, &kind));
        Unknown { free: dot(&chi, eta_free) + kind.known_residual(model, forces), chi, kind, g }
    }

    /// Flexibility between unknowns a and b.
    fn flex(all: &[Unknown], a: usize, b: usize) -> f64 {
        if a >= b {
            all[a].g[b]
        } else {
            all[b].g[a]
        }
    }
}

#[derive(Clone, Copy)]
enum Kind {
    /// Penalty contact: stiffness, strip height minus static wire height, position.
    Contact { k: f64, gap0: f64, index: usize, x: f64 },
    /// Slack dropper: stiffness, static tension, which dropper.
    Dropper { k: f64, t0: f64, d: usize },
}

impl Kind {
    /// Residual (dropped-mode) static flexibility between two unknown loads, m/N.
    fn residual(&self, model: &ModalModel, other: &Kind) -> f64 {
        match (*self, *other) {
            (Kind::Contact { x: a, .. }, Kind::Contact { x: b, .. }) => model.residual_contact_pair(a, b),
            (Kind::Contact { x, .. }, Kind::Dropper { d, .. }) | (Kind::Dropper { d, .. }, Kind::Contact { x, .. }) => {
                model.residual_contact_dropper(x, d)
            }
            (Kind::Dropper { d, .. }, Kind::Dropper { d: e, .. }) => model.residual_dropper_pair(d, e),
        }
    }

    /// Residual deflection of this unknown's pattern by given point forces on the contact wire, m.
    fn known_residual(&self, model: &ModalModel, forces: &[PointForce]) -> f64 {
        forces
            .iter()
            .map(|f| match *self {
                Kind::Contact { x, .. } => model.residual_contact_pair(x, f.x_m) * f.force_n,
                Kind::Dropper { d, .. } => model.residual_contact_dropper(f.x_m, d) * f.force_n,
            })
            .sum()
    }
}

impl Catenary {
    /// The catenary at rest in its static state.
    pub fn new(model: Arc<ModalModel>) -> Self {
        let k = model.modes();
        let nd = model.layout.droppers.len();
        Catenary {
            model,
            eta: vec![0.0; k],
            vel: vec![0.0; k],
            dropper_loads: vec![0.0; nd],
            contact_x: Vec::new(),
            contact_forces: Vec::new(),
            contact_heights: Vec::new(),
            held: Vec::new(),
            steps: Vec::new(),
            slack_count: 0,
            tension_only: true,
        }
    }

    pub fn model(&self) -> &Arc<ModalModel> {
        &self.model
    }

    /// Modal displacements (for tests and diagnostics).
    pub fn modal_displacement(&self) -> &[f64] {
        &self.eta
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
        for (d, &u) in self.dropper_loads.iter().enumerate() {
            if u != 0.0 {
                r += m.residual_contact_dropper(x_m, d) * u;
            }
        }
        r
    }

    /// Contact-wire vertical velocity at x (kept modes), m/s.
    pub fn velocity_m_per_s(&self, x_m: f64) -> f64 {
        let mut phi = vec![0.0; self.model.modes()];
        self.model.contact_modes_into(x_m, &mut phi);
        dot(&phi, &self.vel)
    }

    /// Uplift of the contact wire at every interior support (steady arm), m.
    pub fn support_uplift_m(&self) -> Vec<f64> {
        (0..self.model.support_x.len()).map(|s| CatenaryState::support_uplift_at_m(self, s)).collect()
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

    /// One step with the propagator `prop`: free motion, then the implicit solve of the unknown
    /// loads, then the commit of the end state.
    fn advance(&mut self, prop: &Propagator, forces: &[PointForce], contacts: &[PenaltyContact]) {
        let model = Arc::clone(&self.model);
        let k = model.modes();
        // Loads held over the step, and the unknown loads' values at its start.
        let mut held = vec![0.0; k];
        let mut start = vec![0.0; k];
        let mut phi = vec![0.0; k];
        for f in forces {
            model.contact_modes_into(f.x_m, &mut phi);
            axpy(f.force_n, &phi, &mut held);
        }
        if self.contact_x.len() == contacts.len() {
            for (&x, &f) in self.contact_x.iter().zip(&self.contact_forces) {
                if f != 0.0 {
                    model.contact_modes_into(x, &mut phi);
                    axpy(f, &phi, &mut start);
                }
            }
        }
        for (d, &u) in self.dropper_loads.iter().enumerate() {
            if u != 0.0 {
                axpy(u, model.dropper_modes(d), &mut start);
            }
        }
        let (eta_f, vel_f) = prop.free(&self.eta, &self.vel, &held, &start);
        let resp = &prop.e[3]; // end displacement per unit modal load at the end of the step
        let resp_v = &prop.v[3];

        // Unknown loads: every contact, and droppers as they slacken.
        let mut unknowns: Vec<Unknown> = Vec::new();
        for (i, c) in contacts.iter().enumerate() {
            let mut chi = vec![0.0; k];
            model.contact_modes_into(c.x_m, &mut chi);
            let kind = Kind::Contact { k: c.stiffness_n_per_m, gap0: c.z_m - model.static_height_m(c.x_m), index: i, x: c.x_m };
            let un = Unknown::new(&model, chi, kind, resp, &eta_f, forces, &unknowns);
            unknowns.push(un);
        }
        let nd = model.statics.dropper_tension_n.len();
        let mut is_unknown = vec![false; nd];
        let mut active: Vec<bool> = vec![false; unknowns.len()];
        let mut u: Vec<f64> = vec![0.0; unknowns.len()];
        let mut eta_end = eta_f.clone();
        let dropper_x: Vec<f64> = model.layout.droppers.iter().map(|d| d.x_m).collect();
        let mut load_x: Vec<f64> = contacts.iter().map(|c| c.x_m).chain(forces.iter().map(|f| f.x_m)).collect();
        for iter in 0..50 {
            // Check every unknown against the current end state (its own and the others' loads).
            let mut changed = false;
            for a in 0..unknowns.len() {
                let m = unknowns[a].free + (0..unknowns.len()).filter(|&b| active[b]).map(|b| Unknown::flex(&unknowns, a, b) * u[b]).sum::<f64>();
                let ua = if active[a] { u[a] } else { 0.0 };
                let unloaded = match unknowns[a].kind {
                    Kind::Contact { gap0, .. } => gap0 - m > 0.0,
                    Kind::Dropper { k: kd, t0, .. } => t0 - kd * m < 0.0,
                };
                if active[a] && ua < 0.0 {
                    active[a] = false;
                    changed = true;
                } else if !active[a] && unloaded {
                    active[a] = true;
                    changed = true;
                }
            }
            // All droppers against the free motion; after a solve only those near a load.
            if self.tension_only {
                let n_loads = load_x.len();
                for d in 0..nd {
                    if is_unknown[d] {
                        continue;
                    }
                    let near = iter == 0 || load_x[..n_loads].iter().any(|&xa| (dropper_x[d] - xa).abs() <= RECHECK_DISTANCE_M);
                    if !near {
                        continue;
                    }
                    let t0 = model.statics.dropper_tension_n[d];
                    let kd = model.statics.dropper_stiffness_n_per_m[d];
                    let probe = Kind::Dropper { k: kd, t0, d };
                    let mut m = dot(model.dropper_modes(d), &eta_end) + probe.known_residual(&model, forces);
                    for (b, un) in unknowns.iter().enumerate() {
                        if active[b] && u[b] != 0.0 {
                            m += probe.residual(&model, &un.kind) * u[b];
                        }
                    }
                    if t0 - kd * m < 0.0 {
                        is_unknown[d] = true;
                        let un = Unknown::new(&model, model.dropper_modes(d).to_vec(), probe, resp, &eta_f, forces, &unknowns);
                        unknowns.push(un);
                        active.push(true);
                        u.push(0.0);
                        load_x.push(dropper_x[d]);
                        changed = true;
                    }
                }
            }
            if !changed {
                break;
            }
            // Solve the active loads together.
            let act: Vec<usize> = (0..unknowns.len()).filter(|&a| active[a]).collect();
            let n = act.len();
            let mut a_mat = DMatrix::zeros(n, n);
            let mut rhs = DVector::zeros(n);
            for (i, &ai) in act.iter().enumerate() {
                for (j, &aj) in act.iter().enumerate().skip(i) {
                    let g = Unknown::flex(&unknowns, ai, aj);
                    a_mat[(i, j)] = g;
                    a_mat[(j, i)] = g;
                }
                let mfree = unknowns[ai].free;
                match unknowns[ai].kind {
                    Kind::Contact { k: kc, gap0, .. } => {
                        a_mat[(i, i)] += 1.0 / kc;
                        rhs[i] = gap0 - mfree;
                    }
                    Kind::Dropper { k: kd, t0, .. } => {
                        a_mat[(i, i)] -= 1.0 / kd;
                        rhs[i] = t0 / kd - mfree;
                    }
                }
            }
            let sol = a_mat.lu().solve(&rhs).unwrap_or_else(|| DVector::zeros(n));
            u.iter_mut().for_each(|v| *v = 0.0);
            for (i, &ai) in act.iter().enumerate() {
                u[ai] = sol[i];
            }
            eta_end.copy_from_slice(&eta_f);
            for &ai in &act {
                let chi = &unknowns[ai].chi;
                for q in 0..k {
                    eta_end[q] += u[ai] * resp[q] * chi[q];
                }
            }
        }

        // Commit: the end state.
        let mut added = vec![0.0; k];
        self.contact_forces = vec![0.0; contacts.len()];
        self.contact_heights = vec![0.0; contacts.len()];
        self.contact_x = contacts.iter().map(|c| c.x_m).collect();
        self.dropper_loads.iter_mut().for_each(|v| *v = 0.0);
        let mut slack = 0;
        for (a, un) in unknowns.iter().enumerate() {
            let ua = if active[a] { u[a] } else { 0.0 };
            if ua != 0.0 {
                axpy(ua, &un.chi, &mut added);
            }
            match un.kind {
                Kind::Contact { index, x, .. } => {
                    self.contact_forces[index] = ua;
                    let m = un.free + (0..unknowns.len()).filter(|&b| active[b]).map(|b| Unknown::flex(&unknowns, a, b) * u[b]).sum::<f64>();
                    self.contact_heights[index] = model.static_height_m(x) + m;
                }
                Kind::Dropper { d, .. } => {
                    if ua > 0.0 {
                        self.dropper_loads[d] = ua;
                        slack += 1;
                    }
                }
            }
        }
        for q in 0..k {
            self.eta[q] = eta_f[q] + resp[q] * added[q];
            self.vel[q] = vel_f[q] + resp_v[q] * added[q];
        }
        self.slack_count = slack;
        self.held = forces.to_vec();
    }
}

impl CatenaryState for Catenary {
    /// Advance by dt with penalty contacts (solved implicitly) and given point forces.
    /// Returns the contact forces, N (≥ 0, pressing the wire up). A contact's load starts the
    /// step at the last step's force of the contact with the same index (zero when the number of
    /// contacts changed).
    fn step_with_contacts(&mut self, dt: f64, forces: &[PointForce], contacts: &[PenaltyContact]) -> &[f64] {
        assert!(dt > 0.0 && dt.is_finite(), "time step must be positive");
        let prop = self.propagator(dt);
        self.advance(&prop, forces, contacts);
        if self.steps.len() >= PROPAGATOR_CACHE {
            self.steps.remove(0);
        }
        self.steps.push((dt, prop));
        &self.contact_forces
    }

    fn settle(&mut self, forces: &[PointForce], speed_m_per_s: f64) {
        let prop = Propagator::static_limit(&self.model);
        let at = |this: &mut Self, shift: f64| {
            this.contact_x.clear();
            this.contact_forces.clear();
            this.dropper_loads.iter_mut().for_each(|v| *v = 0.0);
            let moved: Vec<PointForce> = forces.iter().map(|f| PointForce { x_m: f.x_m + shift, ..*f }).collect();
            this.advance(&prop, &moved, &[]);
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
        Formulation::Modal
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

/// Half the shift of the forces between the two static states whose difference gives the
/// quasi-static velocity of a settled line under moving forces, m.
const SETTLE_SHIFT_M: f64 = 0.05;

/// Number of distinct time steps whose coefficients a [`Catenary`] keeps.
const PROPAGATOR_CACHE: usize = 16;

/// Step coefficients of all modes for a load varying linearly over the step (see
/// [`ModeStep`]): end displacement and velocity per initial displacement, initial velocity,
/// load at the start and load at the end.
#[derive(Clone)]
struct Propagator {
    e: [Vec<f64>; 4],
    v: [Vec<f64>; 4],
}

impl Propagator {
    fn new(model: &ModalModel, dt: f64) -> Self {
        let steps: Vec<ModeStep> = model.omega.iter().zip(&model.zeta).map(|(&w, &z)| ModeStep::new(w, z, dt)).collect();
        let col = |f: &dyn Fn(&ModeStep) -> f64| steps.iter().map(f).collect::<Vec<f64>>();
        Propagator {
            e: [col(&|s| s.eta[0]), col(&|s| s.eta[1]), col(&|s| s.eta[2]), col(&|s| s.eta[3])],
            v: [col(&|s| s.vel[0]), col(&|s| s.vel[1]), col(&|s| s.vel[2]), col(&|s| s.vel[3])],
        }
    }

    /// The limit of a very long step: every mode at its static deflection 1/ω² per unit load
    /// (the end load), at rest.
    fn static_limit(model: &ModalModel) -> Self {
        let k = model.modes();
        let z = vec![0.0; k];
        let inv_w2: Vec<f64> = model.omega.iter().map(|w| 1.0 / (w * w)).collect();
        Propagator { e: [z.clone(), z.clone(), z.clone(), inv_w2], v: [z.clone(), z.clone(), z.clone(), z] }
    }

    /// End of step under the held load `held` and the unknown loads' start values `start` only.
    fn free(&self, eta: &[f64], vel: &[f64], held: &[f64], start: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let [e0, e1, es, ee] = &self.e;
        let [v0, v1, vs, ve] = &self.v;
        let n = eta.len();
        let mut ef = vec![0.0; n];
        let mut vf = vec![0.0; n];
        for i in 0..n {
            ef[i] = e0[i] * eta[i] + e1[i] * vel[i] + (es[i] + ee[i]) * held[i] + es[i] * start[i];
            vf[i] = v0[i] * eta[i] + v1[i] * vel[i] + (vs[i] + ve[i]) * held[i] + vs[i] * start[i];
        }
        (ef, vf)
    }
}

/// Dot product with sixteen interleaved partial sums, added in a fixed order: vectorizes, and
/// gives the same bits on every run and every x86-64 CPU (the AVX2 build of the same loop does
/// the same operations in the same order; Rust never fuses them into FMA).
#[inline]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2, checked just above.
            return unsafe { dot_avx2(a, b) };
        }
    }
    dot_portable(a, b)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn dot_avx2(a: &[f64], b: &[f64]) -> f64 {
    dot_portable(a, b)
}

/// Lanes of partial sums: four AVX2 vectors in flight, enough to hide the adder's latency.
const LANES: usize = 16;

#[inline(always)]
fn dot_portable(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0f64; LANES];
    let (ca, cb) = (a.chunks_exact(LANES), b.chunks_exact(LANES));
    let tail: f64 = ca.remainder().iter().zip(cb.remainder()).map(|(x, y)| x * y).sum();
    for (x, y) in ca.zip(cb) {
        for l in 0..LANES {
            acc[l] += x[l] * y[l];
        }
    }
    // Pairwise, in a fixed order.
    let mut w = LANES;
    while w > 1 {
        w /= 2;
        for l in 0..w {
            acc[l] += acc[l + w];
        }
    }
    acc[0] + tail
}

#[inline]
fn axpy(a: f64, x: &[f64], y: &mut [f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += a * xi;
    }
}
