//! The coupled run: one pantograph under the catenary at constant speed.
//!
//! Coupling per step (Gauss–Seidel with a pantograph corrector, the same as the FMU masters'
//! default): the pantograph advances under the contact forces of the last step; the catenary
//! then advances with the strips' new heights and solves the penalty contact implicitly with its
//! own flexibility ([`crate::catenary::Catenary::step_with_contacts`]); the pantograph redoes its
//! step under the mean of the old and new forces ([`Coupled::step`]).
use crate::catenary::{CatenaryModel, CatenaryState, FeModel, ModalModel, PenaltyContact, PointForce};
use crate::pantograph::{Pantograph, PantographSpec, RoofMotion};
use crate::stats::{lowpass_20hz, window_by_position, ContactStats};
use serde::Serialize;
use std::sync::Arc;
use std::time::Instant;

use super::scenario::{Scenario, StartState};
use super::deviation::DeviationProfile;
use crate::catenary::{CatenarySpec, Formulation};

/// Build the catenary model of `formulation` from a description.
pub fn build_model(spec: &CatenarySpec, formulation: Formulation) -> Result<Arc<dyn CatenaryModel>, RunError> {
    match formulation {
        Formulation::Modal => Ok(Arc::new(ModalModel::new(spec).map_err(|e| invalid(e.to_string()))?)),
        Formulation::Fe => Ok(Arc::new(FeModel::new(spec).map_err(|e| invalid(e.to_string()))?)),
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
    pub dt_s: f64,
    pub stats_spans: [usize; 2],
    /// The statistics window actually used, m from the first support.
    pub stats_window_m: [f64; 2],
    /// The contact-wire deviation, if any: kind, seed and stream, RMS over the window.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub deviation: Option<super::deviation::DeviationInfo>,
    #[serde(skip)]
    pub series: Series,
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
}

/// Height of a pantograph's working position above the contact wire's support level, m: the
/// mean height of the wire over a central span under the static uplift (tension-only
/// droppers), plus the static compression of the penalty spring of each of `strips` strips —
/// so that lumped frames on a roof spring work about their mean position.
pub fn working_height_m(model: &dyn CatenaryModel, uplift_n: f64, strips: usize, k_c: f64) -> f64 {
    // the loaded mean height is computed once per (catenary, uplift) and remembered by the model
    model.loaded_mean_height_m(uplift_n) + uplift_n / strips as f64 / k_c
}

/// Pantograph and catenary coupled, advancing together.
pub struct Coupled {
    pub catenary: Box<dyn CatenaryState>,
    pub pantograph: Box<dyn Pantograph>,
    /// Height of the strips' working position above the contact wire's support level, m.
    pub working_height_m: f64,
    pub position_m: f64,
    pub speed_m_per_s: f64,
    pub contact_stiffness_n_per_m: f64,
    /// Deviation of the contact surface from the wire (a geometric offset, up positive, as a
    /// function of x from the line's start, the sine series' x = 0): the strips meet the wire at
    /// its height plus this. None: the perfect line.
    pub surface: Option<(Arc<DeviationProfile>, f64)>,
    forces: Vec<f64>,
}

impl Coupled {
    /// Couple `pantograph` (in its static state under `uplift_n`) to the catenary at rest in
    /// its static state, the pantograph's reference point at `position_m`
    /// ([`StartState::AtRest`]; [`Coupled::settle`] then gives the joint static equilibrium).
    pub fn new(model: Arc<dyn CatenaryModel>, pantograph: Box<dyn Pantograph>, uplift_n: f64, position_m: f64, speed_m_per_s: f64, k_c: f64) -> Self {
        let n = pantograph.strip_count();
        let working_height_m = working_height_m(model.as_ref(), uplift_n, n, k_c);
        let per_strip = uplift_n / n as f64;
        Coupled {
            catenary: model.start(),
            pantograph,
            working_height_m,
            position_m,
            speed_m_per_s,
            contact_stiffness_n_per_m: k_c,
            surface: None,
            forces: vec![per_strip; n],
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

    fn contacts(&self) -> Vec<PenaltyContact> {
        (0..self.pantograph.strip_count())
            .map(|i| {
                let x_m = self.position_m + self.pantograph.strip_offset_m(i);
                let z = self.working_height_m + self.pantograph.strip_displacement_m(i);
                // the strip meets the surface at wire + d: the same as meeting the wire at z − d
                let z_m = if self.surface.is_some() { z - self.surface_offset_m(x_m) } else { z };
                PenaltyContact { x_m, z_m, stiffness_n_per_m: self.contact_stiffness_n_per_m }
            })
            .collect()
    }

    /// Put pantograph and catenary into their joint static equilibrium at the current position:
    /// the catenary settled (tension-only droppers) under the strips' forces, each strip pressing
    /// its penalty spring against the settled wire, the pantograph at rest under those forces.
    ///
    /// A fixed-point iteration: settle the catenary under the forces; relax the pantograph
    /// alone against the settled wire heights (its own dynamics plus a critical damper on each
    /// strip, which changes nothing at rest); take its strips' penalty forces; repeat until they
    /// change by less than 10⁻⁹ of the uplift. The iteration contracts because the wire's
    /// differential compliance between the strips is small against the penalty and strip
    /// springs. Returns the number of iterations.
    pub fn settle(&mut self) -> Result<usize, RunError> {
        const RELAX_DT_S: f64 = 1.0e-4;
        const RELAX_STEPS: usize = 40_000;
        let n = self.pantograph.strip_count();
        let kc = self.contact_stiffness_n_per_m;
        let total: f64 = self.forces.iter().sum();
        let start = self.pantograph.state();
        let strip_mass_kg = 3.5;
        let damper = 2.0 * (kc * strip_mass_kg).sqrt();
        for iter in 1..=50 {
            let loads: Vec<PointForce> = (0..n)
                .map(|i| PointForce { x_m: self.position_m + self.pantograph.strip_offset_m(i), force_n: self.forces[i] })
                .collect();
            self.catenary.settle(&loads, self.speed_m_per_s);
            let wire: Vec<f64> = self
                .catenary
                .contact_heights_m()
                .iter()
                .enumerate()
                .map(|(i, &h)| if self.surface.is_some() { h + self.surface_offset_m(self.position_m + self.pantograph.strip_offset_m(i)) } else { h })
                .collect();
            // Relax the pantograph against the settled wire.
            self.pantograph.restore(&start).map_err(invalid)?;
            let penalty = |p: &dyn Pantograph, i: usize| kc * (self.working_height_m + p.strip_displacement_m(i) - wire[i]).max(0.0);
            let mut f: Vec<f64> = (0..n).map(|i| penalty(self.pantograph.as_ref(), i)).collect();
            for _ in 0..RELAX_STEPS {
                let push: Vec<f64> = (0..n).map(|i| f[i] + damper * self.pantograph.strip_velocity_m_s(i)).collect();
                self.pantograph.step(RELAX_DT_S, RoofMotion::default(), &push);
                f = (0..n).map(|i| penalty(self.pantograph.as_ref(), i)).collect();
            }
            let change = f.iter().zip(&self.forces).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            self.forces = f;
            if change <= 1e-9 * total {
                let loads: Vec<PointForce> = (0..n)
                    .map(|i| PointForce { x_m: self.position_m + self.pantograph.strip_offset_m(i), force_n: self.forces[i] })
                    .collect();
                self.catenary.settle(&loads, self.speed_m_per_s);
                return Ok(iter);
            }
        }
        Err(invalid("the static equilibrium of pantograph and catenary at the start did not converge in 50 iterations (try --start at-rest)"))
    }

    /// Contact forces of the last step, per strip, N.
    pub fn forces_n(&self) -> &[f64] {
        &self.forces
    }

    /// One coupled step of dt: a staggered predictor–corrector. The pantograph steps under the
    /// last contact forces (predictor); the catenary steps with the predicted strip heights and
    /// solves the contact; the pantograph then redoes its step from the saved state under the
    /// mean of the old and new forces (corrector). The corrector makes the coupling converge
    /// in the step at second order rather than first (multibody σ at 1, 0.5, 0.25 ms: 81.37,
    /// 81.39, 81.34 N, against 83.08, 82.21, 81.75 N without it), for one extra pantograph
    /// step, which costs ~1 µs.
    pub fn step(&mut self, dt: f64) {
        let saved = self.pantograph.state();
        let old = self.forces.clone();
        self.pantograph.step(dt, RoofMotion::default(), &self.forces);
        self.position_m += self.speed_m_per_s * dt;
        let contacts = self.contacts();
        let f = self.catenary.step_with_contacts(dt, &[], &contacts);
        self.forces.copy_from_slice(f);
        self.pantograph.restore(&saved).expect("a state the pantograph itself returned");
        let mean: Vec<f64> = old.iter().zip(&self.forces).map(|(a, b)| 0.5 * (a + b)).collect();
        self.pantograph.step(dt, RoofMotion::default(), &mean);
    }
}

/// Run a scenario. `model` may be given to share one catenary between runs (it must be the
/// scenario's catenary); `progress` is called with the fraction done.
pub fn run(s: &Scenario, model: Option<Arc<dyn CatenaryModel>>, progress: &mut dyn FnMut(f64)) -> Result<RunResult, RunError> {
    let pspec = PantographSpec::from_arg(&s.pantograph)?;
    run_with(s, &pspec, model, progress)
}

/// Which time series a run keeps in [`RunResult::series`]. The statistics are the same either way.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Record {
    /// Every series.
    #[default]
    All,
    /// Only time, position and contact forces: `wire_height_m` and `support_uplift_m` stay
    /// empty (about a fifth less work per step; for sweeps that need only the statistics).
    ContactForce,
}

/// Run a scenario with the pantograph `pspec` in place of the scenario's `pantograph` (which is
/// not read): e.g. a multibody frame with varied size parameters. Otherwise as [`run`].
pub fn run_with(
    s: &Scenario,
    pspec: &PantographSpec,
    model: Option<Arc<dyn CatenaryModel>>,
    progress: &mut dyn FnMut(f64),
) -> Result<RunResult, RunError> {
    run_recording(s, pspec, model, Record::All, progress)
}

/// [`run_with`], keeping the time series `record` asks for.
pub fn run_recording(
    s: &Scenario,
    pspec: &PantographSpec,
    model: Option<Arc<dyn CatenaryModel>>,
    record: Record,
    progress: &mut dyn FnMut(f64),
) -> Result<RunResult, RunError> {
    let model = match model {
        Some(m) => m,
        None => build_model(&s.catenary_spec().map_err(invalid)?, s.catenary_model)?,
    };
    check_scenario(s, pspec, model.as_ref())?;
    let layout = model.layout();
    let spec = &layout.spec;
    let profile = match &s.contact_wire_deviation {
        None => None,
        Some(d) => Some(Arc::new(DeviationProfile::from_spec(d, layout.span_end_m(layout.span_count()) - spec.extra_length_m).map_err(invalid)?)),
    };
    run_prepared(s, pspec, model, record, progress, profile)
}

/// Every check of a scenario against its pantograph and catenary (errors name the key), before
/// anything runs.
pub fn check_scenario(s: &Scenario, pspec: &PantographSpec, model: &dyn CatenaryModel) -> Result<(), RunError> {
    for (name, v) in [("speed_kmh", s.speed_kmh), ("dt_s", s.dt_s), ("contact_stiffness_n_per_m", s.contact_stiffness_n_per_m), ("start_m", s.start_m)] {
        if !v.is_finite() {
            return Err(invalid(format!("{name} must be a finite number, got {v}")));
        }
    }
    if s.speed_kmh <= 0.0 {
        return Err(invalid(format!("speed_kmh must be positive, got {}", s.speed_kmh)));
    }
    if !(s.dt_s > 0.0 && s.dt_s <= MAX_DT_S) {
        return Err(invalid(format!("dt_s = {} s: the coupled step must be in (0, {MAX_DT_S}] s for a stable contact", s.dt_s)));
    }
    if s.contact_stiffness_n_per_m <= 0.0 {
        return Err(invalid(format!("contact_stiffness_n_per_m must be positive, got {}", s.contact_stiffness_n_per_m)));
    }
    let uplift = s.mean_uplift_n();
    if !(uplift.is_finite() && uplift > 0.0) {
        return Err(invalid(format!("uplift_n must be a positive finite force, got {uplift}")));
    }
    let layout = model.layout();
    let spec = &layout.spec;
    let wave = model.contact_wave_speed_m_per_s();
    let v = s.speed_kmh / 3.6;
    if v >= wave {
        return Err(invalid(format!(
            "speed {} km/h is at or above the contact wire's wave speed √(T/ρ) = {:.1} km/h: the wire cannot carry the contact (no steady solution)",
            s.speed_kmh,
            wave * 3.6
        )));
    }
    let (_, stats_end) = s.stats_window_x_m(layout).map_err(invalid)?;
    pspec.build(uplift)?; // the pantograph can be set up for the uplift
    let x0 = spec.extra_length_m + s.start_m;
    let line_end = layout.span_end_m(layout.span_count()) - 2.0;
    if !(x0 >= spec.extra_length_m && x0 < line_end) {
        return Err(invalid(format!("start_m = {} m lies outside the line", s.start_m)));
    }
    match s.end_m {
        None => {}
        Some(e) => {
            let x = spec.extra_length_m + e;
            if !(x.is_finite() && x >= stats_end.min(line_end) && x <= line_end) {
                return Err(invalid(format!(
                    "end_m = {e} m must lie between the end of the statistics window ({:.1} m) and 2 m before the end of the line ({:.1} m)",
                    stats_end - spec.extra_length_m,
                    line_end - spec.extra_length_m
                )));
            }
        }
    }
    if let Some(super::deviation::DeviationSpec::Psd { psd, .. }) = &s.contact_wire_deviation {
        psd.validate().map_err(|e| invalid(format!("contact_wire_deviation: {e}")))?;
    }
    Ok(())
}

/// [`run_recording`] with the deviation profile already drawn (`None`: the perfect line): the
/// Monte Carlo draws each sample's profile itself and runs it on the shared model.
pub fn run_prepared(
    s: &Scenario,
    pspec: &PantographSpec,
    model: Arc<dyn CatenaryModel>,
    record: Record,
    progress: &mut dyn FnMut(f64),
    profile: Option<Arc<DeviationProfile>>,
) -> Result<RunResult, RunError> {
    let layout = model.layout();
    let spec = &layout.spec;
    let uplift = s.mean_uplift_n();
    let v = s.speed_kmh / 3.6;
    let (xa, xb) = s.stats_window_x_m(layout).map_err(invalid)?;
    let panto = pspec.build(uplift)?;
    let x0 = spec.extra_length_m + s.start_m;
    let line_end = layout.span_end_m(layout.span_count()) - 2.0;
    let x_end = match s.end_m {
        None => line_end,
        Some(e) => spec.extra_length_m + e,
    };
    let steps = super::limits::check_steps(x_end - x0, v, s.dt_s, panto.strip_count(), model.support_x_m().len(), record == Record::All).map_err(invalid)?;
    let mut c = Coupled::new(model.clone(), panto, uplift, x0, v, s.contact_stiffness_n_per_m);
    let deviation = profile.as_ref().map(|p| {
        let mut info = p.info.clone();
        info.rms_mm = p.rms_m(xa - spec.extra_length_m, xb - spec.extra_length_m) * 1e3;
        info
    });
    if let Some(p) = profile {
        c.set_surface(p, spec.extra_length_m);
    }
    c.catenary.set_tension_only(!s.linear_droppers);
    if s.start_state == StartState::Equilibrium {
        c.settle()?;
    }
    let n_strips = c.pantograph.strip_count();
    let all = record == Record::All;
    let mut series = Series {
        strip_force_n: vec![Vec::with_capacity(steps); n_strips],
        support_uplift_m: if all { vec![Vec::with_capacity(steps); model.support_x_m().len()] } else { Vec::new() },
        support_x_m: model.support_x_m().to_vec(),
        ..Default::default()
    };
    // Uplift at the steady arms bounding and inside the statistics spans.
    let sx = model.support_x_m();
    let window_supports: Vec<usize> = (0..sx.len()).filter(|&j| sx[j] >= xa - 1e-6 && sx[j] <= xb + 1e-6).collect();
    let mut uplift_max = 0.0f64;
    let t0 = Instant::now();
    for i in 0..steps {
        c.step(s.dt_s);
        series.time_s.push((i + 1) as f64 * s.dt_s);
        series.position_m.push(c.position_m);
        let f = c.forces_n();
        for (j, fj) in f.iter().enumerate() {
            series.strip_force_n[j].push(*fj);
        }
        series.total_force_n.push(f.iter().sum());
        if all {
            series.wire_height_m.push(c.catenary.height_m(c.position_m));
            for (j, su) in series.support_uplift_m.iter_mut().enumerate() {
                su.push(c.catenary.support_uplift_at_m(j));
            }
        }
        for &j in &window_supports {
            uplift_max = uplift_max.max(c.catenary.support_uplift_at_m(j));
        }
        if i % 500 == 0 {
            progress(i as f64 / steps as f64);
        }
    }
    let wall_s = t0.elapsed().as_secs_f64();
    progress(1.0);

    series.filtered_force_n = lowpass_20hz(&series.total_force_n, s.dt_s)?;
    let window = window_by_position(&series.position_m, xa, xb)?;
    let st = ContactStats::from_filtered(&series.total_force_n, &series.filtered_force_n, window)?;
    let simulated_s = steps as f64 * s.dt_s;
    Ok(RunResult {
        speed_kmh: s.speed_kmh,
        pantograph: pspec.name().to_string(),
        applied_mean_force_n: uplift,
        stats: st,
        uplift_max_mm: uplift_max * 1e3,
        simulated_s,
        wall_s,
        real_time_factor: simulated_s / wall_s.max(1e-12),
        catenary_model: model.formulation(),
        dofs: model.dofs(),
        dt_s: s.dt_s,
        stats_spans: s.stats_spans,
        stats_window_m: [xa - spec.extra_length_m, xb - spec.extra_length_m],
        deviation,
        series,
    })
}
