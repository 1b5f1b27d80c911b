//! The built FE catenary: mesh, static state, assembled matrices, and the factorized steps.
use super::active_set::{self, DropperLaw, Pattern, Solution};
use super::assembly::{Assembly, BandPair, Csr};
use super::stepping::FeCatenary;
use super::mesh::{Dof, Mesh};
use super::newmark::{StepCache, Stepper};
use super::statics::FeStatics;
use crate::catenary::line::layout::{Layout, WireId};
use crate::catenary::model::{CatenaryModel, CatenaryState, Formulation, PerForce, PointForce};
use crate::catenary::line::spec::{CatenarySpec, SpecError};
use std::sync::{Arc, OnceLock};

/// Factorized steps a model keeps (shared by every line built from it).
const STEPPERS_KEPT: usize = 8;

/// Everything about the FE catenary that does not change while it runs.
pub struct FeModel {
    pub layout: Layout,
    pub mesh: Mesh,
    pub statics: FeStatics,
    /// Mass and stiffness (all droppers taut) about the static state.
    pub mass: Csr,
    pub stiffness: Csr,
    /// M and K on one pattern, by diagonals, for the step's right-hand side.
    pub mass_stiffness: BandPair,
    /// Rayleigh damping C = αM + βK on the assembled matrices.
    pub alpha_per_s: f64,
    pub beta_s: f64,
    /// Messenger and contact-wire unknowns of each dropper.
    pub dropper_dofs: Vec<(usize, usize)>,
    /// Each dropper's elongation as a pattern: (contact wire, +1), (messenger, −1).
    dropper_patterns: Vec<Pattern>,
    /// Contact-wire w unknown of each interior support.
    pub support_dofs: Vec<usize>,
    pub support_x: Vec<f64>,
    steppers: StepCache<Stepper>,
    static_stepper: OnceLock<Arc<Stepper>>,
    loaded_mean_heights: PerForce,
}

impl FeModel {
    /// Build from a description, with elements no longer than its
    /// `discretization.fe_element_length_m`.
    pub fn new(spec: &CatenarySpec) -> Result<Self, SpecError> {
        spec.validate()?;
        spec.check_fe()?;
        crate::catenary::statics::plausibility::check_statics(spec)?;
        let layout = Layout::new(spec);
        if let Some(k) = Mesh::check_stitch_wires(&layout) {
            let s = &layout.stitch_wires()[k];
            return Err(SpecError {
                field: "stitch_wire".into(),
                message: format!(
                    "the stitch wires at supports {} and {} overlap or touch (the finite-element catenary meshes each on its own nodes): shorten them",
                    layout.supports[layout.stitch_wires()[k - 1].support].number,
                    layout.supports[s.support].number
                ),
            });
        }
        let mesh = Mesh::new(&layout, spec.discretization.fe_element_length_m);
        let asm = Assembly::new(&layout, &mesh);
        let statics = FeStatics::solve(&layout, &mesh, &asm).map_err(|m| crate::catenary::statics::plausibility::static_state_error(spec, &m))?;
        let stiffness = asm.stiffness(&mesh, &statics.dropper_stiffness_n_per_m);
        let support_dofs: Vec<usize> = mesh.support_nodes.iter().map(|&n| mesh.dof(n, WireId::Contact, Dof::W).expect("supports lie inside the line")).collect();
        let dropper_dofs = mesh.dropper_dofs.clone();
        let support_x = layout.interior_supports().map(|s| s.x_m).collect();
        Ok(FeModel {
            alpha_per_s: spec.damping.rayleigh_alpha_per_s,
            beta_s: spec.damping.rayleigh_beta_s,
            layout,
            mesh,
            statics,
            mass_stiffness: BandPair::new(&asm.mass, &stiffness),
            mass: asm.mass,
            stiffness,
            dropper_patterns: dropper_dofs.iter().map(|&(m, c)| Pattern::terms(vec![(c, 1.0), (m, -1.0)])).collect(),
            dropper_dofs,
            support_dofs,
            support_x,
            steppers: StepCache::new(STEPPERS_KEPT),
            static_stepper: OnceLock::new(),
            loaded_mean_heights: PerForce::default(),
        })
    }

    /// The factorized step for dt (computed once per distinct dt and shared).
    pub fn stepper(&self, dt: f64) -> Arc<Stepper> {
        if dt.is_infinite() {
            return self.static_stepper().clone();
        }
        self.steppers.get_or_make(dt, || Stepper::new(&self.mesh, &self.mass, &self.stiffness, self.alpha_per_s, self.beta_s, dt).expect("K_eff is positive definite"))
    }

    /// The static problem K q = f (all droppers taut in K).
    pub fn static_stepper(&self) -> &Arc<Stepper> {
        self.static_stepper.get_or_init(|| {
            Arc::new(Stepper::new(&self.mesh, &self.mass, &self.stiffness, 0.0, 0.0, f64::INFINITY).expect("K is positive definite"))
        })
    }

    pub(crate) fn dropper_law(&self, tension_only: bool) -> DropperLaw<'_> {
        DropperLaw {
            patterns: &self.dropper_patterns,
            stiffness: &self.statics.dropper_stiffness_n_per_m,
            tension0: &self.statics.dropper_tension_n,
            tension_only,
            bounds: None,
        }
    }

    /// Nodal loads of point forces on the contact wire, added to `f`.
    pub fn add_point_forces(&self, forces: &[PointForce], f: &mut [f64]) {
        for pf in forces {
            for &(i, c) in self.mesh.point(WireId::Contact, pf.x_m).terms() {
                f[i] += pf.force_n * c;
            }
        }
    }

    /// Static deviation from the static state under point forces on the contact wire (droppers
    /// in tension only when `tension_only`).
    pub fn static_response(&self, forces: &[PointForce], tension_only: bool) -> Solution {
        let st = self.static_stepper();
        let mut f = vec![0.0; self.mesh.dofs];
        self.add_point_forces(forces, &mut f);
        st.solve_in_place(&mut f);
        active_set::solve(st.as_ref(), f, &[], Vec::new(), &[], &[], &self.dropper_law(tension_only))
    }

    /// Static uplift of the contact wire at x under an upward force F there (tension-only
    /// droppers), m.
    pub fn static_uplift_m(&self, x_m: f64, force_n: f64) -> f64 {
        super::stepping::static_uplift_m(self, x_m, force_n)
    }

    /// Static contact-wire height at x relative to the support level, m.
    pub fn static_height_m(&self, x_m: f64) -> f64 {
        self.statics.height_m(&self.mesh, WireId::Contact, x_m)
    }

    /// Mean height of the contact wire over the central span under a static upward force moving
    /// along it ([`Layout::central_span_mean`], each the static height plus the FE's own static tension-only
    /// uplift), m; computed once per force (as [`crate::catenary::ModalModel::loaded_mean_height_m`]).
    pub fn loaded_mean_height_m(&self, uplift_n: f64) -> f64 {
        self.loaded_mean_heights.get_or_compute(uplift_n, || self.layout.central_span_mean(|x| self.static_height_m(x) + self.static_uplift_m(x, uplift_n)))
    }
}

impl CatenaryModel for FeModel {
    fn formulation(&self) -> Formulation {
        Formulation::Fe
    }
    fn layout(&self) -> &Layout {
        &self.layout
    }
    fn dofs(&self) -> usize {
        self.mesh.dofs
    }
    fn support_x_m(&self) -> &[f64] {
        &self.support_x
    }
    fn static_height_m(&self, x_m: f64) -> f64 {
        FeModel::static_height_m(self, x_m)
    }
    fn loaded_mean_height_m(&self, uplift_n: f64) -> f64 {
        FeModel::loaded_mean_height_m(self, uplift_n)
    }
    fn start(self: Arc<Self>) -> Box<dyn CatenaryState> {
        Box::new(FeCatenary::new(self))
    }
}
