//! The paper's parametric study (§5, Figs. 16–17): each of the seven size parameters of the
//! main frame varied by a ratio, the multibody pantograph run under the catenary at each speed,
//! and the standard deviation σ of the contact force compared with the reference frame's σ0 by
//! eq. (36), e = (σ − σ0)/σ0.
//!
//! The reference frame (ratio 0) is the same for every parameter: it is run once per speed and
//! its σ shared by the ratio-0 row of each parameter. Infeasible frames (no working position,
//! eq. 30) are reported, not run; a run that fails keeps its row with the error. Every run is
//! deterministic and independent of the others, so the rows do not depend on the number of
//! threads.
use crate::catenary::CatenaryModel;
use crate::pantograph::{FrameGeometry, FrameParameter, FrameParameters, MultibodySpec, PantographSpec};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

use super::run::{run, Record, RunOptions, StartMemo};
use super::scenario::{en50367_mean_force_n, Scenario};

/// The static contact force of the paper's study (and of Table 4's torques), N.
pub const STUDY_STATIC_FORCE_N: f64 = 70.0;
/// Largest |ratio| the study accepts: beyond ±50 % the frame is no longer a variation of the
/// paper's (its study spans ±15 %).
pub const MAX_RATIO: f64 = 0.5;
/// |e| below which σ counts as insensitive to a parameter (law 3), as a fraction.
pub const INSENSITIVE_E: f64 = 0.02;
/// Spans simulated after the statistics spans before a study run stops. The run is causal, so
/// nothing after the pantograph leaves this span can act on the statistics window; only the
/// zero-phase 20 Hz filter looks ahead, and its response decays within metres. σ differs from a
/// run over the whole line by < 1e-9 relative (tested), for ≈ 20 % fewer steps.
pub const STUDY_TAIL_SPANS: usize = 1;
/// The paper's ratios, −15 % … +15 % in steps of 5 %.
pub const PAPER_RATIOS: [f64; 7] = [-0.15, -0.10, -0.05, 0.0, 0.05, 0.10, 0.15];
/// The paper's speeds, km/h.
pub const PAPER_SPEEDS_KMH: [f64; 4] = [200.0, 250.0, 300.0, 350.0];

/// A study that cannot be set up.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    #[error("{field}: {reason}")]
    Invalid { field: &'static str, reason: String },
    #[error("{parameter} × (1 {ratio:+}): {source}")]
    Vary { parameter: FrameParameter, ratio: f64, source: crate::pantograph::Error },
}

fn invalid(field: &'static str, reason: impl Into<String>) -> StudyError {
    StudyError::Invalid { field, reason: reason.into() }
}

/// What to sweep.
#[derive(Clone, Debug)]
pub struct StudySpec {
    /// The frame whose parameters are varied (geometry, masses, head suspension).
    pub base: MultibodySpec,
    pub parameters: Vec<FrameParameter>,
    /// Change ratios: −0.15 is "1 − 15 %".
    pub ratios: Vec<f64>,
    pub speeds_kmh: Vec<f64>,
    /// Uplift = EN 50367 mean force at the speed instead of the static 70 N.
    pub aero: bool,
    /// Run the reference frame at each speed even when ratio 0 is not in `ratios`, so that e is
    /// known for every row (otherwise e is null there).
    pub reference: bool,
    /// Everything else of the runs (speed and uplift are set per case).
    pub scenario: Scenario,
}

impl Default for StudySpec {
    fn default() -> Self {
        StudySpec {
            base: MultibodySpec::default(),
            parameters: FrameParameter::ALL.to_vec(),
            ratios: PAPER_RATIOS.to_vec(),
            speeds_kmh: PAPER_SPEEDS_KMH.to_vec(),
            aero: false,
            reference: true,
            scenario: Scenario { uplift_n: None, ..Scenario::default() },
        }
    }
}

/// One row of the study: a (parameter, ratio, speed) case.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StudyRow {
    pub parameter: String,
    pub ratio: f64,
    pub speed_kmh: f64,
    pub feasible: bool,
    /// Raising torque for the static 70 N (Table 4), N·m; null where infeasible.
    pub torque_nm: Option<f64>,
    /// Standard deviation of the contact force (20 Hz low-pass, statistics spans), N.
    pub std_n: Option<f64>,
    /// Eq. (36), (σ − σ0)/σ0 against the same speed's reference frame (a fraction).
    pub e: Option<f64>,
    /// Why the frame is infeasible.
    pub reason: Option<String>,
    /// Why the run failed.
    pub error: Option<String>,
}

/// A frame of the sweep (speed-independent).
#[derive(Clone, Debug)]
pub struct StudyFrame {
    pub parameter: FrameParameter,
    pub ratio: f64,
    pub params: FrameParameters,
    /// The working position, or why there is none.
    pub geometry: Result<FrameGeometry, String>,
}

impl StudyFrame {
    pub fn torque_nm(&self, base: &MultibodySpec) -> Option<f64> {
        self.geometry
            .as_ref()
            .ok()
            .map(|g| g.static_forces(&base.masses, base.gravity_m_per_s2, STUDY_STATIC_FORCE_N).raising_torque_nm)
    }
}

fn check_list(field: &'static str, values: &[f64]) -> Result<(), StudyError> {
    if values.is_empty() {
        return Err(invalid(field, "the list is empty"));
    }
    for (i, v) in values.iter().enumerate() {
        if !v.is_finite() {
            return Err(invalid(field, format!("{v} is not a finite number")));
        }
        if values[..i].iter().any(|w| w == v) {
            return Err(invalid(field, format!("{v} is listed twice")));
        }
    }
    Ok(())
}

impl StudySpec {
    /// Checks the lists (the speeds against `model`'s wave speed) and solves every frame.
    /// Frames come parameter by parameter (in `FrameParameter::ALL` order), ratios ascending.
    pub fn frames(&self, model: &dyn CatenaryModel) -> Result<Vec<StudyFrame>, StudyError> {
        if self.parameters.is_empty() {
            return Err(invalid("parameters", "the list is empty"));
        }
        for (i, p) in self.parameters.iter().enumerate() {
            if self.parameters[..i].contains(p) {
                return Err(invalid("parameters", format!("{p} is listed twice")));
            }
        }
        check_list("ratios", &self.ratios)?;
        if let Some(r) = self.ratios.iter().find(|r| r.abs() > MAX_RATIO) {
            return Err(invalid("ratios", format!("{r} is outside the study's range −{MAX_RATIO} … {MAX_RATIO}")));
        }
        check_list("speeds_kmh", &self.speeds_kmh)?;
        let wave_kmh = model.contact_wave_speed_m_per_s() * 3.6;
        for &v in &self.speeds_kmh {
            if v <= 0.0 {
                return Err(invalid("speeds_kmh", format!("{v} km/h: speeds must be positive")));
            }
            if v >= wave_kmh {
                return Err(invalid(
                    "speeds_kmh",
                    format!("{v} km/h is at or above the contact wire's wave speed {wave_kmh:.1} km/h (no steady solution)"),
                ));
            }
        }
        let mut ratios = self.ratios.clone();
        ratios.sort_by(f64::total_cmp);
        let mut frames = Vec::new();
        for p in FrameParameter::ALL.into_iter().filter(|p| self.parameters.contains(p)) {
            for &r in &ratios {
                let params = self
                    .base
                    .frame
                    .with_varied(p, r)
                    .map_err(|source| StudyError::Vary { parameter: p, ratio: r, source })?;
                let geometry = params.solve_geometry().map_err(|e| e.reason);
                frames.push(StudyFrame { parameter: p, ratio: r, params, geometry });
            }
        }
        Ok(frames)
    }

    /// The uplift the pantograph is set for at speed v, N.
    pub fn uplift_n(&self, speed_kmh: f64) -> f64 {
        if self.aero {
            en50367_mean_force_n(speed_kmh)
        } else {
            STUDY_STATIC_FORCE_N
        }
    }

    fn speeds_sorted(&self) -> Vec<f64> {
        let mut v = self.speeds_kmh.clone();
        v.sort_by(f64::total_cmp);
        v
    }

    /// One coupled run of frame `params` at `speed_kmh`: σ of the contact force, N. `memo`
    /// shares the frame's static start between its speeds (the same bits as settling anew).
    pub fn run_case(&self, params: FrameParameters, speed_kmh: f64, model: &Arc<dyn CatenaryModel>, memo: Option<&StartMemo>) -> Result<f64, String> {
        let spec = PantographSpec::Multibody(MultibodySpec { frame: params, ..self.base.clone() });
        let mut s = Scenario { speed_kmh, uplift_n: Some(self.uplift_n(speed_kmh)), ..self.scenario.clone() };
        if s.end_m.is_none() {
            let layout = model.layout();
            let n = layout.span_count();
            let last = (s.stats_spans[1] + STUDY_TAIL_SPANS).min(n);
            let x0 = layout.spec.extra_length_m;
            s.end_m = Some((layout.span_end_m(last) - x0).min(layout.span_end_m(n) - x0 - 2.0));
        }
        run(&s, RunOptions { pantograph: Some(&spec), model: Some(model.clone()), record: Record::ContactForce, memo, ..Default::default() }).map(|r| r.stats.std_n).map_err(|e| e.to_string())
    }

    /// Number of coupled runs the study makes (the shared reference counted once per speed).
    pub fn run_count(&self, frames: &[StudyFrame]) -> usize {
        let varied = frames.iter().filter(|f| f.ratio != 0.0 && f.geometry.is_ok()).count();
        let reference = self.reference || frames.iter().any(|f| f.ratio == 0.0);
        (varied + usize::from(reference)) * self.speeds_kmh.len()
    }

    /// Runs the study on a pool of `jobs` threads; `progress` is called (from any thread) after
    /// each run. Rows come speed by speed (ascending), then parameter (Table 4 order), then
    /// ratio (ascending).
    pub fn run(
        &self,
        model: Arc<dyn CatenaryModel>,
        jobs: usize,
        progress: &(dyn Fn() + Sync),
    ) -> Result<Vec<StudyRow>, StudyError> {
        self.run_with_memo(model, jobs, progress, &StartMemo::default())
    }

    /// [`StudySpec::run`] with the static starts of `memo` (kept across studies by a process
    /// that runs many, e.g. `contactline study --serve`).
    pub fn run_with_memo(
        &self,
        model: Arc<dyn CatenaryModel>,
        jobs: usize,
        progress: &(dyn Fn() + Sync),
        memo: &StartMemo,
    ) -> Result<Vec<StudyRow>, StudyError> {
        if jobs == 0 {
            return Err(invalid("jobs", "must be at least 1"));
        }
        let frames = self.frames(model.as_ref())?;
        let speeds = self.speeds_sorted();
        let reference = self.base.frame;
        let run_reference = self.reference || frames.iter().any(|f| f.ratio == 0.0);
        // Work list: (speed index, Some(frame index) or None for the reference).
        let mut work: Vec<(usize, Option<usize>)> = Vec::new();
        for si in 0..speeds.len() {
            if run_reference {
                work.push((si, None));
            }
            for (fi, f) in frames.iter().enumerate() {
                if f.ratio != 0.0 && f.geometry.is_ok() {
                    work.push((si, Some(fi)));
                }
            }
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(jobs)
            .build()
            .map_err(|e| invalid("jobs", format!("cannot start {jobs} threads: {e}")))?;
        let results: Vec<Result<f64, String>> = pool.install(|| {
            work.par_iter()
                .map(|&(si, fi)| {
                    let params = fi.map_or(reference, |fi| frames[fi].params);
                    let r = self.run_case(params, speeds[si], &model, Some(memo));
                    progress();
                    r
                })
                .collect()
        });
        let mut sigma0: Vec<Option<Result<f64, String>>> = vec![None; speeds.len()];
        let mut sigma: Vec<Vec<Option<Result<f64, String>>>> = vec![vec![None; frames.len()]; speeds.len()];
        for (&(si, fi), r) in work.iter().zip(results) {
            match fi {
                None => sigma0[si] = Some(r),
                Some(fi) => sigma[si][fi] = Some(r),
            }
        }
        let mut rows = Vec::new();
        for (si, &v) in speeds.iter().enumerate() {
            let s0 = sigma0[si].as_ref().and_then(|r| r.as_ref().ok().copied());
            for (fi, f) in frames.iter().enumerate() {
                let result = if f.ratio == 0.0 { sigma0[si].clone() } else { sigma[si][fi].clone() };
                let mut row = StudyRow {
                    parameter: f.parameter.name().to_string(),
                    ratio: f.ratio,
                    speed_kmh: v,
                    feasible: f.geometry.is_ok(),
                    torque_nm: f.torque_nm(&self.base),
                    std_n: None,
                    e: None,
                    reason: f.geometry.as_ref().err().cloned(),
                    error: None,
                };
                match result {
                    Some(Ok(s)) => {
                        row.std_n = Some(s);
                        row.e = s0.map(|s0| relative_change(s, s0));
                    }
                    Some(Err(e)) => row.error = Some(e),
                    None => {}
                }
                rows.push(row);
            }
        }
        Ok(rows)
    }
}

/// Eq. (36): e = (σ − σ0)/σ0.
pub fn relative_change(std_n: f64, reference_std_n: f64) -> f64 {
    (std_n - reference_std_n) / reference_std_n
}

/// How σ changes with a parameter at one speed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Trend {
    pub parameter: String,
    pub speed_kmh: f64,
    /// Least-squares slope of σ against the ratio over the feasible, run rows, N per unit ratio
    /// (null with fewer than 3 such rows).
    pub slope_n: Option<f64>,
    /// Largest |e| over those rows (a fraction).
    pub max_abs_e: Option<f64>,
    pub points: usize,
}

/// The paper's three laws (§5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Law {
    /// σ falls as L1, L2 and La grow.
    FallsWithL1L2La,
    /// σ rises as L4 and L5 grow.
    RisesWithL4L5,
    /// σ is insensitive to Lb and θ5.
    InsensitiveToLbTheta5,
}

impl Law {
    pub const ALL: [Law; 3] = [Law::FallsWithL1L2La, Law::RisesWithL4L5, Law::InsensitiveToLbTheta5];

    pub fn parameters(self) -> &'static [FrameParameter] {
        use FrameParameter::*;
        match self {
            Law::FallsWithL1L2La => &[L1, L2, La],
            Law::RisesWithL4L5 => &[L4, L5],
            Law::InsensitiveToLbTheta5 => &[Lb, Theta5],
        }
    }

    pub fn describe(self) -> &'static str {
        match self {
            Law::FallsWithL1L2La => "σ falls as L1, L2, La grow (least-squares slope of σ vs ratio < 0)",
            Law::RisesWithL4L5 => "σ rises as L4, L5 grow (least-squares slope of σ vs ratio > 0)",
            Law::InsensitiveToLbTheta5 => "σ insensitive to Lb, θ5 (|e| < 2 % at every ratio)",
        }
    }

    /// Whether a parameter's trend agrees with the law.
    pub fn agrees(self, t: &Trend) -> Option<bool> {
        match self {
            Law::FallsWithL1L2La => t.slope_n.map(|s| s < 0.0),
            Law::RisesWithL4L5 => t.slope_n.map(|s| s > 0.0),
            Law::InsensitiveToLbTheta5 => t.max_abs_e.map(|e| e < INSENSITIVE_E),
        }
    }
}

/// A law at one speed: holds if every one of its parameters that the study covers agrees
/// (null if the study covers none of them, or a covered one has too few points).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LawCheck {
    pub law: Law,
    pub speed_kmh: f64,
    pub holds: Option<bool>,
    /// Parameters that disagree.
    pub against: Vec<String>,
}

/// The trend of σ for each parameter and speed in `rows`.
pub fn trends(rows: &[StudyRow]) -> Vec<Trend> {
    let mut out = Vec::new();
    let mut speeds: Vec<f64> = rows.iter().map(|r| r.speed_kmh).collect();
    speeds.sort_by(f64::total_cmp);
    speeds.dedup();
    for &v in &speeds {
        for p in FrameParameter::ALL {
            let pts: Vec<(f64, f64, Option<f64>)> = rows
                .iter()
                .filter(|r| r.speed_kmh == v && r.parameter == p.name())
                .filter_map(|r| r.std_n.map(|s| (r.ratio, s, r.e)))
                .collect();
            if pts.is_empty() && !rows.iter().any(|r| r.speed_kmh == v && r.parameter == p.name()) {
                continue;
            }
            let n = pts.len();
            let slope_n = (n >= 3).then(|| {
                let mx = pts.iter().map(|p| p.0).sum::<f64>() / n as f64;
                let my = pts.iter().map(|p| p.1).sum::<f64>() / n as f64;
                let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
                let sxx: f64 = pts.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
                sxy / sxx
            });
            let es: Vec<f64> = pts.iter().filter_map(|p| p.2).collect();
            let max_abs_e = (n >= 3 && es.len() == n).then(|| es.iter().fold(0.0f64, |a, e| a.max(e.abs())));
            out.push(Trend { parameter: p.name().to_string(), speed_kmh: v, slope_n, max_abs_e, points: n });
        }
    }
    out
}

/// Which of the paper's laws hold at each speed.
pub fn check_laws(trends: &[Trend]) -> Vec<LawCheck> {
    let mut speeds: Vec<f64> = trends.iter().map(|t| t.speed_kmh).collect();
    speeds.dedup();
    let mut out = Vec::new();
    for &v in &speeds {
        for law in Law::ALL {
            let mine: Vec<&Trend> = trends
                .iter()
                .filter(|t| t.speed_kmh == v && law.parameters().iter().any(|p| p.name() == t.parameter))
                .collect();
            let verdicts: Vec<Option<bool>> = mine.iter().map(|t| law.agrees(t)).collect();
            let holds = if mine.is_empty() || verdicts.iter().any(Option::is_none) {
                None
            } else {
                Some(verdicts.iter().all(|v| *v == Some(true)))
            };
            let against =
                mine.iter().zip(&verdicts).filter(|(_, v)| **v == Some(false)).map(|(t, _)| t.parameter.clone()).collect();
            out.push(LawCheck { law, speed_kmh: v, holds, against });
        }
    }
    out
}
