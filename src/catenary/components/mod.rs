//! The finite elements stepped in their component modes: the formulation whose build and step
//! grow linearly with the line.
//!
//! The FE model ([`crate::catenary::fe`]) is built as for fe-modal, at
//! [`crate::catenary::fe_modal::ELEMENT_LENGTH_M`], and cut into the same Craig–Bampton
//! components, one per span ([`crate::catenary::fe_modal::components`]: the fixed-interface
//! modes up to [`crate::catenary::fe_modal::COMPONENT_CUTOFF_FACTOR`] × `fe_modal_cutoff_hz`, the
//! constraint modes of the supports). Where fe-modal solves one eigenproblem of the whole line for
//! its global modes, this formulation steps the components themselves, by the FE's own rule
//! (Newmark's average acceleration, contacts and tension-only droppers as unknown loads at the
//! end of the step: [`crate::catenary::fe::stepping`]) on the reduced pair ([`reduced`]): each
//! span's modes couple only to its two supports, so a step is a pass along each span and a
//! banded solve over the support unknowns, and a contact's or a dropper's pattern lies in one
//! span. Each span also keeps one residual mode per dropper ([`enrichment`]: the mass a
//! slackening dropper releases), and what its modes still leave out acts as a static
//! flexibility between the step's loads ([`residual`]). Its static state is the FE's, and so
//! are its statics under any force.
pub mod enrichment;
pub mod reduced;
pub mod residual;

use crate::catenary::bytes::{Reader, Writer};
use crate::catenary::fe::active_set::{DropperLaw, Pattern, PatternBound};
use crate::catenary::fe::mesh::Dof;
use crate::catenary::fe::newmark::{Column, StepCache};
use crate::catenary::fe::stepping::{static_uplift_m, NewmarkCatenary, NewmarkLine};
use crate::catenary::fe::FeModel;
use crate::catenary::fe_modal::components::Components;
use crate::catenary::line::layout::{Layout, WireId};
use crate::catenary::line::spec::{CatenarySpec, SpecError};
use crate::catenary::model::{CatenaryModel, CatenaryState, Formulation, PerForce, PointForce};
use reduced::{ComponentStep, Reduced};
use residual::SpanResiduals;
use std::sync::{Arc, OnceLock};

/// Distinct steps whose factors a model keeps.
const STEPS_KEPT: usize = 4;

/// The line's components and what the steps share.
pub struct ComponentModel {
    /// The finite elements the components are taken from (their statics are the model's).
    pub fe: Arc<FeModel>,
    red: Arc<Reduced>,
    residuals: Arc<SpanResiduals>,
    /// The components' cut-off, Hz.
    pub cutoff_hz: f64,
    dropper_patterns: Arc<[Pattern]>,
    dropper_bounds: Vec<PatternBound>,
    dropper_stiffness_n_per_m: Vec<f64>,
    dropper_tension_n: Vec<f64>,
    /// Reduced index of each interior support's contact-wire w.
    support_index: Vec<usize>,
    steps: StepCache<ComponentStep>,
    static_step: OnceLock<Arc<ComponentStep>>,
    loaded_mean_heights: PerForce,
}

/// The component model of `spec`: its components keep the fixed-interface modes up to
/// [`crate::catenary::fe_modal::COMPONENT_CUTOFF_FACTOR`] × `discretization.fe_modal_cutoff_hz`.
pub fn build(spec: &CatenarySpec) -> Result<ComponentModel, SpecError> {
    let fe = Arc::new(crate::catenary::fe_modal::elements(spec)?);
    crate::catenary::fe_modal::check_spans(&fe)?;
    let cutoff_hz = crate::catenary::fe_modal::COMPONENT_CUTOFF_FACTOR * spec.discretization.fe_modal_cutoff_hz;
    let field_error = |e: String| SpecError {
        field: "discretization.fe_modal_cutoff_hz".into(),
        message: format!("{} Hz: the component modes cannot be computed ({e})", spec.discretization.fe_modal_cutoff_hz),
    };
    let mut comps = Components::new(&fe, cutoff_hz).map_err(field_error)?;
    enrichment::add_dropper_modes(&fe, &mut comps).map_err(field_error)?;
    let residuals = SpanResiduals::new(&fe, &comps).map_err(|e| SpecError { field: "discretization.fe_modal_cutoff_hz".into(), message: format!("the components' residual flexibility cannot be computed ({e})") })?;
    let red = Reduced::new(&comps, fe.mesh.dofs);
    Ok(ComponentModel::new(fe, red, residuals, cutoff_hz))
}

/// The model of `spec` from the bytes [`ComponentModel::to_bytes`] of one [`build`] gave (the FE
/// model, cheap beside the components, is built again); an error for bytes that do not fit.
pub fn load(spec: &CatenarySpec, bytes: &[u8]) -> Result<ComponentModel, String> {
    let fe = Arc::new(crate::catenary::fe_modal::elements(spec).map_err(|e| e.to_string())?);
    crate::catenary::fe_modal::check_spans(&fe).map_err(|e| e.to_string())?;
    let mut r = Reader::new(bytes);
    let red = Reduced::read(&mut r, fe.mesh.dofs)?;
    let residuals = SpanResiduals::read(&mut r, fe.mesh.dofs, red.spans.len())?;
    if !r.finished() {
        return Err("bytes after the components' model".into());
    }
    if fe.support_dofs.iter().any(|&d| !matches!(red.place[d], reduced::Place::Interface(_))) {
        return Err("the components' model does not keep the supports as interface unknowns".into());
    }
    let cutoff_hz = crate::catenary::fe_modal::COMPONENT_CUTOFF_FACTOR * spec.discretization.fe_modal_cutoff_hz;
    Ok(ComponentModel::new(fe, red, residuals, cutoff_hz))
}

impl ComponentModel {
    fn new(fe: Arc<FeModel>, red: Reduced, residuals: SpanResiduals, cutoff_hz: f64) -> Self {
        let red = Arc::new(red);
        let dropper_patterns: Arc<[Pattern]> = fe.dropper_dofs.iter().map(|&(m, c)| red.pattern(&[(c, 1.0), (m, -1.0)])).collect();
        let support_index = fe
            .support_dofs
            .iter()
            .map(|&d| match red.place[d] {
                reduced::Place::Interface(i) => i,
                reduced::Place::Interior { .. } => unreachable!("a support's unknowns are interface unknowns"),
            })
            .collect();
        ComponentModel {
            dropper_stiffness_n_per_m: fe.statics.dropper_stiffness_n_per_m.clone(),
            dropper_tension_n: fe.statics.dropper_tension_n.clone(),
            fe,
            red,
            residuals: Arc::new(residuals),
            cutoff_hz,
            dropper_bounds: dropper_patterns.iter().map(PatternBound::of).collect(),
            dropper_patterns,
            support_index,
            steps: StepCache::new(STEPS_KEPT),
            static_step: OnceLock::new(),
            loaded_mean_heights: PerForce::default(),
        }
    }

    /// The model as bytes ([`crate::catenary::bytes`]: everything but the finite elements, which
    /// [`load`] builds again from the description), for the model cache.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut w = Writer::default();
        self.red.write(&mut w);
        self.residuals.write(&mut w);
        w.buf
    }

    fn make_step(&self, dt: f64) -> ComponentStep {
        let (alpha, beta) = if dt.is_infinite() { (0.0, 0.0) } else { (self.fe.alpha_per_s, self.fe.beta_s) };
        ComponentStep::new(self.red.clone(), self.dropper_patterns.clone(), self.fe.clone(), self.residuals.clone(), alpha, beta, dt).expect("K_eff of the components is positive definite")
    }

    /// K_eff⁻¹ T[w, :]ᵀ and K_eff⁻¹ T[θ, :]ᵀ of the contact wire at FE node `node`.
    fn node_columns<'a>(&self, step: &'a ComponentStep, node: usize) -> &'a [Column; 2] {
        step.node_columns[node].get_or_init(|| {
            [Dof::W, Dof::Theta].map(|dof| match self.fe.mesh.dof(node, WireId::Contact, dof) {
                Some(i) => step.column(&self.red.pattern(&[(i, 1.0)])),
                None => Column::default(),
            })
        })
    }

    /// Mean height of the contact wire over the central span under a static upward force moving
    /// along it, m: the components' own statics (tension-only droppers) about the FE's static
    /// state, computed once per force (as [`FeModel::loaded_mean_height_m`]).
    fn loaded_mean_height(&self, uplift_n: f64) -> f64 {
        self.loaded_mean_heights.get_or_compute(uplift_n, || self.fe.layout.central_span_mean(|x| self.fe.static_height_m(x) + static_uplift_m(self, x, uplift_n)))
    }
}

impl NewmarkLine for ComponentModel {
    type Step = ComponentStep;
    const RESIDUAL: bool = true;
    fn unknowns(&self) -> usize {
        self.red.n
    }
    fn rayleigh(&self) -> (f64, f64) {
        (self.fe.alpha_per_s, self.fe.beta_s)
    }
    fn add_mass_stiffness(&self, y1: &[f64], y2: &[f64], out: &mut [f64]) {
        self.red.add_mass_stiffness(y1, y2, out);
    }
    fn stepper(&self, dt: f64) -> Arc<ComponentStep> {
        if dt.is_infinite() {
            return self.static_stepper().clone();
        }
        self.steps.get_or_make(dt, || self.make_step(dt))
    }
    fn static_stepper(&self) -> &Arc<ComponentStep> {
        self.static_step.get_or_init(|| Arc::new(self.make_step(f64::INFINITY)))
    }
    fn step_dt(step: &ComponentStep) -> f64 {
        step.dt
    }
    fn solve_in_place(step: &ComponentStep, x: &mut [f64]) {
        step.solve_in_place(x);
    }
    fn contact_load(&self, step: &ComponentStep, x_m: f64) -> (Pattern, Column) {
        let mesh = &self.fe.mesh;
        let p = mesh.point(WireId::Contact, x_m);
        let (e, xi) = mesh.locate(x_m);
        let w = crate::catenary::fe::beam::shape(xi, mesh.x_m[e + 1] - mesh.x_m[e]);
        let (c0, c1) = (self.node_columns(step, e), self.node_columns(step, e + 1));
        let col = Column::combination(&[(&c0[0], w[0]), (&c0[1], w[1]), (&c1[0], w[2]), (&c1[1], w[3])]);
        (self.red.pattern(p.terms()), col)
    }
    fn add_point_forces(&self, forces: &[PointForce], f: &mut [f64]) {
        for pf in forces {
            let terms: Vec<(usize, f64)> = self.fe.mesh.point(WireId::Contact, pf.x_m).terms().iter().map(|&(d, c)| (d, pf.force_n * c)).collect();
            let b = self.red.pattern(&terms);
            for &(i, v) in &b.terms {
                f[i] += v;
            }
            for (o, v) in f[b.run_start..b.run_start + b.run.len()].iter_mut().zip(&b.run) {
                *o += v;
            }
        }
    }
    fn contact_displacement_m(&self, q: &[f64], x_m: f64) -> f64 {
        self.fe.mesh.point(WireId::Contact, x_m).terms().iter().map(|&(d, c)| c * self.red.expand(q, d)).sum()
    }
    fn static_height_m(&self, x_m: f64) -> f64 {
        self.fe.static_height_m(x_m)
    }
    fn support_uplift_m(&self, q: &[f64], s: usize) -> f64 {
        q[self.support_index[s]]
    }
    fn dropper_law(&self, tension_only: bool) -> DropperLaw<'_> {
        DropperLaw { patterns: &self.dropper_patterns, stiffness: &self.dropper_stiffness_n_per_m, tension0: &self.dropper_tension_n, tension_only, bounds: Some(&self.dropper_bounds) }
    }
}

impl CatenaryModel for ComponentModel {
    fn formulation(&self) -> Formulation {
        Formulation::FeComponents
    }
    fn layout(&self) -> &Layout {
        &self.fe.layout
    }
    fn dofs(&self) -> usize {
        self.red.n
    }
    fn support_x_m(&self) -> &[f64] {
        &self.fe.support_x
    }
    fn static_height_m(&self, x_m: f64) -> f64 {
        self.fe.static_height_m(x_m)
    }
    fn loaded_mean_height_m(&self, uplift_n: f64) -> f64 {
        self.loaded_mean_height(uplift_n)
    }
    fn start(self: Arc<Self>) -> Box<dyn CatenaryState> {
        Box::new(NewmarkCatenary::new(self))
    }
}
