//! A linear line in time by Newmark's rule: explicit state (the deviation q from the static
//! state in the line's unknowns, q̇, q̈, the last step's contacts and slack-dropper loads), one
//! step at a time ([`super::newmark`]), contacts and slack droppers solved implicitly at the end
//! of each step ([`super::active_set`]). The unknowns are the finite elements' nodal ones
//! ([`FeCatenary`]) or any basis of them with the same laws ([`NewmarkLine`]: the component
//! modes of [`crate::catenary::components`]).
use super::active_set::{self, DropperLaw, Influence, Pattern};
use super::model::FeModel;
use super::newmark::{Column, Stepper};
use crate::catenary::line::layout::WireId;
use crate::catenary::model::{CatenaryState, PenaltyContact, PointForce};
use crate::catenary::modal::kernels::multiversion;
use crate::catenary::load_law::Kind;
use crate::catenary::CheckMode;
use std::sync::Arc;

/// A linear model of the line (mass M, stiffness K with every dropper taut, Rayleigh damping
/// C = αM + βK) in some set of unknowns, with what Newmark's rule and the active set need of it.
pub trait NewmarkLine: Send + Sync + 'static {
    /// A factored K_eff = K + (2/h) C + (4/h²) M for one step h (or K for statics), with its
    /// influence columns.
    type Step: Influence + Send + Sync;
    /// Whether the basis leaves a static flexibility out ([`Influence::residual`] not zero).
    const RESIDUAL: bool;
    /// Number of unknowns.
    fn unknowns(&self) -> usize;
    /// Rayleigh's α (1/s) and β (s).
    fn rayleigh(&self) -> (f64, f64);
    /// out += M y₁ + K y₂.
    fn add_mass_stiffness(&self, y1: &[f64], y2: &[f64], out: &mut [f64]);
    /// The factored step of size dt (computed once per distinct dt and shared).
    fn stepper(&self, dt: f64) -> Arc<Self::Step>;
    /// The static problem K q = f.
    fn static_stepper(&self) -> &Arc<Self::Step>;
    fn step_dt(step: &Self::Step) -> f64;
    /// x ← K_eff⁻¹ x.
    fn solve_in_place(step: &Self::Step, x: &mut [f64]);
    /// The load pattern b of a unit upward force on the contact wire at x, and K_eff⁻¹ b.
    fn contact_load(&self, step: &Self::Step, x_m: f64) -> (Pattern, Column);
    /// Point forces on the contact wire, added to the loads f.
    fn add_point_forces(&self, forces: &[PointForce], f: &mut [f64]);
    /// The contact wire's displacement at x, m.
    fn contact_displacement_m(&self, q: &[f64], x_m: f64) -> f64;
    /// Static contact-wire height at x relative to the support level, m.
    fn static_height_m(&self, x_m: f64) -> f64;
    /// The contact wire's uplift at interior support s, m.
    fn support_uplift_m(&self, q: &[f64], s: usize) -> f64;
    fn dropper_law(&self, tension_only: bool) -> DropperLaw<'_>;
}

/// The finite elements in time.
pub type FeCatenary = NewmarkCatenary<FeModel>;

/// Static uplift of `line`'s contact wire at x under an upward force F there, droppers in
/// tension only, m: K q = F b solved with the slack droppers' loads ([`active_set::solve`]), plus
/// what the basis leaves out of the force's and the slack droppers' deflection at x.
pub fn static_uplift_m<L: NewmarkLine>(line: &L, x_m: f64, force_n: f64) -> f64 {
    let st = line.static_stepper();
    let mut f = vec![0.0; line.unknowns()];
    line.add_point_forces(&[PointForce { x_m, force_n }], &mut f);
    L::solve_in_place(st, &mut f);
    if !L::RESIDUAL {
        let s = active_set::solve(st.as_ref(), f, &[], Vec::new(), &[], &[], &line.dropper_law(true));
        return line.contact_displacement_m(&s.q, x_m);
    }
    let at = st.point_site(x_m);
    let held = [(st.point_site(x_m), force_n)];
    let law = line.dropper_law(true);
    let s = active_set::solve(st.as_ref(), f, &[], Vec::new(), &[], &held, &law);
    let slack: f64 = s
        .dropper_loads
        .iter()
        .enumerate()
        .filter(|(_, &u)| u != 0.0)
        .map(|(d, &u)| u * st.residual(&at, &st.site(&Kind::Dropper { k: law.stiffness[d], t0: law.tension0[d], d })))
        .sum();
    line.contact_displacement_m(&s.q, x_m) + force_n * st.residual(&at, &at) + slack
}

/// Steppers a line keeps at hand (a master whose clock counts whole nanoseconds passes steps
/// that differ by an ulp now and then); more are fetched from the model.
const STEPPERS_AT_HAND: usize = 4;

pub struct NewmarkCatenary<L: NewmarkLine> {
    model: Arc<L>,
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    /// Cancelling load of each dropper at the end of the last step (0 when taut), N.
    dropper_loads: Vec<f64>,
    contact_x: Vec<f64>,
    contact_forces: Vec<f64>,
    contact_heights: Vec<f64>,
    /// The given point forces of the last step (they deflect the wire through what the basis
    /// leaves out).
    held: Vec<PointForce>,
    slack_count: usize,
    /// Droppers carry no compression (the default); false makes them linear springs.
    pub tension_only: bool,
    /// Full: every dropper's flexibilities to the step's loads computed, not screened by their
    /// bounds ([`active_set::DropperLaw::bounds`]); the same bits.
    check_mode: CheckMode,
    steps: Vec<Arc<L::Step>>,
    /// Scratch vectors of the right-hand side.
    scratch: [Vec<f64>; 2],
    /// The next step's right-hand side (the last step's q, swapped out).
    spare: Vec<f64>,
}

// by hand: a derived Clone would ask L: Clone
impl<L: NewmarkLine> Clone for NewmarkCatenary<L> {
    fn clone(&self) -> Self {
        NewmarkCatenary {
            model: self.model.clone(),
            q: self.q.clone(),
            v: self.v.clone(),
            a: self.a.clone(),
            dropper_loads: self.dropper_loads.clone(),
            contact_x: self.contact_x.clone(),
            contact_forces: self.contact_forces.clone(),
            contact_heights: self.contact_heights.clone(),
            held: self.held.clone(),
            slack_count: self.slack_count,
            tension_only: self.tension_only,
            check_mode: self.check_mode,
            steps: self.steps.clone(),
            scratch: self.scratch.clone(),
            spare: self.spare.clone(),
        }
    }
}

impl FeCatenary {
    /// Dynamic tension of dropper d (tension only), N.
    pub fn dropper_tension_n(&self, d: usize) -> f64 {
        let (m, c) = self.model.dropper_dofs[d];
        let t0 = self.model.statics.dropper_tension_n[d];
        let k = self.model.statics.dropper_stiffness_n_per_m[d];
        (t0 - k * (self.q[c] - self.q[m])).max(0.0)
    }

    /// Kinetic plus elastic energy of the deviation from the static state (droppers taut), J.
    pub fn energy_j(&self) -> f64 {
        let n = self.q.len();
        let (mut mv, mut kq) = (vec![0.0; n], vec![0.0; n]);
        self.model.mass.mul_add(&self.v, &mut mv);
        self.model.stiffness.mul_add(&self.q, &mut kq);
        0.5 * (0..n).map(|i| self.v[i] * mv[i] + self.q[i] * kq[i]).sum::<f64>()
    }
}

impl<L: NewmarkLine> NewmarkCatenary<L> {
    /// The line at rest in its static state.
    pub fn new(model: Arc<L>) -> Self {
        let n = model.unknowns();
        let nd = model.dropper_law(true).patterns.len();
        NewmarkCatenary {
            model,
            q: vec![0.0; n],
            v: vec![0.0; n],
            a: vec![0.0; n],
            dropper_loads: vec![0.0; nd],
            contact_x: Vec::new(),
            contact_forces: Vec::new(),
            contact_heights: Vec::new(),
            held: Vec::new(),
            slack_count: 0,
            tension_only: true,
            check_mode: CheckMode::default(),
            steps: Vec::new(),
            scratch: [Vec::new(), Vec::new()],
            spare: Vec::new(),
        }
    }

    pub fn model(&self) -> &Arc<L> {
        &self.model
    }

    /// Advance by dt under given point forces on the contact wire, droppers in tension only.
    pub fn step(&mut self, dt: f64, forces: &[PointForce]) {
        CatenaryState::step_with_contacts(self, dt, forces, &[]);
    }

    /// Nodal deviation from the static state.
    pub fn displacement(&self) -> &[f64] {
        &self.q
    }

    fn stepper(&mut self, dt: f64) -> Arc<L::Step> {
        if let Some(i) = self.steps.iter().position(|s| L::step_dt(s) == dt) {
            let s = self.steps.remove(i);
            self.steps.push(s.clone());
            return s;
        }
        let s = self.model.stepper(dt);
        if self.steps.len() >= STEPPERS_AT_HAND {
            self.steps.remove(0);
        }
        self.steps.push(s.clone());
        s
    }

    /// One step with `stepper` (or the static solve): the free end state, the unknown loads,
    /// the commit.
    fn advance(&mut self, stepper: &L::Step, forces: &[PointForce], contacts: &[PenaltyContact]) {
        let model = Arc::clone(&self.model);
        let n = self.q.len();
        let dt = L::step_dt(stepper);
        let mut rhs = std::mem::take(&mut self.spare);
        rhs.clear();
        rhs.resize(n, 0.0);
        model.add_point_forces(forces, &mut rhs);
        if dt.is_finite() {
            let h = dt;
            let (alpha, beta) = model.rayleigh();
            let [y1, y2] = &mut self.scratch;
            y1.resize(n, 0.0);
            y2.resize(n, 0.0);
            newmark_history([2.0 / h, 4.0 / (h * h), 4.0 / h, alpha, beta], &self.q, &self.v, &self.a, y1, y2);
            // M (4/h² q + 4/h q̇ + q̈) + C (2/h q + q̇), C = αM + βK.
            model.add_mass_stiffness(y1, y2, &mut rhs);
        }
        L::solve_in_place(stepper, &mut rhs);
        let q_free = rhs;
        let loads: Vec<_> = contacts.iter().map(|c| model.contact_load(stepper, c.x_m)).collect();
        let y0: Vec<f64> = contacts.iter().map(|c| model.static_height_m(c.x_m)).collect();
        let held: Vec<_> = forces.iter().map(|f| (stepper.point_site(f.x_m), f.force_n)).collect();
        let mut law = model.dropper_law(self.tension_only);
        if self.check_mode == CheckMode::Full {
            law.bounds = None;
        }
        let sol = active_set::solve(stepper, q_free, contacts, loads, &y0, &held, &law);

        if dt.is_infinite() {
            self.q = sol.q;
            self.v.iter_mut().for_each(|x| *x = 0.0);
            self.a.iter_mut().for_each(|x| *x = 0.0);
        } else {
            let h = dt;
            newmark_update([4.0 / (h * h), 4.0 / h, 0.5 * h], &sol.q, &self.q, &mut self.v, &mut self.a);
            self.spare = std::mem::replace(&mut self.q, sol.q);
        }
        self.contact_x = contacts.iter().map(|c| c.x_m).collect();
        self.contact_forces = sol.contact_force_n;
        self.contact_heights = y0.iter().zip(&sol.contact_displacement_m).map(|(a, b)| a + b).collect();
        self.dropper_loads = sol.dropper_loads;
        self.slack_count = sol.slack;
        self.held.clear();
        self.held.extend_from_slice(forces);
    }

    /// The quasi-static displacement at x through what the basis leaves out, of the last step's
    /// given forces, contacts and slack droppers ([`Influence::residual`]; none for the finite
    /// elements' own unknowns), m.
    fn residual_deflection_m(&self, x_m: f64) -> f64 {
        if !L::RESIDUAL {
            return 0.0;
        }
        // the residual is the same for every step size: the last step's factors, or the statics'
        let st = match self.steps.last() {
            Some(s) => s.as_ref(),
            None => self.model.static_stepper().as_ref(),
        };
        let at = st.point_site(x_m);
        let mut r: f64 = self.held.iter().map(|f| f.force_n * st.residual(&at, &st.point_site(f.x_m))).sum();
        for (&x, &f) in self.contact_x.iter().zip(&self.contact_forces) {
            if f != 0.0 {
                r += f * st.residual(&at, &st.point_site(x));
            }
        }
        let law = self.model.dropper_law(true);
        for (d, &u) in self.dropper_loads.iter().enumerate() {
            if u != 0.0 {
                r += u * st.residual(&at, &st.site(&Kind::Dropper { k: law.stiffness[d], t0: law.tension0[d], d }));
            }
        }
        r
    }
}

impl<L: NewmarkLine> CatenaryState for NewmarkCatenary<L> {
    fn step_with_contacts(&mut self, dt: f64, forces: &[PointForce], contacts: &[PenaltyContact]) -> &[f64] {
        assert!(dt > 0.0 && dt.is_finite(), "time step must be positive");
        let st = self.stepper(dt);
        self.advance(&st, forces, contacts);
        &self.contact_forces
    }

    /// The static solve at the forces' positions; at speed, the velocities are the central
    /// difference of the static solutions with the forces shifted by ±5 cm (the velocities
    /// with which the static shape follows the forces), and the accelerations are left zero.
    fn settle(&mut self, forces: &[PointForce], speed_m_per_s: f64) {
        const SHIFT_M: f64 = 0.05;
        let st = self.model.static_stepper().clone();
        let at = |this: &mut Self, shift: f64| {
            let moved: Vec<PointForce> = forces.iter().map(|f| PointForce { x_m: f.x_m + shift, ..*f }).collect();
            this.advance(&st, &moved, &[]);
            this.q.clone()
        };
        let v = if speed_m_per_s != 0.0 {
            let (ahead, behind) = (at(self, SHIFT_M), at(self, -SHIFT_M));
            ahead.iter().zip(&behind).map(|(a, b)| speed_m_per_s * (a - b) / (2.0 * SHIFT_M)).collect()
        } else {
            vec![0.0; self.q.len()]
        };
        at(self, 0.0);
        self.v = v;
        // the forces count as the last step's contacts from here on (not as given forces too)
        self.held.clear();
        self.contact_x = forces.iter().map(|f| f.x_m).collect();
        self.contact_forces = forces.iter().map(|f| f.force_n).collect();
        self.contact_heights = forces.iter().map(|f| self.height_m(f.x_m)).collect();
    }

    fn height_m(&self, x_m: f64) -> f64 {
        self.model.static_height_m(x_m) + self.model.contact_displacement_m(&self.q, x_m) + self.residual_deflection_m(x_m)
    }

    fn support_uplift_at_m(&self, s: usize) -> f64 {
        self.model.support_uplift_m(&self.q, s)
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
        self.check_mode = mode;
    }

    /// q, q̇, q̈, the droppers' cancelling loads, then the number of contacts, their positions,
    /// forces and heights, then the number of given forces, their positions and values.
    fn state(&self) -> Vec<f64> {
        let (nc, nh) = (self.contact_forces.len(), self.held.len());
        let mut s = Vec::with_capacity(3 * self.q.len() + self.dropper_loads.len() + 3 * nc + 2 * nh + 2);
        s.extend(&self.q);
        s.extend(&self.v);
        s.extend(&self.a);
        s.extend(&self.dropper_loads);
        s.push(nc as f64);
        s.extend(&self.contact_x);
        s.extend(&self.contact_forces);
        s.extend(&self.contact_heights);
        s.push(nh as f64);
        s.extend(self.held.iter().map(|f| f.x_m));
        s.extend(self.held.iter().map(|f| f.force_n));
        s
    }

    fn restore(&mut self, s: &[f64]) -> Result<(), String> {
        let n = self.q.len();
        let nd = self.dropper_loads.len();
        let head = 3 * n + nd + 1;
        if s.len() < head {
            return Err(format!("catenary state has {} values, needs at least {head}", s.len()));
        }
        let count = |v: f64| v >= 0.0 && v.fract() == 0.0 && v <= s.len() as f64;
        let nc = s[head - 1];
        let tail = head as f64 + 3.0 * nc;
        let nh = if count(nc) && tail < s.len() as f64 { s[tail as usize] } else { f64::NAN };
        if !(count(nc) && count(nh) && s.len() as f64 == tail + 1.0 + 2.0 * nh) {
            return Err(format!("catenary state of {} values does not match {n} unknowns, {nd} droppers, {nc} contacts and {nh} given forces", s.len()));
        }
        if s.iter().any(|v| !v.is_finite()) {
            return Err("catenary state holds a value that is not finite".into());
        }
        let (nc, nh) = (nc as usize, nh as usize);
        self.q.copy_from_slice(&s[..n]);
        self.v.copy_from_slice(&s[n..2 * n]);
        self.a.copy_from_slice(&s[2 * n..3 * n]);
        self.dropper_loads.copy_from_slice(&s[3 * n..3 * n + nd]);
        self.slack_count = self.dropper_loads.iter().filter(|&&u| u > 0.0).count();
        self.contact_x = s[head..head + nc].to_vec();
        self.contact_forces = s[head + nc..head + 2 * nc].to_vec();
        self.contact_heights = s[head + 2 * nc..head + 3 * nc].to_vec();
        let h = head + 3 * nc + 1;
        self.held = (0..nh).map(|i| PointForce { x_m: s[h + i], force_n: s[h + nh + i] }).collect();
        Ok(())
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }

    fn as_any_mut(&mut self) -> &mut dyn std::any::Any {
        self
    }

    fn clone_box(&self) -> Box<dyn CatenaryState> {
        Box::new(self.clone())
    }
}

impl NewmarkLine for FeModel {
    type Step = Stepper;
    const RESIDUAL: bool = false;
    fn unknowns(&self) -> usize {
        self.mesh.dofs
    }
    fn rayleigh(&self) -> (f64, f64) {
        (self.alpha_per_s, self.beta_s)
    }
    fn add_mass_stiffness(&self, y1: &[f64], y2: &[f64], out: &mut [f64]) {
        self.mass_stiffness.mul_add(y1, y2, out);
    }
    fn stepper(&self, dt: f64) -> Arc<Stepper> {
        FeModel::stepper(self, dt)
    }
    fn static_stepper(&self) -> &Arc<Stepper> {
        FeModel::static_stepper(self)
    }
    fn step_dt(step: &Stepper) -> f64 {
        step.dt
    }
    fn solve_in_place(step: &Stepper, x: &mut [f64]) {
        step.solve_in_place(x);
    }
    fn contact_load(&self, step: &Stepper, x_m: f64) -> (Pattern, Column) {
        step.point(&self.mesh, x_m)
    }
    fn add_point_forces(&self, forces: &[PointForce], f: &mut [f64]) {
        FeModel::add_point_forces(self, forces, f);
    }
    fn contact_displacement_m(&self, q: &[f64], x_m: f64) -> f64 {
        self.mesh.eval(q, WireId::Contact, x_m)
    }
    fn static_height_m(&self, x_m: f64) -> f64 {
        FeModel::static_height_m(self, x_m)
    }
    fn support_uplift_m(&self, q: &[f64], s: usize) -> f64 {
        q[self.support_dofs[s]]
    }
    fn dropper_law(&self, tension_only: bool) -> DropperLaw<'_> {
        FeModel::dropper_law(self, tension_only)
    }
}

multiversion! {
    /// The history terms of Newmark's right-hand side, y₁ = 4/h² q + 4/h q̇ + q̈ + α (2/h q + q̇)
    /// and y₂ = β (2/h q + q̇) (it adds M y₁ + K y₂), for c = [2/h, 4/h², 4/h, α, β].
    fn newmark_history(c: [f64; 5], q: &[f64], v: &[f64], a: &[f64], y1: &mut [f64], y2: &mut [f64]) {
        let [c2, c4, c4h, alpha, beta] = c;
        for ((((y1, y2), q), v), a) in y1.iter_mut().zip(y2.iter_mut()).zip(q).zip(v).zip(a) {
            let c = c2 * q + v;
            *y1 = c4 * q + c4h * v + a + alpha * c;
            *y2 = beta * c;
        }
    }
}

multiversion! {
    /// Newmark's average acceleration from q₀ to q₁: q̈₁ = 4/h² (q₁ − q₀) − 4/h q̇₀ − q̈₀,
    /// q̇₁ = q̇₀ + h/2 (q̈₀ + q̈₁), for c = [4/h², 4/h, h/2].
    fn newmark_update(c: [f64; 3], q1: &[f64], q0: &[f64], v: &mut [f64], a: &mut [f64]) {
        let [c4, c4h, half] = c;
        for (((q1, q0), v), a) in q1.iter().zip(q0).zip(v.iter_mut()).zip(a.iter_mut()) {
            let a1 = c4 * (q1 - q0) - c4h * *v - *a;
            *v += half * (*a + a1);
            *a = a1;
        }
    }
}
