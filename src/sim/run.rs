//! The coupled run: one or more pantographs under the catenary, on a rigid roof or on car
//! bodies excited by the track, at a constant or changing speed.
//!
//! Coupling per step (Gauss–Seidel with a pantograph corrector, the same as the FMU masters'
//! default): the pantograph advances under the contact forces of the last step; the catenary
//! then advances with the strips' new heights and solves the penalty contact implicitly with its
//! own flexibility ([`crate::catenary::Catenary::step_with_contacts`]); the pantograph redoes its
//! step under the mean of the old and new forces ([`Coupled::step`]).
use crate::catenary::{CatenaryModel, CatenaryState, FeModel, ModalModel, PenaltyContact, PointForce};
use crate::pantograph::{relax_against_wire, Pantograph, PantographSpec, RoofMotion};
use crate::stats::{lowpass_20hz, window_by_position, ContactStats};
use serde::Serialize;
use std::sync::Arc;
use std::time::Instant;

use super::deviation::DeviationProfile;
use super::scenario::{Scenario, StartState, EN50367_AERO_N_PER_KMH2, EN50367_STATIC_N, MAX_PANTOGRAPHS};
use crate::catenary::{CatenarySpec, Formulation};
use crate::limits::short;
use crate::vehicle::{CarBody, TrackProfile, TrainBodySpec};

/// Build the catenary model of `formulation` from a description.
pub fn build_model(spec: &CatenarySpec, formulation: Formulation) -> Result<Arc<dyn CatenaryModel>, RunError> {
    if spec.is_sectioned() {
        if formulation == Formulation::Modal {
            spec.check_modal().map_err(|e| invalid(e.to_string()))?;
        }
        let m = crate::catenary::sections::SectionedModel::new(spec, |s| build_model(s, formulation), |e| invalid(e.to_string()))?;
        return Ok(Arc::new(m));
    }
    match formulation {
        Formulation::Modal => Ok(Arc::new(ModalModel::new(spec).map_err(|e| invalid(e.to_string()))?)),
        Formulation::Fe => Ok(Arc::new(FeModel::new(spec).map_err(|e| invalid(e.to_string()))?)),
        Formulation::FeModal => Ok(Arc::new(crate::catenary::fe_modal::build(spec).map_err(|e| invalid(e.to_string()))?)),
        Formulation::FeComponents => Ok(Arc::new(crate::catenary::components::build(spec).map_err(|e| invalid(e.to_string()))?)),
    }
}

/// Largest time step the coupling is run at, s.
pub const MAX_DT_S: f64 = 5.0e-3;

/// A scenario that cannot be run.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("{0}")]
    Invalid(String),
    #[error(transparent)]
    Pantograph(#[from] crate::pantograph::Error),
    #[error("statistics: {0}")]
    Stats(#[from] crate::stats::StatsError),
}

fn invalid(msg: impl Into<String>) -> RunError {
    RunError::Invalid(msg.into())
}

/// The statistics of one run, as EN 50317/50318 report them.
#[derive(Clone, Debug, Serialize)]
pub struct RunResult {
    pub speed_kmh: f64,
    pub pantograph: String,
    pub applied_mean_force_n: f64,
    /// mean_n, std_n, stat_max_n, stat_min_n, max_n, min_n, loss_pct and samples (the
    /// statistics window's length), flattened into the JSON.
    #[serde(flatten)]
    pub stats: ContactStats,
    pub uplift_max_mm: f64,
    pub simulated_s: f64,
    pub wall_s: f64,
    pub real_time_factor: f64,
    /// The catenary's formulation and its degrees of freedom stepped in time.
    pub catenary_model: Formulation,
    pub dofs: usize,
    /// The same number under its first name (the JSON key of the coupled run before the FE
    /// formulation: kept modes of the modal model; the FE's free nodal unknowns), kept for
    /// scripts that read it.
    pub modes: usize,
    pub dt_s: f64,
    pub stats_spans: [usize; 2],
    /// Slack droppers summed over the steps (a dropper slack at the end of n steps counts n).
    pub slack_dropper_steps: u64,
    /// The window of the top-level (the lead's) statistics, m from the first support; each
    /// pantograph's own is in [`PantographResult::window_m`].
    pub stats_window_m: [f64; 2],
    /// The contact-wire deviation, if any: kind, seed and stream, RMS over `stats_window_m`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub deviation: Option<super::deviation::DeviationInfo>,
    /// Distance between consecutive pantographs (runs with more than one), m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spacing_m: Option<f64>,
    /// Whether the pantographs stood on car bodies (else on a rigid roof at rest).
    pub train_body: bool,
    /// Each pantograph's statistics, the lead first (the top-level statistics are the lead's).
    pub pantographs: Vec<PantographResult>,
    #[serde(skip)]
    pub series: Series,
}

/// One pantograph's statistics in a run.
#[derive(Clone, Debug, Serialize)]
pub struct PantographResult {
    /// 1 for the lead, counting backwards.
    pub pantograph: usize,
    /// Distance behind the lead, m.
    pub behind_m: f64,
    /// Its statistics window: positions from the first support, m.
    pub window_m: [f64; 2],
    #[serde(flatten)]
    pub stats: ContactStats,
    /// Mean force on the roof over the window (raw), N.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub roof_force_mean_n: Option<f64>,
    /// On a line of tension sections: its statistics over each zone it ran through whole (each
    /// section's plain spans, each overlap), with each contact wire's share.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub zones: Vec<super::zones::ZoneResult>,
}

/// The time series of a run.
#[derive(Clone, Debug, Default)]
pub struct Series {
    pub time_s: Vec<f64>,
    pub position_m: Vec<f64>,
    /// Raw contact force per strip, N.
    pub strip_force_n: Vec<Vec<f64>>,
    /// Raw total contact force, N.
    pub total_force_n: Vec<f64>,
    /// Total contact force after the 20 Hz low-pass, N.
    pub filtered_force_n: Vec<f64>,
    /// Contact-wire height at the pantograph, m.
    pub wire_height_m: Vec<f64>,
    /// Uplift at each steady arm (interior support), m; one series per support.
    pub support_uplift_m: Vec<Vec<f64>>,
    /// Positions of those supports, m.
    pub support_x_m: Vec<f64>,
    /// Every pantograph's series, the lead first (the fields above are the lead's).
    pub pantographs: Vec<PantographSeries>,
    /// Position of the first support, m: the positions above count from the line's start
    /// (its first anchor), the statistics windows from the first support.
    pub first_support_m: f64,
    /// The overlaps of a line of tension sections: name, first and last shared support, m.
    pub overlaps_m: Vec<(String, f64, f64)>,
}

/// The time series of one pantograph in a run.
#[derive(Clone, Debug, Default)]
pub struct PantographSeries {
    /// Its reference point's position, m.
    pub position_m: Vec<f64>,
    /// Raw contact force per strip, N.
    pub strip_force_n: Vec<Vec<f64>>,
    /// Raw total contact force, N.
    pub total_force_n: Vec<f64>,
    /// Total contact force after the 20 Hz low-pass, N.
    pub filtered_force_n: Vec<f64>,
    /// Force on the roof, N.
    pub roof_force_n: Vec<f64>,
    /// Roof displacement under it, m (only with car bodies, and not with [`Record::ContactForce`]).
    pub roof_displacement_m: Vec<f64>,
    /// Its raw force on each contact wire, N: one series per tension section's wire (only on a
    /// line of tension sections).
    pub wire_force_n: Vec<Vec<f64>>,
}

/// Height of a pantograph's working position above the contact wire's support level, m: the
/// mean height of the wire over a central span under the static uplift (tension-only
/// droppers), plus the static compression of the penalty spring of each of `strips` strips —
/// so that lumped frames on a roof spring work about their mean position.
pub fn working_height_m(model: &dyn CatenaryModel, uplift_n: f64, strips: usize, k_c: f64) -> f64 {
    // the loaded mean height is computed once per (catenary, uplift) and remembered by the model
    model.loaded_mean_height_m(uplift_n) + uplift_n / strips as f64 / k_c
}

/// Pantographs, their car bodies (if any) and the catenary coupled, advancing together.
///
/// Pantograph 0 is the lead; pantograph k runs `behind_m[k]` behind it. Strip i of pantograph
/// k is contact `Σ_{j<k} strips(j) + i` of the catenary (all in one implicit contact solve).
pub struct Coupled {
    pub catenary: Box<dyn CatenaryState>,
    pub pantographs: Vec<Box<dyn Pantograph>>,
    /// Distance of each pantograph behind the lead, m (0 for the lead).
    pub behind_m: Vec<f64>,
    /// One car body per pantograph (its pantograph at mount 0), or none for a rigid roof at rest.
    pub cars: Vec<CarBody>,
    /// Height of the strips' working position above the contact wire's support level, m.
    pub working_height_m: f64,
    /// Position of the lead pantograph's reference point, m.
    pub position_m: f64,
    pub speed_m_per_s: f64,
    pub contact_stiffness_n_per_m: f64,
    /// Uplift following the speed: (static part N, aerodynamic coefficient N/(km/h)²), applied
    /// by [`Coupled::set_speed_kmh`]; `None`: the uplift the pantographs were built with.
    pub aerodynamic_uplift: Option<(f64, f64)>,
    /// Deviation of the contact surface from the wire (a geometric offset, up positive, as a
    /// function of x from the line's start, the sine series' x = 0): every pantograph's strips
    /// meet the wire at its height plus this at their own positions. None: the perfect line.
    pub surface: Option<(Arc<DeviationProfile>, f64)>,
    forces: Vec<Vec<f64>>,
    roof_forces: Vec<f64>,
    scratch: StepScratch,
}

/// What [`Coupled::step`] fills anew every step, kept to be reused (no allocation per step).
#[derive(Default)]
struct StepScratch {
    roofs: Vec<RoofMotion>,
    saved: Vec<Vec<f64>>,
    old: Vec<Vec<f64>>,
    contacts: Vec<PenaltyContact>,
    mean: Vec<f64>,
}

impl Coupled {
    /// Couple `pantograph` (in its static state under `uplift_n`) to the catenary at rest in
    /// its static state, the pantograph's reference point at `position_m`
    /// ([`StartState::AtRest`]; [`Coupled::settle`] then gives the joint static equilibrium).
    pub fn new(model: Arc<dyn CatenaryModel>, pantograph: Box<dyn Pantograph>, uplift_n: f64, position_m: f64, speed_m_per_s: f64, k_c: f64) -> Self {
        Self::with_pantographs(model, vec![pantograph], vec![0.0], uplift_n, position_m, speed_m_per_s, k_c)
    }

    /// Several pantographs (each in its static state under `uplift_n`), pantograph k
    /// `behind_m[k]` behind the lead at `position_m`, on a rigid roof at rest; the catenary at
    /// rest in its static state. [`Coupled::put_on_cars`] puts them on car bodies.
    pub fn with_pantographs(
        model: Arc<dyn CatenaryModel>,
        pantographs: Vec<Box<dyn Pantograph>>,
        behind_m: Vec<f64>,
        uplift_n: f64,
        position_m: f64,
        speed_m_per_s: f64,
        k_c: f64,
    ) -> Self {
        assert_eq!(pantographs.len(), behind_m.len(), "one distance per pantograph");
        let n = pantographs[0].strip_count();
        let working_height_m = working_height_m(model.as_ref(), uplift_n, n, k_c);
        let forces = pantographs.iter().map(|p| vec![uplift_n / p.strip_count() as f64; p.strip_count()]).collect();
        let roof_forces = pantographs.iter().map(|p| p.roof_force_n()).collect();
        Coupled {
            catenary: model.start(),
            pantographs,
            behind_m,
            cars: Vec::new(),
            working_height_m,
            position_m,
            speed_m_per_s,
            contact_stiffness_n_per_m: k_c,
            aerodynamic_uplift: None,
            surface: None,
            forces,
            roof_forces,
            scratch: StepScratch::default(),
        }
    }

    /// Puts each pantograph on its own car body (`spec`, all on `track`), standing
    /// `spec.pantograph_position_m` along its car; each car at rest on the track under its
    /// pantograph's present roof force.
    pub fn put_on_cars(&mut self, spec: &TrainBodySpec, track: Arc<TrackProfile>) -> Result<(), RunError> {
        self.roof_forces = self.pantographs.iter().map(|p| p.roof_force_n()).collect();
        self.cars = (0..self.pantographs.len())
            .map(|k| {
                let centre = self.position_m - self.behind_m[k] - spec.pantograph_position_m;
                CarBody::new(spec.car.clone(), track.clone(), centre, &[spec.pantograph_position_m], &[self.roof_forces[k]])
            })
            .collect::<Result<_, _>>()
            .map_err(invalid)?;
        Ok(())
    }

    /// Sets the speed for the next steps (km/h); with [`Coupled::aerodynamic_uplift`] the
    /// pantographs' uplift follows it.
    pub fn set_speed_kmh(&mut self, v_kmh: f64) {
        self.speed_m_per_s = v_kmh / 3.6;
        if let Some((st, c)) = self.aerodynamic_uplift {
            for p in &mut self.pantographs {
                if p.body_aerodynamics() {
                    // the air on each body instead of its lumped part at the drive
                    p.set_uplift_n(st, 0.0);
                    p.set_air_speed_kmh(v_kmh);
                } else {
                    p.set_uplift_n(st, c * v_kmh * v_kmh);
                }
            }
        }
    }

    /// Set the contact surface's deviation `profile` (x measured from `x0_m`, the first support).
    pub fn set_surface(&mut self, profile: Arc<DeviationProfile>, x0_m: f64) {
        self.surface = Some((profile, x0_m));
    }

    /// Deviation of the contact surface at x, m (0 on the perfect line).
    #[inline]
    pub fn surface_offset_m(&self, x_m: f64) -> f64 {
        match &self.surface {
            Some((p, x0)) => p.at(x_m - x0),
            None => 0.0,
        }
    }

    /// Position of pantograph k's reference point, m.
    pub fn pantograph_position_m(&self, k: usize) -> f64 {
        self.position_m - self.behind_m[k]
    }

    /// The strips as penalty contacts, in contact order, into `out` (replacing its contents).
    fn contacts_into(&self, out: &mut Vec<PenaltyContact>) {
        out.clear();
        for (k, p) in self.pantographs.iter().enumerate() {
            let x = self.position_m - self.behind_m[k];
            for i in 0..p.strip_count() {
                let x_m = x + p.strip_offset_m(i);
                let z = self.working_height_m + p.strip_displacement_m(i);
                // the strip meets the surface at wire + d: the same as meeting the wire at z − d
                let z_m = if self.surface.is_some() { z - self.surface_offset_m(x_m) } else { z };
                out.push(PenaltyContact { x_m, z_m, stiffness_n_per_m: self.contact_stiffness_n_per_m });
            }
        }
    }

    /// The strips' forces as point loads on the wire, in contact order.
    fn loads(&self) -> Vec<PointForce> {
        let mut out = Vec::new();
        for (k, p) in self.pantographs.iter().enumerate() {
            let x = self.position_m - self.behind_m[k];
            for i in 0..p.strip_count() {
                out.push(PointForce { x_m: x + p.strip_offset_m(i), force_n: self.forces[k][i] });
            }
        }
        out
    }

    /// Put pantographs and catenary into their joint static equilibrium at the current
    /// position: the catenary settled (tension-only droppers) under the strips' forces, each
    /// strip pressing its penalty spring against the settled wire, the pantographs at rest
    /// under those forces.
    ///
    /// A fixed-point iteration: settle the catenary under the forces; relax each pantograph
    /// alone against the settled wire heights (its own dynamics plus a critical damper on each
    /// strip, which changes nothing at rest); take its strips' penalty forces; repeat until they
    /// change by less than 10⁻⁹ of the uplift. The iteration contracts because the wire's
    /// differential compliance between the strips is small against the penalty and strip
    /// springs. Returns the number of iterations. (Call it before [`Coupled::put_on_cars`]: the
    /// roof stays at rest here.)
    pub fn settle(&mut self) -> Result<usize, RunError> {
        let kc = self.contact_stiffness_n_per_m;
        let total: f64 = self.forces[0].iter().sum();
        let starts: Vec<Vec<f64>> = self.pantographs.iter().map(|p| p.state()).collect();
        for iter in 1..=50 {
            let loads = self.loads();
            self.catenary.settle(&loads, self.speed_m_per_s);
            // the running surface under each strip: the settled wire plus the deviation there
            let wire_all: Vec<f64> = if self.surface.is_some() {
                self.catenary.contact_heights_m().iter().zip(&loads).map(|(&h, l)| h + self.surface_offset_m(l.x_m)).collect()
            } else {
                self.catenary.contact_heights_m().to_vec()
            };
            let mut change: f64 = 0.0;
            let mut first = 0;
            for k in 0..self.pantographs.len() {
                let n = self.pantographs[k].strip_count();
                let wire = &wire_all[first..first + n];
                first += n;
                let f = relax_against_wire(self.pantographs[k].as_mut(), &starts[k], self.working_height_m, wire, kc).map_err(invalid)?;
                change = f.iter().zip(&self.forces[k]).map(|(a, b)| (a - b).abs()).fold(change, f64::max);
                self.forces[k] = f;
            }
            if change <= 1e-9 * total {
                let loads = self.loads();
                self.catenary.settle(&loads, self.speed_m_per_s);
                return Ok(iter);
            }
        }
        Err(invalid("the static equilibrium of pantograph and catenary at the start did not converge in 50 iterations (try --start at-rest)"))
    }

    /// Contact forces of the last step on the lead pantograph's strips, N.
    pub fn forces_n(&self) -> &[f64] {
        &self.forces[0]
    }

    /// Contact forces of the last step on pantograph k's strips, N.
    pub fn pantograph_forces_n(&self, k: usize) -> &[f64] {
        &self.forces[k]
    }

    /// Pantograph k's force on each contact wire ([`CatenaryState::contact_wires`]) after the
    /// last step, summed over its strips, N.
    pub fn pantograph_wire_forces_into(&self, k: usize, out: &mut Vec<f64>) {
        let nw = self.catenary.contact_wires();
        let shares = self.catenary.wire_contact_forces_n();
        let first: usize = self.forces[..k].iter().map(Vec::len).sum();
        out.clear();
        out.resize(nw, 0.0);
        for i in first..first + self.forces[k].len() {
            for (j, o) in out.iter_mut().enumerate() {
                *o += shares.get(i * nw + j).copied().unwrap_or(0.0);
            }
        }
    }

    /// Roof force of pantograph k after the last step, N (what its car was given).
    pub fn roof_force_n(&self, k: usize) -> f64 {
        self.roof_forces[k]
    }

    /// One coupled step of dt: a staggered predictor–corrector. The car bodies (if any) step
    /// under the roof forces of the last step; the pantographs step with the roof's new motion
    /// under the last contact forces (predictor); the catenary steps with the predicted strip
    /// heights and solves all contacts at once; each pantograph then redoes its step from its
    /// saved state under the mean of the old and new forces (corrector), and its roof force is
    /// what its car gets next. The corrector makes the coupling converge in the step at second
    /// order rather than first (multibody σ at 1, 0.5, 0.25 ms: 81.37, 81.39, 81.34 N, against
    /// 83.08, 82.21, 81.75 N without it), for one extra pantograph step, which costs ~1 µs.
    ///
    /// An error (never a panic) when a pantograph's state or a contact force is no longer
    /// finite: an input drove the coupling beyond what the models carry; the message names the
    /// pantograph, the state and the position.
    pub fn step(&mut self, dt: f64) -> Result<(), String> {
        let np = self.pantographs.len();
        let mut roofs = std::mem::take(&mut self.scratch.roofs);
        roofs.clear();
        roofs.resize(np, RoofMotion::default());
        for (k, car) in self.cars.iter_mut().enumerate() {
            car.step(dt, self.speed_m_per_s, &self.roof_forces[k..k + 1]);
            roofs[k] = car.roof(0);
        }
        let r = self.step_on_roofs(dt, &roofs);
        self.scratch.roofs = roofs;
        r
    }

    /// [`Coupled::step`] with the roof under pantograph k moving as `roofs[k]` gives it over
    /// the step (held constant, as a master holds an FMU's inputs) instead of as a car body of
    /// [`Coupled::cars`] moves it (the cars do not step): for a roof driven from outside, such
    /// as the ContactLine FMU's roof inputs. Afterwards [`Coupled::roof_force_n`] is each
    /// pantograph's force on the roof ([`Pantograph::roof_force_n_ahead`]), for the roof's next
    /// step. `step` is this after stepping the cars, so the two cannot drift apart.
    pub fn step_on_roofs(&mut self, dt: f64, roofs: &[RoofMotion]) -> Result<(), String> {
        let np = self.pantographs.len();
        assert_eq!(roofs.len(), np, "one roof motion per pantograph");
        let mut sc = std::mem::take(&mut self.scratch);
        sc.saved.resize_with(np, Vec::new);
        sc.old.resize_with(np, Vec::new);
        for (k, p) in self.pantographs.iter().enumerate() {
            p.state_into(&mut sc.saved[k]);
            sc.old[k].clear();
            sc.old[k].extend_from_slice(&self.forces[k]);
        }
        let (saved, old) = (&sc.saved, &sc.old);
        for (k, p) in self.pantographs.iter_mut().enumerate() {
            p.step(dt, roofs[k], &self.forces[k]);
        }
        self.position_m += self.speed_m_per_s * dt;
        self.contacts_into(&mut sc.contacts);
        let f = self.catenary.step_with_contacts(dt, &[], &sc.contacts);
        if let Some(j) = f.iter().position(|v| !v.is_finite()) {
            let v = f[j];
            self.scratch = sc;
            return Err(format!("the contact force on strip {} is {v} at x = {} m: the coupled state is no longer finite", j + 1, crate::limits::short4(self.position_m)));
        }
        let mut first = 0;
        for fk in self.forces.iter_mut() {
            let n = fk.len();
            fk.copy_from_slice(&f[first..first + n]);
            first += n;
        }
        for (k, p) in self.pantographs.iter_mut().enumerate() {
            // the state saved at the step's start: refused only when it is no longer finite
            if let Err(e) = p.restore(&saved[k]) {
                let x = self.position_m - self.behind_m[k];
                self.scratch = sc;
                return Err(format!("pantograph {} at x = {} m: {e} (the input drove it beyond what the model carries)", k + 1, crate::limits::short4(x)));
            }
            sc.mean.clear();
            sc.mean.extend(old[k].iter().zip(&self.forces[k]).map(|(a, b)| 0.5 * (a + b)));
            p.step(dt, roofs[k], &sc.mean);
        }
        self.scratch = sc;
        for (k, p) in self.pantographs.iter_mut().enumerate() {
            self.roof_forces[k] = p.roof_force_n_ahead();
        }
        Ok(())
    }

    /// Sets the contact forces of the last step on pantograph k's strips, N (what its next
    /// step starts from): with [`Coupled::pantograph_forces_n`], the rest of the coupling's
    /// state besides the parts' own `state`/`restore`, for restoring a saved coupled state.
    pub fn set_pantograph_forces_n(&mut self, k: usize, forces_n: &[f64]) {
        self.forces[k].copy_from_slice(forces_n);
    }
}

/// The supports (indices into `support_x_m`) at or within the statistics window [xa, xb]
/// (a micrometre of slack at its ends): those whose uplift a run's maximum takes.
pub fn supports_within(support_x_m: &[f64], xa: f64, xb: f64) -> Vec<usize> {
    (0..support_x_m.len()).filter(|&j| support_x_m[j] >= xa - 1e-6 && support_x_m[j] <= xb + 1e-6).collect()
}

/// What a run is given besides its scenario; every field has a default
/// (`RunOptions { model: Some(m), ..Default::default() }`).
#[derive(Default)]
pub struct RunOptions<'a> {
    /// The pantograph in place of the scenario's `pantograph` (which is then not read): e.g. a
    /// multibody frame with varied size parameters.
    pub pantograph: Option<&'a PantographSpec>,
    /// A catenary model shared between runs (it must be the scenario's catenary); built from
    /// the scenario when absent.
    pub model: Option<Arc<dyn CatenaryModel>>,
    /// The time series kept in [`RunResult::series`].
    pub record: Record,
    /// The joint static equilibria found by earlier runs ([`StartMemo`]).
    pub memo: Option<&'a StartMemo>,
    /// The contact-wire deviation already drawn, in place of the scenario's
    /// `contact_wire_deviation` (the Monte Carlo draws each sample's own).
    pub deviation: Option<Arc<DeviationProfile>>,
    /// Called with the fraction done.
    pub progress: Option<&'a mut dyn FnMut(f64)>,
}

/// Run a scenario: check it (errors name the key), build or take its catenary, start the
/// pantographs in equilibrium (or at rest), step to the end and compute the statistics.
pub fn run(s: &Scenario, o: RunOptions<'_>) -> Result<RunResult, RunError> {
    let own;
    let pspec = match o.pantograph {
        Some(p) => p,
        None => {
            own = PantographSpec::from_arg(&s.pantograph)?;
            &own
        }
    };
    check_inputs(s)?;
    let model = match o.model {
        Some(m) => m,
        None => build_model(&s.catenary_spec().map_err(invalid)?, s.catenary_model)?,
    };
    check_scenario(s, pspec, model.as_ref())?;
    let profile = match (o.deviation, &s.contact_wire_deviation) {
        (Some(p), _) => Some(p),
        (None, None) => None,
        (None, Some(d)) => {
            let layout = model.layout();
            check_deviation_for_run(s, d, layout)?;
            let p = DeviationProfile::from_spec(d, layout.span_end_m(layout.span_count()) - layout.spec.extra_length_m).map_err(invalid)?;
            p.check_peak(layout.spec.encumbrance_m).map_err(|e| invalid(format!("contact_wire_deviation: {e}")))?;
            Some(Arc::new(p))
        }
    };
    let mut quiet = |_: f64| {};
    let progress = o.progress.unwrap_or(&mut quiet);
    simulate(s, pspec, model, o.record, o.memo, progress, profile)
}

/// Which time series a run keeps in [`RunResult::series`]. The statistics are the same either way.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Record {
    /// Every series.
    #[default]
    All,
    /// Only time, positions, contact and roof forces: `wire_height_m`, `support_uplift_m` and
    /// `roof_displacement_m` stay empty (about a fifth less work per step; for sweeps that need
    /// only the statistics).
    ContactForce,
}

/// The joint static equilibria found so far, by everything they depend on (catenary model,
/// pantographs, uplift, start position, contact stiffness, dropper law): a run that starts
/// where an earlier one did restores the pantographs' relaxed states and forces bit for bit
/// instead of relaxing them again, and settles only the catenary under them (which is where the
/// speed enters: the line's quasi-static velocity). The paper's study runs each frame at four
/// speeds under the same static uplift. Not used with a speed-dependent uplift, car bodies or a
/// contact-wire deviation.
#[derive(Default)]
pub struct StartMemo {
    starts: std::sync::Mutex<std::collections::HashMap<String, Arc<std::sync::OnceLock<Result<SettledStart, String>>>>>,
}

/// Pantograph states and contact forces after [`Coupled::settle`].
type SettledStart = (Vec<Vec<f64>>, Vec<Vec<f64>>);

impl StartMemo {
    fn settle(&self, c: &mut Coupled, key: String) -> Result<(), RunError> {
        let cell = self.starts.lock().unwrap_or_else(|e| e.into_inner()).entry(key).or_default().clone();
        let mut fresh = false;
        let start = cell.get_or_init(|| {
            fresh = true;
            c.settle().map(|_| (c.pantographs.iter().map(|p| p.state()).collect(), c.forces.clone())).map_err(|e| e.to_string())
        });
        let (pantos, forces) = start.as_ref().map_err(|e| invalid(e.clone()))?;
        if !fresh {
            for (p, st) in c.pantographs.iter_mut().zip(pantos) {
                p.restore(st).map_err(invalid)?;
            }
            c.forces.clone_from(forces);
            // the last thing `settle` does: the catenary under the relaxed pantographs' forces
            let loads = c.loads();
            c.catenary.settle(&loads, c.speed_m_per_s);
        }
        Ok(())
    }
}

/// The checks of deviation `d` that need the line and the run ([`DeviationSpec::check_for_run`]):
/// against the catenary's encumbrance and the run's fastest step (speed × dt_s).
pub fn check_deviation_for_run(s: &Scenario, d: &super::deviation::DeviationSpec, layout: &crate::catenary::Layout) -> Result<(), RunError> {
    let v_max_kmh = s.speed_profile.as_deref().filter(|p| !p.is_empty()).map_or(s.speed_kmh, |p| p.iter().map(|q| q[1]).fold(0.0, f64::max));
    d.check_for_run(layout.spec.encumbrance_m, v_max_kmh / 3.6 * s.dt_s).map_err(|e| invalid(format!("contact_wire_deviation: {e}")))
}

/// The checks of a scenario that need no catenary (errors name the key).
pub fn check_inputs(s: &Scenario) -> Result<(), RunError> {
    for (name, v) in [("speed_kmh", s.speed_kmh), ("dt_s", s.dt_s), ("contact_stiffness_n_per_m", s.contact_stiffness_n_per_m), ("start_m", s.start_m)] {
        if !v.is_finite() {
            return Err(invalid(format!("{name} must be a finite number, got {}", short(v))));
        }
    }
    if let Some(p) = s.speed_profile.as_deref().filter(|p| !p.is_empty()) {
        for (i, pt) in p.iter().enumerate() {
            if !(pt[0].is_finite() && pt[1].is_finite() && pt[1] > 0.0) {
                return Err(invalid(format!("speed_profile[{i}] = {pt:?}: needs a finite time and a positive speed")));
            }
            if i > 0 && pt[0] <= p[i - 1][0] {
                return Err(invalid(format!("speed_profile[{i}]: time {} s does not increase", pt[0])));
            }
        }
    } else if s.speed_kmh <= 0.0 {
        return Err(invalid(format!("speed_kmh must be positive, got {}", short(s.speed_kmh))));
    }
    if !(s.dt_s > 0.0 && s.dt_s <= MAX_DT_S) {
        return Err(invalid(format!("dt_s = {} s: the coupled step must be in (0, {MAX_DT_S}] s for a stable contact", short(s.dt_s))));
    }
    if s.contact_stiffness_n_per_m <= 0.0 {
        return Err(invalid(format!("contact_stiffness_n_per_m must be positive, got {}", short(s.contact_stiffness_n_per_m))));
    }
    let np = s.pantographs;
    if !(1..=MAX_PANTOGRAPHS).contains(&np) {
        return Err(invalid(format!("pantographs = {np}: a run serves 1 to {MAX_PANTOGRAPHS} pantographs")));
    }
    if np > 1 && !(s.spacing_m.is_finite() && s.spacing_m > 0.0) {
        return Err(invalid(format!("spacing_m must be a positive distance, got {}", short(s.spacing_m))));
    }
    let uplift = s.mean_uplift_n();
    if !(uplift.is_finite() && uplift > 0.0) {
        return Err(invalid(format!("uplift_n must be a positive finite force, got {}", short(uplift))));
    }
    if let Some(super::deviation::DeviationSpec::Psd { psd, .. }) = &s.contact_wire_deviation {
        psd.validate().map_err(|e| invalid(format!("contact_wire_deviation: {e}")))?;
    }
    Ok(())
}

/// Where a scenario's train runs on its line (absolute positions along the sine series' x, m).
struct Plan {
    /// Each pantograph's distance behind the lead, m.
    behind: Vec<f64>,
    /// The last pantograph's distance behind the lead, m.
    tail: f64,
    /// The lead's start and end.
    x0: f64,
    x_end: f64,
    /// The last pantograph's statistics window (the lead's is `tail` further on).
    xa: f64,
    xb: f64,
    /// Starting speed, km/h.
    v0_kmh: f64,
}

/// The scenario laid on the line of `model`, with every check that needs the line (errors name
/// the key).
fn plan(s: &Scenario, model: &dyn CatenaryModel) -> Result<Plan, RunError> {
    let layout = model.layout();
    let spec = &layout.spec;
    let wave = model.contact_wave_speed_m_per_s();
    let profile = s.speed_profile.as_deref().filter(|p| !p.is_empty());
    let v0_kmh = s.initial_speed_kmh();
    let v_max_kmh = profile.map_or(s.speed_kmh, |p| p.iter().map(|q| q[1]).fold(0.0, f64::max));
    if v_max_kmh / 3.6 >= wave {
        return Err(invalid(format!(
            "speed {} km/h is at or above the contact wire's wave speed √(T/ρ) = {:.1} km/h: the wire cannot carry the contact (no steady solution)",
            v_max_kmh,
            wave * 3.6
        )));
    }
    let (xa, xb) = s.stats_window_x_m(layout).map_err(invalid)?;
    let np = s.pantographs;
    let behind: Vec<f64> = (0..np).map(|k| k as f64 * s.spacing_m).collect();
    let tail = behind[np - 1];
    let x0 = spec.extra_length_m + s.start_m + tail;
    let line_end = layout.span_end_m(layout.span_count()) - 2.0;
    if !(x0 - tail >= spec.extra_length_m && x0 < line_end) {
        return Err(invalid(if np == 1 {
            format!("start_m = {} m lies outside the line", s.start_m)
        } else {
            format!("start_m = {} m with {np} pantographs {} m apart: the train does not fit on the line", s.start_m, s.spacing_m)
        }));
    }
    let x_end = match s.end_m {
        None => line_end,
        Some(e) => {
            let x = spec.extra_length_m + e;
            if !(x.is_finite() && x >= xb.min(line_end) && x <= line_end) {
                return Err(invalid(format!(
                    "end_m = {e} m must lie between the end of the statistics window ({:.1} m) and 2 m before the end of the line ({:.1} m)",
                    xb - spec.extra_length_m,
                    line_end - spec.extra_length_m
                )));
            }
            x
        }
    };
    if np > 1 && xb + tail > x_end {
        return Err(invalid(format!(
            "the lead pantograph stops at {:.1} m, before its statistics window ends at {:.1} m (the last one's window {:.1}–{:.1} m plus {tail} m): use a longer line, a smaller spacing or an earlier window",
            x_end - spec.extra_length_m,
            xb + tail - spec.extra_length_m,
            xa - spec.extra_length_m,
            xb - spec.extra_length_m
        )));
    }
    Ok(Plan { behind, tail, x0, x_end, xa, xb, v0_kmh })
}

/// Every check of a scenario against its pantograph and catenary (errors name the key), before
/// anything runs.
pub fn check_scenario(s: &Scenario, pspec: &PantographSpec, model: &dyn CatenaryModel) -> Result<(), RunError> {
    check_inputs(s)?;
    plan(s, model)?;
    pspec.build(s.mean_uplift_n())?; // the pantograph can be set up for the uplift
    Ok(())
}

/// The run itself, on a checked scenario ([`run`]) with its deviation profile drawn (`None`:
/// the perfect line).
fn simulate(
    s: &Scenario,
    pspec: &PantographSpec,
    model: Arc<dyn CatenaryModel>,
    record: Record,
    memo: Option<&StartMemo>,
    progress: &mut dyn FnMut(f64),
    profile: Option<Arc<DeviationProfile>>,
) -> Result<RunResult, RunError> {
    let spec = &model.layout().spec;
    let np = s.pantographs;
    let uplift = s.mean_uplift_n();
    let Plan { behind, tail, x0, x_end, xa, xb, v0_kmh } = plan(s, model.as_ref())?;
    let speed_profile = s.speed_profile.as_deref().filter(|p| !p.is_empty());
    let v = v0_kmh / 3.6;
    let pantos = (0..np).map(|_| pspec.build(uplift)).collect::<Result<Vec<_>, _>>()?;
    let strips: usize = pantos.iter().map(|p| p.strip_count()).sum();
    let steps = super::limits::check_steps(x_end - x0, v, s.dt_s, strips, model.support_x_m().len(), record == Record::All).map_err(invalid)?;
    let mut c = Coupled::with_pantographs(model.clone(), pantos, behind.clone(), uplift, x0, v, s.contact_stiffness_n_per_m);
    // the deviation's RMS over the top-level (the lead's) window
    let deviation = profile.as_ref().map(|p| {
        let mut info = p.info.clone();
        info.rms_mm = p.rms_m(xa + tail - spec.extra_length_m, xb + tail - spec.extra_length_m) * 1e3;
        info
    });
    if let Some(p) = profile {
        c.set_surface(p, spec.extra_length_m);
    }
    c.catenary.set_tension_only(!s.linear_droppers);
    c.catenary.set_check_mode(s.dropper_check);
    if s.uplift_n.is_none() {
        // EN 50367: 70 N from the drive, 0.00097·v² from the air (following the speed).
        c.aerodynamic_uplift = Some((EN50367_STATIC_N, EN50367_AERO_N_PER_KMH2));
        c.set_speed_kmh(v0_kmh);
    }
    if s.start_state == StartState::Equilibrium {
        match memo {
            Some(m) if c.aerodynamic_uplift.is_none() && c.cars.is_empty() && c.surface.is_none() => {
                let key = format!(
                    "{:p} {} {:x} {:x} {:x} {} {:?} {:?}",
                    Arc::as_ptr(&model) as *const (),
                    serde_json::to_string(pspec).map_err(|e| invalid(e.to_string()))?,
                    uplift.to_bits(),
                    x0.to_bits(),
                    s.contact_stiffness_n_per_m.to_bits(),
                    s.linear_droppers,
                    behind.iter().map(|b| b.to_bits()).collect::<Vec<_>>(),
                    c.working_height_m.to_bits(),
                );
                m.settle(&mut c, key)?;
            }
            _ => {
                c.settle()?;
            }
        }
    }
    if let Some(tb) = &s.train_body {
        let track = Arc::new(tb.track().map_err(invalid)?);
        c.put_on_cars(tb, track)?;
    }
    let all = record == Record::All;
    let cap = steps + 16;
    // each wire's share, on a line of tension sections
    let wires = if c.catenary.contact_wires() > 1 { c.catenary.contact_wires() } else { 0 };
    let mut shares = Vec::new();
    let mut series = Series {
        strip_force_n: vec![Vec::with_capacity(cap); c.pantographs[0].strip_count()],
        support_uplift_m: if all { vec![Vec::with_capacity(cap); model.support_x_m().len()] } else { Vec::new() },
        support_x_m: model.support_x_m().to_vec(),
        first_support_m: spec.extra_length_m,
        overlaps_m: spec.overlap_zones().into_iter().map(|z| (z.name, z.x0_m, z.x1_m)).collect(),
        pantographs: c
            .pantographs
            .iter()
            .map(|p| PantographSeries { strip_force_n: vec![Vec::with_capacity(cap); p.strip_count()], wire_force_n: vec![Vec::with_capacity(cap); wires], ..Default::default() })
            .collect(),
        ..Default::default()
    };
    // Uplift at the steady arms bounding and inside the statistics spans.
    let sx = model.support_x_m();
    let window_supports = supports_within(sx, xa, xb);
    let mut uplift_max = 0.0f64;
    let mut slack_steps = 0u64;
    let mut uplifts = vec![0.0; sx.len()];
    let t0 = Instant::now();
    let mut i = 0usize;
    loop {
        if speed_profile.is_some() {
            let vk = s.speed_at_kmh(i as f64 * s.dt_s);
            if c.position_m + vk / 3.6 * s.dt_s > x_end {
                break;
            }
            c.set_speed_kmh(vk);
        } else if i >= steps {
            break;
        }
        c.step(s.dt_s).map_err(|e| invalid(format!("the run stopped at t = {} s: {e}", crate::limits::short4(i as f64 * s.dt_s))))?;
        series.time_s.push((i + 1) as f64 * s.dt_s);
        series.position_m.push(c.position_m);
        let f = c.forces_n();
        for (j, fj) in f.iter().enumerate() {
            series.strip_force_n[j].push(*fj);
        }
        series.total_force_n.push(f.iter().sum());
        slack_steps += c.catenary.slack_droppers() as u64;
        for (k, ps) in series.pantographs.iter_mut().enumerate() {
            ps.position_m.push(c.pantograph_position_m(k));
            let f = c.pantograph_forces_n(k);
            for (j, fj) in f.iter().enumerate() {
                ps.strip_force_n[j].push(*fj);
            }
            ps.total_force_n.push(f.iter().sum());
            if wires > 0 {
                c.pantograph_wire_forces_into(k, &mut shares);
                for (w, v) in ps.wire_force_n.iter_mut().zip(&shares) {
                    w.push(*v);
                }
            }
            // kept either way: the result's mean roof force comes from it
            ps.roof_force_n.push(if c.cars.is_empty() { c.pantographs[k].roof_force_n_ahead() } else { c.roof_force_n(k) });
            if all {
                if let Some(car) = c.cars.get(k) {
                    ps.roof_displacement_m.push(car.roof(0).displacement_m);
                }
            }
        }
        if all {
            series.wire_height_m.push(c.catenary.height_m(c.position_m));
            c.catenary.support_uplifts_into(&mut uplifts);
            for (su, &v) in series.support_uplift_m.iter_mut().zip(&uplifts) {
                su.push(v);
            }
            for &j in &window_supports {
                uplift_max = uplift_max.max(uplifts[j]);
            }
        } else {
            uplift_max = c.catenary.support_uplift_max(&window_supports, uplift_max);
        }
        if i % 500 == 0 {
            progress(if speed_profile.is_some() { (c.position_m - x0) / (x_end - x0) } else { i as f64 / steps as f64 });
        }
        i += 1;
    }
    let steps = i;
    let wall_s = t0.elapsed().as_secs_f64();
    progress(1.0);

    series.filtered_force_n = lowpass_20hz(&series.total_force_n, s.dt_s)?;
    let window = window_by_position(&series.position_m, xa + tail, xb + tail)?;
    let st = ContactStats::from_filtered(&series.total_force_n, &series.filtered_force_n, window)?;
    let mut per = Vec::with_capacity(np);
    let zones = super::zones::line_zones(&model.layout().spec);
    for (k, ps) in series.pantographs.iter_mut().enumerate() {
        let ahead = tail - behind[k];
        ps.filtered_force_n = lowpass_20hz(&ps.total_force_n, s.dt_s)?;
        let w = window_by_position(&ps.position_m, xa + ahead, xb + ahead)?;
        let stats = ContactStats::from_filtered(&ps.total_force_n, &ps.filtered_force_n, w.clone())?;
        let roof = &ps.roof_force_n;
        let roof_force_mean_n = if roof.is_empty() { None } else { Some(roof[w.clone()].iter().sum::<f64>() / w.len() as f64) };
        per.push(PantographResult {
            pantograph: k + 1,
            behind_m: behind[k],
            window_m: [xa + ahead - spec.extra_length_m, xb + ahead - spec.extra_length_m],
            stats,
            roof_force_mean_n,
            zones: super::zones::zone_results(&model.layout().spec, &zones, &ps.position_m, &ps.total_force_n, &ps.filtered_force_n, &ps.wire_force_n, spec.extra_length_m)?,
        });
    }
    let simulated_s = steps as f64 * s.dt_s;
    Ok(RunResult {
        speed_kmh: v0_kmh,
        pantograph: pspec.name().to_string(),
        applied_mean_force_n: uplift,
        stats: st,
        uplift_max_mm: uplift_max * 1e3,
        simulated_s,
        wall_s,
        real_time_factor: simulated_s / wall_s.max(1e-12),
        catenary_model: model.formulation(),
        dofs: model.dofs(),
        modes: model.dofs(),
        dt_s: s.dt_s,
        stats_spans: s.stats_spans,
        slack_dropper_steps: slack_steps,
        stats_window_m: [xa + tail - spec.extra_length_m, xb + tail - spec.extra_length_m],
        deviation,
        spacing_m: if np > 1 { Some(s.spacing_m) } else { None },
        train_body: s.train_body.is_some(),
        pantographs: per,
        series,
    })
}
